#pragma once
// The statistics of an impression test, small and exact enough to check by hand:
// Student t intervals, the Wilcoxon signed-rank test, the binomial test, Holm's
// correction, Pearson's r and Wilson's interval. NaN marks "undefined here".
#include <cstddef>
#include <vector>

namespace voiceface::review {

struct Summary {
  std::size_t n = 0;
  double mean = 0, sd = 0;           // sd: the sample standard deviation (n - 1); NaN for n < 2
  double ci_low = 0, ci_high = 0;    // mean -+ t(0.975, n-1) sd / sqrt(n); NaN for n < 2
};
Summary summarize(const std::vector<double>& values);

// P(T <= t) for Student's t with `df` degrees of freedom, and its inverse.
double student_t_cdf(double t, double df);
double student_t_quantile(double p, double df);
// The regularized incomplete beta function I_x(a, b).
double incomplete_beta(double x, double a, double b);

// Two-sided Wilcoxon signed-rank test of paired differences against 0, as R's
// wilcox.test(paired = TRUE) does it: zeros dropped, ties given mean ranks; the exact
// distribution when there are fewer than 50 differences and no ties, otherwise the normal
// approximation with the tie correction and a continuity correction.
struct SignedRank {
  std::size_t n = 0;        // non-zero differences
  double v = 0;             // the sum of the ranks of the positive differences
  double p = 1;             // two-sided; 1 when n is 0
  bool exact = false;
};
SignedRank wilcoxon_signed_rank(const std::vector<double>& differences);

// Two-sided exact binomial test of `k` successes in `n` trials against `p0` (R's
// binom.test: the outcomes no more likely than the one observed).
double binomial_two_sided(std::size_t k, std::size_t n, double p0 = 0.5);

// Holm's step-down adjustment of a family of p-values, in their order.
std::vector<double> holm(const std::vector<double>& p);

double pearson(const std::vector<double>& x, const std::vector<double>& y);

// Wilson's 95% score interval for a proportion `successes / n` (successes may be
// fractional: ties counted as halves).
std::pair<double, double> wilson_interval(double successes, double n);

}  // namespace voiceface::review
