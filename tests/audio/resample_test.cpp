// to_analysis and resample_mono on signals with known answers (sines: length, frequency,
// amplitude, phase; tones above Nyquist: removed) and on real speech against sox.
#include "audio/resample.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "audio/decode.h"
#include "audio_test_util.h"
#include "support/test_support.h"

namespace voiceface {
namespace {
namespace fs = std::filesystem;

AudioClip mono_clip(int rate, std::vector<float> samples) {
  AudioClip clip;
  clip.source = "generated";
  clip.sample_rate = rate;
  clip.channels = 1;
  clip.samples = std::move(samples);
  return clip;
}

std::int64_t expected_length(std::int64_t frames, int rate) {
  return std::llround(static_cast<double>(frames) * 16000.0 / rate);
}

// A 1 kHz sine at 0.5 through to_analysis, at rates that divide 16 kHz evenly (48, 96),
// awkwardly (44.1, 22.05) and that need upsampling (8).
class SineToAnalysis : public ::testing::TestWithParam<int> {};

TEST_P(SineToAnalysis, KeepsLengthFrequencyAmplitudeAndPhase) {
  const int rate = GetParam();
  constexpr double kFrequency = 1000.0, kAmplitude = 0.5;
  // 2 s plus an odd number of frames, so that the output length has to be rounded.
  const std::int64_t frames = 2 * static_cast<std::int64_t>(rate) + 7;
  const AnalysisSignal out = to_analysis(mono_clip(rate, testing::sine(rate, frames, kFrequency, kAmplitude)));
  ASSERT_EQ(static_cast<std::int64_t>(out.samples.size()), expected_length(frames, rate));
  EXPECT_NEAR(out.duration_seconds(), static_cast<double>(frames) / rate, 1.0 / 16000);

  // Away from the ends, where the filter sees the signal start and stop.
  const std::size_t begin = 160, end = out.samples.size() - 160;  // 10 ms in from each end
  const double seconds = static_cast<double>(end - begin) / 16000.0;
  EXPECT_NEAR(testing::zero_crossings(out.samples, begin, end), 2 * kFrequency * seconds, 2.0);
  EXPECT_NEAR(testing::peak(out.samples, begin, end), kAmplitude, 0.005);
  EXPECT_NEAR(testing::rms(out.samples, begin, end), kAmplitude / std::sqrt(2.0), 0.003);
  // Time-aligned: output sample k is the sine at k / 16000 s, no filter delay.
  const std::vector<float> ideal = testing::sine(16000, static_cast<std::int64_t>(out.samples.size()), kFrequency, kAmplitude);
  double worst = 0.0;
  for (std::size_t k = begin; k < end; ++k) worst = std::max(worst, std::abs(double(out.samples[k]) - ideal[k]));
  // A delay of a thousandth of a sample would already show as 2e-4 here.
  EXPECT_LT(worst, 1e-4);
}

INSTANTIATE_TEST_SUITE_P(Rates, SineToAnalysis, ::testing::Values(48000, 44100, 96000, 22050, 8000, 16000),
                         [](const auto& rate) { return std::to_string(rate.param) + "Hz"; });

TEST(ToAnalysis, RemovesTonesAboveTheNewNyquistInsteadOfFoldingThem) {
  // At 16 kHz, 9 kHz would alias to 7 kHz and 12 kHz to 4 kHz: squarely in the speech band.
  for (int rate : {48000, 44100}) {
    for (double frequency : {8500.0, 9000.0, 12000.0, 20000.0}) {
      SCOPED_TRACE(std::to_string(rate) + " Hz input, tone at " + std::to_string(frequency));
      const AnalysisSignal out = to_analysis(mono_clip(rate, testing::sine(rate, rate, frequency, 0.5)));
      EXPECT_LT(testing::rms(out.samples, 160, out.samples.size() - 160), 0.5 / std::sqrt(2.0) * 1e-3);  // -60 dB
    }
  }
}

TEST(ToAnalysis, KeepsTheSpeechBand) {
  for (double frequency : {100.0, 3000.0, 6000.0}) {
    SCOPED_TRACE(frequency);
    const AnalysisSignal out = to_analysis(mono_clip(48000, testing::sine(48000, 48000, frequency, 0.5)));
    EXPECT_NEAR(testing::rms(out.samples, 800, out.samples.size() - 800), 0.5 / std::sqrt(2.0), 0.5 / std::sqrt(2.0) * 0.06);  // 0.5 dB
  }
}

TEST(ToAnalysis, StereoDownmixesToTheMeanOfTheChannels) {
  // Different content in each channel, at 16 kHz so no resampling blurs the comparison.
  const auto left = testing::sine(16000, 16000, 440.0, 0.6), right = testing::sine(16000, 16000, 2500.0, 0.3);
  AudioClip stereo;
  stereo.sample_rate = 16000;
  stereo.channels = 2;
  for (std::size_t i = 0; i < left.size(); ++i) {
    stereo.samples.push_back(left[i]);
    stereo.samples.push_back(right[i]);
  }
  const AnalysisSignal out = to_analysis(stereo);
  ASSERT_EQ(out.samples.size(), left.size());
  for (std::size_t i = 0; i < left.size(); ++i) ASSERT_FLOAT_EQ(out.samples[i], 0.5f * (left[i] + right[i])) << i;
}

TEST(ToAnalysis, StereoAt48kHzDownmixesThenResamples) {
  const auto signal = testing::sine(48000, 48000, 1000.0, 0.5);
  AudioClip opposite, same;
  opposite.sample_rate = same.sample_rate = 48000;
  opposite.channels = same.channels = 2;
  for (float s : signal) {
    opposite.samples.insert(opposite.samples.end(), {s, -s});  // cancels to silence
    same.samples.insert(same.samples.end(), {s, s});            // the mono signal itself
  }
  const AnalysisSignal cancelled = to_analysis(opposite);
  ASSERT_EQ(cancelled.samples.size(), 16000u);
  EXPECT_EQ(testing::peak(cancelled.samples), 0.0f);
  EXPECT_EQ(to_analysis(same).samples, resample_mono(signal, 48000, 16000));
}

TEST(ResampleMono, LengthIsRoundedAndEdgeCasesHold) {
  EXPECT_EQ(resample_mono(std::vector<float>(48001, 0.1f), 48000, 16000).size(), 16000u);  // 16000.33
  EXPECT_EQ(resample_mono(std::vector<float>(48002, 0.1f), 48000, 16000).size(), 16001u);  // 16000.67
  EXPECT_EQ(resample_mono(std::vector<float>(1, 0.1f), 44100, 16000).size(), 0u);          // 0.36
  EXPECT_EQ(resample_mono(std::vector<float>(2, 0.1f), 44100, 16000).size(), 1u);          // 0.73
  EXPECT_EQ(resample_mono(std::vector<float>(3, 0.1f), 8000, 16000).size(), 6u);
  EXPECT_TRUE(resample_mono({}, 48000, 16000).empty());
  const std::vector<float> same{0.1f, -0.2f, 0.3f};
  EXPECT_EQ(resample_mono(same, 16000, 16000), same);
  EXPECT_THROW(resample_mono(same, 0, 16000), std::invalid_argument);
  EXPECT_THROW(resample_mono(same, 16000, -1), std::invalid_argument);
  AudioClip empty;
  EXPECT_THROW(to_analysis(empty), std::invalid_argument);
}

TEST(ResampleMono, ConstantSignalStaysConstantToTheLastSample) {
  // The filter's look-ahead holds back the last output samples until the flush; if the
  // flush were missing, the padding to the exact length would show as zeros at the end.
  for (int rate : {48000, 44100, 96000, 8000}) {
    SCOPED_TRACE(rate);
    const auto out = resample_mono(std::vector<float>(static_cast<std::size_t>(rate) / 2 + 1, 0.5f), rate, 16000);
    ASSERT_EQ(static_cast<std::int64_t>(out.size()), expected_length(rate / 2 + 1, rate));
    for (std::size_t k = 0; k < out.size(); ++k) ASSERT_NEAR(out[k], 0.5f, 1e-3f) << "sample " << k << " of " << out.size();
  }
}

TEST(ResampleMono, LongInputsSpanningManyChunks) {
  // 30 s: the resampler works in chunks; a seam between them would show as a glitch.
  const std::int64_t frames = 30 * 44100 + 3;
  const auto out = resample_mono(testing::sine(44100, frames, 1000.0, 0.5), 44100, 16000);
  ASSERT_EQ(static_cast<std::int64_t>(out.size()), expected_length(frames, 44100));
  const auto ideal = testing::sine(16000, static_cast<std::int64_t>(out.size()), 1000.0, 0.5);
  double worst = 0.0;
  for (std::size_t k = 160; k + 160 < out.size(); ++k) worst = std::max(worst, std::abs(double(out[k]) - ideal[k]));
  EXPECT_LT(worst, 1e-4);
}

TEST(ToAnalysis, RealSpeechMatchesSoxResampling) {
  // sox's resampler (a different, independent design) as the reference on real speech.
  testing::ScratchDir scratch;
  const fs::path take = testing::ravdess_takes().at(0).audio;
  const fs::path by_sox = scratch / "sox16k.wav";
  testing::make_fixture("sox", {take.string(), "-e", "floating-point", "-b", "32", by_sox.string(), "rate", "-v", "16000"});
  const AudioClip clip = decode_audio(take);
  const AnalysisSignal ours = to_analysis(clip);
  const AudioClip theirs = decode_audio(by_sox);
  EXPECT_EQ(static_cast<std::int64_t>(ours.samples.size()), expected_length(clip.frames(), 48000));
  EXPECT_NEAR(static_cast<double>(theirs.samples.size()), static_cast<double>(ours.samples.size()), 1.0);
  EXPECT_GT(testing::correlation_at(theirs.samples, ours.samples, 0), 0.999);
  EXPECT_NEAR(testing::rms(ours.samples), testing::rms(theirs.samples), 0.02 * testing::rms(theirs.samples));
}

TEST(ToAnalysis, EveryRavdessTakeHasTheRightLength) {
  for (const auto& take : testing::ravdess_takes()) {
    SCOPED_TRACE(take.audio);
    const AudioClip clip = decode_audio(take.audio);
    const AnalysisSignal signal = to_analysis(clip);
    EXPECT_EQ(static_cast<std::int64_t>(signal.samples.size()), expected_length(clip.frames(), clip.sample_rate));
    EXPECT_GT(testing::rms(signal.samples), 1e-3);
  }
}

}  // namespace
}  // namespace voiceface
