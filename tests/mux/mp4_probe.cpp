#include "mux/mp4_probe.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <memory>

#include "common/error.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/channel_layout.h>
#include <libavutil/pixdesc.h>
#include <libswresample/swresample.h>
#include <libswscale/swscale.h>
}

namespace voiceface::testing {
namespace {

struct InputFree {
  void operator()(AVFormatContext* f) const { avformat_close_input(&f); }
};
struct CodecFree {
  void operator()(AVCodecContext* c) const { avcodec_free_context(&c); }
};
struct FrameFree {
  void operator()(AVFrame* f) const { av_frame_free(&f); }
};
struct PacketFree {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};
struct SwrFree {
  void operator()(SwrContext* s) const { swr_free(&s); }
};
using InputPtr = std::unique_ptr<AVFormatContext, InputFree>;
using CodecPtr = std::unique_ptr<AVCodecContext, CodecFree>;
using FramePtr = std::unique_ptr<AVFrame, FrameFree>;
using PacketPtr = std::unique_ptr<AVPacket, PacketFree>;
using SwrPtr = std::unique_ptr<SwrContext, SwrFree>;
struct SwsFree {
  void operator()(SwsContext* s) const { sws_freeContext(s); }
};
using SwsPtr = std::unique_ptr<SwsContext, SwsFree>;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string av_error_text(int code) {
  std::array<char, AV_ERROR_MAX_STRING_SIZE> buf{};
  av_strerror(code, buf.data(), buf.size());
  return buf.data();
}

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& problem) {
  throw InputError(file_message(path.string(), problem));
}

double seconds(std::int64_t ts, AVRational tb) {
  return ts == AV_NOPTS_VALUE ? kNaN : static_cast<double>(ts) * av_q2d(tb);
}

InputPtr open_input(const std::filesystem::path& path) {
  av_log_set_level(AV_LOG_ERROR);  // libvpx announces its version at the info level
  AVFormatContext* raw = nullptr;
  int ret = avformat_open_input(&raw, path.c_str(), nullptr, nullptr);
  if (ret < 0) fail(path, "cannot open: " + av_error_text(ret));
  InputPtr input(raw);
  ret = avformat_find_stream_info(input.get(), nullptr);
  if (ret < 0) fail(path, "cannot read stream info: " + av_error_text(ret));
  return input;
}

// VP9 with alpha (WebM's alpha_mode tag): FFmpeg's own decoder drops the alpha plane,
// libvpx's decodes it as a player that composites does.
bool vp9_with_alpha(const AVStream* stream) {
  const AVDictionaryEntry* tag = av_dict_get(stream->metadata, "alpha_mode", nullptr, 0);
  return stream->codecpar->codec_id == AV_CODEC_ID_VP9 && tag && std::string(tag->value) == "1";
}

CodecPtr open_decoder(const std::filesystem::path& path, const AVStream* stream) {
  const AVCodec* codec = vp9_with_alpha(stream) ? avcodec_find_decoder_by_name("libvpx-vp9")
                                                : avcodec_find_decoder(stream->codecpar->codec_id);
  if (!codec) fail(path, "no decoder for stream " + std::to_string(stream->index));
  CodecPtr c(avcodec_alloc_context3(codec));
  if (!c) throw std::bad_alloc();
  int ret = avcodec_parameters_to_context(c.get(), stream->codecpar);
  if (ret < 0) fail(path, "decoder parameters: " + av_error_text(ret));
  c->pkt_timebase = stream->time_base;
  c->thread_count = 0;
  ret = avcodec_open2(c.get(), codec, nullptr);
  if (ret < 0) fail(path, "cannot open the decoder: " + av_error_text(ret));
  return c;
}

// Interleaved float from any decoded audio frame.
class ToFloat {
public:
  void append(const std::filesystem::path& path, const AVFrame* frame, std::vector<float>& out) {
    if (!swr_) {
      // swr_alloc_set_opts2 takes non-const layouts in FFmpeg 5.1.
      AVChannelLayout layout{};
      int ret = av_channel_layout_copy(&layout, &frame->ch_layout);
      SwrContext* raw = nullptr;
      if (ret >= 0)
        ret = swr_alloc_set_opts2(&raw, &layout, AV_SAMPLE_FMT_FLT, frame->sample_rate, &layout,
                                  static_cast<AVSampleFormat>(frame->format), frame->sample_rate, 0, nullptr);
      av_channel_layout_uninit(&layout);
      swr_.reset(raw);
      if (ret < 0 || (ret = swr_init(swr_.get())) < 0) fail(path, "audio conversion: " + av_error_text(ret));
    }
    const int channels = frame->ch_layout.nb_channels;
    const std::size_t start = out.size();
    out.resize(start + static_cast<std::size_t>(frame->nb_samples) * channels);
    auto* dst = reinterpret_cast<std::uint8_t*>(out.data() + start);
    const int got = swr_convert(swr_.get(), &dst, frame->nb_samples, const_cast<const std::uint8_t**>(frame->extended_data),
                                frame->nb_samples);
    if (got < 0) fail(path, "audio conversion: " + av_error_text(got));
    out.resize(start + static_cast<std::size_t>(got) * channels);
  }

private:
  SwrPtr swr_;
};

struct StreamDecoder {
  Mp4StreamInfo* info = nullptr;
  AVStream* stream = nullptr;
  CodecPtr codec;
};

// Decoded pictures as 8-bit planes: 8-bit YUV(A) as it comes, anything else (ProRes's
// 10/12-bit 4:4:4) converted to 8-bit 4:4:4, keeping its alpha.
class To8Bit {
public:
  const AVFrame* convert(const std::filesystem::path& path, const AVFrame* frame) {
    const auto format = static_cast<AVPixelFormat>(frame->format);
    if (format == AV_PIX_FMT_YUV420P || format == AV_PIX_FMT_YUVA420P || format == AV_PIX_FMT_YUV444P ||
        format == AV_PIX_FMT_YUVA444P)
      return frame;
    const AVPixFmtDescriptor* desc = av_pix_fmt_desc_get(format);
    const AVPixelFormat target = desc && (desc->flags & AV_PIX_FMT_FLAG_ALPHA) ? AV_PIX_FMT_YUVA444P : AV_PIX_FMT_YUV444P;
    if (!sws_) {
      sws_.reset(sws_getContext(frame->width, frame->height, format, frame->width, frame->height, target, SWS_POINT,
                                nullptr, nullptr, nullptr));
      out_.reset(av_frame_alloc());
      if (!sws_ || !out_) fail(path, "cannot convert the pictures to 8 bits");
      out_->format = target;
      out_->width = frame->width;
      out_->height = frame->height;
      if (av_frame_get_buffer(out_.get(), 0) < 0) throw std::bad_alloc();
    }
    sws_scale(sws_.get(), frame->data, frame->linesize, 0, frame->height, out_->data, out_->linesize);
    return out_.get();
  }

private:
  SwsPtr sws_;
  FramePtr out_;
};

// One pass over the file: demux everything, decode the video and audio streams, hand each
// decoded picture to `on_picture` and each audio frame to `on_audio` (either may be empty).
void decode_file(const std::filesystem::path& path, Mp4Info& info,
                 const std::function<void(const DecodedPicture&)>& on_picture,
                 const std::function<void(const AVFrame&)>& on_audio) {
  InputPtr input = open_input(path);
  info.format_name = input->iformat->name;
  info.duration = input->duration == AV_NOPTS_VALUE ? kNaN : static_cast<double>(input->duration) / AV_TIME_BASE;
  info.streams.clear();
  info.streams.resize(input->nb_streams);
  std::vector<StreamDecoder> decoders(input->nb_streams);
  for (unsigned i = 0; i < input->nb_streams; ++i) {
    AVStream* st = input->streams[i];
    const AVCodecParameters* par = st->codecpar;
    Mp4StreamInfo& s = info.streams[i];
    s.index = static_cast<int>(i);
    const char* type = av_get_media_type_string(par->codec_type);
    s.type = type ? type : "unknown";
    s.codec_name = avcodec_get_name(par->codec_id);
    s.start_time = seconds(st->start_time, st->time_base);
    s.duration = seconds(st->duration, st->time_base);
    s.first_frame_time = kNaN;
    if (par->codec_type == AVMEDIA_TYPE_VIDEO) {
      const char* pix = av_get_pix_fmt_name(static_cast<AVPixelFormat>(par->format));
      s.pix_fmt = pix ? pix : "none";
      const char* space = av_color_space_name(par->color_space);
      s.color_space = space ? space : "unknown";
      const char* profile = avcodec_profile_name(par->codec_id, par->profile);
      s.profile = profile ? profile : "";
      s.width = par->width;
      s.height = par->height;
      s.frame_rate = {st->avg_frame_rate.num, st->avg_frame_rate.den};
      s.r_frame_rate = {st->r_frame_rate.num, st->r_frame_rate.den};
    } else if (par->codec_type == AVMEDIA_TYPE_AUDIO) {
      s.sample_rate = par->sample_rate;
      s.channels = par->ch_layout.nb_channels;
    }
    if (par->codec_type == AVMEDIA_TYPE_VIDEO || par->codec_type == AVMEDIA_TYPE_AUDIO) {
      decoders[i].info = &s;
      decoders[i].stream = st;
      decoders[i].codec = open_decoder(path, st);
    }
  }

  const AVStream* first_video = nullptr;
  for (const auto& d : decoders)
    if (d.codec && d.codec->codec_type == AVMEDIA_TYPE_VIDEO) {
      first_video = d.stream;
      break;
    }

  PacketPtr packet(av_packet_alloc());
  FramePtr frame(av_frame_alloc());
  if (!packet || !frame) throw std::bad_alloc();
  To8Bit to_8bit;

  const auto receive = [&](StreamDecoder& d) {
    for (;;) {
      int ret = avcodec_receive_frame(d.codec.get(), frame.get());
      if (ret == AVERROR(EAGAIN) || ret == AVERROR_EOF) return;
      if (ret < 0) fail(path, "decoding stream " + std::to_string(d.stream->index) + ": " + av_error_text(ret));
      Mp4StreamInfo& s = *d.info;
      const double t = seconds(frame->best_effort_timestamp, d.stream->time_base);
      if (d.codec->codec_type == AVMEDIA_TYPE_VIDEO) {
        if (s.decoded_frames == 0) {
          s.first_frame_time = t;
          const char* pix = av_get_pix_fmt_name(static_cast<AVPixelFormat>(frame->format));
          s.decoded_pix_fmt = pix ? pix : "none";
          const AVPixFmtDescriptor* desc = av_pix_fmt_desc_get(static_cast<AVPixelFormat>(frame->format));
          s.alpha = desc && (desc->flags & AV_PIX_FMT_FLAG_ALPHA);
        }
        if (on_picture && d.stream == first_video) {
          const AVFrame* planes = to_8bit.convert(path, frame.get());
          DecodedPicture picture;
          picture.index = s.decoded_frames;
          picture.time = t;
          picture.width = frame->width;
          picture.height = frame->height;
          picture.luma = planes->data[0];
          picture.luma_stride = planes->linesize[0];
          if (s.alpha) {
            picture.alpha = planes->data[3];
            picture.alpha_stride = planes->linesize[3];
          }
          on_picture(picture);
        }
        ++s.decoded_frames;
      } else {
        if (s.decoded_samples == 0) s.first_frame_time = t;
        s.decoded_samples += frame->nb_samples;
        if (on_audio) on_audio(*frame);
      }
      av_frame_unref(frame.get());
    }
  };

  for (;;) {
    int ret = av_read_frame(input.get(), packet.get());
    if (ret == AVERROR_EOF) break;
    if (ret < 0) fail(path, "demuxing: " + av_error_text(ret));
    StreamDecoder& d = decoders[static_cast<std::size_t>(packet->stream_index)];
    ++info.streams[static_cast<std::size_t>(packet->stream_index)].packets;
    if (d.codec) {
      ret = avcodec_send_packet(d.codec.get(), packet.get());
      if (ret < 0) fail(path, "decoding stream " + std::to_string(packet->stream_index) + ": " + av_error_text(ret));
      receive(d);
    }
    av_packet_unref(packet.get());
  }
  for (auto& d : decoders)
    if (d.codec) {
      avcodec_send_packet(d.codec.get(), nullptr);
      receive(d);
    }
}

}  // namespace

