// Video format names, extensions and the --format / extension rule.
#include "common/video_format.h"

#include <gtest/gtest.h>

#include "common/error.h"

namespace voiceface {
namespace {

TEST(VideoFormat, NamesAndExtensions) {
  for (const VideoFormat f : video_formats()) {
    EXPECT_EQ(parse_video_format(to_string(f)), f);
    EXPECT_EQ(video_format_for_extension("a/b" + extension_of(f)), f);
  }
  EXPECT_EQ(video_format_for_extension("x.MOV"), VideoFormat::mov);
  EXPECT_EQ(video_format_for_extension("x.m4v"), VideoFormat::mp4);
  EXPECT_FALSE(video_format_for_extension("x.mkv").has_value());
  EXPECT_FALSE(video_format_for_extension("x").has_value());
  EXPECT_THROW(parse_video_format("avi"), UsageError);
  EXPECT_FALSE(supports_alpha(VideoFormat::mp4));
  EXPECT_TRUE(supports_alpha(VideoFormat::mov) && supports_alpha(VideoFormat::webm));
}

TEST(VideoFormat, TheFlagWinsTheExtensionDecidesOtherwise) {
  EXPECT_EQ(resolve_video_format("", "face.mov"), VideoFormat::mov);
  EXPECT_EQ(resolve_video_format("", "face.webm"), VideoFormat::webm);
  EXPECT_EQ(resolve_video_format("", "face.mp4"), VideoFormat::mp4);
  EXPECT_EQ(resolve_video_format("", "face.mkv"), VideoFormat::mp4);  // as before formats existed
  EXPECT_EQ(resolve_video_format("webm", "face"), VideoFormat::webm);
  EXPECT_EQ(resolve_video_format("mov", "face.mov"), VideoFormat::mov);
  try {
    resolve_video_format("webm", "out/face.mp4");
    FAIL() << "no exception";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("out/face.mp4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("face.webm"), std::string::npos) << e.what();
  }
  EXPECT_THROW(resolve_video_format("gif", "face"), UsageError);
}

}  // namespace
}  // namespace voiceface
