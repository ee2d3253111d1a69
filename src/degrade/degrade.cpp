#include "degrade/degrade.h"

extern "C" {
#include <libavutil/tx.h>
}

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstring>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "audio/audio_clip.h"
#include "audio/decode.h"
#include "audio/libav_handles.h"
#include "audio/resample.h"
#include "common/error.h"
#include "features/autocorrelation.h"

namespace voiceface::degrade {
namespace {

constexpr int kRate = AnalysisSignal::kSampleRate;
constexpr double kPi = 3.14159265358979323846;

// ---- conditions by name ----

struct Family {
  Kind kind;
  const char* name;
  const char* value_name;  // what follows the colon in a name; nullptr: nothing does
  double low, high;        // accepted values
  const char* unit;
  bool has_value() const { return value_name != nullptr; }
};
constexpr Family kFamilies[] = {
    {Kind::clean, "clean", nullptr, 0, 0, ""},
    {Kind::white_noise, "noise-white", "SNR", -20, 80, "dB SNR"},
    {Kind::pink_noise, "noise-pink", "SNR", -20, 80, "dB SNR"},
    {Kind::brown_noise, "noise-brown", "SNR", -20, 80, "dB SNR"},
    {Kind::babble, "noise-babble", "SNR", -20, 80, "dB SNR"},
    {Kind::reverb, "reverb", "RT60", 0.05, 4, "s RT60"},
    {Kind::telephone, "telephone", nullptr, 0, 0, ""},
    {Kind::mp3, "mp3", "KBITS", 8, 320, "kbit/s"},
    {Kind::opus, "opus", "KBITS", 6, 256, "kbit/s"},
    {Kind::gain, "gain", "DB", -60, 40, "dB"},
    {Kind::speed, "speed", "FACTOR", 0.5, 2, "x"},
};

const Family& family_of(Kind kind) {
  for (const Family& f : kFamilies)
    if (f.kind == kind) return f;
  throw std::logic_error("degrade: unknown condition kind");
}

std::string accepted_names() {
  std::string text;
  for (const Family& f : kFamilies) {
    if (!text.empty()) text += ", ";
    text += f.name;
    if (f.has_value()) text += std::string(":") + f.value_name;
  }
  return text;
}

std::string number_text(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// ---- FFT (libavutil's av_tx) ----

class Fft {
public:
  Fft(int size, bool inverse) : size_(size) {
    const float scale = 1.0f;
    if (av_tx_init(&context_, &transform_, AV_TX_FLOAT_FFT, inverse ? 1 : 0, size, &scale, AV_TX_UNALIGNED) < 0)
      throw std::runtime_error("libavutil cannot make an FFT of " + std::to_string(size) + " points");
  }
  ~Fft() { av_tx_uninit(&context_); }
  Fft(const Fft&) = delete;
  Fft& operator=(const Fft&) = delete;

  std::vector<AVComplexFloat> operator()(std::vector<AVComplexFloat> in) {
    std::vector<AVComplexFloat> out(static_cast<std::size_t>(size_));
    transform_(context_, out.data(), in.data(), sizeof(AVComplexFloat));
    return out;
  }

private:
  int size_;
  AVTXContext* context_ = nullptr;
  av_tx_fn transform_ = nullptr;
};

int fft_size_for(std::size_t samples) {
  int size = 2;
  while (static_cast<std::size_t>(size) < samples) size *= 2;
  return size;
}

std::vector<AVComplexFloat> to_complex(const std::vector<float>& x, int size) {
  std::vector<AVComplexFloat> c(static_cast<std::size_t>(size), AVComplexFloat{0.0f, 0.0f});
  for (std::size_t i = 0; i < x.size() && i < c.size(); ++i) c[i].re = x[i];
  return c;
}

// The inverse transform of FFT(a) x FFT(b) (with FFT(a) conjugated when asked: then it is
// the cross-correlation of a and b rather than their convolution), unscaled by 1/size.
std::vector<AVComplexFloat> spectral_product(const std::vector<float>& a, const std::vector<float>& b, int size,
                                             bool conjugate_a) {
  Fft forward(size, false), inverse(size, true);
  std::vector<AVComplexFloat> product = forward(to_complex(a, size));
  const std::vector<AVComplexFloat> other = forward(to_complex(b, size));
  for (std::size_t k = 0; k < product.size(); ++k) {
    std::complex<float> x(product[k].re, product[k].im);
    if (conjugate_a) x = std::conj(x);
    const std::complex<float> p = x * std::complex<float>(other[k].re, other[k].im);
    product[k] = {p.real(), p.imag()};
  }
  return inverse(std::move(product));
}

// The first `length` samples of x convolved with h.
std::vector<float> convolve(const std::vector<float>& x, const std::vector<float>& h, std::size_t length) {
  const int size = fft_size_for(x.size() + h.size());
  const std::vector<AVComplexFloat> y = spectral_product(x, h, size, false);
  std::vector<float> out(length, 0.0f);
  for (std::size_t i = 0; i < length && i < y.size(); ++i) out[i] = y[i].re / static_cast<float>(size);
  return out;
}

double mean_square(const std::vector<float>& x) {
  if (x.empty()) return 0.0;
  double sum = 0.0;
  for (const float v : x) sum += static_cast<double>(v) * v;
  return sum / static_cast<double>(x.size());
}

// The speech level an SNR is measured against; a signal without speech is taken to be at
// the level the features normalize speech to, so noise still arrives at a definite level.
double speech_power(const std::vector<float>& signal) {
  const double power = features::active_speech_power(signal, features::FeatureConfig{});
  return power > 0.0 ? power : features::kTargetRms * features::kTargetRms;
}

// signal + noise scaled to `snr_db` below the signal's speech level.
std::vector<float> mix_at_snr(const std::vector<float>& signal, const std::vector<float>& noise, double snr_db) {
  const double noise_power = mean_square(noise);
  std::vector<float> out = signal;
  if (noise_power <= 0.0) return out;
  const double scale = std::sqrt(speech_power(signal) / (noise_power * std::pow(10.0, snr_db / 10.0)));
  for (std::size_t i = 0; i < out.size(); ++i) out[i] += static_cast<float>(scale * noise[i]);
  return out;
}

std::vector<float> gaussian_noise(std::size_t length, std::mt19937_64& rng) {
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::vector<float> noise(length);
  for (float& v : noise) v = normal(rng);
  return noise;
}

// White noise shaped in the frequency domain to an amplitude falling as f^-exponent
// (0.5: pink, 1: brown), flat below 20 Hz so the lowest bins do not swamp the rest.
std::vector<float> coloured_noise(std::size_t length, double exponent, std::mt19937_64& rng) {
  const int size = fft_size_for(length);
  Fft forward(size, false), inverse(size, true);
  std::vector<AVComplexFloat> spectrum = forward(to_complex(gaussian_noise(static_cast<std::size_t>(size), rng), size));
  constexpr double kLowestHz = 20.0;
  for (int k = 0; k < size; ++k) {
    const double hz = std::min(k, size - k) * static_cast<double>(kRate) / size;
    const auto weight = static_cast<float>(k == 0 ? 0.0 : std::pow(kLowestHz / std::max(hz, kLowestHz), exponent));
    spectrum[static_cast<std::size_t>(k)].re *= weight;
    spectrum[static_cast<std::size_t>(k)].im *= weight;
  }
  const std::vector<AVComplexFloat> shaped = inverse(std::move(spectrum));
  std::vector<float> noise(length);
  for (std::size_t i = 0; i < length; ++i) noise[i] = shaped[i].re;
  return noise;
}

// ---- telephone ----

// A second-order section (RBJ's audio EQ cookbook), run in direct form I.
struct Biquad {
  double b0, b1, b2, a1, a2;
  static Biquad highpass(double hz, double rate) { return make(hz, rate, true); }
  static Biquad lowpass(double hz, double rate) { return make(hz, rate, false); }
  void run(std::vector<float>& x) const {
    double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
    for (float& v : x) {
      const double y = b0 * v + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
      x2 = x1;
      x1 = v;
      y2 = y1;
      y1 = y;
      v = static_cast<float>(y);
    }
  }

private:
  static Biquad make(double hz, double rate, bool high) {
    const double w = 2.0 * kPi * hz / rate, alpha = std::sin(w) / (2.0 * std::sqrt(0.5)), c = std::cos(w);
    const double a0 = 1.0 + alpha;
    const double b1 = high ? -(1.0 + c) : 1.0 - c;
    const double b0 = high ? (1.0 + c) / 2.0 : (1.0 - c) / 2.0;
    return {b0 / a0, b1 / a0, b0 / a0, -2.0 * c / a0, (1.0 - alpha) / a0};
  }
};

// G.711 mu-law: 8 bits a sample, logarithmic, as the telephone network carries speech.
float mu_law_round_trip(float x) {
  constexpr double kMu = 255.0;
  const double v = std::clamp(static_cast<double>(x), -1.0, 1.0);
  const double companded = std::copysign(std::log1p(kMu * std::abs(v)) / std::log1p(kMu), v);
  const double quantized = std::round(companded * 127.0) / 127.0;
  return static_cast<float>(std::copysign((std::pow(1.0 + kMu, std::abs(quantized)) - 1.0) / kMu, quantized));
}

std::vector<float> fit_length(std::vector<float> x, std::size_t length) {
  x.resize(length, 0.0f);
  return x;
}

// ---- codecs ----

std::vector<float> frame_samples(const AVFrame& frame) {
  std::vector<float> out(static_cast<std::size_t>(frame.nb_samples));
  const auto format = static_cast<AVSampleFormat>(frame.format);
  for (int i = 0; i < frame.nb_samples; ++i) {
    switch (format) {
      case AV_SAMPLE_FMT_FLT:
      case AV_SAMPLE_FMT_FLTP: out[static_cast<std::size_t>(i)] = reinterpret_cast<const float*>(frame.data[0])[i]; break;
      case AV_SAMPLE_FMT_S16:
      case AV_SAMPLE_FMT_S16P:
        out[static_cast<std::size_t>(i)] = reinterpret_cast<const std::int16_t*>(frame.data[0])[i] / 32768.0f;
        break;
      case AV_SAMPLE_FMT_S32:
      case AV_SAMPLE_FMT_S32P:
        out[static_cast<std::size_t>(i)] =
            static_cast<float>(reinterpret_cast<const std::int32_t*>(frame.data[0])[i] / 2147483648.0);
        break;
      default: throw std::runtime_error("the decoder gave an unexpected sample format");
    }
  }
  return out;
}

AVSampleFormat pick_sample_format(const AVCodec& encoder) {
  for (const AVSampleFormat wanted : {AV_SAMPLE_FMT_FLTP, AV_SAMPLE_FMT_FLT, AV_SAMPLE_FMT_S16P, AV_SAMPLE_FMT_S16})
    for (const AVSampleFormat* f = encoder.sample_fmts; f && *f != AV_SAMPLE_FMT_NONE; ++f)
      if (*f == wanted) return wanted;
  throw std::runtime_error(std::string(encoder.name) + " takes no float or 16-bit samples");
}

void check(int rc, const std::string& what) {
  if (rc < 0) throw std::runtime_error(what + ": " + libav::error_text(rc));
}

}  // namespace

std::string Condition::name() const {
  const Family& f = family_of(kind);
  return f.has_value() ? std::string(f.name) + ":" + number_text(value) : f.name;
}

Condition parse_condition(const std::string& text) {
  const std::size_t colon = text.find(':');
  const std::string name = text.substr(0, colon);
  for (const Family& f : kFamilies) {
    if (name != f.name) continue;
    Condition condition{f.kind, 0};
    if (!f.has_value()) {
      if (colon != std::string::npos) throw UsageError("degradation '" + text + "': " + f.name + " takes no value");
      return condition;
    }
    const std::string value = colon == std::string::npos ? "" : text.substr(colon + 1);
    std::size_t used = 0;
    try {
      condition.value = std::stod(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (value.empty() || used != value.size() || !std::isfinite(condition.value))
      throw UsageError("degradation '" + text + "': give a number after '" + f.name + ":' (" + f.unit + ")");
    if (condition.value < f.low || condition.value > f.high)
      throw UsageError("degradation '" + text + "': " + number_text(condition.value) + " is outside " +
                       number_text(f.low) + " to " + number_text(f.high) + " " + f.unit);
    return condition;
  }
  throw UsageError("unknown degradation '" + text + "' (known: " + accepted_names() + ")");
}

std::vector<Condition> parse_condition_list(const std::string& text) {
  std::vector<Condition> conditions;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item.empty()) throw UsageError("degradation list '" + text + "' has an empty item");
    const Condition c = parse_condition(item);
    for (const Condition& seen : conditions)
      if (seen.name() == c.name()) throw UsageError("degradation list '" + text + "' names " + c.name() + " twice");
    conditions.push_back(c);
  }
  if (conditions.empty()) throw UsageError("the degradation list is empty");
  return conditions;
}

std::vector<float> add_noise(const std::vector<float>& signal, NoiseColour colour, double snr_db, std::mt19937_64& rng) {
  const std::vector<float> noise = colour == NoiseColour::white  ? gaussian_noise(signal.size(), rng)
                                   : colour == NoiseColour::pink ? coloured_noise(signal.size(), 0.5, rng)
                                                                 : coloured_noise(signal.size(), 1.0, rng);
  return mix_at_snr(signal, noise, snr_db);
}

std::vector<float> add_babble(const std::vector<float>& signal, const Voices& voices, double snr_db,
                              std::mt19937_64& rng) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < voices.size(); ++i)
    if (voices[i] && !voices[i]->empty() && features::active_speech_power(*voices[i], {}) > 0.0) order.push_back(i);
  if (order.empty()) throw UsageError("babble needs recordings of other voices to mix, and none was given");
  std::shuffle(order.begin(), order.end(), rng);
  order.resize(std::min<std::size_t>(order.size(), kBabbleTalkers));

