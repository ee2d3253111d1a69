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

// Called before the decoded samples grow to `samples` in all: an endless or enormous
// stream stops at the limit instead of exhausting memory (or, streamed, time).
void check_length(const fs::path& path, std::int64_t samples, int sample_rate, int channels) {
  if (samples <= kMaxSamples) return;
  char hours[32];
  std::snprintf(hours, sizeof hours, "%.1f", static_cast<double>(kMaxSamples) / channels / sample_rate / 3600);
  fail(path, "too long: voiceface reads at most " + std::to_string(kMaxSamples) + " samples from a file, " + hours +
                 " hours at " + std::to_string(sample_rate) + " Hz with " + std::to_string(channels) +
                 (channels == 1 ? " channel" : " channels") + "; cut it into parts");
}

// A NaN, an infinity or an absurd value is damage, not sound (decode.h says why it is
// refused rather than replaced). One pass over a block whose first value is sample
// `first` of the file (interleaved), stopping at the first bad one.
void check_samples(const fs::path& path, const std::vector<float>& block, std::int64_t first, int sample_rate,
                   int channels) {
  const auto bad = std::find_if(block.begin(), block.end(), [](float v) { return !(std::fabs(v) <= kMaxSampleMagnitude); });
  if (bad == block.end()) return;
  const std::int64_t index = first + static_cast<std::int64_t>(bad - block.begin());
  const std::int64_t frame = index / channels;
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
                static_cast<double>(frame) / sample_rate, static_cast<int>(index % channels) + 1, channels);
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

// ---- the decoders: a file's samples block by block ----

// Interleaved float at the file's own rate and channel count, one block at a time, in
// order. The format is known once the first block has come.
class BlockDecoder {
public:
  virtual ~BlockDecoder() = default;
  // Replaces `block` with the next samples (whole frames, at least one); false at the end.
  virtual bool next(std::vector<float>& block) = 0;
  int sample_rate() const { return sample_rate_; }
  int channels() const { return channels_; }
  // The frames the header announces (0: it does not say): only a hint.
  std::int64_t announced_frames() const { return announced_frames_; }

protected:
  int sample_rate_ = 0;
  int channels_ = 0;
  std::int64_t announced_frames_ = 0;
};

// ---- libsndfile: WAV, FLAC, Ogg, AIFF ----

