// The sync report on real speech: the RAVDESS fixture's takes with the OpenFace tracks of
// their own video, the same tracks shifted by known amounts, speech with digital silence
// put around it, cut tracks, and the inputs for which a lag does not exist.
#include <gtest/gtest.h>

#include <sndfile.h>

#include <algorithm>
#include <cmath>
#include <iostream>

#include "audio/decode.h"
#include "audio/resample.h"
#include "check/sync_report.h"
#include "common/error.h"
#include "features/loudness.h"
#include "support/test_support.h"
#include "track/openface_csv.h"
#include "track/retime.h"

namespace voiceface::testing {
namespace {

using check::SyncReport;

struct Take {
  RavdessTake files;
  AudioClip audio;
  AnalysisSignal analysis;  // its 16 kHz mono signal
  AuTrack track;            // OpenFace's, gaps bridged, as `check` reads it
};

Take load(const RavdessTake& files) {
  AudioClip audio = decode_audio(files.audio);
  AnalysisSignal analysis = to_analysis(audio);
  return {files, std::move(audio), std::move(analysis), bridge_gaps(read_openface_csv(files.labels))};
}

// 16 kHz mono samples as a clip.
AudioClip clip(std::vector<float> samples, const std::string& name) {
  AudioClip c;
  c.source = name;
  c.sample_rate = AnalysisSignal::kSampleRate;
  c.channels = 1;
  c.samples = std::move(samples);
  return c;
}

std::vector<Take> all_takes() {
  std::vector<Take> takes;
  for (const RavdessTake& t : ravdess_takes()) takes.push_back(load(t));
  return takes;
}

SyncReport report_of(const Take& take) { return check::sync_report(take.audio, take.track, take.files.labels.string()); }

// The track with everything `seconds` later (earlier when negative): frame n shows what
// the original showed at n / rate - seconds, linearly interpolated, held at the ends.
AuTrack shifted(const AuTrack& track, double seconds) {
  AuTrack out = track;
  const double fps = track.rate().fps();
  for (std::int64_t n = 0; n < track.frames(); ++n) {
    const double position = std::clamp(static_cast<double>(n) - seconds * fps, 0.0, static_cast<double>(track.frames() - 1));
    const auto before = static_cast<std::int64_t>(position);
    const std::int64_t after = std::min(before + 1, track.frames() - 1);
    const double f = position - static_cast<double>(before);
    for (std::size_t a = 0; a < track.au_names().size(); ++a)
      out.set_value(n, a, static_cast<float>(track.value(before, a) * (1.0 - f) + track.value(after, a) * f));
  }
  return out;
}

// The takes whose true track the check times with confidence: the lag within BT.1359's
// detectability, r at least 0.5, no second peak as good. Chosen by the report's own
// figures (what a user would trust), so that a shift has one peak to move.
std::vector<Take> clear_takes() {
  std::vector<Take> clear;
  for (Take& take : all_takes()) {
    const SyncReport r = report_of(take);
    if (r.lag_ms && check::band_of(*r.lag_ms) == check::SyncBand::undetectable && *r.peak_r >= 0.5 && !r.ambiguous)
      clear.push_back(std::move(take));
  }
  return clear;
}

TEST(SyncReport, TrueTracksOfTheFixtureLagWithinDetectabilityInTheMedian) {
  // OpenFace's tracks of the takes' own video. Their mouths follow the loudness loosely
  // (smiling "happy" takes keep the lips apart in pauses), so single takes can peak a
  // syllable away; the median over all 24 says where the mouth sits against the sound.
  std::vector<double> lags;
  for (const Take& take : all_takes()) {
    const SyncReport r = report_of(take);
    ASSERT_TRUE(r.lag_ms) << take.files.labels << ": " << r.no_lag_reason;
    std::cout << take.files.labels.filename().string() << ": lag " << *r.lag_ms << " ms, r " << *r.peak_r << "\n";
    lags.push_back(*r.lag_ms);
  }
  ASSERT_EQ(lags.size(), 24u);
  std::sort(lags.begin(), lags.end());
  const double median = 0.5 * (lags[11] + lags[12]);
  std::cout << "median lag " << median << " ms\n";
  EXPECT_EQ(check::band_of(median), check::SyncBand::undetectable) << median;
  EXPECT_LE(std::abs(median), 2 * 1000.0 / 29.97) << "more than two frames from zero";
}

TEST(SyncReport, FindsATrackShiftedBy100MsEitherWay) {
  // Shifting the track moves the correlation curve by exactly the shift but for its ends
  // (the first or last 100 ms held, a little overlap lost), so the peak moves by the shift
  // to within the refinement's error: a parabola on a 10 ms grid is good to a few ms.
  // 15 ms, under half a frame, is the tolerance.
  const std::vector<Take> takes = clear_takes();
  ASSERT_GE(takes.size(), 4u) << "fewer takes with a clear peak than when this test was written";
  for (const Take& take : takes) {
    const double base = *report_of(take).lag_ms;
    for (const double shift_ms : {100.0, -100.0}) {
      Take moved = take;
      moved.track = shifted(take.track, shift_ms / 1000.0);
      const SyncReport r = report_of(moved);
      ASSERT_TRUE(r.lag_ms) << take.files.labels << ": " << r.no_lag_reason;
      EXPECT_NEAR(*r.lag_ms - base, shift_ms, 15.0) << take.files.labels << " shifted by " << shift_ms << " ms";
      std::cout << take.files.labels.filename().string() << ": " << base << " ms, shifted by " << shift_ms << ": "
                << *r.lag_ms << " ms\n";
    }
  }
}

// A stretch of the take's speech without a pause in it, with `silence` seconds of digital
// silence before and after, and the take's track moved with it; in the silences the mouth
// opening is `mouth`. The stretch is the longest run of frames within 30 dB of the take's
// 95th-percentile loudness, 10 dB clear of the report's -40 dB for silence, so that the
// only silence in the file is the silence put there.
struct SilenceCase {
  AudioClip audio;
  AuTrack track;
  std::int64_t silent_frames = 0;  // frames that start inside the digital silence
};

SilenceCase with_silence(const Take& take, double silence, float mouth) {
  const FrameRate rate = take.track.rate();
  const std::vector<float> loudness =
      features::loudness_envelope(take.analysis.samples, features::FeatureConfig{}, rate, take.track.frames());
  std::vector<float> sorted = loudness;
  std::sort(sorted.begin(), sorted.end());
  const float loud = sorted[static_cast<std::size_t>(0.95 * static_cast<double>(sorted.size() - 1))] * std::pow(10.0f, -30.0f / 20);
  std::int64_t first = 0, length = 0;
  for (std::int64_t n = 0, run = 0; n < take.track.frames(); ++n) {
    run = loudness[static_cast<std::size_t>(n)] >= loud ? run + 1 : 0;
    if (run > length) {
      length = run;
      first = n - run + 1;
    }
  }
  const auto sample = [&](std::int64_t frame) { return static_cast<std::ptrdiff_t>(std::llround(rate.time_of(frame) * 16000)); };
  const auto gap = static_cast<std::size_t>(std::llround(silence * 16000));

  SilenceCase c;
  std::vector<float> samples(gap, 0.0f);
  samples.insert(samples.end(), take.analysis.samples.begin() + sample(first), take.analysis.samples.begin() + sample(first + length));
  samples.insert(samples.end(), gap, 0.0f);
  c.audio = clip(std::move(samples), take.files.audio.string() + " with silence");
  const std::int64_t lead = rate.frames_covering(silence);
  const std::int64_t frames = rate.frames_covering(c.audio.duration_seconds());
  c.track = AuTrack(rate, take.track.au_names(), frames);
  const std::size_t au25 = *c.track.index_of("AU25"), au26 = *c.track.index_of("AU26");
  for (std::int64_t n = 0; n < frames; ++n) {
    const double t = rate.time_of(n);
    if (t < silence || t >= silence + rate.time_of(length)) {
      c.track.set_value(n, au25, mouth / 2);
      c.track.set_value(n, au26, mouth / 2);
      ++c.silent_frames;
    } else {
      const std::int64_t source = std::clamp<std::int64_t>(first + n - lead, 0, take.track.frames() - 1);
      for (std::size_t a = 0; a < c.track.au_names().size(); ++a) c.track.set_value(n, a, take.track.value(source, a));
    }
  }
  return c;
}

TEST(SyncReport, DigitalSilenceWithTheMouthClosedIsNeverOpenAndForcedOpenAlways) {
  for (const Take& take : all_takes()) {
    const SilenceCase closed = with_silence(take, 1.0, 0.0f), open = with_silence(take, 1.0, 3.0f);
    const SyncReport rc = check::sync_report(closed.audio, closed.track, "closed");
    const SyncReport ro = check::sync_report(open.audio, open.track, "open");
    // Every frame of the digital silence is silent, but for the one or two whose window
    // reaches into the speech.
    EXPECT_GE(rc.silent_frames, closed.silent_frames - 2) << take.files.audio;
    EXPECT_LE(rc.silent_frames, closed.silent_frames) << take.files.audio;
    ASSERT_TRUE(rc.open_in_silence && ro.open_in_silence) << take.files.audio;
    EXPECT_EQ(*rc.open_in_silence, 0.0) << take.files.audio << ": " << rc.silent_open << " of " << rc.silent_frames;
    EXPECT_EQ(*ro.open_in_silence, 1.0) << take.files.audio << ": " << ro.silent_open << " of " << ro.silent_frames;
    // The speech is the same in both.
    EXPECT_EQ(rc.speech_frames, ro.speech_frames);
    EXPECT_GT(rc.speech_frames, 0);
  }
}

double seconds_by_libsndfile(const std::filesystem::path& path) {
  SF_INFO info{};
  SNDFILE* file = sf_open(path.c_str(), SFM_READ, &info);
  if (!file) throw std::runtime_error("libsndfile cannot read " + path.string());
  sf_close(file);
  return static_cast<double>(info.frames) / info.samplerate;
}

TEST(SyncReport, DurationDifferenceIsTheTracksLengthMinusTheAudiosAndACutTrackIsShorterByTheCut) {
  for (const RavdessTake& files : ravdess_takes()) {
    const Take take = load(files);
    const double track_seconds = static_cast<double>(files.frames) / (30000.0 / 1001.0);  // 29.97 fps, MANIFEST's frames
    const SyncReport full = report_of(take);
    EXPECT_NEAR(full.duration_diff_ms, (track_seconds - seconds_by_libsndfile(files.audio)) * 1000.0, 0.01) << files.labels;
    constexpr std::int64_t kCut = 15;
    const AuTrack cut = retime(take.track, take.track.rate(), take.track.frames() - kCut);
    const SyncReport shorter = check::sync_report(take.audio, cut, "cut");
    EXPECT_NEAR(full.duration_diff_ms - shorter.duration_diff_ms, kCut * 1001.0 / 30.0, 0.01) << files.labels;
  }
}

TEST(SyncReport, AMouthThatNeverMovesHasNoLagAndSaysWhy) {
  const Take take = load(ravdess_takes().front());
  const AuTrack still(take.track.rate(), take.track.au_names(), take.track.frames());
  const SyncReport r = check::sync_report(take.audio, still, "still");
  EXPECT_FALSE(r.lag_ms);
  EXPECT_FALSE(r.peak_r);
  EXPECT_NE(r.no_lag_reason.find("never changes"), std::string::npos) << r.no_lag_reason;
  // The shares do not need a lag: a closed mouth is open nowhere.
  ASSERT_TRUE(r.open_in_silence && r.open_in_speech);
  EXPECT_EQ(*r.open_in_silence, 0.0);
  EXPECT_EQ(*r.open_in_speech, 0.0);
}

TEST(SyncReport, SilentAudioHasNoLagAndEveryFrameIsSilent) {
  const Take take = load(ravdess_takes().front());
  const SyncReport r = check::sync_report(clip(std::vector<float>(take.analysis.samples.size(), 0.0f), "silence"), take.track, "take");
  EXPECT_FALSE(r.lag_ms);
  EXPECT_NE(r.no_lag_reason.find("silent"), std::string::npos) << r.no_lag_reason;
  EXPECT_EQ(r.silent_frames, r.frames);
  EXPECT_EQ(r.speech_frames, 0);
  EXPECT_FALSE(r.open_in_speech) << "no speech frames: the share is undefined, not 0";
  ASSERT_TRUE(r.open_in_silence);
}

TEST(SyncReport, AnExcerptTooShortToTimeHasNoLag) {
  const Take take = load(ravdess_takes().front());
  // Half a second of the speech (from 1.5 s) and the track's frames over it.
  const auto from = take.analysis.samples.begin() + 24000;
  const AudioClip excerpt = clip(std::vector<float>(from, from + 8000), "excerpt");
  AuTrack part(take.track.rate(), take.track.au_names(), 15);
  const std::int64_t first = take.track.rate().frame_at(1.5);
  for (std::int64_t n = 0; n < part.frames(); ++n)
    for (std::size_t a = 0; a < part.au_names().size(); ++a) part.set_value(n, a, take.track.value(first + n, a));
  const SyncReport r = check::sync_report(excerpt, part, "short");
  EXPECT_FALSE(r.lag_ms);
  EXPECT_NE(r.no_lag_reason.find("overlap"), std::string::npos) << r.no_lag_reason;
}

TEST(SyncReport, OneMouthAuIsEnoughAndNoneIsAnInputErrorNamingTheTrack) {
  const Take take = load(ravdess_takes().front());
  const SyncReport jaw = check::sync_report(take.audio, select_aus(take.track, {"AU12", "AU26"}), "jaw.csv");
  EXPECT_EQ(jaw.mouth_aus, std::vector<std::string>{"AU26"});
  EXPECT_TRUE(jaw.lag_ms) << jaw.no_lag_reason;
  try {
    check::sync_report(take.audio, select_aus(take.track, {"AU06", "AU12"}), "smile.csv");
    FAIL() << "a track without AU25 and AU26 was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("smile.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("AU25"), std::string::npos) << e.what();
  }
}

TEST(SyncReport, BandsFollowBt1359) {
  using check::SyncBand;
  EXPECT_EQ(check::band_of(0.0), SyncBand::undetectable);
  EXPECT_EQ(check::band_of(45.0), SyncBand::undetectable);
  EXPECT_EQ(check::band_of(45.1), SyncBand::detectable);
  EXPECT_EQ(check::band_of(-125.0), SyncBand::undetectable);
  EXPECT_EQ(check::band_of(-125.1), SyncBand::detectable);
  EXPECT_EQ(check::band_of(90.0), SyncBand::detectable);
  EXPECT_EQ(check::band_of(90.1), SyncBand::unacceptable);
  EXPECT_EQ(check::band_of(-185.0), SyncBand::detectable);
  EXPECT_EQ(check::band_of(-185.1), SyncBand::unacceptable);
}

}  // namespace
}  // namespace voiceface::testing
