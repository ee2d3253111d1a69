#include "train/metrics.h"

#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>

namespace voiceface::train {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Means and (population) second moments of two equal-length series.
struct Moments {
  double mean_x = 0, mean_y = 0, var_x = 0, var_y = 0, cov = 0;
};

Moments moments(const std::vector<double>& x, const std::vector<double>& y) {
  Moments m;
  const double n = static_cast<double>(x.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    m.mean_x += x[i];
    m.mean_y += y[i];
  }
  m.mean_x /= n;
  m.mean_y /= n;
  // Two passes: the one-pass formula loses digits when the mean is large against the spread.
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double dx = x[i] - m.mean_x, dy = y[i] - m.mean_y;
    m.var_x += dx * dx;
    m.var_y += dy * dy;
    m.cov += dx * dy;
  }
  m.var_x /= n;
  m.var_y /= n;
  m.cov /= n;
  return m;
}

void require_same_size(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) throw std::invalid_argument("metric of series with different lengths");
}

// Averages the defined (non-NaN) values; NaN when there are none.
class DefinedMean {
public:
  void add(double v) {
    if (std::isnan(v)) return;
    sum_ += v;
    ++count_;
  }
  double value() const { return count_ > 0 ? sum_ / static_cast<double>(count_) : kNaN; }

private:
  double sum_ = 0;
  long count_ = 0;
};

bool is_valid(const ClipSeries& clip, std::size_t i) { return clip.valid.empty() || clip.valid[i] != 0; }

}  // namespace

double mean_absolute_error(const std::vector<double>& truth, const std::vector<double>& predicted) {
  require_same_size(truth, predicted);
  if (truth.empty()) return kNaN;
  double sum = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) sum += std::abs(predicted[i] - truth[i]);
  return sum / static_cast<double>(truth.size());
}

double root_mean_square_error(const std::vector<double>& truth, const std::vector<double>& predicted) {
  require_same_size(truth, predicted);
  if (truth.empty()) return kNaN;
  double sum = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) sum += (predicted[i] - truth[i]) * (predicted[i] - truth[i]);
  return std::sqrt(sum / static_cast<double>(truth.size()));
}

double pearson_correlation(const std::vector<double>& x, const std::vector<double>& y) {
  require_same_size(x, y);
  if (x.size() < 2) return kNaN;
  const Moments m = moments(x, y);
  if (m.var_x <= 0 || m.var_y <= 0) return kNaN;
  return m.cov / std::sqrt(m.var_x * m.var_y);
}

double concordance_correlation(const std::vector<double>& x, const std::vector<double>& y) {
  require_same_size(x, y);
  if (x.size() < 2) return kNaN;
  const Moments m = moments(x, y);
  const double offset = m.mean_x - m.mean_y;
  const double denominator = m.var_x + m.var_y + offset * offset;
  if (denominator <= 0) return kNaN;  // two equal constants: agreement is perfect but r is undefined
  return 2 * m.cov / denominator;
}

LinearFit fit_line(const std::vector<double>& x, const std::vector<double>& y) {
  require_same_size(x, y);
  LinearFit fit;
  if (x.empty()) return fit;
  const Moments m = moments(x, y);
  fit.slope = m.var_x > 0 ? m.cov / m.var_x : 0.0;
  fit.intercept = m.mean_y - fit.slope * m.mean_x;
  return fit;
}

AuMetrics compute_au_metrics(const std::vector<ClipSeries>& clips) {
  AuMetrics result;
  std::vector<double> all_truth, all_predicted;
  DefinedMean mae, rmse, pearson, ccc;
  double velocity_sq = 0, jitter_pred = 0, jitter_truth = 0;
  long velocity_count = 0, jitter_count = 0;

  for (const ClipSeries& clip : clips) {
    if (clip.truth.size() != clip.predicted.size() || (!clip.valid.empty() && clip.valid.size() != clip.truth.size()))
      throw std::invalid_argument("clip series of different lengths");
    std::vector<double> truth, predicted;
    const std::size_t n = clip.truth.size();
    for (std::size_t i = 0; i < n; ++i) {
      if (!is_valid(clip, i)) continue;
      truth.push_back(clip.truth[i]);
      predicted.push_back(clip.predicted[i]);
      if (i >= 1 && is_valid(clip, i - 1)) {
        const double dv = (clip.predicted[i] - clip.predicted[i - 1]) - (clip.truth[i] - clip.truth[i - 1]);
        velocity_sq += dv * dv;
        ++velocity_count;
      }
      if (i >= 2 && is_valid(clip, i - 1) && is_valid(clip, i - 2)) {
        jitter_pred += std::abs(static_cast<double>(clip.predicted[i]) - 2.0 * clip.predicted[i - 1] + clip.predicted[i - 2]);
        jitter_truth += std::abs(static_cast<double>(clip.truth[i]) - 2.0 * clip.truth[i - 1] + clip.truth[i - 2]);
        ++jitter_count;
      }
    }
    if (truth.empty()) continue;
    ++result.clips;
    mae.add(mean_absolute_error(truth, predicted));
    rmse.add(root_mean_square_error(truth, predicted));
    pearson.add(pearson_correlation(truth, predicted));
    ccc.add(concordance_correlation(truth, predicted));
    all_truth.insert(all_truth.end(), truth.begin(), truth.end());
    all_predicted.insert(all_predicted.end(), predicted.begin(), predicted.end());
  }

  result.frames = static_cast<std::int64_t>(all_truth.size());
  result.mae = mean_absolute_error(all_truth, all_predicted);
  result.rmse = root_mean_square_error(all_truth, all_predicted);
  result.pearson = pearson_correlation(all_truth, all_predicted);
  result.ccc = concordance_correlation(all_truth, all_predicted);
  result.mae_clip_mean = mae.value();
  result.rmse_clip_mean = rmse.value();
  result.pearson_clip_mean = pearson.value();
  result.ccc_clip_mean = ccc.value();
  result.velocity_rmse = velocity_count > 0 ? std::sqrt(velocity_sq / static_cast<double>(velocity_count)) : kNaN;
  result.jitter_predicted = jitter_count > 0 ? jitter_pred / static_cast<double>(jitter_count) : kNaN;
  result.jitter_truth = jitter_count > 0 ? jitter_truth / static_cast<double>(jitter_count) : kNaN;
  return result;
}

}  // namespace voiceface::train
