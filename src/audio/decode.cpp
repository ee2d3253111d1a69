#include "audio/decode.h"

#include <sndfile.h>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/channel_layout.h>
#include <libavutil/dict.h>
#include <libavutil/error.h>
#include <libavutil/log.h>
#include <libavutil/mem.h>
#include <libswresample/swresample.h>
}

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>
#include <system_error>
#include <vector>

#include "common/error.h"

namespace voiceface {
namespace {
namespace fs = std::filesystem;

// ---- RAII for the C handles ----
struct SndfileCloser {
  void operator()(SNDFILE* file) const { sf_close(file); }
};
using SndfilePtr = std::unique_ptr<SNDFILE, SndfileCloser>;

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};

struct FormatCloser {
  void operator()(AVFormatContext* context) const { avformat_close_input(&context); }
};
using FormatPtr = std::unique_ptr<AVFormatContext, FormatCloser>;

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

std::string av_error_text(int code) {
  std::array<char, AV_ERROR_MAX_STRING_SIZE> text{};
  if (av_strerror(code, text.data(), text.size()) < 0) return "libav error " + std::to_string(code);
  return text.data();
}

[[noreturn]] void fail(const fs::path& path, const std::string& problem) {
  throw InputError(file_message(path.string(), problem));
}

// A header's sample rate outside kMinSampleRate..kMaxSampleRate (decode.h) is damage.
void check_sample_rate(const fs::path& path, int rate) {
  if (rate < kMinSampleRate || rate > kMaxSampleRate)
    fail(path, "unsupported sample rate " + std::to_string(rate) + " Hz (want " + std::to_string(kMinSampleRate) +
                   " to " + std::to_string(kMaxSampleRate) + ")");
}

// ---- what the file is, before any decoder sees it ----

// Existence, type, size and readability, each with its own message; returns the first
// bytes, enough to recognise the container.
std::string check_file_and_read_magic(const fs::path& path) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (status.type() == fs::file_type::not_found) fail(path, "no such file");
  if (ec) fail(path, "cannot inspect file: " + ec.message());
  if (status.type() == fs::file_type::directory) fail(path, "is a directory, not an audio file");
  if (status.type() != fs::file_type::regular) fail(path, "not a regular file");
  const auto size = fs::file_size(path, ec);
  if (ec) fail(path, "cannot inspect file: " + ec.message());
  if (size == 0) fail(path, "empty file");

  std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) fail(path, std::string("cannot open: ") + std::strerror(errno));
  std::array<char, 12> head{};
  const std::size_t got = std::fread(head.data(), 1, head.size(), file.get());
  if (got == 0 && std::ferror(file.get())) fail(path, std::string("cannot read: ") + std::strerror(errno));
  return std::string(head.data(), got);
}

// True for the containers libsndfile is the reference reader for. A RIFF file shorter
// than its 12-byte preamble still counts as a (broken) WAV, so that the error speaks of WAV.
bool is_sndfile_container(const std::string& magic) {
  auto starts = [&](const char* tag, std::size_t at = 0) {
    return magic.compare(at, std::strlen(tag), tag) == 0;
  };
  if (magic.size() < 4) return false;
  if (starts("RIFF") || starts("RIFX")) return magic.size() < 12 || starts("WAVE", 8);
  if (starts("RF64") || starts("BW64")) return true;
  if (starts("fLaC") || starts("OggS")) return true;
  if (starts("FORM")) return magic.size() < 12 || starts("AIFF", 8) || starts("AIFC", 8);
  return false;
}

// Reserves room for the frames a header announces. That count is only a hint, and a
// damaged header may announce anything (a 122-byte WAV claimed 46 channels at 2 GHz, a
// reservation of 2 GB), so the reservation stops at kReserveSamples (64 MiB of floats,
// 5.8 minutes of 48 kHz stereo); longer audio grows the vector as it decodes.
void reserve_announced(std::vector<float>& samples, std::int64_t frames, int channels) {
  constexpr std::int64_t kReserveSamples = std::int64_t{1} << 24;
  if (frames <= 0 || channels <= 0) return;
  samples.reserve(static_cast<std::size_t>(std::min(frames, kReserveSamples / channels) * channels));
}

// ---- libsndfile: WAV, FLAC, Ogg, AIFF ----

