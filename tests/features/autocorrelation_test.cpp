// The feature maths on signals with known answers, and on real speech.
#include "features/autocorrelation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <random>

#include "audio/decode.h"
#include "audio/resample.h"
#include "common/error.h"
#include "support/test_support.h"

namespace voiceface::features {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kRate = AnalysisSignal::kSampleRate;

AnalysisSignal sine(double hz, double amplitude, double seconds, double phase = 0.0) {
  AnalysisSignal s;
  s.samples.resize(static_cast<std::size_t>(seconds * kRate));
  for (std::size_t n = 0; n < s.samples.size(); ++n)
    s.samples[n] = static_cast<float>(amplitude * std::sin(2.0 * kPi * hz * static_cast<double>(n) / kRate + phase));
  return s;
}

AnalysisSignal ravdess_speech() {
  const auto takes = voiceface::testing::ravdess_takes();
  return to_analysis(decode_audio(takes.at(0).audio));
}

TEST(FeatureConfig, WindowFrames) {
  FeatureConfig c;
  EXPECT_EQ(c.window_frames(), 64);
  c.window_ms = 1040;
  EXPECT_EQ(c.window_frames(), 128);
  c.window_ms = 700;
  EXPECT_THROW(c.window_frames(), UsageError);
  FeatureConfig bad;
  bad.coefficients = 300;
  EXPECT_THROW(bad.validate(), UsageError);
}

TEST(Autocorrelation, FrameCountCoversWholeFramesOnly) {
  const FeatureConfig c;
  AnalysisSignal s;
  s.samples.assign(255, 0.1f);
  EXPECT_EQ(autocorrelation_frames(s, c).count, 0);
  s.samples.assign(256, 0.1f);
  EXPECT_EQ(autocorrelation_frames(s, c).count, 1);
  s.samples.assign(16000, 0.1f);
  const auto f = autocorrelation_frames(s, c);
  EXPECT_EQ(f.count, (16000 - 256) / 128 + 1);
  EXPECT_EQ(f.values.size(), static_cast<std::size_t>(f.count * 32));
}

// A sine x[n] = A sin(w n + p), Hann window w[n] over N samples. Then
//   r[k] = A^2/2 (cos(w k) W[k] - Re(e^{i(w k + 2p')} S[k])),
//   W[k] = sum_n w[n] w[n+k],   S[k] = sum_n w[n] w[n+k] e^{2 i w n},
// so  |r[k]/r[0] - cos(w k) W[k]/W[0]| <= (|S[k]| + |S[0]|) / (W[0] - |S[0]|).
// With a whole number of periods per frame the mean is exactly 0 and DC removal is exact.
void expect_sine_autocorrelation(double hz) {
  const FeatureConfig c;
  const int N = c.frame_samples;
  const auto window = hann_window(N);
  const double w = 2.0 * kPi * hz / kRate;
  std::vector<double> W(32), bound(32);
  std::vector<double> S(32);
  for (int k = 0; k < 32; ++k) {
    std::complex<double> s = 0;
    for (int n = 0; n + k < N; ++n) {
      W[k] += window[n] * window[n + k];
      s += window[n] * window[n + k] * std::polar(1.0, 2.0 * w * n);
    }
    S[k] = std::abs(s);
  }
  for (int k = 0; k < 32; ++k) bound[k] = (S[k] + S[0]) / (W[0] - S[0]) + 2e-5;  // + float32 and the 1e-5 floor

  const auto f = autocorrelation_frames(sine(hz, 0.3, 1.0, 0.7), c);
  ASSERT_GT(f.count, 100);
  for (std::int64_t i = 0; i < f.count; ++i) {
    const float* row = f.row(i);
    // Every frame is active speech at the same level, so the volume normalization puts it at
    // the target level: lag 0 is 1 (to the window's ripple).
    EXPECT_NEAR(row[0], 1.0, 1e-3) << "frame " << i;
    for (int k = 1; k < 32; ++k)
      ASSERT_NEAR(row[k], std::cos(w * k) * W[k] / W[0], bound[k]) << hz << " Hz, frame " << i << ", lag " << k;
  }
  // The bound is tight enough to tell the tapered cosine from the plain one.
  double taper = 0.0, widest = 0.0;
  for (int k = 1; k < 32; ++k) {
    taper = std::max(taper, std::abs(std::cos(w * k) * (1.0 - W[k] / W[0])));
    widest = std::max(widest, bound[k]);
  }
  EXPECT_GT(taper, 10.0 * widest) << "taper " << taper << ", bound " << widest;
}

TEST(Autocorrelation, SineGivesTaperedCosine1000Hz) { expect_sine_autocorrelation(1000.0); }
TEST(Autocorrelation, SineGivesTaperedCosine2500Hz) { expect_sine_autocorrelation(2500.0); }
TEST(Autocorrelation, SineGivesTaperedCosine437Hz) { expect_sine_autocorrelation(62.5 * 7); }

TEST(Autocorrelation, ConstantIsRemovedAsDc) {
  const FeatureConfig c;
  AnalysisSignal dc;
  dc.samples.assign(8000, 0.5f);
  const auto f = autocorrelation_frames(dc, c);
  ASSERT_GT(f.count, 0);
  for (const float v : f.values) EXPECT_NEAR(v, 0.0f, 1e-6f);

  // A sine riding on a DC offset gives the sine's features.
  AnalysisSignal plain = sine(1000.0, 0.2, 0.5), offset = plain;
  for (auto& v : offset.samples) v += 0.4f;
  const auto a = autocorrelation_frames(plain, c), b = autocorrelation_frames(offset, c);
  ASSERT_EQ(a.values.size(), b.values.size());
  for (std::size_t i = 0; i < a.values.size(); ++i) EXPECT_NEAR(a.values[i], b.values[i], 2e-4f) << i;
}

TEST(Autocorrelation, SilenceIsZeroNotNaN) {
  const FeatureConfig c;
  AnalysisSignal silence;
  silence.samples.assign(16000, 0.0f);
  const auto f = autocorrelation_frames(silence, c);
  ASSERT_GT(f.count, 0);
  for (const float v : f.values) {
    ASSERT_TRUE(std::isfinite(v));
    EXPECT_EQ(v, 0.0f);
  }
  EXPECT_EQ(volume_normalization_gain(silence.samples, c), 1.0);

  // Speech followed by silence: the silent frames are zeros (the same as padding).
  AnalysisSignal mixed = ravdess_speech();
  const std::size_t speech = mixed.samples.size();
  mixed.samples.resize(speech + 8000, 0.0f);
  const auto g = autocorrelation_frames(mixed, c);
  for (std::int64_t i = static_cast<std::int64_t>(speech) / 128 + 2; i < g.count; ++i)
    for (int k = 0; k < 32; ++k) ASSERT_NEAR(g.row(i)[k], 0.0f, 1e-6f) << "frame " << i;
}

TEST(Autocorrelation, LogEnergyTracksLevelWithinAFile) {
  // Second half 20 dB quieter: lag 0 drops by log10(0.01) / 5 = 0.4.
  const FeatureConfig c;
  AnalysisSignal s = sine(1000.0, 0.3, 2.0);
  for (std::size_t n = s.samples.size() / 2; n < s.samples.size(); ++n) s.samples[n] *= 0.1f;
  const auto f = autocorrelation_frames(s, c);
  const float loud = f.row(20)[0], quiet = f.row(f.count - 20)[0];
  EXPECT_NEAR(loud - quiet, 0.4, 1e-3);
  EXPECT_GT(loud, 1.0f);  // louder than the utterance's average speech level
}

TEST(Autocorrelation, VolumeNormalizationMakesQuietAndLoudCopiesAlike) {
  const FeatureConfig c;
  const AnalysisSignal speech = ravdess_speech();
  AnalysisSignal quiet = speech, loud = speech;
  for (auto& v : quiet.samples) v *= 0.05f;
  for (auto& v : loud.samples) v *= 4.0f;
  const double g = volume_normalization_gain(speech.samples, c);
  EXPECT_NEAR(volume_normalization_gain(quiet.samples, c), g * 20.0, g * 20.0 * 1e-5);
  EXPECT_NEAR(volume_normalization_gain(loud.samples, c), g / 4.0, g / 4.0 * 1e-5);

  const auto a = autocorrelation_frames(quiet, c), b = autocorrelation_frames(loud, c);
  ASSERT_EQ(a.count, b.count);
  ASSERT_GT(a.count, 300);
  double max_diff = 0.0;
  for (std::size_t i = 0; i < a.values.size(); ++i)
    max_diff = std::max(max_diff, static_cast<double>(std::abs(a.values[i] - b.values[i])));
  EXPECT_LT(max_diff, 1e-4);
  // Not trivially equal: real speech gives varied features.
  double spread = 0.0;
  for (std::int64_t i = 1; i < a.count; ++i) spread += std::abs(a.row(i)[0] - a.row(i - 1)[0]);
  EXPECT_GT(spread / static_cast<double>(a.count), 0.01);
}

TEST(Window, StartIsCentredOnTime) {
  FeatureConfig c;
  EXPECT_EQ(window_start(0.0, c), -32);         // 520 ms: 32.5 frames before t, rounded
  EXPECT_EQ(window_start(1.0, c), 125 - 32);    // middle
  c.window_ms = 1040;
  EXPECT_EQ(window_start(0.0, c), -64);
  EXPECT_EQ(window_start(1.0, c), 125 - 64);
  for (const int ms : {520, 1040}) {
    c.window_ms = ms;
    const double span = (c.window_frames() - 1) * 128.0 + 256.0;
    for (int n = 0; n < 3000; ++n) {
      const double t = n * 1001.0 / 30000.0;  // 29.97 fps, as RAVDESS labels
      const double centre = window_start(t, c) * 128.0 + span / 2.0;
      ASSERT_LE(std::abs(centre - t * kRate), 64.0 + 1e-6) << "t = " << t;
    }
  }
}

TEST(Window, CopyZeroPadsPastBothEnds) {
  const FeatureConfig c;
  const auto f = autocorrelation_frames(ravdess_speech(), c);
  const int T = c.window_frames(), K = 32;
  std::vector<float> w(static_cast<std::size_t>(T * K), -7.0f);

  // Start of the file: t = 0 begins 32 frames before frame 0.
  const std::int64_t s0 = window_start(0.0, c);
  copy_window(f, s0, w.data());
  for (int j = 0; j < T; ++j)
    for (int k = 0; k < K; ++k) {
      const std::int64_t frame = s0 + j;
      const float expected = frame < 0 ? 0.0f : f.row(frame)[k];
      ASSERT_EQ(w[static_cast<std::size_t>(j * K + k)], expected) << j << "," << k;
    }

  // End of the file: the window of the last instant runs past the last frame.
  const double end = static_cast<double>(f.count * 128 + 128) / kRate;
  const std::int64_t s1 = window_start(end, c);
  ASSERT_GT(s1 + T, f.count);
  copy_window(f, s1, w.data());
  int padded = 0;
  for (int j = 0; j < T; ++j) {
    const std::int64_t frame = s1 + j;
    for (int k = 0; k < K; ++k) {
      const float expected = frame >= f.count ? 0.0f : f.row(frame)[k];
      ASSERT_EQ(w[static_cast<std::size_t>(j * K + k)], expected);
    }
    padded += frame >= f.count;
  }
  EXPECT_GE(padded, 30);

  // Entirely outside: all zeros.
  copy_window(f, f.count + 5, w.data());
  for (const float v : w) ASSERT_EQ(v, 0.0f);
  AutocorrelationFrames empty;
  empty.config = c;
  copy_window(empty, -3, w.data());
  for (const float v : w) ASSERT_EQ(v, 0.0f);
}

}  // namespace
}  // namespace voiceface::features
