// How fast Mp4Writer encodes, in frames per second (items_per_second), at the default
// 512x512 and at 1280x720, for x264's automatic thread count and fixed counts. The frames
// are drawn before timing starts: this measures conversion + H.264 + AAC + muxing only.
//
//   build-*/tests/bench/bench_mp4_writer [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <string>
#include <unistd.h>
#include <vector>

#include "mux/mp4_writer.h"

namespace {

using voiceface::AudioClip;
using voiceface::FrameRate;
namespace mux = voiceface::mux;

constexpr double kSeconds = 4.0;  // one file per iteration
constexpr int kDistinctFrames = 60;

// A cartoon-like face: flat fills, anti-aliased edges, a mouth that opens and closes, a
// head that sways, as the renderer produces (the renderer itself lives in another stage).
std::vector<cv::Mat> cartoon_frames(int width, int height) {
  std::vector<cv::Mat> frames;
  const double s = std::min(width, height) / 512.0;
  constexpr int shift = 4;
  const auto P = [&](double x, double y) { return cv::Point(int(x * (1 << shift)), int(y * (1 << shift))); };
  const auto L = [&](double v) { return int(v * (1 << shift)); };
  for (int n = 0; n < kDistinctFrames; ++n) {
    cv::Mat img(height, width, CV_8UC3, cv::Scalar(235, 206, 180));
    const double t = n / 30.0;
    const double cx = width / 2.0 + 12 * s * std::sin(2 * M_PI * 0.5 * t), cy = height / 2.0;
    cv::ellipse(img, P(cx, cy), cv::Size(L(150 * s), L(185 * s)), 0, 0, 360, cv::Scalar(170, 200, 250), cv::FILLED,
                cv::LINE_AA, shift);
    for (double side : {-1.0, 1.0}) {
      cv::ellipse(img, P(cx + side * 55 * s, cy - 40 * s), cv::Size(L(22 * s), L(28 * s)), 0, 0, 360,
                  cv::Scalar(255, 255, 255), cv::FILLED, cv::LINE_AA, shift);
      cv::circle(img, P(cx + side * 55 * s, cy - 36 * s), L(11 * s), cv::Scalar(60, 40, 30), cv::FILLED, cv::LINE_AA,
                 shift);
    }
    const double open = 5 + 30 * std::abs(std::sin(2 * M_PI * 2.3 * t));
    cv::ellipse(img, P(cx, cy + 80 * s), cv::Size(L(50 * s), L(open * s)), 0, 0, 360, cv::Scalar(60, 50, 150),
                cv::FILLED, cv::LINE_AA, shift);
    frames.push_back(img);
  }
  return frames;
}

AudioClip speech_like_clip() {
  AudioClip clip;
  clip.source = "generated";
  clip.sample_rate = 48000;
  clip.channels = 1;
  const auto n = static_cast<std::size_t>(kSeconds * clip.sample_rate);
  clip.samples.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / clip.sample_rate;
    const double envelope = 0.5 + 0.5 * std::sin(2 * M_PI * 4 * t);  // syllable-rate
    clip.samples[i] = static_cast<float>(
        0.3 * envelope * (std::sin(2 * M_PI * 140 * t) + 0.5 * std::sin(2 * M_PI * 720 * t) + 0.25 * std::sin(2 * M_PI * 2400 * t)));
  }
  return clip;
}

void BM_Mp4Writer(benchmark::State& state) {
  mux::VideoSettings settings;
  settings.width = static_cast<int>(state.range(0));
  settings.height = static_cast<int>(state.range(1));
  settings.threads = static_cast<int>(state.range(2));
  const auto frames = cartoon_frames(settings.width, settings.height);
  const AudioClip clip = speech_like_clip();
  const auto path = std::filesystem::temp_directory_path() /
                    ("voiceface-bench-" + std::to_string(::getpid()) + ".mp4");
  std::int64_t written = 0;
  for (auto _ : state) {
    mux::Mp4Writer writer(path, settings, clip);
    for (std::int64_t n = 0; n < writer.frames_needed(); ++n) {
      const cv::Mat& frame = frames[static_cast<std::size_t>(n % kDistinctFrames)];
      writer.write_frame(frame.data, frame.step);
    }
    writer.finish();
    written += writer.frames_written();
    state.counters["MB"] = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
  }
  std::filesystem::remove(path);
  state.SetItemsProcessed(written);  // items_per_second = frames per second
}

// {width, height, x264 threads (0 = automatic)}
BENCHMARK(BM_Mp4Writer)
    ->ArgNames({"w", "h", "threads"})
    ->Args({512, 512, 0})
    ->Args({512, 512, 1})
    ->Args({512, 512, 2})
    ->Args({1280, 720, 0})
    ->Args({1280, 720, 1})
    ->Args({1280, 720, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
