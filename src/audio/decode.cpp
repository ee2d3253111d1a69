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
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "audio/libav_handles.h"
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

using libav::ChannelLayout;
using libav::CodecPtr;
using libav::Dictionary;
using libav::FramePtr;
using libav::PacketPtr;
using libav::ResamplerPtr;
using FormatPtr = libav::InputFormatPtr;

std::string av_error_text(int code) { return libav::error_text(code); }

[[noreturn]] void fail(const fs::path& path, const std::string& problem) {
  throw InputError(file_message(path.string(), problem));
}

// libsndfile could not decode the file: decode_audio then gives FFmpeg a try. Any other
// InputError (a limit, a damaged sample) is final.
class SndfileCannotDecode : public InputError {
public:
  using InputError::InputError;
};

// ---- the limits (decode.h) ----

// A header's sample rate outside kMinSampleRate..kMaxSampleRate, or a channel count
// outside 1..kMaxChannels (decode.h), is damage.
void check_format(const fs::path& path, long long sample_rate, long long channels) {
  if (channels < 1 || channels > kMaxChannels)
    fail(path, "unsupported channel count " + std::to_string(channels) + " (want 1 to " + std::to_string(kMaxChannels) + ")");
  if (sample_rate < kMinSampleRate || sample_rate > kMaxSampleRate)
    fail(path, "unsupported sample rate " + std::to_string(sample_rate) + " Hz (want " + std::to_string(kMinSampleRate) +
                   " to " + std::to_string(kMaxSampleRate) + ")");
}

// Called before the clip grows to `samples`: an endless or enormous stream stops at the
// limit instead of exhausting memory.
void check_length(const fs::path& path, std::size_t samples, const AudioClip& clip) {
  if (static_cast<std::int64_t>(samples) <= kMaxSamples) return;
  char hours[32];
  std::snprintf(hours, sizeof hours, "%.1f", static_cast<double>(kMaxSamples) / clip.channels / clip.sample_rate / 3600);
  fail(path, "too long: voiceface holds a clip in memory and reads at most " + std::to_string(kMaxSamples) +
                 " samples, " + hours + " hours at " + std::to_string(clip.sample_rate) + " Hz with " +
                 std::to_string(clip.channels) + (clip.channels == 1 ? " channel" : " channels") + "; cut it into parts");
}

// A NaN, an infinity or an absurd value is damage, not sound (decode.h says why it is
// refused rather than replaced). One pass, stopping at the first.
void check_samples(const fs::path& path, const AudioClip& clip) {
  const auto bad = std::find_if(clip.samples.begin(), clip.samples.end(),
                                [](float v) { return !(std::fabs(v) <= kMaxSampleMagnitude); });
  if (bad == clip.samples.end()) return;
  const auto index = static_cast<std::int64_t>(bad - clip.samples.begin());
  const std::int64_t frame = index / clip.channels;
  char what[160];
  if (std::isnan(*bad)) {
    std::snprintf(what, sizeof what, "is NaN (not a number)");
  } else if (std::isinf(*bad)) {
    std::snprintf(what, sizeof what, "is %sinfinity", *bad < 0 ? "-" : "+");
  } else {
    std::snprintf(what, sizeof what, "is %g, beyond +-%g (60 dB above full scale)", static_cast<double>(*bad),
                  static_cast<double>(kMaxSampleMagnitude));
  }
  char where[96];
  std::snprintf(where, sizeof where, "sample %lld (at %.3f s, channel %d of %d) ", static_cast<long long>(frame),
                static_cast<double>(frame) / clip.sample_rate, static_cast<int>(index % clip.channels) + 1, clip.channels);
  fail(path, std::string(where) + what + ": the file is damaged (audio samples must be finite numbers)");
}

// ---- what the file is, before any decoder sees it ----

// The channel count and sample rate a RIFF WAVE header declares, read by hand for the
// message when libsndfile refuses the header (for 0 Hz it says only "SF_INFO struct
// incomplete").
std::optional<std::pair<long long, long long>> declared_wav_format(const fs::path& path) {
  const std::unique_ptr<std::FILE, FileCloser> file(std::fopen(path.c_str(), "rb"));
  if (!file) return std::nullopt;
  std::array<unsigned char, 4096> head{};
  const std::size_t got = std::fread(head.data(), 1, head.size(), file.get());
  const auto le = [&](std::size_t at, int bytes) {
    long long v = 0;
    for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | head[at + static_cast<std::size_t>(i)];
    return v;
  };
  if (got < 12 || std::memcmp(head.data(), "RIFF", 4) != 0 || std::memcmp(head.data() + 8, "WAVE", 4) != 0)
    return std::nullopt;
  for (std::size_t at = 12; at + 8 <= got;) {
    const auto size = static_cast<std::size_t>(le(at + 4, 4));
    if (std::memcmp(head.data() + at, "fmt ", 4) == 0) {
      if (at + 16 > got) return std::nullopt;
      return std::make_pair(le(at + 12, 4), le(at + 10, 2));  // rate, channels
    }
    at += 8 + size + (size & 1);
  }
  return std::nullopt;
}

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

