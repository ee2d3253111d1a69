#pragma once
// Karras et al. 2017 autocorrelation features: the input every voiceface network sees.
//
// The 16 kHz analysis signal is cut into 16 ms frames (256 samples) every 8 ms (128
// samples). Each frame has its mean removed (DC), is multiplied by a Hann window, and gives
// K = 32 autocorrelation coefficients r[0..31]. These are computed ONCE per file; a
// network input window is then a copy of T consecutive rows (T = 64 for 520 ms, 128 for
// 1040 ms), so the per-frame work is never repeated for overlapping windows.
//
// Normalization (our choice; the paper only says "volume normalized per utterance"):
// - Volume: the whole utterance is scaled so that its active-speech RMS is kTargetRms.
//   Active speech = analysis frames whose energy is at least 1/10^4 (-40 dB) of the
//   95th-percentile frame energy; a percentile rather than the maximum so one click does
//   not decide the level. The gain depends only on the signal's shape, so a quiet and a
//   loud copy of the same recording give the same features. Digital silence (no energy
//   anywhere) is left as it is.
// - Lag 0 (frame energy) becomes a bounded log energy:
//       c[0] = max(0, 1 + log10(r0 / E_ref + 1e-5) / 5)
//   where E_ref is r0 of a frame at exactly kTargetRms. A frame at the utterance's speech
//   level gives about 1, one 50 dB quieter or digital silence gives 0.
// - Lags 1..K-1 are divided by the frame energy: c[k] = r[k] / (r0 + 1e-5 E_ref), in
//   [-1, 1]; the small floor keeps silent frames at 0 instead of 0/0.
// So an all-zero feature row is exactly what silence gives, and zero-padding a window
// past the file's ends (copy_window) is the same as padding the audio with silence.
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include "audio/audio_clip.h"

namespace voiceface::features {

// Active-speech RMS the utterance is scaled to (-20 dBFS).
constexpr double kTargetRms = 0.1;

struct FeatureConfig {
  int frame_samples = 256;  // 16 ms at 16 kHz
  int hop_samples = 128;    // 8 ms
  int coefficients = 32;    // K
  int window_ms = 520;      // 520 or 1040
  // 64 for 520 ms (Karras: 64 frames of 16 ms at 2x overlap span 520 ms), 128 for
  // 1040 ms (twice as many frames; they span 1032 ms). Throws UsageError otherwise.
  int window_frames() const;
  // Throws UsageError unless the configuration is one the features support (positive
  // sizes, coefficients <= frame_samples, window 520 or 1040 ms).
  void validate() const;

  friend bool operator==(const FeatureConfig& a, const FeatureConfig& b) {
    return a.frame_samples == b.frame_samples && a.hop_samples == b.hop_samples &&
           a.coefficients == b.coefficients && a.window_ms == b.window_ms;
  }
  friend bool operator!=(const FeatureConfig& a, const FeatureConfig& b) { return !(a == b); }
};

// Per audio frame (every 8 ms) autocorrelation coefficients, computed once per file,
// after per-utterance volume normalization. Frame i covers samples [i*hop, i*hop+frame);
// only whole frames are made, so a signal shorter than one frame has count 0 (its
// windows are all padding).
struct AutocorrelationFrames {
  FeatureConfig config;
  std::int64_t count = 0;
  std::vector<float> values;  // count x K, row-major
  // Per frame: 1 when it is active speech by the volume measurement's rule (energy within
  // 40 dB of the 95th-percentile frame), 0 in the pauses. Empty when unknown (features
  // made by hand): then no frame counts as a pause.
  std::vector<std::uint8_t> active;