const Mp4StreamInfo* Mp4Info::video() const {
  for (const auto& s : streams)
    if (s.type == "video") return &s;
  return nullptr;
}
const Mp4StreamInfo* Mp4Info::audio() const {
  for (const auto& s : streams)
    if (s.type == "audio") return &s;
  return nullptr;
}

std::vector<std::string> mp4_top_level_atoms(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open");
  in.seekg(0, std::ios::end);
  const auto file_size = static_cast<std::uint64_t>(in.tellg());
  std::vector<std::string> atoms;
  std::uint64_t offset = 0;
  while (offset + 8 <= file_size) {
    in.seekg(static_cast<std::streamoff>(offset));
    std::array<unsigned char, 8> head{};
    if (!in.read(reinterpret_cast<char*>(head.data()), 8)) break;
    std::uint64_t size = (std::uint64_t{head[0]} << 24) | (std::uint64_t{head[1]} << 16) |
                         (std::uint64_t{head[2]} << 8) | std::uint64_t{head[3]};
    std::string type(reinterpret_cast<const char*>(head.data() + 4), 4);
    if (size == 1) {  // 64-bit size follows the type
      std::array<unsigned char, 8> large{};
      if (!in.read(reinterpret_cast<char*>(large.data()), 8)) break;
      size = 0;
      for (unsigned char b : large) size = (size << 8) | b;
    } else if (size == 0) {  // extends to the end of the file
      size = file_size - offset;
    }
    if (size < 8 || offset + size > file_size) fail(path, "malformed atom '" + type + "' at byte " + std::to_string(offset));
    atoms.push_back(type);
    offset += size;
  }
  return atoms;
}

