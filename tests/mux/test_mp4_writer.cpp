// VideoWriter on real speech (RAVDESS takes, and sox conversions of them to other rates and
// channel counts), checked by demuxing and decoding the result: streams, codecs, sizes,
// rates, frame counts, start times, durations, atom order, the pictures (each frame
// carries its own number, so order and timing are visible), the alpha plane of MOV
// (ProRes 4444) and WebM (VP9), and the decoded sound against the source.
#include <gtest/gtest.h>
#include <sndfile.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "common/error.h"
#include "mux/mp4_probe.h"
#include "mux/mp4_writer.h"
#include "support/test_support.h"

namespace voiceface::mux {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;

struct SndfileClose {
  void operator()(SNDFILE* f) const { sf_close(f); }
};

AudioClip read_wav(const fs::path& path) {
  SF_INFO info{};
  std::unique_ptr<SNDFILE, SndfileClose> file(sf_open(path.c_str(), SFM_READ, &info));
  if (!file) throw std::runtime_error(path.string() + ": " + sf_strerror(nullptr));
  AudioClip clip;
  clip.source = path.string();
  clip.sample_rate = info.samplerate;
  clip.channels = info.channels;
  clip.samples.resize(static_cast<std::size_t>(info.frames * info.channels));
  const sf_count_t got = sf_readf_float(file.get(), clip.samples.data(), info.frames);
  clip.samples.resize(static_cast<std::size_t>(got * info.channels));
  return clip;
}

fs::path first_take() { return testing::ravdess_takes().at(0).audio; }

// Runs sox (fixtures only; the product uses the libraries).
fs::path sox(const std::vector<std::string>& args) {
  const auto result = testing::run_program("sox", args);
  if (result.exit_code != 0) throw std::runtime_error("sox failed: " + result.err);
  return args.back();
}

std::vector<float> channel_of(const AudioClip& clip, int c) {
  std::vector<float> out;
  out.reserve(static_cast<std::size_t>(clip.frames()));
  for (std::int64_t i = 0; i < clip.frames(); ++i) out.push_back(clip.samples[static_cast<std::size_t>(i * clip.channels + c)]);
  return out;
}

// A moving picture that also says which frame it is: a top band of 16 black/white cells
// holding the frame number in binary, a fixed pure-red patch (for the colour matrix),
// and moving gradients plus a moving square so the encoder has real work.
class TestPattern {
public:
  static constexpr int kBits = 16;
  static constexpr int kBandHeight = 32;

  TestPattern(int width, int height)
      : width_(width), height_(height), stride_(static_cast<std::size_t>(width) * 3 + 32),  // padded rows
        pixels_(stride_ * static_cast<std::size_t>(height)) {}

  const std::uint8_t* data() const { return pixels_.data(); }
  std::size_t stride() const { return stride_; }
  int cell_width() const { return width_ / kBits; }

  void draw(std::int64_t n) {
    const int square = static_cast<int>((n * 7) % std::max(1, width_ - 64));
    for (int y = 0; y < height_; ++y) {
      std::uint8_t* row = pixels_.data() + static_cast<std::size_t>(y) * stride_;
      for (int x = 0; x < width_; ++x) {
        std::uint8_t b = static_cast<std::uint8_t>((x + 5 * n) & 255);
        std::uint8_t g = static_cast<std::uint8_t>((y + 3 * n) & 255);
        std::uint8_t r = 96;
        if (y < kBandHeight) {
          const int bit = std::min(x / cell_width(), kBits - 1);
          b = g = r = ((n >> bit) & 1) ? 255 : 0;
        } else if (x < 64 && y >= 48 && y < 112) {
          b = g = 0;
          r = 255;
        } else if (x >= square && x < square + 64 && y >= height_ / 2 && y < height_ / 2 + 64) {
          b = g = r = 240;
        }
        row[3 * x] = b;
        row[3 * x + 1] = g;
        row[3 * x + 2] = r;
      }
    }
  }