  const float* row(std::int64_t i) const { return values.data() + i * config.coefficients; }
};

AutocorrelationFrames autocorrelation_frames(const AnalysisSignal& signal, const FeatureConfig& config);

// The periodic Hann window w[n] = 0.5 - 0.5 cos(2 pi n / length) applied to every frame.
std::vector<double> hann_window(int length);

// The gain autocorrelation_frames applies to the signal (see "Volume" above); exposed for
// tests and for tools that want to show it.
double volume_normalization_gain(const std::vector<float>& samples, const FeatureConfig& config);
// The mean square of the active-speech frames (see "Volume" above), the level that gain
// brings to kTargetRms squared; 0 for digital silence or a signal shorter than one frame.
// Also the speech level an SNR is measured against (degrade/degrade.h).
double active_speech_power(const std::vector<float>& samples, const FeatureConfig& config);
// Both at once: the power above and which frames are active speech (all 0 for digital
// silence).
struct ActiveSpeech {
  double power = 0.0;
  std::vector<std::uint8_t> active;  // per frame
};
ActiveSpeech measure_active_speech(const std::vector<float>& samples, const FeatureConfig& config);

// First audio frame of the window centred on time t (may be negative or past the end:
// copy_window zero-pads). The window's span, from its first frame's first sample to its
// last frame's last sample, is centred on t to within half a hop (4 ms).
std::int64_t window_start(double t_seconds, const FeatureConfig& config);

// Copies window_frames() rows starting at frame `start` into dst (window_frames x K,
// row-major); rows before frame 0 or at/after frames.count are zeros (silence).
void copy_window(const AutocorrelationFrames& frames, std::int64_t start, float* dst);

// ---- the same features for a signal too long to hold ----
// An hour of audio is 450,000 feature rows (55 MB) and 58 million analysis samples
// (230 MB). The predictor needs neither whole: it reads rows in increasing order, a chunk
// at a time. So the loudness measure runs over the signal as it streams past
// (ActiveSpeechMeter), and a second pass computes the rows as they are asked for
// (FeatureStream), from a few blocks of samples. Both give exactly what
// measure_active_speech and autocorrelation_frames give for the signal held whole.

// Where the predictor reads feature rows from: a table computed once
// (AutocorrelationFrames, through StoredRows), or rows computed on demand (FeatureStream).
class FeatureRows {
public:
  virtual ~FeatureRows() = default;
  virtual const FeatureConfig& config() const = 0;
  // The rows there are: whole frames of the signal.
  virtual std::int64_t count() const = 0;
  // Copies rows [first, first + n) into dst (n x K, row-major); rows before 0 or at/after
  // count() are zeros (silence). A FeatureStream forgets the rows before each call's
  // `first`: asking for an earlier one afterwards is a std::logic_error.
  virtual void copy_rows(std::int64_t first, std::int64_t n, float* dst) = 0;
};

// The rows of a table in memory, which must outlive this; in any order.
class StoredRows final : public FeatureRows {
public:
  explicit StoredRows(const AutocorrelationFrames& frames) : frames_(frames) {}
  const FeatureConfig& config() const override { return frames_.config; }
  std::int64_t count() const override { return frames_.count; }
  void copy_rows(std::int64_t first, std::int64_t n, float* dst) override;

private:
  const AutocorrelationFrames& frames_;
};

// measure_active_speech over a signal given in consecutive pieces (any sizes).
class ActiveSpeechMeter {
public:
  explicit ActiveSpeechMeter(const FeatureConfig& config);
  void push(const float* samples, std::size_t count);
  // After the last piece: what measure_active_speech gives for the whole signal.
  ActiveSpeech finish();

private:
  FeatureConfig config_;
  std::vector<float> pending_;  // samples from the start of the next frame on
  std::size_t skip_ = 0;        // samples still to drop before the next frame (hop > frame)
  std::vector<double> energy_;  // per frame so far (8 bytes per 8 ms: 3.6 MB an hour)
};

// autocorrelation_frames' rows of a signal of `samples` samples, computed when asked for.
// `more` appends the signal's next samples (any number, possibly none) to its argument
// and returns false once it has given them all; `active_speech_power` is the signal's
// (ActiveSpeechMeter over a first pass), which sets the volume gain. It keeps only the
// samples and the rows made from the last request's first row on.
class FeatureStream final : public FeatureRows {
public:
  using MoreSamples = std::function<bool(std::vector<float>&)>;
  FeatureStream(const FeatureConfig& config, std::int64_t samples, double active_speech_power, MoreSamples more);
  ~FeatureStream() override;
  FeatureStream(const FeatureStream&) = delete;
  FeatureStream& operator=(const FeatureStream&) = delete;

  const FeatureConfig& config() const override { return config_; }
  std::int64_t count() const override { return count_; }
  void copy_rows(std::int64_t first, std::int64_t n, float* dst) override;

  // The per-frame work, shared with autocorrelation_frames (autocorrelation.cpp).
  class RowMaker;

private:
  // Forgets the samples before `sample`.
  void forget_before(std::int64_t sample);
  // Reads until the samples before `end` are held.
  void load_until(std::int64_t end);

  FeatureConfig config_;
  std::int64_t count_ = 0;
  MoreSamples more_;
  std::unique_ptr<RowMaker> rows_;
  std::vector<float> samples_;  // the signal from sample base_ on
  std::int64_t base_ = 0;
  std::int64_t keep_from_ = 0;  // samples before this are not needed again
  std::vector<float> made_;      // rows made_first_ on, as made for the last request
  std::int64_t made_first_ = 0;
  std::int64_t last_first_ = 0;
  bool asked_ = false;
};

}  // namespace voiceface::features
