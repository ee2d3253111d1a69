#include "hostile/hostile_support.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>

#include "support/test_support.h"

extern char** environ;

namespace voiceface::testing {
namespace fs = std::filesystem;

namespace {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

const fs::path& corpus() {
  static const fs::path dir = [] {
    const fs::path d(VOICEFACE_HOSTILE_CORPUS);
    // The last file the script makes: its presence means the corpus is complete (the
    // script renames a finished corpus into place in one step).
    if (!fs::exists(d / "-dash.csv")) {
      const RunResult made = run_program("bash", {VOICEFACE_HOSTILE_SCRIPT, d.string()});
      if (made.exit_code != 0) throw std::runtime_error("make_corpus.sh failed: " + made.err);
    }
    return d;
  }();
  return dir;
}

BoundedBackgroundRun::BoundedBackgroundRun(const RunSpec& spec) : spec_(spec) {
  io_ = fs::temp_directory_path() / ("voiceface-run-" + std::to_string(::getpid()) + "-" +
                                     std::to_string(static_cast<long long>(now_seconds() * 1e6)));
  fs::create_directories(io_);
  const fs::path out = spec_.stdout_file.empty() ? io_ / "stdout" : spec_.stdout_file;
  const fs::path err = io_ / "stderr";
  const std::string program = (binary_dir() / "voiceface").string();
  std::vector<std::string> argv_text{program};
  argv_text.insert(argv_text.end(), spec_.args.begin(), spec_.args.end());
  std::vector<char*> argv;
  for (auto& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  // One thread for OpenBLAS and OpenMP too: OpenBLAS maps buffers for a thread per core
  // when it loads, which on a many-core machine alone would approach the address-space
  // limit (and under that limit OpenBLAS spins instead of failing).
  std::vector<std::string> env_text{"OPENBLAS_NUM_THREADS=1", "OMP_NUM_THREADS=1"};
  for (char** e = environ; *e; ++e) {
    const std::string entry(*e);
    if (entry.rfind("OPENBLAS_NUM_THREADS=", 0) != 0 && entry.rfind("OMP_NUM_THREADS=", 0) != 0) env_text.push_back(entry);
  }
  std::vector<char*> env;
  for (auto& e : env_text) env.push_back(e.data());
  env.push_back(nullptr);

  started_ = now_seconds();
  pid_ = ::fork();
  if (pid_ < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid_ == 0) {
    // The child: only async-signal-safe calls until exec.
    ::setpgid(0, 0);  // its own group, so that a kill reaches anything it started
    const rlimit as{spec_.bounds.address_space, spec_.bounds.address_space};
    ::setrlimit(RLIMIT_AS, &as);
    if (!spec_.cwd.empty() && ::chdir(spec_.cwd.c_str()) != 0) ::_exit(125);
    const int in = ::open("/dev/null", O_RDONLY);
    const int o = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || o < 0 || e < 0) ::_exit(125);
    ::dup2(in, 0);
    ::dup2(o, 1);
    ::dup2(e, 2);
    ::execve(program.c_str(), argv.data(), env.data());
    ::_exit(127);
  }
}

BoundedBackgroundRun::~BoundedBackgroundRun() {
  if (pid_ > 0) {
    ::kill(-pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
  }
  std::error_code ec;
  fs::remove_all(io_, ec);
}

bool BoundedBackgroundRun::running() {
  if (pid_ <= 0) return false;
  siginfo_t info{};
  // WNOWAIT: look without reaping, so that finish() still gets the status and rusage.
  return ::waitid(P_PID, static_cast<id_t>(pid_), &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == 0;
}

BoundedRun BoundedBackgroundRun::finish() {
  BoundedRun run;
  int status = 0;
  rusage usage{};
  const double deadline = started_ + spec_.bounds.seconds;
  for (;;) {
    const pid_t done = ::wait4(pid_, &status, WNOHANG, &usage);
    if (done == pid_) break;
    if (done < 0) throw std::runtime_error(std::string("wait4: ") + std::strerror(errno));
    if (now_seconds() > deadline) {
      run.timed_out = true;
      ::kill(-pid_, SIGKILL);
      ::wait4(pid_, &status, 0, &usage);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  pid_ = -1;
  run.seconds = now_seconds() - started_;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  run.max_resident_kb = usage.ru_maxrss;
  if (spec_.stdout_file.empty()) run.out = read_text(io_ / "stdout");
  run.err = read_text(io_ / "stderr");
  return run;
}

BoundedRun run_bounded(const RunSpec& spec) { return BoundedBackgroundRun(spec).finish(); }

std::string describe_run(const RunSpec& spec, const BoundedRun& run) {
  std::string text = "voiceface";
  for (const auto& a : spec.args) text += " '" + a + "'";
  if (!spec.cwd.empty()) text += "\n  in " + spec.cwd.string();
  text += "\n  exit code " + std::to_string(run.exit_code) + (run.timed_out ? " (killed at the time limit)" : "") +
          ", " + std::to_string(run.seconds) + " s, " + std::to_string(run.max_resident_kb / 1024) + " MB resident";
  text += "\n  stdout: " + run.out.substr(0, 2000) + "\n  stderr: " + run.err.substr(0, 2000);
  return text;
}

std::vector<std::string> list_tree(const fs::path& dir) {
  std::vector<std::string> names;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it) {
    std::string name = fs::relative(it->path(), dir).string();
    if (it->is_directory() && !it->is_symlink()) name += "/";
    names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

TmpfsMount::TmpfsMount(const fs::path& where, const std::string& options) : where_(where) {
  fs::create_directories(where_);
  if (::mount("tmpfs", where_.c_str(), "tmpfs", 0, options.c_str()) == 0) {
    mounted_ = true;
  } else {
    why_ = "cannot mount a tmpfs (" + options + ") at " + where_.string() + ": " + std::strerror(errno) +
           " (the test needs root, CAP_SYS_ADMIN)";
  }
}

TmpfsMount::~TmpfsMount() {
  // MNT_DETACH: a process that still had a file open there does not keep the mount.
  if (mounted_) ::umount2(where_.c_str(), MNT_DETACH);
}

void fill_file_system(const fs::path& dir, const std::string& name) {
  const int fd = ::open((dir / name).c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error("cannot create the filler: " + std::string(std::strerror(errno)));
  const std::string block(4096, 'x');
  // Whole pages first, then single bytes into the last partial page's worth of quota.
  for (std::size_t size = block.size(); size > 0; size /= 2)
    while (::write(fd, block.data(), size) == static_cast<ssize_t>(size)) {
    }
  ::close(fd);
}

}  // namespace voiceface::testing
