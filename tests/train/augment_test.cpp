// Training augmentation on real takes: the recipe, the drawn chains, the degraded takes
// (labels retimed with the speed, nothing else moved), the epoch's data, and that an
// augmented run is reproducible and resumable like a clean one.
#include "train/augment.h"

#include <gtest/gtest.h>

#include <map>

#include "common/error.h"
#include "model/model_file.h"
#include "support/test_support.h"
#include "train/trainer.h"

namespace voiceface::train {
namespace {
using voiceface::testing::ScratchDir;

const Dataset& small_data() {
  static const Dataset data = [] {
    const std::vector<TakeSource> all = find_ravdess_takes(voiceface::testing::ravdess_dir());
    NullProgress quiet;
    return load_dataset(select_actors(all, {1, 2, 17}, true), {"AU06", "AU12"}, features::FeatureConfig{}, quiet);
  }();
  return data;
}

TEST(AugmentRecipe, ParsesNoneAllAndFamilies) {
  EXPECT_FALSE(parse_augment_recipe("none").any());
  const AugmentRecipe all = parse_augment_recipe("all");
  EXPECT_TRUE(all.speed && all.reverb && all.noise && all.babble && all.level && all.telephone && all.codec);
  EXPECT_EQ(all.text(), "all");
  const AugmentRecipe some = parse_augment_recipe("noise,reverb");
  EXPECT_TRUE(some.noise && some.reverb);
  EXPECT_FALSE(some.speed || some.babble || some.codec);
  EXPECT_EQ(some.text(), "reverb,noise");
  EXPECT_EQ(AugmentRecipe{}.text(), "none");
  EXPECT_THROW(parse_augment_recipe("noise,thunder"), UsageError);
  EXPECT_THROW(parse_augment_recipe(""), UsageError);
}

TEST(AugmentChains, AreReproducibleAndFollowTheRecipe) {
  const AugmentRecipe all = parse_augment_recipe("all");
  std::map<degrade::Kind, int> seen;
  int empty = 0;
  constexpr int kTakes = 3000;
  for (int take = 0; take < kTakes; ++take) {
    std::mt19937_64 a = augment_generator(1, 5, static_cast<std::size_t>(take));
    std::mt19937_64 b = augment_generator(1, 5, static_cast<std::size_t>(take));
    const std::vector<AugmentStep> chain = draw_chain(all, a), again = draw_chain(all, b);
    ASSERT_EQ(chain.size(), again.size());
    for (std::size_t i = 0; i < chain.size(); ++i) EXPECT_EQ(chain[i].condition.name(), again[i].condition.name());
    if (chain.empty()) ++empty;
    for (const AugmentStep& step : chain) ++seen[step.condition.kind];
  }
  // Clean: a fifth not chosen, plus the chosen ones that drew nothing (0.8 x 0.074).
  EXPECT_NEAR(empty / double(kTakes), 0.2 + 0.8 * 0.7 * 0.7 * 0.4 * 0.7 * 0.9 * 0.85, 0.03);
  for (const degrade::Kind kind :
       {degrade::Kind::speed, degrade::Kind::reverb, degrade::Kind::white_noise, degrade::Kind::pink_noise,
        degrade::Kind::brown_noise, degrade::Kind::babble, degrade::Kind::gain, degrade::Kind::telephone,
        degrade::Kind::mp3, degrade::Kind::opus})
    EXPECT_GT(seen[kind], 20) << static_cast<int>(kind);
  EXPECT_NEAR(seen[degrade::Kind::speed] / double(kTakes), 0.8 * 0.3, 0.03);

  // A family left out is never drawn, and the others draw as before.
  const AugmentRecipe no_codec = parse_augment_recipe("speed,reverb,noise,babble,level,telephone");
  for (int take = 0; take < 500; ++take) {
    std::mt19937_64 a = augment_generator(1, 5, static_cast<std::size_t>(take)), b = a;
    const std::vector<AugmentStep> with = draw_chain(all, a), without = draw_chain(no_codec, b);
    std::vector<std::string> expected;
    for (const AugmentStep& s : with)
      if (s.condition.kind != degrade::Kind::mp3 && s.condition.kind != degrade::Kind::opus)
        expected.push_back(s.condition.name());
    std::vector<std::string> got;
    for (const AugmentStep& s : without) got.push_back(s.condition.name());
    EXPECT_EQ(got, expected);
  }
  // Other seeds, epochs and takes draw other chains.
  const auto names = [&](std::uint64_t seed, int epoch) {
    std::string text;
    for (std::size_t take = 0; take < 50; ++take) {
      std::mt19937_64 rng = augment_generator(seed, epoch, take);
      for (const AugmentStep& s : draw_chain(all, rng)) text += s.condition.name() + ";";
      text += "|";
    }
    return text;
  };
  EXPECT_EQ(names(1, 1), names(1, 1));
  EXPECT_NE(names(1, 1), names(2, 1));
  EXPECT_NE(names(1, 1), names(1, 2));
}

TEST(AugmentTakes, SpeedRetimesTheLabelsAndNothingElseMovesThem) {
  const Take& take = small_data().takes.front();
  std::mt19937_64 rng(1);
  const Take faster = degraded_take(take, {AugmentStep{degrade::parse_condition("speed:1.1"), 0}}, rng, {},
                                    small_data().features);
  // 17600 / 16000 = 11/10: RAVDESS's 30000/1001 fps labels become 33000/1001, values and
  // validity untouched.
  ASSERT_EQ(take.labels.rate(), (FrameRate{30000, 1001}));
  EXPECT_EQ(faster.labels.rate(), (FrameRate{33000, 1001}));
  EXPECT_EQ(faster.labels.data(), take.labels.data());
  EXPECT_EQ(faster.frames(), take.frames());
  EXPECT_NEAR(double(faster.signal.samples.size()), take.signal.samples.size() / 1.1, 1.0);
  EXPECT_NEAR(double(faster.features.count), take.features.count / 1.1, 2.0);
  EXPECT_NEAR(faster.frame_time(faster.frames() - 1), take.frame_time(take.frames() - 1) / 1.1, 1e-9);

  const Take noisy = degraded_take(
      take, {AugmentStep{degrade::parse_condition("reverb:0.6"), 3.0}, AugmentStep{degrade::parse_condition("noise-white:10"), 0}},
      rng, {}, small_data().features);
  EXPECT_EQ(noisy.labels.rate(), take.labels.rate());
  EXPECT_EQ(noisy.signal.samples.size(), take.signal.samples.size());
  EXPECT_EQ(noisy.features.count, take.features.count);
  EXPECT_NE(noisy.features.values, take.features.values);

  const Take same = degraded_take(take, {}, rng, {}, small_data().features);
  EXPECT_EQ(same.features.values, take.features.values);
}

TEST(AugmentData, DegradesOnlyTheTrainingTakesTheSameWayEveryTime) {
  const Dataset& data = small_data();
  const std::vector<std::size_t> train = take_indices(data, {17}, false), val = take_indices(data, {17}, true);
  const AugmentRecipe all = parse_augment_recipe("all");
  AugmentRecipe always = all;
  always.share = 1.0;
  const Dataset a = augmented_dataset(data, train, always, 3, 1), b = augmented_dataset(data, train, always, 3, 1),
                c = augmented_dataset(data, train, always, 3, 2);
  int changed = 0;
  for (std::size_t t : train) {
    EXPECT_EQ(a.takes[t].features.values, b.takes[t].features.values);
    changed += a.takes[t].features.values != data.takes[t].features.values;
  }
  EXPECT_GE(changed, 2);
  bool epochs_differ = false;
  for (std::size_t t : train) epochs_differ = epochs_differ || a.takes[t].features.values != c.takes[t].features.values;
  EXPECT_TRUE(epochs_differ);
  for (std::size_t t : val) EXPECT_EQ(a.takes[t].features.values, data.takes[t].features.values);
  const Dataset none = augmented_dataset(data, train, AugmentRecipe{}, 3, 1);
  for (std::size_t t : train) EXPECT_EQ(none.takes[t].features.values, data.takes[t].features.values);
}

TEST(AugmentTraining, AnAugmentedRunIsReproducibleResumableAndRecorded) {
  ScratchDir dir;
  NullProgress quiet;
  const auto options = [&](const std::string& name, int epochs) {
    TrainOptions o;
    o.data = voiceface::testing::ravdess_dir();
    o.arch = model::Architecture::cnn_bilstm_seq;
    o.aus = {"AU06", "AU12"};
    o.val_actors = {17};
    o.epochs = epochs;
    o.batch_takes = 2;
    o.threads = 1;
    o.seed = 11;
    o.augment = parse_augment_recipe("all");
    o.augment.share = 1.0;
    o.output = dir / (name + ".vfm");
    o.commit = "0123456789abcdef0123456789abcdef01234567";
    return o;
  };
  const TrainResult straight = train_model(options("whole", 3), small_data(), quiet);
  const TrainResult part = train_model(options("part", 2), small_data(), quiet);
  TrainOptions rest = options("part", 3);
  rest.resume = part.checkpoint_path;
  const TrainResult resumed = train_model(rest, small_data(), quiet);
  ASSERT_EQ(resumed.epochs.size(), 3u);
  for (std::size_t e = 0; e < 3; ++e)
    EXPECT_FLOAT_EQ(resumed.epochs[e].train_position, straight.epochs[e].train_position) << "epoch " << e + 1;

  // The same run without augmentation hears other audio, so its training terms differ.
  TrainOptions clean = options("clean", 1);
  clean.augment = AugmentRecipe{};
  const TrainResult unaugmented = train_model(clean, small_data(), quiet);
  EXPECT_NE(unaugmented.epochs[0].train_position, straight.epochs[0].train_position);
  // Validation is clean in both, and epoch 1 starts from the same weights: only the
  // training audio differs, so the validation terms after one epoch differ too.
  EXPECT_NE(unaugmented.epochs[0].val_position, straight.epochs[0].val_position);

  const model::Model saved = model::load_model(straight.model_path);
  EXPECT_EQ(saved.info.at("augment").at("families"), "all");
  EXPECT_DOUBLE_EQ(saved.info.at("augment").at("share").get<double>(), 1.0);
}

}  // namespace
}  // namespace voiceface::train
