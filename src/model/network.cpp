#include "model/network.h"

#include <cmath>
#include <stdexcept>

#include "common/error.h"
#include "model/lstm.h"

namespace voiceface::model {
namespace {

namespace nn = torch::nn;

// Karras's formant analysis network (paper table 2, first five rows): convolutions over the
// coefficient axis only (kernel 1 x n), so each audio frame is processed on its own.
// 32 coefficients -> 16 -> 8 -> 4 -> 2 -> 1 with `channels` feature maps.
nn::Sequential formant_network(const std::vector<std::int64_t>& channels) {
  nn::Sequential layers;
  std::int64_t in = 1;
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const bool last = i + 1 == channels.size();
    const std::int64_t width = last ? 2 : 3;
    layers->push_back(nn::Conv2d(
        nn::Conv2dOptions(in, channels[i], {1, width}).stride({1, 2}).padding({0, last ? 0 : 1})));
    layers->push_back(nn::ReLU());
    in = channels[i];
  }
  return layers;
}

// A stride-2 convolution along the rows' position axis, as one matrix product: rows
// [N, W, C] (position-major, channels last) -> [N, W', C'], with `weight` [C', C, k]. The
// same sums as the Conv2d; but libtorch's convolution (oneDNN) runs these tiny 32-wide,
// 1-high images at half the BLAS's speed, and unfold's im2col has a slow backward pass.
// Here the input reshaped, without a copy, to [N * W/2, 2C] holds each output position's
// taps on 2w and 2w + 1 side by side; for k = 3 (padding 1) the tap on 2w - 1, the odd half
// of the row before, is put in front of them (one copy, [N * W/2, 3C]). k = 2 (no padding)
// is the reshaped input alone, and k = W (one output) the whole row.
torch::Tensor stride2_conv(const torch::Tensor& rows, const torch::Tensor& weight, const torch::Tensor& bias) {
  const auto n = rows.size(0), width = rows.size(1), in = rows.size(2);
  const auto out = weight.size(0), taps = weight.size(2);
  // [C', C, taps] -> [taps * C, C'], rows ordered as the input's (position, channel).
  const torch::Tensor position_major = weight.permute({2, 1, 0}).reshape({taps * in, out});
  if (taps == width) return torch::addmm(bias, rows.reshape({n, width * in}), position_major).view({n, 1, out});
  if (width % 2 != 0 || (taps != 2 && taps != 3))
    throw std::logic_error("stride2_conv: " + std::to_string(taps) + " taps over " + std::to_string(width) + " positions");
  const auto half = width / 2;
  const torch::Tensor pairs = rows.reshape({n, half, 2 * in});  // [x(2w), x(2w + 1)]
  if (taps == 2) return torch::addmm(bias, pairs.view({n * half, 2 * in}), position_major).view({n, half, out});
  // x(2w - 1) = the odd half of pair w - 1; zero padding before the first.
  const torch::Tensor before = torch::constant_pad_nd(pairs.narrow(2, in, in).narrow(1, 0, half - 1), {0, 0, 1, 0});
  const torch::Tensor taps3 = torch::cat({before, pairs}, 2).view({n * half, 3 * in});
  return torch::addmm(bias, taps3, position_major).view({n, half, out});
}

// A stack of [Conv2d, ReLU] layers applied to [N, W, C] rows by stride2_conv: kernels of
// 1 x k along the width or k x 1 along the height, stride 2 (k = 2 or 3), or covering the
// whole row (1x1 convolutions on one-wide rows included).
torch::Tensor conv_relu_stack(nn::Sequential& layers, torch::Tensor rows) {
  for (const auto& layer : layers->children()) {
    if (const auto* conv = layer->as<nn::Conv2d>()) {
      const torch::Tensor& w = conv->weight;  // [C', C, kh, kw], one of kh, kw is 1
      const auto taps = w.size(2) * w.size(3);
      rows = stride2_conv(rows, w.reshape({w.size(0), w.size(1), taps}), conv->bias);
    } else if (layer->as<nn::ReLU>() != nullptr) {
      rows = torch::relu(rows);
    } else {
      throw std::logic_error("conv_relu_stack: a layer other than Conv2d or ReLU");
    }
  }
  return rows;
}

// The formant network applied to single frames: [N, K] -> [N, C]. Each frame's K
// coefficients are a 1-channel row of width K.
torch::Tensor per_frame(nn::Sequential& formant, const torch::Tensor& frames) {
  const auto n = frames.size(0);
  return conv_relu_stack(formant, frames.reshape({n, frames.size(1), 1})).reshape({n, -1});
}

// 1x1 convolutions applied to per-frame channel vectors: [N, C] -> [N, C'] (one-wide rows
// for conv_relu_stack: each layer one matrix product).
torch::Tensor pointwise(nn::Sequential& layers, const torch::Tensor& channels) {
  const auto n = channels.size(0);
  return conv_relu_stack(layers, channels.reshape({n, 1, channels.size(1)})).reshape({n, -1});
}

// Conv output [B, C, T, 1] -> the window stage's [B, T, C].
torch::Tensor to_frame_major(const torch::Tensor& maps) { return maps.squeeze(3).transpose(1, 2); }

// Layers with weights are made one per statement, the last first. Each draws its initial
// weights from torch's generator when it is constructed, and the arguments of one call are
// constructed in an unspecified order: gcc right to left, clang left to right, so that
// nn::Sequential(nn::Linear(..), nn::ReLU(), nn::Linear(..)) gave a seeded network that
// differed between compilers. Last first is gcc's order, the one every seeded network so
// far was made in (the default model, docs/results.md).

// Hidden FC layer with ReLU, then the linear output layer.
nn::Sequential output_head(std::int64_t in, std::int64_t hidden, std::int64_t outputs) {
  const nn::Linear output(hidden, outputs);
  const nn::Linear hidden_layer(in, hidden);
  return nn::Sequential(hidden_layer, nn::ReLU(), output);
}

torch::Tensor last_step(nn::LSTM& lstm, const torch::Tensor& sequence) {
  const torch::Tensor out = lstm_outputs(lstm, sequence);  // [B, T, H]
  return out.select(1, out.size(1) - 1);
}

const std::vector<std::int64_t> kKarrasFormantChannels{72, 108, 162, 243, 256};

// --- CNN (Karras): formant network + articulation network + FC 256-150-AUs ----------------
struct CnnImpl final : AuNetworkImpl {
  explicit CnnImpl(const ModelSpec& spec) : AuNetworkImpl(spec) {
    formant = register_module("formant", formant_network(kKarrasFormantChannels));
    // Articulation: 3x1 stride-2 convolutions halve time until 4 frames are left, then a
    // 4x1 convolution takes it to 1. For 64 frames that is Karras's five layers
    // (64 -> 32 -> 16 -> 8 -> 4 -> 1); for 128 frames one more 3x1 layer comes first.
    const auto halvings = static_cast<int>(std::lround(std::log2(window_frames()))) - 2;
    for (int i = 0; i < halvings; ++i) {
      articulation->push_back(nn::Conv2d(nn::Conv2dOptions(256, 256, {3, 1}).stride({2, 1}).padding({1, 0})));
      articulation->push_back(nn::ReLU());
    }
    articulation->push_back(nn::Conv2d(nn::Conv2dOptions(256, 256, {4, 1})));
    articulation->push_back(nn::ReLU());
    register_module("articulation", articulation);
    head = register_module("head", output_head(256, 150, au_count()));
  }
  torch::Tensor forward(torch::Tensor windows) override {
    return articulate(formant->forward(windows));
  }
  std::int64_t frame_channels() const override { return 256; }
  torch::Tensor frame_stage(torch::Tensor frames) override { return per_frame(formant, frames); }
  // The articulation network over [B, T, 256] frame-major windows is the same stack of
  // stride-2 convolutions, along time (stride2_conv).
  torch::Tensor window_stage(torch::Tensor frame_outputs) override {
    return head->forward(conv_relu_stack(articulation, frame_outputs).flatten(1));
  }
  // [B, 256, T, 1] -> [B, n_aus]
  torch::Tensor articulate(const torch::Tensor& maps) {
    return head->forward(articulation->forward(maps).flatten(1));
  }
  nn::Sequential formant{nullptr}, articulation, head{nullptr};
};

// --- LSTM: LSTM(K -> 256) over the frames, last step, FC 256-128-AUs ----------------------
struct LstmImpl final : AuNetworkImpl {
  explicit LstmImpl(const ModelSpec& spec) : AuNetworkImpl(spec) {
    lstm = register_module("lstm", nn::LSTM(nn::LSTMOptions(coefficients(), 256).batch_first(true)));
    head = register_module("head", output_head(256, 128, au_count()));
  }
  torch::Tensor forward(torch::Tensor windows) override { return window_stage(windows.squeeze(1)); }
  // The LSTM reads the coefficients themselves: the frame stage is the identity.
  std::int64_t frame_channels() const override { return coefficients(); }
  torch::Tensor frame_stage(torch::Tensor frames) override { return frames; }
  torch::Tensor window_stage(torch::Tensor frame_outputs) override {
    return head->forward(last_step(lstm, frame_outputs));
  }
  nn::LSTM lstm{nullptr};
  nn::Sequential head{nullptr};
};

// --- CNN-LSTM (the paper): formant convs, 1x1 convs 256-128-64-1, LSTM(1 -> 256), last
// step, FC 256-128-AUs ---------------------------------------------------------------------
struct CnnLstmImpl final : AuNetworkImpl {
  explicit CnnLstmImpl(const ModelSpec& spec) : AuNetworkImpl(spec) {
    formant = register_module("formant", formant_network(kKarrasFormantChannels));
    // Linear last layer: see the note on activations in network.h. Last layer first: see
    // output_head.
    const nn::Conv2d to_one(nn::Conv2dOptions(64, 1, 1));
    const nn::Conv2d to_64(nn::Conv2dOptions(128, 64, 1));
    const nn::Conv2d to_128(nn::Conv2dOptions(256, 128, 1));
    bottleneck = register_module("bottleneck", nn::Sequential(to_128, nn::ReLU(), to_64, nn::ReLU(), to_one));
    lstm = register_module("lstm", nn::LSTM(nn::LSTMOptions(1, 256).batch_first(true)));
    head = register_module("head", output_head(256, 128, au_count()));
  }
  torch::Tensor forward(torch::Tensor windows) override {
    return window_stage(to_frame_major(bottleneck->forward(formant->forward(windows))));
  }
  std::int64_t frame_channels() const override { return 1; }
  torch::Tensor frame_stage(torch::Tensor frames) override {
    return pointwise(bottleneck, per_frame(formant, frames));
  }
  torch::Tensor window_stage(torch::Tensor frame_outputs) override {
    return head->forward(last_step(lstm, frame_outputs));
  }
  nn::Sequential formant{nullptr}, bottleneck{nullptr};
  nn::LSTM lstm{nullptr};
  nn::Sequential head{nullptr};
};

// --- CNN-BiLSTM (ours) --------------------------------------------------------------------
// Why: the measurements show a plain LSTM on the coefficients beating the paper's
// CNN-LSTM, whose one-channel bottleneck throws away almost everything the formant network
// found. So: a formant network kept narrow (32-48-64-64-64 channels: 32 coefficients do not
// need 256 maps, and it costs ~6x less than Karras's, which matters when training on two
// cores), a 1x1 layer to 32 channels per frame (the LSTM sees 32 learned features instead of
// one), and a bidirectional LSTM read at the window's centre: the target frame sits in the
// middle of the window, so the forward direction summarizes the 260 ms before it and the
// backward direction the 260 ms after it, instead of one direction having to carry the
// centre frame's information across half the window to the last step.
const std::vector<std::int64_t> kNarrowFormantChannels{32, 48, 64, 64, 64};
constexpr std::int64_t kBiLstmFrameChannels = 32;
constexpr std::int64_t kBiLstmHidden = 128;

// The frame stage our networks share: the narrow formant network, then a 1x1 convolution
// to kBiLstmFrameChannels features per audio frame (registered first, as "formant" and
// "projection", so the model file's tensor order starts with them).
struct NarrowFrameStage : AuNetworkImpl {
  explicit NarrowFrameStage(const ModelSpec& spec) : AuNetworkImpl(spec) {
    formant = register_module("formant", formant_network(kNarrowFormantChannels));
    projection = register_module(
        "projection", nn::Sequential(nn::Conv2d(nn::Conv2dOptions(kNarrowFormantChannels.back(),
                                                                  kBiLstmFrameChannels, 1)),
                                     nn::ReLU()));
  }
  torch::Tensor forward(torch::Tensor windows) override {
    return window_stage(to_frame_major(projection->forward(formant->forward(windows))));
  }
  std::int64_t frame_channels() const override { return kBiLstmFrameChannels; }
  torch::Tensor frame_stage(torch::Tensor frames) override {
    return pointwise(projection, per_frame(formant, frames));
  }
  nn::Sequential formant{nullptr}, projection{nullptr};
};

struct CnnBiLstmImpl final : NarrowFrameStage {
  explicit CnnBiLstmImpl(const ModelSpec& spec) : NarrowFrameStage(spec) {
    lstm = register_module("lstm", nn::LSTM(nn::LSTMOptions(kBiLstmFrameChannels, kBiLstmHidden)
                                                .batch_first(true)
                                                .bidirectional(true)));
    head = register_module("head", output_head(2 * kBiLstmHidden, 128, au_count()));
  }
  torch::Tensor window_stage(torch::Tensor frame_outputs) override {
    const torch::Tensor out = lstm_outputs(lstm, frame_outputs);  // [B, T, 2H]
    const std::int64_t centre = out.size(1) / 2;
    // Forward direction after the first half of the window, backward direction after the
    // second half (read from the end): each has seen exactly one half.
    const torch::Tensor before = out.select(1, centre - 1).narrow(1, 0, kBiLstmHidden);
    const torch::Tensor after = out.select(1, centre).narrow(1, kBiLstmHidden, kBiLstmHidden);
    return head->forward(torch::cat({before, after}, 1));
  }
  nn::LSTM lstm{nullptr};
  nn::Sequential head{nullptr};
};

// --- CNN-BiLSTM-seq (ours) ----------------------------------------------------------------
// Why: a window network recomputes its LSTM over the ~65 frames of every output frame's
// window (each audio frame is read ~16 times at 30 fps), and sees 520 ms at most. Here the
// same narrow frame stage feeds a temporal convolution (5 frames, 40 ms) and a two-layer
// bidirectional LSTM that runs ONCE over the whole utterance, with an output per audio frame
// (8 ms); the label frame's value is interpolated between the two nearest ones. Training an
// epoch costs ~15x less, and every output sees the whole utterance: where the smile rises
// is a matter of the whole sentence, not of half a second around the frame.
constexpr std::int64_t kSeqConvChannels = 64;
constexpr double kSeqDropout = 0.25;

struct CnnBiLstmSeqImpl final : NarrowFrameStage {
  explicit CnnBiLstmSeqImpl(const ModelSpec& spec) : NarrowFrameStage(spec) {
    temporal = register_module(
        "temporal", nn::Conv1d(nn::Conv1dOptions(kBiLstmFrameChannels, kSeqConvChannels, 5).padding(2)));
    lstm = register_module("lstm", nn::LSTM(nn::LSTMOptions(kSeqConvChannels, kBiLstmHidden)
                                                .num_layers(2)
                                                .dropout(kSeqDropout)
                                                .batch_first(true)
                                                .bidirectional(true)));
    dropout = register_module("dropout", nn::Dropout(kSeqDropout));
    head = register_module("head", output_head(2 * kBiLstmHidden, 128, au_count()));
  }
  // A window's centre lies halfway between its frames T/2 - 1 and T/2.
  torch::Tensor window_stage(torch::Tensor frame_outputs) override {
    const torch::Tensor out = sequence_stage(frame_outputs);
    const std::int64_t centre = out.size(1) / 2;
    return 0.5 * (out.select(1, centre - 1) + out.select(1, centre));
  }
  bool reads_sequences() const override { return true; }
  torch::Tensor sequence_stage(torch::Tensor frame_outputs) override {
    const torch::Tensor local = torch::relu(temporal->forward(frame_outputs.transpose(1, 2))).transpose(1, 2);
    const torch::Tensor out = lstm_outputs(lstm, local);  // [B, N, 2H]
    return head->forward(dropout->forward(out));
  }
  nn::Conv1d temporal{nullptr};
  nn::LSTM lstm{nullptr};
  nn::Dropout dropout{nullptr};
  nn::Sequential head{nullptr};
};

}  // namespace

