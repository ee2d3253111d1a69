// The evaluation metrics on vectors whose answers are known by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "train/metrics.h"

namespace voiceface::train {
namespace {

const std::vector<double> kTruth{0.5, 1.5, 2.0, 3.5, 1.0, 0.0, 2.5};

TEST(Metrics, PerfectPredictionHasNoErrorAndFullAgreement) {
  EXPECT_DOUBLE_EQ(mean_absolute_error(kTruth, kTruth), 0.0);
  EXPECT_DOUBLE_EQ(root_mean_square_error(kTruth, kTruth), 0.0);
  EXPECT_NEAR(pearson_correlation(kTruth, kTruth), 1.0, 1e-12);
  EXPECT_NEAR(concordance_correlation(kTruth, kTruth), 1.0, 1e-12);
}

TEST(Metrics, ConstantPredictionHasNoCorrelationAndZeroConcordance) {
  const std::vector<double> constant(kTruth.size(), 1.5);
  EXPECT_TRUE(std::isnan(pearson_correlation(kTruth, constant)));
  EXPECT_DOUBLE_EQ(concordance_correlation(kTruth, constant), 0.0);
  // |truth - 1.5| = 1, 0, .5, 2, .5, 1.5, 1 -> 6.5 / 7
  EXPECT_NEAR(mean_absolute_error(kTruth, constant), 6.5 / 7.0, 1e-12);
  EXPECT_NEAR(root_mean_square_error(kTruth, constant), std::sqrt((1 + 0 + .25 + 4 + .25 + 2.25 + 1) / 7.0), 1e-12);
}

TEST(Metrics, ScaledCopyCorrelatesFullyButDoesNotConcord) {
  std::vector<double> scaled;
  for (double v : kTruth) scaled.push_back(0.5 * v + 0.2);
  EXPECT_NEAR(pearson_correlation(kTruth, scaled), 1.0, 1e-12);
  const double ccc = concordance_correlation(kTruth, scaled);
  EXPECT_LT(ccc, 0.99);
  EXPECT_GT(ccc, 0.0);
  // Lin's formula by hand: y = a x + b gives cov = a var_x, var_y = a^2 var_x.
  double mean = 0, var = 0;
  for (double v : kTruth) mean += v;
  mean /= static_cast<double>(kTruth.size());
  for (double v : kTruth) var += (v - mean) * (v - mean);
  var /= static_cast<double>(kTruth.size());
  const double offset = mean - (0.5 * mean + 0.2);
  EXPECT_NEAR(ccc, 2 * 0.5 * var / (var + 0.25 * var + offset * offset), 1e-12);
}

TEST(Metrics, NegatedCopyAnticorrelates) {
  std::vector<double> negated;
  for (double v : kTruth) negated.push_back(-v);
  EXPECT_NEAR(pearson_correlation(kTruth, negated), -1.0, 1e-12);
  EXPECT_LT(concordance_correlation(kTruth, negated), 0.0);
}

TEST(Metrics, LineFitRecoversAnExactLine) {
  std::vector<double> y;
  for (double v : kTruth) y.push_back(3.0 - 0.75 * v);
  const LinearFit fit = fit_line(kTruth, y);
  EXPECT_NEAR(fit.intercept, 3.0, 1e-12);
  EXPECT_NEAR(fit.slope, -0.75, 1e-12);
  const LinearFit flat = fit_line(std::vector<double>(4, 2.0), {1, 2, 3, 4});
  EXPECT_DOUBLE_EQ(flat.slope, 0.0);
  EXPECT_DOUBLE_EQ(flat.intercept, 2.5);
}

TEST(Metrics, VelocityAndJitterOfKnownCurves) {
  // Truth a ramp (no second difference), prediction a zigzag around it.
  ClipSeries clip;
  clip.truth = {0, 1, 2, 3, 4, 5};
  clip.predicted = {0, 2, 2, 4, 4, 6};  // first differences 2,0,2,0,2; truth's all 1
  const AuMetrics m = compute_au_metrics({clip});
  EXPECT_EQ(m.clips, 1);
  EXPECT_EQ(m.frames, 6);
  EXPECT_NEAR(m.velocity_rmse, 1.0, 1e-12);  // every velocity off by exactly 1
  EXPECT_NEAR(m.jitter_truth, 0.0, 1e-12);
  EXPECT_NEAR(m.jitter_predicted, 2.0, 1e-12);  // second differences -2, 2, -2, 2
  EXPECT_NEAR(m.mae, 3.0 / 6.0, 1e-12);
}

TEST(Metrics, InvalidFramesTakeNoPartAndBreakDifferences) {
  ClipSeries clip;
  clip.truth = {1, 2, 100, 3, 4};
  clip.predicted = {1, 2, -50, 3, 4};
  clip.valid = {1, 1, 0, 1, 1};
  const AuMetrics m = compute_au_metrics({clip});
  EXPECT_EQ(m.frames, 4);
  EXPECT_DOUBLE_EQ(m.mae, 0.0);
  EXPECT_DOUBLE_EQ(m.velocity_rmse, 0.0);  // only the pairs (0,1) and (3,4)
  EXPECT_TRUE(std::isnan(m.jitter_predicted));  // no three consecutive valid frames
  EXPECT_NEAR(m.ccc, 1.0, 1e-12);
}

TEST(Metrics, PooledAndPerClipDiffer) {
  // Each clip is predicted perfectly up to its own offset: per-clip correlations are 1,
  // the pooled one is lower because the offsets differ between clips.
  ClipSeries a, b;
  a.truth = {0, 1, 2, 3};
  a.predicted = {1, 2, 3, 4};
  b.truth = {3, 2, 1, 0};
  b.predicted = {2, 1, 0, -1};
  const AuMetrics m = compute_au_metrics({a, b});
  EXPECT_EQ(m.clips, 2);
  EXPECT_NEAR(m.pearson_clip_mean, 1.0, 1e-12);
  EXPECT_LT(m.pearson, 0.95);
  EXPECT_NEAR(m.mae_clip_mean, 1.0, 1e-12);
  EXPECT_NEAR(m.mae, 1.0, 1e-12);
  EXPECT_LT(m.ccc_clip_mean, 1.0);
}

TEST(Metrics, UndefinedPerClipValuesAreSkippedInTheMean) {
  ClipSeries flat, moving;
  flat.truth = {2, 2, 2};
  flat.predicted = {1, 2, 3};
  moving.truth = {0, 1, 2};
  moving.predicted = {0, 1, 2};
  const AuMetrics m = compute_au_metrics({flat, moving});
  EXPECT_NEAR(m.pearson_clip_mean, 1.0, 1e-12);  // the flat clip's r is undefined
}

TEST(Metrics, MismatchedLengthsAreRejected) {
  EXPECT_THROW(pearson_correlation({1, 2}, {1, 2, 3}), std::invalid_argument);
  ClipSeries clip;
  clip.truth = {1, 2};
  clip.predicted = {1};
  EXPECT_THROW(compute_au_metrics({clip}), std::invalid_argument);
}

}  // namespace
}  // namespace voiceface::train
