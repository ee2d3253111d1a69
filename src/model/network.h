#pragma once
// The networks: Karras autocorrelation windows [B, 1, T, K] -> normalized AU values
// [B, n_aus]. The paper's three (Omichi et al. 2020, tables 2-4; /work/shared/guides/model.md)
// and one of ours.
//
// Every network is two stages:
//   frame stage   acts on ONE audio frame's K coefficients at a time ([N, K] -> [N, C]);
//                 the formant convolutions (kernel 1 x n on the coefficient axis) are
//                 per-frame by construction, and so are the CNN-LSTM's 1x1 convolutions;
//   window stage  acts on the T frame-stage outputs of a window ([B, T, C] -> [B, n_aus]).
// forward() is the plain windowed computation of the paper's tables (convolutions over the
// whole [B, 1, T, K] window); frame_stage() + window_stage() give the same result, and let
// the predictor run the frame stage once per audio frame of a file instead of once per
// window (each audio frame recurs in ~16 overlapping windows at 30 fps).
//
// Activations (the paper does not state them): ReLU after every convolution and hidden
// FC layer, except the CNN-LSTM's last 1x1 convolution to one channel, which is linear:
// a ReLU there would let the single channel the LSTM sees die at zero.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "features/autocorrelation.h"
#include "model/model_spec.h"

namespace voiceface::model {

// A network maps windows [B, 1, T, K] to normalized AU values [B, n_aus].
struct AuNetworkImpl : torch::nn::Module {
  explicit AuNetworkImpl(ModelSpec spec) : spec_(std::move(spec)) {}

  const ModelSpec& spec() const { return spec_; }
  std::int64_t window_frames() const { return spec_.features.window_frames(); }
  std::int64_t coefficients() const { return spec_.features.coefficients; }
  std::int64_t au_count() const { return static_cast<std::int64_t>(spec_.aus.size()); }

  // Windows [B, 1, T, K] -> [B, n_aus]: the paper's layers applied to whole windows.
  virtual torch::Tensor forward(torch::Tensor windows) = 0;

  // Channels C the frame stage gives per audio frame.
  virtual std::int64_t frame_channels() const = 0;
  // Audio frames [N, K] -> [N, C], each frame independently.
  virtual torch::Tensor frame_stage(torch::Tensor frames) = 0;
  // Frame-stage outputs of whole windows [B, T, C] -> [B, n_aus].
  virtual torch::Tensor window_stage(torch::Tensor frame_outputs) = 0;

  // Sequence networks read a whole stretch of audio at once and give a value per audio
  // frame; the predictor and the trainer feed them utterances instead of windows
  // (window_stage still works: a window's value is read at its centre).
  virtual bool reads_sequences() const { return false; }
  // Frame-stage outputs of stretches [B, N, C] -> normalized AU values per audio frame
  // [B, N, n_aus]. Only for sequence networks (std::logic_error otherwise).
  virtual torch::Tensor sequence_stage(torch::Tensor frame_outputs);

private:
  ModelSpec spec_;
};

// Silence a sequence network sees before and after every utterance, in audio frames
// (256 ms), in training and in prediction alike, so that its edges look the same to it.
constexpr std::int64_t kSequenceMarginFrames = 32;

// A fresh, randomly initialized network for the spec (torch's default initialization;
// seed with torch::manual_seed for reproducibility). Throws UsageError for an empty AU
// list or an unsupported feature configuration.
std::shared_ptr<AuNetworkImpl> make_network(const ModelSpec& spec);

// Throws UsageError unless the spec can be built: 1 to kMaxAus AUs, named, features
// supported, and K = 32 coefficients for the convolutional architectures (their strides
// take 32 to 1).
constexpr std::size_t kMaxAus = 64;
void validate(const ModelSpec& spec);

}  // namespace voiceface::model
