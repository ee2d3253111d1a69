#pragma once
// VideoWriter: rendered frames + the original audio -> one video file, in one of three
// containers:
//   mp4   H.264 (libx264, yuv420p) + AAC (FFmpeg's native encoder), index at the front;
//   mov   ProRes 4444 (prores_ks; yuva444p10le with alpha) + 16-bit PCM, index at the front;
//   webm  VP9 (libvpx-vp9; yuva420p with alpha) + Opus (libopus, 48 kHz).
// Frames are BGR, or BGRA with straight alpha for mov and webm. They are encoded as they
// arrive and the audio is encoded alongside them, so memory stays flat however long the
// clip is. (Mp4Writer is its older name.)
//
// Timing is exact by construction: frame n has pts n in time base 1/fps, audio pts count
// samples, both streams start at 0 and the video covers the whole audio
// (FrameRate::frames_covering(audio duration) frames). WebM stores times in milliseconds,
// so there frame n is at n/fps rounded to the millisecond.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "audio/audio_clip.h"
#include "audio/audio_source.h"
#include "common/frame_rate.h"
#include "common/video_format.h"

namespace voiceface::mux {

// The containers and their names (to_string, parse_video_format, extension_of,
// supports_alpha) are common/video_format.h's.
using Container = VideoFormat;

struct VideoSettings {
  int width = 512;   // even, > 0 (4:2:0 halves the chroma planes)
  int height = 512;  // even, > 0
  FrameRate fps{30, 1};
  int crf = 20;                      // mp4: x264's CRF 0..51; webm: VP9's CRF 0..63 (lower is better); mov: unused
  std::string preset = "veryfast";   // x264 preset name; webm maps it onto VP9's cpu-used; mov: unused
  int threads = 0;                   // encoder threads; 0 = let the encoder pick for this CPU
  Container container = Container::mp4;
  bool alpha = false;                // frames are BGRA with straight alpha (mov and webm only)
};

class VideoWriter {
public:
  // Opens `path` (exactly that path: the caller handles temp-file + rename) for
  // `video.container`. Throws UsageError for odd/zero sizes and unusable settings (alpha
  // in an MP4 among them), OutputError (naming the path) when it cannot write, InputError
  // (naming audio.source) for audio the container's codec refuses. A clip with a channel
  // count AAC has no layout for (aac_channels_for) is encoded in an MP4 as mono, the mean
  // of its channels, the signal the model hears; so is one with more than Opus's 8 in a
  // WebM. `audio` is read as the frames go by, not copied: it must outlive the writer.
  VideoWriter(const std::filesystem::path& path, const VideoSettings& video, const AudioClip& audio);
  // The same from any source (audio/audio_source.h): the writer opens one stream of it
  // and reads it block by block as the frames go by, so an AudioFile is never held whole.
  // The source must outlive the writer; a stream that ends before the frames its source
  // announced is an InputError naming the source.
  VideoWriter(const std::filesystem::path& path, const VideoSettings& video, const AudioSource& audio);
  // Frees everything. Without finish() the file is incomplete (no index): the caller's
  // AtomicOutput removes it.
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // Frame n (n = number of frames written so far) shown at pts n in time base 1/fps.
  // `pixels` is BGR24 (or BGRA when the settings say alpha), width x height, rows
  // `stride_bytes` apart (OpenCV's CV_8UC3 / CV_8UC4 layout: pass mat.data and mat.step).
  // Audio up to the end of this frame is encoded too.
  void write_frame(const std::uint8_t* pixels, std::size_t stride_bytes);

  // Encodes the remaining audio, drains both encoders and writes the trailer (which
  // moves the index to the front). Throws std::logic_error if fewer than frames_needed()
  // frames were written, OutputError when the file cannot be completed.
  void finish();

  std::int64_t frames_written() const;
  // frames_covering(audio duration): the least number of frames that covers the audio.
  std::int64_t frames_needed() const;
  // The audio stream's sample rate. AAC: the clip's own when AAC supports it, otherwise
  // the nearest supported rate the clip is resampled to (aac_rate_for); PCM: the clip's;
  // Opus: 48000.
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
  // `source`, or `clip` when it is null (the writer then owns the clip's source).
  VideoWriter(const std::filesystem::path& path, const VideoSettings& video, const AudioSource* source,
              std::unique_ptr<ClipSource> clip);
  struct State;
  std::unique_ptr<State> state_;
};

using Mp4Writer = VideoWriter;

}  // namespace voiceface::mux
