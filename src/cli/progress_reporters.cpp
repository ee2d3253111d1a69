#include "cli/progress_reporters.h"

#include <unistd.h>

#include <algorithm>

#include <nlohmann/json.hpp>

namespace voiceface::cli {
using Clock = std::chrono::steady_clock;

TerminalProgress::TerminalProgress(std::FILE* stream)
    : stream_(stream), interactive_(::isatty(::fileno(stream)) != 0) {}

void TerminalProgress::begin(const std::string& step, long total) {
  step_ = step;
  total_ = std::max(total, 1L);
  done_ = 0;
  started_ = Clock::now();
  last_draw_ = Clock::time_point{};
  if (interactive_) draw(false);
}

void TerminalProgress::advance(long done) {
  done_ = std::min(done, total_);
  if (interactive_ && Clock::now() - last_draw_ > std::chrono::milliseconds(100)) draw(false);
}

void TerminalProgress::end() {
  done_ = total_;
  draw(true);
}

void TerminalProgress::draw(bool final_draw) {
  last_draw_ = Clock::now();
  const double elapsed = std::chrono::duration<double>(last_draw_ - started_).count();
  if (!interactive_) {
    std::fprintf(stream_, "%s: done in %.1f s\n", step_.c_str(), elapsed);
    return;
  }
  constexpr int kWidth = 30;
  const double fraction = static_cast<double>(done_) / static_cast<double>(total_);
  const int filled = static_cast<int>(fraction * kWidth);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, '.');
  char tail[64];
  if (final_draw)
    std::snprintf(tail, sizeof tail, "%.1f s", elapsed);
  else if (fraction > 0.02)
    std::snprintf(tail, sizeof tail, "%.1f s left", elapsed / fraction - elapsed);
  else
    tail[0] = '\0';
  std::fprintf(stream_, "\r\033[K%-12s [%s] %3d%%  %s", step_.c_str(), bar.c_str(),
               static_cast<int>(fraction * 100), tail);
  if (final_draw) std::fputc('\n', stream_);
  std::fflush(stream_);
}

namespace {
void print_line(std::FILE* stream, const nlohmann::json& event) {
  const std::string line = event.dump();
  std::fprintf(stream, "%s\n", line.c_str());
  std::fflush(stream);
}
}  // namespace

void JsonProgress::begin(const std::string& step, long total) {
  step_ = step;
  total_ = std::max(total, 1L);
  done_ = 0;
  emit_progress();
}

void JsonProgress::advance(long done) {
  done_ = std::min(done, total_);
  if (Clock::now() - last_emit_ > std::chrono::milliseconds(100)) emit_progress();
}

void JsonProgress::end() {
  done_ = total_;
  emit_progress();
}

void JsonProgress::emit_progress() {
  last_emit_ = Clock::now();
  print_line(stream_, {{"event", "progress"},
                       {"step", step_},
                       {"done", done_},
                       {"total", total_},
                       {"fraction", static_cast<double>(done_) / static_cast<double>(total_)}});
}

void JsonProgress::command_started(const std::string& command, const std::string& input) {
  print_line(stream_, {{"event", "start"}, {"command", command}, {"input", input}});
}

void JsonProgress::command_done(const std::string& output, double seconds) {
  print_line(stream_, {{"event", "done"}, {"output", output}, {"seconds", seconds}});
}

void JsonProgress::command_failed(int exit_code, const std::string& message) {
  print_line(stream_, {{"event", "error"}, {"exit_code", exit_code}, {"message", message}});
}

}  // namespace voiceface::cli
