#include "review/sources.h"

#include <algorithm>
#include <cmath>

#include "audio/resample.h"
#include "features/loudness.h"

namespace voiceface::review {

const std::vector<std::string>& shown_aus() {
  static const std::vector<std::string> aus = {"AU06", "AU12", "AU25", "AU26"};
  return aus;
}

const std::vector<LoudnessLine>& loudness_lines() {
  static const std::vector<LoudnessLine> lines = {
      {"AU25", 0.67808793444726378, 0.82960938420318842},
      {"AU26", 0.29872882545338991, 3.8308506382712717},
  };
  return lines;
}

AuTrack loudness_track(const AudioClip& audio, FrameRate rate, std::int64_t frames) {
  const AnalysisSignal signal = to_analysis(audio);
  const std::vector<float> envelope = features::loudness_envelope(signal.samples, features::FeatureConfig{}, rate, frames);
  AuTrack track(rate, shown_aus(), frames);
  for (const LoudnessLine& line : loudness_lines()) {
    const std::size_t column = *track.index_of(line.au);
    for (std::int64_t n = 0; n < frames; ++n) {
      const double v = line.intercept + line.slope * envelope[static_cast<std::size_t>(n)];
      track.set_value(n, column, static_cast<float>(std::clamp(v, 0.0, 5.0)));
    }
  }
  return track;
}

AuTrack still_track(FrameRate rate, std::int64_t frames) { return AuTrack(rate, shown_aus(), frames); }

AuTrack shift_track(const AuTrack& track, int offset_ms) {
  const std::int64_t shift = std::llround(offset_ms * track.rate().fps() / 1000.0);
  AuTrack shifted = track;
  const std::int64_t frames = track.frames();
  if (frames == 0) return shifted;
  for (std::int64_t n = 0; n < frames; ++n) {
    const std::int64_t from = std::clamp<std::int64_t>(n + shift, 0, frames - 1);
    for (std::size_t a = 0; a < track.au_names().size(); ++a) shifted.set_value(n, a, track.value(from, a));
    shifted.set_valid(n, track.valid(from));
    shifted.set_confidence(n, track.confidence(from));
  }
  return shifted;
}

}  // namespace voiceface::review
