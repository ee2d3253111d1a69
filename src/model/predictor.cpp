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
torch::Tensor feature_rows(features::FeatureRows& features, std::int64_t first, std::int64_t count) {
  torch::Tensor rows = torch::empty({count, features.config().coefficients});
  features.copy_rows(first, count, rows.data_ptr<float>());
  return rows;
}

// Window networks: windows centred on each output frame, `batch` at a time.
std::vector<float> predict_windows(AuNetworkImpl& network, features::FeatureRows& features, FrameRate fps,
                                   std::int64_t frames, int batch_size, ProgressSink& progress) {
  features::FeatureConfig config = features.config();
  config.window_ms = network.spec().features.window_ms;
  const std::int64_t window = config.window_frames();
  const auto aus = static_cast<std::size_t>(network.au_count());
  std::vector<float> values(static_cast<std::size_t>(frames) * aus);
  std::vector<std::int64_t> starts;
  for (std::int64_t first = 0; first < frames; first += batch_size) {
    const std::int64_t batch = std::min<std::int64_t>(batch_size, frames - first);
    starts.resize(static_cast<std::size_t>(batch));
    for (std::int64_t i = 0; i < batch; ++i)
      starts[static_cast<std::size_t>(i)] = features::window_start(fps.time_of(first + i), config);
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
    std::memcpy(values.data() + static_cast<std::size_t>(first) * aus, out.data_ptr<float>(),
                static_cast<std::size_t>(batch) * aus * sizeof(float));
    progress.advance(static_cast<long>(first + batch));
  }
  return values;
}

// Sequence networks: outputs for every audio frame of [-margin, count + margin), chunk by
// chunk, then interpolated at the output frames' times. Chunks of equal length (all but
// the first and last of a long file) go through the network together, up to
// kSequenceChunksPerBatch at a time: the LSTM's steps are serial, so one step for 4
// chunks costs little more than for one. The batch is what prediction holds in memory
// (the LSTM's input projections for all its steps, B x 1500 x 512 floats per layer and
// direction: 12 MB for 4 chunks, 49 MB for 16); the frame stage runs a chunk at a time.
constexpr std::size_t kSequenceChunksPerBatch = 4;

std::vector<float> predict_sequence(AuNetworkImpl& network, features::FeatureRows& features, FrameRate fps,
                                    std::int64_t frames, ProgressSink& progress) {
  const std::int64_t margin = kSequenceMarginFrames;
  const std::int64_t count = features.count();
  const std::int64_t begin = -margin, end = count + margin;
  const auto aus = static_cast<std::size_t>(network.au_count());
  const int coefficients = features.config().coefficients;
  struct Chunk {
    std::int64_t core, core_end, from, to;  // audio frames: the core it fills, the rows it reads
  };
  std::vector<Chunk> chunks;
  for (std::int64_t core = begin; core < end; core += kSequenceChunkFrames) {
    const std::int64_t core_end = std::min(end, core + kSequenceChunkFrames);
    chunks.push_back({core, core_end, std::max(begin, core - kSequenceContextFrames),
                      std::min(end, core_end + kSequenceContextFrames)});
  }
  std::vector<float> per_audio_frame(static_cast<std::size_t>(end - begin) * aus);
  for (std::size_t first = 0; first < chunks.size();) {
    const std::int64_t length = chunks[first].to - chunks[first].from;
    std::size_t last = first + 1;
    while (last < chunks.size() && last - first < kSequenceChunksPerBatch &&
           chunks[last].to - chunks[last].from == length)
      ++last;
    const auto batch = static_cast<std::int64_t>(last - first);
    torch::Tensor per_frame = torch::empty({batch, length, network.frame_channels()});
    torch::Tensor rows = torch::empty({length, coefficients});
    for (std::int64_t b = 0; b < batch; ++b) {
      features.copy_rows(chunks[first + static_cast<std::size_t>(b)].from, length, rows.data_ptr<float>());
      per_frame[b].copy_(network.frame_stage(rows));
    }
    const torch::Tensor out = network.sequence_stage(per_frame).contiguous();  // [B, L, n]
    for (std::int64_t b = 0; b < batch; ++b) {
      const Chunk& c = chunks[first + static_cast<std::size_t>(b)];
      std::memcpy(per_audio_frame.data() + static_cast<std::size_t>(c.core - begin) * aus,
                  out.data_ptr<float>() + (b * length + c.core - c.from) * static_cast<std::int64_t>(aus),
                  static_cast<std::size_t>(c.core_end - c.core) * aus * sizeof(float));
    }
    // Progress in output frames: those whose time lies before the last chunk's end.
    const double done_seconds =
        static_cast<double>(chunks[last - 1].core_end * features.config().hop_samples) / AnalysisSignal::kSampleRate;
    progress.advance(static_cast<long>(std::min<std::int64_t>(frames, fps.frames_covering(std::max(0.0, done_seconds)))));
    first = last;
  }
  std::vector<float> values(static_cast<std::size_t>(frames) * aus);
  for (std::int64_t n = 0; n < frames; ++n) {
    const SequencePosition at = sequence_position(fps.time_of(n), features.config(), count);
    const float* a = per_audio_frame.data() + static_cast<std::size_t>(at.frame - begin) * aus;
    const float* b = per_audio_frame.data() + static_cast<std::size_t>(at.next_frame - begin) * aus;
    for (std::size_t k = 0; k < aus; ++k)
      values[static_cast<std::size_t>(n) * aus + k] = static_cast<float>((1.0 - at.weight) * a[k] + at.weight * b[k]);
  }
  return values;
}

}  // namespace