  // The frame number a decoded picture carries.
  std::int64_t read_number(const testing::DecodedPicture& p) const {
    std::int64_t number = 0;
    for (int bit = 0; bit < kBits; ++bit) {
      const int x = bit * cell_width() + cell_width() / 2;
      if (p.luma[static_cast<std::ptrdiff_t>(kBandHeight / 2) * p.luma_stride + x] > 125) number |= std::int64_t{1} << bit;
    }
    return number;
  }
  static int red_patch_luma(const testing::DecodedPicture& p) { return p.luma[80 * p.luma_stride + 32]; }

private:
  int width_, height_;
  std::size_t stride_;
  std::vector<std::uint8_t> pixels_;
};

struct Written {
  fs::path path;
  std::int64_t frames = 0;
  int aac_rate = 0;
};

Written write_video(const fs::path& path, const VideoSettings& settings, const AudioClip& clip) {
  TestPattern pattern(settings.width, settings.height);
  Mp4Writer writer(path, settings, clip);
  const auto start = std::chrono::steady_clock::now();
  double drawing = 0;
  for (std::int64_t n = 0; n < writer.frames_needed(); ++n) {
    const auto before = std::chrono::steady_clock::now();
    pattern.draw(n);
    drawing += std::chrono::duration<double>(std::chrono::steady_clock::now() - before).count();
    writer.write_frame(pattern.data(), pattern.stride());
  }
  writer.finish();
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // For people: encode speed on this machine (pattern drawing excluded). Not asserted.
  std::fprintf(stderr, "[ mp4 ] %dx%d @ %s: %lld frames, %.1f frames/s encoding (%.2f s of %.2f s audio)\n",
               settings.width, settings.height, settings.fps.to_string().c_str(),
               static_cast<long long>(writer.frames_written()), writer.frames_written() / (total - drawing),
               total - drawing, clip.duration_seconds());
  return {path, writer.frames_written(), writer.audio_sample_rate()};
}

// Everything the brief promises about a written file, checked by reading it back.
void expect_faithful_mp4(const Written& written, const VideoSettings& settings, const AudioClip& clip,
                         int expected_aac_rate) {
  const std::int64_t frames = settings.fps.frames_covering(clip.duration_seconds());
  ASSERT_EQ(written.frames, frames);
  ASSERT_EQ(written.aac_rate, expected_aac_rate);

  const testing::Mp4Info info = testing::probe_mp4(written.path);
  ASSERT_EQ(info.streams.size(), 2u);
  const testing::Mp4StreamInfo* video = info.video();
  const testing::Mp4StreamInfo* audio = info.audio();
  ASSERT_TRUE(video && audio);

  EXPECT_EQ(video->codec_name, "h264");
  EXPECT_EQ(video->pix_fmt, "yuv420p");
  EXPECT_EQ(video->color_space, "bt709");
  EXPECT_EQ(video->width, settings.width);
  EXPECT_EQ(video->height, settings.height);
  EXPECT_EQ(video->frame_rate, settings.fps) << video->frame_rate.to_string();
  EXPECT_EQ(video->r_frame_rate, settings.fps) << video->r_frame_rate.to_string();
  // Exactly frames_covering: the writer is told to write that many and every one of them
  // must come out (no dropped or duplicated frames, no tolerance needed).
  EXPECT_EQ(video->decoded_frames, frames);
  EXPECT_EQ(video->packets, frames);

  EXPECT_EQ(audio->codec_name, "aac");
  EXPECT_EQ(audio->sample_rate, expected_aac_rate);
  EXPECT_EQ(audio->channels, clip.channels);

  // Both streams start at 0 as a demuxer reports them (after the edit lists: x264's
  // B-frame delay and AAC's 1024 priming samples are hidden there), and the first decoded
  // picture and the first decoded samples are at 0 too.
  EXPECT_DOUBLE_EQ(video->start_time, 0.0);
  EXPECT_DOUBLE_EQ(audio->start_time, 0.0);
  EXPECT_DOUBLE_EQ(video->first_frame_time, 0.0);
  EXPECT_DOUBLE_EQ(audio->first_frame_time, 0.0);

  // The video lasts exactly N/fps; the audio its own length; the video covers the audio
  // and ends less than one frame after it.
  const double frame_seconds = settings.fps.time_of(1);
  EXPECT_NEAR(video->duration, settings.fps.time_of(frames), 1e-6);
  EXPECT_NEAR(audio->duration, clip.duration_seconds(), 2.0 / expected_aac_rate + 1e-6);
  EXPECT_GE(video->duration, audio->duration - 1e-6);
  EXPECT_LT(video->duration - audio->duration, frame_seconds);

  // The index sits in front of the media data.
  ASSERT_FALSE(info.top_level_atoms.empty());
  EXPECT_EQ(info.top_level_atoms.front(), "ftyp");
  EXPECT_TRUE(info.faststart) << "atoms: " << ::testing::PrintToString(info.top_level_atoms);

  // Each picture shows its own frame number, at time number/fps, in order.
  TestPattern pattern(settings.width, settings.height);
  std::int64_t pictures = 0, misnumbered = 0, mistimed = 0;
  int red_luma = -1;
  testing::for_each_video_frame(written.path, [&](const testing::DecodedPicture& p) {
    misnumbered += pattern.read_number(p) != p.index;
    mistimed += std::abs(p.time - settings.fps.time_of(p.index)) > 1e-6;
    if (p.index == 0) red_luma = TestPattern::red_patch_luma(p);
    ++pictures;
  });
  EXPECT_EQ(pictures, frames);
  EXPECT_EQ(misnumbered, 0);
  EXPECT_EQ(mistimed, 0);
  // Pure red in BT.709 limited range is Y = 16 + 219 * 0.2126 = 63 (BT.601 would be 81):
  // the pixels were converted with the matrix the stream is tagged with.
  EXPECT_NEAR(red_luma, 63, 4);

  // The sound: same rate, channels and length (within one AAC frame), and each channel
  // matches the source's with no offset (the priming samples are trimmed exactly).
  const testing::DecodedAudio decoded = testing::decode_audio_track(written.path);
  ASSERT_EQ(decoded.sample_rate, expected_aac_rate);
  ASSERT_EQ(decoded.channels, clip.channels);
  const auto expected_length = static_cast<std::int64_t>(
      std::llround(static_cast<double>(clip.frames()) * expected_aac_rate / clip.sample_rate));
  EXPECT_LE(std::abs(decoded.frames() - expected_length), 1024) << decoded.frames() << " vs " << expected_length;
  for (int c = 0; c < clip.channels; ++c) {
    const std::vector<float> source = testing::resample_mono(channel_of(clip, c), clip.sample_rate, expected_aac_rate);
    const testing::Alignment best = testing::best_alignment(source, decoded.channel(c), 1100);
    EXPECT_EQ(best.lag, 0) << "channel " << c;
    EXPECT_GT(best.correlation, 0.95) << "channel " << c;
  }
}

TEST(Mp4Writer, RavdessTakeAt512x512And30fps) {
  ScratchDir dir;
  const AudioClip clip = read_wav(first_take());
  ASSERT_EQ(clip.sample_rate, 48000);
  VideoSettings settings;  // the defaults: 512x512 at 30 fps
  expect_faithful_mp4(write_video(dir / "take.mp4", settings, clip), settings, clip, 48000);
}

TEST(Mp4Writer, RavdessTakeAt1280x720AndNtscRate) {
  ScratchDir dir;
  const AudioClip clip = read_wav(testing::ravdess_takes().at(1).audio);
  VideoSettings settings;
  settings.width = 1280;
  settings.height = 720;
  settings.fps = FrameRate{30000, 1001};
  expect_faithful_mp4(write_video(dir / "take720.mp4", settings, clip), settings, clip, 48000);
}

TEST(Mp4Writer, StereoAt22050KeepsRateAndKeepsChannelsApart) {
  ScratchDir dir;
  // Left and right are two different takes, so a swap or a mix-down would show.
  const auto takes = testing::ravdess_takes();
  const fs::path wav = sox({"-M", takes.at(2).audio.string(), takes.at(3).audio.string(), "-r", "22050",
                            (dir / "stereo22050.wav").string()});
  const AudioClip clip = read_wav(wav);
  ASSERT_EQ(clip.sample_rate, 22050);
  ASSERT_EQ(clip.channels, 2);
  ASSERT_LT(std::abs(testing::correlation_at(channel_of(clip, 0), channel_of(clip, 1), 0)), 0.5);
  VideoSettings settings;
  expect_faithful_mp4(write_video(dir / "stereo.mp4", settings, clip), settings, clip, 22050);
}

TEST(Mp4Writer, EightKilohertzMonoKeepsItsRate) {
  ScratchDir dir;
  const fs::path wav = sox({first_take().string(), "-r", "8000", (dir / "take8k.wav").string()});
  const AudioClip clip = read_wav(wav);
  ASSERT_EQ(clip.sample_rate, 8000);
  VideoSettings settings;
  expect_faithful_mp4(write_video(dir / "take8k.mp4", settings, clip), settings, clip, 8000);
}

TEST(Mp4Writer, RateAacCannotCarryIsResampled) {
  ScratchDir dir;
  // 37800 Hz (CD-ROM XA audio) is not an AAC rate: it goes up to 44100, losing nothing.
  const fs::path wav = sox({first_take().string(), "-r", "37800", (dir / "take37800.wav").string()});
  const AudioClip clip = read_wav(wav);
  ASSERT_EQ(clip.sample_rate, 37800);
  VideoSettings settings;
  settings.fps = FrameRate{25, 1};
  expect_faithful_mp4(write_video(dir / "take37800.mp4", settings, clip), settings, clip, 44100);
}

TEST(Mp4Writer, AacRateChoice) {
  for (int rate : {7350, 8000, 11025, 16000, 22050, 32000, 44100, 48000, 88200, 96000})
    EXPECT_EQ(Mp4Writer::aac_rate_for(rate), rate);
  EXPECT_EQ(Mp4Writer::aac_rate_for(37800), 44100);
  EXPECT_EQ(Mp4Writer::aac_rate_for(47999), 48000);
  EXPECT_EQ(Mp4Writer::aac_rate_for(6000), 7350);
  EXPECT_EQ(Mp4Writer::aac_rate_for(192000), 48000);
  EXPECT_EQ(Mp4Writer::aac_rate_for(176400), 44100);
  EXPECT_EQ(Mp4Writer::aac_rate_for(100000), 48000);
  EXPECT_THROW(Mp4Writer::aac_rate_for(0), UsageError);
}

// A short generated clip for the error cases: 0.5 s of a 440 Hz tone.
AudioClip tone(double seconds = 0.5, int rate = 48000) {
  AudioClip clip;
  clip.source = "tone";
  clip.sample_rate = rate;
  clip.channels = 1;
  const auto n = static_cast<std::size_t>(seconds * rate);
  for (std::size_t i = 0; i < n; ++i)
    clip.samples.push_back(static_cast<float>(0.3 * std::sin(2 * M_PI * 440.0 * static_cast<double>(i) / rate)));
  return clip;
}

TEST(Mp4WriterErrors, OddOrZeroSizeIsUsageErrorAndCreatesNothing) {
  ScratchDir dir;
  const AudioClip clip = tone();
  for (auto [w, h] : {std::pair{511, 512}, std::pair{512, 511}, std::pair{0, 512}, std::pair{512, 0}, std::pair{-2, 4}}) {
    VideoSettings settings;
    settings.width = w;
    settings.height = h;
    EXPECT_THROW(Mp4Writer(dir / "odd.mp4", settings, clip), UsageError) << w << "x" << h;
  }
  EXPECT_FALSE(fs::exists(dir / "odd.mp4"));
}

TEST(Mp4WriterErrors, BadEncoderSettingsAreUsageErrors) {
  ScratchDir dir;
  const AudioClip clip = tone();
  VideoSettings preset;
  preset.preset = "superduperfast";
  EXPECT_THROW(Mp4Writer(dir / "a.mp4", preset, clip), UsageError);
  VideoSettings crf;
  crf.crf = 60;
  EXPECT_THROW(Mp4Writer(dir / "a.mp4", crf, clip), UsageError);
  AudioClip no_rate = clip;
  no_rate.sample_rate = 0;
  EXPECT_THROW(Mp4Writer(dir / "a.mp4", VideoSettings{}, no_rate), UsageError);
}

TEST(Mp4WriterErrors, MissingDirectoryIsOutputErrorNamingThePath) {
  ScratchDir dir;
  const fs::path target = dir / "no-such-dir" / "out.mp4";
  try {
    Mp4Writer writer(target, VideoSettings{}, tone());
    FAIL() << "no exception";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos) << e.what();
  }
}

