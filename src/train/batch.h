#pragma once
// Assembling network inputs from precomputed autocorrelation frames, fast.
//
// A window of T audio frames is centred on each label frame. Instead of copying every
// window ([B, 1, T, K], T = 64 or 128) and running the per-frame layers on all of them,
// the assembler collects the DISTINCT audio frames a batch needs (the two windows of a
// consecutive-frame pair share T - 4 of their frames), runs the network's frame stage once
// on those rows, and gathers windows from its output by index (model/network.h: forward ==
// window_stage(gather(frame_stage(frames)))). Gradients flow back through the gather.
// Frames past a file's ends are an all-zero feature row (silence, as features::copy_window
// pads); row 0 of every batch is that row.
#include <cstdint>
#include <random>
#include <vector>

#include <torch/torch.h>

#include "model/network.h"
#include "train/dataset.h"

namespace voiceface::train {

// A label frame of a take in a Dataset.
struct FrameRef {
  std::uint32_t take = 0;
  std::uint32_t frame = 0;
};

// Karras's training samples: pairs (n, n+1) of valid frames, named by their first frame.
std::vector<FrameRef> valid_pairs(const Dataset& data, const std::vector<std::size_t>& takes);
// One epoch's samples (Karras's minibatches are pairs of adjacent frames; an epoch visits
// every training frame once): each take's frames are cut into disjoint pairs (n, n+1),
// starting at frame 0 or 1 as `rng` decides per take, so that over the epochs every
// boundary is used; a pair with an invalid frame is skipped and the cutting resumes at the
// next valid pair. The pairs come out in take order; the caller shuffles them.
std::vector<FrameRef> epoch_pairs(const Dataset& data, const std::vector<std::size_t>& takes, std::mt19937& rng);
// Every valid frame of the takes.
std::vector<FrameRef> valid_frames(const Dataset& data, const std::vector<std::size_t>& takes);

class BatchAssembler {
public:
  // `config` gives the window (its window_ms may differ from the Dataset's, which only
  // fixes the per-frame features). `mean`/`stddev` normalize the targets.
  BatchAssembler(const Dataset& data, const features::FeatureConfig& config, std::vector<float> mean,
                 std::vector<float> stddev);

  struct Batch {
    torch::Tensor frames;   // [U + 1, K]: row 0 zeros (padding), then the distinct audio frames
    torch::Tensor index;    // [M * T] int64: the frames row of each window position
    torch::Tensor targets;  // [M, n_aus] normalized
    std::int64_t windows = 0;  // M
  };
  // The windows of pairs: refs[i] and its next frame; rows 0..B-1 the first frames, rows
  // B..2B-1 the second ones (the layout pair_loss_terms expects).
  Batch assemble_pairs(const FrameRef* refs, std::size_t count);

  // Predictions [M, n_aus] (normalized) for a batch: frame stage on the distinct rows,
  // gather, window stage.
  static torch::Tensor predict(model::AuNetworkImpl& network, const Batch& batch);

  // A sequence network's minibatch: whole takes, each read as the predictor reads a file
  // (kSequenceMarginFrames of silence before and after; model/predictor.h), zero-padded
  // to the longest, and every pair of consecutive valid label frames in them, each frame's
  // value interpolated where model::sequence_position puts it.
  struct SequenceBatch {
    torch::Tensor frames;                // [B * L, K]
    std::int64_t takes = 0, length = 0;  // B, L
    torch::Tensor lower, upper;          // [2P] rows of the [B * L] outputs around each frame
    torch::Tensor weight;                // [2P, 1] the interpolation weight of `upper`
    torch::Tensor targets;               // [2P, n_aus] normalized: rows 0..P-1 frame n of
                                         // each pair, P..2P-1 frame n + 1 (pair_loss_terms)
    std::int64_t pairs = 0;              // P
  };
  SequenceBatch assemble_takes(const std::size_t* takes, std::size_t count) const;
  // Predictions [2P, n_aus] for it: frame stage, sequence stage, interpolation.
  static torch::Tensor predict(model::AuNetworkImpl& network, const SequenceBatch& batch);

  // The plain form, for checking the fast one: windows [M, 1, T, K] by copy_window.
  torch::Tensor windows(const FrameRef* refs, std::size_t count) const;

  std::int64_t window_frames() const { return window_frames_; }

private:
  Batch assemble_list(const std::vector<FrameRef>& refs);

  const Dataset& data_;
  features::FeatureConfig config_;
  std::vector<float> mean_, stddev_;
  std::int64_t window_frames_;
  std::vector<std::int64_t> take_offset_;  // first global audio-frame id of each take
  std::vector<std::int32_t> stamp_;        // per global audio frame: the batch that last used it
  std::vector<std::int32_t> row_;          // ... and its row in that batch
  std::int32_t batch_number_ = 0;
  std::vector<std::int64_t> starts_;       // per take, per label frame: first window frame
};

}  // namespace voiceface::train
