// The loudness condition: AU25/AU26 follow the audio's RMS envelope through the lines of
// the evaluation's "rms loudness" baseline, the smile stays neutral; and those lines are
// the ones that baseline fits on RAVDESS actors 01-16 (with the full corpus).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "audio/decode.h"
#include "review/sources.h"
#include "support/test_support.h"
#include "train/dataset.h"
#include "train/evaluate.h"

namespace voiceface::review {
namespace {

TEST(ReviewLoudness, MouthFollowsTheEnvelopeAndTheSmileRests) {
  const auto take = testing::ravdess_takes().front();
  const AudioClip audio = decode_audio(take.audio);
  const FrameRate rate{30, 1};
  const std::int64_t frames = rate.frames_covering(audio.duration_seconds());
  const AuTrack track = loudness_track(audio, rate, frames);
  ASSERT_EQ(track.frames(), frames);
  ASSERT_EQ(track.au_names(), shown_aus());
  float lowest = 5, highest = 0;
  for (std::int64_t n = 0; n < frames; ++n) {
    EXPECT_EQ(track.value_or_zero(n, "AU06"), 0.0f);
    EXPECT_EQ(track.value_or_zero(n, "AU12"), 0.0f);
    const float jaw = track.value_or_zero(n, "AU26");
    EXPECT_GE(jaw, 0.0f);
    EXPECT_LE(jaw, 5.0f);
    lowest = std::min(lowest, jaw);
    highest = std::max(highest, jaw);
  }
  // RAVDESS takes start and end in silence and speak in between: the jaw moves.
  EXPECT_GT(highest - lowest, 0.5f) << "the jaw hardly moves: " << lowest << " .. " << highest;
  // Silence (the first frame) is below speech (the loudest frame).
  EXPECT_LT(track.value_or_zero(0, "AU26"), highest);
}

TEST(ReviewLoudness, StillAndShiftedTracks) {
  const AuTrack still = still_track({30, 1}, 10);
  for (std::int64_t n = 0; n < 10; ++n)
    for (const auto& au : shown_aus()) EXPECT_EQ(still.value_or_zero(n, au), 0.0f);
  AuTrack ramp({30, 1}, {"AU26"}, 30);
  for (std::int64_t n = 0; n < 30; ++n) ramp.set_value(n, 0, static_cast<float>(n));
  const AuTrack late = shift_track(ramp, 300);  // audio 300 ms late: the face 9 frames ahead
  EXPECT_EQ(late.value(0, 0), 9.0f);
  EXPECT_EQ(late.value(20, 0), 29.0f);
  EXPECT_EQ(late.value(29, 0), 29.0f);  // held at the end
  const AuTrack early = shift_track(ramp, -100);
  EXPECT_EQ(early.value(0, 0), 0.0f);
  EXPECT_EQ(early.value(10, 0), 7.0f);
}

TEST(ReviewLoudness, LinesAreTheEvaluationBaselineOnActors1To16) {
  VOICEFACE_REQUIRE_CORPUS();
  std::vector<int> actors;
  for (int a = 1; a <= 16; ++a) actors.push_back(a);
  const auto all = train::find_ravdess_takes(testing::corpus_ravdess_dir());
  NullProgress quiet;
  const std::vector<std::string> aus{"AU25", "AU26"};
  const train::Dataset data = train::load_dataset(train::select_actors(all, actors, true), aus, features::FeatureConfig{}, quiet);
  std::vector<std::size_t> takes(data.takes.size());
  for (std::size_t i = 0; i < takes.size(); ++i) takes[i] = i;
  const train::Baselines fitted = train::fit_baselines(data, takes);
  for (const LoudnessLine& line : loudness_lines()) {
    const std::size_t a = static_cast<std::size_t>(std::find(aus.begin(), aus.end(), line.au) - aus.begin());
    ASSERT_TRUE(fitted.loudness[a].has_value()) << line.au;
    EXPECT_NEAR(line.intercept, fitted.loudness[a]->intercept, 5e-4) << line.au << " intercept: the fit gives "
                                                                     << fitted.loudness[a]->intercept;
    EXPECT_NEAR(line.slope, fitted.loudness[a]->slope, 5e-3) << line.au << " slope: the fit gives " << fitted.loudness[a]->slope;
  }
}

}  // namespace
}  // namespace voiceface::review
