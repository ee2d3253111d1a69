// The rig: AU intensities and gains -> face parameters, and the procedural blinks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/error.h"
#include "render/rig.h"
#include "render_test_util.h"

namespace voiceface::render {
namespace {

using testing::constant_track;

const BlinkSchedule kBlinks(1);

FaceParams pose(const std::map<std::string, float>& intensities, const RigGains& gains = {}) {
  std::map<std::string, float> with_eyes = intensities;
  with_eyes.emplace("AU45", 0.0f);  // no procedural blink in the way
  return rig(constant_track(with_eyes), 0, gains, kBlinks);
}

TEST(Rig, EachAuDrivesItsOwnParameter) {
  const FaceParams rest = pose({});
  for (float FaceParams::*field : {&FaceParams::brow_inner_raise, &FaceParams::brow_outer_raise, &FaceParams::brow_lower,
                                   &FaceParams::cheek_raise, &FaceParams::smile, &FaceParams::lips_part,
                                   &FaceParams::jaw_drop, &FaceParams::eye_closure})
    EXPECT_EQ(rest.*field, 0.0f);

  const std::pair<const char*, float FaceParams::*> mapping[] = {
      {"AU01", &FaceParams::brow_inner_raise}, {"AU02", &FaceParams::brow_outer_raise},
      {"AU04", &FaceParams::brow_lower},       {"AU06", &FaceParams::cheek_raise},
      {"AU12", &FaceParams::smile},            {"AU25", &FaceParams::lips_part},
      {"AU26", &FaceParams::jaw_drop},         {"AU45", &FaceParams::eye_closure}};
  for (const auto& [au, field] : mapping) {
    const FaceParams p = pose({{au, 5.0f}});
    EXPECT_FLOAT_EQ(p.*field, 1.0f) << au;
    for (const auto& [other_au, other] : mapping)
      if (other != field) {
        EXPECT_EQ(p.*other, 0.0f) << au << " moved " << other_au;
      }
  }
}

TEST(Rig, IntensityMapsLinearlyAndClamps) {
  EXPECT_FLOAT_EQ(pose({{"AU12", 2.5f}}).smile, 0.5f);
  EXPECT_FLOAT_EQ(pose({{"AU26", 1.0f}}).jaw_drop, 0.2f);
  EXPECT_FLOAT_EQ(pose({{"AU12", 9.0f}}).smile, 1.0f);
  EXPECT_FLOAT_EQ(pose({{"AU12", -2.0f}}).smile, 0.0f);
  EXPECT_FLOAT_EQ(pose({{"AU12", std::numeric_limits<float>::quiet_NaN()}}).smile, 0.0f);
  // AU45: OpenFace's resting noise (below 0.5) leaves the eyes open; 2.0 shuts them.
  EXPECT_FLOAT_EQ(pose({{"AU45", 0.4f}}).eye_closure, 0.0f);
  EXPECT_FLOAT_EQ(pose({{"AU45", 1.25f}}).eye_closure, 0.5f);
  EXPECT_FLOAT_EQ(pose({{"AU45", 2.0f}}).eye_closure, 1.0f);
}

TEST(Rig, GainsScaleTheIntensityBeforeTheRig) {
  RigGains double_smile;
  double_smile.set("AU12", 2.0f);
  EXPECT_FLOAT_EQ(pose({{"AU12", 1.25f}}, double_smile).smile, pose({{"AU12", 2.5f}}).smile);
  EXPECT_FLOAT_EQ(pose({{"AU12", 4.0f}}, double_smile).smile, 1.0f);  // clamped after the gain
  EXPECT_FLOAT_EQ(pose({{"AU06", 2.0f}}, double_smile).cheek_raise, 0.4f);  // other AUs untouched

  const RigGains still = parse_gains({"AU26=0", "AU25=0.5"});
  const FaceParams p = pose({{"AU26", 5.0f}, {"AU25", 4.0f}}, still);
  EXPECT_EQ(p.jaw_drop, 0.0f);
  EXPECT_FLOAT_EQ(p.lips_part, 0.4f);

  // AU45's gain applies before its blink curve: 1.0 * 2 = 2.0 shuts the eyes.
  EXPECT_FLOAT_EQ(pose({{"AU45", 1.0f}}, parse_gains({"AU45=2"})).eye_closure, 1.0f);
}

TEST(Rig, ParsesGainSpecs) {
  const RigGains g = parse_gains({"AU12=1.5", "au6=2", "AU26=0", "AU12=1.75"});
  EXPECT_FLOAT_EQ(g.gain("AU12"), 1.75f);  // the later spec wins
  EXPECT_FLOAT_EQ(g.gain("AU06"), 2.0f);
  EXPECT_FLOAT_EQ(g.gain("AU26"), 0.0f);
  EXPECT_FLOAT_EQ(g.gain("AU25"), 1.0f);
  EXPECT_EQ(g.overrides().size(), 3u);
  for (const std::string bad : {"AU12", "AU12=", "=1.5", "AU12=abc", "AU12=1.5x", "AU12= 1", "AU12=-1", "AU12=11",
                                "AU12=nan", "AU99=1", "AU07=1", "smile=1", "AU1x=1"}) {
    EXPECT_THROW(parse_gains({bad}), UsageError) << bad;
  }
  try {
    parse_gains({"AU12:1.5"});
    FAIL();
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("AU12:1.5"), std::string::npos) << e.what();
  }
}

TEST(Rig, FramesPastTheEndHoldTheLastFrame) {
  AuTrack track(FrameRate{30, 1}, {"AU12", "AU45"}, 3);
  track.set_value(2, 0, 4.0f);
  EXPECT_FLOAT_EQ(rig(track, 2, {}, kBlinks).smile, 0.8f);
  EXPECT_FLOAT_EQ(rig(track, 50, {}, kBlinks).smile, 0.8f);
  EXPECT_FLOAT_EQ(rig(track, -1, {}, kBlinks).smile, 0.0f);
  const AuTrack empty(FrameRate{30, 1}, {"AU12"}, 0);
  EXPECT_EQ(rig(empty, 0, {}, kBlinks).smile, 0.0f);
}

TEST(Rig, RealTracksStayInRangeAndBlinkWithAu45) {
  int au45_blinks = 0;
  for (const AuTrack& track : testing::ravdess_tracks()) {
    ASSERT_TRUE(track.has("AU45"));
    const std::size_t au45 = *track.index_of("AU45");
    for (std::int64_t f = 0; f < track.frames(); ++f) {
      const FaceParams p = rig(track, f, {}, kBlinks);
      for (float v : {p.brow_inner_raise, p.brow_outer_raise, p.brow_lower, p.cheek_raise, p.smile, p.lips_part,
                      p.jaw_drop, p.eye_closure}) {
        ASSERT_GE(v, 0.0f);
        ASSERT_LE(v, 1.0f);
      }
      ASSERT_FLOAT_EQ(p.smile, std::clamp(track.value_or_zero(f, "AU12"), 0.0f, 5.0f) / 5);
      // The track's AU45 decides the eyes, never the procedural schedule.
      const float a = track.value(f, au45);
      if (a >= 2.0f) {
        ASSERT_FLOAT_EQ(p.eye_closure, 1.0f);
        ++au45_blinks;
      }
      if (a < 0.49f) {
        ASSERT_EQ(p.eye_closure, 0.0f);
      }
    }
  }
  EXPECT_GT(au45_blinks, 50);  // the RAVDESS actors do blink
}

// ---------------------------------------------------------------- blinks

TEST(BlinkSchedule, NaturalRateAndDurations) {
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const BlinkSchedule schedule(seed);
    const auto blinks = schedule.blinks_between(0, 600);
    const double per_minute = static_cast<double>(blinks.size()) / 10;
    EXPECT_GE(per_minute, 15.0) << "seed " << seed;
    EXPECT_LE(per_minute, 20.0) << "seed " << seed;
    for (std::size_t i = 0; i < blinks.size(); ++i) {
      EXPECT_GE(blinks[i].duration, 0.100);
      EXPECT_LE(blinks[i].duration, 0.150);
      EXPECT_GE(blinks[i].start, 0.0);
      if (i > 0) {
        EXPECT_GE(blinks[i].start - blinks[i - 1].start, 1.0) << "blinks too close";
      }
    }
    // Irregular, as people blink: the gaps are not all alike.
    double shortest = 1e9, longest = 0;
    for (std::size_t i = 1; i < blinks.size(); ++i) {
      shortest = std::min(shortest, blinks[i].start - blinks[i - 1].start);
      longest = std::max(longest, blinks[i].start - blinks[i - 1].start);
    }
    EXPECT_GT(longest - shortest, 2.0);
  }
}