class SndfileDecoder final : public BlockDecoder {
public:
  // Opens the file and decodes its first block (into `first`): a file libsndfile cannot
  // open, or one it opens but gives no samples from, is a SndfileCannotDecode.
  SndfileDecoder(const fs::path& path, std::vector<float>& first) {
    // Why an sf_open failed is kept in one process-wide slot (sf_error(nullptr)); the lock
    // keeps another thread's failure from overwriting ours before we read it.
    static std::mutex open_mutex;
    std::unique_lock<std::mutex> open_lock(open_mutex);
    SF_INFO info{};
    file_.reset(sf_open(path.c_str(), SFM_READ, &info));
    if (!file_) {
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
    sample_rate_ = info.samplerate;
    channels_ = info.channels;
    // The header's length is only a hint (it may overstate a truncated file): the read
    // goes on until the data runs out.
    announced_frames_ = info.frames;
    if (!next(first)) {
      if (sf_error(file_.get()) != SF_ERR_NO_ERROR)
        throw SndfileCannotDecode(file_message(
            path.string(), std::string("cannot decode its samples (libsndfile: ") + sf_strerror(file_.get()) + ")"));
      throw SndfileCannotDecode(file_message(path.string(), "contains no audio samples"));
    }
  }

  bool next(std::vector<float>& block) override {
    constexpr sf_count_t kChunkFrames = 16384;
    block.resize(static_cast<std::size_t>(kChunkFrames * channels_));
    const sf_count_t got = sf_readf_float(file_.get(), block.data(), kChunkFrames);
    block.resize(static_cast<std::size_t>(std::max<sf_count_t>(got, 0) * channels_));
    return got > 0;
  }

private:
  SndfilePtr file_;
};

// ---- FFmpeg: everything else ----

// Converts decoded frames of any sample format to interleaved float, keeping the rate and
// the channel count. The same layout goes in and out, so libswresample never remixes;
// only the sample format changes, which involves no buffering.
class FloatConverter {
public:
  // Appends `frame`'s samples to `block`; the first frame decides the rate and channels.
  void append(const fs::path& path, const AVFrame& frame, std::vector<float>& block) {
    const int channels = frame.ch_layout.nb_channels;
    if (channels_ == 0) {
      if (channels <= 0) fail(path, "audio stream has no channels");
      if (frame.sample_rate <= 0) fail(path, "audio stream has no sample rate");
      check_format(path, frame.sample_rate, channels);
      channels_ = channels;
      sample_rate_ = frame.sample_rate;
    } else if (channels != channels_ || frame.sample_rate != sample_rate_) {
      fail(path, "audio format changes mid-stream (" + std::to_string(channels_) + " channels at " +
                     std::to_string(sample_rate_) + " Hz, then " + std::to_string(channels) + " at " +
                     std::to_string(frame.sample_rate) + " Hz)");
    }
    if (!resampler_ || frame.format != input_format_) configure(path, frame);

    const std::size_t old_size = block.size();
    block.resize(old_size + static_cast<std::size_t>(frame.nb_samples) * static_cast<std::size_t>(channels));
    auto* out = reinterpret_cast<std::uint8_t*>(block.data() + old_size);
    const int converted = swr_convert(resampler_.get(), &out, frame.nb_samples,
                                      const_cast<const std::uint8_t**>(frame.extended_data), frame.nb_samples);
    if (converted < 0) fail(path, "cannot convert samples: " + av_error_text(converted));
    block.resize(old_size + static_cast<std::size_t>(converted) * static_cast<std::size_t>(channels));
  }
  int sample_rate() const { return sample_rate_; }
  int channels() const { return channels_; }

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
  int sample_rate_ = 0;
  int channels_ = 0;
};

class FfmpegDecoder final : public BlockDecoder {
public:
  // Opens the file's best audio stream and decodes its first block (into `first`).
  FfmpegDecoder(const fs::path& path, const std::string& magic, std::vector<float>& first) : path_(path) {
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
    format_.reset(raw_format);
    rc = avformat_find_stream_info(format_.get(), nullptr);
    if (rc < 0) fail(path, "cannot read its stream information (FFmpeg: " + av_error_text(rc) + ")");

    const AVCodec* decoder = nullptr;
    stream_index_ = av_find_best_stream(format_.get(), AVMEDIA_TYPE_AUDIO, -1, -1, &decoder, 0);
    if (stream_index_ == AVERROR_STREAM_NOT_FOUND) fail(path, "has no audio stream");
    if (stream_index_ == AVERROR_DECODER_NOT_FOUND || (stream_index_ >= 0 && !decoder)) {
      // Asked again without wanting a decoder, only to name the codec in the message.
      const int any = av_find_best_stream(format_.get(), AVMEDIA_TYPE_AUDIO, -1, -1, nullptr, 0);
      const char* codec_name = any >= 0 ? avcodec_get_name(format_->streams[any]->codecpar->codec_id) : "unknown";
      fail(path, std::string("no decoder for its audio codec (") + codec_name + ")");
    }
    if (stream_index_ < 0) fail(path, "cannot choose an audio stream (" + av_error_text(stream_index_) + ")");
    AVStream* stream = format_->streams[stream_index_];
    // Only the chosen stream is demuxed in full; video packets are not even read into memory.
    for (unsigned i = 0; i < format_->nb_streams; ++i) {
      if (static_cast<int>(i) != stream_index_) format_->streams[i]->discard = AVDISCARD_ALL;
    }

    codec_.reset(avcodec_alloc_context3(decoder));
    if (!codec_) fail(path, "out of memory for the decoder");
    rc = avcodec_parameters_to_context(codec_.get(), stream->codecpar);
    if (rc >= 0) {
      codec_->pkt_timebase = stream->time_base;
      rc = avcodec_open2(codec_.get(), decoder, nullptr);
    }
    if (rc < 0) fail(path, std::string("cannot open the ") + decoder->name + " decoder (" + av_error_text(rc) + ")");
    decoder_name_ = decoder->name;
    if (stream->duration > 0 && codec_->sample_rate > 0)
      announced_frames_ = av_rescale_q(stream->duration, stream->time_base, AVRational{1, codec_->sample_rate});

    packet_.reset(av_packet_alloc());
    frame_.reset(av_frame_alloc());
    if (!packet_ || !frame_) fail(path, "out of memory for decoding");
    if (!next(first)) fail(path, "contains no audio samples");
  }