torch::Tensor AuNetworkImpl::sequence_stage(torch::Tensor) {
  throw std::logic_error("the " + to_string(spec_.arch) + " network reads windows, not sequences");
}

std::string to_string(Architecture arch) {
  switch (arch) {
    case Architecture::cnn: return "cnn";
    case Architecture::lstm: return "lstm";
    case Architecture::cnn_lstm: return "cnn-lstm";
    case Architecture::cnn_bilstm: return "cnn-bilstm";
    case Architecture::cnn_bilstm_seq: return "cnn-bilstm-seq";
  }
  return "unknown";
}

std::vector<Architecture> all_architectures() {
  return {Architecture::cnn, Architecture::lstm, Architecture::cnn_lstm, Architecture::cnn_bilstm,
          Architecture::cnn_bilstm_seq};
}

Architecture parse_architecture(const std::string& name) {
  std::string accepted;
  for (const Architecture arch : all_architectures()) {
    if (name == to_string(arch)) return arch;
    accepted += (accepted.empty() ? "" : ", ") + to_string(arch);
  }
  throw UsageError("unknown architecture \"" + name + "\" (expected one of " + accepted + ")");
}

void validate(const ModelSpec& spec) {
  spec.features.validate();
  if (spec.aus.empty()) throw UsageError("a model needs at least one AU to predict");
  if (spec.aus.size() > kMaxAus)
    throw UsageError(std::to_string(spec.aus.size()) + " AUs are more than a model predicts (at most " +
                     std::to_string(kMaxAus) + "; OpenFace measures 17)");
  for (const auto& au : spec.aus)
    if (au.empty()) throw UsageError("an AU name is empty");
  if (spec.arch != Architecture::lstm && spec.features.coefficients != 32)
    throw UsageError("the " + to_string(spec.arch) + " architecture needs 32 autocorrelation coefficients, not " +
                     std::to_string(spec.features.coefficients));
}

std::shared_ptr<AuNetworkImpl> make_network(const ModelSpec& spec) {
  validate(spec);
  switch (spec.arch) {
    case Architecture::cnn: return std::make_shared<CnnImpl>(spec);
    case Architecture::lstm: return std::make_shared<LstmImpl>(spec);
    case Architecture::cnn_lstm: return std::make_shared<CnnLstmImpl>(spec);
    case Architecture::cnn_bilstm: return std::make_shared<CnnBiLstmImpl>(spec);
    case Architecture::cnn_bilstm_seq: return std::make_shared<CnnBiLstmSeqImpl>(spec);
  }
  throw UsageError("unknown architecture");
}

}  // namespace voiceface::model