TEST(BlinkSchedule, DeterministicPerSeed) {
  const auto a = BlinkSchedule(7).blinks_between(0, 120);
  const auto b = BlinkSchedule(7).blinks_between(0, 120);
  const auto c = BlinkSchedule(8).blinks_between(0, 120);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].start, b[i].start);
    EXPECT_EQ(a[i].duration, b[i].duration);
  }
  bool differs = a.size() != c.size();
  for (std::size_t i = 0; !differs && i < a.size(); ++i) differs = a[i].start != c[i].start;
  EXPECT_TRUE(differs);
  // Looking a blink up by index or by time agrees, whatever was asked before.
  const auto late = BlinkSchedule(7).blinks_between(100, 110);
  ASSERT_FALSE(late.empty());
  EXPECT_TRUE(std::any_of(a.begin(), a.end(), [&](const Blink& x) { return x.start == late.front().start; }));
}

TEST(BlinkSchedule, EveryBlinkShowsAClosedFrameAtAnyFrameRate) {
  const BlinkSchedule schedule(3);
  for (const FrameRate rate : {FrameRate{24, 1}, FrameRate{25, 1}, FrameRate{30000, 1001}, FrameRate{30, 1},
                               FrameRate{60, 1}, FrameRate{15, 1}}) {
    for (const Blink& b : schedule.blinks_between(0, 120)) {
      const std::int64_t first = rate.frame_at(b.start), last = rate.frame_at(b.start + b.duration);
      double most = 0;
      for (std::int64_t f = first; f <= last; ++f) most = std::max(most, schedule.closure_at(rate, f));
      EXPECT_DOUBLE_EQ(most, 1.0) << rate.to_string() << " fps, blink at " << b.start;
      // Frames clear of any blink are open.
      EXPECT_EQ(schedule.closure_at(rate, last + 2), 0.0);
    }
  }
}