Mp4Info probe_mp4(const std::filesystem::path& path) {
  Mp4Info info;
  decode_file(path, info, nullptr, nullptr);
  if (info.format_name.find("mp4") == std::string::npos) return info;  // WebM, Matroska: no atoms
  info.top_level_atoms = mp4_top_level_atoms(path);
  const auto moov = std::find(info.top_level_atoms.begin(), info.top_level_atoms.end(), "moov");
  const auto mdat = std::find(info.top_level_atoms.begin(), info.top_level_atoms.end(), "mdat");
  info.faststart = moov != info.top_level_atoms.end() && mdat != info.top_level_atoms.end() && moov < mdat;
  return info;
}

std::vector<float> DecodedAudio::channel(int c) const {
  std::vector<float> out;
  if (c < 0 || c >= channels) return out;
  out.reserve(static_cast<std::size_t>(frames()));
  for (std::size_t i = static_cast<std::size_t>(c); i < samples.size(); i += static_cast<std::size_t>(channels))
    out.push_back(samples[i]);
  return out;
}

std::vector<float> DecodedAudio::mono() const {
  std::vector<float> out(static_cast<std::size_t>(frames()), 0.0f);
  for (std::size_t i = 0; i < out.size(); ++i) {
    double sum = 0;
    for (int c = 0; c < channels; ++c) sum += samples[i * static_cast<std::size_t>(channels) + static_cast<std::size_t>(c)];
    out[i] = static_cast<float>(sum / channels);
  }
  return out;
}

