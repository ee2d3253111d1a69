#pragma once
// The analysis signal: every clip, whatever its rate and channels, becomes 16 kHz mono for
// the feature extractor and the model. The original clip is left untouched for muxing.
#include <cstdint>
#include <memory>
#include <vector>

#include "audio/audio_clip.h"
#include "audio/audio_source.h"

namespace voiceface {

// Mono downmix (the mean of the channels, so a mono file played on both sides of a stereo
// file comes out unchanged) followed by resample_mono(..., 16000). The result has
// round(frames * 16000 / sample_rate) samples, time-aligned with the clip: sample k is the
// signal at time k / 16000 s. Throws std::invalid_argument for a clip without a positive
// rate and channel count.
AnalysisSignal to_analysis(const AudioClip& clip);

// Band-limited resampling of a mono signal with libswresample: a 64-tap windowed-sinc
// filter (Kaiser, exact rational phases), cut off a little below the lower Nyquist
// frequency so that nothing above it folds back. Output length is
// round(size * to_rate / from_rate); output sample k sits at time k / to_rate, the same
// origin as the input (the filter's delay is compensated). A same-rate call copies.
// Throws std::invalid_argument for non-positive rates.
std::vector<float> resample_mono(const std::vector<float>& mono, int from_rate, int to_rate);

// The mean of the channels, one value per frame.
std::vector<float> downmix_to_mono(const AudioClip& clip);

// to_analysis for a source too long to hold (audio/audio_source.h): the same samples, bit
// for bit, given a block at a time as the source's stream is read. Memory is a few blocks
// (the resampler reads its input in the 64 Ki-sample pieces resample_mono uses, which is
// what keeps the result identical), however long the source.
class AnalysisStream {
public:
  // Frames read from the source at a time, unless told otherwise (tests place block
  // boundaries at awkward points with a few frames).
  static constexpr std::int64_t kBlockFrames = 16384;
  // Opens a stream of `audio`. std::invalid_argument without a positive rate and channel
  // count, or a block_frames below 1.
  explicit AnalysisStream(const AudioSource& audio, std::int64_t block_frames = kBlockFrames);
  ~AnalysisStream();
  AnalysisStream(const AnalysisStream&) = delete;
  AnalysisStream& operator=(const AnalysisStream&) = delete;

  // The samples next() gives in all: round(frames * 16000 / sample_rate), as to_analysis.
  std::int64_t size() const;
  // Appends the next samples to `out` (possibly none, while the resampler fills up);
  // false once all size() samples have been given.
  bool next(std::vector<float>& out);

private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace voiceface
