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

}  // namespace

std::vector<float> resample_mono(const std::vector<float>& mono, int from_rate, int to_rate) {
  if (from_rate <= 0 || to_rate <= 0) {
    throw std::invalid_argument("resample_mono: rates must be positive (got " + std::to_string(from_rate) + " -> " +
                                std::to_string(to_rate) + ")");
  }
  if (from_rate == to_rate) return mono;
  const auto in_size = static_cast<std::int64_t>(mono.size());
  const std::int64_t out_size = (in_size * to_rate + from_rate / 2) / from_rate;  // round half up
  std::vector<float> out;
  if (out_size == 0) return out;

  configure_libav();
  const ResamplerPtr resampler = make_resampler(from_rate, to_rate);
  // In chunks, so that libswresample's internal buffer stays small for long clips.
  constexpr std::int64_t kChunk = 1 << 16;
  out.reserve(static_cast<std::size_t>(out_size) + 64);
  auto convert = [&](const float* input, int count) {
    const int room = swr_get_out_samples(resampler.get(), count);
    if (room < 0) throw std::runtime_error("libswresample: cannot size its output");
    const std::size_t old_size = out.size();
    out.resize(old_size + static_cast<std::size_t>(room));
    auto* out_bytes = reinterpret_cast<std::uint8_t*>(out.data() + old_size);
    const auto* in_bytes = reinterpret_cast<const std::uint8_t*>(input);
    const int made = swr_convert(resampler.get(), &out_bytes, room, input ? &in_bytes : nullptr, count);
    if (made < 0) throw std::runtime_error("libswresample: conversion failed");
    out.resize(old_size + static_cast<std::size_t>(made));
    return made;
  };
  for (std::int64_t at = 0; at < in_size; at += kChunk) {
    convert(mono.data() + at, static_cast<int>(std::min(kChunk, in_size - at)));
  }
  // Flush: the filter's look-ahead holds the last few output samples back until told
  // the input has ended.
  while (static_cast<std::int64_t>(out.size()) < out_size && convert(nullptr, 0) > 0) {
  }
  // The flush may give a sample more or less than the exact length; the length is part
  // of the contract (frames line up with video frames), so trim or pad the very end.
  out.resize(static_cast<std::size_t>(out_size), 0.0f);
  return out;
}

std::vector<float> downmix_to_mono(const AudioClip& clip) {
  if (clip.channels <= 0) throw std::invalid_argument("downmix_to_mono: clip has no channels");
  const auto channels = static_cast<std::size_t>(clip.channels);
  const std::size_t frames = clip.samples.size() / channels;
  if (channels == 1) return std::vector<float>(clip.samples.begin(), clip.samples.begin() + static_cast<std::ptrdiff_t>(frames));
  std::vector<float> mono(frames);
  const float scale = 1.0f / static_cast<float>(channels);
  for (std::size_t f = 0; f < frames; ++f) {
    const float* frame = clip.samples.data() + f * channels;
    float sum = 0.0f;
    for (std::size_t c = 0; c < channels; ++c) sum += frame[c];
    mono[f] = sum * scale;
  }
  return mono;
}

AnalysisSignal to_analysis(const AudioClip& clip) {
  if (clip.sample_rate <= 0) throw std::invalid_argument("to_analysis: clip has no sample rate");
  AnalysisSignal signal;
  signal.samples = resample_mono(downmix_to_mono(clip), clip.sample_rate, AnalysisSignal::kSampleRate);
  return signal;
}

}  // namespace voiceface