SequencePosition sequence_position(double t_seconds, const features::FeatureConfig& config, std::int64_t count) {
  // Audio frame i is centred at (i * hop + frame / 2) / rate.
  const double u = (t_seconds * AnalysisSignal::kSampleRate - config.frame_samples / 2.0) / config.hop_samples;
  const double lo = static_cast<double>(-kSequenceMarginFrames);
  const double hi = static_cast<double>(count + kSequenceMarginFrames - 1);
  const double clamped = std::clamp(u, lo, hi);
  SequencePosition at;
  at.frame = static_cast<std::int64_t>(std::floor(clamped));
  at.next_frame = std::min(at.frame + 1, count + kSequenceMarginFrames - 1);
  at.weight = clamped - static_cast<double>(at.frame);
  return at;
}

std::vector<float> predict_normalized(AuNetworkImpl& network, features::FeatureRows& features, FrameRate fps,
                                      std::int64_t frames, int batch, ProgressSink& progress) {
  const features::FeatureConfig& want = network.spec().features;
  const features::FeatureConfig& have = features.config();
  if (have.frame_samples != want.frame_samples || have.hop_samples != want.hop_samples ||
      have.coefficients != want.coefficients)
    throw UsageError("the features were computed with a different configuration than the model's");
  if (batch <= 0) throw UsageError("the prediction batch must be positive");
  torch::NoGradGuard no_grad;
  EvalModeGuard eval(network);
  progress.begin("predict", static_cast<long>(frames));
  std::vector<float> values = network.reads_sequences() ? predict_sequence(network, features, fps, frames, progress)
                                                        : predict_windows(network, features, fps, frames, batch, progress);
  progress.end();
  return values;
}

std::vector<float> predict_normalized(AuNetworkImpl& network, const features::AutocorrelationFrames& features,
                                      FrameRate fps, std::int64_t frames, int batch, ProgressSink& progress) {
  features::StoredRows rows(features);
  return predict_normalized(network, rows, fps, frames, batch, progress);
}

