// Transparent frames (TransparentFaceRenderer): composited over any background they must
// be the face drawn over that background, edges included, so there is no fringe of any
// colour; and the alpha is 0 around the face, 255 on it and anti-aliased between.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>

#include "render/face_renderer.h"
#include "render/rig.h"
#include "render_test_util.h"

namespace voiceface::render {
namespace {

const cv::Size kSize(256, 192);

std::vector<FaceParams> poses() {
  FaceParams rest, talking, blink;
  talking.smile = 0.6f;
  talking.cheek_raise = 0.5f;
  talking.jaw_drop = 0.7f;
  talking.lips_part = 0.5f;
  talking.brow_inner_raise = 0.4f;
  blink.eye_closure = 1.0f;
  return {rest, talking, blink};
}

// How a composite differs from the face drawn over the same background, per channel.
struct RoundingError {
  int largest = 0;
  int off_by_more_than_2 = 0;
  int edge_pixels = 0;        // 0 < alpha < 255
  double mean_at_edges = 0;   // signed: composite - expected
};
RoundingError compare(const cv::Mat& composite, const cv::Mat& expected, const cv::Mat& bgra) {
  RoundingError e;
  double sum = 0;
  for (int y = 0; y < composite.rows; ++y)
    for (int x = 0; x < composite.cols; ++x) {
      const int alpha = bgra.at<cv::Vec4b>(y, x)[3];
      e.edge_pixels += alpha > 0 && alpha < 255;
      for (int c = 0; c < 3; ++c) {
        const int d = int(composite.at<cv::Vec3b>(y, x)[c]) - expected.at<cv::Vec3b>(y, x)[c];
        e.largest = std::max(e.largest, std::abs(d));
        e.off_by_more_than_2 += std::abs(d) > 2;
        if (alpha > 0 && alpha < 255) sum += d;
      }
    }
  e.mean_at_edges = e.edge_pixels ? sum / (3.0 * e.edge_pixels) : 0;
  return e;
}

class TransparentEachStyle : public ::testing::TestWithParam<std::string> {};

TEST_P(TransparentEachStyle, CompositedOverAnyColourItIsTheFaceDrawnOverThatColour) {
  const FaceStyle style = builtin_style(GetParam());
  TransparentFaceRenderer transparent(kSize, style);
  for (const cv::Scalar& colour : {cv::Scalar(40, 160, 90), cv::Scalar(250, 250, 250), cv::Scalar(10, 10, 10),
                                   cv::Scalar(128, 40, 220)}) {
    FaceStyle over = style;
    over.background = colour;
    FaceRenderer opaque(kSize, over);
    const cv::Mat background(kSize, CV_8UC3, colour);
    for (const FaceParams& p : poses()) {
      const cv::Mat frame = transparent.render(p).clone();
      const cv::Mat composited = composite_over(frame, background);
      // Exact but for 8-bit rounding in the two renders and the division: a few values
      // off by more than 2, none by more than 8, and no bias along the edges (a fringe
      // would pull every edge pixel one way).
      const cv::Mat& expected = opaque.render(p);
      const RoundingError error = compare(composited, expected, frame);
      EXPECT_LE(error.largest, 8) << "over " << colour;
      EXPECT_LT(error.off_by_more_than_2, static_cast<int>(kSize.area()) / 1000) << "over " << colour;
      EXPECT_GT(error.edge_pixels, 100);
      EXPECT_LT(std::abs(error.mean_at_edges), 0.5) << "over " << colour;
    }
  }
}

TEST_P(TransparentEachStyle, AlphaIsZeroAroundTheFaceOneOnItAndAntiAliasedBetween) {
  TransparentFaceRenderer transparent(kSize, builtin_style(GetParam()));
  const cv::Mat frame = transparent.render(FaceParams{}).clone();
  ASSERT_EQ(frame.type(), CV_8UC4);
  std::vector<cv::Mat> planes;
  cv::split(frame, planes);
  const cv::Mat& alpha = planes[3];
  EXPECT_EQ(alpha.at<std::uint8_t>(0, 0), 0);  // corners: nothing there
  EXPECT_EQ(alpha.at<std::uint8_t>(0, kSize.width - 1), 0);
  EXPECT_EQ(alpha.at<std::uint8_t>(kSize.height / 2, kSize.width / 2), 255);  // the middle of the face
  const int clear = cv::countNonZero(alpha == 0), solid = cv::countNonZero(alpha == 255);
  const int edge = static_cast<int>(alpha.total()) - clear - solid;
  EXPECT_GT(clear, static_cast<int>(alpha.total()) / 5);
  EXPECT_GT(solid, static_cast<int>(alpha.total()) / 5);
  EXPECT_GT(edge, 100);  // the anti-aliased outline
  // Fully transparent pixels next to the face carry its edge colour, not black.
  int padded = 0;
  for (int y = 1; y + 1 < frame.rows; ++y)
    for (int x = 1; x + 1 < frame.cols; ++x) {
      const cv::Vec4b p = frame.at<cv::Vec4b>(y, x);
      if (p[3] == 0 && frame.at<cv::Vec4b>(y, x + 1)[3] > 0) padded += p[0] + p[1] + p[2] > 0;
    }
  EXPECT_GT(padded, 20);
}

INSTANTIATE_TEST_SUITE_P(Styles, TransparentEachStyle, ::testing::Values("friendly", "anime"));

TEST(Unmatte, RecoversAKnownCoverage) {
  // A colour (bgr 200, 100, 50) at 40% over black and over white, rounded as drawing does.
  cv::Mat black(1, 3, CV_8UC3), white(1, 3, CV_8UC3);
  black.at<cv::Vec3b>(0, 0) = {80, 40, 20};
  white.at<cv::Vec3b>(0, 0) = {233, 193, 173};
  black.at<cv::Vec3b>(0, 1) = {200, 100, 50};  // opaque
  white.at<cv::Vec3b>(0, 1) = {200, 100, 50};
  black.at<cv::Vec3b>(0, 2) = {0, 0, 0};       // nothing
  white.at<cv::Vec3b>(0, 2) = {255, 255, 255};
  cv::Mat bgra;
  unmatte(black, white, bgra);
  const cv::Vec4b edge = bgra.at<cv::Vec4b>(0, 0);
  EXPECT_EQ(edge[3], 102);
  EXPECT_NEAR(edge[0], 200, 1);
  EXPECT_NEAR(edge[1], 100, 1);
  EXPECT_NEAR(edge[2], 50, 1);
  EXPECT_EQ(bgra.at<cv::Vec4b>(0, 1), cv::Vec4b(200, 100, 50, 255));
  EXPECT_EQ(bgra.at<cv::Vec4b>(0, 2)[3], 0);
}

TEST(Checkerboard, TwoGreysInSquares) {
  const cv::Mat board = checkerboard({64, 32}, 16);
  EXPECT_EQ(board.at<cv::Vec3b>(0, 0), cv::Vec3b(153, 153, 153));
  EXPECT_EQ(board.at<cv::Vec3b>(0, 16), cv::Vec3b(204, 204, 204));
  EXPECT_EQ(board.at<cv::Vec3b>(16, 16), cv::Vec3b(153, 153, 153));
}

}  // namespace
}  // namespace voiceface::render