TEST(Mp4WriterErrors, FileInPlaceOfDirectoryIsOutputError) {
  // Permissions cannot be tested as root; a regular file where a directory should be fails
  // for everyone.
  ScratchDir dir;
  testing::write_text(dir / "plain-file", "not a directory");
  const fs::path target = dir / "plain-file" / "out.mp4";
  try {
    Mp4Writer writer(target, VideoSettings{}, tone());
    FAIL() << "no exception";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find(target.string()), std::string::npos) << e.what();
  }
}

TEST(Mp4WriterErrors, FullDiskIsOutputErrorNamingThePath) {
  // /dev/full accepts the open and fails every write with ENOSPC.
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  const AudioClip clip = tone(2.0);
  VideoSettings settings;
  settings.width = 256;
  settings.height = 256;
  TestPattern pattern(256, 256);
  try {
    Mp4Writer writer("/dev/full", settings, clip);
    for (std::int64_t n = 0; n < writer.frames_needed(); ++n) {
      pattern.draw(n);
      writer.write_frame(pattern.data(), pattern.stride());
    }
    writer.finish();
    FAIL() << "no exception";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("No space left on device"), std::string::npos) << e.what();
  }
}

TEST(Mp4WriterErrors, EmptyAudioIsInputErrorNamingTheSource) {
  ScratchDir dir;
  AudioClip empty = tone();
  empty.samples.clear();
  try {
    Mp4Writer writer(dir / "empty.mp4", VideoSettings{}, empty);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("tone: ", 0), 0u) << e.what();
  }
}