  std::vector<float> babble(signal.size(), 0.0f);
  for (const std::size_t index : order) {
    const std::vector<float>& voice = *voices[index];
    // Each talker at the same speech level, so none dominates the crowd.
    const auto scale = static_cast<float>(1.0 / std::sqrt(features::active_speech_power(voice, {})));
    std::size_t position = std::uniform_int_distribution<std::size_t>(0, voice.size() - 1)(rng);
    for (float& v : babble) {
      v += scale * voice[position];
      if (++position == voice.size()) position = 0;
    }
  }
  return mix_at_snr(signal, babble, snr_db);
}

std::vector<float> reverberate(const std::vector<float>& signal, double rt60_seconds, std::mt19937_64& rng,
                               double direct_to_reverberant_db) {
  const auto length = static_cast<std::size_t>(std::ceil(rt60_seconds * kRate));
  std::vector<float> response = gaussian_noise(std::max<std::size_t>(length, 2), rng);
  // -60 dB of amplitude at RT60: exp(-ln(1000) t / RT60).
  const double decay = std::log(1000.0) / (rt60_seconds * kRate);
  double tail_energy = 0.0;
  for (std::size_t n = 1; n < response.size(); ++n) {
    response[n] *= static_cast<float>(std::exp(-decay * static_cast<double>(n)));
    tail_energy += static_cast<double>(response[n]) * response[n];
  }
  const double tail_scale = std::sqrt(std::pow(10.0, -direct_to_reverberant_db / 10.0) / tail_energy);
  for (std::size_t n = 1; n < response.size(); ++n) response[n] = static_cast<float>(response[n] * tail_scale);
  response[0] = 1.0f;  // the direct sound, undelayed: the labels stay where they were
  return convolve(signal, response, signal.size());
}

