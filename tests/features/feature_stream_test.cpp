// The features of a signal that comes in pieces (ActiveSpeechMeter, FeatureStream) against
// the same features of the signal held whole (measure_active_speech,
// autocorrelation_frames), on real speech with a pause in it, with the pieces' ends at
// awkward points: they must agree exactly, row for row.
#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <vector>

#include "audio/decode.h"
#include "audio/resample.h"
#include "features/autocorrelation.h"
#include "support/test_support.h"

namespace voiceface::features {
namespace {

// Two real takes with a second of digital silence between them, so that the active flags
// have pauses to find and the volume gain is not 1.
std::vector<float> speech_with_a_pause() {
  const auto takes = voiceface::testing::ravdess_takes();
  std::vector<float> signal = to_analysis(decode_audio(takes.at(0).audio)).samples;
  signal.insert(signal.end(), AnalysisSignal::kSampleRate, 0.0f);
  const std::vector<float> second = to_analysis(decode_audio(takes.at(5).audio)).samples;
  signal.insert(signal.end(), second.begin(), second.end());
  return signal;
}

// Pieces of these sizes in turn: shorter than a hop, a frame and a hop off by one, long.
const std::vector<std::size_t> kPieces = {1, 127, 129, 255, 257, 3, 5000};

TEST(ActiveSpeechMeter, InPiecesIsTheWholeSignalsMeasure) {
  const std::vector<float> signal = speech_with_a_pause();
  const FeatureConfig config;
  const ActiveSpeech whole = measure_active_speech(signal, config);
  ASSERT_GT(whole.power, 0.0);
  ASSERT_NE(std::count(whole.active.begin(), whole.active.end(), 0), 0) << "the pause is not found";
  ActiveSpeechMeter meter(config);
  for (std::size_t at = 0, i = 0; at < signal.size(); ++i) {
    const std::size_t n = std::min(kPieces[i % kPieces.size()], signal.size() - at);
    meter.push(signal.data() + at, n);
    at += n;
  }
  const ActiveSpeech pieces = meter.finish();
  EXPECT_EQ(pieces.power, whole.power);
  EXPECT_EQ(pieces.active, whole.active);
}

TEST(ActiveSpeechMeter, ShorterThanAFrameIsNoSpeech) {
  ActiveSpeechMeter meter(FeatureConfig{});
  const std::vector<float> short_signal(200, 0.5f);
  meter.push(short_signal.data(), short_signal.size());
  const ActiveSpeech speech = meter.finish();
  EXPECT_EQ(speech.power, 0.0);
  EXPECT_TRUE(speech.active.empty());
}

// A FeatureStream over `signal`, fed `kPieces`-sized pieces as it asks for more.
FeatureStream stream_of(const std::vector<float>& signal, const FeatureConfig& config) {
  const double power = measure_active_speech(signal, config).power;
  auto at = std::make_shared<std::size_t>(0);
  auto piece = std::make_shared<std::size_t>(0);
  return FeatureStream(config, static_cast<std::int64_t>(signal.size()), power, [&signal, at, piece](std::vector<float>& out) {
    if (*at == signal.size()) return false;
    const std::size_t n = std::min(kPieces[(*piece)++ % kPieces.size()], signal.size() - *at);
    out.insert(out.end(), signal.begin() + static_cast<std::ptrdiff_t>(*at), signal.begin() + static_cast<std::ptrdiff_t>(*at + n));
    *at += n;
    return true;
  });
}

TEST(FeatureStream, RowsAreTheWholeSignalsRows) {
  const std::vector<float> signal = speech_with_a_pause();
  const FeatureConfig config;
  AnalysisSignal whole_signal;
  whole_signal.samples = signal;
  const AutocorrelationFrames whole = autocorrelation_frames(whole_signal, config);
  StoredRows stored(whole);
  FeatureStream streamed = stream_of(signal, config);
  ASSERT_EQ(streamed.count(), whole.count);
  // As the sequence predictor reads them: overlapping chunks of rows, from before the
  // first frame to past the last, each starting where the last one's context began.
  const int k = config.coefficients;
  const std::int64_t length = 700, step = 450;
  for (std::int64_t first = -300; first < whole.count + 300; first += step) {
    std::vector<float> a(static_cast<std::size_t>(length * k), -1.0f), b(a.size(), -2.0f);
    stored.copy_rows(first, length, a.data());
    streamed.copy_rows(first, length, b.data());
    ASSERT_TRUE(a == b) << "rows from " << first;
  }
}

TEST(FeatureStream, AnEarlierRowAfterALaterOneIsALogicError) {
  const std::vector<float> signal = speech_with_a_pause();
  FeatureStream streamed = stream_of(signal, FeatureConfig{});
  std::vector<float> rows(static_cast<std::size_t>(10 * FeatureConfig{}.coefficients));
  streamed.copy_rows(100, 10, rows.data());
  streamed.copy_rows(100, 10, rows.data());  // the same rows again are still there
  EXPECT_THROW(streamed.copy_rows(99, 10, rows.data()), std::logic_error);
}

}  // namespace
}  // namespace voiceface::features
