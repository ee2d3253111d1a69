#include "mux/mp4_writer.h"

#include <algorithm>
#include <array>
#include <cstdarg>
#include <limits>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "common/error.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/audio_fifo.h>
#include <libavutil/channel_layout.h>
#include <libavutil/opt.h>
#include <libswresample/swresample.h>
#include <libswscale/swscale.h>
}

namespace voiceface::mux {
namespace {

// ---- RAII for every libav handle ----
struct FormatContextFree {
  void operator()(AVFormatContext* oc) const {
    if (oc->pb && !(oc->oformat->flags & AVFMT_NOFILE)) avio_closep(&oc->pb);
    avformat_free_context(oc);
  }
};
struct CodecContextFree {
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
struct SwsFree {
  void operator()(SwsContext* s) const { sws_freeContext(s); }
};
struct FifoFree {
  void operator()(AVAudioFifo* f) const { av_audio_fifo_free(f); }
};
// avformat_write_header takes AVDictionary** and may replace the dictionary, so this one
// owns the pointer in place rather than through unique_ptr.
struct Dictionary {
  AVDictionary* dict = nullptr;
  Dictionary() = default;
  Dictionary(const Dictionary&) = delete;
  Dictionary& operator=(const Dictionary&) = delete;
  ~Dictionary() { av_dict_free(&dict); }
};
using FormatContextPtr = std::unique_ptr<AVFormatContext, FormatContextFree>;
using CodecContextPtr = std::unique_ptr<AVCodecContext, CodecContextFree>;
using FramePtr = std::unique_ptr<AVFrame, FrameFree>;
using PacketPtr = std::unique_ptr<AVPacket, PacketFree>;
using SwrPtr = std::unique_ptr<SwrContext, SwrFree>;
using SwsPtr = std::unique_ptr<SwsContext, SwsFree>;
using FifoPtr = std::unique_ptr<AVAudioFifo, FifoFree>;

// ---- logging: libraries print nothing ----
// libav (and libx264, which logs through av_log) would otherwise write to stderr. We keep
// the last error-level line of this thread instead, so that an exception can say what
// libav complained about (e.g. which option x264 rejected).
thread_local std::string t_last_libav_error;

void capture_libav_log(void* avcl, int level, const char* fmt, va_list args) {
  if (level > AV_LOG_ERROR) return;
  std::array<char, 1024> line{};
  int print_prefix = 0;  // libav's prefix carries a pointer; we name the component ourselves
  va_list copy;
  va_copy(copy, args);
  av_log_format_line2(avcl, level, fmt, copy, line.data(), static_cast<int>(line.size()), &print_prefix);
  va_end(copy);
  std::string text(line.data());
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.pop_back();
  if (text.empty()) return;
  const AVClass* component = avcl ? *static_cast<const AVClass* const*>(avcl) : nullptr;
  if (component && component->item_name) text = std::string(component->item_name(avcl)) + ": " + text;
  t_last_libav_error = std::move(text);
}

void silence_libav() {
  static std::once_flag once;
  std::call_once(once, [] { av_log_set_callback(capture_libav_log); });
}

// Called as each public operation starts, so that a complaint left over from earlier work
// on this thread is not blamed on the next failure.
void forget_libav_errors() { t_last_libav_error.clear(); }

// "<av_strerror text>" plus libav's own last complaint when it logged one.
std::string av_error_text(int code) {
  std::array<char, AV_ERROR_MAX_STRING_SIZE> buf{};
  av_strerror(code, buf.data(), buf.size());
  std::string text(buf.data());
  if (!t_last_libav_error.empty()) {
    text += " (" + t_last_libav_error + ")";
    t_last_libav_error.clear();
  }
  return text;
}

// x264's preset names (x264.h x264_preset_names): checked here so that a typo is the
// user's error (UsageError), not an encoder failure found after the file was created.
constexpr std::array<const char*, 10> kX264Presets = {"ultrafast", "superfast", "veryfast", "faster", "fast",
                                                      "medium",    "slow",      "slower",   "veryslow", "placebo"};

// VP9's speed for each x264 preset name (libvpx's cpu-used: higher is faster), and whether
// it needs the realtime deadline to get there. The fast presets use realtime mode: at
// veryfast (the default) it encodes a talking face about four times as fast as the good
// mode's fastest speed, for files about a third larger.
struct Vp9Speed {
  int cpu_used;
  bool realtime;
};
Vp9Speed vp9_speed_for(const std::string& preset) {
  static const std::array<Vp9Speed, 10> speeds = {{{8, true}, {7, true}, {6, true}, {5, true}, {5, false},
                                                   {4, false}, {3, false}, {2, false}, {1, false}, {0, false}}};
  for (std::size_t i = 0; i < kX264Presets.size(); ++i)
    if (preset == kX264Presets[i]) return speeds[i];
  return speeds[2];
}

// PCM has no frame size of its own: this many samples per packet.
constexpr int kPcmFrameSamples = 1024;

// Source samples handed to the resampler at a time; small enough that the FIFO never
// holds more than a few AAC frames.
constexpr int kResampleChunk = 4096;

const AVCodec* find_encoder(const char* name) {
  const AVCodec* codec = avcodec_find_encoder_by_name(name);
  if (!codec) throw std::runtime_error(std::string("this FFmpeg build has no ") + name + " encoder");
  return codec;
}

// The edit lists that hide x264's B-frame delay and AAC's 1024 priming samples (so both
// streams start at 0) give each track's duration in the movie timescale, 1000 per second
// by default: the audio's would be cut to the millisecond, up to 1 ms short of the
// sound, and then the video no longer ends within one frame of the audio. A timescale
// that both a frame (den/num s) and a sample (1/rate s) divide keeps every duration exact.
std::int64_t movie_timescale(FrameRate fps, int audio_rate) {
  const std::int64_t frames_per = fps.num / std::gcd(fps.num, fps.den);  // reduced numerator
  const std::int64_t exact = std::lcm(frames_per, std::int64_t{audio_rate});
  // The option is an int; past that keep the audio exact (the video then within 1/rate).
  return exact <= std::numeric_limits<int>::max() ? exact : audio_rate;
}

// What each container is made of.
struct Recipe {
  const char* muxer;
  const char* video_encoder;
  const char* video_name;  // for messages
  const char* audio_encoder;
  const char* audio_name;
  AVSampleFormat sample_format;
};
Recipe recipe_for(Container container) {
  switch (container) {
    case Container::mov: return {"mov", "prores_ks", "ProRes", "pcm_s16le", "PCM", AV_SAMPLE_FMT_S16};
    case Container::webm: return {"webm", "libvpx-vp9", "VP9", "libopus", "Opus", AV_SAMPLE_FMT_FLT};
    default: return {"mp4", "libx264", "H.264", "aac", "AAC", AV_SAMPLE_FMT_FLTP};  // the native encoder's only format
  }
}

AVPixelFormat pixel_format_for(Container container, bool alpha) {
  switch (container) {
    case Container::mov: return alpha ? AV_PIX_FMT_YUVA444P10LE : AV_PIX_FMT_YUV444P10LE;
    case Container::webm: return alpha ? AV_PIX_FMT_YUVA420P : AV_PIX_FMT_YUV420P;
    default: return AV_PIX_FMT_YUV420P;
  }
}

}  // namespace

struct VideoWriter::State {
  std::filesystem::path path;
  std::string path_text;
  VideoSettings video;
  Recipe recipe{};
  AudioInfo audio;                      // what the source says of itself
  std::unique_ptr<ClipSource> clip;     // the source, when the writer was given a clip
  std::unique_ptr<AudioStream> sound;   // the source's frames, read as the video goes by
  std::vector<float> block;             // the frames handed to the resampler next

