#pragma once
// Owning handles for the libav objects the audio stages use: each frees its object with
// the matching libav call when it goes out of scope, so no error path leaks one.
extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/channel_layout.h>
#include <libavutil/dict.h>
#include <libavutil/frame.h>
#include <libswresample/swresample.h>
}

#include <array>
#include <memory>
#include <string>

namespace voiceface::libav {

struct FormatCloser {
  void operator()(AVFormatContext* context) const { avformat_close_input(&context); }
};
using InputFormatPtr = std::unique_ptr<AVFormatContext, FormatCloser>;

struct CodecFreer {
  void operator()(AVCodecContext* context) const { avcodec_free_context(&context); }
};
using CodecPtr = std::unique_ptr<AVCodecContext, CodecFreer>;

struct PacketFreer {
  void operator()(AVPacket* packet) const { av_packet_free(&packet); }
};
using PacketPtr = std::unique_ptr<AVPacket, PacketFreer>;

struct FrameFreer {
  void operator()(AVFrame* frame) const { av_frame_free(&frame); }
};
using FramePtr = std::unique_ptr<AVFrame, FrameFreer>;

struct ResamplerFreer {
  void operator()(SwrContext* context) const { swr_free(&context); }
};
using ResamplerPtr = std::unique_ptr<SwrContext, ResamplerFreer>;

// Options for a libav call; whatever the call did not consume is freed here.
struct Dictionary {
  AVDictionary* entries = nullptr;
  Dictionary() = default;
  ~Dictionary() { av_dict_free(&entries); }
  Dictionary(const Dictionary&) = delete;
  Dictionary& operator=(const Dictionary&) = delete;
};

// An owned AVChannelLayout (it may hold a heap-allocated custom channel map).
struct ChannelLayout {
  AVChannelLayout layout{};
  explicit ChannelLayout(int channels) { av_channel_layout_default(&layout, channels); }
  ~ChannelLayout() { av_channel_layout_uninit(&layout); }
  ChannelLayout(const ChannelLayout&) = delete;
  ChannelLayout& operator=(const ChannelLayout&) = delete;
};

// av_strerror's text for a libav error code.
inline std::string error_text(int code) {
  std::array<char, AV_ERROR_MAX_STRING_SIZE> text{};
  if (av_strerror(code, text.data(), text.size()) < 0) return "libav error " + std::to_string(code);
  return text.data();
}

}  // namespace voiceface::libav