std::vector<float> telephone_band(const std::vector<float>& signal) {
  constexpr int kNarrowRate = 8000;
  std::vector<float> narrow = resample_mono(signal, kRate, kNarrowRate);
  // Fourth-order band edges at 300 and 3400 Hz, the telephone channel's (ITU-T G.712).
  for (int i = 0; i < 2; ++i) {
    Biquad::highpass(300.0, kNarrowRate).run(narrow);
    Biquad::lowpass(3400.0, kNarrowRate).run(narrow);
  }
  for (float& v : narrow) v = mu_law_round_trip(v);
  return fit_length(resample_mono(narrow, kNarrowRate, kRate), signal.size());
}

std::vector<float> codec_round_trip(const std::vector<float>& signal, Codec codec, int kbits_per_second) {
  configure_libav();
  const char* encoder_name = codec == Codec::mp3 ? "libmp3lame" : "libopus";
  const char* decoder_name = codec == Codec::mp3 ? "mp3float" : "libopus";
  const AVCodec* encoder = avcodec_find_encoder_by_name(encoder_name);
  const AVCodec* decoder = avcodec_find_decoder_by_name(decoder_name);
  if (!encoder || !decoder)
    throw std::runtime_error(std::string("this libavcodec has no ") + (encoder ? decoder_name : encoder_name));

  libav::CodecPtr encoding(avcodec_alloc_context3(encoder));
  libav::CodecPtr decoding(avcodec_alloc_context3(decoder));
  if (!encoding || !decoding) throw std::bad_alloc();
  for (AVCodecContext* context : {encoding.get(), decoding.get()}) {
    context->sample_rate = kRate;
    av_channel_layout_default(&context->ch_layout, 1);
  }
  encoding->sample_fmt = pick_sample_format(*encoder);
  encoding->bit_rate = static_cast<std::int64_t>(kbits_per_second) * 1000;
  encoding->time_base = {1, kRate};
  check(avcodec_open2(encoding.get(), encoder, nullptr), std::string("cannot open ") + encoder_name);
  if (encoding->extradata_size > 0) {
    decoding->extradata = static_cast<std::uint8_t*>(
        av_mallocz(static_cast<std::size_t>(encoding->extradata_size) + AV_INPUT_BUFFER_PADDING_SIZE));
    if (!decoding->extradata) throw std::bad_alloc();
    std::memcpy(decoding->extradata, encoding->extradata, static_cast<std::size_t>(encoding->extradata_size));
    decoding->extradata_size = encoding->extradata_size;
  }
  check(avcodec_open2(decoding.get(), decoder, nullptr), std::string("cannot open ") + decoder_name);

  const int frame_size = encoding->frame_size > 0 ? encoding->frame_size : 1024;
  libav::FramePtr frame(av_frame_alloc());
  libav::FramePtr decoded(av_frame_alloc());
  libav::PacketPtr packet(av_packet_alloc());
  if (!frame || !decoded || !packet) throw std::bad_alloc();
  std::vector<float> output;
  int output_rate = kRate;

  const auto drain_decoder = [&] {
    for (;;) {
      const int rc = avcodec_receive_frame(decoding.get(), decoded.get());
      if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return;
      check(rc, std::string(decoder_name) + " cannot decode");
      output_rate = decoded->sample_rate;
      const std::vector<float> samples = frame_samples(*decoded);
      output.insert(output.end(), samples.begin(), samples.end());
    }
  };
  const auto drain_encoder = [&] {
    for (;;) {
      const int rc = avcodec_receive_packet(encoding.get(), packet.get());
      if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return;
      check(rc, std::string(encoder_name) + " cannot encode");
      check(avcodec_send_packet(decoding.get(), packet.get()), std::string(decoder_name) + " refuses a packet");
      av_packet_unref(packet.get());
      drain_decoder();
    }
  };

  // Whole frames, and silence after the signal so the codec's delay cannot cut its end.
  const std::size_t padded = (signal.size() / static_cast<std::size_t>(frame_size) + 4) * static_cast<std::size_t>(frame_size);
  for (std::size_t start = 0; start < padded; start += static_cast<std::size_t>(frame_size)) {
    frame->nb_samples = frame_size;
    frame->format = encoding->sample_fmt;
    frame->sample_rate = kRate;
    check(av_channel_layout_copy(&frame->ch_layout, &encoding->ch_layout), "cannot set a channel layout");
    check(av_frame_get_buffer(frame.get(), 0), "cannot allocate an audio frame");
    for (int i = 0; i < frame_size; ++i) {
      const std::size_t at = start + static_cast<std::size_t>(i);
      const float v = at < signal.size() ? std::clamp(signal[at], -1.0f, 1.0f) : 0.0f;
      if (encoding->sample_fmt == AV_SAMPLE_FMT_FLTP || encoding->sample_fmt == AV_SAMPLE_FMT_FLT)
        reinterpret_cast<float*>(frame->data[0])[i] = v;
      else
        reinterpret_cast<std::int16_t*>(frame->data[0])[i] = static_cast<std::int16_t>(std::lround(v * 32767.0f));
    }
    frame->pts = static_cast<std::int64_t>(start);
    check(avcodec_send_frame(encoding.get(), frame.get()), std::string(encoder_name) + " refuses a frame");
    av_frame_unref(frame.get());
    drain_encoder();
  }
  check(avcodec_send_frame(encoding.get(), nullptr), std::string(encoder_name) + " cannot flush");
  drain_encoder();
  check(avcodec_send_packet(decoding.get(), nullptr), std::string(decoder_name) + " cannot flush");
  drain_decoder();

  if (output_rate != kRate) output = resample_mono(output, output_rate, kRate);
  // The encoder's priming and the decoder's own delay: measured, not trusted from a field
  // (raw packets carry no edit list, and libmp3lame's and libopus's conventions differ).
  const int delay = measure_delay(signal, output, 4 * frame_size + 2048);
  output.erase(output.begin(), output.begin() + std::min<std::ptrdiff_t>(delay, static_cast<std::ptrdiff_t>(output.size())));
  return fit_length(std::move(output), signal.size());
}