  bool next(std::vector<float>& block) override {
    block.clear();
    while (!finished_) {
      drain(block);
      // The decoder's delayed frames came out with the drain that followed the flush.
      if (flushed_) finished_ = true;
      if (!block.empty()) break;
      if (!finished_) read_and_send(block);
    }
    sample_rate_ = converter_.sample_rate();
    channels_ = converter_.channels();
    return !block.empty();
  }

private:
  // Whatever frames the decoder has ready, appended to `block`.
  void drain(std::vector<float>& block) {
    for (;;) {
      const int got = avcodec_receive_frame(codec_.get(), frame_.get());
      if (got == AVERROR(EAGAIN) || got == AVERROR_EOF) return;
      // A frame the decoder cannot reconstruct is skipped, as the ffmpeg tool does; any
      // frames still queued behind it come out on the next call.
      if (got == AVERROR_INVALIDDATA) return;
      if (got < 0) fail(path_, "cannot decode its " + decoder_name_ + " audio (" + av_error_text(got) + ")");
      converter_.append(path_, *frame_, block);
      av_frame_unref(frame_.get());
    }
  }

  // The next packet of the stream to the decoder; at the end, the flush.
  void read_and_send(std::vector<float>& block) {
    const int rc = av_read_frame(format_.get(), packet_.get());
    // Damaged container data ends the stream the way truncation does: keep what came before.
    if (rc == AVERROR_EOF || rc == AVERROR_INVALIDDATA) {
      avcodec_send_packet(codec_.get(), nullptr);  // flush: the decoder's delayed frames
      flushed_ = true;
      return;
    }
    if (rc < 0) fail(path_, "read error (" + av_error_text(rc) + ")");
    if (packet_->stream_index == stream_index_) {
      int sent = avcodec_send_packet(codec_.get(), packet_.get());
      if (sent == AVERROR(EAGAIN)) {  // its output queue is full: empty it, then resend
        drain(block);
        sent = avcodec_send_packet(codec_.get(), packet_.get());
      }
      // A packet the decoder rejects as damaged is skipped, as the ffmpeg tool does.
      if (sent < 0 && sent != AVERROR_INVALIDDATA) {
        av_packet_unref(packet_.get());
        fail(path_, "cannot decode its " + decoder_name_ + " audio (" + av_error_text(sent) + ")");
      }
    }
    av_packet_unref(packet_.get());
  }

  fs::path path_;
  FormatPtr format_;
  CodecPtr codec_;
  PacketPtr packet_;
  FramePtr frame_;
  FloatConverter converter_;
  int stream_index_ = -1;
  std::string decoder_name_;
  bool flushed_ = false;
  bool finished_ = false;
};

// ---- the reader: the right decoder, every block checked ----

// A file's decoded blocks in order, each checked against the limits and for damaged
// samples (decode.h). Which decoder reads the file is decided as decode.h says.
class CheckedReader {
public:
  explicit CheckedReader(const fs::path& path) : path_(path) {
    configure_libav();
    const std::string magic = check_file_and_read_magic(path);
    if (!is_sndfile_container(magic)) {
      decoder_ = std::make_unique<FfmpegDecoder>(path, magic, first_);
      return;
    }
    try {
      decoder_ = std::make_unique<SndfileDecoder>(path, first_);
    } catch (const SndfileCannotDecode& sndfile_error) {
      // A container libsndfile knows carrying a codec it does not (MP3 in WAV, Speex in
      // Ogg), or a stream it gives up on: FFmpeg may still read it. If not, the libsndfile
      // message says what is wrong.
      sndfile_message_ = sndfile_error.what();
      try {
        decoder_ = std::make_unique<FfmpegDecoder>(path, magic, first_);
      } catch (const InputError&) {
        throw InputError(sndfile_message_);
      }
    }
  }

  int sample_rate() const { return decoder_->sample_rate(); }
  int channels() const { return decoder_->channels(); }
  std::int64_t announced_frames() const { return decoder_->announced_frames(); }
  std::int64_t samples_read() const { return samples_; }

