// Drawing: what the rig moves must show in the pixels, at every built-in style.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "render/draw_face.h"
#include "render/face_renderer.h"
#include "render_test_util.h"

namespace voiceface::render {
namespace {

using testing::constant_track;
using testing::count_colour;
using testing::marked;

const cv::Size kSize(512, 512);

class EachStyle : public ::testing::TestWithParam<std::string> {
protected:
  FaceStyle style = marked(GetParam());
  FaceRenderer renderer{kSize, style};

  cv::Mat draw(const FaceParams& p) { return renderer.render(p).clone(); }
  // A box in face units (see FacePainter::to_canvas) as canvas pixels.
  cv::Rect box(cv::Point2f a, cv::Point2f b) const {
    const cv::Point2f pa = renderer.painter().to_canvas(a), pb = renderer.painter().to_canvas(b);
    return cv::Rect(cv::Point(static_cast<int>(pa.x), static_cast<int>(pa.y)),
                    cv::Point(static_cast<int>(std::ceil(pb.x)), static_cast<int>(std::ceil(pb.y))));
  }
  cv::Rect mouth_box() const { return box({-0.2f, style.nose_y + 0.02f}, {0.2f, style.mouth_y + 0.2f}); }
  cv::Rect eyes_box() const { return box({-0.3f, style.eye_y - 0.15f}, {0.3f, style.eye_y + 0.12f}); }
  int mouth_area(const FaceParams& p) { return count_colour(draw(p), style.mouth_interior, mouth_box()); }
  int eye_white(const FaceParams& p) { return count_colour(draw(p), style.eye_white, eyes_box()); }
};

TEST_P(EachStyle, MouthAreaGrowsMonotonicallyWithJawDrop) {
  for (const float lips : {0.0f, 5.0f}) {
    int previous = -1;
    for (int step = 0; step <= 10; ++step) {
      const AuTrack track = constant_track({{"AU25", lips}, {"AU26", 0.5f * static_cast<float>(step)}, {"AU45", 0}});
      const int area = count_colour(renderer.render(track, 0), style.mouth_interior, mouth_box());
      if (step == 0 && lips == 0) {
        EXPECT_EQ(area, 0) << "closed mouth shows its interior";
      }
      EXPECT_GT(area, previous) << "AU25 " << lips << ", AU26 " << 0.5 * step;
      previous = area;
    }
    EXPECT_GT(previous, 600) << "a fully dropped jaw opens the mouth wide";
  }
}

TEST_P(EachStyle, SymmetricAusDrawASymmetricFace) {
  const FaceParams poses[] = {
      {}, {0, 0, 0, 1, 1, 0, 0, 0}, {0, 0, 0, 0, 0, 1, 1, 0}, {0.6f, 0.3f, 0, 0.7f, 0.8f, 0.5f, 0.4f, 0.3f},
      {0, 0, 1, 0, 0, 0, 0.3f, 1}};
  for (const FaceParams& p : poses) {
    const cv::Mat image = draw(p);
    cv::Mat mirror, diff;
    cv::flip(image, mirror, 1);
    cv::absdiff(image, mirror, diff);
    cv::Mat worst;
    cv::reduce(diff.reshape(1, image.rows * image.cols), worst, 1, cv::REDUCE_MAX);
    const int differing = cv::countNonZero(worst > 40);
    EXPECT_LT(differing, image.total() / 2000) << "smile " << p.smile << " jaw " << p.jaw_drop;
  }
  // The check can fail: the same face a few pixels off-centre is not its own mirror.
  cv::Mat shifted(kSize, CV_8UC3, style.background), mirror, diff, worst;
  draw_face(shifted, {3, 0, 512, 512}, {}, style);
  cv::flip(shifted, mirror, 1);
  cv::absdiff(shifted, mirror, diff);
  cv::reduce(diff.reshape(1, 512 * 512), worst, 1, cv::REDUCE_MAX);
  EXPECT_GT(cv::countNonZero(worst > 40), 512 * 512 / 200);
}

TEST_P(EachStyle, BlinkClosesTheEyes) {
  const int open = count_colour(renderer.render(constant_track({{"AU45", 0}}), 0), style.eye_white, eyes_box());
  EXPECT_GT(open, 800);
  EXPECT_EQ(count_colour(renderer.render(constant_track({{"AU45", 5}}), 0), style.eye_white, eyes_box()), 0);
  // Half-way is half open.
  const int half = count_colour(renderer.render(constant_track({{"AU45", 1.25f}}), 0), style.eye_white, eyes_box());
  EXPECT_GT(half, open / 5);
  EXPECT_LT(half, open * 4 / 5);

  // A track without AU45 blinks procedurally: a shut frame has no eye white at all, a
  // frame between blinks is fully open.
  const AuTrack no_blink_au = constant_track({{"AU12", 1.0f}}, 300);
  FaceRenderer blinking(kSize, style, {}, 5);
  const BlinkSchedule schedule(5);
  int shut = 0, checked_open = 0;
  for (std::int64_t f = 0; f < no_blink_au.frames(); ++f) {
    const double closure = schedule.closure_at(no_blink_au.rate(), f);
    if (closure == 1.0) {
      EXPECT_EQ(count_colour(blinking.render(no_blink_au, f), style.eye_white, eyes_box()), 0) << "frame " << f;
      ++shut;
    } else if (closure == 0.0 && checked_open < 3) {
      EXPECT_EQ(count_colour(blinking.render(no_blink_au, f), style.eye_white, eyes_box()), open) << "frame " << f;
      ++checked_open;
    }
  }
  EXPECT_GE(shut, 2);  // 10 s of track
}

// Mean y of the mouth line's pixels in columns near x, and the line's horizontal extent.
struct MouthLine {
  int left = 0, right = 0;
  double left_y = 0, right_y = 0, centre_y = 0;
};
MouthLine measure_mouth_line(const cv::Mat& image, const cv::Scalar& colour, cv::Rect roi, int centre_x) {
  const auto pixels = testing::pixels_of(image, colour, roi);
  MouthLine m;
  if (pixels.empty()) return m;
  m.left = std::min_element(pixels.begin(), pixels.end(), [](auto a, auto b) { return a.x < b.x; })->x;
  m.right = std::max_element(pixels.begin(), pixels.end(), [](auto a, auto b) { return a.x < b.x; })->x;
  auto mean_y = [&](int x0, int x1) {
    double sum = 0;
    int n = 0;
    for (const auto& p : pixels)
      if (p.x >= x0 && p.x <= x1) sum += p.y, ++n;
    return n ? sum / n : 0.0;
  };
  m.left_y = mean_y(m.left, m.left + 3);
  m.right_y = mean_y(m.right - 3, m.right);
  m.centre_y = mean_y(centre_x - 2, centre_x + 2);
  return m;
}

TEST_P(EachStyle, Au12RaisesTheLipCornersAndPullsThemOut) {
  const int centre = kSize.width / 2;
  const MouthLine rest =
      measure_mouth_line(renderer.render(constant_track({{"AU45", 0}}), 0), style.mouth_line, mouth_box(), centre);
  const MouthLine smile = measure_mouth_line(renderer.render(constant_track({{"AU12", 5}, {"AU45", 0}}), 0),
                                             style.mouth_line, mouth_box(), centre);
  ASSERT_GT(rest.right, rest.left);
  ASSERT_GT(smile.right, smile.left);
  const double unit = kSize.width;  // face units -> pixels
  // Up (smaller y) by a clearly visible amount, at both corners.
  EXPECT_LT(smile.left_y, rest.left_y - 0.02 * unit);
  EXPECT_LT(smile.right_y, rest.right_y - 0.02 * unit);
  // Out.
  EXPECT_GT(smile.right - smile.left, (rest.right - rest.left) * 1.15);
  // Upturned: the corners sit above the middle of the mouth; at rest the line is flat.
  EXPECT_LT(smile.left_y, smile.centre_y - 0.02 * unit);
  EXPECT_NEAR(rest.left_y, rest.centre_y, 0.01 * unit);
  // Smiling more raises them further.
  const MouthLine half = measure_mouth_line(renderer.render(constant_track({{"AU12", 2.5f}, {"AU45", 0}}), 0),
                                            style.mouth_line, mouth_box(), centre);
  EXPECT_LT(half.left_y, rest.left_y);
  EXPECT_GT(half.left_y, smile.left_y);
}

TEST_P(EachStyle, Au06NarrowsTheEyesFromBelow) {
  const cv::Mat rest = draw({}), cheeks = draw({0, 0, 0, 1, 0, 0, 0, 0});
  const auto rest_white = testing::pixels_of(rest, style.eye_white, eyes_box());
  const auto raised_white = testing::pixels_of(cheeks, style.eye_white, eyes_box());
  ASSERT_FALSE(raised_white.empty());
  EXPECT_LT(raised_white.size(), rest_white.size() * 3 / 4);
  auto extent = [](const std::vector<cv::Point>& px, bool lowest) {
    int y = lowest ? 0 : 1 << 20;
    for (const auto& p : px) y = lowest ? std::max(y, p.y) : std::min(y, p.y);
    return y;
  };
  // The lower edge of the white rises; the upper edge stays.
  EXPECT_LT(extent(raised_white, true), extent(rest_white, true) - 8);
  EXPECT_NEAR(extent(raised_white, false), extent(rest_white, false), 2);
}

TEST_P(EachStyle, MotionMovesInSubPixelSteps) {
  // The chin travels 0.8 * jaw_travel face units over the jaw's range: a jaw step of
  // `pixel` moves it by one pixel. A fifth of that must change the image (no snapping to
  // whole pixels) and by much less than a whole pixel's move does.
  const double pixel = 1.0 / (0.8 * style.jaw_travel * kSize.width);
  auto change = [&](double step) {
    cv::Mat diff;
    cv::absdiff(draw({0, 0, 0, 0, 0, 0, 0.5f, 0}), draw({0, 0, 0, 0, 0, 0, static_cast<float>(0.5 + step), 0}), diff);
    return cv::sum(diff)[0] + cv::sum(diff)[1] + cv::sum(diff)[2];
  };
  const double fifth = change(pixel / 5), whole = change(pixel);
  EXPECT_GT(fifth, 0);
  EXPECT_LT(fifth, whole * 0.5);
}

TEST_P(EachStyle, DrawsOnlyInsideItsRegion) {
  cv::Mat canvas(600, 800, CV_8UC3, cv::Scalar(10, 20, 30));
  const cv::Rect2f region(100.5f, 50.25f, 300, 280);
  draw_face(canvas, region, {0.5f, 0.5f, 0.5f, 1, 1, 1, 1, 0}, style);
  cv::Mat outside(canvas.size(), CV_8U, cv::Scalar(255));
  outside(cv::Rect(100, 50, 301, 281)).setTo(0);
  cv::Mat changed;
  cv::inRange(canvas, cv::Scalar(10, 20, 30), cv::Scalar(10, 20, 30), changed);
  EXPECT_EQ(cv::countNonZero(outside & ~changed), 0);
  EXPECT_GT(cv::countNonZero(~changed), 30000);  // and it did draw a face
  // A region partly off the canvas is clipped, not an error.
  draw_face(canvas, {700, 500, 300, 300}, {}, style);
}

// A renderer restores only the part of its frame the last frame's moving parts covered:
// every frame must still be exactly the one a fresh renderer draws, whatever came before
// (a wide-open jaw, then a closed mouth; a blink; raised brows; a broad smile).
TEST_P(EachStyle, EachFrameIsExactlyAFreshDrawing) {
  const FaceParams poses[] = {
      {},
      {1, 1, 1, 1, 1, 1, 1, 1},
      {0, 0, 0, 0, 0, 0, 1, 0},
      {},
      {0, 0, 0, 0, 0, 0, 0, 1},
      {1, 1, 0, 0, 0, 0, 0, 0},
      {0, 0, 0, 1, 1, 0, 0, 0},
      {0.6f, 0.3f, 0, 0.7f, 0.8f, 0.5f, 0.4f, 0.3f},
      {},
  };
  for (const cv::Size size : {kSize, cv::Size(1280, 720), cv::Size(96, 160)}) {
    FaceRenderer reused(size, style);
    for (std::size_t i = 0; i < std::size(poses); ++i) {
      const cv::Mat& frame = reused.render(poses[i]);
      const cv::Mat fresh = FaceRenderer(size, style).render(poses[i]).clone();
      EXPECT_EQ(cv::norm(frame, fresh, cv::NORM_INF), 0) << size << ", pose " << i;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Builtin, EachStyle, ::testing::ValuesIn(builtin_style_names()));

TEST(FaceRenderer, ReusesItsBufferAndCentresTheFace) {
  FaceRenderer renderer({1280, 720}, builtin_style("friendly"));
  const cv::Mat& first = renderer.render(FaceParams{});
  const uchar* data = first.data;
  const cv::Mat& second = renderer.render(FaceParams{0, 0, 0, 1, 1, 1, 1, 0});
  EXPECT_EQ(second.data, data);
  EXPECT_EQ(second.size(), cv::Size(1280, 720));
  EXPECT_EQ(second.type(), CV_8UC3);
  const cv::Point2f head = renderer.painter().to_canvas({0, 0});
  EXPECT_NEAR(head.x, 639.5, 1e-3);
  // The frame's sides beyond the centred square show only the background.
  const cv::Scalar bg = renderer.style().background;
  EXPECT_EQ(count_colour(second, bg, {0, 0, 280, 720}), 280 * 720);
}

TEST(FaceRenderer, BackgroundImageCoversTheFrame) {
  // A wide gradient image: scaled to cover a square frame, cropped at the sides.
  cv::Mat image(100, 400, CV_8UC3);
  for (int x = 0; x < image.cols; ++x) image.col(x).setTo(cv::Scalar(x * 255 / 399, 100, 50));
  FaceRenderer renderer({256, 256}, builtin_style("friendly"), {}, 1, &image);
  const cv::Mat& frame = renderer.render(FaceParams{});
  // Left and right top corners come from the middle half of the image (x 150..250 of 400).
  const cv::Vec3b left = frame.at<cv::Vec3b>(2, 2), right = frame.at<cv::Vec3b>(2, 253);
  EXPECT_NEAR(left[0], 150 * 255 / 399, 4);
  EXPECT_NEAR(right[0], 249 * 255 / 399, 4);
  EXPECT_EQ(left[1], 100);

  cv::Mat grey(50, 50, CV_8UC1, cv::Scalar(77)), bgra(50, 50, CV_8UC4, cv::Scalar(1, 2, 3, 255));
  EXPECT_EQ(FaceRenderer({64, 64}, builtin_style("anime"), {}, 1, &grey).render(FaceParams{}).at<cv::Vec3b>(0, 0),
            cv::Vec3b(77, 77, 77));
  EXPECT_EQ(FaceRenderer({64, 64}, builtin_style("anime"), {}, 1, &bgra).render(FaceParams{}).at<cv::Vec3b>(0, 0),
            cv::Vec3b(1, 2, 3));
  const cv::Mat empty, floats(10, 10, CV_32FC3);
  EXPECT_THROW(FaceRenderer({64, 64}, builtin_style("anime"), {}, 1, &empty), InputError);
  EXPECT_THROW(FaceRenderer({64, 64}, builtin_style("anime"), {}, 1, &floats), InputError);
}

TEST(FaceRenderer, RejectsSillySizes) {
  EXPECT_THROW(FaceRenderer({16, 512}, builtin_style("friendly")), UsageError);
  EXPECT_THROW(FaceRenderer({512, 10000}, builtin_style("friendly")), UsageError);
}

// A style file may set any proportion within its range and any hair: every combination
// draws (seeded random styles and poses, including the range ends).
TEST(FaceStyle, AnyStyleWithinTheRangesDraws) {
  cv::RNG rng(12345);
  for (int i = 0; i < 60; ++i) {
    FaceStyle style = builtin_style(i % 2 ? "anime" : "friendly");
    for (const auto& f : proportion_fields()) {
      const int end = rng.uniform(0, 4);  // 0: min, 1: max, else anywhere
      style.*(f.member) = end == 0 ? f.min : end == 1 ? f.max : static_cast<float>(rng.uniform(f.min, f.max));
    }
    style.hair_style = static_cast<Hair>(rng.uniform(0, 3));
    style.fringe = static_cast<Fringe>(rng.uniform(0, 4));
    style.ears = rng.uniform(0, 2) == 1;
    FaceParams p;
    for (float* v : {&p.brow_inner_raise, &p.brow_outer_raise, &p.brow_lower, &p.cheek_raise, &p.smile, &p.lips_part,
                     &p.jaw_drop, &p.eye_closure})
      *v = static_cast<float>(rng.uniform(-0.2, 1.2));  // out-of-range parameters are clamped
    FaceRenderer renderer({96 + 2 * i, 128}, style);
    const cv::Mat& frame = renderer.render(p);
    ASSERT_EQ(frame.size(), cv::Size(96 + 2 * i, 128));
    // Something besides the background was drawn.
    EXPECT_LT(count_colour(frame, style.background), static_cast<int>(frame.total()));
  }
}

TEST(FaceStyle, BuiltinsAndColours) {
  EXPECT_GE(builtin_style_names().size(), 2u);
  for (const auto& name : builtin_style_names()) EXPECT_EQ(builtin_style(name).name, name);
  EXPECT_THROW(builtin_style("cubist"), UsageError);
  EXPECT_EQ(parse_colour("#ff8000"), cv::Scalar(0, 128, 255));
  EXPECT_EQ(parse_colour("FF8000"), cv::Scalar(0, 128, 255));
  EXPECT_EQ(format_colour(parse_colour("#1a2B3c")), "#1a2b3c");
  for (const std::string bad : {"", "#", "#fff", "#ff80001", "#gg8000", "red", "#ff 800"})
    EXPECT_THROW(parse_colour(bad), UsageError) << bad;
}

// Spearman rank correlation (ties share their mean rank).
double spearman(const std::vector<double>& a, const std::vector<double>& b) {
  auto ranks = [](const std::vector<double>& v) {
    std::vector<std::size_t> order(v.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](auto x, auto y) { return v[x] < v[y]; });
    std::vector<double> r(v.size());
    for (std::size_t i = 0; i < order.size();) {
      std::size_t j = i;
      while (j + 1 < order.size() && v[order[j + 1]] == v[order[i]]) ++j;
      for (std::size_t k = i; k <= j; ++k) r[order[k]] = (static_cast<double>(i) + static_cast<double>(j)) / 2;
      i = j + 1;
    }
    return r;
  };
  const auto ra = ranks(a), rb = ranks(b);
  const double mean = (static_cast<double>(a.size()) - 1) / 2;
  double num = 0, da = 0, db = 0;
  for (std::size_t i = 0; i < ra.size(); ++i) {
    num += (ra[i] - mean) * (rb[i] - mean);
    da += (ra[i] - mean) * (ra[i] - mean);
    db += (rb[i] - mean) * (rb[i] - mean);
  }
  return num / std::sqrt(da * db);
}

// Real tracks drive the mouth: the drawn opening (interior, teeth and tongue) follows the
// opening the track's AU25/AU26 ask for.
TEST(FaceRenderer, RealTracksOpenTheMouthWithTheirAus) {
  const FaceStyle style = marked("friendly");
  FaceRenderer renderer({256, 256}, style);
  std::vector<double> all_drive, all_area;
  for (const AuTrack& track : testing::ravdess_tracks(16)) {
    std::vector<double> drive, area;
    for (std::int64_t f = 0; f < track.frames(); ++f) {
      const FaceParams p = renderer.params(track, f);
      drive.push_back(0.028 * p.lips_part + style.jaw_travel * p.jaw_drop);
      const cv::Mat& image = renderer.render(track, f);
      area.push_back(count_colour(image, style.mouth_interior) + count_colour(image, style.teeth) +
                     count_colour(image, style.tongue));
      if (p.lips_part == 0 && p.jaw_drop == 0) {
        ASSERT_EQ(area.back(), 0);
      }
    }
    EXPECT_GT(spearman(drive, area), 0.6);
    all_drive.insert(all_drive.end(), drive.begin(), drive.end());
    all_area.insert(all_area.end(), area.begin(), area.end());
  }
  EXPECT_GT(spearman(all_drive, all_area), 0.85);
}

}  // namespace
}  // namespace voiceface::render
