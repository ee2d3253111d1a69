// The video of a streamed file (make and render read an AudioFile, whose sound the muxer
// decodes again as the frames go by) against the video of the same file decoded whole:
// the same bytes, and, read back as a player reads it, the frame count, the durations, the
// start at 0, the index in front and the sound of the file.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>

#include "audio/decode.h"
#include "mux/mp4_probe.h"
#include "pipeline/render_job.h"
#include "support/test_support.h"

namespace voiceface {
namespace {
namespace fs = std::filesystem;
using testing::ScratchDir;

std::string bytes_of(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// A track that moves the mouth, so the frames differ from each other.
AuTrack moving_track(FrameRate rate, std::int64_t frames) {
  AuTrack track(rate, {"AU06", "AU12", "AU25", "AU26"}, frames);
  for (std::int64_t n = 0; n < frames; ++n) track.set_value(n, 3, static_cast<float>(2.5 + 2.5 * std::sin(0.3 * n)));
  return track;
}

void render(const AudioSource& audio, const fs::path& out) {
  const FrameRate rate{30, 1};
  FaceLook look;
  look.style = render::builtin_style("friendly");
  OutputOptions outputs;
  outputs.video = out;
  outputs.threads = 1;
  outputs.overwrite = Overwrite::allow;  // each input replaces the last one's videos
  NullProgress quiet;
  render_face_video(audio, moving_track(rate, rate.frames_covering(audio.info().duration_seconds())), {128, 128}, look,
                    outputs, quiet);
}

TEST(StreamedVideo, IsTheVideoOfTheWholeClipByteForByte) {
  ScratchDir dir;
  const fs::path take = testing::ravdess_takes().at(0).audio;
  const fs::path stereo = dir / "stereo-44k.wav";  // AAC at the file's own rate, two channels
  ASSERT_EQ(testing::run_program("sox", {take.string(), stereo.string(), "remix", "1", "1v-0.5", "rate", "44100"}).exit_code, 0);
  for (const fs::path& input : {take, stereo}) {
    SCOPED_TRACE(input.string());
    const AudioClip clip = decode_audio(input);
    const AudioFile file(input);
    render(ClipSource(clip), dir / "whole.mp4");
    render(file, dir / "streamed.mp4");
    const std::string whole = bytes_of(dir / "whole.mp4"), streamed = bytes_of(dir / "streamed.mp4");
    ASSERT_GT(whole.size(), 1000u);
    EXPECT_TRUE(streamed == whole) << streamed.size() << " bytes streamed, " << whole.size() << " whole";

    // Read back as a player would: the checks the muxer's own tests make.
    const testing::Mp4Info info = testing::probe_mp4(dir / "streamed.mp4");
    EXPECT_TRUE(info.faststart);
    const testing::Mp4StreamInfo* video = info.video();
    const testing::Mp4StreamInfo* audio = info.audio();
    ASSERT_TRUE(video && audio);
    const FrameRate rate{30, 1};
    const std::int64_t frames = rate.frames_covering(clip.duration_seconds());
    EXPECT_EQ(video->decoded_frames, frames);
    EXPECT_DOUBLE_EQ(video->start_time, 0.0);
    EXPECT_DOUBLE_EQ(audio->start_time, 0.0);
    EXPECT_NEAR(video->duration, rate.time_of(frames), 1e-6);
    EXPECT_NEAR(audio->duration, clip.duration_seconds(), 2.0 / clip.sample_rate + 1e-6);
    EXPECT_LT(video->duration - audio->duration, 1.0 / 30);
    EXPECT_EQ(audio->sample_rate, clip.sample_rate);
    EXPECT_EQ(audio->channels, clip.channels);
    EXPECT_LE(std::abs(audio->decoded_samples - clip.frames()), 1024);
  }
}

}  // namespace
}  // namespace voiceface