  FormatContextPtr format;
  PacketPtr packet;

  CodecContextPtr video_codec;
  AVStream* video_stream = nullptr;  // owned by `format`
  SwsPtr to_yuv;
  FramePtr yuv_frame;
  std::int64_t frames_written = 0;
  std::int64_t frames_needed = 0;

  CodecContextPtr audio_codec;
  AVStream* audio_stream = nullptr;  // owned by `format`
  SwrPtr resampler;
  FifoPtr fifo;
  FramePtr audio_frame;
  std::vector<std::vector<std::uint8_t>> converted;  // resampler output: a buffer per plane
  int audio_frame_size = 0;                // samples per encoded audio frame
  int channels = 0;                        // encoded: the clip's, or 1 when it is mixed down
  std::vector<float> mono;                 // the mixed-down chunk, when the clip is mixed down
  std::int64_t next_source_frame = 0;      // next clip frame to hand to the resampler
  bool resampler_drained = false;
  bool audio_done = false;                 // the last (short or empty) AAC frame was sent
  std::int64_t next_audio_pts = 0;         // in samples at the AAC rate

  bool finished = false;
  bool broken = false;  // an encode or write failed: the file cannot be completed

  std::string message(const std::string& problem) const { return file_message(path_text, problem); }

  void check_usable(const char* call) const {
    if (finished) throw std::logic_error(message(std::string(call) + " after finish()"));
    if (broken) throw std::logic_error(message(std::string(call) + " after an earlier failure"));
  }

