// The expression knobs on tracks (track/shape.h): each changes what it names and nothing
// else, on made-to-order signals and on a real RAVDESS OpenFace track.
#include "track/shape.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "common/error.h"
#include "support/test_support.h"
#include "track/openface_csv.h"
#include "track/retime.h"

namespace voiceface {
namespace {

const FrameRate k30{30, 1};

AuTrack real_track() { return bridge_gaps(read_openface_csv(testing::ravdess_takes().front().labels)); }

// Every AU column of `a` and `b` equal, except those named in `changed`.
void expect_only_changed(const AuTrack& a, const AuTrack& b, const std::vector<std::string>& changed) {
  ASSERT_EQ(a.frames(), b.frames());
  ASSERT_EQ(a.rate(), b.rate());
  for (std::int64_t f = 0; f < a.frames(); ++f) {
    ASSERT_EQ(a.valid(f), b.valid(f));
    ASSERT_EQ(a.confidence(f), b.confidence(f));
  }
  for (const std::string& au : a.au_names()) {
    if (std::find(changed.begin(), changed.end(), au) != changed.end()) continue;
    ASSERT_TRUE(b.has(au)) << au;
    for (std::int64_t f = 0; f < a.frames(); ++f) ASSERT_EQ(a.value_or_zero(f, au), b.value_or_zero(f, au)) << au << " frame " << f;
  }
}

bool column_changed(const AuTrack& a, const AuTrack& b, const std::string& au) {
  for (std::int64_t f = 0; f < a.frames(); ++f)
    if (a.value_or_zero(f, au) != b.value_or_zero(f, au)) return true;
  return false;
}

TEST(ShapeTrack, DefaultsLeaveTheTrackAlone) {
  const AuTrack track = real_track();
  const AuTrack shaped = shape_track(track, {});
  EXPECT_EQ(shaped.au_names(), track.au_names());
  EXPECT_EQ(shaped.data(), track.data());
}

TEST(ShapeTrack, MouthOnlyHoldsTheUpperFaceAndTheEyes) {
  const AuTrack track = real_track();
  TrackShaping shaping;
  shaping.mouth_only = true;
  const AuTrack shaped = shape_track(track, shaping);
  std::vector<std::string> upper = upper_face_aus();
  expect_only_changed(track, shaped, upper);
  for (const std::string& au : upper) {
    if (!track.has(au) && au != "AU45") {
      EXPECT_FALSE(shaped.has(au)) << au << " added";
      continue;
    }
    for (std::int64_t f = 0; f < shaped.frames(); ++f) ASSERT_EQ(shaped.value_or_zero(f, au), 0.0f) << au;
  }
  // The real track moves its brows, cheeks and lids: the knob had work to do.
  for (const char* au : {"AU01", "AU04", "AU06", "AU45"}) EXPECT_TRUE(column_changed(track, shaped, au)) << au;
  // The lower face is untouched (checked above), and still moves.
  EXPECT_TRUE(column_changed(shaped, AuTrack(shaped.rate(), shaped.au_names(), shaped.frames()), "AU26"));
}

TEST(ShapeTrack, MouthOnlyAddsAClosedAu45WhereThereWasNone) {
  const AuTrack track(k30, {"AU06", "AU12", "AU25", "AU26"}, 10);
  TrackShaping shaping;
  shaping.mouth_only = true;
  const AuTrack shaped = shape_track(track, shaping);
  ASSERT_TRUE(shaped.has("AU45"));  // so that a renderer does not blink procedurally
  EXPECT_EQ(shaped.au_names().size(), 5u);
}

TEST(ShapeTrack, SmileBiasMovesAu06AndAu12Only) {
  const AuTrack track = real_track();
  for (const double bias : {0.4, -0.4, 1.0, -1.0}) {
    TrackShaping shaping;
    shaping.smile_bias = bias;
    const AuTrack shaped = shape_track(track, shaping);
    expect_only_changed(track, shaped, {"AU06", "AU12"});
    for (const char* au : {"AU06", "AU12"}) {
      const std::size_t i = *track.index_of(au);
      for (std::int64_t f = 0; f < track.frames(); ++f) {
        const float expected = std::clamp(track.value(f, i) + static_cast<float>(2.5 * bias), 0.0f, 5.0f);
        ASSERT_FLOAT_EQ(shaped.value(f, i), expected) << au << " bias " << bias;
      }
      EXPECT_TRUE(column_changed(track, shaped, au));
    }
  }
}

TEST(ShapeTrack, SmileBiasAddsTheSmileToATrackWithoutOne) {
  const AuTrack track(k30, {"AU25", "AU26"}, 4);
  TrackShaping up;
  up.smile_bias = 0.5;
  const AuTrack raised = shape_track(track, up);
  EXPECT_FLOAT_EQ(raised.value_or_zero(2, "AU12"), 1.25f);
  EXPECT_FLOAT_EQ(raised.value_or_zero(2, "AU06"), 1.25f);
  TrackShaping down;
  down.smile_bias = -0.5;
  EXPECT_EQ(shape_track(track, down).au_names(), track.au_names());  // nothing to lower
}

TEST(ShapeTrack, OutOfRangeKnobsAreUsageErrors) {
  EXPECT_THROW(shape_track(AuTrack(k30, {"AU12"}, 2), {false, 1.5, 0, false}), UsageError);
  EXPECT_THROW(shape_track(AuTrack(k30, {"AU12"}, 2), {false, 0, -5, false}), UsageError);
  EXPECT_THROW(shape_track(AuTrack(k30, {"AU12"}, 2), {false, 0, 1e6, false}), UsageError);
  EXPECT_THROW(shape_track(AuTrack(k30, {"AU12"}, 2), {false, std::nan(""), 0, false}), UsageError);
}

TEST(ShapeTrack, EyesOpenHoldsAu45AtZeroAndNothingElse) {
  const AuTrack track = real_track();
  TrackShaping shaping;
  shaping.eyes_open = true;
  const AuTrack shaped = shape_track(track, shaping);
  expect_only_changed(track, shaped, {"AU45"});
  EXPECT_TRUE(column_changed(track, shaped, "AU45"));
  for (std::int64_t f = 0; f < shaped.frames(); ++f) ASSERT_EQ(shaped.value_or_zero(f, "AU45"), 0.0f);
}

// ---------------------------------------------------------------- smoothing

TEST(SmoothTrack, ZeroPhaseAPulseKeepsItsCentreAndItsArea) {
  AuTrack track(k30, {"AU26", "AU45"}, 91);
  track.set_value(45, 0, 3.0f);
  track.set_value(46, 0, 3.0f);
  track.set_value(45, 1, 3.0f);
  const AuTrack smooth = smooth_track(track, 100.0);
  double area = 0, moment = 0;
  for (std::int64_t f = 0; f < smooth.frames(); ++f) {
    area += smooth.value(f, 0);
    moment += f * smooth.value(f, 0);
  }
  EXPECT_NEAR(area, 6.0, 1e-4);             // nothing lost away from the ends
  EXPECT_NEAR(moment / area, 45.5, 1e-4);   // centred where the pulse was: no delay
  EXPECT_LT(smooth.value(45, 0), 1.5f);     // spread out
  EXPECT_GT(smooth.value(40, 0), 0.0f);
  EXPECT_NEAR(smooth.value(42, 0), smooth.value(49, 0), 1e-6);  // symmetric about 45.5
  // AU45 is kept sharp: a blink smoothed away would never close the eyes.
  EXPECT_EQ(smooth.value(45, 1), 3.0f);
  EXPECT_EQ(smooth.value(44, 1), 0.0f);
}

TEST(SmoothTrack, ConstantsAndRampsSurviveTheEnds) {
  AuTrack track(k30, {"AU06", "AU12"}, 100);
  for (std::int64_t f = 0; f < 100; ++f) {
    track.set_value(f, 0, 2.0f);
    track.set_value(f, 1, 0.1f * static_cast<float>(f));
  }
  const AuTrack smooth = smooth_track(track, 200.0);
  for (std::int64_t f = 0; f < 100; ++f) ASSERT_NEAR(smooth.value(f, 0), 2.0f, 1e-5) << f;  // no pull to 0 at the ends
  // Linear stays linear wherever the whole kernel (3 sigma = 18 frames) fits.
  for (std::int64_t f = 18; f < 82; ++f) ASSERT_NEAR(smooth.value(f, 1), 0.1f * f, 1e-4) << f;
}

TEST(SmoothTrack, SmoothsARealTrackWithoutDelayingIt) {
  const AuTrack track = real_track();
  TrackShaping shaping;
  shaping.smoothing_ms = 80;
  const AuTrack smooth = shape_track(track, shaping);
  std::vector<std::string> moving;
  for (const auto& au : track.au_names())
    if (au != "AU45") moving.push_back(au);
  expect_only_changed(track, smooth, moving);  // AU45 and the frame metadata
  const std::size_t jaw = *track.index_of("AU26");
  // Less frame-to-frame jitter ...
  double rough_in = 0, rough_out = 0;
  for (std::int64_t f = 1; f < track.frames(); ++f) {
    rough_in += std::abs(track.value(f, jaw) - track.value(f - 1, jaw));
    rough_out += std::abs(smooth.value(f, jaw) - smooth.value(f - 1, jaw));
  }
  EXPECT_LT(rough_out, 0.6 * rough_in);
  // ... and the best alignment with the input is at lag 0.
  const auto correlation_at = [&](int lag) {
    double sum = 0;
    for (std::int64_t f = 5; f + 5 < track.frames(); ++f) sum += track.value(f, jaw) * smooth.value(f + lag, jaw);
    return sum;
  };
  for (const int lag : {-3, -2, -1, 1, 2, 3}) EXPECT_GT(correlation_at(0), correlation_at(lag)) << lag;
}

// ---------------------------------------------------------------- the AU45 curve

TEST(EyeClosure, Au45CurveAndItsInverse) {
  EXPECT_EQ(eye_closure_from_au45(0.0f), 0.0f);
  EXPECT_EQ(eye_closure_from_au45(0.5f), 0.0f);
  EXPECT_FLOAT_EQ(eye_closure_from_au45(1.25f), 0.5f);
  EXPECT_EQ(eye_closure_from_au45(2.0f), 1.0f);
  EXPECT_EQ(eye_closure_from_au45(4.0f), 1.0f);
  for (const float c : {0.0f, 0.1f, 0.37f, 0.5f, 0.99f, 1.0f}) EXPECT_NEAR(eye_closure_from_au45(au45_for_eye_closure(c)), c, 1e-6f);
}

}  // namespace
}  // namespace voiceface
