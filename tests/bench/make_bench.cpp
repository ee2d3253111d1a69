// How close `voiceface make` comes to the encode-only ceiling, measured in one run, so
// that the ratios hold on a busy machine where the seconds do not. The input is 60 s of
// real speech: the RAVDESS fixture's takes joined end to end (as predict_bench does),
// written once as a WAV. Each repetition times, in turn:
//   make       jobs::run_make at the defaults (512x512, 30 fps, x264 veryfast crf 20, AAC,
//              the built-in model): decode, predict, render, encode, in this process;
//   make_cli   the same through the `voiceface make` program (process start included:
//              what a user waits for);
//   ceiling    encode alone: the same frames, already drawn and held in memory, through
//              the same VideoWriter settings with the same audio (BGR -> YUV, x264, AAC,
//              mux): what make would cost if drawing and predicting were free;
//   render     drawing alone (FaceRenderer, every frame), as frames per second;
//   predict    the built-in model's track for the clip (model loaded beforehand);
//   render+encode  render_face_video: the render stage of make without decode and predict.
// The ceiling and make_cli come right after make in each run, so that a run's ratios see
// one load on the machine. It prints each run, its ratios make / ceiling, make_cli /
// ceiling and render+encode / ceiling (the render stage alone, predict left out), the CPU
// seconds of make and of the ceiling, then the median of each column over the runs.
//   build/tests/bench/make_bench [REPETITIONS=3]
// (VOICEFACE_BENCH_CLI=path/to/voiceface times that program as make_cli instead.)
#include <sndfile.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_data.h"
#include "audio/decode.h"
#include "common/progress.h"
#include "jobs/jobs.h"
#include "jobs/look.h"
#include "mux/mp4_writer.h"
#include "pipeline/render_job.h"
#include "pipeline/track_source.h"
#include "pipeline/video_settings.h"
#include "render/face_renderer.h"

namespace {

using namespace voiceface;
namespace fs = std::filesystem;

using bench::ravdess_dir;

// The fixture's takes, in MANIFEST.csv order, joined until 60 s and cut there.
AudioClip sixty_seconds_of_speech() {
  std::ifstream manifest(ravdess_dir() / "MANIFEST.csv");
  if (!manifest) throw std::runtime_error((ravdess_dir() / "MANIFEST.csv").string() + ": cannot read");
  std::string line;
  std::getline(manifest, line);  // header
  AudioClip joined;
  joined.source = "60 s of RAVDESS takes";
  while (joined.duration_seconds() < 60.0 && std::getline(manifest, line)) {
    const AudioClip take = decode_audio(ravdess_dir() / line.substr(0, line.find(',')));
    joined.sample_rate = take.sample_rate;
    joined.channels = take.channels;
    joined.samples.insert(joined.samples.end(), take.samples.begin(), take.samples.end());
  }
  if (joined.duration_seconds() < 60.0) throw std::runtime_error("the fixture holds less than 60 s of speech");
  joined.samples.resize(static_cast<std::size_t>(60 * joined.sample_rate * joined.channels));
  return joined;
}

void write_wav(const AudioClip& clip, const fs::path& path) {
  SF_INFO info{};
  info.samplerate = clip.sample_rate;
  info.channels = clip.channels;
  info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
  const std::unique_ptr<SNDFILE, int (*)(SNDFILE*)> file(sf_open(path.c_str(), SFM_WRITE, &info), sf_close);
  if (!file) throw std::runtime_error(path.string() + ": " + sf_strerror(nullptr));
  if (sf_writef_float(file.get(), clip.samples.data(), clip.frames()) != clip.frames())
    throw std::runtime_error(path.string() + ": short write");
}

// CPU seconds (user + system) this process and its finished children have used.
double cpu_seconds() {
  double total = 0;
  for (const int who : {RUSAGE_SELF, RUSAGE_CHILDREN}) {
    rusage usage{};
    getrusage(who, &usage);
    total += static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
             static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) / 1e6;
  }
  return total;
}

// Wall seconds `work` takes; its CPU seconds into `cpu` when given. CPU time hardly
// changes with the load from other work, wall time does.
double seconds_of(const std::function<void()>& work, double* cpu = nullptr) {
  const double cpu_start = cpu_seconds();
  const auto start = std::chrono::steady_clock::now();
  work();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (cpu) *cpu = cpu_seconds() - cpu_start;
  return wall;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 ? values[n / 2] : (values[n / 2 - 1] + values[n / 2]) / 2;
}

// Keeps the compiler from dropping a frame nobody reads.
volatile std::uint8_t g_kept;
void benchmark_keep(const cv::Mat& frame) { g_kept = frame.data[frame.total() * frame.elemSize() / 2]; }

struct Row {
  double make, make_cli, ceiling, render_fps, predict, render_encode;
  double make_cpu, ceiling_cpu;
};

