// The trainer on real data: the loss goes down, the same seed gives the same curve, a
// resumed run continues the uninterrupted one, and the files it writes say what they must.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#include "common/error.h"
#include "model/model_file.h"
#include "support/test_support.h"
#include "train/batch.h"
#include "train/dataset.h"
#include "train/losses.h"
#include "train/trainer.h"
#include "train/validation.h"

namespace voiceface::train {
namespace {
namespace fs = std::filesystem;
using voiceface::testing::ScratchDir;

// Actors 1 and 2 to train on, 17 to validate on: the fixture's 6 real takes, loaded once.
const Dataset& small_data() {
  static const Dataset data = [] {
    const std::vector<TakeSource> all = find_ravdess_takes(voiceface::testing::ravdess_dir());
    std::vector<TakeSource> some = select_actors(all, {1, 2, 17}, true);
    NullProgress quiet;
    return load_dataset(some, {"AU06", "AU12"}, features::FeatureConfig{}, quiet);
  }();
  return data;
}

TrainOptions small_options(const ScratchDir& dir, const std::string& name) {
  TrainOptions options;
  options.data = voiceface::testing::ravdess_dir();
  options.arch = model::Architecture::cnn;
  options.aus = {"AU06", "AU12"};
  options.val_actors = {17};
  options.epochs = 2;
  options.max_batches_per_epoch = 4;
  options.threads = 1;
  options.seed = 7;
  options.output = dir / (name + ".vfm");
  options.log_csv = dir / (name + ".csv");
  options.commit = "0123456789abcdef0123456789abcdef01234567";
  options.command_line = "voiceface train --test";
  return options;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Training, AFewStepsOnRealDataLowerTheLoss) {
  at::set_num_threads(1);
  const Dataset& data = small_data();
  const std::vector<std::size_t> train = take_indices(data, {17}, false);
  const AuStatistics stats = au_statistics(data, train);
  features::FeatureConfig config;
  torch::manual_seed(11);
  auto network = model::make_network({model::Architecture::cnn, config, data.aus});
  BatchAssembler assembler(data, config, stats.mean, stats.stddev);
  // Two minibatches of real training pairs, fitted for 30 Adam steps: the loss on them
  // must fall well below where it started.
  std::vector<FrameRef> pairs = valid_pairs(data, train);
  std::mt19937 rng(1);
  std::shuffle(pairs.begin(), pairs.end(), rng);
  const BatchAssembler::Batch batches[2] = {assembler.assemble_pairs(pairs.data(), 32),
                                            assembler.assemble_pairs(pairs.data() + 32, 32)};
  const auto terms_on_batches = [&] {
    torch::NoGradGuard no_grad;
    std::pair<double, double> sum{0, 0};
    for (const auto& batch : batches) {
      const LossTerms terms = pair_loss_terms(BatchAssembler::predict(*network, batch), batch.targets);
      sum.first += terms.position.item<double>();
      sum.second += terms.motion.item<double>();
    }
    return sum;
  };
  const auto before = terms_on_batches();
  torch::optim::Adam adam(network->parameters(), torch::optim::AdamOptions(1e-3));
  RunningTermNormalizer normalizer;
  for (int step = 0; step < 30; ++step) {
    const auto& batch = batches[step % 2];
    adam.zero_grad();
    normalizer.combine(pair_loss_terms(BatchAssembler::predict(*network, batch), batch.targets)).backward();
    adam.step();
  }
  const auto after = terms_on_batches();
  // The objective weighs each term by its own size (losses.h): measured the same way,
  // relative to where each started, it must fall well below 1 + 1.
  const double relative = after.first / before.first + after.second / before.second;
  EXPECT_LT(relative, 1.6) << "P " << before.first << " -> " << after.first << ", M " << before.second << " -> "
                           << after.second;
  EXPECT_LT(after.first, before.first);
}

TEST(Training, SequenceNetworkLearnsFromWholeTakes) {
  at::set_num_threads(1);
  const Dataset& data = small_data();
  const std::vector<std::size_t> train = take_indices(data, {17}, false);
  const AuStatistics stats = au_statistics(data, train);
  features::FeatureConfig config;
  torch::manual_seed(12);
  auto network = model::make_network({model::Architecture::cnn_bilstm_seq, config, data.aus});
  BatchAssembler assembler(data, config, stats.mean, stats.stddev);
  const std::vector<std::size_t> batch_takes(train.begin(), train.begin() + 2);  // actor 1's two takes
  const BatchAssembler::SequenceBatch batch = assembler.assemble_takes(batch_takes.data(), batch_takes.size());
  const auto terms_now = [&] {
    torch::NoGradGuard no_grad;
    network->eval();
    const LossTerms terms = pair_loss_terms(BatchAssembler::predict(*network, batch), batch.targets);
    network->train();
    return std::pair{terms.position.item<double>(), terms.motion.item<double>()};
  };
  const auto before = terms_now();
  torch::optim::Adam adam(network->parameters(), torch::optim::AdamOptions(1e-3));
  RunningTermNormalizer normalizer;
  for (int step = 0; step < 30; ++step) {
    adam.zero_grad();
    normalizer.combine(pair_loss_terms(BatchAssembler::predict(*network, batch), batch.targets)).backward();
    adam.step();
  }
  const auto after = terms_now();
  // Dropout makes its steps noisier than the CNN's: 30 of them must take a tenth off the
  // position term without raising the motion term.
  EXPECT_LT(after.first, 0.9 * before.first) << "P " << before.first << " -> " << after.first;
  EXPECT_LT(after.second, before.second) << "M " << before.second << " -> " << after.second;

  // And through the trainer: an epoch of whole takes, validated, saved, loadable.
  ScratchDir dir;
  TrainOptions options = small_options(dir, "seq");
  options.arch = model::Architecture::cnn_bilstm_seq;
  options.batch_takes = 3;
  options.epochs = 1;
  NullProgress quiet;
  const TrainResult result = train_model(options, data, quiet);
  ASSERT_EQ(result.epochs.size(), 1u);
  EXPECT_TRUE(std::isfinite(result.epochs[0].val_position));
  EXPECT_EQ(model::load_model(options.output).spec.arch, model::Architecture::cnn_bilstm_seq);
}

TEST(Training, SameSeedSameCurveAndFilesSayWhatTheyHold) {
  ScratchDir dir;
  NullProgress quiet;
  const TrainResult a = train_model(small_options(dir, "a"), small_data(), quiet);
  const TrainResult b = train_model(small_options(dir, "b"), small_data(), quiet);
  ASSERT_EQ(a.epochs.size(), 2u);
  ASSERT_EQ(b.epochs.size(), 2u);
  for (std::size_t e = 0; e < 2; ++e) {
    EXPECT_EQ(a.epochs[e].train_position, b.epochs[e].train_position);
    EXPECT_EQ(a.epochs[e].train_motion, b.epochs[e].train_motion);
    EXPECT_EQ(a.epochs[e].val_position, b.epochs[e].val_position);
    EXPECT_EQ(a.epochs[e].val_motion, b.epochs[e].val_motion);
  }
  TrainOptions other = small_options(dir, "c");
  other.seed = 8;
  const TrainResult c = train_model(other, small_data(), quiet);
  EXPECT_NE(a.epochs[0].train_position, c.epochs[0].train_position);

  // The log: a header and one row per epoch.
  const std::string log = slurp(dir / "a.csv");
  EXPECT_EQ(log.rfind(epoch_csv_header() + "\n", 0), 0u);
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 3);