  // Replaces `block` with the next samples (interleaved, whole frames); false at the end.
  bool next(std::vector<float>& block) {
    if (have_first_) {
      block.swap(first_);
      first_ = {};
      have_first_ = false;
    } else if (!decode(block)) {
      return false;
    }
    check_length(path_, samples_ + static_cast<std::int64_t>(block.size()), sample_rate(), channels());
    check_samples(path_, block, samples_, sample_rate(), channels());
    samples_ += static_cast<std::int64_t>(block.size());
    return true;
  }

private:
  bool decode(std::vector<float>& block) {
    if (sndfile_message_.empty()) return decoder_->next(block);
    try {
      return decoder_->next(block);
    } catch (const InputError&) {  // FFmpeg's second try failed after all
      throw InputError(sndfile_message_);
    }
  }

  fs::path path_;
  std::unique_ptr<BlockDecoder> decoder_;
  std::vector<float> first_;
  bool have_first_ = true;
  std::string sndfile_message_;  // set when FFmpeg reads a file libsndfile could not
  std::int64_t samples_ = 0;
};

// Reserves room for the frames a header announces. That count is only a hint, and a
// damaged header may announce anything (a 122-byte WAV claimed 46 channels at 2 GHz, a
// reservation of 2 GB), so the reservation stops at kReserveSamples (64 MiB of floats,
// 5.8 minutes of 48 kHz stereo); longer audio grows the vector as it decodes.
void reserve_announced(std::vector<float>& samples, std::int64_t frames, int channels) {
  constexpr std::int64_t kReserveSamples = std::int64_t{1} << 24;
  if (frames <= 0 || channels <= 0) return;
  samples.reserve(static_cast<std::size_t>(std::min(frames, kReserveSamples / channels) * channels));
}

// A stream of an AudioFile: the file decoded again, which must give the frames the first
// pass counted.
class FileStream final : public AudioStream {
public:
  FileStream(const fs::path& path, const AudioInfo& info) : path_(path), reader_(path), frames_(info.frames) {
    if (reader_.sample_rate() != info.sample_rate || reader_.channels() != info.channels) changed();
  }

  std::int64_t read(float* dst, std::int64_t count) override {
    const auto channels = static_cast<std::size_t>(reader_.channels());
    std::int64_t done = 0;
    while (done < count) {
      if (offset_ == block_.size()) {
        offset_ = 0;
        if (!reader_.next(block_)) {
          block_.clear();
          break;
        }
      }
      const auto take = std::min<std::size_t>((block_.size() - offset_) / channels, static_cast<std::size_t>(count - done));
      std::memcpy(dst + static_cast<std::size_t>(done) * channels, block_.data() + offset_, take * channels * sizeof(float));
      offset_ += take * channels;
      done += static_cast<std::int64_t>(take);
    }
    delivered_ += done;
    if (delivered_ > frames_ || (done < count && delivered_ < frames_)) changed();
    return done;
  }

private:
  [[noreturn]] void changed() const {
    fail(path_, "changed while it was being read: it no longer decodes to the " + std::to_string(frames_) +
                    " frames it had a moment ago");
  }

  fs::path path_;
  CheckedReader reader_;
  std::int64_t frames_;
  std::vector<float> block_;
  std::size_t offset_ = 0;
  std::int64_t delivered_ = 0;
};

}  // namespace

void configure_libav() {
  static std::once_flag once;
  std::call_once(once, [] {
    av_log_set_level(AV_LOG_QUIET);
    av_max_alloc(kLibavMaxAlloc);
  });
}

AudioClip decode_audio(const fs::path& path) {
  CheckedReader reader(path);
  AudioClip clip;
  clip.source = path.string();
  clip.sample_rate = reader.sample_rate();
  clip.channels = reader.channels();
  reserve_announced(clip.samples, reader.announced_frames(), clip.channels);
  std::vector<float> block;
  while (reader.next(block)) clip.samples.insert(clip.samples.end(), block.begin(), block.end());
  return clip;
}

AudioFile::AudioFile(const fs::path& path) : path_(path) {
  CheckedReader reader(path);
  std::vector<float> block;
  while (reader.next(block)) {
  }
  info_ = {{path.string(), reader.sample_rate(), reader.channels()}, reader.samples_read() / reader.channels()};
}

std::unique_ptr<AudioStream> AudioFile::open() const { return std::make_unique<FileStream>(path_, info_); }

}  // namespace voiceface