TEST(Mp4WriterErrors, FinishWithTooFewFramesThrowsAndTheWriterStaysUsable) {
  ScratchDir dir;
  const AudioClip clip = tone(0.5);
  VideoSettings settings;
  settings.width = 64;
  settings.height = 64;
  Mp4Writer writer(dir / "short.mp4", settings, clip);
  ASSERT_EQ(writer.frames_needed(), 15);
  TestPattern pattern(64, 64);
  for (int n = 0; n < 10; ++n) {
    pattern.draw(n);
    writer.write_frame(pattern.data(), pattern.stride());
  }
  try {
    writer.finish();
    FAIL() << "finish() accepted 10 of 15 frames";
  } catch (const std::logic_error& e) {
    EXPECT_NE(std::string(e.what()).find("10 of the 15"), std::string::npos) << e.what();
  }
  for (int n = 10; n < 15; ++n) {
    pattern.draw(n);
    writer.write_frame(pattern.data(), pattern.stride());
  }
  writer.finish();
  EXPECT_EQ(testing::probe_mp4(dir / "short.mp4").video()->decoded_frames, 15);
  EXPECT_THROW(writer.write_frame(pattern.data(), pattern.stride()), std::logic_error);
  EXPECT_THROW(writer.finish(), std::logic_error);
}

