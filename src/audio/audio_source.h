#pragma once
// AudioSource: the sound of an input as the stages read it, without holding it whole: its
// format and length are known up front, and each stage that needs the samples (the
// loudness measure, the features, the muxer) opens a stream of its own and reads it from
// the first frame to the last, in blocks as large as it likes. Memory is then one block
// per reader, whatever the length of the file.
//
// Two sources: ClipSource over an AudioClip already in memory (tests, and commands that
// need the whole clip anyway), and AudioFile (audio/decode.h), which decodes the file
// again for every stream.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>

#include "audio/audio_clip.h"

namespace voiceface {

// What a source holds: the same figures an AudioClip gives.
struct AudioInfo : AudioFormat {
  std::int64_t frames = 0;

  double duration_seconds() const { return seconds(frames); }
};

// One pass over a source's frames, in order.
class AudioStream {
public:
  virtual ~AudioStream() = default;
  // Copies the next min(count, frames left) frames, interleaved float, into `dst` (room for
  // count x channels values) and returns how many: fewer than `count` only at the end.
  virtual std::int64_t read(float* dst, std::int64_t count) = 0;
};

class AudioSource {
public:
  virtual ~AudioSource() = default;
  virtual const AudioInfo& info() const = 0;
  // A new stream from the first frame; streams are independent of each other. Every
  // stream gives exactly info().frames frames (an AudioFile whose file changed in between
  // throws InputError instead).
  virtual std::unique_ptr<AudioStream> open() const = 0;
};

// The frames of a clip in memory. The clip must outlive the source and its streams.
class ClipSource final : public AudioSource {
public:
  explicit ClipSource(const AudioClip& clip)
      : clip_(clip), info_{{clip}, clip.frames()} {}
  const AudioInfo& info() const override { return info_; }
  std::unique_ptr<AudioStream> open() const override { return std::make_unique<Stream>(clip_); }

private:
  class Stream final : public AudioStream {
  public:
    explicit Stream(const AudioClip& clip) : clip_(clip) {}
    std::int64_t read(float* dst, std::int64_t count) override {
      const std::int64_t got = std::clamp<std::int64_t>(clip_.frames() - next_, 0, count);
      const auto channels = static_cast<std::size_t>(clip_.channels);
      if (got > 0)
        std::memcpy(dst, clip_.samples.data() + static_cast<std::size_t>(next_) * channels,
                    static_cast<std::size_t>(got) * channels * sizeof(float));
      next_ += got;
      return got;
    }

  private:
    const AudioClip& clip_;
    std::int64_t next_ = 0;
  };

  const AudioClip& clip_;
  AudioInfo info_;
};

}  // namespace voiceface
