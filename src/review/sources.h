#pragma once
// The faces of an impression test that no track file or model gives: the loudness
// baseline, the still face, and a face shifted against its audio (a trap).
#include <cstdint>
#include <string>
#include <vector>

#include "audio/audio_clip.h"
#include "common/frame_rate.h"
#include "track/au_track.h"

namespace voiceface::review {

// The AUs every stimulus shows: the ones the models predict and the paper compares.
// Every track is cut to these (select_aus with MissingAu::zero), so the brows rest and
// the eyes blink on the same procedural schedule (the kit's seed) in every stimulus,
// whatever else a track carries (OpenFace's AU01, AU04, AU45, ...).
const std::vector<std::string>& shown_aus();

// Loudness-driven lip sync, what Live2D users have: AU25 and AU26 from the audio's RMS
// envelope at each frame (features/loudness.h) by a straight line, clamped to 0-5; AU06
// and AU12 (the smile) stay neutral. The lines are the evaluation's "rms loudness"
// baseline (src/train/evaluate.h) fitted on RAVDESS actors 01-16, fixed here so that
// every kit's low anchor is the same (tests/review checks them against the corpus).
struct LoudnessLine {
  const char* au;
  double intercept, slope;
};
const std::vector<LoudnessLine>& loudness_lines();
AuTrack loudness_track(const AudioClip& audio, FrameRate rate, std::int64_t frames);

// The neutral face: every shown AU 0 at every frame.
AuTrack still_track(FrameRate rate, std::int64_t frames);

// The face `offset_ms` ahead of its sound, i.e. the audio that much late (negative:
// early): frame n shows the track's frame n + round(offset_ms * fps / 1000), the ends
// held. ITU-R BT.1359 finds audio more than 185 ms late unacceptable.
AuTrack shift_track(const AuTrack& track, int offset_ms);

}  // namespace voiceface::review
