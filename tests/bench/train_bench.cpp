// Training speed of every network: seconds per step and per epoch on one thread, against
// the network's arithmetic per step and this machine's sgemm throughput, measured in the
// same run. The trainer's own step (batch assembly from precomputed features, forward,
// the paper's loss terms, backward, Adam), on the training actors' takes (all but 17-20) of
// the data: the RAVDESS fixture by default, the full corpus with VOICEFACE_DATA (the
// paper's epoch: actors 01-16).
//   build/tests/bench/train_bench [STEPS [NETWORK]]  (default 12 timed steps a network;
//                                                    NETWORK: only names containing it)
//   VOICEFACE_DATA=../shared/data build/tests/bench/train_bench
//   VOICEFACE_TRAIN_TRACE=DIR ...  also writes DIR/NETWORK.trace.json: every operator of the
//                                  timed steps (libtorch's profiler; chrome://tracing, or
//                                  tests/bench/trace_summary.py for the time per operator)
// Columns: steps/epoch (the data's), s/step (median), s/epoch (= steps x s/step, without
// validation), GFLOP/step (forward + backward, counted from the layer shapes: see
// flops_per_step), GFLOP/s achieved, that as a share of sgemm's, and the epoch at sgemm's
// speed (the floor if every FLOP ran as fast as a large matrix product).
#include <dlfcn.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include <ATen/Parallel.h>
#include <torch/csrc/autograd/profiler_legacy.h>
#include <torch/torch.h>

#include "bench_data.h"
#include "common/progress.h"
#include "model/network.h"
#include "train/batch.h"
#include "train/dataset.h"
#include "train/losses.h"
#include "train/trainer.h"

namespace {

using namespace voiceface;
using Clock = std::chrono::steady_clock;
using model::Architecture;

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// The BLAS kernel family (OpenBLAS picks it from the CPU, or OPENBLAS_CORETYPE forces it).
std::string blas_core() {
  using CoreName = char* (*)();
  const auto core_name = reinterpret_cast<CoreName>(dlsym(RTLD_DEFAULT, "openblas_get_corename"));
  return core_name != nullptr ? core_name() : "not OpenBLAS";
}

// GFLOP/s of a square single-precision matrix product, and of the LSTM's per-step shape.
double sgemm_gflops(std::int64_t m, std::int64_t k, std::int64_t n) {
  const torch::Tensor a = torch::randn({m, k}), b = torch::randn({k, n});
  torch::mm(a, b);
  int reps = 0;
  const auto start = Clock::now();
  while (seconds_since(start) < 1.0) {
    torch::mm(a, b);
    ++reps;
  }
  return 2.0 * static_cast<double>(m * k * n) * reps / seconds_since(start) / 1e9;
}

// ---- arithmetic per step, from the layer shapes (model/network.cpp) ----------------------
// Multiply-adds count 2 FLOPs; the backward pass costs twice the forward (a gradient for
// the input and one for the weights of every product), so a step is 3x the forward. The
// elementwise work (activations, gates) is not counted: it is what runs below sgemm speed.
double formant_flops_per_frame(const std::vector<double>& channels) {
  double flops = 0, in = 1, width = 32;
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const double taps = i + 1 == channels.size() ? 2 : 3;
    width /= 2;
    flops += 2 * width * channels[i] * in * taps;
    in = channels[i];
  }
  return flops;
}
double lstm_flops(double steps, double input, double hidden) { return steps * 2 * 4 * hidden * (input + hidden); }
double head_flops(double in, double hidden, double outputs) { return 2 * (in * hidden + hidden * outputs); }

const std::vector<double> kKarras{72, 108, 162, 243, 256};
const std::vector<double> kNarrow{32, 48, 64, 64, 64};

