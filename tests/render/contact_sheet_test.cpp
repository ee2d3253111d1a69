// Contact sheets and the rig sheet.
#include <gtest/gtest.h>

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "render/contact_sheet.h"
#include "render/face_renderer.h"
#include "render_test_util.h"

namespace voiceface::render {
namespace {

cv::Rect bounds_of(const cv::Mat& image, const cv::Scalar& colour) {
  const auto pixels = testing::pixels_of(image, colour, {0, 0, image.cols, image.rows});
  return pixels.empty() ? cv::Rect() : cv::boundingRect(pixels);
}

TEST(ContactSheet, TilesInRowsWithCaptions) {
  std::vector<cv::Mat> tiles;
  std::vector<std::string> captions;
  for (int i = 0; i < 5; ++i) {
    tiles.emplace_back(60, 80, CV_8UC3, cv::Scalar(10 + 40 * i, 200, 30));
    captions.push_back("tile " + std::to_string(i + 1));
  }
  const cv::Mat sheet = contact_sheet(tiles, captions, 2);
  ASSERT_EQ(sheet.type(), CV_8UC3);
  std::vector<cv::Rect> at;
  for (int i = 0; i < 5; ++i) {
    at.push_back(bounds_of(sheet, cv::Scalar(10 + 40 * i, 200, 30)));
    EXPECT_EQ(at.back().size(), cv::Size(80, 60)) << "tile " << i;  // whole, unscaled
  }
  // Row by row, two to a row.
  EXPECT_EQ(at[0].y, at[1].y);
  EXPECT_GT(at[1].x, at[0].x + 80);
  EXPECT_EQ(at[2].x, at[0].x);
  EXPECT_GT(at[2].y, at[0].y + 60);
  EXPECT_EQ(at[4].x, at[0].x);
  EXPECT_GT(at[4].y, at[2].y + 60);
  // Captions: ink below each tile, none above the first row.
  for (int i = 0; i < 5; ++i) {
    const cv::Rect below(at[i].x, at[i].y + at[i].height + 1, at[i].width, at[2].y - at[0].y - at[i].height - 2);
    cv::Mat grey;
    cv::cvtColor(sheet(below & cv::Rect(0, 0, sheet.cols, sheet.rows)), grey, cv::COLOR_BGR2GRAY);
    EXPECT_GT(cv::countNonZero(grey < 128), 10) << "no caption under tile " << i;
  }
  EXPECT_LT(contact_sheet(tiles, {}, 2).rows, sheet.rows);
}

TEST(ContactSheet, RejectsBadInput) {
  const std::vector<cv::Mat> one = {cv::Mat(10, 10, CV_8UC3, cv::Scalar::all(0))};
  EXPECT_THROW(contact_sheet({}, {}, 3), UsageError);
  EXPECT_THROW(contact_sheet(one, {"a", "b"}, 1), UsageError);
  EXPECT_THROW(contact_sheet(one, {}, 0), UsageError);
  EXPECT_THROW(contact_sheet({cv::Mat()}, {}, 1), UsageError);
  EXPECT_THROW(contact_sheet({cv::Mat(4, 4, CV_32FC3)}, {}, 1), UsageError);
  EXPECT_NO_THROW(contact_sheet({cv::Mat(4, 4, CV_8UC1), cv::Mat(5, 7, CV_8UC4)}, {}, 5));
}

TEST(RigSheet, ShowsEveryPoseThroughTheRig) {
  const auto& poses = rig_sheet_poses();
  ASSERT_GE(poses.size(), 11u);
  const std::vector<std::string> wanted = {"neutral", "AU06", "AU12", "AU25", "AU26", "AU06+AU12", "AU25+AU26",
                                           "AU06+AU12+AU25+AU26", "blink", "raised", "lowered"};
  for (const auto& w : wanted)
    EXPECT_TRUE(std::any_of(poses.begin(), poses.end(), [&](const RigPose& p) { return p.caption.find(w) != std::string::npos; }))
        << w;
  for (const auto& name : builtin_style_names()) {
    // The sheet is exactly the poses rendered through the rig, captioned.
    const FaceStyle style = testing::marked(name);
    FaceRenderer renderer({256, 256}, style);
    std::vector<cv::Mat> tiles;
    std::vector<std::string> captions;
    for (const RigPose& pose : poses) {
      std::map<std::string, float> intensities = pose.intensities;
      intensities.emplace("AU45", 0.0f);
      tiles.push_back(renderer.render(testing::constant_track(intensities), 0).clone());
      captions.push_back(pose.caption);
      const bool open = intensities.count("AU25") || intensities.count("AU26");
      const int interior = testing::count_colour(tiles.back(), style.mouth_interior) +
                           testing::count_colour(tiles.back(), style.teeth) +
                           testing::count_colour(tiles.back(), style.tongue);
      if (open) {
        EXPECT_GT(interior, 20) << pose.caption;
      } else {
        EXPECT_EQ(interior, 0) << pose.caption;
      }
    }
    cv::Mat diff;
    cv::absdiff(rig_sheet(style, 256), contact_sheet(tiles, captions, 4), diff);
    EXPECT_EQ(cv::countNonZero(diff.reshape(1)), 0) << name;
  }
  EXPECT_THROW(rig_sheet(builtin_style("friendly"), 8), UsageError);
}

}  // namespace
}  // namespace voiceface::render