void print_row(const char* label, const Row& r) {
  std::printf("%-8s %8.2f %8.2f %8.2f %10.1f %8.2f %8.2f %10.2f %10.2f %9.2f %8.2f %8.2f\n", label, r.make,
              r.make_cli, r.ceiling, r.render_fps, r.predict, r.render_encode, r.make / r.ceiling,
              r.make_cli / r.ceiling, r.render_encode / r.ceiling, r.make_cpu, r.ceiling_cpu);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) try {
  const int repetitions = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const fs::path work = fs::temp_directory_path() / ("voiceface-make-bench-" + std::to_string(::getpid()));
  fs::create_directories(work);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{work};

  const fs::path wav = work / "speech.wav", made = work / "make.mp4", ceiling_mp4 = work / "ceiling.mp4";
  write_wav(sixty_seconds_of_speech(), wav);
  const AudioClip audio = decode_audio(wav);  // what make reads

  // make's defaults, taken from the same structs the command line fills in.
  jobs::MakeOptions make_options;
  make_options.input = wav;
  make_options.outputs.video = made;
  make_options.outputs.overwrite = true;
  const cv::Size size = jobs::parse_size(make_options.look.size);
  const FrameRate rate = FrameRate::parse(make_options.look.fps);
  const FaceLook look = jobs::make_look(make_options.look);
  const OutputOptions outputs = jobs::make_outputs(make_options.outputs, make_options.threads);
  const std::int64_t frames = rate.frames_covering(audio.duration_seconds());

  const mux::VideoSettings settings = video_settings_for(outputs, size, rate);  // as write_outputs has them

  // VOICEFACE_BENCH_CLI times another build's program (a before/after comparison).
  const char* cli_env = std::getenv("VOICEFACE_BENCH_CLI");
  const std::string cli = std::string(cli_env && *cli_env ? cli_env : VOICEFACE_CLI) + " --quiet make '" + wav.string() + "' -o '" + made.string() +
                          "' --overwrite";
  const ModelTrackSource source(model_label({}), load_model_or_default({}), make_options.threads);
  NullProgress quiet;

  std::printf("make_bench: %.1f s of speech, %lld frames %dx%d at %s fps, x264 %s crf %d + AAC, %ld cores\n",
              audio.duration_seconds(), static_cast<long long>(frames), size.width, size.height,
              make_options.look.fps.c_str(), settings.preset.c_str(), settings.crf, ::sysconf(_SC_NPROCESSORS_ONLN));
  std::printf("%-8s %8s %8s %8s %10s %8s %8s %10s %10s %9s %8s %8s\n", "run", "make_s", "cli_s", "ceil_s",
              "render_fps", "pred_s", "r+e_s", "make/ceil", "cli/ceil", "r+e/ceil", "make_cpu", "ceil_cpu");

  // Every frame drawn once up front, for the ceiling (1.4 GB at the defaults); this also
  // warms the caches and the model before the first timed run.
  AuTrack track = source.track_for(ClipSource(audio), rate, frames, quiet);
  render::FaceRenderer renderer(size, look.style, look.gains, look.blink_seed);
  std::vector<cv::Mat> drawn(static_cast<std::size_t>(frames));
  for (std::int64_t n = 0; n < frames; ++n) renderer.render(track, n).copyTo(drawn[static_cast<std::size_t>(n)]);

  // Each run times make and the ceiling back to back, so that the ratio of the two sees
  // the same load on the machine.
  std::vector<Row> rows;
  for (int rep = 0; rep < repetitions; ++rep) {
    Row r{};
    r.make = seconds_of([&] { jobs::run_make(make_options, quiet); }, &r.make_cpu);
    r.ceiling = seconds_of(
        [&] {
          mux::VideoWriter writer(ceiling_mp4, settings, audio);
          for (const cv::Mat& frame : drawn) writer.write_frame(frame.data, frame.step);
          writer.finish();
        },
        &r.ceiling_cpu);
    r.make_cli = seconds_of([&] {
      const int status = std::system(cli.c_str());
      if (status != 0) throw std::runtime_error(cli + ": failed (status " + std::to_string(status) + ")");
    });
    r.predict = seconds_of([&] { track = source.track_for(ClipSource(audio), rate, frames, quiet); });
    r.render_fps = static_cast<double>(frames) / seconds_of([&] {
                     for (std::int64_t n = 0; n < frames; ++n) benchmark_keep(renderer.render(track, n));
                   });
    OutputOptions render_outputs = outputs;
    render_outputs.video = ceiling_mp4;
    render_outputs.overwrite = Overwrite::allow;
    r.render_encode = seconds_of([&] { render_face_video(ClipSource(audio), track, size, look, render_outputs, quiet); });
    print_row(("#" + std::to_string(rep + 1)).c_str(), r);
    rows.push_back(r);
  }
  const auto column = [&](double Row::*field) {
    std::vector<double> values;
    for (const Row& r : rows) values.push_back(r.*field);
    return median(values);
  };
  std::vector<double> ratios, cli_ratios, render_ratios;
  for (const Row& r : rows) {
    ratios.push_back(r.make / r.ceiling);
    cli_ratios.push_back(r.make_cli / r.ceiling);
    render_ratios.push_back(r.render_encode / r.ceiling);
  }
  const Row m{column(&Row::make),          column(&Row::make_cli), column(&Row::ceiling),
              column(&Row::render_fps),    column(&Row::predict),  column(&Row::render_encode),
              column(&Row::make_cpu),      column(&Row::ceiling_cpu)};
  std::printf("%-8s %8.2f %8.2f %8.2f %10.1f %8.2f %8.2f %10.2f %10.2f %9.2f %8.2f %8.2f\n", "median", m.make,
              m.make_cli, m.ceiling, m.render_fps, m.predict, m.render_encode, median(ratios), median(cli_ratios),
              median(render_ratios), m.make_cpu, m.ceiling_cpu);
  std::printf("(medians of each column; the ratios are the medians of each run's own ratio)\n");
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "make_bench: %s\n", e.what());
  return 1;
}
