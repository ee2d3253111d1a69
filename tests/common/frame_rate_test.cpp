// FrameRate: exact rationals, frame times from integers, the parsers.
#include <gtest/gtest.h>

#include "common/error.h"
#include "common/frame_rate.h"

namespace voiceface {
namespace {

TEST(FrameRate, ParsesIntegersNtscDecimalsAndRationals) {
  EXPECT_EQ(FrameRate::parse("30"), (FrameRate{30, 1}));
  EXPECT_EQ(FrameRate::parse("25/1"), (FrameRate{25, 1}));
  EXPECT_EQ(FrameRate::parse("29.97"), (FrameRate{30000, 1001}));
  EXPECT_EQ(FrameRate::parse("30000/1001"), (FrameRate{30000, 1001}));
  EXPECT_EQ(FrameRate::parse("23.976"), (FrameRate{24000, 1001}));
  EXPECT_EQ(FrameRate::parse("59.94"), (FrameRate{60000, 1001}));
  for (const char* bad : {"", "fast", "0", "-30", "30/0", "1001", "30/", "nan"})
    EXPECT_THROW(FrameRate::parse(bad), UsageError) << bad;
}

TEST(FrameRate, FramesCoverTheAudioAndNeverDrift) {
  const FrameRate ntsc{30000, 1001};
  EXPECT_EQ(ntsc.frames_covering(1.0), 30);  // ceil(29.97)
  EXPECT_EQ((FrameRate{30, 1}).frames_covering(1.0), 30);
  EXPECT_EQ((FrameRate{30, 1}).frames_covering(1.01), 31);
  // Frame n's time is computed from n, not summed: after an hour it is still exact.
  const std::int64_t hour = 3600LL * 30000 / 1001;
  EXPECT_DOUBLE_EQ(ntsc.time_of(hour), static_cast<double>(hour) * 1001 / 30000);
  EXPECT_EQ(ntsc.frame_at(ntsc.time_of(hour)), hour);
  EXPECT_EQ(ntsc.frame_at(0.0), 0);
  EXPECT_EQ(ntsc.to_string(), "30000/1001");
  EXPECT_EQ((FrameRate{30, 1}).to_string(), "30");
}

TEST(FrameRate, FromMeasuredRatesSnapsToTheExactOnes) {
  EXPECT_EQ(FrameRate::from_fps(29.97002997), (FrameRate{30000, 1001}));
  EXPECT_EQ(FrameRate::from_fps(30.0001), (FrameRate{30, 1}));
  EXPECT_EQ(FrameRate::from_fps(25.0), (FrameRate{25, 1}));
}

}  // namespace
}  // namespace voiceface
