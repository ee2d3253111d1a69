// The degradations on real speech (fixture takes): the SNR, spectrum, room decay,
// telephone band and codec alignment each condition promises, and that the labels stay
// aligned (no condition but speed moves the signal in time).
#include "degrade/degrade.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>

#include "audio/decode.h"
#include "audio/resample.h"
#include "common/error.h"
#include "features/autocorrelation.h"
#include "support/test_support.h"

namespace voiceface::degrade {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kRate = 16000;

std::vector<float> speech(std::size_t take = 0) {
  return to_analysis(decode_audio(testing::ravdess_takes().at(take).audio)).samples;
}

double mean_square(const std::vector<float>& x) {
  double sum = 0;
  for (float v : x) sum += double(v) * v;
  return sum / double(x.size());
}

std::vector<float> difference(const std::vector<float>& a, const std::vector<float>& b) {
  std::vector<float> d(a.size());
  for (std::size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  return d;
}

double db(double ratio) { return 10.0 * std::log10(ratio); }

double correlation(const std::vector<float>& a, const std::vector<float>& b) {
  double ab = 0, aa = 0, bb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ab += double(a[i]) * b[i];
    aa += double(a[i]) * a[i];
    bb += double(b[i]) * b[i];
  }
  return ab / std::sqrt(aa * bb);
}

// Mean power per frequency bin of x between lo and hi Hz (a plain DFT over 2048-sample blocks).
double band_power(const std::vector<float>& x, double lo, double hi) {
  constexpr int kBlock = 2048;
  double sum = 0;
  int count = 0;
  for (std::size_t start = 0; start + kBlock <= x.size() && start < 8 * kBlock; start += kBlock) {
    for (int k = int(lo * kBlock / kRate); k <= int(hi * kBlock / kRate); ++k) {
      std::complex<double> acc = 0;
      for (int n = 0; n < kBlock; ++n) acc += double(x[start + n]) * std::polar(1.0, -2.0 * kPi * k * n / kBlock);
      sum += std::norm(acc);
      ++count;
    }
  }
  return sum / count;
}

std::vector<float> tone(double hz, double seconds, float amplitude = 0.3f) {
  std::vector<float> x(std::size_t(seconds * kRate));
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = amplitude * float(std::sin(2 * kPi * hz * double(i) / kRate));
  return x;
}

TEST(DegradeConditions, ParseAndNameRoundTrip) {
  for (const char* text : {"clean", "noise-white:20", "noise-pink:0", "noise-brown:-5", "noise-babble:10", "reverb:0.5",
                           "telephone", "mp3:64", "opus:16", "gain:-12", "speed:1.05"})
    EXPECT_EQ(parse_condition(text).name(), text);
  EXPECT_EQ(parse_condition("reverb:0.50").name(), "reverb:0.5");
  const auto list = parse_condition_list("clean,noise-white:20,telephone");
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[1].kind, Kind::white_noise);
  EXPECT_DOUBLE_EQ(list[1].value, 20.0);
  EXPECT_FALSE(parse_condition("speed:1.1").keeps_length());
  EXPECT_TRUE(parse_condition("reverb:1").keeps_length());
}