  // Sends one frame (nullptr: drain) and muxes every packet the encoder gives back.
  void encode(AVCodecContext* codec, AVStream* stream, const AVFrame* frame, const char* what) {
    int ret = avcodec_send_frame(codec, frame);
    if (ret < 0) throw std::runtime_error(message(std::string(what) + " encoder rejected a frame: " + av_error_text(ret)));
    for (;;) {
      ret = avcodec_receive_packet(codec, packet.get());
      if (ret == AVERROR(EAGAIN) || ret == AVERROR_EOF) return;
      if (ret < 0) throw std::runtime_error(message(std::string(what) + " encoder failed: " + av_error_text(ret)));
      // The video encoders leave the duration unset; every frame lasts exactly one tick of
      // 1/fps, and the last one's duration is what makes the video track end at N/fps.
      if (codec == video_codec.get() && packet->duration == 0) packet->duration = 1;
      // Opus's first packet starts `initial_padding` samples early (the priming the decoder
      // drops). Matroska stores block times with that delay included and says how much it
      // is (CodecDelay), so a demuxer subtracts it: the block times here count from the
      // first priming sample, and the first real sample plays at 0 with frame 0.
      if (codec == audio_codec.get() && video.container == Container::webm) {
        packet->pts += codec->initial_padding;
        packet->dts += codec->initial_padding;
      }
      av_packet_rescale_ts(packet.get(), codec->time_base, stream->time_base);  // read per packet: the muxer sets it
      packet->stream_index = stream->index;
      ret = av_interleaved_write_frame(format.get(), packet.get());  // takes the packet's data
      if (ret < 0) throw OutputError(message("cannot write: " + av_error_text(ret)));
    }
  }