bool is_iso_media(const std::string& magic) { return magic.size() >= 8 && magic.compare(4, 4, "ftyp") == 0; }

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
    const std::string why = sf_strerror(nullptr);
    open_lock.unlock();
    // A header with an impossible rate or channel count gets the same message as any
    // other out-of-range format, not libsndfile's internal-sounding one.
    if (const auto declared = declared_wav_format(path)) check_format(path, declared->first, declared->second);
    const char* what = code == SF_ERR_MALFORMED_FILE        ? "corrupt or truncated header"
                       : code == SF_ERR_UNSUPPORTED_ENCODING ? "unsupported sample encoding"
                       : code == SF_ERR_SYSTEM               ? "cannot read"
                                                             : "unrecognised or damaged header";
    throw SndfileCannotDecode(file_message(path.string(), std::string(what) + " (libsndfile: " + why + ")"));
  }
  open_lock.unlock();
  check_format(path, info.samplerate, info.channels);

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
    check_length(path, clip.samples.size() + static_cast<std::size_t>(got * info.channels), clip);
    clip.samples.insert(clip.samples.end(), chunk.begin(), chunk.begin() + static_cast<std::ptrdiff_t>(got * info.channels));
  }
  if (clip.samples.empty()) {
    if (sf_error(file.get()) != SF_ERR_NO_ERROR)
      throw SndfileCannotDecode(file_message(
          path.string(), std::string("cannot decode its samples (libsndfile: ") + sf_strerror(file.get()) + ")"));
    throw SndfileCannotDecode(file_message(path.string(), "contains no audio samples"));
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
      check_format(path, frame.sample_rate, channels);
      clip.channels = channels;
      clip.sample_rate = frame.sample_rate;
    } else if (channels != clip.channels || frame.sample_rate != clip.sample_rate) {
      fail(path, "audio format changes mid-stream (" + std::to_string(clip.channels) + " channels at " +
                     std::to_string(clip.sample_rate) + " Hz, then " + std::to_string(channels) + " at " +
                     std::to_string(frame.sample_rate) + " Hz)");
    }
    if (!resampler_ || frame.format != input_format_) configure(path, frame);

    const std::size_t old_size = clip.samples.size();
    const std::size_t new_size = old_size + static_cast<std::size_t>(frame.nb_samples) * static_cast<std::size_t>(channels);
    check_length(path, new_size, clip);
    clip.samples.resize(new_size);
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

AudioClip decode_with_ffmpeg(const fs::path& path, const std::string& magic) {
  // "file:" so that a name with a colon ("take:2.mp3") is not taken for a protocol, and
  // only the file protocol, so that a playlist cannot make us open URLs.
  const std::string url = "file:" + path.string();
  Dictionary options;
  av_dict_set(&options.entries, "protocol_whitelist", "file", 0);
  AVFormatContext* raw_format = nullptr;
  int rc = avformat_open_input(&raw_format, url.c_str(), nullptr, &options.entries);
  if (rc < 0 && is_iso_media(magic))
    fail(path, "truncated or damaged MP4/M4A: its index (the 'moov' box, which most encoders write last) is missing "
               "or unreadable (FFmpeg: " + av_error_text(rc) + ")");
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

namespace {

AudioClip decode_any(const fs::path& path) {
  const std::string magic = check_file_and_read_magic(path);
  if (!is_sndfile_container(magic)) return decode_with_ffmpeg(path, magic);
  try {
    return decode_with_sndfile(path);
  } catch (const SndfileCannotDecode& sndfile_error) {
    // A container libsndfile knows carrying a codec it does not (MP3 in WAV, Speex in
    // Ogg), or a stream it gives up on: FFmpeg may still read it. If not, the libsndfile
    // message says what is wrong.
    try {
      return decode_with_ffmpeg(path, magic);
    } catch (const InputError&) {
      throw InputError(sndfile_error.what());
    }
  }
}

}  // namespace

AudioClip decode_audio(const fs::path& path) {
  configure_libav();
  AudioClip clip = decode_any(path);
  check_samples(path, clip);
  return clip;
}

}  // namespace voiceface
