#pragma once
// What every test needs: where the shared real data lives, scratch directories that
// clean up after themselves, and a way to run the real voiceface executable.
#include <filesystem>
#include <string>
#include <vector>

namespace voiceface::testing {

// ../shared/data (or $VOICEFACE_DATA).
std::filesystem::path data_dir();
// data_dir()/ravdess
std::filesystem::path ravdess_dir();
// The repository root and the build directory.
std::filesystem::path source_dir();
std::filesystem::path binary_dir();

// Every (audio, labels) pair listed in ravdess/MANIFEST.csv, as absolute paths.
struct RavdessTake {
  std::filesystem::path audio;
  std::filesystem::path labels;
  int frames = 0;
};
std::vector<RavdessTake> ravdess_takes();

// A fresh empty directory under the system temp dir, removed with everything in it when
// the object goes away.
class ScratchDir {
public:
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

private:
  std::filesystem::path path_;
};

// Writes `text` to `path`.
void write_text(const std::filesystem::path& path, const std::string& text);

// Result of running a program: exit code and what it printed on each stream.
struct RunResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};
// Runs the built voiceface executable with `args` (no shell involved).
RunResult run_voiceface(const std::vector<std::string>& args);
// Runs any program found on PATH.
RunResult run_program(const std::string& program, const std::vector<std::string>& args);

}  // namespace voiceface::testing