  // Tops the FIFO up to `wanted` samples (at the AAC rate) from the clip, converting to
  // planar float and resampling when the rates differ.
  void fill_fifo(int wanted) {
    while (av_audio_fifo_size(fifo.get()) < wanted && !resampler_drained) {
      const std::int64_t left = audio.frames - next_source_frame;
      const int in_count = static_cast<int>(std::min<std::int64_t>(left, kResampleChunk));
      const int capacity = swr_get_out_samples(resampler.get(), in_count);
      if (capacity < 0) throw std::runtime_error(message("audio resampler failed: " + av_error_text(capacity)));
      std::array<std::uint8_t*, AV_NUM_DATA_POINTERS> out{};
      const bool planar = av_sample_fmt_is_planar(recipe.sample_format);
      const std::size_t bytes = static_cast<std::size_t>(std::max(capacity, 1)) *
                                static_cast<std::size_t>(av_get_bytes_per_sample(recipe.sample_format) * (planar ? 1 : channels));
      for (std::size_t plane = 0; plane < converted.size(); ++plane) {
        converted[plane].resize(bytes);
        out[plane] = converted[plane].data();
      }
      block.resize(static_cast<std::size_t>(std::max(in_count, 1)) * static_cast<std::size_t>(audio.channels));
      if (in_count > 0 && sound->read(block.data(), in_count) != in_count)
        throw InputError(file_message(audio.source, "the audio ended before the " + std::to_string(audio.frames) +
                                                        " frames its source announced"));
      const float* source = block.data();
      if (channels != audio.channels) {  // mixed down: the mean of the channels, as the analysis hears it
        mono.resize(static_cast<std::size_t>(std::max(in_count, 1)));
        downmix(source, static_cast<std::size_t>(in_count), static_cast<std::size_t>(audio.channels), mono.data());
        source = mono.data();
      }
      const auto* in = reinterpret_cast<const std::uint8_t*>(source);
      // in_count == 0 flushes the samples the resampler's filter still holds.
      const int got = swr_convert(resampler.get(), out.data(), std::max(capacity, 1), in_count > 0 ? &in : nullptr, in_count);
      if (got < 0) throw std::runtime_error(message("audio resampler failed: " + av_error_text(got)));
      next_source_frame += in_count;
      if (in_count == 0 && got == 0) resampler_drained = true;
      if (got > 0 && av_audio_fifo_write(fifo.get(), reinterpret_cast<void**>(out.data()), got) < got)
        throw std::runtime_error(message("out of memory buffering audio"));
    }
  }

  // Encodes audio frames until the audio reaches `limit_pts` samples (or runs out). Every
  // frame holds exactly audio_frame_size samples; only the last one is short.
  void encode_audio_until(std::int64_t limit_pts) {
    const int frame_size = audio_frame_size;
    while (!audio_done && next_audio_pts < limit_pts) {
      fill_fifo(frame_size);
      const int count = std::min(av_audio_fifo_size(fifo.get()), frame_size);
      if (count == 0) {
        audio_done = true;
        break;
      }
      audio_frame->nb_samples = frame_size;  // make_writable reallocates at this size
      int ret = av_frame_make_writable(audio_frame.get());
      if (ret < 0) throw std::runtime_error(message("out of memory for audio: " + av_error_text(ret)));
      audio_frame->nb_samples = count;
      if (av_audio_fifo_read(fifo.get(), reinterpret_cast<void**>(audio_frame->data), count) < count)
        throw std::runtime_error(message("audio buffer underrun"));
      audio_frame->pts = next_audio_pts;
      encode(audio_codec.get(), audio_stream, audio_frame.get(), recipe.audio_name);
      next_audio_pts += count;
      if (count < frame_size) audio_done = true;
    }
  }

