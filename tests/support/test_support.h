#pragma once
// What every test needs: where the shared real data lives, scratch directories that
// clean up after themselves, and a way to run the real voiceface executable.
#include <filesystem>
#include <string>
#include <vector>

#include "audio/audio_clip.h"

namespace voiceface::testing {

// The repository root and the build directory.
std::filesystem::path source_dir();
std::filesystem::path binary_dir();

// One (audio, labels) pair of a MANIFEST.csv in the RAVDESS layout, as absolute paths.
struct RavdessTake {
  std::filesystem::path audio;
  std::filesystem::path labels;
  int frames = 0;
};

// ---- the fixture: always there ----
// tests/data/ravdess: 24 real takes (two of each of actors 01-08 and 17-20) in the
// corpus's own layout, audio as FLAC. Tests that need real speech and labels use this.
std::filesystem::path ravdess_dir();
// Every take its MANIFEST.csv lists.
std::vector<RavdessTake> ravdess_takes();

// ---- the full corpus: only where the user has it ----
// $VOICEFACE_DATA, or ../shared/data beside the checkout.
std::filesystem::path data_dir();
// True when data_dir()/ravdess/MANIFEST.csv exists.
bool have_corpus();
// data_dir()/ravdess and its 159 takes; only after have_corpus() said yes.
std::filesystem::path corpus_ravdess_dir();
std::vector<RavdessTake> corpus_ravdess_takes();
// Why a test was skipped: what it needs and where to get it. Starts with
// kCorpusMissingMark so that .ci/run can count these skips apart from any other.
inline constexpr const char* kCorpusMissingMark = "[needs the RAVDESS corpus]";
std::string corpus_missing_message();

// Skips the calling test (or SetUp) when the full corpus is absent, saying why.
#define VOICEFACE_REQUIRE_CORPUS()                                                    \
  do {                                                                               \
    if (!::voiceface::testing::have_corpus()) GTEST_SKIP() << ::voiceface::testing::corpus_missing_message(); \
  } while (false)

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

// `seconds` of a 440 Hz tone at `rate`, mono, named "tone": audio for tests that need
// a clip but not speech.
AudioClip tone(double seconds, int rate = 48000, float amplitude = 0.5f);

// Writes `text` to `path`.
void write_text(const std::filesystem::path& path, const std::string& text);
// The whole file, as bytes ("" when it cannot be read).
std::string read_text(const std::filesystem::path& path);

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

// The built voiceface executable started in the background, for tests that signal it
// mid-run. The destructor kills and reaps it if the test did not wait for it.
class BackgroundRun {
public:
  explicit BackgroundRun(const std::vector<std::string>& args);
  ~BackgroundRun();
  BackgroundRun(const BackgroundRun&) = delete;
  BackgroundRun& operator=(const BackgroundRun&) = delete;
  void signal(int signal_number) const;
  // Waits for it to end; exit code 128 + N when signal N ended it.
  RunResult wait();

private:
  ScratchDir io_;
  int pid_ = -1;
  bool reaped_ = false;
};

}  // namespace voiceface::testing
