#include "train/losses.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace voiceface::train {

LossTerms pair_loss_terms(const torch::Tensor& predicted, const torch::Tensor& target) {
  if (predicted.sizes() != target.sizes() || predicted.dim() != 2 || predicted.size(0) % 2 != 0)
    throw std::invalid_argument("pair_loss_terms: predicted and target must both be [2B, n_aus]");
  const std::int64_t pairs = predicted.size(0) / 2;
  LossTerms terms;
  const torch::Tensor error = predicted - target;
  terms.position = 0.5 * error.pow(2).sum(1).mean();
  // m[yhat] - m[y] = (yhat_{n+1} - yhat_n) - (y_{n+1} - y_n) = error_{n+1} - error_n.
  const torch::Tensor motion_error = error.narrow(0, pairs, pairs) - error.narrow(0, 0, pairs);
  terms.motion = 0.5 * motion_error.pow(2).sum(1).mean();
  return terms;
}

double RunningTermNormalizer::corrected(double average) const {
  if (state_.steps == 0) return 1.0;
  const double correction = 1.0 - std::pow(decay_, static_cast<double>(state_.steps));
  // A floor keeps a term that reaches exactly zero (a perfect fit of a batch) from
  // dividing by zero; far below any real loss value.
  return std::max(average / correction, 1e-12);
}

double RunningTermNormalizer::position_scale() const { return corrected(state_.position_average); }
double RunningTermNormalizer::motion_scale() const { return corrected(state_.motion_average); }

torch::Tensor RunningTermNormalizer::combine(const LossTerms& terms) {
  const double position = terms.position.item<double>();
  const double motion = terms.motion.item<double>();
  state_.position_average = decay_ * state_.position_average + (1.0 - decay_) * position;
  state_.motion_average = decay_ * state_.motion_average + (1.0 - decay_) * motion;
  ++state_.steps;
  return terms.position / position_scale() + terms.motion / motion_scale();
}

}  // namespace voiceface::train