  void open_video() {
    const AVCodec* codec = find_encoder(recipe.video_encoder);
    video_codec.reset(avcodec_alloc_context3(codec));
    if (!video_codec) throw std::bad_alloc();
    AVCodecContext* c = video_codec.get();
    const AVPixelFormat pixel_format = pixel_format_for(video.container, video.alpha);
    c->width = video.width;
    c->height = video.height;
    c->pix_fmt = pixel_format;
    c->sample_aspect_ratio = AVRational{1, 1};
    c->time_base = AVRational{video.fps.den, video.fps.num};
    c->framerate = AVRational{video.fps.num, video.fps.den};
    // 0 lets the encoder choose (x264: 1.5 threads per core, frame-parallel, plus
    // lookahead threads): on 2 cores that keeps both busy while the caller draws the next
    // frame. The AVCodecContext default is 1, so "auto" has to be asked for explicitly.
    c->thread_count = video.threads;
    // We convert with BT.709 coefficients into limited range; say so in the stream, so
    // players do not guess (they guess 601 for SD sizes and 709 for HD).
    c->color_range = AVCOL_RANGE_MPEG;
    c->colorspace = AVCOL_SPC_BT709;
    c->color_primaries = AVCOL_PRI_BT709;
    c->color_trc = AVCOL_TRC_BT709;
    if (format->oformat->flags & AVFMT_GLOBALHEADER) c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    switch (video.container) {
      case Container::mp4:
        av_opt_set(c->priv_data, "preset", video.preset.c_str(), 0);
        av_opt_set_double(c->priv_data, "crf", video.crf, 0);
        break;
      case Container::mov:
        // ProRes 4444 (with a 16-bit alpha plane when there is alpha), tagged as Apple's
        // own encoder does so that editors accept it without a second look.
        av_opt_set(c->priv_data, "profile", "4444", 0);
        av_opt_set(c->priv_data, "vendor", "apl0", 0);
        break;
      case Container::webm: {
        // Constant quality (CRF with no target bitrate); libvpx encodes the alpha plane
        // as a second stream that the WebM muxer stores beside each frame.
        const Vp9Speed speed = vp9_speed_for(video.preset);
        c->bit_rate = 0;
        av_opt_set_int(c->priv_data, "crf", video.crf, 0);
        av_opt_set(c->priv_data, "deadline", speed.realtime ? "realtime" : "good", 0);
        av_opt_set_int(c->priv_data, "cpu-used", speed.cpu_used, 0);
        av_opt_set_int(c->priv_data, "row-mt", 1, 0);
        break;
      }
    }
    int ret = avcodec_open2(c, codec, nullptr);
    if (ret < 0)
      throw std::runtime_error(message(std::string("cannot start the ") + recipe.video_name + " encoder: " + av_error_text(ret)));

    video_stream = avformat_new_stream(format.get(), nullptr);
    if (!video_stream) throw std::bad_alloc();
    video_stream->time_base = c->time_base;  // a hint; the muxer picks the final one
    video_stream->avg_frame_rate = c->framerate;
    ret = avcodec_parameters_from_context(video_stream->codecpar, c);
    if (ret < 0) throw std::runtime_error(message(std::string(recipe.video_name) + " stream parameters: " + av_error_text(ret)));

    const AVPixelFormat source = video.alpha ? AV_PIX_FMT_BGRA : AV_PIX_FMT_BGR24;
    to_yuv.reset(sws_getContext(video.width, video.height, source, video.width, video.height, pixel_format,
                                SWS_BILINEAR, nullptr, nullptr, nullptr));
    if (!to_yuv) throw std::runtime_error(message("cannot set up the RGB to YUV conversion"));
    // Same size, no SWS_ACCURATE_RND: swscale takes its direct BGR24 -> YUV420P path.
    sws_setColorspaceDetails(to_yuv.get(), sws_getCoefficients(SWS_CS_DEFAULT), 1,
                             sws_getCoefficients(SWS_CS_ITU709), 0, 0, 1 << 16, 1 << 16);

    yuv_frame.reset(av_frame_alloc());
    if (!yuv_frame) throw std::bad_alloc();
    yuv_frame->format = pixel_format;
    yuv_frame->width = video.width;
    yuv_frame->height = video.height;
    ret = av_frame_get_buffer(yuv_frame.get(), 0);
    if (ret < 0) throw std::runtime_error(message("out of memory for video frames: " + av_error_text(ret)));
  }

