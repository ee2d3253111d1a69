#pragma once
// The command line's ProgressSinks: a bar on a terminal, JSON lines for scripts, or
// nothing. All of them write to stderr; stdout is kept for data.
#include <chrono>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>

#include "common/progress.h"

namespace voiceface::cli {

// For people. A progress bar redrawn in place ("render  [#####.....]  52%  1.2 s left")
// when stderr is a terminal; on a pipe or log file, one line per finished step instead.
// Notes are printed as "voiceface: TEXT" lines. In a batch the bar counts inputs, with
// the audio minutes done per wall minute, and each failed input gets a line.
// `bars` false (--progress none) keeps the notes and drops the bars.
class TerminalProgress final : public ProgressSink {
public:
  TerminalProgress(std::FILE* stream, bool bars);
  void begin(const std::string& step, long total) override;
  void advance(long done) override;
  void end() override;
  void note(const std::string& text) override;
  void item_finished(std::size_t index, std::size_t count, const ItemOutcome& outcome) override;

private:
  void draw(bool final_draw);
  std::FILE* stream_;
  bool bars_, interactive_;
  std::string step_, detail_;
  long total_ = 0, done_ = 0;
  double audio_seconds_ = 0;
  std::chrono::steady_clock::time_point started_, last_draw_;
};

// For scripts: one JSON object per line on stderr. {"event":"start"}, "progress",
// "note", "metrics", "item-start", "item-done", "done", "error"; the events of one
// input of a batch carry "item": its path. Progress lines are at most ten a second per
// step, plus the first and the last.
class JsonProgress final : public ProgressSink {
public:
  explicit JsonProgress(std::FILE* stream);
  void begin(const std::string& step, long total) override;
  void advance(long done) override;
  void end() override;
  void note(const std::string& text) override;
  void metrics(const std::string& name, const Metrics& values) override;
  void item_started(std::size_t index, std::size_t count, const std::string& input) override;
  void item_finished(std::size_t index, std::size_t count, const ItemOutcome& outcome) override;
  std::unique_ptr<ProgressSink> for_item(const std::string& item) override;

  // Whole-command events.
  void command_started(const std::string& command, const std::string& input);
  void command_done(const std::string& output, double seconds);
  void command_failed(int exit_code, const std::string& message);

private:
  struct Shared;  // the stream and the lock every item's sink writes through
  JsonProgress(std::shared_ptr<Shared> shared, std::string item);
  void emit_progress();
  std::shared_ptr<Shared> shared_;
  std::string item_;  // empty for the command's own events
  std::string step_;
  long total_ = 0, done_ = 0;
  std::chrono::steady_clock::time_point last_emit_;
};

}  // namespace voiceface::cli
