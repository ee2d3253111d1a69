#include "features/loudness.h"

#include <algorithm>
#include <cmath>

namespace voiceface::features {

std::vector<float> loudness_envelope(const std::vector<float>& samples, const FeatureConfig& config, FrameRate rate,
                                     std::int64_t frames) {
  return loudness_envelope(samples, config, rate, frames, std::llround(AnalysisSignal::kSampleRate / rate.fps()));
}

std::vector<float> loudness_envelope(const std::vector<float>& samples, const FeatureConfig& config, FrameRate rate,
                                     std::int64_t frames, std::int64_t window_samples) {
  const double gain = volume_normalization_gain(samples, config);
  const double sample_rate = AnalysisSignal::kSampleRate;
  const auto length = std::max<std::int64_t>(1, window_samples);
  // Prefix sums of squares make every frame's window O(1).
  std::vector<double> prefix(samples.size() + 1, 0.0);
  for (std::size_t i = 0; i < samples.size(); ++i) prefix[i + 1] = prefix[i] + static_cast<double>(samples[i]) * samples[i];
  std::vector<float> envelope(static_cast<std::size_t>(std::max<std::int64_t>(frames, 0)));
  const auto total = static_cast<std::int64_t>(samples.size());
  for (std::int64_t n = 0; n < frames; ++n) {
    const std::int64_t first = std::llround(rate.time_of(n) * sample_rate) - length / 2;
    const std::int64_t from = std::clamp<std::int64_t>(first, 0, total);
    const std::int64_t to = std::clamp<std::int64_t>(first + length, 0, total);
    const double energy = to > from ? prefix[static_cast<std::size_t>(to)] - prefix[static_cast<std::size_t>(from)] : 0.0;
    envelope[static_cast<std::size_t>(n)] = static_cast<float>(gain * std::sqrt(energy / static_cast<double>(length)));
  }
  return envelope;
}

}  // namespace voiceface::features
