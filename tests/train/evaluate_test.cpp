// Evaluation on real takes: the baselines give finite numbers where they are defined, the
// loudness envelope follows the audio, and the report's three forms agree.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "common/error.h"
#include "model/model_file.h"
#include "support/test_support.h"
#include "train/dataset.h"
#include "train/evaluate.h"

namespace voiceface::train {
namespace {
using voiceface::testing::ScratchDir;

const std::vector<std::string> kAus{"AU06", "AU12", "AU25", "AU26"};

// Actors 1-4 to fit the baselines on, 18 to evaluate.
const Dataset& data() {
  static const Dataset loaded = [] {
    const std::vector<TakeSource> all = find_ravdess_takes(voiceface::testing::ravdess_dir());
    NullProgress quiet;
    return load_dataset(select_actors(all, {1, 2, 3, 4, 18}, true), kAus, features::FeatureConfig{}, quiet);
  }();
  return loaded;
}

model::Model untrained_model() {
  torch::manual_seed(2);
  features::FeatureConfig config;
  model::Model model = model::make_model({model::Architecture::cnn_lstm, config, kAus});
  const AuStatistics stats = au_statistics(data(), take_indices(data(), {18}, false));
  model.targets = {stats.mean, stats.stddev};
  model.info["data"]["train_actors"] = std::vector<int>{1, 2, 3, 4};
  return model;
}

TEST(Loudness, EnvelopeFollowsTheSpeech) {
  const Take& take = data().takes[0];
  const std::vector<float> envelope = loudness_envelope(take);
  ASSERT_EQ(static_cast<std::int64_t>(envelope.size()), take.frames());
  // RAVDESS takes start with silence before the sentence: the loudest frame is far
  // louder than the first one.
  const float loudest = *std::max_element(envelope.begin(), envelope.end());
  EXPECT_GT(loudest, 10 * envelope.front());
  for (float v : envelope) EXPECT_TRUE(std::isfinite(v) && v >= 0);
  // Volume normalization: a copy at a quarter of the level has the same envelope.
  Take quiet = take;
  for (float& s : quiet.signal.samples) s *= 0.25f;
  const std::vector<float> same = loudness_envelope(quiet);
  for (std::size_t i = 0; i < envelope.size(); ++i) EXPECT_NEAR(same[i], envelope[i], 1e-3 * loudest + 1e-6);
}

TEST(Baselines, AreFittedOnTheTrainingTakes) {
  const std::vector<std::size_t> fit = take_indices(data(), {18}, false);
  const Baselines baselines = fit_baselines(data(), fit);
  EXPECT_EQ(baselines.actors, (std::vector<int>{1, 2, 3, 4}));
  EXPECT_EQ(baselines.training_mean, au_statistics(data(), fit).mean);
  EXPECT_FALSE(baselines.loudness[0].has_value());
  EXPECT_FALSE(baselines.loudness[1].has_value());
  ASSERT_TRUE(baselines.loudness[2].has_value());
  ASSERT_TRUE(baselines.loudness[3].has_value());
  // Louder speech, a more open mouth.
  EXPECT_GT(baselines.loudness[2]->slope, 0);
  EXPECT_GT(baselines.loudness[3]->slope, 0);
}

TEST(Evaluate, BaselinesOnRealDataGiveFiniteNumbers) {
  NullProgress quiet;
  const model::Model model = untrained_model();
  const EvaluationReport report = evaluate(model, data(), {18}, quiet, {}, 1);
  EXPECT_EQ(report.takes, 2);  // actor 18's takes in the fixture
  EXPECT_EQ(report.baseline_actors, (std::vector<int>{1, 2, 3, 4}));
  // Model and training mean for every AU, loudness for the two mouth AUs.
  EXPECT_EQ(report.rows.size(), 4u * 2 + 2);
  for (const std::string& au : kAus) {
    const EvaluationRow* mean = report.find(au, kMeanPredictor);
    ASSERT_NE(mean, nullptr);
    EXPECT_TRUE(std::isfinite(mean->metrics.mae));
    EXPECT_TRUE(std::isfinite(mean->metrics.rmse));
    EXPECT_NEAR(mean->metrics.ccc, 0.0, 1e-9);  // a constant does not concord
    EXPECT_TRUE(std::isnan(mean->metrics.pearson));
    EXPECT_NEAR(mean->metrics.jitter_predicted, 0.0, 1e-9);
    EXPECT_GT(mean->metrics.jitter_truth, 0.0);  // OpenFace's tracks do shake
    const EvaluationRow* ours = report.find(au, kModelPredictor);
    ASSERT_NE(ours, nullptr);
    EXPECT_TRUE(std::isfinite(ours->metrics.mae));
    EXPECT_TRUE(std::isfinite(ours->metrics.velocity_rmse));
    EXPECT_EQ(ours->metrics.frames, mean->metrics.frames);
  }
  EXPECT_EQ(report.find("AU06", kLoudnessPredictor), nullptr);
  for (const std::string au : {"AU25", "AU26"}) {
    const EvaluationRow* loud = report.find(au, kLoudnessPredictor);
    ASSERT_NE(loud, nullptr);
    for (double v : {loud->metrics.mae, loud->metrics.rmse, loud->metrics.pearson, loud->metrics.ccc,
                     loud->metrics.pearson_clip_mean, loud->metrics.ccc_clip_mean, loud->metrics.velocity_rmse,
                     loud->metrics.jitter_predicted})
      EXPECT_TRUE(std::isfinite(v)) << au;
    // Loudness carries real information about the jaw.
    if (std::string(au) == "AU26") {
      EXPECT_GT(loud->metrics.pearson, 0.1);
    }
  }
}

TEST(Evaluate, TableCsvAndJsonAgree) {
  NullProgress quiet;
  EvaluationReport report = evaluate(untrained_model(), data(), {18}, quiet, {1, 2}, 1);
  report.model = "untrained";
  EXPECT_EQ(report.baseline_actors, (std::vector<int>{1, 2}));
  const std::string table = format_table(report);
  EXPECT_NE(table.find("untrained"), std::string::npos);
  EXPECT_NE(table.find("rms loudness"), std::string::npos);
  const std::string csv = format_csv(report);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), static_cast<long>(report.rows.size()) + 1);
  const nlohmann::json json = nlohmann::json::parse(to_json(report).dump());
  EXPECT_EQ(json["takes"], 2);
  EXPECT_TRUE(json["aus"]["AU06"]["training mean"]["pearson"].is_null());
  EXPECT_DOUBLE_EQ(json["aus"]["AU26"]["rms loudness"]["ccc"].get<double>(),
                   report.find("AU26", kLoudnessPredictor)->metrics.ccc);
}

