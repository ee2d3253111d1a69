// Predict speed of each architecture: audio seconds per wall second with 2 threads (and 1,
// for comparison on a busy machine, where OpenMP threads that wait for each other lose), on a
// real 4 s RAVDESS take and on 60 s of takes joined end to end. The networks are randomly
// initialized: speed does not depend on the weights. Counter "audio_x" is the speed. Last,
// the built-in default model (the one `make` uses) on ONE HOUR of speech (the 60 s joined
// 60 times), with the process's peak memory ("max_rss_mb"): the long input the tests leave
// to a benchmark.
//   build/tests/bench/predict_bench [--benchmark_filter=cnn-lstm]
//   build/tests/bench/predict_bench --benchmark_filter=hour
#include <benchmark/benchmark.h>

#include <sys/resource.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "bench_data.h"
#include "audio/decode.h"
#include "model/predictor.h"

namespace {

using namespace voiceface;

using bench::ravdess_dir;

// The takes listed in MANIFEST.csv, decoded, in order.
std::vector<AudioClip> takes(std::size_t count) {
  std::ifstream manifest(ravdess_dir() / "MANIFEST.csv");
  std::string line;
  std::getline(manifest, line);
  std::vector<AudioClip> clips;
  while (clips.size() < count && std::getline(manifest, line))
    clips.push_back(decode_audio(ravdess_dir() / line.substr(0, line.find(','))));
  return clips;
}

const AudioClip& one_take() {
  static const AudioClip clip = takes(1).at(0);
  return clip;
}

const AudioClip& minute() {
  static const AudioClip clip = [] {
    AudioClip joined;
    joined.source = "60 s of RAVDESS takes";
    for (const AudioClip& take : takes(40)) {
      joined.sample_rate = take.sample_rate;
      joined.channels = take.channels;
      joined.samples.insert(joined.samples.end(), take.samples.begin(), take.samples.end());
      if (joined.duration_seconds() >= 60.0) break;
    }
    joined.samples.resize(static_cast<std::size_t>(60 * joined.sample_rate * joined.channels));
    return joined;
  }();
  return clip;
}

const AudioClip& hour() {
  static const AudioClip clip = [] {
    AudioClip joined = minute();
    joined.source = "one hour of RAVDESS takes";
    joined.samples.reserve(joined.samples.size() * 60);
    for (int i = 1; i < 60; ++i) joined.samples.insert(joined.samples.end(), minute().samples.begin(), minute().samples.end());
    return joined;
  }();
  return clip;
}

void predict_with(benchmark::State& state, const model::Model& m, const AudioClip& audio, int threads) {
  model::PredictOptions options;
  options.threads = threads;
  NullProgress quiet;
  for (auto _ : state) benchmark::DoNotOptimize(model::predict_track(m, audio, options, quiet));
  state.counters["audio_x"] =
      benchmark::Counter(audio.duration_seconds() * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["max_rss_mb"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
}

void predict(benchmark::State& state, model::Architecture arch, int window_ms, const AudioClip& (*clip)(), int threads) {
  model::ModelSpec spec;
  spec.arch = arch;
  spec.features.window_ms = window_ms;
  spec.aus = {"AU06", "AU12", "AU25", "AU26"};
  predict_with(state, model::make_model(spec), clip(), threads);
}

void predict_default_hour(benchmark::State& state) {
  const model::Model m = model::load_default_model();
  predict_with(state, m, hour(), 2);
}

void register_all() {
  for (const auto arch : model::all_architectures()) {
    for (const int window_ms : {520, 1040}) {
      for (const int threads : {2, 1}) {
        const std::string name = "predict/" + model::to_string(arch) + "/" + std::to_string(window_ms) + "/threads:" +
                                 std::to_string(threads);
        benchmark::RegisterBenchmark((name + "/take4s").c_str(), predict, arch, window_ms, &one_take, threads)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
        benchmark::RegisterBenchmark((name + "/concat60s").c_str(), predict, arch, window_ms, &minute, threads)
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime()
            ->Iterations(1);
      }
    }
  }
  benchmark::RegisterBenchmark("predict/default-model/threads:2/hour", predict_default_hour)
      ->Unit(benchmark::kSecond)
      ->UseRealTime()
      ->Iterations(1);
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
