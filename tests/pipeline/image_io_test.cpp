// read_image_bgr on PNG (8 and 16 bit, grey, grey + alpha, RGBA) and JPEG files written
// by other code (OpenCV's codecs; OpenImageIO's writer for grey + alpha, which OpenCV
// cannot write), and write_image's all-or-nothing, no-clobber writing.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iterator>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "pipeline/image_io.h"
#include "support/test_support.h"

namespace voiceface {
namespace {
namespace fs = std::filesystem;
using testing::ScratchDir;

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// Four flat quadrants (BGR): blue-ish, orange, white, near-black; 40x30 (not square, so
// a transposed read shows).
cv::Mat quadrants() {
  cv::Mat image(30, 40, CV_8UC3);
  image(cv::Rect(0, 0, 20, 15)).setTo(cv::Scalar(200, 60, 10));
  image(cv::Rect(20, 0, 20, 15)).setTo(cv::Scalar(20, 140, 250));
  image(cv::Rect(0, 15, 20, 15)).setTo(cv::Scalar(255, 255, 255));
  image(cv::Rect(20, 15, 20, 15)).setTo(cv::Scalar(5, 10, 15));
  return image;
}

double max_difference(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat difference;
  cv::absdiff(a, b, difference);
  double worst = 0;
  cv::minMaxLoc(difference.reshape(1), nullptr, &worst);
  return worst;
}

TEST(ReadImage, PngIsReadExactlyAsBgr) {
  ScratchDir dir;
  const cv::Mat original = quadrants();
  ASSERT_TRUE(cv::imwrite((dir / "q.png").string(), original));
  const cv::Mat read = read_image_bgr(dir / "q.png");
  ASSERT_EQ(read.type(), CV_8UC3);
  ASSERT_EQ(read.size(), original.size());
  EXPECT_EQ(max_difference(read, original), 0.0);
}

TEST(ReadImage, JpegIsReadAsBgr) {
  ScratchDir dir;
  const cv::Mat original = quadrants();
  ASSERT_TRUE(cv::imwrite((dir / "q.jpg").string(), original, {cv::IMWRITE_JPEG_QUALITY, 98}));
  const cv::Mat read = read_image_bgr(dir / "q.jpg");
  ASSERT_EQ(read.type(), CV_8UC3);
  ASSERT_EQ(read.size(), original.size());
  // Lossy, and chroma is subsampled, but a quadrant's centre keeps its colour (a swapped
  // R and B would be off by 190).
  const cv::Rect centres[] = {{5, 4, 10, 7}, {25, 4, 10, 7}, {5, 19, 10, 7}, {25, 19, 10, 7}};
  for (const cv::Rect& c : centres) EXPECT_LT(max_difference(read(c), original(c)), 12.0) << c;
}

TEST(ReadImage, SixteenBitPngIsScaledToEightBits) {
  ScratchDir dir;
  cv::Mat deep(8, 8, CV_16UC3, cv::Scalar(65535, 32896, 0));
  ASSERT_TRUE(cv::imwrite((dir / "deep.png").string(), deep));
  const cv::Mat read = read_image_bgr(dir / "deep.png");
  ASSERT_EQ(read.type(), CV_8UC3);
  EXPECT_EQ(read.at<cv::Vec3b>(3, 3), cv::Vec3b(255, 128, 0));
}

TEST(ReadImage, GreyIsExpandedToThreeEqualChannels) {
  ScratchDir dir;
  cv::Mat grey(10, 12, CV_8UC1);
  for (int y = 0; y < grey.rows; ++y)
    for (int x = 0; x < grey.cols; ++x) grey.at<uchar>(y, x) = static_cast<uchar>(20 * x + y);
  ASSERT_TRUE(cv::imwrite((dir / "grey.png").string(), grey));
  const cv::Mat read = read_image_bgr(dir / "grey.png");
  ASSERT_EQ(read.type(), CV_8UC3);
  cv::Mat expected;
  cv::cvtColor(grey, expected, cv::COLOR_GRAY2BGR);
  EXPECT_EQ(max_difference(read, expected), 0.0);
}

TEST(ReadImage, RgbaIsCompositedOverBlack) {
  ScratchDir dir;
  // Orange with alpha 255, 128 and 0 in three columns (BGRA, as OpenCV writes it).
  cv::Mat rgba(6, 3, CV_8UC4, cv::Scalar(20, 140, 250, 255));
  rgba.col(1).setTo(cv::Scalar(20, 140, 250, 128));
  rgba.col(2).setTo(cv::Scalar(20, 140, 250, 0));
  ASSERT_TRUE(cv::imwrite((dir / "rgba.png").string(), rgba));
  const cv::Mat read = read_image_bgr(dir / "rgba.png");
  ASSERT_EQ(read.type(), CV_8UC3);
  EXPECT_EQ(read.at<cv::Vec3b>(2, 0), cv::Vec3b(20, 140, 250));
  const cv::Vec3b half = read.at<cv::Vec3b>(2, 1);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(half[c], std::lround(rgba.at<cv::Vec4b>(0, 0)[c] * 128 / 255.0), 1) << c;
  EXPECT_EQ(read.at<cv::Vec3b>(2, 2), cv::Vec3b(0, 0, 0));
}

TEST(ReadImage, GreyWithAlphaIsCompositedOverBlack) {
  ScratchDir dir;
  const fs::path path = dir / "grey-alpha.png";
  const unsigned char pixels[] = {200, 255, 200, 128, 200, 0};  // grey, alpha; 3x1
  auto out = OIIO::ImageOutput::create(path.string());
  ASSERT_TRUE(out);
  OIIO::ImageSpec spec(3, 1, 2, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:UnassociatedAlpha", 1);  // store these values as they are, as PNG does
  ASSERT_TRUE(out->open(path.string(), spec));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels));
  ASSERT_TRUE(out->close());
  const cv::Mat read = read_image_bgr(path);
  ASSERT_EQ(read.type(), CV_8UC3);
  ASSERT_EQ(read.size(), cv::Size(3, 1));
  EXPECT_EQ(read.at<cv::Vec3b>(0, 0), cv::Vec3b(200, 200, 200));
  EXPECT_NEAR(read.at<cv::Vec3b>(0, 1)[0], 100, 1);
  EXPECT_EQ(read.at<cv::Vec3b>(0, 1)[0], read.at<cv::Vec3b>(0, 1)[2]);
  EXPECT_EQ(read.at<cv::Vec3b>(0, 2), cv::Vec3b(0, 0, 0));
}

TEST(ReadImage, MissingAndNonImageFilesAreInputErrorsNamingTheFile) {
  ScratchDir dir;
  const fs::path missing = dir / "nowhere.png";
  try {
    read_image_bgr(missing);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), missing.string() + ": image file does not exist");
  }
  const fs::path text = dir / "notes.png";
  testing::write_text(text, "this is text, not a PNG");
  try {
    read_image_bgr(text);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(text.string() + ": cannot read image", 0), 0u) << e.what();
  }
}

