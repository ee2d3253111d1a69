// The predictor: right frame counts on real takes, robustness to odd inputs, and the
// shared per-frame computation giving what the plain windowed network gives.
#include "model/predictor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "audio/decode.h"
#include "audio/resample.h"
#include "common/error.h"
#include "features/loudness.h"
#include "support/test_support.h"

namespace voiceface::model {
namespace {

using voiceface::testing::ScratchDir;

// A random-init model that went through a file, as a trained one would.
Model saved_and_loaded(Architecture arch, int window_ms, const ScratchDir& dir) {
  torch::manual_seed(21);
  ModelSpec spec;
  spec.arch = arch;
  spec.features.window_ms = window_ms;
  spec.aus = {"AU06", "AU12", "AU25", "AU26"};
  Model m = make_model(spec);
  // Centre the de-normalized outputs inside 0-5 so clamping does not hide differences.
  m.targets.mean = {2.5f, 2.5f, 2.5f, 2.5f};
  m.targets.stddev = {4.0f, 4.0f, 4.0f, 4.0f};
  const auto path = dir / (to_string(arch) + ".vfm");
  save_model(m, path);
  return load_model(path);
}

AudioClip first_take() { return decode_audio(voiceface::testing::ravdess_takes().at(0).audio); }

// sox-converted copy of the first RAVDESS take: a real file at another rate / layout.
AudioClip converted_take(const ScratchDir& dir, const std::string& name, const std::vector<std::string>& effects) {
  const auto out = dir / name;
  std::vector<std::string> args{voiceface::testing::ravdess_takes().at(0).audio.string(), out.string()};
  args.insert(args.end(), effects.begin(), effects.end());
  const auto r = voiceface::testing::run_program("sox", args);
  if (r.exit_code != 0) throw std::runtime_error("sox failed: " + r.err);
  return decode_audio(out);
}

void expect_valid_track(const AuTrack& track, const AudioClip& clip, FrameRate fps) {
  EXPECT_EQ(track.frames(), fps.frames_covering(clip.duration_seconds()));
  EXPECT_EQ(track.rate(), fps);
  EXPECT_EQ(track.au_names(), (std::vector<std::string>{"AU06", "AU12", "AU25", "AU26"}));
  for (std::int64_t f = 0; f < track.frames(); ++f) {
    ASSERT_TRUE(track.valid(f));
    for (std::size_t a = 0; a < 4; ++a) {
      const float v = track.value(f, a);
      ASSERT_TRUE(std::isfinite(v));
      ASSERT_GE(v, 0.0f);
      ASSERT_LE(v, 5.0f);
    }
  }
}

TEST(Predictor, RealTakeGivesOneFramePerVideoFrame) {
  ScratchDir dir;
  const AudioClip clip = first_take();
  NullProgress quiet;
  for (const Architecture arch : all_architectures()) {
    const Model m = saved_and_loaded(arch, 520, dir);
    for (const FrameRate fps : {FrameRate{30, 1}, FrameRate{30000, 1001}, FrameRate{25, 1}}) {
      PredictOptions options;
      options.fps = fps;
      options.threads = 1;  // tests share the CPU with each other: one thread each
      const AuTrack track = predict_track(m, clip, options, quiet);
      expect_valid_track(track, clip, fps);
      EXPECT_NEAR(static_cast<double>(track.frames()), clip.duration_seconds() * fps.fps(), 1.0);
    }
  }
}

// The shared path (frame stage once per audio frame, windows sliced from it, batched)
// against the plain one: copy_window + forward() per output frame.
TEST(Predictor, SharedFrameStageMatchesPlainWindowedForward) {
  ScratchDir dir;
  const AudioClip clip = first_take();
  auto features = features::autocorrelation_frames(to_analysis(clip), features::FeatureConfig{});
  // The first 1.2 s of speech are enough (windows padded at both ends, many batches) and
  // keep the plain per-window forward of the big CNNs affordable.
  const double seconds = 1.2;
  features.count = 150;
  features.values.resize(150 * 32);
  NullProgress quiet;
  for (const Architecture arch : all_architectures()) {
    for (const int window_ms : {520, 1040}) {
      const Model m = saved_and_loaded(arch, window_ms, dir);
      if (m.network->reads_sequences()) continue;  // no windows: see SequenceChunksMatchOnePass
      auto config = features.config;
      config.window_ms = window_ms;
      auto f = features;
      f.config = config;
      PredictOptions options;
      options.fps = FrameRate{30000, 1001};
      options.batch = 7;  // many batches, so batch edges are exercised
      options.threads = 2;
      const std::int64_t frames = options.fps.frames_covering(seconds);
      const AuTrack shared = predict_track(m, f, frames, options, quiet);

      const std::int64_t T = config.window_frames();
      torch::Tensor windows = torch::empty({frames, 1, T, 32});
      for (std::int64_t n = 0; n < frames; ++n)
        features::copy_window(f, features::window_start(options.fps.time_of(n), config),
                              windows.data_ptr<float>() + n * T * 32);
      torch::NoGradGuard no_grad;
      m.network->eval();
      const torch::Tensor plain = m.network->forward(windows);
      double max_diff = 0.0, spread = 0.0;
      for (std::int64_t n = 0; n < frames; ++n)
        for (std::size_t a = 0; a < 4; ++a) {
          const float expected = std::clamp(plain[n][static_cast<std::int64_t>(a)].item<float>() * 4.0f + 2.5f, 0.0f, 5.0f);
          max_diff = std::max(max_diff, static_cast<double>(std::abs(shared.value(n, a) - expected)));
          if (n > 0) spread += std::abs(shared.value(n, a) - shared.value(n - 1, a));
        }
      EXPECT_LT(max_diff, 1e-4) << to_string(arch) << " " << window_ms;
      EXPECT_GT(spread, 0.0) << to_string(arch) << ": the outputs vary over the take";

      PredictOptions one_batch = options;
      one_batch.batch = 4096;
      one_batch.threads = 1;
      const AuTrack whole = predict_track(m, f, frames, one_batch, quiet);
      for (std::int64_t n = 0; n < frames; ++n)
        for (std::size_t a = 0; a < 4; ++a) ASSERT_NEAR(whole.value(n, a), shared.value(n, a), 1e-4);
    }
  }
}

// A sequence network reads a long file in chunks with context (predictor.h); that must
// give what one pass over the whole file gives.
TEST(Predictor, SequenceChunksMatchOnePass) {
  ScratchDir dir;
  const Model m = saved_and_loaded(Architecture::cnn_bilstm_seq, 520, dir);
  // ~42 s of real speech: the first take twelve times over, several chunks, three or more
  // of the same length (read together as one batch).
  const auto take = features::autocorrelation_frames(to_analysis(first_take()), m.spec.features);
  features::AutocorrelationFrames f = take;
  for (int i = 1; i < 12; ++i) f.values.insert(f.values.end(), take.values.begin(), take.values.end());
  f.count = 12 * take.count;
  ASSERT_GT(f.count + 2 * kSequenceMarginFrames, 5 * kSequenceChunkFrames);
  const FrameRate fps{30000, 1001};
  const std::int64_t frames = fps.frames_covering(static_cast<double>(f.count) * 0.008);
  NullProgress quiet;
  at::set_num_threads(1);
  const std::vector<float> chunked = predict_normalized(*m.network, f, fps, frames, 64, quiet);

  // One pass: every audio frame of [-margin, count + margin) at once, interpolated here.
  torch::NoGradGuard no_grad;
  m.network->eval();
  const std::int64_t margin = kSequenceMarginFrames, length = f.count + 2 * margin;
  torch::Tensor rows = torch::zeros({length, 32});
  std::memcpy(rows.data_ptr<float>() + margin * 32, f.values.data(), f.values.size() * sizeof(float));
  const torch::Tensor out =
      m.network->sequence_stage(m.network->frame_stage(rows).unsqueeze(0)).squeeze(0).contiguous();
  double max_diff = 0.0;
  for (std::int64_t n = 0; n < frames; ++n) {
    const SequencePosition at = sequence_position(fps.time_of(n), f.config, f.count);
    for (std::int64_t a = 0; a < 4; ++a) {
      const double expected = (1 - at.weight) * out[at.frame + margin][a].item<double>() +
                              at.weight * out[at.next_frame + margin][a].item<double>();
      max_diff = std::max(max_diff, std::abs(expected - chunked[static_cast<std::size_t>(n * 4 + a)]));
    }
  }
  EXPECT_LT(max_diff, 1e-4);
}

TEST(Predictor, SequencePositionsFollowTheAudioFrames) {
  const features::FeatureConfig config;
  // Audio frame i is centred at i * 8 ms + 8 ms.
  SequencePosition at = sequence_position(0.008 + 10 * 0.008, config, 100);
  EXPECT_EQ(at.frame, 10);
  EXPECT_NEAR(at.weight, 0.0, 1e-9);
  at = sequence_position(0.008 + 10.25 * 0.008, config, 100);
  EXPECT_EQ(at.frame, 10);
  EXPECT_EQ(at.next_frame, 11);
  EXPECT_NEAR(at.weight, 0.25, 1e-9);
  at = sequence_position(0.0, config, 100);  // before frame 0's centre: in the silent margin
  EXPECT_EQ(at.frame, -1);
  at = sequence_position(100.0, config, 100);  // far past the end: the margin's last frame
  EXPECT_EQ(at.frame, 100 + kSequenceMarginFrames - 1);
  EXPECT_EQ(at.next_frame, at.frame);
}

TEST(Predictor, OddInputsWork) {
  ScratchDir dir;
  for (const auto& [arch, window_ms] : {std::pair{Architecture::cnn_bilstm, 1040}, std::pair{Architecture::cnn_bilstm_seq, 520}}) {
  SCOPED_TRACE(to_string(arch));
  const Model m = saved_and_loaded(arch, window_ms, dir);
  NullProgress quiet;
  PredictOptions options;
  options.threads = 1;

  AudioClip shorter;  // 0.1 s: far shorter than a 1040 ms window
  shorter.source = "short";
  shorter.sample_rate = 48000;
  shorter.channels = 1;
  const AudioClip take = first_take();
  shorter.samples.assign(take.samples.begin() + 48000, take.samples.begin() + 52800);
  expect_valid_track(predict_track(m, shorter, options, quiet), shorter, options.fps);
  EXPECT_EQ(predict_track(m, shorter, options, quiet).frames(), 3);

  AudioClip tiny = shorter;  // under one 16 ms analysis frame
  tiny.samples.resize(100);
  expect_valid_track(predict_track(m, tiny, options, quiet), tiny, options.fps);

  AudioClip silence;
  silence.source = "silence";
  silence.sample_rate = 44100;
  silence.channels = 2;
  silence.samples.assign(2 * 44100 * 2, 0.0f);
  const AuTrack quiet_track = predict_track(m, silence, options, quiet);
  expect_valid_track(quiet_track, silence, options.fps);
  // Silence everywhere gives the same input for every frame away from the ends.
  EXPECT_NEAR(quiet_track.value(20, 0), quiet_track.value(40, 0), 1e-5);

  for (const auto& [name, effects] : std::vector<std::pair<std::string, std::vector<std::string>>>{
           {"8k.wav", {"rate", "8000"}},
           {"96k.wav", {"rate", "96000"}},
           {"stereo.wav", {"channels", "2"}},
           {"8k-stereo.flac", {"rate", "8000", "channels", "2"}}}) {
    const AudioClip clip = converted_take(dir, name, effects);
    expect_valid_track(predict_track(m, clip, options, quiet), clip, options.fps);
  }

  AudioClip empty;
  empty.source = "empty.wav";
  empty.sample_rate = 16000;
  empty.channels = 1;
  EXPECT_EQ(predict_track(m, empty, options, quiet).frames(), 0);
  AudioClip broken;
  broken.source = "broken.wav";
  try {
    predict_track(m, broken, options, quiet);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("broken.wav: ", 0), 0u) << e.what();
  }
  }
}

TEST(Predictor, OutputsAreClampedAndDeNormalized) {
  ScratchDir dir;
  Model m = saved_and_loaded(Architecture::lstm, 520, dir);
  const AudioClip clip = first_take();
  NullProgress quiet;
  PredictOptions options;
  options.threads = 1;
  options.rest_in_pauses = false;  // the network's values, not the mouth's rest in the pauses
  m.targets.mean = {100.0f, -100.0f, 1.25f, 1.25f};
  m.targets.stddev = {1.0f, 1.0f, 1e-6f, 1e-6f};
  const AuTrack track = predict_track(m, clip, options, quiet);
  for (std::int64_t f = 0; f < track.frames(); ++f) {
    ASSERT_EQ(track.value(f, 0), 5.0f);
    ASSERT_EQ(track.value(f, 1), 0.0f);
    ASSERT_NEAR(track.value(f, 2), 1.25f, 1e-3f);  // a tiny deviation leaves the mean
  }
}

TEST(Predictor, ReportsProgressAndRefusesMismatchedFeatures) {
  struct Recorder : ProgressSink {
    std::string step;
    long total = -1, last = -1;
    int ends = 0;
    void begin(const std::string& s, long t) override { step = s, total = t; }
    void advance(long done) override { last = done; }
    void end() override { ++ends; }
  } progress;
  ScratchDir dir;
  const Model m = saved_and_loaded(Architecture::lstm, 520, dir);
  const AudioClip clip = first_take();
  PredictOptions one_thread;
  one_thread.threads = 1;
  for (const Architecture arch : {Architecture::lstm, Architecture::cnn_bilstm_seq}) {
    progress.step.clear();
    progress.total = progress.last = -1;
    progress.ends = 0;
    const AuTrack track = predict_track(saved_and_loaded(arch, 520, dir), clip, one_thread, progress);
    EXPECT_EQ(progress.step, "predict");
    EXPECT_EQ(progress.total, track.frames());
    EXPECT_EQ(progress.last, track.frames());
    EXPECT_EQ(progress.ends, 1);
  }

  features::FeatureConfig other;
  other.window_ms = 1040;
  features::AutocorrelationFrames f;
  f.config = other;
  EXPECT_THROW(predict_track(m, f, 10, PredictOptions{}, progress), UsageError);
  PredictOptions bad;
  bad.threads = -1;
  EXPECT_THROW(predict_track(m, clip, bad, progress), UsageError);
}

TEST(Predictor, LeavesATrainingNetworkTraining) {
  ScratchDir dir;
  const Model m = saved_and_loaded(Architecture::lstm, 520, dir);
  m.network->train();
  NullProgress quiet;
  PredictOptions one_thread;
  one_thread.threads = 1;
  predict_track(m, first_take(), one_thread, quiet);
  EXPECT_TRUE(m.network->is_training());
}

}  // namespace
}  // namespace voiceface::model