TEST(Mp4WriterErrors, RowStrideShorterThanARowIsRejected) {
  ScratchDir dir;
  VideoSettings settings;
  settings.width = 64;
  settings.height = 64;
  Mp4Writer writer(dir / "stride.mp4", settings, tone());
  std::vector<std::uint8_t> pixels(64 * 64 * 3);
  EXPECT_THROW(writer.write_frame(pixels.data(), 64 * 3 - 1), std::invalid_argument);
  EXPECT_THROW(writer.write_frame(nullptr, 64 * 3), std::invalid_argument);
  EXPECT_EQ(writer.frames_written(), 0);
}

// ---------------------------------------------------------------- MOV and WebM, with alpha

// The alpha the alpha tests draw at column x of a `width`-wide frame: 0 in the left
// quarter, 255 in the right half, a linear ramp between.
int alpha_at(int x, int width) {
  const int from = width / 4, to = width / 2;
  if (x < from) return 0;
  if (x >= to) return 255;
  return (x - from) * 255 / (to - from);
}

// The test pattern with that alpha, as BGRA.
class AlphaPattern {
public:
  AlphaPattern(int width, int height)
      : width_(width), height_(height), pattern_(width, height), pixels_(static_cast<std::size_t>(width * height) * 4) {}
  void draw(std::int64_t n) {
    pattern_.draw(n);
    for (int y = 0; y < height_; ++y) {
      const std::uint8_t* in = pattern_.data() + static_cast<std::size_t>(y) * pattern_.stride();
      std::uint8_t* out = pixels_.data() + static_cast<std::size_t>(y * width_) * 4;
      for (int x = 0; x < width_; ++x) {
        out[4 * x] = in[3 * x];
        out[4 * x + 1] = in[3 * x + 1];
        out[4 * x + 2] = in[3 * x + 2];
        out[4 * x + 3] = static_cast<std::uint8_t>(alpha_at(x, width_));
      }
    }
  }
  const std::uint8_t* data() const { return pixels_.data(); }
  std::size_t stride() const { return static_cast<std::size_t>(width_) * 4; }
  const TestPattern& pattern() const { return pattern_; }

private:
  int width_, height_;
  TestPattern pattern_;
  std::vector<std::uint8_t> pixels_;
};

