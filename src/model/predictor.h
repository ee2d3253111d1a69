#pragma once
// Predictor: an audio file -> an AuTrack, one frame per video frame.
//
// Frame n of the track is at time n / fps. The autocorrelation features and the network's
// frame stage are computed once per audio frame. A window network's input for frame n is
// the window centred on its time (features::window_start), assembled from those rows, in
// batches. A sequence network (AuNetworkImpl::reads_sequences) reads the whole file with
// kSequenceMarginFrames of silence before and after, in cores of kSequenceChunkFrames
// audio frames each read with kSequenceContextFrames of real audio on either side (so an
// hour of audio costs network memory for a batch of 4 chunks, not for the hour), and frame n's value is
// interpolated between the outputs of the two audio frames nearest its time. All under
// torch::NoGradGuard with the network in eval mode. Outputs are de-normalized with the
// model's target statistics and clamped to 0-5.
//
// From an AudioSource (a file too long to hold) the predictor reads the sound twice and
// never holds it, its analysis signal or its features whole: a first pass measures the
// active-speech level (features::ActiveSpeechMeter), a second computes the feature rows as
// the network asks for them (features::FeatureStream). The track is the one the features
// of the whole signal give (autocorrelation_frames), value for value. What stays whole is
// small: per audio frame one active-speech flag and the network's outputs, per video
// frame the track.
#include <cstdint>
#include <vector>

#include "audio/audio_clip.h"
#include "audio/audio_source.h"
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
  // The mouth rests in the pauses: see rest_mouth_in_pauses.
  bool rest_in_pauses = true;
};

// The mouth at rest where nobody speaks. OpenFace, which the models learn from, often sees
// parted lips in the pauses (a third of RAVDESS's quiet frames have AU25 + AU26 >= 1), and
// a network cannot tell a pause in a recording from the digital silence between a TTS
// voice's phrases, so without this a cartoon keeps its mouth ajar in silence. An output
// frame is a pause when every audio frame wholly within its own frame period (half a
// period either side of its time, the span `voiceface check` measures a frame's loudness
// over) is inactive (`active`, one flag per audio frame of `config`, as
// features::ActiveSpeech::active: 40 dB below the 95th-percentile frame, the rule that
// leaves pauses out of the volume measurement); there the mouth-opening AUs (AU25, AU26,
// AU27) are scaled down together so that their sum is at most kRestMouthOpening (closed by
// check's measure, which calls a mouth open from 1.0). A frame that hears any speech keeps
// the network's values. Nothing happens where `active` is empty or does not hold `count`
// flags.
inline constexpr float kRestMouthOpening = 0.5f;
void rest_mouth_in_pauses(AuTrack& track, const std::vector<std::uint8_t>& active, const features::FeatureConfig& config,
                          std::int64_t count);

// Sequence networks' chunks, in audio frames: 8 s cores, 2 s of context on either side
// (RAVDESS takes, 3-5 s, are read whole, as in training).
constexpr std::int64_t kSequenceChunkFrames = 1000;
constexpr std::int64_t kSequenceContextFrames = 250;

// The network's normalized outputs, `frames` x n_aus row-major, for output frames at
// fps.time_of(n), not de-normalized or clamped: what the predictor and the trainer's
// validation both use. The features' per-frame parameters must match the network's; their
// window_ms is ignored (the network's own is used).
std::vector<float> predict_normalized(AuNetworkImpl& network, const features::AutocorrelationFrames& features,
                                      FrameRate fps, std::int64_t frames, int batch, ProgressSink& progress);
// The same from rows read in increasing order (the predictor asks for them so): a table,
// or a FeatureStream.
std::vector<float> predict_normalized(AuNetworkImpl& network, features::FeatureRows& features, FrameRate fps,
                                      std::int64_t frames, int batch, ProgressSink& progress);

// Where a sequence network's output for time t lies: between audio frames `frame` and
// `next_frame` (in [-kSequenceMarginFrames, count + kSequenceMarginFrames)), `weight` of
// the way to the next. Shared by the predictor and the trainer so both read the same spot.
struct SequencePosition {
  std::int64_t frame = 0, next_frame = 0;
  double weight = 0;
};
SequencePosition sequence_position(double t_seconds, const features::FeatureConfig& config, std::int64_t count);

// frames = fps.frames_covering(audio duration); every frame valid, confidence 1. Streams
// the audio twice (above); InputError for a source without a rate or channels.
AuTrack predict_track(const Model& model, const AudioSource& audio, const PredictOptions& options,
                      ProgressSink& progress);
// The same for a clip in memory.
AuTrack predict_track(const Model& model, const AudioClip& clip, const PredictOptions& options,
                      ProgressSink& progress);

// The same from precomputed features (for evaluation over many clips): `frames` output
// frames at options.fps. The features' config must equal the model's (UsageError).
AuTrack predict_track(const Model& model, const features::AutocorrelationFrames& features,
                      std::int64_t frames, const PredictOptions& options, ProgressSink& progress);

}  // namespace voiceface::model
