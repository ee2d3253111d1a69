#include "audio/resample.h"

extern "C" {
#include <libavutil/channel_layout.h>
#include <libavutil/error.h>
#include <libavutil/opt.h>
#include <libswresample/swresample.h>
}

#include <algorithm>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "audio/decode.h"
#include "audio/libav_handles.h"

namespace voiceface {
namespace {

using libav::ResamplerPtr;

// Filter settings. 64 taps (at the lower rate; libswresample widens the filter by the
// ratio when it decimates) with a Kaiser window (beta 9, the default) and a cutoff at 91%
// of the lower Nyquist frequency put the transition band just below Nyquist. Measured for
// 48 -> 16 kHz: flat to 6 kHz, -0.9 dB at 7 kHz, -48 dB at 7.8 kHz, and tones above 8 kHz
// (which would fold back into the speech band) down by 90 dB or more.
constexpr int kFilterTaps = 64;
constexpr double kCutoff = 0.91;

ResamplerPtr make_resampler(int from_rate, int to_rate) {
  SwrContext* raw = nullptr;
  AVChannelLayout mono = AV_CHANNEL_LAYOUT_MONO;  // not const: FFmpeg 5.1 takes a non-const pointer
  int rc = swr_alloc_set_opts2(&raw, &mono, AV_SAMPLE_FMT_FLT, to_rate, &mono, AV_SAMPLE_FMT_FLT, from_rate, 0, nullptr);
  ResamplerPtr resampler(raw);
  if (rc >= 0) rc = av_opt_set_int(resampler.get(), "filter_size", kFilterTaps, 0);
  if (rc >= 0) rc = av_opt_set_double(resampler.get(), "cutoff", kCutoff, 0);
  // Exact rational phases: 44.1 -> 16 kHz uses its true 160/441 ratio, not a nearest
  // phase out of 1024, so no rounding jitter in time.
  if (rc >= 0) rc = av_opt_set_int(resampler.get(), "exact_rational", 1, 0);
  if (rc >= 0) rc = swr_init(resampler.get());
  if (rc < 0) {
    char text[AV_ERROR_MAX_STRING_SIZE] = {};
    av_strerror(rc, text, sizeof text);
    throw std::runtime_error("libswresample cannot resample " + std::to_string(from_rate) + " Hz to " +
                             std::to_string(to_rate) + " Hz: " + text);
  }
  return resampler;
}

// resample_mono in pieces: the input may come in blocks of any size; it reaches
// libswresample in kChunk-sample pieces from its start, as resample_mono has always fed
// it, and the output stops at exactly round(input_size * to_rate / from_rate) samples.
class MonoResampler {
public:
  MonoResampler(int from_rate, int to_rate, std::int64_t input_size) {
    if (from_rate <= 0 || to_rate <= 0) {
      throw std::invalid_argument("resample_mono: rates must be positive (got " + std::to_string(from_rate) + " -> " +
                                  std::to_string(to_rate) + ")");
    }
    output_size_ = (input_size * to_rate + from_rate / 2) / from_rate;  // round half up
    if (from_rate == to_rate || output_size_ == 0) return;  // a copy, or nothing
    configure_libav();
    resampler_ = make_resampler(from_rate, to_rate);
    pending_.reserve(static_cast<std::size_t>(kChunk));
  }

  std::int64_t output_size() const { return output_size_; }

  // Appends to `out` the output samples these input samples complete.
  void push(const float* input, std::int64_t count, std::vector<float>& out) {
    if (!resampler_) {
      emit(input, count, out);
      return;
    }
    while (count > 0) {
      const std::int64_t take = std::min<std::int64_t>(count, kChunk - static_cast<std::int64_t>(pending_.size()));
      pending_.insert(pending_.end(), input, input + take);
      input += take;
      count -= take;
      if (static_cast<std::int64_t>(pending_.size()) == kChunk) {
        convert(pending_.data(), static_cast<int>(kChunk), out);
        pending_.clear();
      }
    }
  }

  // After the last input: the rest of the output, up to output_size() in all.
  void finish(std::vector<float>& out) {
    if (resampler_) {
      if (!pending_.empty()) convert(pending_.data(), static_cast<int>(pending_.size()), out);
      pending_.clear();
      // Flush: the filter's look-ahead holds the last few output samples back until told
      // the input has ended.
      while (produced_ < output_size_ && convert(nullptr, 0, out) > 0) {
      }
    }
    // The flush may give a sample more or less than the exact length; the length is part
    // of the contract (frames line up with video frames), so trim or pad the very end.
    const std::int64_t missing = output_size_ - emitted_;
    if (missing > 0) out.insert(out.end(), static_cast<std::size_t>(missing), 0.0f);
    emitted_ = output_size_;
  }

private:
  // In chunks, so that libswresample's internal buffer stays small for long clips.
  static constexpr std::int64_t kChunk = 1 << 16;