TEST(WriteImage, WritesThePixelsAndNothingElse) {
  ScratchDir dir;
  const cv::Mat image = quadrants();
  write_image(image, dir / "out.png", Overwrite::refuse);
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"out.png"});
  const cv::Mat back = cv::imread((dir / "out.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(back.type(), CV_8UC3);
  EXPECT_EQ(max_difference(back, image), 0.0);

  // The extension picks the format.
  write_image(image, dir / "out.jpg", Overwrite::refuse);
  const std::string jpeg = [&] {
    std::ifstream in(dir / "out.jpg", std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  ASSERT_GE(jpeg.size(), 3u);
  EXPECT_EQ(jpeg.substr(0, 3), std::string("\xFF\xD8\xFF"));
}

TEST(WriteImage, RefusesToReplaceUnlessAllowed) {
  ScratchDir dir;
  const fs::path target = dir / "sheet.png";
  testing::write_text(target, "keep me");
  EXPECT_THROW(write_image(quadrants(), target, Overwrite::refuse), OutputError);
  std::ifstream kept(target);
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(kept), {}), "keep me");
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"sheet.png"});

  write_image(quadrants(), target, Overwrite::allow);
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"sheet.png"});
  EXPECT_EQ(cv::imread(target.string()).size(), quadrants().size());
}

TEST(WriteImage, FailuresLeaveNothingBehind) {
  ScratchDir dir;
  // No writer for the extension: the temporary file is never completed, and removed.
  try {
    write_image(quadrants(), dir / "frame.notaformat", Overwrite::refuse);
    FAIL() << "no exception";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "frame.notaformat").string() + ": "), std::string::npos) << e.what();
  }
  EXPECT_TRUE(names_in(dir.path()).empty()) << ::testing::PrintToString(names_in(dir.path()));
  // A directory that does not exist, and /proc, where even root cannot create files.
  EXPECT_THROW(write_image(quadrants(), dir / "missing" / "frame.png", Overwrite::refuse), OutputError);
  EXPECT_THROW(write_image(quadrants(), "/proc/voiceface-image-test.png", Overwrite::refuse), OutputError);
  EXPECT_TRUE(names_in(dir.path()).empty());
  for (const auto& name : names_in("/proc")) EXPECT_EQ(name.find("voiceface-image-test"), std::string::npos) << name;
}

}  // namespace
}  // namespace voiceface
