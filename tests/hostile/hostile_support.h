#pragma once
// What the hostile tests need beyond tests/support: the corpus make_corpus.sh builds,
// running voiceface under bounds on time and memory (a hostile file must not make it
// hang or eat the machine), listing everything a run left behind, and small file
// systems mounted for one test (a full disk, a read-only directory).
#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace voiceface::testing {

// The corpus directory. CTest's fixture (hostile_corpus) makes it before the tests run;
// a test program started by hand makes it itself on first use if it is missing.
const std::filesystem::path& corpus();

// The bounds every run is held to. A run that passes the wall-clock limit is killed
// (with its process group). The address-space limit (setrlimit RLIMIT_AS) turns a
// runaway allocation into a failure at once instead of swapping; a normal run maps
// about 1.4 GB (libtorch, OpenBLAS, 300 shared libraries) and uses 250 MB. The resident
// peak is measured (wait4's ru_maxrss) and asserted separately by the tests.
struct Bounds {
  double seconds = 60;
  std::uint64_t address_space = std::uint64_t{4} << 30;
  long max_resident_kb = 1L << 20;  // 1 GiB
};

struct RunSpec {
  std::vector<std::string> args;           // after "voiceface"
  std::filesystem::path cwd;               // empty: the test's own
  std::filesystem::path stdout_file;       // empty: captured
  Bounds bounds;
};

struct BoundedRun {
  int exit_code = -1;      // 128 + signal when killed
  bool timed_out = false;  // killed at the wall-clock limit
  double seconds = 0;
  long max_resident_kb = 0;
  std::string out, err;
};

// Runs build/voiceface under `spec.bounds`, stdin from /dev/null.
BoundedRun run_bounded(const RunSpec& spec);

// Starts the run and returns while it goes on; finish() waits for it (within the bounds).
class BoundedBackgroundRun {
public:
  explicit BoundedBackgroundRun(const RunSpec& spec);
  ~BoundedBackgroundRun();  // kills it if finish() was not called
  BoundedBackgroundRun(const BoundedBackgroundRun&) = delete;
  BoundedBackgroundRun& operator=(const BoundedBackgroundRun&) = delete;
  bool running();
  BoundedRun finish();

private:
  RunSpec spec_;
  std::filesystem::path io_;
  pid_t pid_ = -1;
  double started_ = 0;
};

// The command line and what came of it, for failure messages.
std::string describe_run(const RunSpec& spec, const BoundedRun& run);

// Every path under `dir` relative to it, hidden ones included, directories with a
// trailing '/', sorted: what a run left behind, however deep.
std::vector<std::string> list_tree(const std::filesystem::path& dir);

// A tmpfs mounted at `where` (created if missing) for the life of the object, then
// unmounted. Needs root (CAP_SYS_ADMIN): `mounted()` is false otherwise and `why()` says
// what failed, for GTEST_SKIP.
class TmpfsMount {
public:
  TmpfsMount(const std::filesystem::path& where, const std::string& options);
  ~TmpfsMount();
  TmpfsMount(const TmpfsMount&) = delete;
  TmpfsMount& operator=(const TmpfsMount&) = delete;
  bool mounted() const { return mounted_; }
  const std::string& why() const { return why_; }
  const std::filesystem::path& path() const { return where_; }

private:
  std::filesystem::path where_;
  bool mounted_ = false;
  std::string why_;
};

// Fills the file system holding `dir` with `dir/name` until no byte is free.
void fill_file_system(const std::filesystem::path& dir, const std::string& name);

}  // namespace voiceface::testing