DecodedAudio decode_audio_track(const std::filesystem::path& path) {
  Mp4Info info;
  DecodedAudio audio;
  ToFloat to_float;
  bool seen = false;
  int stream_rate = 0;
  decode_file(path, info, nullptr, [&](const AVFrame& frame) {
    if (!seen) {
      seen = true;
      stream_rate = frame.sample_rate;
      audio.sample_rate = frame.sample_rate;
      audio.channels = frame.ch_layout.nb_channels;
    }
    if (frame.sample_rate != stream_rate || frame.ch_layout.nb_channels != audio.channels)
      fail(path, "the audio changes format mid-stream");
    to_float.append(path, &frame, audio.samples);
  });
  const Mp4StreamInfo* first = info.audio();
  if (!first) fail(path, "no audio stream");
  // Only the first audio stream is wanted; with several, the frames above were mixed.
  std::size_t audio_streams = 0;
  for (const auto& s : info.streams) audio_streams += s.type == "audio";
  if (audio_streams > 1) fail(path, "more than one audio stream");
  if (!seen) {
    audio.sample_rate = first->sample_rate;
    audio.channels = first->channels;
  }
  return audio;
}

std::vector<float> decode_audio_mono(const std::filesystem::path& path, int* sample_rate) {
  DecodedAudio audio = decode_audio_track(path);
  if (sample_rate) *sample_rate = audio.sample_rate;
  return audio.mono();
}