TEST(Evaluate, RejectsActorsThatAreNotThere) {
  NullProgress quiet;
  EXPECT_THROW(evaluate(untrained_model(), data(), {19}, quiet), UsageError);
  EXPECT_THROW(evaluate(untrained_model(), data(), {18}, quiet, {18, 1}), UsageError);
}

TEST(Evaluate, RunEvaluationWritesItsFiles) {
  ScratchDir dir;
  model::Model model = untrained_model();
  model::save_model(model, dir / "m.vfm");
  // A manifest with one evaluation actor and one training actor keeps this quick.
  const std::vector<TakeSource> all = find_ravdess_takes(voiceface::testing::ravdess_dir());
  std::string manifest = "audio,track\n";
  for (const TakeSource& t : select_actors(all, {1, 18}, true)) manifest += t.audio.string() + "," + t.track.string() + "\n";
  voiceface::testing::write_text(dir / "list.csv", manifest);
  EvaluateOptions options;
  options.model = dir / "m.vfm";
  options.data = dir / "list.csv";
  options.actors = {18};
  options.baseline_actors = {1};
  options.csv_output = dir / "e.csv";
  options.json_output = dir / "e.json";
  options.threads = 1;
  NullProgress quiet;
  const EvaluationReport report = run_evaluation(options, quiet);
  EXPECT_EQ(report.takes, 2);  // actor 18's takes in the fixture
  EXPECT_TRUE(std::filesystem::exists(dir / "e.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "e.json"));
  EXPECT_THROW(run_evaluation(options, quiet), OutputError);  // no silent overwrite
}

}  // namespace
}  // namespace voiceface::train

