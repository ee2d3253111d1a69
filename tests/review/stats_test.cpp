// The statistics against values computed by hand and by R (the R call is beside each).
#include <gtest/gtest.h>

#include <cmath>

#include "review/stats.h"

namespace voiceface::review {
namespace {

TEST(ReviewStats, StudentTQuantilesMatchTheTables) {
  EXPECT_NEAR(student_t_quantile(0.975, 1), 12.7062047, 1e-6);  // qt(0.975, 1)
  EXPECT_NEAR(student_t_quantile(0.975, 8), 2.3060041, 1e-6);   // qt(0.975, 8)
  EXPECT_NEAR(student_t_quantile(0.975, 30), 2.0422725, 1e-6);  // qt(0.975, 30)
  EXPECT_NEAR(student_t_quantile(0.025, 11), -2.2009852, 1e-6);
  EXPECT_NEAR(student_t_cdf(2.228139, 10), 0.975, 1e-6);
}

TEST(ReviewStats, SummaryIsTheHandComputation) {
  // 2, 3, 4, 5, 5: mean 3.8, SD sqrt(1.7) = 1.303840, CI 3.8 -+ 2.776445 * 1.303840 / sqrt(5).
  const Summary s = summarize({2, 3, 4, 5, 5});
  EXPECT_EQ(s.n, 5u);
  EXPECT_DOUBLE_EQ(s.mean, 3.8);
  EXPECT_NEAR(s.sd, 1.3038405, 1e-7);
  EXPECT_NEAR(s.ci_low, 3.8 - 2.7764451 * 1.3038405 / std::sqrt(5.0), 1e-6);
  EXPECT_NEAR(s.ci_high, 3.8 + 2.7764451 * 1.3038405 / std::sqrt(5.0), 1e-6);
  EXPECT_TRUE(std::isnan(summarize({4}).ci_low));
}

TEST(ReviewStats, WilcoxonSignedRankMatchesR) {
  // x <- c(1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30)
  // y <- c(0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29)
  // wilcox.test(x, y, paired = TRUE): V = 40, p-value = 0.03906
  const std::vector<double> x{1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30};
  const std::vector<double> y{0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29};
  std::vector<double> d;
  for (std::size_t i = 0; i < x.size(); ++i) d.push_back(x[i] - y[i]);
  const SignedRank w = wilcoxon_signed_rank(d);
  EXPECT_EQ(w.n, 9u);
  EXPECT_DOUBLE_EQ(w.v, 40);
  EXPECT_TRUE(w.exact);
  EXPECT_NEAR(w.p, 0.0390625, 1e-9);  // 2 * 10 / 512
  // With ties and a zero, wilcox.test(c(1, 1, 2, 2, 3, -1, 0, 4)): the zero dropped, ranks
  // 2, 2, 4.5, 4.5, 6, (2), 7, so V = 26; the normal approximation with the tie correction
  // (sigma^2 = 7*8*15/24 - (3^3-3 + 2^3-2)/48 = 34.375) and the continuity correction:
  // z = (26 - 14 - 0.5) / sqrt(34.375), p = 0.049827.
  const SignedRank tied = wilcoxon_signed_rank({1, 1, 2, 2, 3, -1, 0, 4});
  EXPECT_EQ(tied.n, 7u);
  EXPECT_DOUBLE_EQ(tied.v, 26);
  EXPECT_FALSE(tied.exact);
  EXPECT_NEAR(tied.p, 0.0498269, 1e-6);
  EXPECT_EQ(wilcoxon_signed_rank({0, 0}).p, 1.0);
}

TEST(ReviewStats, BinomialAndHolm) {
  EXPECT_NEAR(binomial_two_sided(7, 20), 0.2631760, 1e-6);  // binom.test(7, 20)
  EXPECT_NEAR(binomial_two_sided(10, 10), 0.001953125, 1e-12);
  EXPECT_DOUBLE_EQ(binomial_two_sided(5, 10), 1.0);
  EXPECT_NEAR(binomial_two_sided(3, 12, 0.3), 1.0, 1e-9);  // binom.test(3, 12, 0.3): the mode
  const std::vector<double> adjusted = holm({0.01, 0.04, 0.03});  // p.adjust(c(.01,.04,.03), "holm")
  EXPECT_NEAR(adjusted[0], 0.03, 1e-12);
  EXPECT_NEAR(adjusted[1], 0.06, 1e-12);
  EXPECT_NEAR(adjusted[2], 0.06, 1e-12);
}

TEST(ReviewStats, PearsonAndWilson) {
  EXPECT_NEAR(pearson({1, 2, 3, 4}, {2, 4, 5, 9}), 11 / std::sqrt(130.0), 1e-12);  // sxy 11, sxx 5, syy 26
  EXPECT_TRUE(std::isnan(pearson({1, 1, 1}, {1, 2, 3})));
  const auto [low, high] = wilson_interval(7, 20);  // prop.test(7, 20, correct = FALSE)$conf.int
  EXPECT_NEAR(low, 0.1811918, 1e-6);
  EXPECT_NEAR(high, 0.5671457, 1e-6);
}

}  // namespace
}  // namespace voiceface::review
