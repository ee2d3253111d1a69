// decode_audio on real recordings (every shared RAVDESS take, the pocketsphinx and codec2
// packages' speech), on fixtures made from a real take by sox and ffmpeg in every
// container the product promises, and on broken files.
#include "audio/decode.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <random>
#include <set>

#include "audio/resample.h"
#include "audio_test_util.h"
#include "common/error.h"
#include "support/test_support.h"

namespace voiceface {
namespace {
namespace fs = std::filesystem;
using testing::ScratchDir;

std::vector<std::string> files_under(const fs::path& dir, const std::string& extension = ".wav") {
  std::vector<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file() && entry.path().extension() == extension) files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void write_bytes(const fs::path& path, const std::string& bytes) { testing::write_text(path, bytes); }

// Where the samples of a WAV begin: just past the "data" chunk header.
std::size_t wav_data_offset(const std::string& bytes) {
  std::size_t at = 12;  // past "RIFF" size "WAVE"
  while (at + 8 <= bytes.size()) {
    const std::string id = bytes.substr(at, 4);
    std::uint32_t size = 0;
    for (int i = 3; i >= 0; --i) size = (size << 8) | static_cast<unsigned char>(bytes[at + 4 + static_cast<std::size_t>(i)]);
    if (id == "data") return at + 8;
    at += 8 + size + (size & 1);
  }
  throw std::runtime_error("no data chunk");
}

// Real speech, 48 kHz 16-bit: the first RAVDESS take, the source of every fixture below.
// The fixture keeps it as FLAC; the cases below cut and patch WAV bytes, so sox writes it
// back as 16-bit WAV (the same samples) once per test program, and the 4,044-byte 'FLLR'
// padding chunk that RAVDESS's recorder put between 'fmt ' and 'data' is put back, so the
// header is laid out as the corpus's is.
const fs::path& source_take() {
  static const ScratchDir dir;
  static const fs::path take = [] {
    const fs::path wav = dir / "03-01-03-01-01-01-01.wav";
    testing::make_fixture("sox", {testing::ravdess_takes().at(0).audio.string(), "-b", "16", wav.string()});
    std::string bytes = read_bytes(wav);
    const std::size_t data = wav_data_offset(bytes) - 8;  // sox writes 'data' right after 'fmt '
    const auto le32 = [](std::uint32_t v) {
      return std::string{static_cast<char>(v), static_cast<char>(v >> 8), static_cast<char>(v >> 16),
                         static_cast<char>(v >> 24)};
    };
    constexpr std::uint32_t kPadding = 4044;
    bytes.insert(data, "FLLR" + le32(kPadding) + std::string(kPadding, '\0'));
    bytes.replace(4, 4, le32(static_cast<std::uint32_t>(bytes.size() - 8)));
    write_bytes(wav, bytes);
    return wav;
  }();
  return take;
}

bool on_16_bit_grid(const std::vector<float>& samples) {
  for (float s : samples) {
    const float scaled = s * 32768.0f;
    if (scaled != std::round(scaled)) return false;
  }
  return true;
}

// ---- real recordings ----

// Every take of a RAVDESS directory (the corpus's WAV files, the fixture's FLAC copies)
// decodes to what sox reads in its header: real 48 kHz 16-bit speech of 3 to 5 seconds.
void expect_every_take_decodes(const fs::path& dir, const std::vector<testing::RavdessTake>& takes,
                               const std::string& extension) {
  ASSERT_FALSE(takes.empty());
  // "Every take" means every file on disk, not just those the manifest lists.
  std::set<std::string> listed;
  for (const auto& take : takes) listed.insert(take.audio.string());
  const std::vector<std::string> on_disk = files_under(dir / "audio", extension);
  EXPECT_EQ(listed, std::set<std::string>(on_disk.begin(), on_disk.end()));

  const auto frames = testing::soxi_values("-s", on_disk);
  const auto rates = testing::soxi_values("-r", on_disk);
  const auto channels = testing::soxi_values("-c", on_disk);
  int mono = 0;
  for (std::size_t i = 0; i < on_disk.size(); ++i) {
    SCOPED_TRACE(on_disk[i]);
    const AudioClip clip = decode_audio(on_disk[i]);
    EXPECT_EQ(clip.source, on_disk[i]);
    EXPECT_EQ(clip.sample_rate, 48000);
    EXPECT_EQ(clip.sample_rate, rates[i]);
    EXPECT_EQ(clip.channels, channels[i]);
    EXPECT_EQ(clip.frames(), frames[i]);
    EXPECT_GE(clip.duration_seconds(), 3.0);
    EXPECT_LE(clip.duration_seconds(), 5.0);
    // 16-bit PCM becomes exact multiples of 1/32768, inside [-1, 1).
    EXPECT_TRUE(on_16_bit_grid(clip.samples));
    EXPECT_LT(testing::peak(clip.samples), 1.0f);
    // Speech, not silence: RAVDESS takes peak well above -40 dBFS.
    EXPECT_GT(testing::peak(clip.samples), 0.01f);
    EXPECT_GT(testing::rms(clip.samples), 1e-3);
    if (clip.channels == 1) ++mono;
  }
  // The set is mono but for one dual-mono stereo take (Actor_20 03-01-03-01-02-01-20).
  EXPECT_GE(mono, static_cast<int>(on_disk.size()) - 1);
}

TEST(DecodeRavdess, EveryFixtureTakeDecodesAsTheHeaderSays) {
  expect_every_take_decodes(testing::ravdess_dir(), testing::ravdess_takes(), ".flac");
}

TEST(DecodeRavdess, EveryCorpusTakeDecodesAsTheHeaderSays) {
  VOICEFACE_REQUIRE_CORPUS();
  expect_every_take_decodes(testing::corpus_ravdess_dir(), testing::corpus_ravdess_takes(), ".wav");
}

TEST(DecodeRavdess, TheFixtureHoldsTheCorpusSamplesExactly) {
  // tests/data/ravdess is the corpus re-encoded losslessly: the same samples, bit for bit.
  VOICEFACE_REQUIRE_CORPUS();
  for (const auto& take : testing::ravdess_takes()) {
    SCOPED_TRACE(take.audio);
    const fs::path original = testing::corpus_ravdess_dir() / "audio" / take.audio.parent_path().filename() /
                              take.audio.filename().replace_extension(".wav");
    const AudioClip flac = decode_audio(take.audio), wav = decode_audio(original);
    EXPECT_EQ(flac.sample_rate, wav.sample_rate);
    EXPECT_EQ(flac.channels, wav.channels);
    EXPECT_EQ(flac.samples, wav.samples);
  }
}

void expect_package_speech(const fs::path& dir, const std::string& package, int expected_rate) {
  ASSERT_TRUE(fs::is_directory(dir)) << dir << " missing: install the Debian package " << package;
  const std::vector<std::string> files = files_under(dir);
  ASSERT_FALSE(files.empty());
  const auto frames = testing::soxi_values("-s", files);
  const auto rates = testing::soxi_values("-r", files);
  int at_expected_rate = 0;
  for (std::size_t i = 0; i < files.size(); ++i) {
    SCOPED_TRACE(files[i]);
    const AudioClip clip = decode_audio(files[i]);
    EXPECT_EQ(clip.sample_rate, rates[i]);
    EXPECT_EQ(clip.channels, 1);
    EXPECT_EQ(clip.frames(), frames[i]);
    EXPECT_GT(testing::rms(clip.samples), 1e-3);
    if (clip.sample_rate == expected_rate) ++at_expected_rate;
  }
  // Nearly all are at the package's rate (codec2 has one 16 kHz file among its 8 kHz ones).
  EXPECT_GE(at_expected_rate, static_cast<int>(files.size()) - 1);
}

TEST(DecodePackages, PocketsphinxSpeechAt16kHz) {
  expect_package_speech("/usr/share/pocketsphinx/test/data", "pocketsphinx-testdata", 16000);
}

TEST(DecodePackages, Codec2SpeechAt8kHz) { expect_package_speech("/usr/share/codec2/wav", "codec2-examples", 8000); }

// ---- every container, made from a real take ----

class DecodeFormats : public ::testing::Test {
protected:
  void SetUp() override {
    source_ = decode_audio(source_take());
    ASSERT_EQ(source_.channels, 1);
    ASSERT_EQ(source_.sample_rate, 48000);
  }
  std::string make_with_sox(const std::string& name, std::vector<std::string> effects = {},
                            std::vector<std::string> output_options = {}) {
    const fs::path out = scratch_ / name;
    // -D: no dither, so that gains applied by sox are exact to the last bit.
    std::vector<std::string> args{"-D", source_take().string()};
    args.insert(args.end(), output_options.begin(), output_options.end());
    args.push_back(out.string());
    args.insert(args.end(), effects.begin(), effects.end());
    testing::make_fixture("sox", args);
    return out.string();
  }
  std::string make_with_ffmpeg(const std::string& name, std::vector<std::string> options, bool with_video = false) {
    const fs::path out = scratch_ / name;
    std::vector<std::string> args{"-nostdin", "-v", "error", "-y"};
    if (with_video) {
      // A real video track before the audio, so the decoder has to pick the audio stream.
      args.insert(args.end(), {"-f", "lavfi", "-i", "testsrc=size=160x120:rate=30", "-i", source_take().string(),
                               "-map", "0:v", "-map", "1:a", "-shortest", "-c:v", "libx264", "-preset",
                               "ultrafast", "-pix_fmt", "yuv420p"});
    } else {
      args.insert(args.end(), {"-i", source_take().string()});
    }
    args.insert(args.end(), options.begin(), options.end());
    args.push_back(out.string());
    testing::make_fixture("ffmpeg", args);
    return out.string();
  }
  // A lossy copy must be the same speech: same length to within `length_slack` seconds,
  // and after the best small shift, strongly correlated with the source.
  testing::Alignment expect_lossy_copy(const AudioClip& copy, const std::vector<float>& reference, int rate,
                                       double length_slack, double min_correlation) {
    EXPECT_NEAR(static_cast<double>(copy.frames()), static_cast<double>(reference.size()), length_slack * rate);
    const testing::Alignment best = testing::align(reference, downmix_to_mono(copy), rate, rate / 20);
    EXPECT_GE(best.correlation, min_correlation) << "best lag " << best.lag;
    return best;
  }
  AudioClip source_;
  ScratchDir scratch_;
};

TEST_F(DecodeFormats, StereoWavKeepsEachChannel) {
  const std::string path = make_with_sox("stereo.wav", {"remix", "1", "1v-0.5"});
  const AudioClip clip = decode_audio(path);
  ASSERT_EQ(clip.channels, 2);
  EXPECT_EQ(clip.sample_rate, 48000);
  ASSERT_EQ(clip.frames(), source_.frames());
  const auto left = testing::channel_of(clip, 0), right = testing::channel_of(clip, 1);
  EXPECT_EQ(left, source_.samples);
  for (std::size_t i = 0; i < right.size(); ++i) {
    ASSERT_NEAR(right[i], -0.5f * source_.samples[i], 1.0f / 32768) << "frame " << i;
  }
}

TEST_F(DecodeFormats, SixChannelWavKeepsEachChannel) {
  const std::vector<float> gains{1.0f, 0.5f, -1.0f, 0.0f, 0.25f, -0.25f};
  const std::string path = make_with_sox("six.wav", {"remix", "1", "1v0.5", "1v-1", "0", "1v0.25", "1v-0.25"});
  const AudioClip clip = decode_audio(path);
  ASSERT_EQ(clip.channels, 6);
  ASSERT_EQ(clip.frames(), source_.frames());
  for (int c = 0; c < 6; ++c) {
    const auto channel = testing::channel_of(clip, c);
    double worst = 0.0;
    for (std::size_t i = 0; i < channel.size(); ++i) worst = std::max(worst, std::abs(double(channel[i]) - gains[std::size_t(c)] * source_.samples[i]));
    EXPECT_LE(worst, 1.0 / 32768) << "channel " << c;
  }
}

TEST_F(DecodeFormats, WavSampleEncodingsAllDecodeToTheSameSignal) {
  struct Encoding {
    std::vector<std::string> options;
    double tolerance;
  };
  const std::vector<Encoding> encodings{
      {{"-b", "24"}, 0.0},
      {{"-b", "32"}, 0.0},
      {{"-e", "floating-point", "-b", "32"}, 0.0},
      {{"-e", "floating-point", "-b", "64"}, 0.0},
      {{"-b", "8"}, 1.0 / 128},                 // unsigned 8-bit: the 8-bit quantisation step
      {{"-e", "u-law"}, 0.04},                  // logarithmic: the step grows with level
      {{"-e", "ima-adpcm"}, 0.05},              // adaptive, 4 bits a sample
  };
  int n = 0;
  for (const auto& encoding : encodings) {
    const std::string path = make_with_sox("encoding" + std::to_string(n++) + ".wav", {}, encoding.options);
    SCOPED_TRACE(path + " " + encoding.options.back());
    const AudioClip clip = decode_audio(path);
    EXPECT_EQ(clip.sample_rate, 48000);
    ASSERT_EQ(clip.channels, 1);
    // ADPCM is coded in blocks; the last block may be padded.
    ASSERT_NEAR(double(clip.frames()), double(source_.frames()), encoding.tolerance > 0.04 ? 2048 : 0);
    double worst = 0.0;
    for (std::size_t i = 0; i < std::min(clip.samples.size(), source_.samples.size()); ++i) {
      worst = std::max(worst, std::abs(double(clip.samples[i]) - source_.samples[i]));
    }
    EXPECT_LE(worst, encoding.tolerance);
  }
}

TEST_F(DecodeFormats, FlacIsLossless) {
  const AudioClip clip = decode_audio(make_with_sox("take.flac"));
  EXPECT_EQ(clip.sample_rate, 48000);
  EXPECT_EQ(clip.channels, 1);
  EXPECT_EQ(clip.samples, source_.samples);
}

TEST_F(DecodeFormats, OggVorbisIsTheSameSpeech) {
  const AudioClip clip = decode_audio(make_with_sox("take.ogg"));
  EXPECT_EQ(clip.sample_rate, 48000);
  EXPECT_EQ(clip.channels, 1);
  // Ogg's granule positions give the exact length; Vorbis itself has no delay.
  EXPECT_EQ(clip.frames(), source_.frames());
  const auto best = expect_lossy_copy(clip, source_.samples, 48000, 0.0, 0.99);
  EXPECT_EQ(best.lag, 0);
}

TEST_F(DecodeFormats, OggOpusIsTheSameSpeech) {
  const AudioClip clip = decode_audio(make_with_ffmpeg("take.opus", {"-c:a", "libopus", "-b:a", "64k"}));
  EXPECT_EQ(clip.sample_rate, 48000);
  EXPECT_EQ(clip.channels, 1);
  // Ogg Opus records its pre-skip and final length, so the decoder trims both.
  EXPECT_EQ(clip.frames(), source_.frames());
  const auto best = expect_lossy_copy(clip, source_.samples, 48000, 0.0, 0.99);
  EXPECT_EQ(best.lag, 0);
}

TEST_F(DecodeFormats, Mp3IsTheSameSpeech) {
  const AudioClip clip = decode_audio(make_with_ffmpeg("take.mp3", {"-c:a", "libmp3lame", "-b:a", "128k"}));
  EXPECT_EQ(clip.sample_rate, 48000);
  EXPECT_EQ(clip.channels, 1);
  // LAME's header records the encoder delay and padding, which the decoder removes:
  // the exact length and no shift.
  EXPECT_EQ(clip.frames(), source_.frames());
  const auto best = expect_lossy_copy(clip, source_.samples, 48000, 0.0, 0.99);
  EXPECT_EQ(best.lag, 0);
}

TEST_F(DecodeFormats, M4aAacStereoAt44kHzIsTheSameSpeech) {
  const AudioClip clip =
      decode_audio(make_with_ffmpeg("take.m4a", {"-ar", "44100", "-ac", "2", "-c:a", "aac", "-b:a", "160k"}));
  EXPECT_EQ(clip.sample_rate, 44100);
  ASSERT_EQ(clip.channels, 2);
  // Mono spread to stereo: both channels carry the same speech.
  EXPECT_GT(testing::correlation_at(testing::channel_of(clip, 0), testing::channel_of(clip, 1), 0), 0.999);
  const std::vector<float> reference = resample_mono(source_.samples, 48000, 44100);
  // The MP4 edit list removes AAC's 1024 priming samples, so no shift; the end is not
  // trimmed, so the clip runs up to one 1024-sample AAC frame past the source.
  EXPECT_GE(clip.frames(), static_cast<std::int64_t>(reference.size()));
  EXPECT_LT(clip.frames(), static_cast<std::int64_t>(reference.size()) + 1024);
  const auto best = expect_lossy_copy(clip, reference, 44100, 1024.0 / 44100, 0.99);
  EXPECT_LE(std::abs(best.lag), 1);
}

TEST_F(DecodeFormats, Mp4VideoGivesItsAudioTrack) {
  const std::string path = make_with_ffmpeg("take.mp4", {"-c:a", "aac", "-b:a", "128k"}, /*with_video=*/true);
  const AudioClip clip = decode_audio(path);
  EXPECT_EQ(clip.sample_rate, 48000);
  EXPECT_EQ(clip.channels, 1);
  // As in M4A: no shift, and at most one AAC frame of padding at the end.
  EXPECT_GE(clip.frames(), source_.frames());
  EXPECT_LT(clip.frames(), source_.frames() + 1024);
  const auto best = expect_lossy_copy(clip, source_.samples, 48000, 1024.0 / 48000, 0.99);
  EXPECT_LE(std::abs(best.lag), 1);
}

TEST_F(DecodeFormats, WavCarryingMp3FallsBackToFfmpeg) {
  // libsndfile reads the RIFF container but not the MP3 codec inside it.
  const AudioClip clip = decode_audio(make_with_ffmpeg("mp3-in.wav", {"-c:a", "libmp3lame", "-b:a", "128k", "-f", "wav"}));
  EXPECT_EQ(clip.sample_rate, 48000);
  EXPECT_EQ(clip.channels, 1);
  // Without a LAME header nothing says how long the codec's delay is, so it stays in
  // (about 1100 samples: LAME's 576 plus the decoder's 529) and the clip is that much
  // longer. The search finds the shift rather than assuming it.
  const auto best = expect_lossy_copy(clip, source_.samples, 48000, 0.05, 0.99);
  EXPECT_GT(best.lag, 0);
  EXPECT_LT(best.lag, 2400);
}

TEST_F(DecodeFormats, RelativeNameWithAColonIsAFileNotAProtocol) {
  const std::string mp3 = make_with_ffmpeg("take.mp3", {"-c:a", "libmp3lame"});
  fs::copy_file(mp3, scratch_ / "2024:take.mp3");
  struct WorkingDirectory {  // restores the working directory however the test ends
    fs::path saved = fs::current_path();
    ~WorkingDirectory() { fs::current_path(saved); }
  } restore;
  fs::current_path(scratch_.path());
  const AudioClip clip = decode_audio("2024:take.mp3");
  EXPECT_EQ(clip.source, "2024:take.mp3");
  EXPECT_EQ(clip.frames(), source_.frames());
}

// The policy in decode.h: a WAV cut inside its data gives the whole frames that are there.
TEST_F(DecodeFormats, WavCutInsideItsDataGivesTheSamplesPresent) {
  const std::string bytes = read_bytes(source_take());
  const std::size_t data = wav_data_offset(bytes);
  const std::int64_t kept_frames = 50000;
  const fs::path cut = scratch_ / "cut.wav";
  write_bytes(cut, bytes.substr(0, data + 2 * kept_frames + 1));  // and half a frame
  const AudioClip clip = decode_audio(cut);
  EXPECT_EQ(clip.sample_rate, 48000);
  ASSERT_EQ(clip.frames(), kept_frames);
  EXPECT_TRUE(std::equal(clip.samples.begin(), clip.samples.end(), source_.samples.begin()));
}

TEST_F(DecodeFormats, Mp3CutInHalfGivesTheFirstHalf) {
  const std::string whole = read_bytes(make_with_ffmpeg("whole.mp3", {"-c:a", "libmp3lame", "-b:a", "128k"}));
  const fs::path half = scratch_ / "half.mp3";
  write_bytes(half, whole.substr(0, whole.size() / 2));
  const AudioClip clip = decode_audio(half);
  EXPECT_EQ(clip.sample_rate, 48000);
  // Constant bit rate: half the bytes is half the time, to within a couple of MP3 frames.
  EXPECT_NEAR(double(clip.frames()), double(source_.frames()) / 2, 2 * 1152 + 48000 * 0.001);
  const std::vector<float> first_half(source_.samples.begin(), source_.samples.begin() + clip.frames());
  EXPECT_GE(testing::align(first_half, clip.samples, 48000, 100).correlation, 0.99);
}

// ---- broken input: each is an InputError that names the file ----

void expect_input_error(const fs::path& path, const std::string& problem) {
  try {
    const AudioClip clip = decode_audio(path);
    ADD_FAILURE() << path << " decoded (" << clip.frames() << " frames) instead of failing with: " << problem;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.rfind(path.string() + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(problem), std::string::npos) << message;
  } catch (const std::exception& e) {
    ADD_FAILURE() << path << ": not an InputError: " << e.what();
  }
}

class DecodeBadInput : public ::testing::Test {
protected:
  ScratchDir scratch_;
};

TEST_F(DecodeBadInput, MissingFile) { expect_input_error(scratch_ / "no-such-take.wav", "no such file"); }

TEST_F(DecodeBadInput, EmptyFile) {
  write_bytes(scratch_ / "empty.wav", "");
  expect_input_error(scratch_ / "empty.wav", "empty file");
}

TEST_F(DecodeBadInput, Directory) {
  fs::create_directory(scratch_ / "takes.wav");
  expect_input_error(scratch_ / "takes.wav", "is a directory");
}

TEST_F(DecodeBadInput, DeviceIsNotARegularFile) { expect_input_error("/dev/null", "not a regular file"); }

TEST_F(DecodeBadInput, TextNamedWav) {
  std::string text;
  for (int i = 0; i < 200; ++i) text += "This is a transcript, not a recording. Line " + std::to_string(i) + "\n";
  write_bytes(scratch_ / "transcript.wav", text);
  expect_input_error(scratch_ / "transcript.wav", "not an audio file");
}

TEST_F(DecodeBadInput, RandomBytesNamedMp3) {
  std::mt19937 noise(20240611);
  std::string bytes(64 * 1024, '\0');
  for (auto& b : bytes) b = static_cast<char>(noise() & 0xff);
  write_bytes(scratch_ / "noise.mp3", bytes);
  expect_input_error(scratch_ / "noise.mp3", "");
}

TEST_F(DecodeBadInput, WavCutInsideItsHeader) {
  const std::string bytes = read_bytes(source_take());
  const std::size_t data = wav_data_offset(bytes);
  // Inside the RIFF preamble, the fmt chunk, the padding chunk, the data chunk header, and
  // right at the first sample (a complete header with nothing after it).
  for (std::size_t cut : {std::size_t{4}, std::size_t{11}, std::size_t{12}, std::size_t{20}, std::size_t{36},
                          std::size_t{44}, std::size_t{1000}, data - 6, data - 1, data}) {
    const fs::path path = scratch_ / ("cut-at-" + std::to_string(cut) + ".wav");
    write_bytes(path, bytes.substr(0, cut));
    SCOPED_TRACE(path);
    expect_input_error(path, "");
  }
}

TEST_F(DecodeBadInput, WavWithZeroSamples) {
  // A complete canonical header announcing an empty data chunk.
  std::string header("RIFF\x24\0\0\0WAVEfmt \x10\0\0\0\x01\0\x01\0\x80\xbb\0\0\0\x77\x01\0\x02\0\x10\0data\0\0\0\0", 44);
  write_bytes(scratch_ / "silent.wav", header);
  expect_input_error(scratch_ / "silent.wav", "no audio samples");
}

TEST_F(DecodeBadInput, WavWithCorruptFormatChunk) {
  std::string bytes = read_bytes(source_take()).substr(0, 40000);
  std::string zero_channels = bytes;
  zero_channels[22] = zero_channels[23] = '\0';
  write_bytes(scratch_ / "zero-channels.wav", zero_channels);
  expect_input_error(scratch_ / "zero-channels.wav", "");
  std::string unknown_codec = bytes;
  unknown_codec[20] = '\x34';
  unknown_codec[21] = '\x12';
  write_bytes(scratch_ / "unknown-codec.wav", unknown_codec);
  expect_input_error(scratch_ / "unknown-codec.wav", "");
}

TEST_F(DecodeBadInput, VideoWithoutAudio) {
  const fs::path path = scratch_ / "silent-film.mp4";
  testing::make_fixture("ffmpeg", {"-nostdin", "-v", "error", "-y", "-f", "lavfi", "-i",
                                   "testsrc=size=160x120:rate=30:duration=1", "-c:v", "libx264", "-preset",
                                   "ultrafast", "-pix_fmt", "yuv420p", path.string()});
  expect_input_error(path, "has no audio stream");
}

TEST_F(DecodeBadInput, UnreadableFile) {
  const fs::path path = scratch_ / "locked.wav";
  fs::copy_file(source_take(), path);
  fs::permissions(path, fs::perms::none);
  if (std::FILE* f = std::fopen(path.c_str(), "rb")) {
    std::fclose(f);
    GTEST_SKIP() << "permissions do not stop this user (root?) from reading";
  }
  expect_input_error(path, "cannot open");
}

// ---- libraries print nothing ----

// Points fd 2 at a file for its lifetime, restoring it even when a test assertion throws.
class StderrCapture {
public:
  explicit StderrCapture(const fs::path& file) : file_(file) {
    std::fflush(stderr);
    saved_ = ::dup(2);
    const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 2);
    ::close(fd);
  }
  ~StderrCapture() { restore(); }
  StderrCapture(const StderrCapture&) = delete;
  StderrCapture& operator=(const StderrCapture&) = delete;
  std::string finish() {
    restore();
    return read_bytes(file_);
  }

private:
  void restore() {
    if (saved_ < 0) return;
    std::fflush(stderr);
    ::dup2(saved_, 2);
    ::close(saved_);
    saved_ = -1;
  }
  fs::path file_;
  int saved_ = -1;
};

TEST_F(DecodeFormats, DecodingPrintsNothingOnStderr) {
  // Inputs that make libav talk at its default log level: a probe of garbage, damaged
  // packets, a header cut short, a video track beside the audio.
  const std::string mp4 = make_with_ffmpeg("talk.mp4", {"-c:a", "aac"}, true);
  const std::string mp3 = read_bytes(make_with_ffmpeg("talk.mp3", {"-c:a", "libmp3lame"}));
  std::string damaged = mp3;
  for (std::size_t i = damaged.size() / 3; i < damaged.size() / 3 + 3000; ++i) damaged[i] = static_cast<char>(i * 37);
  write_bytes(scratch_ / "damaged.mp3", damaged);
  write_bytes(scratch_ / "cut.m4a", read_bytes(make_with_ffmpeg("whole.m4a", {"-c:a", "aac"})).substr(0, 5000));
  write_bytes(scratch_ / "text.mp3", "ID3 no, this is just text\n");

  StderrCapture capture(scratch_ / "stderr.txt");
  EXPECT_GT(decode_audio(mp4).frames(), 0);
  EXPECT_GT(decode_audio(scratch_ / "damaged.mp3").frames(), 0);
  for (const char* bad : {"cut.m4a", "text.mp3"}) EXPECT_THROW(decode_audio(scratch_ / bad), InputError);
  EXPECT_EQ(capture.finish(), "");
}

}  // namespace
}  // namespace voiceface
