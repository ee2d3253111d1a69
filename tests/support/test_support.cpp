#include "support/test_support.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace voiceface::testing {
namespace fs = std::filesystem;

fs::path source_dir() { return fs::path(VOICEFACE_SOURCE_DIR); }
fs::path binary_dir() { return fs::path(VOICEFACE_BINARY_DIR); }

namespace {
std::vector<RavdessTake> read_takes(const fs::path& dir) {
  const fs::path manifest = dir / "MANIFEST.csv";
  std::ifstream in(manifest);
  if (!in) throw std::runtime_error("cannot read " + manifest.string());
  std::vector<RavdessTake> takes;
  std::string line;
  std::getline(in, line);  // header: audio,labels,frames
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::stringstream fields(line);
    std::string audio, labels, frames;
    std::getline(fields, audio, ',');
    std::getline(fields, labels, ',');
    std::getline(fields, frames, ',');
    takes.push_back({dir / audio, dir / labels, std::stoi(frames)});
  }
  return takes;
}
}  // namespace

fs::path ravdess_dir() { return source_dir() / "tests" / "data" / "ravdess"; }
std::vector<RavdessTake> ravdess_takes() { return read_takes(ravdess_dir()); }

fs::path data_dir() {
  if (const char* env = std::getenv("VOICEFACE_DATA"); env && *env) return fs::path(env);
  return fs::weakly_canonical(fs::path(VOICEFACE_TEST_DATA));
}
bool have_corpus() { return fs::is_regular_file(data_dir() / "ravdess" / "MANIFEST.csv"); }
fs::path corpus_ravdess_dir() {
  if (!have_corpus()) throw std::runtime_error(corpus_missing_message());
  return data_dir() / "ravdess";
}
std::vector<RavdessTake> corpus_ravdess_takes() { return read_takes(corpus_ravdess_dir()); }

std::string corpus_missing_message() {
  return std::string(kCorpusMissingMark) + " no " + (data_dir() / "ravdess" / "MANIFEST.csv").string() +
         ". This test needs the full RAVDESS happy-speech corpus with OpenFace AU labels: set "
         "VOICEFACE_DATA to a directory holding ravdess/ (README.md, \"The full corpus\", says how "
         "to get the audio from its Zenodo record and make the labels with OpenFace FeatureExtraction -aus).";
}

ScratchDir::ScratchDir() {
  std::random_device rd;
  path_ = fs::temp_directory_path() / ("voiceface-test-" + std::to_string(::getpid()) + "-" + std::to_string(rd()));
  fs::create_directories(path_);
}
ScratchDir::~ScratchDir() {
  std::error_code ec;
  fs::permissions(path_, fs::perms::owner_all, fs::perm_options::add, ec);
  fs::remove_all(path_, ec);
}

AudioClip tone(double seconds, int rate, float amplitude) {
  AudioClip clip;
  clip.source = "tone";
  clip.sample_rate = rate;
  clip.channels = 1;
  clip.samples.resize(static_cast<std::size_t>(std::lround(seconds * rate)));
  for (std::size_t i = 0; i < clip.samples.size(); ++i)
    clip.samples[i] = amplitude * static_cast<float>(std::sin(2 * M_PI * 440 * static_cast<double>(i) / rate));
  return clip;
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
}  // namespace

namespace {
// Starts `program` with stdin from /dev/null and stdout, stderr into files in `io`.
pid_t spawn(const std::string& program, const std::vector<std::string>& args, const ScratchDir& io) {
  const fs::path out_file = io / "stdout", err_file = io / "stderr";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, out_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&actions, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(program.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + program);
  return pid;
}

RunResult reap(pid_t pid, const ScratchDir& io) {
  int status = 0;
  waitpid(pid, &status, 0);
  RunResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.out = slurp(io / "stdout");
  result.err = slurp(io / "stderr");
  return result;
}
}  // namespace

RunResult run_program(const std::string& program, const std::vector<std::string>& args) {
  ScratchDir io;
  return reap(spawn(program, args, io), io);
}

BackgroundRun::BackgroundRun(const std::vector<std::string>& args)
    : pid_(spawn((binary_dir() / "voiceface").string(), args, io_)) {}

BackgroundRun::~BackgroundRun() {
  if (reaped_) return;
  ::kill(pid_, SIGKILL);
  reap(pid_, io_);
}

void BackgroundRun::signal(int signal_number) const { ::kill(pid_, signal_number); }

RunResult BackgroundRun::wait() {
  reaped_ = true;
  return reap(pid_, io_);
}

RunResult run_voiceface(const std::vector<std::string>& args) {
  return run_program((binary_dir() / "voiceface").string(), args);
}

}  // namespace voiceface::testing