AudioClip decode_with_sndfile(const fs::path& path) {
  // Why an sf_open failed is kept in one process-wide slot (sf_error(nullptr)); the lock
  // keeps another thread's failure from overwriting ours before we read it.
  static std::mutex open_mutex;
  std::unique_lock<std::mutex> open_lock(open_mutex);
  SF_INFO info{};
  SndfilePtr file(sf_open(path.c_str(), SFM_READ, &info));
  if (!file) {
    const int code = sf_error(nullptr);
    const char* what = code == SF_ERR_MALFORMED_FILE        ? "corrupt or truncated header"
                       : code == SF_ERR_UNSUPPORTED_ENCODING ? "unsupported sample encoding"
                       : code == SF_ERR_SYSTEM               ? "cannot read"
                                                             : "unrecognised or damaged header";
    fail(path, std::string(what) + " (libsndfile: " + sf_strerror(nullptr) + ")");
  }
  open_lock.unlock();
  if (info.channels <= 0) fail(path, "corrupt header: " + std::to_string(info.channels) + " channels");
  check_sample_rate(path, info.samplerate);

  AudioClip clip;
  clip.source = path.string();
  clip.sample_rate = info.samplerate;
  clip.channels = info.channels;
  // The header's length is only a hint (it may overstate a truncated file), so it sizes
  // the reservation but not the read, which goes on until the data runs out.
  reserve_announced(clip.samples, info.frames, info.channels);

  constexpr sf_count_t kChunkFrames = 16384;
  std::vector<float> chunk(static_cast<std::size_t>(kChunkFrames * info.channels));
  for (;;) {
    const sf_count_t got = sf_readf_float(file.get(), chunk.data(), kChunkFrames);
    if (got <= 0) break;
    clip.samples.insert(clip.samples.end(), chunk.begin(), chunk.begin() + static_cast<std::ptrdiff_t>(got * info.channels));
  }
  if (clip.samples.empty()) {
    if (sf_error(file.get()) != SF_ERR_NO_ERROR) fail(path, std::string("cannot decode its samples (libsndfile: ") + sf_strerror(file.get()) + ")");
    fail(path, "contains no audio samples");
  }
  return clip;
}

// ---- FFmpeg: everything else ----

// Converts decoded frames of any sample format to interleaved float, keeping the rate and
// the channel count. The same layout goes in and out, so libswresample never remixes;
// only the sample format changes, which involves no buffering.
class FloatConverter {
public:
  void append(const fs::path& path, const AVFrame& frame, AudioClip& clip) {
    const int channels = frame.ch_layout.nb_channels;
    if (clip.channels == 0) {
      if (channels <= 0) fail(path, "audio stream has no channels");
      if (frame.sample_rate <= 0) fail(path, "audio stream has no sample rate");
      check_sample_rate(path, frame.sample_rate);
      clip.channels = channels;
      clip.sample_rate = frame.sample_rate;
    } else if (channels != clip.channels || frame.sample_rate != clip.sample_rate) {
      fail(path, "audio format changes mid-stream (" + std::to_string(clip.channels) + " channels at " +
                     std::to_string(clip.sample_rate) + " Hz, then " + std::to_string(channels) + " at " +
                     std::to_string(frame.sample_rate) + " Hz)");
    }
    if (!resampler_ || frame.format != input_format_) configure(path, frame);

    const std::size_t old_size = clip.samples.size();
    clip.samples.resize(old_size + static_cast<std::size_t>(frame.nb_samples) * static_cast<std::size_t>(channels));
    auto* out = reinterpret_cast<std::uint8_t*>(clip.samples.data() + old_size);
    const int converted = swr_convert(resampler_.get(), &out, frame.nb_samples,
                                      const_cast<const std::uint8_t**>(frame.extended_data), frame.nb_samples);
    if (converted < 0) fail(path, "cannot convert samples: " + av_error_text(converted));
    clip.samples.resize(old_size + static_cast<std::size_t>(converted) * static_cast<std::size_t>(channels));
  }

private:
  void configure(const fs::path& path, const AVFrame& frame) {
    ChannelLayout layout(frame.ch_layout.nb_channels);  // not const: FFmpeg 5.1 takes a non-const pointer
    SwrContext* raw = nullptr;
    int rc = swr_alloc_set_opts2(&raw, &layout.layout, AV_SAMPLE_FMT_FLT, frame.sample_rate, &layout.layout,
                                 static_cast<AVSampleFormat>(frame.format), frame.sample_rate, 0, nullptr);
    ResamplerPtr resampler(raw);
    if (rc >= 0) rc = swr_init(resampler.get());
    if (rc < 0) fail(path, "cannot convert its sample format: " + av_error_text(rc));
    resampler_ = std::move(resampler);
    input_format_ = frame.format;
  }

  ResamplerPtr resampler_;
  int input_format_ = -1;
};

