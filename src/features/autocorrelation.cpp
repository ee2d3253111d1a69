#include "features/autocorrelation.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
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

ActiveSpeechMeter::ActiveSpeechMeter(const FeatureConfig& config) : config_(config) { config_.validate(); }

void ActiveSpeechMeter::push(const float* samples, std::size_t count) {
  const std::size_t skipped = std::min(skip_, count);
  skip_ -= skipped;
  pending_.insert(pending_.end(), samples + skipped, samples + count);
  const auto frame = static_cast<std::size_t>(config_.frame_samples);
  const auto hop = static_cast<std::size_t>(config_.hop_samples);
  std::size_t at = 0;
  for (; at + frame <= pending_.size(); at += hop) energy_.push_back(dc_removed_energy(pending_.data() + at, config_.frame_samples));
  const std::size_t consumed = std::min(at, pending_.size());
  skip_ += at - consumed;
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(consumed));
}

ActiveSpeech ActiveSpeechMeter::finish() {
  ActiveSpeech speech;
  const std::vector<double>& energy = energy_;
  const auto count = static_cast<std::int64_t>(energy.size());
  speech.active.assign(static_cast<std::size_t>(count), 0);
  if (count == 0) return speech;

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

ActiveSpeech measure_active_speech(const std::vector<float>& samples, const FeatureConfig& config) {
  ActiveSpeechMeter meter(config);
  meter.push(samples.data(), samples.size());
  return meter.finish();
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

// One feature row from one frame's samples: the per-frame work of autocorrelation_frames
// and FeatureStream alike.
class FeatureStream::RowMaker {
public:
  RowMaker(const FeatureConfig& config, double gain)
      : length_(config.frame_samples),
        lags_(config.coefficients),
        gain_(gain),
        window_(hann_window(config.frame_samples)),
        y_(static_cast<std::size_t>(config.frame_samples)),
        r_(static_cast<std::size_t>(config.coefficients)) {
    double window_power = 0.0;
    for (const double w : window_) window_power += w * w;
    // r0 of a frame whose RMS is the target level.
    reference_energy_ = kTargetRms * kTargetRms * window_power;
    floor_ = kEnergyFloor * reference_energy_;
  }

  // The row (K values) of the frame whose frame_samples samples start at x.
  void make(const float* x, float* row) {
    double mean = 0.0;
    for (int n = 0; n < length_; ++n) mean += x[n];
    mean /= length_;
    for (int n = 0; n < length_; ++n)
      y_[static_cast<std::size_t>(n)] = gain_ * (x[n] - mean) * window_[static_cast<std::size_t>(n)];
    // Every lag's sum at once, sample by sample: each r[k] adds the same products in the
    // same order as a loop per lag would (so the same bits), but the lags' sums are
    // independent, which the compiler vectorizes, where one running sum a lag waits on its
    // own additions.
    std::fill(r_.begin(), r_.end(), 0.0);
    const double* y = y_.data();
    double* r = r_.data();
    for (int n = 0; n < length_; ++n) {
      const double yn = y[n];
      const int lags_here = std::min(lags_, length_ - n);
      for (int k = 0; k < lags_here; ++k) r[k] += yn * y[n + k];
    }
    row[0] = static_cast<float>(std::max(0.0, 1.0 + std::log10(r_[0] / reference_energy_ + kEnergyFloor) / 5.0));
    for (int k = 1; k < lags_; ++k) row[k] = static_cast<float>(r_[static_cast<std::size_t>(k)] / (r_[0] + floor_));
  }

private:
  int length_, lags_;
  double gain_;
  std::vector<double> window_;
  double reference_energy_ = 0.0, floor_ = 0.0;
  std::vector<double> y_, r_;
};

AutocorrelationFrames autocorrelation_frames(const AnalysisSignal& signal, const FeatureConfig& config) {
  config.validate();
  AutocorrelationFrames out;
  out.config = config;
  out.count = whole_frames(signal.samples.size(), config);
  const int lags = config.coefficients;
  out.values.assign(static_cast<std::size_t>(out.count * lags), 0.0f);
  if (out.count == 0) return out;

  ActiveSpeech speech = measure_active_speech(signal.samples, config);
  out.active = std::move(speech.active);
  FeatureStream::RowMaker rows(config, gain_for_power(speech.power));
  for (std::int64_t i = 0; i < out.count; ++i)
    rows.make(signal.samples.data() + i * config.hop_samples, out.values.data() + i * lags);
  return out;
}

FeatureStream::FeatureStream(const FeatureConfig& config, std::int64_t samples, double active_speech_power,
                             MoreSamples more)
    : config_(config), more_(std::move(more)) {
  config_.validate();
  count_ = whole_frames(static_cast<std::size_t>(std::max<std::int64_t>(samples, 0)), config_);
  rows_ = std::make_unique<RowMaker>(config_, gain_for_power(active_speech_power));
}

FeatureStream::~FeatureStream() = default;

void FeatureStream::forget_before(std::int64_t sample) {
  keep_from_ = std::max(keep_from_, sample);
  const auto drop = std::min<std::int64_t>(keep_from_ - base_, static_cast<std::int64_t>(samples_.size()));
  if (drop <= 0) return;
  samples_.erase(samples_.begin(), samples_.begin() + static_cast<std::ptrdiff_t>(drop));
  base_ += drop;
}

void FeatureStream::load_until(std::int64_t end) {
  while (base_ + static_cast<std::int64_t>(samples_.size()) < end) {
    if (!more_(samples_))
      throw std::runtime_error("the analysis signal ended after " +
                               std::to_string(base_ + static_cast<std::int64_t>(samples_.size())) +
                               " samples, before the " + std::to_string(end) + " its features need");
    forget_before(keep_from_);  // samples that arrived for rows already passed
  }
}

void FeatureStream::copy_rows(std::int64_t first, std::int64_t n, float* dst) {
  if (asked_ && first < last_first_)
    throw std::logic_error("FeatureStream: rows from " + std::to_string(first) + " asked for after rows from " +
                           std::to_string(last_first_) + " (they are read in increasing order)");
  asked_ = true;
  last_first_ = first;
  const int lags = config_.coefficients;
  std::fill(dst, dst + n * lags, 0.0f);
  const std::int64_t from = std::clamp<std::int64_t>(first, 0, count_);
  const std::int64_t to = std::clamp<std::int64_t>(first + n, 0, count_);
  forget_before(from * config_.hop_samples);
  if (to <= from) return;
  // Requests overlap (a sequence chunk's context is the last one's core, a window batch
  // starts inside the last), so the rows made for the last request are kept from `from`
  // on and only the ones past them are made.
  const auto row_values = static_cast<std::int64_t>(lags);
  std::int64_t made_end = made_first_ + static_cast<std::int64_t>(made_.size()) / row_values;
  if (from >= made_end) {
    made_.clear();
    made_first_ = made_end = from;
  } else {
    made_.erase(made_.begin(), made_.begin() + static_cast<std::ptrdiff_t>((from - made_first_) * row_values));
    made_first_ = from;
  }
  if (to > made_end) {
    load_until((to - 1) * config_.hop_samples + config_.frame_samples);
    made_.resize(static_cast<std::size_t>((to - made_first_) * row_values));
    for (std::int64_t i = made_end; i < to; ++i)
      rows_->make(samples_.data() + (i * config_.hop_samples - base_), made_.data() + (i - made_first_) * row_values);
  }
  std::copy(made_.begin(), made_.begin() + static_cast<std::ptrdiff_t>((to - from) * row_values),
            dst + (from - first) * row_values);
}

void StoredRows::copy_rows(std::int64_t first, std::int64_t n, float* dst) {
  const int lags = frames_.config.coefficients;
  const auto row_bytes = static_cast<std::size_t>(lags) * sizeof(float);
  std::memset(dst, 0, static_cast<std::size_t>(n) * row_bytes);
  const std::int64_t from = std::clamp<std::int64_t>(first, 0, frames_.count);
  const std::int64_t to = std::clamp<std::int64_t>(first + n, 0, frames_.count);
  if (to > from) std::memcpy(dst + (from - first) * lags, frames_.row(from), static_cast<std::size_t>(to - from) * row_bytes);
}

std::int64_t window_start(double t_seconds, const FeatureConfig& config) {
  const double span = static_cast<double>(config.window_frames() - 1) * config.hop_samples + config.frame_samples;
  const double start = (t_seconds * AnalysisSignal::kSampleRate - span / 2.0) / config.hop_samples;
  // Round half up; the tiny bias keeps times like n/30 s that land exactly on a half
  // frame from flipping with the last bit of their floating-point value.
  return static_cast<std::int64_t>(std::floor(start + 0.5 + 1e-6));
}

void copy_window(const AutocorrelationFrames& frames, std::int64_t start, float* dst) {
  StoredRows(frames).copy_rows(start, frames.config.window_frames(), dst);
}

}  // namespace voiceface::features
