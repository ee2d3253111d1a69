// The written-out LSTM against torch::nn::LSTM itself: the same outputs and the same
// gradients, for the input and every parameter, in every shape the networks use.
#include "model/lstm.h"

#include <gtest/gtest.h>

namespace voiceface::model {
namespace {

namespace nn = torch::nn;

struct Shape {
  std::int64_t input, hidden, layers;
  bool bidirectional;
  std::int64_t batch, steps;
};

void PrintTo(const Shape& s, std::ostream* os) {
  *os << s.input << "->" << s.hidden << " x" << s.layers << (s.bidirectional ? " bi" : "") << " B" << s.batch
      << " T" << s.steps;
}

class AgainstTorch : public ::testing::TestWithParam<Shape> {};

TEST_P(AgainstTorch, SameOutputsAndGradients) {
  const Shape s = GetParam();
  torch::manual_seed(7);
  nn::LSTM lstm(nn::LSTMOptions(s.input, s.hidden).num_layers(s.layers).bidirectional(s.bidirectional).batch_first(true));
  // Biases and weights beyond the default init's +-1/sqrt(H), so that gates saturate in
  // places and the cell state carries far: every term of the backward pass matters.
  {
    torch::NoGradGuard no_grad;
    for (auto& p : lstm->parameters()) p.uniform_(-0.6, 0.6);
  }
  const torch::Tensor input = torch::randn({s.batch, s.steps, s.input}).requires_grad_(true);
  // A weight per output, so that every step's gradient differs.
  const auto directions = s.bidirectional ? 2 : 1;
  const torch::Tensor upstream = torch::randn({s.batch, s.steps, s.hidden * directions});

  const auto gradients = [&](const torch::Tensor& out) {
    lstm->zero_grad();
    if (input.grad().defined()) input.grad().zero_();
    (out * upstream).sum().backward();
    std::vector<torch::Tensor> grads{input.grad().clone()};
    for (const auto& p : lstm->parameters()) grads.push_back(p.grad().clone());
    return grads;
  };
  const torch::Tensor expected = std::get<0>(lstm->forward(input));
  const auto expected_grads = gradients(expected);
  const torch::Tensor ours = lstm_outputs(lstm, input);
  const auto our_grads = gradients(ours);

  ASSERT_EQ(ours.sizes(), expected.sizes());
  EXPECT_TRUE(torch::allclose(ours, expected, 1e-5, 1e-6)) << (ours - expected).abs().max().item<float>();
  const auto names = lstm->named_parameters().keys();
  ASSERT_EQ(our_grads.size(), expected_grads.size());
  for (std::size_t i = 0; i < our_grads.size(); ++i) {
    const std::string what = i == 0 ? "input" : names[i - 1];
    EXPECT_TRUE(torch::allclose(our_grads[i], expected_grads[i], 1e-4, 1e-5))
        << what << ": max difference " << (our_grads[i] - expected_grads[i]).abs().max().item<float>() << " of "
        << expected_grads[i].abs().max().item<float>();
  }
}

// The paper's CNN-LSTM (1 -> 256 over a 1040 ms window, shortened), the LSTM network
// (32 coefficients), our CNN-BiLSTM (bidirectional) and CNN-BiLSTM-seq (two layers), and
// the one-step and one-row edge cases.
INSTANTIATE_TEST_SUITE_P(Shapes, AgainstTorch,
                         ::testing::Values(Shape{1, 32, 1, false, 6, 20}, Shape{32, 24, 1, false, 5, 13},
                                           Shape{8, 16, 1, true, 4, 11}, Shape{12, 16, 2, true, 3, 17},
                                           Shape{3, 8, 1, false, 1, 1}, Shape{3, 8, 2, true, 2, 1},
                                           // Above lstm.cpp's small-batch path: the BLAS's product.
                                           Shape{4, 16, 1, true, 40, 7}));

TEST(LstmOutputs, DropoutBetweenLayersOnlyWhileTraining) {
  torch::manual_seed(3);
  nn::LSTM lstm(nn::LSTMOptions(4, 8).num_layers(2).dropout(0.5).batch_first(true));
  const torch::Tensor input = torch::randn({2, 9, 4});
  lstm->eval();
  const torch::Tensor a = lstm_outputs(lstm, input);
  EXPECT_TRUE(torch::allclose(a, std::get<0>(lstm->forward(input)), 1e-5, 1e-6));
  EXPECT_TRUE(torch::equal(a, lstm_outputs(lstm, input)));
  lstm->train();
  EXPECT_FALSE(torch::allclose(lstm_outputs(lstm, input), a, 1e-3, 1e-3));
}

}  // namespace
}  // namespace voiceface::model