struct AlphaCase {
  Container container;
  const char* video_codec;
  const char* audio_codec;
  int alpha_tolerance;        // ProRes codes alpha losslessly; VP9's is lossy
  double time_tolerance;      // WebM stores milliseconds
  double duration_tolerance;  // WebM's duration counts Opus's 6.5 ms of priming in
};

class AlphaContainers : public ::testing::TestWithParam<AlphaCase> {};

TEST_P(AlphaContainers, FramesAlphaTimingAndSoundSurviveTheRoundTrip) {
  const AlphaCase c = GetParam();
  ScratchDir dir;
  sox({first_take().string(), (dir / "take.wav").string(), "trim", "0", "1.3"});
  const AudioClip clip = read_wav(dir / "take.wav");
  VideoSettings settings;
  settings.width = 256;
  settings.height = 128;
  settings.container = c.container;
  settings.alpha = true;
  const fs::path path = dir / ("out" + extension_of(c.container));
  AlphaPattern pattern(settings.width, settings.height);
  std::int64_t frames = 0;
  {
    VideoWriter writer(path, settings, clip);
    for (std::int64_t n = 0; n < writer.frames_needed(); ++n) {
      pattern.draw(n);
      writer.write_frame(pattern.data(), pattern.stride());
    }
    writer.finish();
    frames = writer.frames_written();
    EXPECT_EQ(writer.audio_sample_rate(), 48000);
  }
  ASSERT_EQ(frames, settings.fps.frames_covering(clip.duration_seconds()));

  const testing::Mp4Info info = testing::probe_mp4(path);
  const testing::Mp4StreamInfo* video = info.video();
  const testing::Mp4StreamInfo* audio = info.audio();
  ASSERT_TRUE(video && audio);
  EXPECT_EQ(video->codec_name, c.video_codec);
  EXPECT_EQ(audio->codec_name, c.audio_codec);
  EXPECT_TRUE(video->alpha) << video->decoded_pix_fmt;
  EXPECT_EQ(video->decoded_frames, frames);
  EXPECT_EQ(audio->channels, 1);
  EXPECT_DOUBLE_EQ(video->first_frame_time, 0.0);
  EXPECT_NEAR(audio->first_frame_time, 0.0, 1e-9);  // the decoder drops Opus's priming
  EXPECT_GE(info.duration, settings.fps.time_of(frames) - 1e-6);
  EXPECT_LE(info.duration, settings.fps.time_of(frames) + c.duration_tolerance + 1e-6);
  if (c.container == Container::mov) {
    EXPECT_TRUE(info.faststart);
  }

  std::int64_t pictures = 0, misnumbered = 0, mistimed = 0, wrong_alpha = 0;
  testing::for_each_video_frame(path, [&](const testing::DecodedPicture& p) {
    misnumbered += pattern.pattern().read_number(p) != p.index;
    mistimed += std::abs(p.time - settings.fps.time_of(p.index)) > c.time_tolerance + 1e-6;
    ASSERT_NE(p.alpha, nullptr);
    for (int y = 40; y < p.height; y += 7)
      for (int x = 0; x < p.width; ++x) {
        // Away from the ramp's corners (a lossy codec rounds them), the alpha drawn.
        if (std::abs(x - p.width / 4) < 3 || std::abs(x - p.width / 2) < 3) continue;
        wrong_alpha += std::abs(p.alpha[y * p.alpha_stride + x] - alpha_at(x, p.width)) > c.alpha_tolerance;
      }
    ++pictures;
  });
  EXPECT_EQ(pictures, frames);
  EXPECT_EQ(misnumbered, 0);
  EXPECT_EQ(mistimed, 0);
  EXPECT_EQ(wrong_alpha, 0);

  // The sound, at 48 kHz: PCM sample for sample; Opus within a frame of the length.
  const testing::DecodedAudio decoded = testing::decode_audio_track(path);
  ASSERT_EQ(decoded.sample_rate, 48000);
  if (c.container == Container::mov) {
    EXPECT_EQ(decoded.frames(), clip.frames());
  }
  EXPECT_LE(std::abs(decoded.frames() - clip.frames()), 960);
  const testing::Alignment best = testing::best_alignment(channel_of(clip, 0), decoded.channel(0), 1100);
  EXPECT_EQ(best.lag, 0);
  EXPECT_GT(best.correlation, 0.95);
}