TEST(DegradeConditions, BadNamesAndValuesSayWhatIsAccepted) {
  const auto message = [](const std::string& text) {
    try {
      parse_condition_list(text);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("noise-purple:20").find("noise-white:SNR"), std::string::npos) << message("noise-purple:20");
  EXPECT_NE(message("noise-white").find("give a number"), std::string::npos);
  EXPECT_NE(message("noise-white:loud").find("give a number"), std::string::npos);
  EXPECT_NE(message("reverb:9").find("outside 0.05 to 4"), std::string::npos) << message("reverb:9");
  EXPECT_NE(message("telephone:8").find("takes no value"), std::string::npos);
  EXPECT_NE(message("clean,clean").find("twice"), std::string::npos);
  EXPECT_NE(message("clean,,telephone").find("empty item"), std::string::npos);
}

TEST(Degrade, WhiteNoiseArrivesAtTheAskedSnrAgainstTheActiveSpeechLevel) {
  const std::vector<float> clean = speech();
  for (const double snr : {0.0, 10.0, 20.0}) {
    std::mt19937_64 rng(7);
    const std::vector<float> noisy = add_noise(clean, NoiseColour::white, snr, rng);
    ASSERT_EQ(noisy.size(), clean.size());
    const double measured = db(features::active_speech_power(clean, {}) / mean_square(difference(noisy, clean)));
    EXPECT_NEAR(measured, snr, 0.05);
  }
}

TEST(Degrade, TheSameSeedGivesTheSameSamplesAndAnotherSeedOthers) {
  const std::vector<float> clean = speech();
  const Condition condition = parse_condition("noise-pink:10");
  std::mt19937_64 a(3), b(3), c(4);
  const auto first = apply(condition, clean, a), second = apply(condition, clean, b), third = apply(condition, clean, c);
  EXPECT_EQ(first, second);
  EXPECT_NE(first, third);
}

TEST(Degrade, PinkNoiseHasEqualPowerPerOctaveAndBrownFallsThreeDbAnOctave) {
  const std::vector<float> silence(8 * 2048, 0.0f);
  std::mt19937_64 rng(1);
  const std::vector<float> white = add_noise(silence, NoiseColour::white, 0, rng);
  const std::vector<float> pink = add_noise(silence, NoiseColour::pink, 0, rng);
  const std::vector<float> brown = add_noise(silence, NoiseColour::brown, 0, rng);
  // Power per bin: white flat, pink -3 dB an octave, brown -6 dB an octave; two octaves
  // between 500-1000 Hz and 2000-4000 Hz.
  const auto slope = [](const std::vector<float>& x) { return db(band_power(x, 2000, 4000) / band_power(x, 500, 1000)) / 2; };
  EXPECT_NEAR(slope(white), 0.0, 0.7);
  EXPECT_NEAR(slope(pink), -3.0, 0.7);
  EXPECT_NEAR(slope(brown), -6.0, 0.7);
}

TEST(Degrade, BabbleMixesOtherVoicesAtTheAskedSnrAndNeedsThem) {
  const std::vector<float> clean = speech(0);
  const std::vector<float> other1 = speech(5), other2 = speech(9), other3 = speech(13);
  const Voices voices{&other1, &other2, &other3};
  std::mt19937_64 rng(2);
  const std::vector<float> noisy = add_babble(clean, voices, 10, rng);
  ASSERT_EQ(noisy.size(), clean.size());
  const std::vector<float> added = difference(noisy, clean);
  EXPECT_NEAR(db(features::active_speech_power(clean, {}) / mean_square(added)), 10.0, 0.05);
  // Voices, not noise: the added sound rises and falls as speech does, so its 16 ms
  // frame energies spread far wider than steady noise's.
  const auto spread_db = [](const std::vector<float>& x) {
    std::vector<double> energy;
    for (std::size_t i = 0; i + 256 <= x.size(); i += 256) {
      double e = 0;
      for (std::size_t n = i; n < i + 256; ++n) e += double(x[n]) * x[n];
      energy.push_back(e);
    }
    std::sort(energy.begin(), energy.end());
    return db(energy[energy.size() * 9 / 10] / energy[energy.size() / 10]);
  };
  std::mt19937_64 white_rng(2);
  EXPECT_GT(spread_db(added), 6.0);
  EXPECT_LT(spread_db(difference(add_noise(clean, NoiseColour::white, 10, white_rng), clean)), 2.0);
  EXPECT_THROW(add_babble(clean, {}, 10, rng), UsageError);
}

TEST(Degrade, ReverbKeepsTheDirectSoundInPlaceAndDecaysSixtyDbInRt60) {
  std::vector<float> impulse(2 * kRate, 0.0f);
  impulse[0] = 1.0f;
  std::mt19937_64 rng(5);
  const std::vector<float> response = reverberate(impulse, 0.5, rng);
  ASSERT_EQ(response.size(), impulse.size());
  EXPECT_FLOAT_EQ(response[0], 1.0f);
  const auto energy = [&](double from_s) {
    double sum = 0;
    for (std::size_t i = std::size_t(from_s * kRate); i < std::size_t((from_s + 0.02) * kRate); ++i)
      sum += double(response[i]) * response[i];
    return sum;
  };
  EXPECT_NEAR(db(energy(0.45) / energy(0.05)), -48.0, 4.0);  // 0.4 s of a 0.5 s RT60: -48 dB
  // Direct and reverberant sound equally strong (0 dB DRR).
  double tail = 0;
  for (std::size_t i = 1; i < response.size(); ++i) tail += double(response[i]) * response[i];
  EXPECT_NEAR(db(tail), 0.0, 0.01);

  const std::vector<float> clean = speech();
  const std::vector<float> wet = reverberate(clean, 0.8, rng);
  EXPECT_EQ(measure_delay(clean, wet, 400), 0);
}

TEST(Degrade, TelephoneKeepsThreeHundredToThirtyFourHundredHertz) {
  const auto gain_db = [](double hz) {
    const std::vector<float> x = tone(hz, 1.0);
    const std::vector<float> y = telephone_band(x);
    EXPECT_EQ(y.size(), x.size());
    // Away from the edges, where the filters settle.
    const std::vector<float> xm(x.begin() + 4000, x.end() - 4000), ym(y.begin() + 4000, y.end() - 4000);
    return db(mean_square(ym) / mean_square(xm));
  };
  EXPECT_NEAR(gain_db(1000), 0.0, 1.0);
  EXPECT_LT(gain_db(100), -15.0);
  EXPECT_LT(gain_db(5000), -40.0);
  // In time: a 1 kHz burst comes out where it went in (its energy's centre within 1 ms;
  // the band edges' filters delay the band's middle by a fraction of that).
  std::vector<float> burst(kRate, 0.0f);
  for (int n = 0; n < 800; ++n)
    burst[std::size_t(8000 + n)] = float(std::sin(2 * kPi * 1000 * n / kRate) * (0.5 - 0.5 * std::cos(2 * kPi * n / 800)));
  const auto centre = [](const std::vector<float>& x) {
    double weighted = 0, total = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      weighted += double(i) * x[i] * x[i];
      total += double(x[i]) * x[i];
    }
    return weighted / total;
  };
  EXPECT_NEAR(centre(telephone_band(burst)), centre(burst), 16.0);
}

