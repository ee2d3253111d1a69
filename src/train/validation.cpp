#include "train/validation.h"

#include <algorithm>
#include <limits>

#include "common/progress.h"
#include "model/predictor.h"

namespace voiceface::train {

ValidationSet::ValidationSet(const Dataset& data, std::vector<std::size_t> takes, model::TargetNormalization targets)
    : data_(data), takes_(std::move(takes)), targets_(std::move(targets)) {
  const std::size_t n_aus = data.aus.size();
  double position = 0, motion = 0;
  for (std::size_t t : takes_) {
    const Take& take = data.takes.at(t);
    for (std::int64_t n = 0; n < take.frames(); ++n) {
      if (!take.labels.valid(n)) continue;
      ++frames_;
      for (std::size_t a = 0; a < n_aus; ++a) {
        const double z = (take.labels.value(n, a) - targets_.mean[a]) / targets_.stddev[a];
        position += 0.5 * z * z;
      }
      if (n + 1 < take.frames() && take.labels.valid(n + 1)) {
        ++pairs_;
        for (std::size_t a = 0; a < n_aus; ++a) {
          const double dz = (take.labels.value(n + 1, a) - take.labels.value(n, a)) / targets_.stddev[a];
          motion += 0.5 * dz * dz;
        }
      }
    }
  }
  constant_position_ = frames_ > 0 ? position / static_cast<double>(frames_) : 0.0;
  constant_motion_ = pairs_ > 0 ? motion / static_cast<double>(pairs_) : 0.0;
}

ValidationResult ValidationSet::run(model::AuNetworkImpl& network) const {
  ValidationResult result;
  const std::size_t n_aus = data_.aus.size();
  NullProgress quiet;
  for (std::size_t t : takes_) {
    const Take& take = data_.takes[t];
    // Exactly what the predictor gives for the take (model/predictor.h).
    result.predictions.push_back(model::predict_normalized(network, take.features, take.labels.rate(), take.frames(),
                                                           model::PredictOptions{}.batch, quiet));
  }

  double position = 0, motion = 0, position_au = 0, motion_au = 0;
  for (std::size_t i = 0; i < takes_.size(); ++i) {
    const Take& take = data_.takes[takes_[i]];
    const std::vector<float>& p = result.predictions[i];
    for (std::int64_t n = 0; n < take.frames(); ++n) {
      if (!take.labels.valid(n)) continue;
      const bool pair = n + 1 < take.frames() && take.labels.valid(n + 1);
      for (std::size_t a = 0; a < n_aus; ++a) {
        const double sd = targets_.stddev[a];
        const auto row = static_cast<std::size_t>(n) * n_aus + a;
        const double error = p[row] - (take.labels.value(n, a) - targets_.mean[a]) / sd;
        position += 0.5 * error * error;
        position_au += 0.5 * error * error * sd * sd;
        if (pair) {
          const double next_error = p[row + n_aus] - (take.labels.value(n + 1, a) - targets_.mean[a]) / sd;
          const double d = next_error - error;
          motion += 0.5 * d * d;
          motion_au += 0.5 * d * d * sd * sd;
        }
      }
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  result.position = frames_ > 0 ? position / static_cast<double>(frames_) : nan;
  result.position_au = frames_ > 0 ? position_au / static_cast<double>(frames_) : nan;
  result.motion = pairs_ > 0 ? motion / static_cast<double>(pairs_) : nan;
  result.motion_au = pairs_ > 0 ? motion_au / static_cast<double>(pairs_) : nan;
  result.score = (constant_position_ > 0 ? result.position / constant_position_ : result.position) +
                 (constant_motion_ > 0 ? result.motion / constant_motion_ : result.motion);
  return result;
}

std::vector<AuMetrics> ValidationSet::au_metrics(const ValidationResult& result) const {
  const std::size_t n_aus = data_.aus.size();
  std::vector<AuMetrics> metrics;
  for (std::size_t a = 0; a < n_aus; ++a) {
    std::vector<ClipSeries> clips;
    for (std::size_t i = 0; i < takes_.size(); ++i) {
      const Take& take = data_.takes[takes_[i]];
      ClipSeries clip;
      for (std::int64_t n = 0; n < take.frames(); ++n) {
        const float z = result.predictions[i][static_cast<std::size_t>(n) * n_aus + a];
        clip.predicted.push_back(std::clamp(z * targets_.stddev[a] + targets_.mean[a], 0.0f, 5.0f));
        clip.truth.push_back(take.labels.value(n, a));
        clip.valid.push_back(take.labels.valid(n) ? 1 : 0);
      }
      clips.push_back(std::move(clip));
    }
    metrics.push_back(compute_au_metrics(clips));
  }
  return metrics;
}

}  // namespace voiceface::train