  void open_audio() {
    const AVCodec* codec = find_encoder(recipe.audio_encoder);
    audio_codec.reset(avcodec_alloc_context3(codec));
    if (!audio_codec) throw std::bad_alloc();
    AVCodecContext* c = audio_codec.get();
    const int rate = video.container == Container::mp4    ? aac_rate_for(audio.sample_rate)
                     : video.container == Container::webm ? 48000  // Opus's own rate
                                                           : audio.sample_rate;
    c->sample_fmt = recipe.sample_format;
    c->sample_rate = rate;
    c->time_base = AVRational{1, rate};
    // An MP4's AAC has layouts for up to 8 channels, and a WebM's Opus takes 1 to 8 without
    // a mapping family of its own (32 were refused, after all the work); a clip with more
    // is mixed down to mono. PCM carries any number.
    constexpr int kOpusMaxChannels = 8;
    channels = video.container == Container::mp4    ? aac_channels_for(audio.channels)
               : video.container == Container::webm ? (audio.channels <= kOpusMaxChannels ? audio.channels : 1)
                                                     : audio.channels;
    av_channel_layout_default(&c->ch_layout, channels);
    // Transparent for speech. AAC caps a channel at 6144 bits per 1024-sample frame, which
    // binds at low rates (48 kbit/s at 8 kHz); PCM has no bitrate to choose.
    const std::int64_t wanted = channels == 1 ? 96000 : 64000LL * channels;
    if (video.container == Container::mp4) c->bit_rate = std::min<std::int64_t>(wanted, 6144LL * rate / 1024 * channels);
    if (video.container == Container::webm) c->bit_rate = wanted;
    if (format->oformat->flags & AVFMT_GLOBALHEADER) c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    int ret = avcodec_open2(c, codec, nullptr);
    if (ret < 0)
      throw InputError(file_message(audio.source, std::string(recipe.audio_name) + " cannot encode " +
                                                       std::to_string(channels) + " channels at " +
                                                       std::to_string(rate) + " Hz: " + av_error_text(ret)));
    audio_frame_size = c->frame_size > 0 ? c->frame_size : kPcmFrameSamples;

    audio_stream = avformat_new_stream(format.get(), nullptr);
    if (!audio_stream) throw std::bad_alloc();
    audio_stream->time_base = c->time_base;
    ret = avcodec_parameters_from_context(audio_stream->codecpar, c);
    if (ret < 0) throw std::runtime_error(message(std::string(recipe.audio_name) + " stream parameters: " + av_error_text(ret)));

    // Interleaved float at the clip's rate -> the encoder's format at its rate. Used even
    // when the rates match, as the (cheap) format conversion.
    AVChannelLayout in_layout{};
    av_channel_layout_default(&in_layout, channels);
    SwrContext* swr = nullptr;
    ret = swr_alloc_set_opts2(&swr, &c->ch_layout, recipe.sample_format, rate, &in_layout, AV_SAMPLE_FMT_FLT,
                              audio.sample_rate, 0, nullptr);
    av_channel_layout_uninit(&in_layout);
    resampler.reset(swr);
    if (ret < 0 || (ret = swr_init(resampler.get())) < 0)
      throw std::runtime_error(message("cannot set up the audio resampler: " + av_error_text(ret)));
    converted.resize(av_sample_fmt_is_planar(recipe.sample_format) ? static_cast<std::size_t>(channels) : 1);

    fifo.reset(av_audio_fifo_alloc(recipe.sample_format, channels, 4 * audio_frame_size));
    if (!fifo) throw std::bad_alloc();

    audio_frame.reset(av_frame_alloc());
    if (!audio_frame) throw std::bad_alloc();
    audio_frame->format = recipe.sample_format;
    audio_frame->sample_rate = rate;
    audio_frame->nb_samples = audio_frame_size;
    ret = av_channel_layout_copy(&audio_frame->ch_layout, &c->ch_layout);
    if (ret >= 0) ret = av_frame_get_buffer(audio_frame.get(), 0);
    if (ret < 0) throw std::runtime_error(message("out of memory for audio frames: " + av_error_text(ret)));
  }
};

int VideoWriter::aac_channels_for(int source_channels) {
  if (source_channels <= 0)
    throw UsageError("audio channel count must be positive, not " + std::to_string(source_channels));
  const AVCodec* codec = find_encoder("aac");
  // The encoder lists the layouts it can carry (it takes the default layout of each of
  // their channel counts, which is what open_audio asks for).
  if (!codec->ch_layouts) return source_channels <= 8 ? source_channels : 1;
  for (const AVChannelLayout* l = codec->ch_layouts; l->nb_channels != 0; ++l)
    if (l->nb_channels == source_channels) return source_channels;
  return 1;
}

int VideoWriter::aac_rate_for(int source_rate) {
  if (source_rate <= 0) throw UsageError("audio sample rate must be positive, not " + std::to_string(source_rate));
  const AVCodec* codec = find_encoder("aac");
  std::vector<int> rates;
  for (const int* r = codec->supported_samplerates; r && *r; ++r) rates.push_back(*r);
  if (rates.empty() || std::find(rates.begin(), rates.end(), source_rate) != rates.end()) return source_rate;
  if (source_rate > 48000) return source_rate % 11025 == 0 ? 44100 : 48000;
  int best = 0;
  for (int r : rates)
    if (r > source_rate && r <= 48000 && (best == 0 || r < best)) best = r;
  return best;
}

VideoWriter::VideoWriter(const std::filesystem::path& path, const VideoSettings& video, const AudioClip& audio)
    : VideoWriter(path, video, nullptr, std::make_unique<ClipSource>(audio)) {}

VideoWriter::VideoWriter(const std::filesystem::path& path, const VideoSettings& video, const AudioSource& audio)
    : VideoWriter(path, video, &audio, nullptr) {}

VideoWriter::VideoWriter(const std::filesystem::path& path, const VideoSettings& video, const AudioSource* source,
                         std::unique_ptr<ClipSource> clip)
    : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.path = path;
  s.path_text = path.string();
  s.video = video;
  s.recipe = recipe_for(video.container);
  s.clip = std::move(clip);
  if (!source) source = s.clip.get();
  s.audio = source->info();
  const AudioInfo& audio = s.audio;

