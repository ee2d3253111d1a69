#pragma once
// Degraded copies of speech: the conditions a recording meets outside the studio, made
// from clean audio so that a model can be trained on them (train --augment) and measured
// on them (evaluate --degrade).
//
// Everything works on the 16 kHz mono analysis signal (audio/audio_clip.h), the only
// thing the model hears, and keeps it time-aligned: sample k of the output belongs to
// the same instant as sample k of the input, so the AU labels stay where they were. Every
// condition but `speed` keeps the length; `speed` plays the signal faster or slower (the
// caller retimes the labels: change_speed says how).
//
// The conditions, as `voiceface evaluate --degrade` names them:
//   clean               the signal as it is
//   noise-white:SNR     Gaussian white noise
//   noise-pink:SNR      pink noise (power falling 3 dB an octave, as most room noise)
//   noise-brown:SNR     brown noise (6 dB an octave: rumble, traffic, air conditioning)
//   noise-babble:SNR    other people talking: several other voices summed (the caller
//                       supplies their recordings)
//   reverb:RT60         a room: a synthetic impulse response of exponentially decaying
//                       noise reaching -60 dB after RT60 seconds, the direct sound and
//                       the reverberant tail equally loud (a talker a few metres away)
//   telephone           the narrowband telephone channel: 8 kHz, 300-3400 Hz, G.711 mu-law
//   mp3:KBITS           an MP3 round trip through libavcodec (libmp3lame) at KBITS kbit/s
//   opus:KBITS          an Opus round trip (libopus) at KBITS kbit/s
//   gain:DB             a level change; samples beyond full scale are clipped, as a
//                       recorder clips them
//   speed:FACTOR        faster (> 1) or slower (< 1) playback, the pitch moving with it
// SNR is in dB against the speech's active level (features::active_speech_power: the
// frames that carry speech, not the pauses), so "noise at 10 dB" means the same for a
// take with long pauses and one without.
//
// Random conditions (noise, babble, reverb) draw from the generator passed in: the same
// seed gives the same samples.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace voiceface::degrade {

enum class Kind { clean, white_noise, pink_noise, brown_noise, babble, reverb, telephone, mp3, opus, gain, speed };

struct Condition {
  Kind kind = Kind::clean;
  // SNR in dB (the noises, babble), RT60 in seconds (reverb), kbit/s (mp3, opus), dB
  // (gain), the playback rate (speed); unused for clean and telephone.
  double value = 0;

  // The name parse_condition reads back: "noise-white:20", "reverb:0.5", "telephone".
  std::string name() const;
  bool keeps_length() const { return kind != Kind::speed; }
};

// Parses one condition ("noise-babble:10"). Throws UsageError saying what is accepted
// for an unknown name or a value out of its range.
Condition parse_condition(const std::string& text);
// A comma-separated list ("clean,noise-white:20,reverb:0.5"); no duplicates.
std::vector<Condition> parse_condition_list(const std::string& text);

// Other speakers' 16 kHz recordings, for babble.
using Voices = std::vector<const std::vector<float>*>;

// The degraded copy of a 16 kHz mono signal. `voices` is needed for babble only (a
// UsageError without any). Speed changes the length (change_speed); everything else keeps it.
std::vector<float> apply(const Condition& condition, const std::vector<float>& signal, std::mt19937_64& rng,
                         const Voices& voices = {});

// ---- the conditions one by one (apply calls these) ----

enum class NoiseColour { white, pink, brown };
std::vector<float> add_noise(const std::vector<float>& signal, NoiseColour colour, double snr_db, std::mt19937_64& rng);
// Sums kBabbleTalkers voices (fewer when fewer are given), each from a random point,
// looped to the signal's length and brought to the same active level, then adds the sum
// at `snr_db`.
inline constexpr int kBabbleTalkers = 4;
std::vector<float> add_babble(const std::vector<float>& signal, const Voices& voices, double snr_db,
                              std::mt19937_64& rng);
// Convolution with a synthetic room response (see above); the tail's energy is
// `direct_to_reverberant_db` below the direct sound's (0 dB by default). The output keeps
// the input's length: the reverberation past the end is cut, as a recording stops.
std::vector<float> reverberate(const std::vector<float>& signal, double rt60_seconds, std::mt19937_64& rng,
                               double direct_to_reverberant_db = 0.0);
std::vector<float> telephone_band(const std::vector<float>& signal);
enum class Codec { mp3, opus };
// Encodes and decodes with libavcodec; the codec's delay is measured and removed so the
// output is aligned with the input to the sample. Throws std::runtime_error when the
// codec is not available in this libavcodec.
std::vector<float> codec_round_trip(const std::vector<float>& signal, Codec codec, int kbits_per_second);
std::vector<float> change_level(const std::vector<float>& signal, double gain_db);

// Speed: the signal read as if it had been sampled at round(16000 x factor) Hz and
// resampled to 16 kHz, so it lasts 1 / factor as long. `source_rate` is that rate: a
// label frame rate r becomes r x source_rate / 16000 (labels keep their values, their
// times shrink by the same factor).
struct SpeedChange {
  std::vector<float> signal;
  int source_rate = 16000;
};
SpeedChange change_speed(const std::vector<float>& signal, double factor);

// The delay d (samples, 0..max_delay) at which `delayed` best matches `reference`
// (delayed[n + d] ~ reference[n]), by cross-correlation; 0 when either is silent.
// codec_round_trip uses it; exposed for tests.
int measure_delay(const std::vector<float>& reference, const std::vector<float>& delayed, int max_delay);

}  // namespace voiceface::degrade