namespace voiceface::train {
namespace {

TEST(EvaluateDegraded, GivesEveryConditionItsRowsAndLeavesCleanAsItWas) {
  const model::Model model = untrained_model();
  NullProgress quiet;
  const EvaluationReport plain = evaluate(model, data(), {18}, quiet, {}, 1);
  EvaluateConditions degraded;
  degraded.conditions = degrade::parse_condition_list("clean,noise-white:0,noise-babble:0,speed:1.1");
  const EvaluationReport report = evaluate(model, data(), {18}, quiet, {}, 1, degraded);
  EXPECT_EQ(report.conditions, (std::vector<std::string>{"clean", "noise-white:0", "noise-babble:0", "speed:1.1"}));
  ASSERT_EQ(report.rows.size(), 4 * plain.rows.size());
  for (const EvaluationRow& row : plain.rows) {
    const EvaluationRow* clean = report.find(row.au, row.predictor, "clean");
    ASSERT_NE(clean, nullptr);
    EXPECT_DOUBLE_EQ(clean->metrics.mae, row.metrics.mae) << row.au << " " << row.predictor;
  }
  // The model and the loudness baseline hear the noise; the training mean does not care.
  for (const std::string condition : {"noise-white:0", "noise-babble:0"}) {
    EXPECT_NE(report.find("AU26", kModelPredictor, condition)->metrics.mae, plain.find("AU26", kModelPredictor)->metrics.mae);
    EXPECT_NE(report.find("AU26", kLoudnessPredictor, condition)->metrics.mae,
              plain.find("AU26", kLoudnessPredictor)->metrics.mae);
    EXPECT_DOUBLE_EQ(report.find("AU26", kMeanPredictor, condition)->metrics.mae,
                     plain.find("AU26", kMeanPredictor)->metrics.mae);
  }
  // The same seed, the same noise, whatever the list's order; another seed, other noise.
  EvaluateConditions alone;
  alone.conditions = degrade::parse_condition_list("noise-white:0");
  const EvaluationReport again = evaluate(model, data(), {18}, quiet, {}, 1, alone);
  EXPECT_DOUBLE_EQ(again.find("AU26", kModelPredictor)->metrics.mae,
                   report.find("AU26", kModelPredictor, "noise-white:0")->metrics.mae);
  alone.degrade_seed = 2;
  EXPECT_NE(evaluate(model, data(), {18}, quiet, {}, 1, alone).find("AU26", kModelPredictor)->metrics.mae,
            again.find("AU26", kModelPredictor)->metrics.mae);

  // Every form names the conditions.
  const std::string csv = format_csv(report);
  EXPECT_EQ(csv.rfind("condition,au,predictor,", 0), 0u) << csv.substr(0, 80);
  EXPECT_NE(csv.find("\nnoise-babble:0,AU26,rms loudness,"), std::string::npos);
  const nlohmann::json json = to_json(report);
  EXPECT_EQ(json["conditions"].size(), 4u);
  EXPECT_DOUBLE_EQ(json["conditions"]["speed:1.1"]["aus"]["AU25"]["model"]["mae"].get<double>(),
                   report.find("AU25", kModelPredictor, "speed:1.1")->metrics.mae);
  EXPECT_EQ(json["aus"], json["conditions"]["clean"]["aus"]);
  const std::string table = format_table(report);
  EXPECT_NE(table.find("Condition: noise-babble:0"), std::string::npos);
  EXPECT_NE(table.find("Summary: model CCC pool / r clip per condition"), std::string::npos);
}

}  // namespace
}  // namespace voiceface::train