  if (video.width <= 0 || video.height <= 0 || video.width % 2 || video.height % 2)
    throw UsageError("frame size " + std::to_string(video.width) + "x" + std::to_string(video.height) +
                     " must be positive and even (4:2:0 video halves the colour planes)");
  if (video.width > 8192 || video.height > 8192)
    throw UsageError("frame size " + std::to_string(video.width) + "x" + std::to_string(video.height) +
                     " is larger than 8192 pixels on a side");
  if (video.fps.num <= 0 || video.fps.den <= 0) throw UsageError("frame rate must be positive");
  const int max_crf = video.container == Container::webm ? 63 : 51;
  if (video.container != Container::mov && (video.crf < 0 || video.crf > max_crf))
    throw UsageError("crf must be 0.." + std::to_string(max_crf) + " for " + to_string(video.container) + ", not " +
                     std::to_string(video.crf));
  if (video.alpha && !supports_alpha(video.container))
    throw UsageError("an MP4 (H.264) has no alpha channel: write mov (ProRes 4444) or webm (VP9) for transparency");
  if (video.threads < 0) throw UsageError("encoder threads must be 0 (automatic) or more");
  if (std::find_if(kX264Presets.begin(), kX264Presets.end(), [&](const char* p) { return video.preset == p; }) ==
      kX264Presets.end())
    throw UsageError("unknown x264 preset '" + video.preset + "' (want ultrafast ... veryslow)");
  if (audio.sample_rate <= 0 || audio.channels <= 0)
    throw UsageError(file_message(audio.source, "audio clip has no sample rate or no channels"));
  // The audio decoders already refuse silent-by-absence files; a video of zero frames
  // is not something any player accepts either.
  if (audio.frames == 0) throw InputError(file_message(audio.source, "no audio samples to put in a video"));

  silence_libav();
  forget_libav_errors();
  s.frames_needed = video.fps.frames_covering(audio.duration_seconds());

  AVFormatContext* raw = nullptr;
  int ret = avformat_alloc_output_context2(&raw, nullptr, s.recipe.muxer, s.path_text.c_str());
  s.format.reset(raw);
  if (ret < 0 || !raw)
    throw std::runtime_error(s.message("cannot set up the " + to_string(video.container) + " muxer: " + av_error_text(ret)));
  s.packet.reset(av_packet_alloc());
  if (!s.packet) throw std::bad_alloc();

  s.open_video();
  s.open_audio();
  s.sound = source->open();

