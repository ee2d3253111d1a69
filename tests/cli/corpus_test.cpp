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
  // another CPU: per-take r 0.517 / 0.499 (smile), pooled CCC 0.237 / 0.592 (mouth).
  EXPECT_GT(metric("AU06", "model", "pearson_clip_mean"), 0.50);
  EXPECT_GT(metric("AU12", "model", "pearson_clip_mean"), 0.48);
  EXPECT_GT(metric("AU25", "model", "ccc"), 0.22);
  EXPECT_GT(metric("AU26", "model", "ccc"), 0.57);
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
