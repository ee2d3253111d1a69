// Karras's loss terms on tensors with a known answer, the running-average normalization,
// and the fast batch path (distinct frames -> frame stage -> gather -> window stage) against
// the networks' plain forward() on real windows.
#include <gtest/gtest.h>

#include <cmath>

#include "model/network.h"
#include "model/predictor.h"
#include "support/test_support.h"
#include "train/batch.h"
#include "train/dataset.h"
#include "train/losses.h"

namespace voiceface::train {
namespace {

TEST(Losses, PositionAndMotionTermsByHand) {
  // Two pairs, two AUs. Rows 0-1: first frames, rows 2-3: the next frames.
  const torch::Tensor target = torch::tensor({{0.f, 0.f}, {1.f, 1.f}, {1.f, 0.f}, {1.f, 2.f}});
  const torch::Tensor predicted = torch::tensor({{1.f, 0.f}, {1.f, 1.f}, {1.f, 1.f}, {0.f, 2.f}});
  const LossTerms terms = pair_loss_terms(predicted, target);
  // Errors per row: (1,0), (0,0), (0,1), (-1,0). P = mean over rows of 1/2 |e|^2 = (0.5+0+0.5+0.5)/4.
  EXPECT_NEAR(terms.position.item<double>(), 1.5 / 4, 1e-7);
  // Motion errors: pair 0: (0,1)-(1,0) = (-1,1) -> 1/2*2 = 1; pair 1: (-1,0)-(0,0) -> 0.5.
  EXPECT_NEAR(terms.motion.item<double>(), 1.5 / 2, 1e-7);
  // A constant offset on every frame costs position but no motion.
  const LossTerms offset = pair_loss_terms(target + 0.5, target);
  EXPECT_NEAR(offset.position.item<double>(), 0.25, 1e-7);
  EXPECT_NEAR(offset.motion.item<double>(), 0.0, 1e-7);
  EXPECT_THROW(pair_loss_terms(torch::zeros({3, 2}), torch::zeros({3, 2})), std::invalid_argument);
}

TEST(Losses, RunningAverageMakesBothTermsWeighOne) {
  RunningTermNormalizer normalizer;
  // Constant terms of very different sizes: after bias correction the averages equal
  // them exactly, so each normalized term is 1 and the loss 2.
  for (int step = 0; step < 5; ++step) {
    LossTerms terms{torch::tensor(40.0), torch::tensor(0.02)};
    const double loss = normalizer.combine(terms).item<double>();
    EXPECT_NEAR(loss, 2.0, 1e-9);
  }
  EXPECT_NEAR(normalizer.position_scale(), 40.0, 1e-6);
  EXPECT_NEAR(normalizer.motion_scale(), 0.02, 1e-8);  // 0.02 as a float
  // Gradients are scaled by the inverse averages.
  torch::Tensor p = torch::tensor(40.0, torch::requires_grad()), m = torch::tensor(0.02, torch::requires_grad());
  normalizer.combine({p * 1, m * 1}).backward();
  EXPECT_NEAR(p.grad().item<double>(), 1.0 / 40.0, 1e-9);
  EXPECT_NEAR(m.grad().item<double>(), 1.0 / 0.02, 1e-3);
  // State round trip.
  RunningTermNormalizer copy;
  copy.restore(normalizer.state());
  EXPECT_DOUBLE_EQ(copy.position_scale(), normalizer.position_scale());
}

class BatchPath : public ::testing::TestWithParam<std::tuple<model::Architecture, int>> {};

TEST_P(BatchPath, GatheredFrameStageEqualsPlainForward) {
  const auto [arch, window_ms] = GetParam();
  at::set_num_threads(1);
  const std::vector<TakeSource> all = find_ravdess_takes(voiceface::testing::ravdess_dir());
  NullProgress quiet;
  static const Dataset data = load_dataset({all[0], all[1]}, {"AU06", "AU12"}, features::FeatureConfig{}, quiet);
  features::FeatureConfig config;
  config.window_ms = window_ms;
  torch::manual_seed(3);
  auto network = model::make_network({arch, config, {"AU06", "AU12"}});
  network->eval();
  BatchAssembler assembler(data, config, {0.5f, 1.0f}, {2.0f, 0.5f});
  // Pairs at both ends of a take (windows padded past the file) and from the other take.
  const std::uint32_t last = static_cast<std::uint32_t>(data.takes[0].frames() - 2);
  const std::vector<FrameRef> pairs{{0, 0}, {0, 40}, {0, last}, {1, 3}, {1, 60}};
  const BatchAssembler::Batch batch = assembler.assemble_pairs(pairs.data(), pairs.size());
  ASSERT_EQ(batch.windows, 10);
  // Fewer distinct frames than windows x window length: the pairs share frames.
  EXPECT_LT(batch.frames.size(0), 10 * config.window_frames());
  EXPECT_EQ(batch.frames[0].abs().sum().item<float>(), 0.0f);  // the padding row

  std::vector<FrameRef> frames;
  for (const FrameRef& p : pairs) frames.push_back(p);
  for (const FrameRef& p : pairs) frames.push_back({p.take, p.frame + 1});
  torch::NoGradGuard no_grad;
  const torch::Tensor plain = network->forward(assembler.windows(frames.data(), frames.size()));
  const torch::Tensor fast = BatchAssembler::predict(*network, batch);
  ASSERT_EQ(fast.sizes(), plain.sizes());
  EXPECT_LT((fast - plain).abs().max().item<float>(), 1e-4f);

  // Targets normalized with the given statistics, rows in pair order.
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Take& take = data.takes[frames[i].take];
    EXPECT_NEAR(batch.targets[static_cast<long>(i)][0].item<float>(), (take.labels.value(frames[i].frame, 0) - 0.5f) / 2.0f, 1e-6);
    EXPECT_NEAR(batch.targets[static_cast<long>(i)][1].item<float>(), (take.labels.value(frames[i].frame, 1) - 1.0f) / 0.5f, 1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(Architectures, BatchPath,
                         ::testing::Values(std::make_tuple(model::Architecture::cnn, 520),
                                           std::make_tuple(model::Architecture::lstm, 520),
                                           std::make_tuple(model::Architecture::cnn_lstm, 520),
                                           std::make_tuple(model::Architecture::cnn_lstm, 1040),
                                           std::make_tuple(model::Architecture::cnn_bilstm, 1040)));

// A sequence network's minibatch of whole takes gives, for a take read alone, exactly what
// the predictor gives for that take; in a batch, the longest take too (the others get
// extra silence after their margin, as padding).
TEST(BatchPath, SequenceBatchMatchesThePredictor) {
  at::set_num_threads(1);
  const std::vector<TakeSource> all = find_ravdess_takes(voiceface::testing::ravdess_dir());
  NullProgress quiet;
  const Dataset data = load_dataset({all[0], all[1]}, {"AU06", "AU12"}, features::FeatureConfig{}, quiet);
  const features::FeatureConfig config;
  torch::manual_seed(6);
  auto network = model::make_network({model::Architecture::cnn_bilstm_seq, config, {"AU06", "AU12"}});
  network->eval();
  BatchAssembler assembler(data, config, {0.5f, 1.0f}, {2.0f, 0.5f});
  const std::size_t longer = data.takes[0].features.count >= data.takes[1].features.count ? 0 : 1;
  for (const std::vector<std::size_t>& takes : {std::vector<std::size_t>{longer}, std::vector<std::size_t>{1 - longer, longer}}) {
    const BatchAssembler::SequenceBatch batch = assembler.assemble_takes(takes.data(), takes.size());
    torch::NoGradGuard no_grad;
    const torch::Tensor fast = BatchAssembler::predict(*network, batch);
    ASSERT_EQ(fast.size(0), 2 * batch.pairs);
    // Rows of the longer take: the pairs come take by take, so its are the last ones of
    // each half.
    const Take& take = data.takes[longer];
    const std::vector<float> predicted = model::predict_normalized(*network, take.features, take.labels.rate(), take.frames(), 64, quiet);
    std::vector<std::int64_t> firsts;
    for (std::int64_t n = 0; n + 1 < take.frames(); ++n)
      if (take.labels.valid(n) && take.labels.valid(n + 1)) firsts.push_back(n);
    const auto own = static_cast<std::int64_t>(firsts.size());
    ASSERT_GT(own, 10);
    ASSERT_GE(batch.pairs, own);
    for (std::int64_t i = 0; i < own; ++i) {
      for (int side = 0; side < 2; ++side) {
        const std::int64_t row = side * batch.pairs + batch.pairs - own + i;
        const std::int64_t frame = firsts[static_cast<std::size_t>(i)] + side;
        for (std::int64_t a = 0; a < 2; ++a) {
          ASSERT_NEAR(fast[row][a].item<float>(), predicted[static_cast<std::size_t>(frame * 2 + a)], 1e-4);
          const float target = (take.labels.value(frame, static_cast<std::size_t>(a)) - (a == 0 ? 0.5f : 1.0f)) / (a == 0 ? 2.0f : 0.5f);
          ASSERT_NEAR(batch.targets[row][a].item<float>(), target, 1e-6);
        }
      }
    }
  }
}

TEST(BatchPath, GradientsFlowToEveryParameter) {
  const std::vector<TakeSource> all = find_ravdess_takes(voiceface::testing::ravdess_dir());
  NullProgress quiet;
  const Dataset data = load_dataset({all[0]}, {"AU06", "AU12"}, features::FeatureConfig{}, quiet);
  features::FeatureConfig config;
  torch::manual_seed(5);
  auto network = model::make_network({model::Architecture::cnn_lstm, config, {"AU06", "AU12"}});
  BatchAssembler assembler(data, config, {0.f, 0.f}, {1.f, 1.f});
  const std::vector<FrameRef> pairs{{0, 10}, {0, 50}};
  const BatchAssembler::Batch batch = assembler.assemble_pairs(pairs.data(), pairs.size());
  const LossTerms terms = pair_loss_terms(BatchAssembler::predict(*network, batch), batch.targets);
  (terms.position + terms.motion).backward();
  for (const auto& p : network->named_parameters()) {
    ASSERT_TRUE(p.value().grad().defined()) << p.key();
    EXPECT_GT(p.value().grad().abs().sum().item<float>(), 0.0f) << p.key();
  }
}

}  // namespace
}  // namespace voiceface::train