  // The best model: normalization from the training actors only, provenance, metrics.
  const model::Model best = model::load_model(dir / "a.vfm");
  const AuStatistics stats = au_statistics(small_data(), take_indices(small_data(), {17}, false));
  EXPECT_EQ(best.targets.mean, stats.mean);
  EXPECT_EQ(best.targets.stddev, stats.stddev);
  EXPECT_EQ(best.spec.arch, model::Architecture::cnn);
  EXPECT_EQ(best.info["training"]["commit"], "0123456789abcdef0123456789abcdef01234567");
  EXPECT_EQ(best.info["training"]["command"], "voiceface train --test");
  EXPECT_EQ(best.info["data"]["train_actors"], (std::vector<int>{1, 2}));
  EXPECT_EQ(best.info["data"]["validation_actors"], (std::vector<int>{17}));
  EXPECT_EQ(best.info["validation"]["epoch"].get<int>(), a.best_epoch);
  EXPECT_TRUE(best.info["validation"]["per_au"]["AU12"]["ccc"].is_number() ||
              best.info["validation"]["per_au"]["AU12"]["ccc"].is_null());
  EXPECT_NE(best.info["licence"].get<std::string>().find("CC BY-NC-SA 4.0"), std::string::npos);
  const double best_score = a.epochs[static_cast<std::size_t>(a.best_epoch - 1)].score;
  for (const EpochRecord& r : a.epochs) EXPECT_GE(r.score, best_score);
  EXPECT_TRUE(fs::exists(a.checkpoint_path));
  EXPECT_TRUE(fs::exists(a.checkpoint_path.string() + ".adam"));