INSTANTIATE_TEST_SUITE_P(Formats, AlphaContainers,
                         ::testing::Values(AlphaCase{Container::mov, "prores", "pcm_s16le", 1, 0.0, 0.0},
                                           AlphaCase{Container::webm, "vp9", "opus", 6, 0.0005, 0.008}),
                         [](const auto& test) { return to_string(test.param.container); });

TEST(VideoWriter, OpaqueMovAndWebmHaveNoAlphaPlane) {
  ScratchDir dir;
  const AudioClip clip = tone(0.4);
  for (const Container container : {Container::mov, Container::webm}) {
    VideoSettings settings;
    settings.width = 128;
    settings.height = 64;
    settings.container = container;
    const fs::path path = dir / ("opaque" + extension_of(container));
    TestPattern pattern(128, 64);
    VideoWriter writer(path, settings, clip);
    for (std::int64_t n = 0; n < writer.frames_needed(); ++n) {
      pattern.draw(n);
      writer.write_frame(pattern.data(), pattern.stride());
    }
    writer.finish();
    const testing::Mp4Info info = testing::probe_mp4(path);
    EXPECT_FALSE(info.video()->alpha) << to_string(container) << " " << info.video()->decoded_pix_fmt;
    EXPECT_EQ(info.video()->decoded_frames, writer.frames_needed());
  }
}

TEST(Mp4WriterErrors, AlphaInAnMp4IsAUsageError) {
  ScratchDir dir;
  VideoSettings settings;
  settings.alpha = true;
  EXPECT_THROW(VideoWriter(dir / "a.mp4", settings, tone()), UsageError);
  VideoSettings crf;
  crf.container = Container::webm;
  crf.crf = 63;  // VP9's scale goes to 63 ...
  EXPECT_NO_THROW(VideoWriter(dir / "b.webm", crf, tone()));
  crf.crf = 64;  // ... and no further
  EXPECT_THROW(VideoWriter(dir / "c.webm", crf, tone()), UsageError);
  EXPECT_FALSE(fs::exists(dir / "a.mp4"));
}

}  // namespace
}  // namespace voiceface::mux
