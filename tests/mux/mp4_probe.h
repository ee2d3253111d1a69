#pragma once
// Reading back a video (MP4, MOV, WebM) the way a player would (libavformat demux +
// libavcodec decode; libvpx for VP9 with alpha, as FFmpeg's own VP9 decoder drops it), for
// tests that check what voiceface wrote: streams, codecs, sizes, rates, start times,
// durations, frame counts, the atom order (faststart) and the decoded sound.
//
// Link the static library voiceface_mp4_probe and include "mux/mp4_probe.h".
// Every function throws voiceface::InputError("<path>: <problem>") on a file it cannot read.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "common/frame_rate.h"

namespace voiceface::testing {

struct Mp4StreamInfo {
  int index = -1;
  std::string type;         // "video", "audio", ...
  std::string codec_name;   // "h264", "aac" (avcodec_get_name)
  double start_time = 0;    // seconds, AVStream::start_time after the edit list; NaN if unknown
  double duration = 0;      // seconds, AVStream::duration; NaN if unknown
  std::int64_t packets = 0; // demuxed packets
  // The first decoded frame's timestamp (best effort), seconds: what a player shows at
  // first. NaN when nothing decoded.
  double first_frame_time = 0;

  // Video.
  std::string pix_fmt;      // "yuv420p" (the stream's)
  std::string decoded_pix_fmt;  // what the decoder gave: "yuva420p" for VP9 with alpha
  bool alpha = false;           // the decoded pictures have an alpha plane
  std::string color_space;  // "bt709", "unknown", ...
  std::string profile;      // "High", ...
  int width = 0;
  int height = 0;
  FrameRate frame_rate{0, 1};    // avg_frame_rate (frames / duration)
  FrameRate r_frame_rate{0, 1};  // the base rate libavformat guesses from timestamps
  std::int64_t decoded_frames = 0;

  // Audio.
  int sample_rate = 0;
  int channels = 0;
  std::int64_t decoded_samples = 0;  // per channel, after the decoder dropped the priming
};

struct Mp4Info {
  std::string format_name;                   // "mov,mp4,m4a,3gp,3g2,mj2"
  double duration = 0;                       // seconds, the container's
  std::vector<std::string> top_level_atoms;  // MP4/MOV, in file order: "ftyp", "moov", "free", "mdat", ...
  bool faststart = false;                    // "moov" comes before "mdat"
  std::vector<Mp4StreamInfo> streams;

  // The first stream of that type, or nullptr.
  const Mp4StreamInfo* video() const;
  const Mp4StreamInfo* audio() const;
};

// Demuxes and decodes every video and audio stream of the file.
Mp4Info probe_mp4(const std::filesystem::path& path);

// The top-level atoms of an ISO-BMFF file, in order (read from the bytes, not libav).
std::vector<std::string> mp4_top_level_atoms(const std::filesystem::path& path);

// The first audio stream, decoded to float.
struct DecodedAudio {
  int sample_rate = 0;
  int channels = 0;
  std::vector<float> samples;  // interleaved

  std::int64_t frames() const { return channels > 0 ? static_cast<std::int64_t>(samples.size()) / channels : 0; }
  std::vector<float> channel(int c) const;
  std::vector<float> mono() const;  // the mean of the channels
};
DecodedAudio decode_audio_track(const std::filesystem::path& path);

// The first audio stream decoded and mixed down to mono; its rate in *sample_rate.
std::vector<float> decode_audio_mono(const std::filesystem::path& path, int* sample_rate = nullptr);

// Resamples a mono signal with libswresample (for comparing signals at different rates).
std::vector<float> resample_mono(const std::vector<float>& samples, int from_rate, int to_rate);

// Calls `visit` with every decoded picture of the first video stream, in presentation order.
struct DecodedPicture {
  std::int64_t index = 0;  // 0, 1, 2, ... in the order decoded
  double time = 0;         // its presentation time, seconds
  int width = 0;
  int height = 0;
  const std::uint8_t* luma = nullptr;   // 8-bit Y plane (other depths are converted)
  int luma_stride = 0;
  const std::uint8_t* alpha = nullptr;  // 8-bit alpha plane, full size; null without alpha
  int alpha_stride = 0;
};
void for_each_video_frame(const std::filesystem::path& path, const std::function<void(const DecodedPicture&)>& visit);

// Pearson correlation of a and b[lag ...] over their overlap, and the lag in
// [-max_lag, max_lag] that maximises it (b is shifted right by lag samples).
struct Alignment {
  int lag = 0;
  double correlation = 0;
};
Alignment best_alignment(const std::vector<float>& a, const std::vector<float>& b, int max_lag);
double correlation_at(const std::vector<float>& a, const std::vector<float>& b, int lag);

}  // namespace voiceface::testing
