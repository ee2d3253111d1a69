// The audio stage as a stream (audio/audio_source.h): an AudioFile gives, block by block,
// exactly the samples decode_audio holds, through libsndfile (FLAC, WAV) and through
// FFmpeg (MP3, the audio of an MP4), read in blocks of awkward sizes; it refuses what
// decode_audio refuses, with the same message, and notices a file replaced between its
// passes. AnalysisStream gives to_analysis's samples bit for bit whatever its block size.
#include <gtest/gtest.h>

#include <vector>

#include "audio/audio_source.h"
#include "audio/decode.h"
#include "audio/resample.h"
#include "audio_test_util.h"
#include "common/error.h"
#include "support/test_support.h"

namespace voiceface {
namespace {
namespace fs = std::filesystem;
using testing::ScratchDir;

const fs::path& take() {
  static const fs::path path = testing::ravdess_takes().at(0).audio;
  return path;
}

// Everything a stream gives, read `sizes[i % sizes.size()]` frames at a time.
std::vector<float> read_all(AudioStream& stream, int channels, const std::vector<std::int64_t>& sizes) {
  std::vector<float> all, block;
  for (std::size_t i = 0;; ++i) {
    const std::int64_t want = sizes[i % sizes.size()];
    block.resize(static_cast<std::size_t>(want * channels));
    const std::int64_t got = stream.read(block.data(), want);
    all.insert(all.end(), block.begin(), block.begin() + got * channels);
    if (got < want) return all;
  }
}

// The files the stream is checked on: one per decoder and layout.
class StreamedFiles : public ::testing::Test {
protected:
  std::vector<fs::path> files() {
    const fs::path stereo = scratch_ / "stereo-44k.wav";
    testing::make_fixture("sox", {take().string(), stereo.string(), "remix", "1", "1v-0.5", "rate", "44100"});
    const fs::path mp3 = scratch_ / "take.mp3";
    testing::make_fixture("ffmpeg", {"-nostdin", "-v", "error", "-y", "-i", take().string(), "-c:a", "libmp3lame",
                                     "-b:a", "96k", mp3.string()});
    const fs::path mp4 = scratch_ / "take.mp4";
    testing::make_fixture("ffmpeg", {"-nostdin", "-v", "error", "-y", "-i", take().string(), "-ac", "2", "-c:a", "aac",
                                     mp4.string()});
    return {take(), stereo, mp3, mp4};
  }
  ScratchDir scratch_;
};

TEST_F(StreamedFiles, GiveExactlyWhatDecodeAudioHolds) {
  for (const fs::path& path : files()) {
    SCOPED_TRACE(path.string());
    const AudioClip clip = decode_audio(path);
    const AudioFile file(path);
    EXPECT_EQ(file.info().source, clip.source);
    EXPECT_EQ(file.info().sample_rate, clip.sample_rate);
    EXPECT_EQ(file.info().channels, clip.channels);
    EXPECT_EQ(file.info().frames, clip.frames());
    EXPECT_EQ(file.info().duration_seconds(), clip.duration_seconds());
    // Blocks that straddle libsndfile's 16384-frame reads and MP3's 1152-sample frames.
    for (const std::vector<std::int64_t>& sizes :
         {std::vector<std::int64_t>{1}, {7, 1151, 16385}, {std::int64_t{1} << 22}}) {
      const auto stream = file.open();
      const std::vector<float> streamed = read_all(*stream, clip.channels, sizes);
      ASSERT_EQ(streamed.size(), clip.samples.size()) << "first block " << sizes[0];
      EXPECT_TRUE(streamed == clip.samples) << "first block " << sizes[0];
      float after[2];
      EXPECT_EQ(stream->read(after, 1), 0);  // and nothing past the end
    }
  }
}

TEST_F(StreamedFiles, RefuseWhatDecodeAudioRefusesWithItsMessage) {
  const fs::path text = scratch_ / "notes.wav";
  testing::write_text(text, "RIFF....WAVE but not really a wave file at all");
  const fs::path empty = scratch_ / "empty.flac";
  testing::write_text(empty, "");
  for (const fs::path& path : {text, empty, scratch_ / "missing.wav"}) {
    std::string whole, streamed;
    try {
      decode_audio(path);
    } catch (const InputError& e) {
      whole = e.what();
    }
    try {
      AudioFile{path};
    } catch (const InputError& e) {
      streamed = e.what();
    }
    EXPECT_FALSE(whole.empty()) << path;
    EXPECT_EQ(streamed, whole);
  }
}

TEST_F(StreamedFiles, NoticeAFileReplacedBetweenPasses) {
  const fs::path path = scratch_ / "take.wav";
  testing::make_fixture("sox", {take().string(), path.string()});
  const AudioFile file(path);
  testing::make_fixture("sox", {take().string(), path.string(), "trim", "0", "1"});  // a second, not 3.6
  const auto stream = file.open();
  std::vector<float> block(static_cast<std::size_t>(file.info().frames));
  try {
    stream->read(block.data(), file.info().frames);
    FAIL() << "a shorter file passed for the one measured";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("changed while it was being read"), std::string::npos) << e.what();
  }
}

TEST_F(StreamedFiles, AnalysisStreamIsToAnalysisBitForBit) {
  const fs::path mono16k = scratch_ / "mono-16k.wav";  // the rate the analysis already has: a copy
  testing::make_fixture("sox", {take().string(), mono16k.string(), "rate", "16000"});
  std::vector<fs::path> paths = files();
  paths.push_back(mono16k);
  for (const fs::path& path : paths) {
    SCOPED_TRACE(path.string());
    const AudioClip clip = decode_audio(path);
    const std::vector<float> reference =
        resample_mono(downmix_to_mono(clip), clip.sample_rate, AnalysisSignal::kSampleRate);
    EXPECT_EQ(to_analysis(clip).samples, reference);
    const AudioFile file(path);
    // 65536 analysis samples at a time reach libswresample: blocks of 1, 4097 and 65537
    // frames end everywhere but on those boundaries.
    for (const std::int64_t block : {std::int64_t{1}, std::int64_t{4097}, std::int64_t{65537}}) {
      AnalysisStream stream(file, block);
      EXPECT_EQ(stream.size(), static_cast<std::int64_t>(reference.size()));
      std::vector<float> streamed;
      while (stream.next(streamed)) {
      }
      ASSERT_EQ(streamed.size(), reference.size()) << "block " << block;
      EXPECT_TRUE(streamed == reference) << "block " << block;
    }
  }
}

}  // namespace
}  // namespace voiceface