// Forward FLOPs of a window network's batch: `frames` distinct audio frames through the
// frame stage, `windows` windows of `t` frames through the window stage.
double window_forward_flops(Architecture arch, double frames, double windows, double t, double aus) {
  switch (arch) {
    case Architecture::cnn: {
      double articulation = 0, width = t;
      while (width > 4) {
        width /= 2;
        articulation += 2 * width * 256 * 256 * 3;
      }
      articulation += 2 * 256 * 256 * 4;
      return frames * formant_flops_per_frame(kKarras) + windows * (articulation + head_flops(256, 150, aus));
    }
    case Architecture::lstm: return windows * (lstm_flops(t, 32, 256) + head_flops(256, 128, aus));
    case Architecture::cnn_lstm:
      return frames * (formant_flops_per_frame(kKarras) + 2 * (256 * 128 + 128 * 64 + 64)) +
             windows * (lstm_flops(t, 1, 256) + head_flops(256, 128, aus));
    case Architecture::cnn_bilstm:
      return frames * (formant_flops_per_frame(kNarrow) + 2 * 64 * 32) +
             windows * (2 * lstm_flops(t, 32, 128) + head_flops(256, 128, aus));
    case Architecture::cnn_bilstm_seq: break;
  }
  return 0;
}
// ... and of a sequence network's batch of `frames` audio frames (whole takes).
double sequence_forward_flops(double frames, double aus) {
  const double per_frame = formant_flops_per_frame(kNarrow) + 2 * 64 * 32 + 2 * 32 * 64 * 5 +
                           2 * lstm_flops(1, 64, 128) + 2 * lstm_flops(1, 256, 128) + head_flops(256, 128, aus);
  return frames * per_frame;
}

struct Network {
  Architecture arch;
  int window_ms;
  std::string name;
};

struct Row {
  std::string name;
  std::size_t steps_per_epoch = 0;
  double seconds_per_step = 0, gflop_per_step = 0;
};