  ret = avio_open(&s.format->pb, s.path_text.c_str(), AVIO_FLAG_WRITE);
  if (ret < 0) throw OutputError(s.message("cannot open for writing: " + av_error_text(ret)));

  Dictionary options;
  if (video.container == Container::webm) {
    // No timestamp is negative (see the Opus priming in encode()); should one be, failing
    // beats libavformat's default of shifting every stream, frame 0 included, later.
    s.format->avoid_negative_ts = AVFMT_AVOID_NEG_TS_DISABLED;
  } else {
    // The index (moov) goes in front of the media data, so playback and upload previews
    // start before the whole file has arrived. The muxer rewrites the file in the trailer.
    av_dict_set(&options.dict, "movflags", "+faststart", 0);
    av_dict_set_int(&options.dict, "movie_timescale", movie_timescale(video.fps, s.audio_codec->sample_rate), 0);
  }
  ret = avformat_write_header(s.format.get(), &options.dict);
  if (ret < 0) throw OutputError(s.message("cannot write the " + to_string(video.container) + " header: " + av_error_text(ret)));
}

VideoWriter::~VideoWriter() = default;

void VideoWriter::write_frame(const std::uint8_t* pixels, std::size_t stride_bytes) {
  State& s = *state_;
  s.check_usable("write_frame");
  forget_libav_errors();
  if (!pixels) throw std::invalid_argument(s.message("write_frame: no pixels"));
  const std::size_t pixel_bytes = s.video.alpha ? 4 : 3;
  if (stride_bytes < static_cast<std::size_t>(s.video.width) * pixel_bytes ||
      stride_bytes > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::invalid_argument(s.message("write_frame: row stride " + std::to_string(stride_bytes) +
                                          " is less than width x " + std::to_string(pixel_bytes)));
  try {
    int ret = av_frame_make_writable(s.yuv_frame.get());  // the encoder may still hold the last one
    if (ret < 0) throw std::runtime_error(s.message("out of memory for video: " + av_error_text(ret)));
    const int stride = static_cast<int>(stride_bytes);
    sws_scale(s.to_yuv.get(), &pixels, &stride, 0, s.video.height, s.yuv_frame->data, s.yuv_frame->linesize);
    s.yuv_frame->pts = s.frames_written;
    s.encode(s.video_codec.get(), s.video_stream, s.yuv_frame.get(), s.recipe.video_name);
    ++s.frames_written;
    // Keep the audio level with the video: everything up to the end of this frame.
    s.encode_audio_until(
        av_rescale_q(s.frames_written, s.video_codec->time_base, AVRational{1, s.audio_codec->sample_rate}));
  } catch (...) {
    s.broken = true;
    throw;
  }
}

void VideoWriter::finish() {
  State& s = *state_;
  s.check_usable("finish");
  forget_libav_errors();
  if (s.frames_written < s.frames_needed)
    throw std::logic_error(s.message("only " + std::to_string(s.frames_written) + " of the " +
                                     std::to_string(s.frames_needed) + " frames that cover the audio were written"));
  try {
    s.encode_audio_until(std::numeric_limits<std::int64_t>::max());
    s.encode(s.audio_codec.get(), s.audio_stream, nullptr, s.recipe.audio_name);
    s.encode(s.video_codec.get(), s.video_stream, nullptr, s.recipe.video_name);  // encoders hold back a lookahead
    int ret = av_write_trailer(s.format.get());
    if (ret < 0) throw OutputError(s.message("cannot finish the " + to_string(s.video.container) + " file: " + av_error_text(ret)));
    ret = avio_closep(&s.format->pb);
    if (ret < 0) throw OutputError(s.message("cannot close: " + av_error_text(ret)));
  } catch (...) {
    s.broken = true;
    throw;
  }
  s.finished = true;
}

std::int64_t VideoWriter::frames_written() const { return state_->frames_written; }
std::int64_t VideoWriter::frames_needed() const { return state_->frames_needed; }
int VideoWriter::audio_sample_rate() const { return state_->audio_codec->sample_rate; }

}  // namespace voiceface::mux
