#pragma once
// The trainer's per-epoch validation: the paper's position and motion terms on every valid
// frame (and consecutive valid pair) of the validation takes, plus the per-AU metrics of
// the same predictions for the model file.
#include <cstdint>
#include <vector>

#include "model/model_file.h"
#include "train/dataset.h"
#include "train/metrics.h"

namespace voiceface::train {

struct ValidationResult {
  double position = 0, motion = 0;        // normalized units (trainer.h)
  double position_au = 0, motion_au = 0;  // 0-5 scale
  double score = 0;                       // position / P0 + motion / M0 (trainer.h)
  // Per validation take (in the set's order): frames x n_aus normalized predictions,
  // every label frame (valid or not).
  std::vector<std::vector<float>> predictions;
};

class ValidationSet {
public:
  ValidationSet(const Dataset& data, std::vector<std::size_t> takes, model::TargetNormalization targets);

  std::int64_t frames() const { return frames_; }  // valid frames
  std::int64_t pairs() const { return pairs_; }    // valid consecutive pairs
  const std::vector<std::size_t>& takes() const { return takes_; }
  // The training-mean predictor's terms on these frames: the score's references.
  double constant_position() const { return constant_position_; }
  double constant_motion() const { return constant_motion_; }

  // Predicts every frame of every take as the predictor does (model::predict_normalized:
  // eval mode, no gradients; the network's mode is restored after) and computes the terms.
  ValidationResult run(model::AuNetworkImpl& network) const;

  // Per-AU metrics of a run's predictions, de-normalized and clamped to 0-5 as the
  // predictor outputs them.
  std::vector<AuMetrics> au_metrics(const ValidationResult& result) const;

private:
  const Dataset& data_;
  std::vector<std::size_t> takes_;
  model::TargetNormalization targets_;
  std::int64_t frames_ = 0, pairs_ = 0;
  double constant_position_ = 0, constant_motion_ = 0;
};

}  // namespace voiceface::train