TEST(Degrade, CodecRoundTripsAreAlignedToTheSampleAndStayCloseToTheSpeech) {
  const std::vector<float> clean = speech();
  for (const auto& [codec, kbits, least_r] : {std::tuple{Codec::mp3, 64, 0.95}, std::tuple{Codec::opus, 16, 0.6}}) {
    const std::vector<float> coded = codec_round_trip(clean, codec, kbits);
    ASSERT_EQ(coded.size(), clean.size());
    // Within one sample (62.5 us) either way: at 16 kbit/s Opus keeps the waveform only
    // roughly, so its correlation peak may sit a sample off.
    EXPECT_LE(measure_delay(clean, coded, 64), 1) << kbits;
    EXPECT_LE(measure_delay(coded, clean, 64), 1) << kbits;
    EXPECT_GT(correlation(clean, coded), least_r) << kbits;
    EXPECT_NE(coded, clean);
  }
}

TEST(Degrade, LevelChangesScaleAndClip) {
  const std::vector<float> x{0.5f, -0.25f, 0.01f};
  const std::vector<float> quieter = change_level(x, -20 * std::log10(2.0));
  EXPECT_NEAR(quieter[0], 0.25f, 1e-6);
  const std::vector<float> louder = change_level(x, 20);
  EXPECT_FLOAT_EQ(louder[0], 1.0f);
  EXPECT_FLOAT_EQ(louder[1], -1.0f);
  EXPECT_NEAR(louder[2], 0.1f, 1e-6);
}

TEST(Degrade, SpeedChangesTheLengthByTheFactorItReports) {
  const std::vector<float> clean = speech();
  const SpeedChange faster = change_speed(clean, 1.1);
  EXPECT_EQ(faster.source_rate, 17600);
  EXPECT_NEAR(double(faster.signal.size()), double(clean.size()) / 1.1, 1.0);
  EXPECT_GT(change_speed(clean, 0.9).signal.size(), clean.size());
}

TEST(Degrade, MeasureDelayFindsAKnownShift) {
  const std::vector<float> clean = speech();
  std::vector<float> delayed(123, 0.0f);
  delayed.insert(delayed.end(), clean.begin(), clean.end());
  EXPECT_EQ(measure_delay(clean, delayed, 1000), 123);
  EXPECT_EQ(measure_delay(clean, clean, 1000), 0);
  EXPECT_EQ(measure_delay(std::vector<float>(100, 0.0f), clean, 10), 0);
}

}  // namespace
}  // namespace voiceface::degrade