  // Outputs are not replaced unless asked.
  EXPECT_THROW(train_model(small_options(dir, "a"), small_data(), quiet), OutputError);
}

TEST(Training, ResumedRunContinuesTheUninterruptedOne) {
  ScratchDir dir;
  NullProgress quiet;
  TrainOptions whole = small_options(dir, "whole");
  whole.epochs = 3;
  whole.max_batches_per_epoch = 3;
  const TrainResult straight = train_model(whole, small_data(), quiet);

  TrainOptions first = small_options(dir, "part");
  first.epochs = 2;
  first.max_batches_per_epoch = 3;
  const TrainResult part = train_model(first, small_data(), quiet);
  TrainOptions rest = first;
  rest.epochs = 3;
  rest.resume = part.checkpoint_path;
  const TrainResult resumed = train_model(rest, small_data(), quiet);
  EXPECT_TRUE(resumed.optimizer_restored);
  ASSERT_EQ(resumed.epochs.size(), 3u);
  for (std::size_t e = 0; e < 3; ++e) {
    EXPECT_FLOAT_EQ(resumed.epochs[e].train_position, straight.epochs[e].train_position) << "epoch " << e + 1;
    EXPECT_FLOAT_EQ(resumed.epochs[e].val_motion, straight.epochs[e].val_motion) << "epoch " << e + 1;
  }
  // The log of the resumed run holds all three epochs.
  const std::string log = slurp(dir / "part.csv");
  EXPECT_EQ(std::count(log.begin(), log.end(), '\n'), 4);

  // A checkpoint of another architecture cannot be resumed as this one.
  TrainOptions wrong = rest;
  wrong.arch = model::Architecture::lstm;
  EXPECT_THROW(train_model(wrong, small_data(), quiet), UsageError);
}

TEST(Training, RejectsSplitsThatCannotWork) {
  ScratchDir dir;
  NullProgress quiet;
  TrainOptions options = small_options(dir, "x");
  options.val_actors = {5};  // not in the data
  EXPECT_THROW(train_model(options, small_data(), quiet), UsageError);
  options.val_actors = {1, 2, 17};  // nobody left to train on
  EXPECT_THROW(train_model(options, small_data(), quiet), UsageError);
  options.val_actors = {17};
  options.train_actors = {1, 17};
  EXPECT_THROW(train_model(options, small_data(), quiet), UsageError);
}

TEST(Training, FindsTheCommitOfTheWorkTree) {
  const std::string commit = find_git_commit(voiceface::testing::source_dir());
  // The repository has commits; the value is a 40-digit hash.
  ASSERT_EQ(commit.size(), 40u) << commit;
  EXPECT_EQ(commit.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_TRUE(find_git_commit(fs::temp_directory_path()).empty());
}

}  // namespace
}  // namespace voiceface::train
