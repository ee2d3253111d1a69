#pragma once
// Karras et al. 2017's loss, as the paper (Omichi et al. 2020, section 4.2) uses it:
//   position term  P = 1/2 sum_i (y_i - yhat_i)^2              over the AU outputs i
//   motion term    M = 1/2 sum_i (m[y_i] - m[yhat_i])^2,  m[.] = frame n+1 minus frame n
// on minibatches of consecutive-frame pairs, each term averaged over the batch (P over
// both frames of every pair, M over the pairs). Values are in normalized AU units (the
// network's output space: (AU - training mean) / training stddev).
#include <cstdint>

#include <torch/torch.h>

namespace voiceface::train {

struct LossTerms {
  torch::Tensor position;  // scalar
  torch::Tensor motion;    // scalar
};

// `predicted` and `target` are [2B, n_aus]: rows 0..B-1 are frame n of B pairs, rows
// B..2B-1 frame n+1 of the same pairs, in the same order.
LossTerms pair_loss_terms(const torch::Tensor& predicted, const torch::Tensor& target);

// Karras's normalization: each term is divided by a running average of its own magnitude,
// so neither needs a hand-set weight and both keep pulling as they shrink. Our choice of
// the details: an exponential moving average with decay 0.99 (about the last 100
// minibatches) of the term's value, bias-corrected as in Adam (so the first steps are not
// divided by an average still near its zero start), updated with the current minibatch
// before dividing, and treated as a constant (no gradient flows through it). The loss
// minimized is P / avg(P) + M / avg(M); its gradient is that of P and M weighted by the
// inverse of their recent size.
class RunningTermNormalizer {
public:
  explicit RunningTermNormalizer(double decay = 0.99) : decay_(decay) {}

  // Updates the averages with these terms' values and returns the normalized sum.
  torch::Tensor combine(const LossTerms& terms);

  // The bias-corrected averages (1 before the first update).
  double position_scale() const;
  double motion_scale() const;

  // State, for checkpoints.
  struct State {
    double position_average = 0, motion_average = 0;
    std::int64_t steps = 0;
  };
  State state() const { return state_; }
  void restore(const State& state) { state_ = state; }

private:
  double corrected(double average) const;
  double decay_;
  State state_;
};

}  // namespace voiceface::train
