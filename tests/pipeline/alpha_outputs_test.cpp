// Transparent frames through write_outputs (RGBA PNG frames, MOV/WebM with alpha, a
// contact sheet over a checkerboard), and the expression step every job runs between a
// track source and the face (pipeline/expression.h).
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgcodecs.hpp>

#include "common/error.h"
#include "mux/mp4_probe.h"
#include "pipeline/expression.h"
#include "pipeline/render_job.h"
#include "render/rig.h"
#include "support/test_support.h"
#include "track/openface_csv.h"
#include "track/retime.h"

namespace voiceface {
namespace {
namespace fs = std::filesystem;
using testing::ScratchDir;
using testing::tone;


const cv::Size kSize{96, 64};

// Frame n: a colour whose alpha ramps across the frame and whose blue encodes n.
cv::Mat bgra_frame(std::int64_t n) {
  cv::Mat frame(kSize, CV_8UC4);
  for (int y = 0; y < kSize.height; ++y)
    for (int x = 0; x < kSize.width; ++x)
      frame.at<cv::Vec4b>(y, x) = {static_cast<std::uint8_t>(n * 10), 120, 200, static_cast<std::uint8_t>(x * 255 / (kSize.width - 1))};
  return frame;
}

class AlphaOutputs : public ::testing::Test {
protected:
  FrameFunction frames() {
    return [this](std::int64_t n) -> const cv::Mat& { return frame_ = bgra_frame(n); };
  }
  ScratchDir dir_;
  cv::Mat frame_;
  NullProgress progress_;
};

TEST_F(AlphaOutputs, PngFramesAreRgbaWithTheAlphaAsDrawn) {
  OutputOptions outputs;
  outputs.png_dir = dir_ / "frames";
  outputs.contact_sheet = dir_ / "sheet.png";
  outputs.contact_sheet_frames = 2;
  write_outputs(ClipSource(tone(0.2)), FrameRate{30, 1}, 6, kSize, frames(), outputs, progress_, true);
  for (std::int64_t n = 0; n < 6; ++n) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06lld.png", static_cast<long long>(n + 1));
    const cv::Mat read = cv::imread((dir_ / "frames" / name).string(), cv::IMREAD_UNCHANGED);  // OpenCV's own PNG codec
    ASSERT_EQ(read.type(), CV_8UC4) << name;
    // Straight alpha, written as is: not divided by alpha nor multiplied by it.
    EXPECT_EQ(cv::norm(read, bgra_frame(n), cv::NORM_INF), 0.0) << name;
  }
  // The sheet is opaque: the frames over a checkerboard, so a transparent left edge shows it.
  const cv::Mat sheet = cv::imread((dir_ / "sheet.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(sheet.type(), CV_8UC3);
}

TEST_F(AlphaOutputs, MovAndWebmKeepTheAlpha) {
  for (const VideoFormat format : {VideoFormat::mov, VideoFormat::webm}) {
    OutputOptions outputs;
    outputs.video = dir_ / ("out" + extension_of(format));
    outputs.video_format = format;
    write_outputs(ClipSource(tone(0.3)), FrameRate{30, 1}, 9, kSize, frames(), outputs, progress_, true);
    const testing::Mp4Info info = testing::probe_mp4(*outputs.video);
    EXPECT_TRUE(info.video()->alpha) << to_string(format);
    EXPECT_EQ(info.video()->decoded_frames, 9);
    int checked = 0;
    testing::for_each_video_frame(*outputs.video, [&](const testing::DecodedPicture& p) {
      for (const int x : {2, kSize.width / 2, kSize.width - 3}) {
        EXPECT_NEAR(p.alpha[20 * p.alpha_stride + x], x * 255 / (kSize.width - 1), 6) << to_string(format) << " x " << x;
        ++checked;
      }
    });
    EXPECT_EQ(checked, 27);
  }
}

TEST_F(AlphaOutputs, AnMp4CannotCarryAlphaAndNothingIsLeft) {
  OutputOptions outputs;
  outputs.video = dir_ / "out.mp4";
  EXPECT_THROW(write_outputs(ClipSource(tone(0.2)), FrameRate{30, 1}, 6, kSize, frames(), outputs, progress_, true), UsageError);
  EXPECT_TRUE(fs::is_empty(dir_.path()));
}

TEST_F(AlphaOutputs, TheFaceRendersTransparentAndCompareRefuses) {
  const AuTrack track(FrameRate{30, 1}, {"AU12", "AU26"}, 6);
  FaceLook look;
  look.style = render::builtin_style("friendly");
  look.transparent = true;
  OutputOptions outputs;
  outputs.png_dir = dir_ / "face";
  render_face_video(ClipSource(tone(0.2)), track, {128, 128}, look, outputs, progress_);
  const cv::Mat frame = cv::imread((dir_ / "face" / "frame_000001.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(frame.type(), CV_8UC4);
  EXPECT_EQ(frame.at<cv::Vec4b>(0, 0)[3], 0);
  EXPECT_EQ(frame.at<cv::Vec4b>(64, 64)[3], 255);
  outputs.png_dir = dir_ / "compare";
  EXPECT_THROW(render_comparison_video(ClipSource(tone(0.2)), {{"a", track}}, {320, 240}, look, outputs, progress_), UsageError);
  EXPECT_FALSE(fs::exists(dir_ / "compare"));
}

// ---------------------------------------------------------------- the expression step

AuTrack real_track() {
  const AuTrack track = bridge_gaps(read_openface_csv(testing::ravdess_takes().front().labels));
  return select_aus(track, {"AU06", "AU12", "AU25", "AU26"});  // as a model predicts: no AU45
}

TEST(Expression, DefaultsChangeNothing) {
  const AuTrack track = real_track();
  const Expression none;
  EXPECT_TRUE(none.is_default());
  const AuTrack shown = apply_expression(track, none);
  EXPECT_EQ(shown.au_names(), track.au_names());
  EXPECT_EQ(shown.data(), track.data());
}

TEST(Expression, BlinkRateBakesTheScheduleIntoAu45) {
  const AuTrack track = real_track();
  Expression e;
  e.blink_rate = 40;
  e.seed = 3;
  const AuTrack shown = apply_expression(track, e);
  ASSERT_TRUE(shown.has("AU45"));
  const render::BlinkSchedule schedule(3, 40);
  for (std::int64_t f = 0; f < shown.frames(); ++f)
    ASSERT_NEAR(eye_closure_from_au45(shown.value_or_zero(f, "AU45")), schedule.closure_at(shown.rate(), f), 1e-6);
  // Nothing else moved.
  for (const auto& au : track.au_names())
    for (std::int64_t f = 0; f < track.frames(); ++f) ASSERT_EQ(shown.value_or_zero(f, au), track.value_or_zero(f, au));
}

TEST(Expression, ExportsBlinkAsTheVideoDoes) {
  const AuTrack track = real_track();
  Expression e;
  e.seed = 7;
  // No AU45 in the shown track: the exports get the renderer's default blinks for the seed.
  const AuTrack exported = track_for_exports(apply_expression(track, e), e);
  const render::BlinkSchedule renderer_blinks(7);
  int closed = 0;
  for (std::int64_t f = 0; f < exported.frames(); ++f) {
    const float rig = render::rig(track, f, {}, renderer_blinks).eye_closure;
    ASSERT_NEAR(eye_closure_from_au45(exported.value_or_zero(f, "AU45")), rig, 1e-6) << f;
    closed += rig == 1.0f;
  }
  EXPECT_GE(closed, 1);  // the take is long enough for a blink: the comparison above saw one
  // With --no-blinks, the exports' eyes stay open too.
  e.shaping.eyes_open = true;
  const AuTrack open = track_for_exports(apply_expression(track, e), e);
  for (std::int64_t f = 0; f < open.frames(); ++f) ASSERT_EQ(open.value_or_zero(f, "AU45"), 0.0f);
}

TEST(Expression, ContradictionsAreUsageErrors) {
  const AuTrack track = real_track();
  Expression both;
  both.blink_rate = 10;
  both.shaping.eyes_open = true;
  EXPECT_THROW(apply_expression(track, both), UsageError);
  Expression mouth;
  mouth.blink_rate = 10;
  mouth.shaping.mouth_only = true;
  EXPECT_THROW(apply_expression(track, mouth), UsageError);
  Expression fast;
  fast.blink_rate = 100;
  EXPECT_THROW(apply_expression(track, fast), UsageError);
}

}  // namespace
}  // namespace voiceface