AudioClip decode_with_ffmpeg(const fs::path& path) {
  // "file:" so that a name with a colon ("take:2.mp3") is not taken for a protocol, and
  // only the file protocol, so that a playlist cannot make us open URLs.
  const std::string url = "file:" + path.string();
  Dictionary options;
  av_dict_set(&options.entries, "protocol_whitelist", "file", 0);
  AVFormatContext* raw_format = nullptr;
  int rc = avformat_open_input(&raw_format, url.c_str(), nullptr, &options.entries);
  if (rc < 0) fail(path, "not an audio file, or its header is damaged (FFmpeg: " + av_error_text(rc) + ")");
  const FormatPtr format(raw_format);
  rc = avformat_find_stream_info(format.get(), nullptr);
  if (rc < 0) fail(path, "cannot read its stream information (FFmpeg: " + av_error_text(rc) + ")");

  const AVCodec* decoder = nullptr;
  const int stream_index = av_find_best_stream(format.get(), AVMEDIA_TYPE_AUDIO, -1, -1, &decoder, 0);
  if (stream_index == AVERROR_STREAM_NOT_FOUND) fail(path, "has no audio stream");
  if (stream_index == AVERROR_DECODER_NOT_FOUND || (stream_index >= 0 && !decoder)) {
    // Asked again without wanting a decoder, only to name the codec in the message.
    const int any = av_find_best_stream(format.get(), AVMEDIA_TYPE_AUDIO, -1, -1, nullptr, 0);
    const char* codec_name = any >= 0 ? avcodec_get_name(format->streams[any]->codecpar->codec_id) : "unknown";
    fail(path, std::string("no decoder for its audio codec (") + codec_name + ")");
  }
  if (stream_index < 0) fail(path, "cannot choose an audio stream (" + av_error_text(stream_index) + ")");
  AVStream* stream = format->streams[stream_index];
  // Only the chosen stream is demuxed in full; video packets are not even read into memory.
  for (unsigned i = 0; i < format->nb_streams; ++i) {
    if (static_cast<int>(i) != stream_index) format->streams[i]->discard = AVDISCARD_ALL;
  }

  const CodecPtr codec(avcodec_alloc_context3(decoder));
  if (!codec) fail(path, "out of memory for the decoder");
  rc = avcodec_parameters_to_context(codec.get(), stream->codecpar);
  if (rc >= 0) {
    codec->pkt_timebase = stream->time_base;
    rc = avcodec_open2(codec.get(), decoder, nullptr);
  }
  if (rc < 0) fail(path, std::string("cannot open the ") + decoder->name + " decoder (" + av_error_text(rc) + ")");

  AudioClip clip;
  clip.source = path.string();
  if (stream->duration > 0 && codec->sample_rate > 0) {
    reserve_announced(clip.samples, av_rescale_q(stream->duration, stream->time_base, AVRational{1, codec->sample_rate}),
                      codec->ch_layout.nb_channels);
  }

  const PacketPtr packet(av_packet_alloc());
  const FramePtr frame(av_frame_alloc());
  if (!packet || !frame) fail(path, "out of memory for decoding");
  FloatConverter converter;

  auto drain = [&] {
    for (;;) {
      const int got = avcodec_receive_frame(codec.get(), frame.get());
      if (got == AVERROR(EAGAIN) || got == AVERROR_EOF) return;
      // A frame the decoder cannot reconstruct is skipped, as the ffmpeg tool does; any
      // frames still queued behind it come out on the next call.
      if (got == AVERROR_INVALIDDATA) return;
      if (got < 0) fail(path, std::string("cannot decode its ") + decoder->name + " audio (" + av_error_text(got) + ")");
      converter.append(path, *frame, clip);
      av_frame_unref(frame.get());
    }
  };

  for (;;) {
    rc = av_read_frame(format.get(), packet.get());
    // Damaged container data ends the stream the way truncation does: keep what came before.
    if (rc == AVERROR_EOF || rc == AVERROR_INVALIDDATA) break;
    if (rc < 0) fail(path, "read error (" + av_error_text(rc) + ")");
    if (packet->stream_index == stream_index) {
      int sent = avcodec_send_packet(codec.get(), packet.get());
      if (sent == AVERROR(EAGAIN)) {  // its output queue is full: empty it, then resend
        drain();
        sent = avcodec_send_packet(codec.get(), packet.get());
      }
      // A packet the decoder rejects as damaged is skipped, as the ffmpeg tool does.
      if (sent < 0 && sent != AVERROR_INVALIDDATA) {
        av_packet_unref(packet.get());
        fail(path, std::string("cannot decode its ") + decoder->name + " audio (" + av_error_text(sent) + ")");
      }
    }
    av_packet_unref(packet.get());
    drain();
  }
  avcodec_send_packet(codec.get(), nullptr);  // flush: the decoder's delayed frames
  drain();

  if (clip.samples.empty()) fail(path, "contains no audio samples");
  return clip;
}

}  // namespace

void configure_libav() {
  static std::once_flag once;
  std::call_once(once, [] {
    av_log_set_level(AV_LOG_QUIET);
    av_max_alloc(kLibavMaxAlloc);
  });
}

AudioClip decode_audio(const fs::path& path) {
  configure_libav();
  const std::string magic = check_file_and_read_magic(path);
  if (!is_sndfile_container(magic)) return decode_with_ffmpeg(path);
  try {
    return decode_with_sndfile(path);
  } catch (const InputError& sndfile_error) {
    // A container libsndfile knows carrying a codec it does not (MP3 in WAV, Speex in
    // Ogg): FFmpeg may still read it. If not, the libsndfile message says what is wrong.
    try {
      return decode_with_ffmpeg(path);
    } catch (const InputError&) {
      throw sndfile_error;
    }
  }
}

}  // namespace voiceface