  // What libswresample makes of `count` samples (nullptr: the flush); returns how many.
  int convert(const float* input, int count, std::vector<float>& out) {
    const int room = swr_get_out_samples(resampler_.get(), count);
    if (room < 0) throw std::runtime_error("libswresample: cannot size its output");
    converted_.resize(static_cast<std::size_t>(room));
    auto* out_bytes = reinterpret_cast<std::uint8_t*>(converted_.data());
    const auto* in_bytes = reinterpret_cast<const std::uint8_t*>(input);
    const int made = swr_convert(resampler_.get(), &out_bytes, room, input ? &in_bytes : nullptr, count);
    if (made < 0) throw std::runtime_error("libswresample: conversion failed");
    produced_ += made;
    emit(converted_.data(), made, out);
    return made;
  }

  // Appends output samples, none past output_size().
  void emit(const float* samples, std::int64_t count, std::vector<float>& out) {
    const std::int64_t keep = std::clamp<std::int64_t>(output_size_ - emitted_, 0, count);
    out.insert(out.end(), samples, samples + keep);
    emitted_ += keep;
  }

  ResamplerPtr resampler_;  // null when the rates are equal: a copy
  std::int64_t output_size_ = 0;
  std::int64_t produced_ = 0;  // what libswresample gave, the samples past the end included
  std::int64_t emitted_ = 0;
  std::vector<float> pending_, converted_;
};

}  // namespace

std::vector<float> resample_mono(const std::vector<float>& mono, int from_rate, int to_rate) {
  MonoResampler resampler(from_rate, to_rate, static_cast<std::int64_t>(mono.size()));
  std::vector<float> out;
  out.reserve(static_cast<std::size_t>(resampler.output_size()));
  resampler.push(mono.data(), static_cast<std::int64_t>(mono.size()), out);
  resampler.finish(out);
  return out;
}

std::vector<float> downmix_to_mono(const AudioClip& clip) {
  if (clip.channels <= 0) throw std::invalid_argument("downmix_to_mono: clip has no channels");
  const auto channels = static_cast<std::size_t>(clip.channels);
  std::vector<float> mono(clip.samples.size() / channels);
  downmix(clip.samples.data(), mono.size(), channels, mono.data());
  return mono;
}

struct AnalysisStream::State {
  std::unique_ptr<AudioStream> stream;
  std::size_t channels;
  std::int64_t frames_left;
  MonoResampler resampler;
  std::int64_t block_frames;
  std::vector<float> block, mono;
  bool done = false;

  State(const AudioSource& audio, std::int64_t frames_per_block)
      : channels(checked_channels(audio.info())),
        frames_left(audio.info().frames),
        resampler(checked_rate(audio.info()), AnalysisSignal::kSampleRate, audio.info().frames),
        block_frames(frames_per_block) {
    if (block_frames < 1) throw std::invalid_argument("AnalysisStream: blocks of at least one frame");
    stream = audio.open();
    block.resize(static_cast<std::size_t>(block_frames) * channels);
    mono.resize(static_cast<std::size_t>(block_frames));
  }
  static int checked_rate(const AudioInfo& info) {
    if (info.sample_rate <= 0) throw std::invalid_argument("to_analysis: clip has no sample rate");
    return info.sample_rate;
  }
  static std::size_t checked_channels(const AudioInfo& info) {
    checked_rate(info);
    if (info.channels <= 0) throw std::invalid_argument("downmix_to_mono: clip has no channels");
    return static_cast<std::size_t>(info.channels);
  }
};

AnalysisStream::AnalysisStream(const AudioSource& audio, std::int64_t block_frames)
    : state_(std::make_unique<State>(audio, block_frames)) {}
AnalysisStream::~AnalysisStream() = default;

std::int64_t AnalysisStream::size() const { return state_->resampler.output_size(); }

bool AnalysisStream::next(std::vector<float>& out) {
  State& s = *state_;
  if (s.done) return false;
  const std::int64_t want = std::min(s.frames_left, s.block_frames);
  const std::int64_t got = want > 0 ? s.stream->read(s.block.data(), want) : 0;
  s.frames_left -= got;
  if (got > 0) {
    downmix(s.block.data(), static_cast<std::size_t>(got), s.channels, s.mono.data());
    s.resampler.push(s.mono.data(), got, out);
  }
  if (got < want || s.frames_left == 0) {
    s.resampler.finish(out);
    s.done = true;
  }
  return true;
}

AnalysisSignal to_analysis(const AudioClip& clip) {
  const ClipSource source(clip);
  AnalysisStream stream(source);
  AnalysisSignal signal;
  signal.samples.reserve(static_cast<std::size_t>(stream.size()));
  while (stream.next(signal.samples)) {
  }
  return signal;
}

}  // namespace voiceface