namespace voiceface::model {
namespace {

// Two real takes with a second of digital silence between them, as TTS leaves between
// phrases.
AudioClip takes_with_a_silent_second() {
  const AudioClip a = decode_audio(voiceface::testing::ravdess_takes().at(0).audio);
  const AudioClip b = decode_audio(voiceface::testing::ravdess_takes().at(1).audio);
  AudioClip joined = a;
  joined.samples.insert(joined.samples.end(), static_cast<std::size_t>(a.sample_rate * a.channels), 0.0f);
  joined.samples.insert(joined.samples.end(), b.samples.begin(), b.samples.end());
  return joined;
}

TEST(Predictor, TheMouthRestsInDigitalSilenceAndNowhereElse) {
  const AudioClip clip = takes_with_a_silent_second();
  const Model model = load_default_model();
  PredictOptions options;
  options.threads = 1;
  NullProgress quiet;
  const AuTrack rested = predict_track(model, clip, options, quiet);
  options.rest_in_pauses = false;
  const AuTrack raw = predict_track(model, clip, options, quiet);
  ASSERT_EQ(rested.frames(), raw.frames());
  const std::size_t au25 = *rested.index_of("AU25"), au26 = *rested.index_of("AU26");
  const double gap_start = decode_audio(voiceface::testing::ravdess_takes().at(0).audio).duration_seconds();
  // The sound at each frame, measured apart from the predictor: where the mouth was
  // rested it must be 40 dB or more below the loudest frame.
  const std::vector<float> loudness = features::loudness_envelope(to_analysis(clip).samples, model.spec.features,
                                                                  rested.rate(), rested.frames());
  const float loudest = *std::max_element(loudness.begin(), loudness.end());
  int in_gap = 0, rested_in_sound = 0, rested_frames = 0, rested_elsewhere = 0;
  for (std::int64_t n = 0; n < rested.frames(); ++n) {
    const double t = rested.rate().time_of(n);
    const float opening = rested.value(n, au25) + rested.value(n, au26);
    const float raw_opening = raw.value(n, au25) + raw.value(n, au26);
    // The AUs that do not open the mouth are never touched.
    EXPECT_FLOAT_EQ(rested.value(n, 0), raw.value(n, 0));
    EXPECT_FLOAT_EQ(rested.value(n, 1), raw.value(n, 1));
    if (t > gap_start + 0.05 && t < gap_start + 0.95) {
      ++in_gap;
      EXPECT_LE(opening, kRestMouthOpening + 1e-5f) << "frame " << n;
      if (raw_opening > kRestMouthOpening) {
        ++rested_frames;
        // Scaled together: the lips-part / jaw-drop proportion is kept.
        EXPECT_NEAR(rested.value(n, au25) * raw.value(n, au26), raw.value(n, au25) * rested.value(n, au26), 1e-4);
      }
    }
    if (opening != raw_opening) {
      if (loudness[static_cast<std::size_t>(n)] > 0.01f * loudest) ++rested_in_sound;
      if (t < gap_start || t > gap_start + 1.0) ++rested_elsewhere;  // the takes' own pauses
    }
  }
  EXPECT_GE(in_gap, 25);
  EXPECT_EQ(rested_in_sound, 0) << "the mouth was rested where there is sound";
  std::cerr << rested_frames << " of " << in_gap << " frames of the silent second and " << rested_elsewhere
            << " frames of the takes' own pauses were rested\n";
}

}  // namespace
}  // namespace voiceface::model