std::vector<float> change_level(const std::vector<float>& signal, double gain_db) {
  const auto gain = static_cast<float>(std::pow(10.0, gain_db / 20.0));
  std::vector<float> out(signal.size());
  for (std::size_t i = 0; i < signal.size(); ++i) out[i] = std::clamp(signal[i] * gain, -1.0f, 1.0f);
  return out;
}

SpeedChange change_speed(const std::vector<float>& signal, double factor) {
  if (!(factor >= 0.5 && factor <= 2.0)) throw UsageError("a speed factor must be within 0.5 to 2");
  SpeedChange change;
  change.source_rate = static_cast<int>(std::lround(kRate * factor));
  change.signal = resample_mono(signal, change.source_rate, kRate);
  return change;
}

int measure_delay(const std::vector<float>& reference, const std::vector<float>& delayed, int max_delay) {
  if (mean_square(reference) <= 0.0 || mean_square(delayed) <= 0.0 || max_delay <= 0) return 0;
  // c[d] = sum_n reference[n] delayed[n + d] for d = 0..max_delay, by one FFT product.
  const int size = fft_size_for(std::max(reference.size(), delayed.size()) + static_cast<std::size_t>(max_delay) + 1);
  const std::vector<AVComplexFloat> c = spectral_product(reference, delayed, size, true);
  int best = 0;
  for (int d = 1; d <= max_delay && d < size; ++d)
    if (c[static_cast<std::size_t>(d)].re > c[static_cast<std::size_t>(best)].re) best = d;
  return best;
}

std::vector<float> apply(const Condition& condition, const std::vector<float>& signal, std::mt19937_64& rng,
                         const Voices& voices) {
  switch (condition.kind) {
    case Kind::clean: return signal;
    case Kind::white_noise: return add_noise(signal, NoiseColour::white, condition.value, rng);
    case Kind::pink_noise: return add_noise(signal, NoiseColour::pink, condition.value, rng);
    case Kind::brown_noise: return add_noise(signal, NoiseColour::brown, condition.value, rng);
    case Kind::babble: return add_babble(signal, voices, condition.value, rng);
    case Kind::reverb: return reverberate(signal, condition.value, rng);
    case Kind::telephone: return telephone_band(signal);
    case Kind::mp3: return codec_round_trip(signal, Codec::mp3, static_cast<int>(std::lround(condition.value)));
    case Kind::opus: return codec_round_trip(signal, Codec::opus, static_cast<int>(std::lround(condition.value)));
    case Kind::gain: return change_level(signal, condition.value);
    case Kind::speed: return change_speed(signal, condition.value).signal;
  }
  throw std::logic_error("degrade: unknown condition kind");
}

}  // namespace voiceface::degrade
