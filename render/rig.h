#pragma once
// The rig: Action Unit intensities (OpenFace's 0-5 scale) -> the handful of face
// parameters the drawing understands. docs/face-rig.md describes every mapping.
//
//   AU01 inner brow raiser -> brow_inner_raise     AU12 lip corner puller -> smile
//   AU02 outer brow raiser -> brow_outer_raise     AU25 lips part         -> lips_part
//   AU04 brow lowerer      -> brow_lower           AU26 jaw drop          -> jaw_drop
//   AU06 cheek raiser      -> cheek_raise          AU45 blink             -> eye_closure
//
// A track without AU45 blinks procedurally (BlinkSchedule). The rig does no temporal
// smoothing: a track is drawn as it comes.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "common/frame_rate.h"
#include "track/au_track.h"

namespace voiceface::render {

// The AUs the rig reads, in the order above.
const std::vector<std::string>& rig_aus();

// Every value is 0 (rest) .. 1 (the rig's extreme).
struct FaceParams {
  float brow_inner_raise = 0;
  float brow_outer_raise = 0;
  float brow_lower = 0;
  float cheek_raise = 0;
  float smile = 0;
  float lips_part = 0;
  float jaw_drop = 0;
  float eye_closure = 0;  // 0 open .. 1 shut
};

// Per-AU multipliers on the intensity before it drives the rig (default 1 for every
// AU), e.g. AU12=1.5 for a broader smile from a shy track, AU26=0 to keep the jaw still.
class RigGains {
public:
  // 1 unless set.
  float gain(const std::string& au) const;
  // Throws UsageError for an AU the rig does not read, or a gain outside 0-10.
  void set(const std::string& au, float gain);
  const std::map<std::string, float>& overrides() const { return gains_; }

private:
  std::map<std::string, float> gains_;
};

// Parses "AU12=1.5" (also "au12=1.5", "AU6=2"); a later spec for the same AU wins.
// Throws UsageError quoting the bad spec.
RigGains parse_gains(const std::vector<std::string>& specs);

// Natural blinks for tracks that carry no AU45: by default about 17.5 a minute at
// irregular intervals (1.0 to 5.8 s apart), each 100-150 ms long, fully determined by the
// seed. Blink k starts near (k + 0.5) * 60/rate s, jittered by up to 0.35 of that period
// either way (1.2 s at 17.5 a minute), so blinks never overlap, any blink is found in O(1)
// without state, and the schedule is the same at every frame rate. A rate of 0 never blinks.
struct Blink {
  double start = 0;     // seconds
  double duration = 0;  // seconds
};

class BlinkSchedule {
public:
  // `per_minute` 0 .. kMaxBlinksPerMinute; UsageError otherwise.
  explicit BlinkSchedule(std::uint64_t seed, double per_minute = kBlinksPerMinute);

  // The k-th blink (k >= 0), in start order.
  Blink blink(std::int64_t k) const;
  // Blinks that overlap [from, to).
  std::vector<Blink> blinks_between(double from, double to) const;
  // How far shut the eyes are at their most closed within [from, to): 0 .. 1. Taking the
  // most closed moment of a frame's interval (not its start) means every blink shows at
  // least one fully closed frame, whatever the frame rate.
  double closure(double from, double to) const;
  // closure() over frame n's interval [n/rate, (n+1)/rate).
  double closure_at(FrameRate rate, std::int64_t frame) const;

  double per_minute() const { return per_minute_; }

  static constexpr double kBlinksPerMinute = 17.5;
  static constexpr double kMaxBlinksPerMinute = 60.0;
  static constexpr double kJitterSeconds = 1.2;  // at kBlinksPerMinute; it scales with the period
  static constexpr double kMinDuration = 0.100;
  static constexpr double kMaxDuration = 0.150;

private:
  std::uint64_t seed_;
  double per_minute_;
  double period_;  // seconds between blinks' grid points
  double jitter_;  // seconds either way
};

// `track` with its AU45 column (added if it lacks one) replaced by `blinks`' eye closure
// at each frame's interval, written as the AU45 intensity that closes the eyes that far
// (au45_for_eye_closure, track/shape.h), or 0 between blinks. The rig then shows the same
// blinks from the track alone, and exports (ARKit eyeBlink, Live2D ParamEyeLOpen) carry
// them too.
AuTrack with_procedural_blinks(const AuTrack& track, const BlinkSchedule& blinks);

// The face at `frame` of `track`. Intensities are clamped to 0-5, multiplied by the AU's
// gain and clamped to 0-5 again before mapping. Frames past the end hold the last frame
// (a track a frame shorter than its audio must not snap back to neutral); an empty track
// gives the neutral face. Eye closure comes from AU45 where the track has that AU, else
// from `blinks` at the frame's time.
FaceParams rig(const AuTrack& track, std::int64_t frame, const RigGains& gains, const BlinkSchedule& blinks);

// The AU45 mapping on its own: OpenFace's AU45 rests around 0-0.7 and peaks at 2-3.5 in
// a blink, so closure starts at 0.5 and is complete at 2.0 (after the gain). The curve
// itself lives in track/shape.h, shared with the exports.
float eye_closure_from_au45(float intensity);

}  // namespace voiceface::render