namespace voiceface::model {
namespace {

// The product's path for a file (make, predict): the audio streamed twice, the features
// computed as the network reads them, never the whole signal held. It must give the track
// the features of the whole file give. The input is ~25 s of real speech (seven takes
// joined by sox, with their own pauses) so that a sequence network reads it in several
// chunks with context, and a window network in many batches; the built-in model is the
// real thing, a window architecture covers the other reading order.
TEST(Predictor, StreamedFileGivesTheWholeFileTrack) {
  ScratchDir dir;
  const auto takes = voiceface::testing::ravdess_takes();
  const auto path = dir / "seven-takes.wav";
  std::vector<std::string> args;
  for (std::size_t i = 0; i < 7; ++i) args.push_back(takes.at(i * 3).audio.string());
  args.push_back(path.string());
  ASSERT_EQ(voiceface::testing::run_program("sox", args).exit_code, 0);

  const AudioFile file(path);
  const AudioClip clip = decode_audio(path);
  ASSERT_GT(file.info().duration_seconds(), 20.0);
  std::vector<std::pair<std::string, Model>> models;
  models.emplace_back("built-in", load_default_model());
  models.emplace_back("cnn-bilstm", saved_and_loaded(Architecture::cnn_bilstm, 520, dir));
  ASSERT_TRUE(models[0].second.network->reads_sequences());
  NullProgress quiet;
  for (const auto& [name, m] : models) {
    PredictOptions options;
    options.threads = 1;
    options.fps = FrameRate{30000, 1001};
    const auto whole_features = features::autocorrelation_frames(to_analysis(clip), m.spec.features);
    ASSERT_GT(whole_features.count, 3 * kSequenceChunkFrames);
    const std::int64_t frames = options.fps.frames_covering(clip.duration_seconds());
    const AuTrack whole = predict_track(m, whole_features, frames, options, quiet);
    const AuTrack streamed = predict_track(m, file, options, quiet);
    ASSERT_EQ(streamed.frames(), whole.frames()) << name;
    ASSERT_EQ(streamed.au_names(), whole.au_names()) << name;
    double max_diff = 0.0, spread = 0.0;
    for (std::int64_t n = 0; n < whole.frames(); ++n)
      for (std::size_t a = 0; a < whole.au_names().size(); ++a) {
        max_diff = std::max(max_diff, static_cast<double>(std::abs(streamed.value(n, a) - whole.value(n, a))));
        if (n > 0) spread += std::abs(whole.value(n, a) - whole.value(n - 1, a));
      }
    EXPECT_LE(max_diff, 1e-6) << name;
    EXPECT_GT(spread, 1.0) << name << ": the track moves, so equal tracks say something";
  }
}

}  // namespace
}  // namespace voiceface::model
