#pragma once
// Mp4Writer: rendered frames + the original audio -> one MP4 file (H.264 by libx264 in
// yuv420p, AAC by FFmpeg's native encoder, index at the front). Frames are encoded as
// they arrive and the audio is encoded alongside them, so memory stays flat however long
// the clip is.
//
// Timing is exact by construction: frame n has pts n in time base 1/fps, audio pts count
// samples, both streams start at 0 and the video covers the whole audio
// (FrameRate::frames_covering(audio duration) frames).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "audio/audio_clip.h"
#include "common/frame_rate.h"

namespace voiceface::mux {

struct VideoSettings {
  int width = 512;   // even, > 0 (yuv420p halves the chroma planes)
  int height = 512;  // even, > 0
  FrameRate fps{30, 1};
  int crf = 20;                      // x264 constant rate factor, 0..51 (lower is better)
  std::string preset = "veryfast";   // x264 preset name
  int threads = 0;                   // x264 threads; 0 = let x264 pick for this CPU
};

class Mp4Writer {
public:
  // Opens `path` (exactly that path: the caller handles temp-file + rename) for H.264
  // (libx264, yuv420p) + AAC with faststart. Throws UsageError for odd/zero sizes and
  // unusable settings, OutputError (naming the path) when it cannot write, InputError
  // (naming audio.source) for audio the AAC encoder refuses. A clip with a channel count
  // AAC has no layout for (aac_channels_for) is encoded as mono, the mean of its channels,
  // the signal the model hears. `audio` is read as the frames go by, not copied: it must
  // outlive the writer.
  Mp4Writer(const std::filesystem::path& path, const VideoSettings& video, const AudioClip& audio);
  // Frees everything. Without finish() the file is incomplete (no index): the caller's
  // AtomicOutput removes it.
  ~Mp4Writer();
  Mp4Writer(const Mp4Writer&) = delete;
  Mp4Writer& operator=(const Mp4Writer&) = delete;

  // Frame n (n = number of frames written so far) shown at pts n in time base 1/fps.
  // `bgr` is BGR24, width x height, rows `stride_bytes` apart (OpenCV CV_8UC3 layout:
  // pass mat.data and mat.step). Audio up to the end of this frame is encoded too.
  void write_frame(const std::uint8_t* bgr, std::size_t stride_bytes);

  // Encodes the remaining audio, drains both encoders and writes the trailer (which
  // moves the index to the front). Throws std::logic_error if fewer than frames_needed()
  // frames were written, OutputError when the file cannot be completed.
  void finish();

  std::int64_t frames_written() const;
  // frames_covering(audio duration): the least number of frames that covers the audio.
  std::int64_t frames_needed() const;
  // The AAC stream's sample rate: the clip's own when AAC supports it, otherwise the
  // nearest supported rate the clip is resampled to.
  int audio_sample_rate() const;

  // The rate AAC is encoded at for a clip at `source_rate`: itself when the encoder
  // supports it; otherwise the smallest supported rate above it (no bandwidth is lost),
  // and 48000 or 44100 (whichever divides it) for rates above 48000.
  static int aac_rate_for(int source_rate);
  // The AAC stream's channel count for a clip of `source_channels`: itself when the
  // encoder has a layout of that many channels (1 to 8 with FFmpeg's native encoder),
  // otherwise 1 (the clip mixed down to mono).
  static int aac_channels_for(int source_channels);

private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace voiceface::mux
