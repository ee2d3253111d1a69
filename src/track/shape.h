#pragma once
// Shaping a track before it drives a face or an export: the knobs people expect from a
// talking-face tool (`--mouth-only`, `--smile-bias`, `--smoothing`, `--no-blinks`), each
// a pure function of the track, so the track a job saves is the track its face shows.
// docs/cli.md ("Expression") describes each one.
#include <string>
#include <vector>

#include "track/au_track.h"

namespace voiceface {

// FACS's upper face: brows, lids, cheeks and the eyes (AU01 AU02 AU04 AU05 AU06 AU07
// AU43 AU45 AU46). `--mouth-only` holds these at 0.
const std::vector<std::string>& upper_face_aus();

struct TrackShaping {
  bool mouth_only = false;    // upper-face AUs held at 0, eyes open (no blinks)
  double smile_bias = 0.0;    // -1..1: kSmileBiasScale x bias added to AU06 and AU12
  double smoothing_ms = 0.0;  // 0 = off; else the standard deviation of a centred Gaussian
  bool eyes_open = false;     // no blinks: AU45 held at 0 (so procedural blinks stay off too)

  bool is_identity() const { return !mouth_only && smile_bias == 0.0 && smoothing_ms == 0.0 && !eyes_open; }
  // UsageError for a bias outside -1..1 or a smoothing outside 0..kMaxSmoothingMs.
  void check() const;
};

// AU intensity (0-5 scale) added per unit of smile bias: +1 lifts AU06 and AU12 by 2.5,
// half the scale: a neutral track smiles at half strength, a smiling one broadly.
inline constexpr double kSmileBiasScale = 2.5;
inline constexpr double kMaxSmoothingMs = 2000.0;

// The track with `shaping` applied, in this order: the smile bias (AU06 and AU12 get
// kSmileBiasScale x bias, clamped to 0-5; a missing AU06 or AU12 column is added for a
// positive bias), the smoothing (every AU but AU45: a zero-phase Gaussian, see
// smooth_track), then mouth-only (upper_face_aus() set to 0) and eyes-open (AU45 set to
// 0). A track without AU45 gets an AU45 column of zeros for mouth-only and eyes-open, so
// that a renderer reading the track (or the CSV saved from it) does not blink
// procedurally either. Rate, frames, validity and confidence are unchanged; so is every
// AU no knob names.
AuTrack shape_track(const AuTrack& track, const TrackShaping& shaping);

// Each AU except those in `keep` convolved with a centred Gaussian of standard
// deviation `sigma_ms` (in frames: sigma_ms / 1000 x rate), truncated at 3 sigma and
// renormalised where it runs past either end of the track, so a constant stays constant
// and nothing is pulled towards zero at the ends. The kernel is symmetric: smoothing
// delays nothing (zero phase). sigma_ms <= 0 returns the track unchanged.
AuTrack smooth_track(const AuTrack& track, double sigma_ms, const std::vector<std::string>& keep = {"AU45"});

// The rig's AU45 curve: OpenFace's AU45 rests at 0-0.7 and peaks at 2-3.5 in a blink, so
// closure starts at 0.5 and is complete at 2.0. Shared by the renderer and the exports.
float eye_closure_from_au45(float intensity);
// Its inverse on 0..1: the AU45 intensity that closes the eyes by `closure`
// (0.5 + 1.5 x closure), for writing procedural blinks into a track.
float au45_for_eye_closure(float closure);

// A copy of `track` with `au` as a column (appended, zeros) if it lacks it; its index.
AuTrack with_au(const AuTrack& track, const std::string& au, std::size_t* index = nullptr);

}  // namespace voiceface
