#include "cli/progress_reporters.h"

#include <unistd.h>

#include <algorithm>

#include <nlohmann/json.hpp>

namespace voiceface::cli {
using Clock = std::chrono::steady_clock;

TerminalProgress::TerminalProgress(std::FILE* stream, bool bars)
    : stream_(stream), bars_(bars), interactive_(::isatty(::fileno(stream)) != 0) {}

void TerminalProgress::begin(const std::string& step, long total) {
  step_ = step;
  detail_.clear();
  total_ = std::max(total, 1L);
  done_ = 0;
  audio_seconds_ = 0;
  started_ = Clock::now();
  last_draw_ = Clock::time_point{};
  if (bars_ && interactive_) draw(false);
}

void TerminalProgress::advance(long done) {
  done_ = std::min(done, total_);
  if (bars_ && interactive_ && Clock::now() - last_draw_ > std::chrono::milliseconds(100)) draw(false);
}

void TerminalProgress::end() {
  done_ = total_;
  if (bars_) draw(true);
}

void TerminalProgress::note(const std::string& text) {
  if (bars_ && interactive_) std::fputs("\r\033[K", stream_);  // the bar is redrawn by the next advance
  std::fprintf(stream_, "voiceface: %s\n", text.c_str());
  std::fflush(stream_);
}

void TerminalProgress::item_finished(std::size_t, std::size_t count, const ItemOutcome& outcome) {
  audio_seconds_ += outcome.audio_seconds;
  const double elapsed = std::chrono::duration<double>(Clock::now() - started_).count();
  char detail[96];
  std::snprintf(detail, sizeof detail, "%ld/%zu files, %.1fx real time", done_ + 1, count,
                elapsed > 0 ? audio_seconds_ / elapsed : 0.0);
  detail_ = detail;
  if (outcome.status == ItemStatus::failed) note("failed: " + outcome.error);
}

void TerminalProgress::draw(bool final_draw) {
  last_draw_ = Clock::now();
  const double elapsed = std::chrono::duration<double>(last_draw_ - started_).count();
  if (!interactive_) {
    std::fprintf(stream_, "%s: done in %.1f s%s%s\n", step_.c_str(), elapsed, detail_.empty() ? "" : ", ",
                 detail_.c_str());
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
  std::fprintf(stream_, "\r\033[K%-12s [%s] %3d%%  %s%s%s", step_.c_str(), bar.c_str(),
               static_cast<int>(fraction * 100), tail, detail_.empty() ? "" : "  ", detail_.c_str());
  if (final_draw) std::fputc('\n', stream_);
  std::fflush(stream_);
}

// ---------------------------------------------------------------- JSON

struct JsonProgress::Shared {
  std::FILE* stream;
  std::mutex mutex;
  void print(nlohmann::json event, const std::string& item) {
    if (!item.empty()) event["item"] = item;
    const std::string line = event.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    const std::lock_guard<std::mutex> lock(mutex);
    std::fprintf(stream, "%s\n", line.c_str());
    std::fflush(stream);
  }
};

JsonProgress::JsonProgress(std::FILE* stream) : shared_(std::make_shared<Shared>()) { shared_->stream = stream; }
JsonProgress::JsonProgress(std::shared_ptr<Shared> shared, std::string item)
    : shared_(std::move(shared)), item_(std::move(item)) {}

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
  shared_->print({{"event", "progress"},
                  {"step", step_},
                  {"done", done_},
                  {"total", total_},
                  {"fraction", static_cast<double>(done_) / static_cast<double>(total_)}},
                 item_);
}

void JsonProgress::note(const std::string& text) { shared_->print({{"event", "note"}, {"text", text}}, item_); }

void JsonProgress::metrics(const std::string& name, const Metrics& values) {
  nlohmann::json object = nlohmann::json::object();
  for (const auto& [key, value] : values) object[key] = value;
  shared_->print({{"event", "metrics"}, {"name", name}, {"values", object}}, item_);
}

void JsonProgress::item_started(std::size_t index, std::size_t count, const std::string& input) {
  shared_->print({{"event", "item-start"}, {"index", index}, {"count", count}}, input);
}

void JsonProgress::item_finished(std::size_t index, std::size_t count, const ItemOutcome& outcome) {
  shared_->print({{"event", "item-done"},
                  {"index", index},
                  {"count", count},
                  {"status", to_string(outcome.status)},
                  {"output", outcome.output},
                  {"audio_seconds", outcome.audio_seconds},
                  {"wall_seconds", outcome.wall_seconds},
                  {"error", outcome.error}},
                 outcome.input);
}

std::unique_ptr<ProgressSink> JsonProgress::for_item(const std::string& item) {
  return std::unique_ptr<ProgressSink>(new JsonProgress(shared_, item));
}

void JsonProgress::command_started(const std::string& command, const std::string& input) {
  shared_->print({{"event", "start"}, {"command", command}, {"input", input}}, "");
}

void JsonProgress::command_done(const std::string& output, double seconds) {
  shared_->print({{"event", "done"}, {"output", output}, {"seconds", seconds}}, "");
}

void JsonProgress::command_failed(int exit_code, const std::string& message) {
  shared_->print({{"event", "error"}, {"exit_code", exit_code}, {"message", message}}, "");
}

}  // namespace voiceface::cli
