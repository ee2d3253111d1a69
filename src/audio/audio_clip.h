#pragma once
// AudioClip: a whole decoded audio file, kept at its own sample rate and channel count so
// that the muxer can encode the original sound, untouched but for the float conversion.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace voiceface {

// What audio is besides its samples: where it came from and its format. An AudioClip
// holds its samples too; an AudioInfo (audio/audio_source.h) only counts them.
struct AudioFormat {
  std::string source;    // the file it came from, for messages
  int sample_rate = 0;   // Hz, as in the file
  int channels = 0;      // as in the file

  // How long `frames` frames last at this rate.
  double seconds(std::int64_t frames) const { return sample_rate > 0 ? static_cast<double>(frames) / sample_rate : 0.0; }
};

struct AudioClip : AudioFormat {
  std::vector<float> samples;  // interleaved, frames * channels, nominally in [-1, 1]

  std::int64_t frames() const { return channels > 0 ? static_cast<std::int64_t>(samples.size()) / channels : 0; }
  double duration_seconds() const { return seconds(frames()); }
};

// The mean of the channels of `count` interleaved frames, into `mono` (count values): the
// mono signal the analysis hears, and what the muxer encodes when a codec cannot carry
// the channels.
inline void downmix(const float* frames, std::size_t count, std::size_t channels, float* mono) {
  if (channels == 1) {
    std::copy(frames, frames + count, mono);
    return;
  }
  const float scale = 1.0f / static_cast<float>(channels);
  for (std::size_t f = 0; f < count; ++f) {
    const float* frame = frames + f * channels;
    float sum = 0.0f;
    for (std::size_t c = 0; c < channels; ++c) sum += frame[c];
    mono[f] = sum * scale;
  }
}

// The signal the model listens to: mono, 16 kHz, float.
struct AnalysisSignal {
  static constexpr int kSampleRate = 16000;
  std::vector<float> samples;
  double duration_seconds() const { return static_cast<double>(samples.size()) / kSampleRate; }
};

}  // namespace voiceface