Row bench_network(const Network& net, const train::Dataset& data, const std::vector<std::size_t>& train_takes,
                  const train::AuStatistics& stats, int timed_steps) {
  features::FeatureConfig config = data.features;
  config.window_ms = net.window_ms;
  torch::manual_seed(1);
  const auto network = model::make_network(model::ModelSpec{net.arch, config, data.aus});
  network->train();
  torch::optim::Adam optimizer(network->parameters(), torch::optim::AdamOptions(1e-3));
  train::RunningTermNormalizer normalizer;
  train::BatchAssembler assembler(data, config, stats.mean, stats.stddev);
  const double aus = static_cast<double>(data.aus.size());

  std::mt19937 rng(1);
  std::vector<train::FrameRef> pairs = train::epoch_pairs(data, train_takes, rng);
  std::shuffle(pairs.begin(), pairs.end(), rng);
  std::vector<std::size_t> takes = train_takes;
  std::shuffle(takes.begin(), takes.end(), rng);
  const bool sequences = network->reads_sequences();
  constexpr std::size_t kPairs = 32, kTakes = 4;  // the trainer's defaults (train/trainer.h)
  Row row{net.name};
  row.steps_per_epoch = sequences ? (takes.size() + kTakes - 1) / kTakes : (pairs.size() + kPairs - 1) / kPairs;

  std::vector<double> times, flops;
  const int warmup = 2;
  // The profiler records the timed steps only, and costs a little time per operator: the
  // seconds of a traced run are not the figures to quote.
  const char* trace_dir = std::getenv("VOICEFACE_TRAIN_TRACE");
  std::unique_ptr<torch::autograd::profiler::RecordProfile> trace;
  for (int s = 0; s < warmup + timed_steps; ++s) {
    if (s == warmup && trace_dir != nullptr) {
      std::string file_name = net.name + ".trace.json";
      std::replace(file_name.begin(), file_name.end(), ' ', '-');
      trace = std::make_unique<torch::autograd::profiler::RecordProfile>(std::string(trace_dir) + "/" + file_name);
    }
    const auto b = static_cast<std::size_t>(s) % row.steps_per_epoch;
    const auto start = Clock::now();
    optimizer.zero_grad();
    torch::Tensor predicted, targets;
    double forward = 0;
    if (sequences) {
      const std::size_t first = b * kTakes;
      const auto batch = assembler.assemble_takes(takes.data() + first, std::min(kTakes, takes.size() - first));
      predicted = train::BatchAssembler::predict(*network, batch);
      targets = batch.targets;
      forward = sequence_forward_flops(static_cast<double>(batch.frames.size(0)), aus);
    } else {
      const std::size_t first = b * kPairs;
      const auto batch = assembler.assemble_pairs(pairs.data() + first, std::min(kPairs, pairs.size() - first));
      predicted = train::BatchAssembler::predict(*network, batch);
      targets = batch.targets;
      forward = window_forward_flops(net.arch, static_cast<double>(batch.frames.size(0)),
                                     static_cast<double>(batch.windows),
                                     static_cast<double>(assembler.window_frames()), aus);
    }
    normalizer.combine(train::pair_loss_terms(predicted, targets)).backward();
    optimizer.step();
    if (s >= warmup) {
      times.push_back(seconds_since(start));
      flops.push_back(3 * forward);
    }
  }
  trace.reset();  // writes the trace
  row.seconds_per_step = median(times);
  row.gflop_per_step = std::accumulate(flops.begin(), flops.end(), 0.0) / static_cast<double>(flops.size()) / 1e9;
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  const int timed_steps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 12;
  const std::string only = argc > 2 ? argv[2] : "";
  at::set_num_threads(1);
  train::keep_large_blocks_in_the_heap();
  const double sgemm = sgemm_gflops(1024, 1024, 1024);
  const double sgemm_lstm = sgemm_gflops(64, 256, 1024);
  std::printf("one thread; BLAS kernels: %s (OPENBLAS_CORETYPE=%s)\n", blas_core().c_str(),
              std::getenv("OPENBLAS_CORETYPE") ? std::getenv("OPENBLAS_CORETYPE") : "unset");
  std::printf("sgemm 1024x1024x1024: %.1f GFLOP/s; 64x256x1024 (an LSTM step's shape): %.1f GFLOP/s\n", sgemm,
              sgemm_lstm);

  const auto data_dir = bench::ravdess_dir();
  const auto start = Clock::now();
  NullProgress quiet;
  const train::Dataset data =
      train::load_dataset(train::find_takes(data_dir), {"AU06", "AU12"}, features::FeatureConfig{}, quiet);
  const std::vector<std::size_t> train_takes = train::take_indices(data, {17, 18, 19, 20}, false);
  const train::AuStatistics stats = train::au_statistics(data, train_takes);
  std::printf("data: %s, %zu training takes (actors other than 17-20), loaded in %.1f s\n\n", data_dir.c_str(),
              train_takes.size(), seconds_since(start));

  const std::vector<Network> networks{{Architecture::cnn, 520, "cnn 520"},
                                      {Architecture::lstm, 520, "lstm 520"},
                                      {Architecture::cnn_lstm, 520, "cnn-lstm 520"},
                                      {Architecture::cnn_lstm, 1040, "cnn-lstm 1040"},
                                      {Architecture::cnn_bilstm, 520, "cnn-bilstm 520"},
                                      {Architecture::cnn_bilstm_seq, 520, "cnn-bilstm-seq"}};
  std::printf("%-15s %11s %8s %9s %11s %8s %10s %13s\n", "network", "steps/epoch", "s/step", "s/epoch",
              "GFLOP/step", "GFLOP/s", "of sgemm", "epoch@sgemm s");
  for (const Network& net : networks) {
    if (net.name.find(only) == std::string::npos) continue;
    const Row row = bench_network(net, data, train_takes, stats, timed_steps);
    const double per_epoch = row.seconds_per_step * static_cast<double>(row.steps_per_epoch);
    const double achieved = row.gflop_per_step / row.seconds_per_step;
    std::printf("%-15s %11zu %8.4f %9.1f %11.2f %8.1f %9.0f%% %13.1f\n", row.name.c_str(), row.steps_per_epoch,
                row.seconds_per_step, per_epoch, row.gflop_per_step, achieved, 100 * achieved / sgemm,
                row.gflop_per_step * static_cast<double>(row.steps_per_epoch) / sgemm);
    std::fflush(stdout);
  }
}
