#pragma once
// Where an expression track comes from. `render`, `compare` and `make` only ask a
// TrackSource for a track covering the audio at the output frame rate; whether it was
// measured from video (an OpenFace CSV) or predicted from the speech (a model) is the
// source's business. A new kind of predictor is one more implementation.
#include <filesystem>
#include <memory>
#include <string>

#include "audio/audio_source.h"
#include "common/frame_rate.h"
#include "common/progress.h"
#include "track/au_track.h"

// The model is only held here, never looked into: its definition (and libtorch with it)
// stays inside src/model and the sources that predict.
namespace voiceface::model {
struct Model;
}

namespace voiceface {

// The model file at `path`, or the built-in model when `path` is empty, ready to be
// shared by several threads predicting at once (in evaluation mode). InputError when the
// file is missing or not a valid model.
std::shared_ptr<const model::Model> load_model_or_default(const std::filesystem::path& path);
// How a model is named in captions and tracks: its file's stem, "voiceface" for the built-in.
std::string model_label(const std::filesystem::path& path);

class TrackSource {
public:
  virtual ~TrackSource() = default;
  // Caption for this track in comparisons and messages ("OpenFace", "CNN-LSTM").
  virtual const std::string& label() const = 0;
  // The track for `audio` with exactly `frames` frames at `rate`: frame n at time n/rate.
  // A model streams the audio (model::predict_track): an AudioFile is never held whole.
  virtual AuTrack track_for(const AudioSource& audio, FrameRate rate, std::int64_t frames,
                            ProgressSink& progress) const = 0;
};

// An AU track file in OpenFace's CSV format (OpenFace's own output, or one voiceface
// wrote with `predict`). Gaps (success 0) are bridged and the track is retimed to the
// output rate; past its end it holds its last frame.
class CsvTrackSource final : public TrackSource {
public:
  CsvTrackSource(std::string label, std::filesystem::path path);
  const std::string& label() const override { return label_; }
  AuTrack track_for(const AudioSource& audio, FrameRate rate, std::int64_t frames,
                    ProgressSink& progress) const override;

private:
  std::string label_;
  std::filesystem::path path_;
};

// A trained model predicting the track from the speech itself.
class ModelTrackSource final : public TrackSource {
public:
  ModelTrackSource(std::string label, std::shared_ptr<const model::Model> model, int threads);
  const std::string& label() const override { return label_; }
  AuTrack track_for(const AudioSource& audio, FrameRate rate, std::int64_t frames,
                    ProgressSink& progress) const override;

private:
  std::string label_;
  std::shared_ptr<const model::Model> model_;
  int threads_;
};

// "LABEL=path" -> (LABEL, path); a bare path gets its file stem as the label; "LABEL="
// gives an empty path (the caller decides what that means: the default model for
// --model). Throws UsageError for an empty label ("=path").
std::pair<std::string, std::filesystem::path> split_labelled_path(const std::string& spec);

}  // namespace voiceface
