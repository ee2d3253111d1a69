// What only the full RAVDESS corpus can show: the built-in model, evaluated by the
// program itself on the validation actors it never saw (17-20, all 32 takes), still does
// what docs/model.md says it does. Skipped, saying why, where the corpus is absent.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "cli/cli_support.h"

namespace voiceface::testing {
namespace {

TEST(Corpus, BuiltInModelHoldsItsDocumentedMetricsOnTheValidationActors) {
  VOICEFACE_REQUIRE_CORPUS();
  ScratchDir out;
  const std::vector<std::string> args{"--threads", "1", "evaluate", "--data", corpus_ravdess_dir().string(),
                                      "--actors", "17,18,19,20", "--json", (out / "eval.json").string()};
  const RunResult run = run_voiceface(args);
  ASSERT_EQ(run.exit_code, 0) << show(args, run);
  const nlohmann::json report = nlohmann::json::parse(read_bytes(out / "eval.json"));
  EXPECT_EQ(report["takes"], 32);
  const nlohmann::json& aus = report["aus"];
  const auto metric = [&](const char* au, const char* predictor, const char* name) {
    return aus[au][predictor][name].get<double>();
  };
  // docs/model.md's table, with a margin for the last digits of float arithmetic on
  // another CPU: per-take r 0.463 / 0.455 (smile), pooled CCC 0.156 / 0.579 (mouth).
  EXPECT_GT(metric("AU06", "model", "pearson_clip_mean"), 0.45);
  EXPECT_GT(metric("AU12", "model", "pearson_clip_mean"), 0.44);
  EXPECT_GT(metric("AU25", "model", "ccc"), 0.14);
  EXPECT_GT(metric("AU26", "model", "ccc"), 0.56);
  // Better than doing nothing on every AU, and than loudness-driven lip sync on the jaw.
  for (const char* au : {"AU06", "AU12", "AU25", "AU26"})
    EXPECT_LT(metric(au, "model", "mae"), metric(au, "training mean", "mae")) << au;
  EXPECT_GT(metric("AU26", "model", "ccc"), metric("AU26", "rms loudness", "ccc") + 0.2);
  // Smoother than OpenFace's own measurements.
  for (const char* au : {"AU06", "AU12", "AU25", "AU26"})
    EXPECT_LT(metric(au, "model", "jitter_predicted"), metric(au, "model", "jitter_truth")) << au;
}

}  // namespace
}  // namespace voiceface::testing

namespace voiceface::testing {
namespace {

// The built-in model holds up in noise (docs/model.md's per-condition table): at 20 dB SNR
// of white noise the jaw keeps most of its clean concordance and the smile its motion.
TEST(Corpus, BuiltInModelHoldsUpInNoiseOnTheValidationActors) {
  VOICEFACE_REQUIRE_CORPUS();
  ScratchDir out;
  const std::vector<std::string> args{"--threads", "1", "evaluate", "--data", corpus_ravdess_dir().string(),
                                      "--actors", "17,18,19,20", "--degrade", "clean,noise-white:20",
                                      "--json", (out / "eval.json").string()};
  const RunResult run = run_voiceface(args);
  ASSERT_EQ(run.exit_code, 0) << show(args, run);
  const nlohmann::json report = nlohmann::json::parse(read_bytes(out / "eval.json"));
  const auto metric = [&](const char* condition, const char* au, const char* name) {
    return report["conditions"][condition]["aus"][au]["model"][name].get<double>();
  };
  // Documented: AU26 CCC 0.579 clean, 0.577 noisy; per-take r AU06 0.456, AU12 0.452 noisy.
  EXPECT_GT(metric("noise-white:20", "AU26", "ccc"), 0.55);
  EXPECT_GT(metric("noise-white:20", "AU26", "ccc"), metric("clean", "AU26", "ccc") - 0.03);
  EXPECT_GT(metric("noise-white:20", "AU06", "pearson_clip_mean"), 0.43);
  EXPECT_GT(metric("noise-white:20", "AU12", "pearson_clip_mean"), 0.43);
}

}  // namespace
}  // namespace voiceface::testing
