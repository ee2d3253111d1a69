// `voiceface render` end to end, as a user runs it: a real RAVDESS take (its OpenFace
// track and its audio) to an MP4, demuxed and decoded again; then each look and output
// option on a short excerpt, checked on the frames it writes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/cli_support.h"
#include "mux/mp4_probe.h"
#include "track/openface_csv.h"

namespace voiceface::testing {
namespace {
namespace fs = std::filesystem;

// An AAC frame: the encoder pads the last one, and the decoder may return up to that
// many samples more (or fewer) than the source had.
constexpr std::int64_t kAacFrame = 1024;

// The checks every MP4 voiceface writes must pass: H.264 yuv420p at `size` and `rate`,
// AAC at the source's rate, both starting at 0, the video covering the audio to within a
// frame, index in front, and the decoded sound being the source's.
void expect_faithful_mp4(const fs::path& mp4, const Wav& source, cv::Size size, FrameRate rate) {
  const Mp4Info info = probe_mp4(mp4);
  ASSERT_EQ(info.streams.size(), 2u);
  const Mp4StreamInfo* video = info.video();
  const Mp4StreamInfo* audio = info.audio();
  ASSERT_TRUE(video && audio);

  EXPECT_EQ(video->codec_name, "h264");
  EXPECT_EQ(video->pix_fmt, "yuv420p");
  EXPECT_EQ(video->width, size.width);
  EXPECT_EQ(video->height, size.height);
  EXPECT_EQ(video->frame_rate, rate) << video->frame_rate.to_string();
  const std::int64_t frames = frames_covering(source.frames(), source.sample_rate, rate);
  EXPECT_EQ(video->decoded_frames, frames);
  EXPECT_EQ(video->packets, frames);

  EXPECT_EQ(audio->codec_name, "aac");
  EXPECT_EQ(audio->sample_rate, source.sample_rate);  // 48 kHz: AAC carries it as it is
  EXPECT_EQ(audio->channels, source.channels);

  EXPECT_DOUBLE_EQ(video->start_time, 0.0);
  EXPECT_DOUBLE_EQ(audio->start_time, 0.0);
  EXPECT_DOUBLE_EQ(video->first_frame_time, 0.0);
  EXPECT_DOUBLE_EQ(audio->first_frame_time, 0.0);
  const double frame_seconds = rate.time_of(1);
  EXPECT_NEAR(video->duration, rate.time_of(frames), 1e-6);
  EXPECT_NEAR(video->duration, audio->duration, frame_seconds);
  EXPECT_GE(video->duration + 1e-6, source.seconds());  // the video covers the whole audio

  ASSERT_FALSE(info.top_level_atoms.empty());
  EXPECT_EQ(info.top_level_atoms.front(), "ftyp");
  EXPECT_TRUE(info.faststart) << ::testing::PrintToString(info.top_level_atoms);

  int decoded_rate = 0;
  const std::vector<float> decoded = decode_audio_mono(mp4, &decoded_rate);
  EXPECT_EQ(decoded_rate, source.sample_rate);
  EXPECT_LE(std::llabs(static_cast<long long>(decoded.size()) - source.frames()), kAacFrame);
  const Alignment best = best_alignment(source.mono, decoded, 64);
  EXPECT_GT(best.correlation, 0.95) << "at lag " << best.lag;
}

std::vector<std::string> render_args(const fs::path& track, const fs::path& audio, std::vector<std::string> more) {
  std::vector<std::string> args{"render", "--track", track.string(), "--audio", audio.string()};
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

TEST(RenderCommand, RealTakeToMp4EndToEnd) {
  const RavdessTake take = shortest_take();
  ScratchDir dir;
  const fs::path out = dir / "take.mp4";
  const auto args = render_args(take.labels, take.audio, {"-o", out.string()});
  const RunResult run = run_voiceface(args);
  ASSERT_EQ(run.exit_code, 0) << show(args, run);
  // stdout is for data (render prints none); stderr, not a terminal here, gets one line per
  // step and the result.
  EXPECT_EQ(run.out, "");
  EXPECT_NE(run.err.find("wrote " + out.string()), std::string::npos) << run.err;
  EXPECT_EQ(list_dir(dir.path()), std::vector<std::string>{"take.mp4"});  // no temporary left

  const Wav source = read_wav(take.audio);
  ASSERT_EQ(source.sample_rate, 48000);
  expect_faithful_mp4(out, source, {512, 512}, FrameRate{30, 1});
}

TEST(RenderCommand, SizeAndNtscFrameRate) {
  ScratchDir dir;
  const fs::path audio = audio_excerpt(shortest_take().audio, 1.0, dir / "one-second.wav");
  const fs::path out = dir / "hd.mp4";
  const auto args = render_args(shortest_take().labels, audio, {"--size", "1280x720", "--fps", "29.97", "-o", out.string()});
  const RunResult run = run_voiceface(args);
  ASSERT_EQ(run.exit_code, 0) << show(args, run);
  const Wav source = read_wav(audio);
  // 29.97 is NTSC's 30000/1001 exactly: 1 s needs ceil(29.97) = 30 frames.
  EXPECT_EQ(frames_covering(source.frames(), source.sample_rate, FrameRate{30000, 1001}), 30);
  expect_faithful_mp4(out, source, {1280, 720}, FrameRate{30000, 1001});
}

TEST(RenderCommand, PngFramesAndContactSheet) {
  ScratchDir dir;
  const fs::path audio = audio_excerpt(shortest_take().audio, 0.5, dir / "half.wav");
  const fs::path outputs = dir / "outputs";
  fs::create_directory(outputs);
  const fs::path frames = outputs / "frames", sheet = outputs / "sheet.png";
  const auto args = render_args(shortest_take().labels, audio,
                                {"--png-dir", frames.string(), "--contact-sheet", sheet.string()});
  const RunResult run = run_voiceface(args);
  ASSERT_EQ(run.exit_code, 0) << show(args, run);
  EXPECT_EQ(list_dir(outputs), (std::vector<std::string>{"frames", "sheet.png"}));

  // 0.5 s at 30 fps: 15 frames, numbered from 1, every one a 512x512 PNG.
  const std::vector<std::string> names = list_dir(frames);
  ASSERT_EQ(names.size(), 15u) << ::testing::PrintToString(names);
  cv::Mat first;
  for (std::size_t i = 0; i < names.size(); ++i) {
    char expected[32];
    std::snprintf(expected, sizeof expected, "frame_%06zu.png", i + 1);
    EXPECT_EQ(names[i], expected);
    ASSERT_TRUE(has_png_signature(frames / names[i])) << names[i];
    const cv::Mat image = read_png(frames / names[i]);
    ASSERT_FALSE(image.empty()) << names[i];
    EXPECT_EQ(image.size(), cv::Size(512, 512)) << names[i];
    if (i == 0) first = image;
  }

  // The sheet: 12 sampled frames (the first among them) in 4 columns of 512 px tiles.
  ASSERT_TRUE(has_png_signature(sheet));
  const cv::Mat sheet_image = read_png(sheet);
  ASSERT_FALSE(sheet_image.empty());
  EXPECT_GT(sheet_image.cols, 4 * 512);
  EXPECT_GT(sheet_image.rows, 3 * 512);
  EXPECT_LT(sheet_image.cols, 4 * 600);
  EXPECT_LT(sheet_image.rows, 3 * 600);
  // The first tile is frame 1 itself: found by template matching near the top left, then
  // compared pixel by pixel there (matchTemplate's own score carries rounding noise).
  cv::Mat score;
  cv::matchTemplate(sheet_image(cv::Rect(0, 0, 600, 600)), first, score, cv::TM_SQDIFF);
  cv::Point best;
  cv::minMaxLoc(score, nullptr, nullptr, &best);
  EXPECT_EQ(count_differing(sheet_image(cv::Rect(best, first.size())), first), 0)
      << "frame 1 is not in the sheet's first cell";
}

// Frames of the same 0.2 s excerpt under different looks, as PNGs (lossless, so pixels
// can be compared exactly).
// The take is MANIFEST.csv's first (actor 01), who smiles from the first frame on.
class RenderLook : public ::testing::Test {
protected:
  void SetUp() override {
    take_ = ravdess_takes().at(0);
    audio_ = audio_excerpt(take_.audio, 0.2, dir_ / "clip.wav");
  }

  // Frame 1 rendered with `options`.
  cv::Mat first_frame(const std::string& name, std::vector<std::string> options) {
    const fs::path frames = dir_ / name;
    options.insert(options.end(), {"--png-dir", frames.string()});
    const auto args = render_args(take_.labels, audio_, options);
    const RunResult run = run_voiceface(args);
    EXPECT_EQ(run.exit_code, 0) << show(args, run);
    EXPECT_EQ(list_dir(frames).size(), 6u);  // 0.2 s at 30 fps
    return read_png(frames / "frame_000001.png");
  }

  RavdessTake take_;
  ScratchDir dir_;
  fs::path audio_;
};

TEST_F(RenderLook, StylesStyleFilesAndGainsChangeTheFace) {
  const cv::Mat friendly = first_frame("friendly", {});
  ASSERT_FALSE(friendly.empty());
  const int pixels = friendly.rows * friendly.cols;

  // The other built-in style is a different drawing, not a tint.
  const cv::Mat anime = first_frame("anime", {"--style", "anime"});
  ASSERT_FALSE(anime.empty());
  EXPECT_GT(count_differing(friendly, anime), pixels / 5);

  // A style file overriding one colour: that colour appears (solid hair), the background
  // stays the base style's.
  const fs::path style = dir_ / "red-hair.json";
  write_text(style, R"({"base": "friendly", "colours": {"hair": "#ff0000"}})");
  const cv::Mat red_hair = first_frame("red-hair", {"--style", style.string()});
  ASSERT_FALSE(red_hair.empty());
  const cv::Scalar red(0, 0, 255);
  EXPECT_EQ(count_near(friendly, red, 0), 0);
  EXPECT_GT(count_near(red_hair, red, 0), pixels / 100);
  EXPECT_EQ(red_hair.at<cv::Vec3b>(0, 0), friendly.at<cv::Vec3b>(0, 0));

  // AU12 is well above 0 in this take's first frame: doubling its gain moves the lip
  // corners, so the mouth changes and the top of the head does not.
  const AuTrack labels = read_openface_csv(take_.labels);
  ASSERT_GT(labels.value(0, *labels.index_of("AU12")), 1.0f);
  const cv::Mat smile = first_frame("smile", {"--gain", "AU12=2"});
  ASSERT_FALSE(smile.empty());
  const cv::Rect changed = differing_box(friendly, smile);
  EXPECT_GT(changed.area(), 0) << "--gain AU12=2 changed nothing";
  EXPECT_GT(changed.y, friendly.rows / 2) << "changes reach up to y=" << changed.y;
}

TEST_F(RenderLook, BackgroundColour) {
  const cv::Mat frame = first_frame("colour", {"--background", "#203040"});
  ASSERT_FALSE(frame.empty());
  const cv::Vec3b bgr(0x40, 0x30, 0x20);
  EXPECT_EQ(frame.at<cv::Vec3b>(0, 0), bgr);
  EXPECT_EQ(frame.at<cv::Vec3b>(0, frame.cols - 1), bgr);
  EXPECT_GT(count_near(frame, cv::Scalar(0x40, 0x30, 0x20), 0), frame.rows * frame.cols / 10);
}

TEST_F(RenderLook, BackgroundImage) {
  // A 64x64 PNG, left half teal, right half orange, written by OpenCV; scaled to cover the
  // 512x512 frame, its halves stay on their sides.
  cv::Mat image(64, 64, CV_8UC3, cv::Scalar(160, 128, 0));
  image(cv::Rect(32, 0, 32, 64)).setTo(cv::Scalar(0, 128, 255));
  const fs::path background = dir_ / "halves.png";
  ASSERT_TRUE(cv::imwrite(background.string(), image));
  const cv::Mat frame = first_frame("image", {"--background", background.string()});
  ASSERT_FALSE(frame.empty());
  EXPECT_EQ(count_near(frame, cv::Scalar(160, 128, 0), 2, cv::Rect(0, 0, 8, 8)), 64);
  EXPECT_EQ(count_near(frame, cv::Scalar(0, 128, 255), 2, cv::Rect(frame.cols - 8, 0, 8, 8)), 64);
}

}  // namespace
}  // namespace voiceface::testing
