// The networks: shapes per architecture and window, every layer registered and used, and
// the per-frame split giving the same outputs as the paper's windowed layers.
#include "model/network.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace voiceface::model {

// Readable parameter values in test names and failure messages.
void PrintTo(Architecture arch, std::ostream* os) { *os << to_string(arch); }

namespace {

ModelSpec spec_for(Architecture arch, int window_ms, std::vector<std::string> aus = {"AU06", "AU12"}) {
  ModelSpec spec;
  spec.arch = arch;
  spec.features.window_ms = window_ms;
  spec.aus = std::move(aus);
  return spec;
}

// Parameter counts straight from the layer tables (weights + biases).
struct Count {
  std::int64_t tensors = 0, scalars = 0;
  void conv(std::int64_t in, std::int64_t out, std::int64_t kh, std::int64_t kw) {
    tensors += 2;
    scalars += out * in * kh * kw + out;
  }
  void linear(std::int64_t in, std::int64_t out) {
    tensors += 2;
    scalars += out * in + out;
  }
  void lstm(std::int64_t in, std::int64_t hidden, int directions = 1) {
    tensors += 4 * directions;  // w_ih, w_hh, b_ih, b_hh
    scalars += directions * (4 * hidden * (in + hidden) + 8 * hidden);
  }
  void formant(const std::vector<std::int64_t>& channels) {
    std::int64_t in = 1;
    for (std::size_t i = 0; i < channels.size(); ++i) {
      conv(in, channels[i], 1, i + 1 == channels.size() ? 2 : 3);
      in = channels[i];
    }
  }
};

Count expected(Architecture arch, int window_ms, std::int64_t aus) {
  Count c;
  const std::vector<std::int64_t> karras{72, 108, 162, 243, 256};
  switch (arch) {
    case Architecture::cnn:
      c.formant(karras);
      for (int i = 0; i < (window_ms == 520 ? 4 : 5); ++i) c.conv(256, 256, 3, 1);
      c.conv(256, 256, 4, 1);
      c.linear(256, 150);
      c.linear(150, aus);
      break;
    case Architecture::lstm:
      c.lstm(32, 256);
      c.linear(256, 128);
      c.linear(128, aus);
      break;
    case Architecture::cnn_lstm:
      c.formant(karras);
      c.conv(256, 128, 1, 1);
      c.conv(128, 64, 1, 1);
      c.conv(64, 1, 1, 1);
      c.lstm(1, 256);
      c.linear(256, 128);
      c.linear(128, aus);
      break;
    case Architecture::cnn_bilstm:
      c.formant({32, 48, 64, 64, 64});
      c.conv(64, 32, 1, 1);
      c.lstm(32, 128, 2);
      c.linear(256, 128);
      c.linear(128, aus);
      break;
    case Architecture::cnn_bilstm_seq:
      c.formant({32, 48, 64, 64, 64});
      c.conv(64, 32, 1, 1);
      c.conv(32, 64, 5, 1);  // the temporal convolution
      c.lstm(64, 128, 2);    // two bidirectional layers
      c.lstm(256, 128, 2);
      c.linear(256, 128);
      c.linear(128, aus);
      break;
  }
  return c;
}

class EveryNetwork : public ::testing::TestWithParam<std::tuple<Architecture, int>> {};

TEST_P(EveryNetwork, OutputShape) {
  const auto [arch, window_ms] = GetParam();
  torch::manual_seed(1);
  for (const std::vector<std::string>& aus :
       {std::vector<std::string>{"AU06", "AU12"}, std::vector<std::string>{"AU06", "AU12", "AU25", "AU26"}}) {
    const auto net = make_network(spec_for(arch, window_ms, aus));
    const std::int64_t T = window_ms == 520 ? 64 : 128;
    EXPECT_EQ(net->window_frames(), T);
    const auto y = net->forward(torch::randn({3, 1, T, 32}));
    EXPECT_EQ(y.sizes().vec(), (std::vector<std::int64_t>{3, static_cast<std::int64_t>(aus.size())}));
    EXPECT_TRUE(torch::isfinite(y).all().item<bool>());
  }
}

TEST_P(EveryNetwork, EveryLayerIsRegistered) {
  const auto [arch, window_ms] = GetParam();
  const auto net = make_network(spec_for(arch, window_ms, {"AU06", "AU12", "AU25"}));
  const Count want = expected(arch, window_ms, 3);
  std::int64_t tensors = 0, scalars = 0;
  for (const auto& p : net->named_parameters(true)) {
    ++tensors;
    scalars += p.value().numel();
  }
  EXPECT_EQ(tensors, want.tensors);
  EXPECT_EQ(scalars, want.scalars);
  EXPECT_EQ(net->parameters().size(), static_cast<std::size_t>(want.tensors));
}

TEST_P(EveryNetwork, EveryParameterGetsAGradient) {
  const auto [arch, window_ms] = GetParam();
  torch::manual_seed(2);
  const auto net = make_network(spec_for(arch, window_ms));
  const std::int64_t T = net->window_frames();
  // Features as the extractor makes them: lag 0 in [0, 1.2], lags in [-1, 1].
  const auto x = torch::rand({8, 1, T, 32}) * 2 - 1;
  net->forward(x).pow(2).sum().backward();
  for (const auto& p : net->named_parameters(true)) {
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
    EXPECT_GT(p.value().grad().abs().sum().item<double>(), 0.0) << p.key();
  }
}

TEST_P(EveryNetwork, FrameStageThenWindowStageEqualsForward) {
  const auto [arch, window_ms] = GetParam();
  torch::manual_seed(3);
  const auto net = make_network(spec_for(arch, window_ms));
  net->eval();
  torch::NoGradGuard no_grad;
  const std::int64_t T = net->window_frames(), B = 5;
  const auto windows = torch::rand({B, 1, T, 32}) * 2 - 1;
  const auto plain = net->forward(windows);
  const auto per_frame = net->frame_stage(windows.reshape({B * T, 32}));
  ASSERT_EQ(per_frame.sizes().vec(), (std::vector<std::int64_t>{B * T, net->frame_channels()}));
  const auto split = net->window_stage(per_frame.reshape({B, T, net->frame_channels()}));
  ASSERT_EQ(split.sizes(), plain.sizes());
  EXPECT_TRUE(torch::allclose(split, plain, 1e-4, 1e-5))
      << "max difference " << (split - plain).abs().max().item<float>();
  // And the frame stage really is per frame: a frame's output does not depend on its
  // neighbours.
  auto shuffled = windows.reshape({B * T, 32}).flip({0});
  EXPECT_TRUE(torch::allclose(net->frame_stage(shuffled).flip({0}), per_frame, 1e-5, 1e-6));
}

INSTANTIATE_TEST_SUITE_P(AllArchitectures, EveryNetwork,
                         ::testing::Combine(::testing::ValuesIn(all_architectures()),
                                            ::testing::Values(520, 1040)),
                         [](const auto& param_info) {
                           std::string name = to_string(std::get<0>(param_info.param));
                           for (auto& ch : name)
                             if (ch == '-') ch = '_';
                           return name + "_" + std::to_string(std::get<1>(param_info.param));
                         });

TEST(SequenceNetwork, GivesAValuePerAudioFrameFromTheWholeUtterance) {
  torch::manual_seed(4);
  const auto net = make_network(spec_for(Architecture::cnn_bilstm_seq, 520, {"AU06", "AU12", "AU25"}));
  ASSERT_TRUE(net->reads_sequences());
  net->eval();
  torch::NoGradGuard no_grad;
  // An untrained LSTM forgets within a few dozen frames (forget gates near 0.5), so that a
  // change 175 frames away reaches the first frame only as float rounding. Forget gates
  // held open, as a trained network can hold them, carry it the whole way.
  for (auto& parameter : net->named_parameters())
    if (parameter.key().find("lstm") != std::string::npos && parameter.key().find("bias") != std::string::npos)
      parameter.value().chunk(4, 0)[1].fill_(8.0f);  // gate order i, f, g, o
  const std::int64_t N = 300;
  const auto frames = torch::rand({2 * N, 32}) * 2 - 1;
  const auto out = net->sequence_stage(net->frame_stage(frames).view({2, N, net->frame_channels()}));
  ASSERT_EQ(out.sizes().vec(), (std::vector<std::int64_t>{2, N, 3}));
  // Changing the last second of the utterance changes the output at its start: the
  // context is the whole utterance, not a window.
  auto changed = frames.clone();
  changed.narrow(0, N - 125, 125).uniform_(-1, 1);
  const auto out2 = net->sequence_stage(net->frame_stage(changed).view({2, N, net->frame_channels()}));
  EXPECT_GT((out2[0][0] - out[0][0]).abs().max().item<float>(), 1e-4f);
  // Rows of the batch do not mix.
  EXPECT_TRUE(torch::allclose(out2[1], out[1]));
}

TEST(SequenceNetwork, WindowNetworksRefuseSequences) {
  for (const Architecture arch : all_architectures()) {
    const auto net = make_network(spec_for(arch, 520));
    if (net->reads_sequences()) continue;
    EXPECT_THROW(net->sequence_stage(torch::zeros({1, 10, net->frame_channels()})), std::logic_error) << to_string(arch);
  }
}

TEST(Architecture, NamesRoundTrip) {
  for (const Architecture arch : all_architectures()) EXPECT_EQ(parse_architecture(to_string(arch)), arch);
  EXPECT_EQ(parse_architecture("cnn-lstm"), Architecture::cnn_lstm);
  try {
    parse_architecture("transformer");
    FAIL() << "no exception";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("cnn-bilstm"), std::string::npos) << e.what();
  }
}

TEST(Architecture, InvalidSpecsAreRefused) {
  EXPECT_THROW(make_network(spec_for(Architecture::cnn, 520, {})), UsageError);
  EXPECT_THROW(make_network(spec_for(Architecture::cnn, 700)), UsageError);
  ModelSpec odd = spec_for(Architecture::cnn_lstm, 520);
  odd.features.coefficients = 24;
  EXPECT_THROW(make_network(odd), UsageError);
  odd.arch = Architecture::lstm;  // the LSTM reads any K
  const auto net = make_network(odd);
  EXPECT_EQ(net->forward(torch::zeros({1, 1, 64, 24})).size(1), 2);
}

}  // namespace
}  // namespace voiceface::model