namespace {

// The track from feature rows: the network's outputs de-normalized and clamped, the mouth
// at rest where `active` says nobody speaks.
AuTrack predict_from_rows(const Model& model, features::FeatureRows& rows, const std::vector<std::uint8_t>& active,
                          std::int64_t frames, const PredictOptions& options, ProgressSink& progress) {
  if (!model.network) throw UsageError("the model has no network");
  if (rows.config() != model.spec.features)
    throw UsageError("the features were computed with a different configuration than the model's");
  set_threads(options.threads);
  const std::vector<float> values = predict_normalized(*model.network, rows, options.fps, frames, options.batch, progress);
  const std::size_t aus = model.spec.aus.size();
  AuTrack track(options.fps, model.spec.aus, frames);
  for (std::int64_t n = 0; n < frames; ++n) {
    for (std::size_t a = 0; a < aus; ++a) {
      const float v = values[static_cast<std::size_t>(n) * aus + a] * model.targets.stddev[a] + model.targets.mean[a];
      track.set_value(n, a, std::isfinite(v) ? std::clamp(v, 0.0f, 5.0f) : 0.0f);
    }
  }
  if (options.rest_in_pauses) rest_mouth_in_pauses(track, active, rows.config(), rows.count());
  return track;
}

// An AnalysisStream whose std::invalid_argument (a source without a rate or channels) is
// the input's fault.
AnalysisStream open_analysis(const AudioSource& audio) {
  try {
    return AnalysisStream(audio);
  } catch (const std::invalid_argument& e) {
    throw InputError(file_message(audio.info().source, e.what()));
  }
}

}  // namespace

AuTrack predict_track(const Model& model, const features::AutocorrelationFrames& features, std::int64_t frames,
                      const PredictOptions& options, ProgressSink& progress) {
  features::StoredRows rows(features);
  return predict_from_rows(model, rows, features.active, frames, options, progress);
}

void rest_mouth_in_pauses(AuTrack& track, const std::vector<std::uint8_t>& active, const features::FeatureConfig& config,
                          std::int64_t count) {
  if (active.empty() || static_cast<std::int64_t>(active.size()) != count) return;
  std::vector<std::size_t> mouth;
  for (const char* au : {"AU25", "AU26", "AU27"})
    if (const auto index = track.index_of(au)) mouth.push_back(*index);
  if (mouth.empty()) return;
  const double rate = AnalysisSignal::kSampleRate;
  // The audio frames wholly inside the output frame's period [t - T/2, t + T/2]: frame i
  // spans samples [i hop, i hop + frame).
  const double half_period = track.rate().time_of(1) / 2.0;
  for (std::int64_t n = 0; n < track.frames(); ++n) {
    const double t = track.rate().time_of(n);
    const std::int64_t from =
        std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil((t - half_period) * rate / config.hop_samples)));
    const std::int64_t to = std::min<std::int64_t>(
        count,
        static_cast<std::int64_t>(std::floor(((t + half_period) * rate - config.frame_samples) / config.hop_samples)) + 1);
    bool pause = true;  // past the file's ends there is no sound
    for (std::int64_t i = from; i < to && pause; ++i) pause = active[static_cast<std::size_t>(i)] == 0;
    if (!pause) continue;
    float opening = 0.0f;
    for (const std::size_t a : mouth) opening += track.value(n, a);
    if (opening <= kRestMouthOpening) continue;
    const float scale = kRestMouthOpening / opening;
    for (const std::size_t a : mouth) track.set_value(n, a, track.value(n, a) * scale);
  }
}

AuTrack predict_track(const Model& model, const AudioSource& audio, const PredictOptions& options,
                      ProgressSink& progress) {
  const features::FeatureConfig& config = model.spec.features;
  // First pass: the loudness of the active speech, which sets the volume gain of every
  // feature row, and which frames are speech.
  AnalysisStream measured = open_analysis(audio);
  const std::int64_t samples = measured.size();
  features::ActiveSpeechMeter meter(config);
  std::vector<float> block;
  while (measured.next(block)) {
    meter.push(block.data(), block.size());
    block.clear();
  }
  const features::ActiveSpeech speech = meter.finish();
  // Second pass: the features, computed as the network reads them.
  AnalysisStream signal = open_analysis(audio);
  features::FeatureStream rows(config, samples, speech.power, [&](std::vector<float>& more) { return signal.next(more); });
  return predict_from_rows(model, rows, speech.active, options.fps.frames_covering(audio.info().duration_seconds()),
                           options, progress);
}

AuTrack predict_track(const Model& model, const AudioClip& clip, const PredictOptions& options,
                      ProgressSink& progress) {
  return predict_track(model, ClipSource(clip), options, progress);
}

}  // namespace voiceface::model
