// The compare layout on real tracks: faces side by side, labels, the strip chart and a
// playhead that moves.
#include <gtest/gtest.h>

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "render/compare_layout.h"
#include "render_test_util.h"

namespace voiceface::render {
namespace {

// N real takes (different actors), cut to a common length as the caller would retime them.
std::vector<LabelledTrack> real_tracks(std::size_t n) {
  const auto tracks = testing::ravdess_tracks(9);
  std::int64_t frames = tracks[0].frames();
  for (std::size_t i = 0; i < n; ++i) frames = std::min(frames, tracks[i].frames());
  std::vector<LabelledTrack> out;
  const char* labels[] = {"OpenFace", "Model A", "Model B"};
  for (std::size_t i = 0; i < n; ++i) out.push_back({labels[i], testing::first_frames(tracks[i], frames)});
  return out;
}

bool overlap(const cv::Rect& a, const cv::Rect& b) { return (a & b).area() > 0; }

// The playhead is the only dark thing inside a plot; its mean column.
double dark_column(const cv::Mat& image, const cv::Rect& plot) {
  cv::Mat grey;
  cv::cvtColor(image(plot), grey, cv::COLOR_BGR2GRAY);
  double sum = 0, weight = 0;
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x)
      if (grey.at<uchar>(y, x) < 90) sum += x, weight += 1;
  return weight > 0 ? plot.x + sum / weight : -1;
}

class CompareN : public ::testing::TestWithParam<int> {};

TEST_P(CompareN, LaysOutWithoutOverlapAndThePlayheadMoves) {
  const auto n = static_cast<std::size_t>(GetParam());
  const auto tracks = real_tracks(n);
  CompareRenderer compare({1280, 720}, tracks, builtin_style("friendly"));
  const cv::Rect canvas(0, 0, 1280, 720);
  ASSERT_EQ(compare.face_boxes().size(), n);
  ASSERT_EQ(compare.label_boxes().size(), n);
  ASSERT_EQ(compare.panel_boxes().size(), 4u);

  std::vector<cv::Rect> all;
  for (const auto& r : compare.face_boxes()) all.push_back(r);
  for (const auto& r : compare.label_boxes()) all.push_back(r);
  for (const auto& r : compare.panel_boxes()) all.push_back(r);
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i] & canvas, all[i]) << "box " << i << " leaves the canvas";
    for (std::size_t j = i + 1; j < all.size(); ++j) EXPECT_FALSE(overlap(all[i], all[j])) << i << " overlaps " << j;
  }
  for (std::size_t k = 0; k < 4; ++k)
    EXPECT_EQ(compare.plot_boxes()[k] & compare.panel_boxes()[k], compare.plot_boxes()[k]);
  // Faces large enough to read, and legible labels (at least 20 px tall).
  for (const auto& r : compare.face_boxes()) EXPECT_GE(r.width, 300);
  for (const auto& r : compare.label_boxes()) EXPECT_GE(r.height, 20);

  const std::int64_t last = compare.frames() - 1;
  const cv::Mat start = compare.render(0).clone(), middle = compare.render(last / 2).clone(),
                end = compare.render(last).clone();
  for (std::size_t i = 0; i < n; ++i) {
    const cv::Scalar colour = compare.track_colour(i);
    // One colour per track: the frame round its face, its label, its curves.
    const cv::Rect face = compare.face_boxes()[i];
    EXPECT_EQ(start.at<cv::Vec3b>(face.y, face.x), cv::Vec3b(colour[0], colour[1], colour[2]));
    EXPECT_GT(testing::count_colour(start, colour, compare.label_boxes()[i]), 30) << "label " << i;
    for (std::size_t k = 0; k < 4; ++k)
      EXPECT_GT(testing::count_colour(start, colour, compare.plot_boxes()[k]), 20) << "curve " << i << " panel " << k;
    for (std::size_t j = i + 1; j < n; ++j)
      EXPECT_NE(compare.track_colour(i), compare.track_colour(j));
  }
  for (std::size_t k = 0; k < 4; ++k) {
    const cv::Rect plot = compare.plot_boxes()[k];
    const double a = dark_column(start, plot), b = dark_column(middle, plot), c = dark_column(end, plot);
    EXPECT_NEAR(a, compare.playhead_x(0, k), 1.5);
    EXPECT_NEAR(b, compare.playhead_x(last / 2, k), 1.5);
    EXPECT_NEAR(c, compare.playhead_x(last, k), 1.5);
    EXPECT_LT(a, b);
    EXPECT_LT(b, c);
    // The whole clip fits: start at the left edge, the last frame near the right.
    EXPECT_LT(a - plot.x, 3);
    EXPECT_GT(c, plot.x + plot.width * 0.9);
  }
  // The faces move with their tracks: frame 0 and the middle frame differ in each tile.
  for (const auto& face : compare.face_boxes()) {
    cv::Mat diff;
    cv::absdiff(start(face), middle(face), diff);
    EXPECT_GT(cv::countNonZero(diff.reshape(1) > 30), 50);
  }
}