std::vector<float> resample_mono(const std::vector<float>& samples, int from_rate, int to_rate) {
  if (from_rate == to_rate) return samples;
  AVChannelLayout mono = AV_CHANNEL_LAYOUT_MONO;
  SwrContext* raw = nullptr;
  int ret = swr_alloc_set_opts2(&raw, &mono, AV_SAMPLE_FMT_FLT, to_rate, &mono, AV_SAMPLE_FMT_FLT, from_rate, 0, nullptr);
  SwrPtr swr(raw);
  if (ret < 0 || (ret = swr_init(swr.get())) < 0) throw std::runtime_error("resampler: " + av_error_text(ret));
  const auto in_count = static_cast<int>(samples.size());
  std::vector<float> out(static_cast<std::size_t>(swr_get_out_samples(swr.get(), in_count)) + 64);
  auto* dst = reinterpret_cast<std::uint8_t*>(out.data());
  const auto* src = reinterpret_cast<const std::uint8_t*>(samples.data());
  int got = swr_convert(swr.get(), &dst, static_cast<int>(out.size()), &src, in_count);
  if (got < 0) throw std::runtime_error("resampler: " + av_error_text(got));
  std::size_t total = static_cast<std::size_t>(got);
  for (;;) {  // the filter's tail
    const int room = static_cast<int>(out.size() - total);
    if (room <= 0) out.resize(out.size() + 1024);
    dst = reinterpret_cast<std::uint8_t*>(out.data() + total);
    got = swr_convert(swr.get(), &dst, static_cast<int>(out.size() - total), nullptr, 0);
    if (got < 0) throw std::runtime_error("resampler: " + av_error_text(got));
    if (got == 0) break;
    total += static_cast<std::size_t>(got);
  }
  out.resize(total);
  return out;
}

void for_each_video_frame(const std::filesystem::path& path, const std::function<void(const DecodedPicture&)>& visit) {
  Mp4Info info;
  decode_file(path, info, visit, nullptr);
}

double correlation_at(const std::vector<float>& a, const std::vector<float>& b, int lag) {
  // a[i] against b[i + lag] wherever both exist.
  const std::int64_t a_size = static_cast<std::int64_t>(a.size()), b_size = static_cast<std::int64_t>(b.size());
  const std::int64_t begin = std::max<std::int64_t>(0, -lag);
  const std::int64_t end = std::min<std::int64_t>(a_size, b_size - lag);
  if (end - begin < 2) return 0;
  double sa = 0, sb = 0, saa = 0, sbb = 0, sab = 0;
  for (std::int64_t i = begin; i < end; ++i) {
    const double x = a[static_cast<std::size_t>(i)], y = b[static_cast<std::size_t>(i + lag)];
    sa += x;
    sb += y;
    saa += x * x;
    sbb += y * y;
    sab += x * y;
  }
  const double n = static_cast<double>(end - begin);
  const double cov = sab - sa * sb / n, va = saa - sa * sa / n, vb = sbb - sb * sb / n;
  if (va <= 0 || vb <= 0) return 0;
  return cov / std::sqrt(va * vb);
}

Alignment best_alignment(const std::vector<float>& a, const std::vector<float>& b, int max_lag) {
  Alignment best{0, correlation_at(a, b, 0)};
  for (int lag = -max_lag; lag <= max_lag; ++lag) {
    const double c = correlation_at(a, b, lag);
    if (c > best.correlation) best = {lag, c};
  }
  return best;
}

}  // namespace voiceface::testing
