#pragma once
// Agreement between predicted and true AU curves on OpenFace's 0-5 scale. Pure maths over
// plain vectors (no torch), so it can be tested on vectors with a known answer and reused
// for any predictor: a network, the training mean, the loudness envelope.
#include <cstdint>
#include <vector>

namespace voiceface::train {

// One clip's curve for one AU: the truth and a prediction at the same frames. Frames whose
// truth is not trusted (OpenFace success 0) have valid 0 and take no part in any metric;
// differences are taken only between neighbouring frames that are both valid.
struct ClipSeries {
  std::vector<float> truth;
  std::vector<float> predicted;
  std::vector<std::uint8_t> valid;  // empty = every frame valid
};

// Metrics of one AU over a set of clips. "pooled" treats all valid frames of all clips as
// one sample; "clip_mean" computes the metric per clip and averages over clips where it is
// defined. Undefined values (a correlation with a constant series, no frames) are NaN.
struct AuMetrics {
  std::int64_t clips = 0;
  std::int64_t frames = 0;  // valid frames
  double mae = 0, rmse = 0, pearson = 0, ccc = 0;                                // pooled
  double mae_clip_mean = 0, rmse_clip_mean = 0, pearson_clip_mean = 0, ccc_clip_mean = 0;
  // RMSE between the predicted and true first differences (frame-to-frame motion), over
  // pairs of consecutive valid frames: what Karras's motion term measures, in AU units.
  double velocity_rmse = 0;
  // Mean absolute second difference over triples of consecutive valid frames: how much a
  // curve shakes. Given for the prediction and for the truth (OpenFace's own jitter).
  double jitter_predicted = 0;
  double jitter_truth = 0;
};

AuMetrics compute_au_metrics(const std::vector<ClipSeries>& clips);

// Plain formulas on equal-length vectors; NaN when undefined (fewer than 2 values, or a
// constant series for Pearson, or both constant and equal for CCC).
double mean_absolute_error(const std::vector<double>& truth, const std::vector<double>& predicted);
double root_mean_square_error(const std::vector<double>& truth, const std::vector<double>& predicted);
double pearson_correlation(const std::vector<double>& x, const std::vector<double>& y);
// Lin's concordance correlation: 2 cov / (var_x + var_y + (mean_x - mean_y)^2), with
// population (1/n) moments. 1 only for identical series; penalizes offset and scale.
double concordance_correlation(const std::vector<double>& x, const std::vector<double>& y);

// Least-squares line y ~ intercept + slope * x. A constant x gives slope 0 and the mean of y.
struct LinearFit {
  double intercept = 0;
  double slope = 0;
};
LinearFit fit_line(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace voiceface::train
