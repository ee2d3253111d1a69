#pragma once
// The command line's ProgressSinks: a bar on a terminal, JSON lines for scripts, or
// nothing. All of them write to stderr; stdout is kept for data.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "common/progress.h"

namespace voiceface::cli {

enum class ProgressStyle { automatic, bar, json, none };

// A progress bar redrawn in place ("render  [#####.....]  52%  1.2 s left") when stderr
// is a terminal; on a pipe or log file, one line per finished step instead.
class TerminalProgress final : public ProgressSink {
public:
  explicit TerminalProgress(std::FILE* stream);
  void begin(const std::string& step, long total) override;
  void advance(long done) override;
  void end() override;

private:
  void draw(bool final_draw);
  std::FILE* stream_;
  bool interactive_;
  std::string step_;
  long total_ = 0, done_ = 0;
  std::chrono::steady_clock::time_point started_, last_draw_;
};

// One JSON object per line on stderr: {"event":"start",...}, {"event":"progress",...},
// {"event":"done",...}, {"event":"error",...}. Progress lines are at most ten a second
// per step, plus the first and the last.
class JsonProgress final : public ProgressSink {
public:
  explicit JsonProgress(std::FILE* stream) : stream_(stream) {}
  void begin(const std::string& step, long total) override;
  void advance(long done) override;
  void end() override;

  // Whole-command events.
  void command_started(const std::string& command, const std::string& input);
  void command_done(const std::string& output, double seconds);
  void command_failed(int exit_code, const std::string& message);

private:
  void emit_progress();
  std::FILE* stream_;
  std::string step_;
  long total_ = 0, done_ = 0;
  std::chrono::steady_clock::time_point last_emit_;
};

}  // namespace voiceface::cli
