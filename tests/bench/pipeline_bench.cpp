// Render + encode speed of the real pipeline: a real RAVDESS take (its OpenFace track
// retimed to 30 fps, its 48 kHz audio) drawn by FaceRenderer (or the compare layout, two
// tracks) and encoded by Mp4Writer (x264 veryfast, crf 20, all cores; AAC), as `render`
// and `compare` do. Counter "fps" is video frames per wall second; "render_fps" is the
// drawing alone, so the encoder's share can be read off.
//   build/tests/bench/pipeline_bench [--benchmark_filter=Compare]
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "bench_data.h"
#include "audio/decode.h"
#include "mux/mp4_writer.h"
#include "render/compare_layout.h"
#include "render/face_renderer.h"
#include "track/openface_csv.h"
#include "track/retime.h"

namespace {

using namespace voiceface;
namespace fs = std::filesystem;

using bench::ravdess_dir;

// MANIFEST.csv's first two takes: the audio of the first, and both tracks retimed to it.
struct Take {
  AudioClip audio;
  AuTrack track, other_track;
  std::int64_t frames = 0;
};

const Take& take() {
  static const Take loaded = [] {
    std::ifstream manifest(ravdess_dir() / "MANIFEST.csv");
    std::string line;
    std::getline(manifest, line);  // header
    std::vector<std::pair<std::string, std::string>> rows;
    while (rows.size() < 2 && std::getline(manifest, line)) {
      const auto comma = line.find(','), second = line.find(',', comma + 1);
      rows.emplace_back(line.substr(0, comma), line.substr(comma + 1, second - comma - 1));
    }
    Take t;
    t.audio = decode_audio(ravdess_dir() / rows.at(0).first);
    const FrameRate rate{30, 1};
    t.frames = rate.frames_covering(t.audio.duration_seconds());
    t.track = retime(read_openface_csv(ravdess_dir() / rows.at(0).second), rate, t.frames);
    t.other_track = retime(read_openface_csv(ravdess_dir() / rows.at(1).second), rate, t.frames);
    return t;
  }();
  return loaded;
}

fs::path scratch_mp4() { return fs::temp_directory_path() / ("voiceface-bench-" + std::to_string(::getpid()) + ".mp4"); }

mux::VideoSettings settings_for(cv::Size size) {
  mux::VideoSettings settings;
  settings.width = size.width;
  settings.height = size.height;
  return settings;  // 30 fps, crf 20, veryfast, threads 0: render's defaults
}

// Draws every frame of the take with `draw(n)` and, when `encode`, writes the MP4.
template <typename Draw>
void run(benchmark::State& state, cv::Size size, bool encode, Draw&& draw) {
  const Take& t = take();
  const fs::path out = scratch_mp4();
  for (auto _ : state) {
    if (encode) {
      mux::Mp4Writer writer(out, settings_for(size), t.audio);
      for (std::int64_t n = 0; n < t.frames; ++n) {
        const cv::Mat& frame = draw(n);
        writer.write_frame(frame.data, frame.step);
      }
      writer.finish();
    } else {
      for (std::int64_t n = 0; n < t.frames; ++n) benchmark::DoNotOptimize(draw(n).data);
    }
  }
  std::error_code ec;
  fs::remove(out, ec);
  const auto frames = static_cast<double>(t.frames * static_cast<std::int64_t>(state.iterations()));
  state.counters[encode ? "fps" : "render_fps"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
  state.SetLabel(std::to_string(size.width) + "x" + std::to_string(size.height) + ", " + std::to_string(t.frames) +
                 " frames");
}

void BM_Face(benchmark::State& state) {
  const cv::Size size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  render::FaceRenderer renderer(size, render::builtin_style("friendly"));
  run(state, size, state.range(2) != 0, [&](std::int64_t n) -> const cv::Mat& { return renderer.render(take().track, n); });
}

void BM_Compare(benchmark::State& state) {
  const cv::Size size(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  render::CompareRenderer renderer(size, {{"OpenFace", take().track}, {"Other", take().other_track}},
                                   render::builtin_style("friendly"));
  run(state, size, state.range(2) != 0, [&](std::int64_t n) -> const cv::Mat& { return renderer.render(n); });
}

// {width, height, encode}
BENCHMARK(BM_Face)->ArgNames({"w", "h", "encode"})
    ->Args({512, 512, 1})->Args({1280, 720, 1})->Args({512, 512, 0})->Args({1280, 720, 0})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);
BENCHMARK(BM_Compare)->ArgNames({"w", "h", "encode"})
    ->Args({1280, 720, 1})->Args({1280, 720, 0})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
