// Gap bridging, retiming and AU selection, on signals with known answers and on real
// RAVDESS tracks.
#include "track/retime.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "common/error.h"
#include "support/test_support.h"
#include "track/openface_csv.h"

namespace voiceface {
namespace {

const FrameRate kNtsc{30000, 1001};
const FrameRate k30{30, 1};

// ---------------------------------------------------------------- bridge_gaps

TEST(BridgeGaps, TrackWithoutGapsIsUnchanged) {
  const AuTrack track = read_openface_csv(testing::ravdess_takes().front().labels);
  const AuTrack bridged = bridge_gaps(track);
  EXPECT_EQ(bridged.data(), track.data());
  EXPECT_EQ(bridged.rate(), track.rate());
}

TEST(BridgeGaps, InterpolatesInsideAndHoldsAtTheEnds) {
  AuTrack track(k30, {"AU12", "AU26"}, 10);
  for (std::int64_t f = 0; f < 10; ++f) {
    track.set_value(f, 0, static_cast<float>(f));  // a ramp: interpolation restores it exactly
    track.set_value(f, 1, 0.5f * static_cast<float>(f));
    track.set_confidence(f, 0.9f);
  }
  for (std::int64_t f : {0, 1, 4, 5, 6, 9}) {
    track.set_valid(f, false);
    track.set_value(f, 0, 0.0f);  // what OpenFace writes for a failed frame
    track.set_value(f, 1, 0.0f);
    track.set_confidence(f, 0.1f);
  }
  const AuTrack bridged = bridge_gaps(track);
  EXPECT_EQ(count_valid_frames(bridged), 10);
  const float expected[10] = {2, 2, 2, 3, 4, 5, 6, 7, 8, 8};
  for (std::int64_t f = 0; f < 10; ++f) {
    EXPECT_FLOAT_EQ(bridged.value(f, 0), expected[f]) << f;
    EXPECT_FLOAT_EQ(bridged.value(f, 1), 0.5f * expected[f]) << f;
    EXPECT_FLOAT_EQ(bridged.confidence(f), track.confidence(f)) << "confidence kept";
  }
}

TEST(BridgeGaps, TrackWithNoValidFrameBecomesNeutralWithZeroConfidence) {
  AuTrack track(k30, {"AU12"}, 4);
  for (std::int64_t f = 0; f < 4; ++f) {
    track.set_valid(f, false);
    track.set_value(f, 0, 3.0f);
  }
  const AuTrack bridged = bridge_gaps(track);
  EXPECT_EQ(count_valid_frames(track), 0);
  for (std::int64_t f = 0; f < 4; ++f) {
    EXPECT_TRUE(bridged.valid(f));
    EXPECT_EQ(bridged.value(f, 0), 0.0f);
    EXPECT_EQ(bridged.confidence(f), 0.0f);
  }
}

// ---------------------------------------------------------------- retime

TEST(Retime, NtscToThirtyGivesTheFrameCountAskedAndValuesAtExactTimes) {
  const AuTrack track = read_openface_csv(testing::ravdess_takes().front().labels);
  const std::int64_t frames = k30.frames_covering(track.duration_seconds());
  const AuTrack out = retime(track, k30, frames);
  EXPECT_EQ(out.rate(), k30);
  EXPECT_EQ(out.frames(), frames);
  EXPECT_EQ(out.au_names(), track.au_names());
  const std::size_t au = *track.index_of("AU12");
  // Output frame n is at n/30 s = source position n * 1000/1001 (29.97 fps frames).
  for (std::int64_t n = 0; n < frames; ++n) {
    const double source_pos = static_cast<double>(n) * 1000.0 / 1001.0;
    const auto i = static_cast<std::int64_t>(std::floor(source_pos));
    const std::int64_t j = std::min(i + 1, track.frames() - 1);
    const double w = source_pos - static_cast<double>(i);
    const double expected = i >= track.frames() - 1 ? track.value(track.frames() - 1, au)
                                                    : (1 - w) * track.value(i, au) + w * track.value(j, au);
    EXPECT_NEAR(out.value(n, au), expected, 1e-5) << n;
    EXPECT_TRUE(out.valid(n));
  }
}

TEST(Retime, NoDriftAfterTenMinutes) {
  // 10 minutes at 29.97 fps = 17982 frames. A spike every 1000 source frames sits at a time
  // (k * 1000 * 1001/30000 s = k * 33.3667 s) that is exactly output frame 1001 k at 30 fps.
  // One frame past 600 s, so that 600 s is interpolated rather than held.
  const std::int64_t source_frames = 17982 + 2;
  AuTrack track(kNtsc, {"AU12", "AU26"}, source_frames);
  for (std::int64_t f = 0; f < source_frames; ++f) {
    track.set_value(f, 1, static_cast<float>(kNtsc.time_of(f)));  // AU26 = time in seconds
    if (f % 1000 == 0) track.set_value(f, 0, 5.0f);
  }
  const std::int64_t frames = 18000 + 1;
  const AuTrack out = retime(track, k30, frames);
  ASSERT_EQ(out.frames(), frames);
  for (std::int64_t n = 0; n < frames; ++n) {
    if (n % 1001 == 0) {
      EXPECT_EQ(out.value(n, 0), 5.0f) << "spike at output frame " << n;
    } else {
      EXPECT_LT(out.value(n, 0), 0.01f) << n;  // neighbours of a spike get < 1/1000 of it
    }
    EXPECT_NEAR(out.value(n, 1), static_cast<double>(n) / 30.0, 2e-4) << "time ramp at frame " << n;
  }
  // The last coincidence inside 10 minutes: output 17017 is source 17000, both 567.2333 s.
  EXPECT_EQ(out.value(17017, 0), 5.0f);
  // Its neighbours sit exactly 1/1001 of a source frame from the spike on either side.
  EXPECT_NEAR(out.value(17016, 0), 5.0 / 1001, 1e-6);
  EXPECT_NEAR(out.value(17018, 0), 5.0 / 1001, 1e-6);
  EXPECT_NEAR(out.value(18000, 1), 600.0, 2e-4);
}

TEST(Retime, SameRateIsIdentityAndUpsamplingInterpolates) {
  AuTrack track(k30, {"AU06"}, 5);
  for (std::int64_t f = 0; f < 5; ++f) track.set_value(f, 0, static_cast<float>(f * f));
  const AuTrack same = retime(track, k30, 5);
  EXPECT_EQ(same.data(), track.data());

  const AuTrack doubled = retime(track, FrameRate{60, 1}, 10);
  const float expected[10] = {0, 0.5f, 1, 2.5f, 4, 6.5f, 9, 12.5f, 16, 16};  // held past the end
  for (std::int64_t n = 0; n < 10; ++n) EXPECT_FLOAT_EQ(doubled.value(n, 0), expected[n]) << n;

  const AuTrack halved = retime(track, FrameRate{15, 1}, 4);
  const float every_other[4] = {0, 4, 16, 16};
  for (std::int64_t n = 0; n < 4; ++n) EXPECT_FLOAT_EQ(halved.value(n, 0), every_other[n]) << n;
}

TEST(Retime, BridgesGapsFirstAndHoldsPastTheEnd) {
  AuTrack track(k30, {"AU25"}, 3);
  track.set_value(0, 0, 1.0f);
  track.set_valid(1, false);  // value 0 there must not leak into the output
  track.set_value(2, 0, 3.0f);
  const AuTrack out = retime(track, k30, 6);
  const float expected[6] = {1, 2, 3, 3, 3, 3};
  for (std::int64_t n = 0; n < 6; ++n) {
    EXPECT_FLOAT_EQ(out.value(n, 0), expected[n]) << n;
    EXPECT_TRUE(out.valid(n));
  }
  EXPECT_EQ(retime(track, k30, 0).frames(), 0);
  EXPECT_THROW(retime(track, k30, -1), std::invalid_argument);
  const AuTrack from_empty = retime(AuTrack(k30, {"AU25"}, 0), k30, 3);
  EXPECT_EQ(from_empty.frames(), 3);
  EXPECT_EQ(from_empty.value(2, 0), 0.0f);
}

// ---------------------------------------------------------------- select_aus

TEST(SelectAus, PicksColumnsInTheOrderAsked) {
  const AuTrack track = read_openface_csv(testing::ravdess_takes()[3].labels);
  const AuTrack picked = select_aus(track, {"AU26", "AU06", "AU12", "AU25"});
  EXPECT_EQ(picked.au_names(), (std::vector<std::string>{"AU26", "AU06", "AU12", "AU25"}));
  ASSERT_EQ(picked.frames(), track.frames());
  EXPECT_EQ(picked.rate(), track.rate());
  for (std::int64_t f = 0; f < track.frames(); ++f) {
    for (const auto& au : picked.au_names())
      EXPECT_EQ(picked.value_or_zero(f, au), track.value_or_zero(f, au));
    EXPECT_EQ(picked.confidence(f), track.confidence(f));
    EXPECT_EQ(picked.valid(f), track.valid(f));
  }
}

TEST(SelectAus, MissingAuIsAnErrorUnlessZerosAreAsked) {
  AuTrack track(k30, {"AU06", "AU12"}, 3);
  track.set_value(1, 1, 2.0f);
  try {
    select_aus(track, {"AU12", "AU45"});
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("AU45"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("AU06, AU12"), std::string::npos) << e.what();
  }
  const AuTrack padded = select_aus(track, {"AU12", "AU45"}, MissingAu::zero);
  EXPECT_EQ(padded.value(1, 0), 2.0f);
  for (std::int64_t f = 0; f < 3; ++f) EXPECT_EQ(padded.value(f, 1), 0.0f);
  EXPECT_THROW(select_aus(track, {"AU12", "AU12"}), UsageError);
}

}  // namespace
}  // namespace voiceface