TEST(BlinkSchedule, TracksWithoutAu45BlinkProcedurallyFromFrameTimes) {
  const FrameRate ntsc{30000, 1001};
  const AuTrack track = constant_track({{"AU12", 1.0f}}, 3000, ntsc);
  const BlinkSchedule schedule(11);
  int closed = 0;
  for (std::int64_t f = 0; f < track.frames(); ++f) {
    const FaceParams p = rig(track, f, {}, schedule);
    // Time from frame / rate exactly: frame f of a 29.97 fps track starts at f*1001/30000 s.
    ASSERT_DOUBLE_EQ(p.eye_closure, static_cast<float>(schedule.closure(f * 1001.0 / 30000, (f + 1) * 1001.0 / 30000)));
    closed += p.eye_closure == 1.0f;
  }
  const auto blinks = schedule.blinks_between(0, track.duration_seconds());
  EXPECT_GE(closed, static_cast<int>(blinks.size()));
  EXPECT_GT(blinks.size(), 20u);  // 100 s of track
}

TEST(BlinkSchedule, RateIsAKnob) {
  for (const double rate : {6.0, 17.5, 30.0, 60.0}) {
    const BlinkSchedule schedule(4, rate);
    const auto blinks = schedule.blinks_between(0, 600);
    EXPECT_NEAR(static_cast<double>(blinks.size()) / 10, rate, 0.05 * rate + 0.2) << rate;
    for (std::size_t i = 1; i < blinks.size(); ++i)  // never two at once, however fast
      ASSERT_GT(blinks[i].start, blinks[i - 1].start + blinks[i - 1].duration) << rate;
  }
  // The default rate is the schedule it always was: the seed alone decides.
  const auto a = BlinkSchedule(9).blinks_between(0, 60), b = BlinkSchedule(9, 17.5).blinks_between(0, 60);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].start, b[i].start);
  EXPECT_TRUE(BlinkSchedule(9, 0).blinks_between(0, 600).empty());
  EXPECT_THROW(BlinkSchedule(9, -1), UsageError);
  EXPECT_THROW(BlinkSchedule(9, 61), UsageError);
}

TEST(BlinkSchedule, BakedIntoAu45TheRigShowsTheSameBlinks) {
  const FrameRate ntsc{30000, 1001};
  const AuTrack track = constant_track({{"AU12", 1.0f}}, 900, ntsc);
  const BlinkSchedule schedule(5, 25);
  const AuTrack baked = with_procedural_blinks(track, schedule);
  ASSERT_TRUE(baked.has("AU45"));
  const BlinkSchedule unused(77);  // the baked AU45 wins over any schedule
  int closed = 0;
  for (std::int64_t f = 0; f < track.frames(); ++f) {
    ASSERT_NEAR(rig(baked, f, {}, unused).eye_closure, rig(track, f, {}, schedule).eye_closure, 1e-6f) << f;
    closed += rig(baked, f, {}, unused).eye_closure == 1.0f;
  }
  EXPECT_GE(closed, 8);  // 30 s at 25 a minute
}

}  // namespace
}  // namespace voiceface::render
