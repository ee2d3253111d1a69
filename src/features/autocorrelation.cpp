#include "features/autocorrelation.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "common/error.h"

namespace voiceface::features {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Frames at least this far below the reference (95th-percentile) frame energy are not
// speech for the volume measurement: -40 dB.
constexpr double kActiveFraction = 1e-4;
constexpr double kReferencePercentile = 0.95;
// Energy floor relative to E_ref: -50 dB below the target speech level.
constexpr double kEnergyFloor = 1e-5;

std::int64_t whole_frames(std::size_t samples, const FeatureConfig& config) {
  const auto n = static_cast<std::int64_t>(samples);
  if (n < config.frame_samples) return 0;
  return (n - config.frame_samples) / config.hop_samples + 1;
}

// Mean square of the frame after removing its mean.
double dc_removed_energy(const float* x, int length) {
  double mean = 0.0;
  for (int n = 0; n < length; ++n) mean += x[n];
  mean /= length;
  double energy = 0.0;
  for (int n = 0; n < length; ++n) {
    const double d = x[n] - mean;
    energy += d * d;
  }
  return energy / length;
}

}  // namespace

int FeatureConfig::window_frames() const {
  if (window_ms == 520) return 64;
  if (window_ms == 1040) return 128;
  throw UsageError("a feature window of " + std::to_string(window_ms) +
                   " ms is not supported (520 or 1040)");
}

void FeatureConfig::validate() const {
  if (frame_samples <= 0 || hop_samples <= 0 || coefficients <= 0)
    throw UsageError("feature frame, hop and coefficient counts must be positive");
  if (coefficients > frame_samples)
    throw UsageError("cannot take " + std::to_string(coefficients) + " autocorrelation lags of a " +
                     std::to_string(frame_samples) + "-sample frame");
  window_frames();
}

std::vector<double> hann_window(int length) {
  std::vector<double> w(static_cast<std::size_t>(length));
  for (int n = 0; n < length; ++n) w[static_cast<std::size_t>(n)] = 0.5 - 0.5 * std::cos(2.0 * kPi * n / length);
  return w;
}

ActiveSpeech measure_active_speech(const std::vector<float>& samples, const FeatureConfig& config) {
  config.validate();
  ActiveSpeech speech;
  const std::int64_t count = whole_frames(samples.size(), config);
  speech.active.assign(static_cast<std::size_t>(count), 0);
  if (count == 0) return speech;
  std::vector<double> energy(static_cast<std::size_t>(count));
  for (std::int64_t i = 0; i < count; ++i)
    energy[static_cast<std::size_t>(i)] =
        dc_removed_energy(samples.data() + i * config.hop_samples, config.frame_samples);

  std::vector<double> sorted = energy;
  const auto k = static_cast<std::size_t>(kReferencePercentile * static_cast<double>(count - 1));
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(k), sorted.end());
  double reference = sorted[k];
  // Speech in under 5% of the frames: the loudest frame is the reference instead.
  if (reference <= 0.0) reference = *std::max_element(energy.begin(), energy.end());
  if (reference <= 0.0) return speech;  // digital silence

  double sum = 0.0;
  std::int64_t active = 0;
  for (std::size_t i = 0; i < energy.size(); ++i) {
    if (energy[i] >= reference * kActiveFraction) {
      sum += energy[i];
      ++active;
      speech.active[i] = 1;
    }
  }
  speech.power = sum / static_cast<double>(active);
  return speech;
}

double active_speech_power(const std::vector<float>& samples, const FeatureConfig& config) {
  return measure_active_speech(samples, config).power;
}

namespace {
// The gain that brings an active-speech power to kTargetRms.
double gain_for_power(double power) {
  return power > 0.0 ? kTargetRms / std::sqrt(power) : 1.0;  // digital silence: nothing to normalize
}
}  // namespace

double volume_normalization_gain(const std::vector<float>& samples, const FeatureConfig& config) {
  return gain_for_power(active_speech_power(samples, config));
}

AutocorrelationFrames autocorrelation_frames(const AnalysisSignal& signal, const FeatureConfig& config) {
  config.validate();
  AutocorrelationFrames out;
  out.config = config;
  out.count = whole_frames(signal.samples.size(), config);
  const int length = config.frame_samples;
  const int lags = config.coefficients;
  out.values.assign(static_cast<std::size_t>(out.count * lags), 0.0f);
  if (out.count == 0) return out;

  ActiveSpeech speech = measure_active_speech(signal.samples, config);
  out.active = std::move(speech.active);
  const double gain = gain_for_power(speech.power);
  const std::vector<double> window = hann_window(length);
  double window_power = 0.0;
  for (const double w : window) window_power += w * w;
  // r0 of a frame whose RMS is the target level.
  const double reference_energy = kTargetRms * kTargetRms * window_power;
  const double floor = kEnergyFloor * reference_energy;

  std::vector<double> y(static_cast<std::size_t>(length));
  std::vector<double> r(static_cast<std::size_t>(lags));
  for (std::int64_t i = 0; i < out.count; ++i) {
    const float* x = signal.samples.data() + i * config.hop_samples;
    double mean = 0.0;
    for (int n = 0; n < length; ++n) mean += x[n];
    mean /= length;
    for (int n = 0; n < length; ++n)
      y[static_cast<std::size_t>(n)] = gain * (x[n] - mean) * window[static_cast<std::size_t>(n)];
    for (int k = 0; k < lags; ++k) {
      double acc = 0.0;
      for (int n = 0; n + k < length; ++n) acc += y[static_cast<std::size_t>(n)] * y[static_cast<std::size_t>(n + k)];
      r[static_cast<std::size_t>(k)] = acc;
    }
    float* row = out.values.data() + i * lags;
    row[0] = static_cast<float>(std::max(0.0, 1.0 + std::log10(r[0] / reference_energy + kEnergyFloor) / 5.0));
    for (int k = 1; k < lags; ++k) row[k] = static_cast<float>(r[static_cast<std::size_t>(k)] / (r[0] + floor));
  }
  return out;
}

std::int64_t window_start(double t_seconds, const FeatureConfig& config) {
  const double span = static_cast<double>(config.window_frames() - 1) * config.hop_samples + config.frame_samples;
  const double start = (t_seconds * AnalysisSignal::kSampleRate - span / 2.0) / config.hop_samples;
  // Round half up; the tiny bias keeps times like n/30 s that land exactly on a half
  // frame from flipping with the last bit of their floating-point value.
  return static_cast<std::int64_t>(std::floor(start + 0.5 + 1e-6));
}

void copy_window(const AutocorrelationFrames& frames, std::int64_t start, float* dst) {
  const int lags = frames.config.coefficients;
  const std::int64_t rows = frames.config.window_frames();
  const std::int64_t first = std::clamp<std::int64_t>(start, 0, frames.count);
  const std::int64_t last = std::clamp<std::int64_t>(start + rows, 0, frames.count);
  const auto row_bytes = static_cast<std::size_t>(lags) * sizeof(float);
  std::memset(dst, 0, static_cast<std::size_t>(rows) * row_bytes);
  if (last > first)
    std::memcpy(dst + (first - start) * lags, frames.row(first), static_cast<std::size_t>(last - first) * row_bytes);
}

}  // namespace voiceface::features
