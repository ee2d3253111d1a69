#include "model/predictor.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <thread>

#include <ATen/Parallel.h>

#include "audio/resample.h"
#include "common/error.h"

namespace voiceface::model {
namespace {

// Puts the network in eval mode for the prediction and restores its previous mode after,
// so predicting with a model that is being trained leaves it training.
class EvalModeGuard {
public:
  explicit EvalModeGuard(AuNetworkImpl& network) : network_(network), was_training_(network.is_training()) {
    network_.eval();
  }
  ~EvalModeGuard() { network_.train(was_training_); }
  EvalModeGuard(const EvalModeGuard&) = delete;
  EvalModeGuard& operator=(const EvalModeGuard&) = delete;

private:
  AuNetworkImpl& network_;
  bool was_training_;
};

void set_threads(int threads) {
  if (threads < 0) throw UsageError("the thread count must be 0 (all cores) or positive, not " + std::to_string(threads));
  const int n = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  at::set_num_threads(n);
}

// Feature rows [first, first + count) as a tensor, zero rows (silence) outside the file.
torch::Tensor feature_rows(const features::AutocorrelationFrames& features, std::int64_t first, std::int64_t count) {
  const int k = features.config.coefficients;
  torch::Tensor rows = torch::zeros({count, k});
  const std::int64_t from = std::clamp<std::int64_t>(first, 0, features.count);
  const std::int64_t to = std::clamp<std::int64_t>(first + count, 0, features.count);
  if (to > from)
    std::memcpy(rows.data_ptr<float>() + (from - first) * k, features.row(from),
                static_cast<std::size_t>((to - from) * k) * sizeof(float));
  return rows;
}

}  // namespace

AuTrack predict_track(const Model& model, const features::AutocorrelationFrames& features, std::int64_t frames,
                      const PredictOptions& options, ProgressSink& progress) {
  if (!model.network) throw UsageError("the model has no network");
  if (features.config != model.spec.features)
    throw UsageError("the features were computed with a different configuration than the model's");
  if (options.batch <= 0) throw UsageError("the prediction batch must be positive");
  set_threads(options.threads);

  AuNetworkImpl& network = *model.network;
  const std::int64_t window = features.config.window_frames();
  const std::size_t aus = model.spec.aus.size();
  AuTrack track(options.fps, model.spec.aus, frames);

  torch::NoGradGuard no_grad;
  EvalModeGuard eval(network);
  progress.begin("predict", static_cast<long>(frames));
  std::vector<std::int64_t> starts;
  for (std::int64_t first = 0; first < frames; first += options.batch) {
    const std::int64_t batch = std::min<std::int64_t>(options.batch, frames - first);
    starts.resize(static_cast<std::size_t>(batch));
    for (std::int64_t i = 0; i < batch; ++i)
      starts[static_cast<std::size_t>(i)] = features::window_start(options.fps.time_of(first + i), features.config);
    // The frame stage runs once over every audio frame this batch's windows touch...
    const std::int64_t rows_from = starts.front();
    const std::int64_t rows_count = starts.back() + window - rows_from;
    const torch::Tensor per_frame = network.frame_stage(feature_rows(features, rows_from, rows_count));
    // ...and each window is a slice of its outputs.
    torch::Tensor index = torch::empty({batch, window}, torch::kLong);
    auto* idx = index.data_ptr<std::int64_t>();
    for (std::int64_t i = 0; i < batch; ++i)
      for (std::int64_t j = 0; j < window; ++j) idx[i * window + j] = starts[static_cast<std::size_t>(i)] - rows_from + j;
    const torch::Tensor windows = per_frame.index_select(0, index.flatten()).view({batch, window, per_frame.size(1)});
    const torch::Tensor out = network.window_stage(windows).contiguous();
    const float* y = out.data_ptr<float>();
    for (std::int64_t i = 0; i < batch; ++i) {
      for (std::size_t a = 0; a < aus; ++a) {
        const float v = y[static_cast<std::size_t>(i) * aus + a] * model.targets.stddev[a] + model.targets.mean[a];
        track.set_value(first + i, a, std::isfinite(v) ? std::clamp(v, 0.0f, 5.0f) : 0.0f);
      }
    }
    progress.advance(static_cast<long>(first + batch));
  }
  progress.end();
  return track;
}

AuTrack predict_track(const Model& model, const AudioClip& clip, const PredictOptions& options,
                      ProgressSink& progress) {
  AnalysisSignal signal;
  try {
    signal = to_analysis(clip);
  } catch (const std::invalid_argument& e) {
    throw InputError(file_message(clip.source, e.what()));
  }
  const features::AutocorrelationFrames features = features::autocorrelation_frames(signal, model.spec.features);
  return predict_track(model, features, options.fps.frames_covering(clip.duration_seconds()), options, progress);
}

}  // namespace voiceface::model