INSTANTIATE_TEST_SUITE_P(Tracks, CompareN, ::testing::Values(1, 2, 3));

TEST(Compare, SmallAndTallCanvasesStillLayOut) {
  const auto tracks = real_tracks(3);
  for (const cv::Size size : {cv::Size(512, 512), cv::Size(640, 360), cv::Size(720, 1280)}) {
    CompareRenderer compare(size, tracks, builtin_style("anime"));
    const cv::Mat& frame = compare.render(3);
    EXPECT_EQ(frame.size(), size);
    for (std::size_t i = 0; i < 3; ++i)
      for (std::size_t k = 0; k < 4; ++k) EXPECT_FALSE(overlap(compare.face_boxes()[i], compare.panel_boxes()[k]));
  }
}

TEST(Compare, LongClipsPageTheChart) {
  // 40 s at 30 fps: pages of 10 s; the playhead runs across each page and starts again.
  AuTrack track(FrameRate{30, 1}, {"AU06", "AU12", "AU25", "AU26"}, 1200);
  for (std::int64_t f = 0; f < 1200; ++f) track.set_value(f, 1, static_cast<float>(f % 150) / 30);
  CompareRenderer compare({960, 540}, {{"long", track}}, builtin_style("friendly"));
  EXPECT_DOUBLE_EQ(compare.window_seconds(), 10.0);
  const cv::Rect plot = compare.plot_boxes()[0];
  EXPECT_GT(compare.playhead_x(299, 0), plot.x + plot.width * 0.95);
  EXPECT_NEAR(compare.playhead_x(300, 0), plot.x, 0.5);
  const cv::Mat before = compare.render(299).clone(), after = compare.render(300).clone();
  EXPECT_NEAR(dark_column(after, plot), compare.playhead_x(300, 0), 1.5);
  EXPECT_NEAR(dark_column(before, plot), compare.playhead_x(299, 0), 1.5);
  // A window given explicitly.
  CompareRenderer whole({960, 540}, {{"long", track}}, builtin_style("friendly"), {}, 1, nullptr, 60);
  EXPECT_DOUBLE_EQ(whole.window_seconds(), 40.0);
}

TEST(Compare, RejectsTracksThatDoNotLineUp) {
  auto tracks = real_tracks(2);
  EXPECT_THROW(CompareRenderer({1280, 720}, {}, builtin_style("friendly")), UsageError);
  auto shorter = tracks;
  shorter[1].track = testing::first_frames(shorter[1].track, shorter[1].track.frames() - 1);
  EXPECT_THROW(CompareRenderer({1280, 720}, shorter, builtin_style("friendly")), UsageError);
  auto other_rate = tracks;
  other_rate[1].track = testing::constant_track({{"AU12", 1}}, tracks[0].track.frames(), FrameRate{25, 1});
  EXPECT_THROW(CompareRenderer({1280, 720}, other_rate, builtin_style("friendly")), UsageError);
  std::vector<LabelledTrack> seven(7, tracks[0]);
  EXPECT_THROW(CompareRenderer({1280, 720}, seven, builtin_style("friendly")), UsageError);
  EXPECT_THROW(CompareRenderer({200, 150}, tracks, builtin_style("friendly")), UsageError);
  CompareRenderer ok({1280, 720}, tracks, builtin_style("friendly"));
  EXPECT_THROW(ok.render(ok.frames()), UsageError);
  EXPECT_THROW(ok.render(-1), UsageError);
}

}  // namespace
}  // namespace voiceface::render
