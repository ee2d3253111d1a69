#include "pipeline/track_source.h"

#include "common/error.h"
#include "model/model_file.h"
#include "model/predictor.h"
#include "track/openface_csv.h"
#include "track/retime.h"

namespace voiceface {

std::shared_ptr<const model::Model> load_model_or_default(const std::filesystem::path& path) {
  auto model = std::make_shared<model::Model>(path.empty() ? model::load_default_model() : model::load_model(path));
  // Predictors switch a network to evaluation mode and back; one that is in it already
  // stays in it, so threads sharing the model never see another's mode change.
  model->network->eval();
  return model;
}

std::string model_label(const std::filesystem::path& path) {
  return path.empty() ? std::string("voiceface") : path.stem().string();
}

CsvTrackSource::CsvTrackSource(std::string label, std::filesystem::path path)
    : label_(std::move(label)), path_(std::move(path)) {}

AuTrack CsvTrackSource::track_for(const AudioSource&, FrameRate rate, std::int64_t frames,
                                  ProgressSink& progress) const {
  progress.begin("read track", 1);
  AuTrack track = retime(read_openface_csv(path_), rate, frames);
  progress.advance(1);
  progress.end();
  return track;
}

ModelTrackSource::ModelTrackSource(std::string label, std::shared_ptr<const model::Model> model, int threads)
    : label_(std::move(label)), model_(std::move(model)), threads_(threads) {}

AuTrack ModelTrackSource::track_for(const AudioSource& audio, FrameRate rate, std::int64_t frames,
                                    ProgressSink& progress) const {
  model::PredictOptions options;
  options.fps = rate;
  options.threads = threads_;
  AuTrack predicted = model::predict_track(*model_, audio, options, progress);
  // The predictor already yields frames_covering(duration) frames at `rate`; retiming is
  // the identity then, and pads or trims by holding the ends if a caller asks otherwise.
  if (predicted.frames() == frames && predicted.rate() == rate) return predicted;
  return retime(predicted, rate, frames);
}

std::pair<std::string, std::filesystem::path> split_labelled_path(const std::string& spec) {
  const auto eq = spec.find('=');
  if (eq == std::string::npos) {
    const std::filesystem::path path(spec);
    return {path.stem().string(), path};
  }
  // "LABEL=" (an empty path) is allowed: `compare --model Ours=` means the default model.
  if (eq == 0) throw UsageError("expected LABEL=FILE, got '" + spec + "' (the label is empty)");
  return {spec.substr(0, eq), std::filesystem::path(spec.substr(eq + 1))};
}

}  // namespace voiceface
