#pragma once
// Predictor: a whole audio file -> an AuTrack, one frame per video frame.
//
// Frame n of the track is at time n / fps; its network input is the window centred on
// that time (features::window_start). The autocorrelation features and the network's
// frame stage are computed once per audio frame; windows are assembled from those rows,
// and inference runs in batches under torch::NoGradGuard with the network in eval mode.
// Outputs are de-normalized with the model's target statistics and clamped to 0-5.
#include <cstdint>

#include "audio/audio_clip.h"
#include "common/frame_rate.h"
#include "common/progress.h"
#include "features/autocorrelation.h"
#include "model/model_file.h"
#include "track/au_track.h"

namespace voiceface::model {

struct PredictOptions {
  FrameRate fps{30, 1};
  int threads = 0;   // torch intra-op threads (at::set_num_threads, process-wide); 0 = all cores
  // Output frames per inference batch. Small batches keep the LSTMs' per-step tensors in
  // cache: on a 2-core CPU 64 windows ran ~1.5x faster per window than 256, ~3x than 1024.
  int batch = 64;
};

// frames = fps.frames_covering(clip duration); every frame valid, confidence 1.
AuTrack predict_track(const Model& model, const AudioClip& clip, const PredictOptions& options,
                      ProgressSink& progress);

// The same from precomputed features (for evaluation over many clips): `frames` output
// frames at options.fps. The features' config must equal the model's (UsageError).
AuTrack predict_track(const Model& model, const features::AutocorrelationFrames& features,
                      std::int64_t frames, const PredictOptions& options, ProgressSink& progress);

}  // namespace voiceface::model
