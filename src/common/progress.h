#pragma once
// Progress reporting for long work: the one channel through which every stage and job
// tells the user what is happening. Stages report typed events into a ProgressSink; the
// command line picks the sink (a terminal bar, JSON lines on stderr, or nothing).
// Libraries never print progress themselves.
//
// The events:
//  - begin / advance / end: a named step with a number of units ("predict", 1200 frames);
//  - note: a line for people ("skipped a.mp4: exists");
//  - metrics: named numbers of a finished unit of work (a training epoch's losses);
//  - item_started / item_finished: one input of a batch, with its outcome.
// A batch runs several items at once; each gets `for_item(name)`, a sink whose events
// carry the item's name (JSON lines say which item each refers to).
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace voiceface {

enum class ItemStatus { done, skipped, failed };
const char* to_string(ItemStatus status);

// What became of one input of a batch.
struct ItemOutcome {
  std::string input, output;
  ItemStatus status = ItemStatus::done;
  double audio_seconds = 0.0;  // the input's duration (0 where it could not be read)
  double wall_seconds = 0.0;   // time spent on it
  std::string error;           // the message, for failed items
  // The sync report's figures (check/sync_report.h: lag_ms, peak_r, open_in_silence,
  // open_in_speech, duration_diff_ms; empty = undefined) of the track the item rendered;
  // no figures where it rendered no one track (failed, skipped, a comparison, a track
  // without AU25 and AU26).
  std::vector<std::pair<std::string, std::optional<double>>> sync;
};

using Metrics = std::vector<std::pair<std::string, double>>;

class ProgressSink {
public:
  virtual ~ProgressSink() = default;
  // A named step starts (e.g. "decode", "predict", "render"); `total` units of work.
  virtual void begin(const std::string& step, long total) = 0;
  // `done` of the step's `total` units are finished.
  virtual void advance(long done) = 0;
  // The step is finished.
  virtual void end() = 0;

  // A line for people; sinks that show no text drop it.
  virtual void note(const std::string& text) { (void)text; }
  // Named values of something finished (`name` e.g. "epoch"), in a stable order.
  virtual void metrics(const std::string& name, const Metrics& values) {
    (void)name;
    (void)values;
  }
  // Item `index` (0-based) of `count` starts / has ended.
  virtual void item_started(std::size_t index, std::size_t count, const std::string& input) {
    (void)index;
    (void)count;
    (void)input;
  }
  virtual void item_finished(std::size_t index, std::size_t count, const ItemOutcome& outcome) {
    (void)index;
    (void)count;
    (void)outcome;
  }
  // A sink for the work on one item, usable from another thread while this one is used
  // too. The default drops the item's steps: a sink that shows one bar shows the batch's.
  virtual std::unique_ptr<ProgressSink> for_item(const std::string& item);
};

// For callers that want no reports (tests, nested work).
class NullProgress final : public ProgressSink {
public:
  void begin(const std::string&, long) override {}
  void advance(long) override {}
  void end() override {}
};

inline const char* to_string(ItemStatus status) {
  switch (status) {
    case ItemStatus::done: return "done";
    case ItemStatus::skipped: return "skipped";
    case ItemStatus::failed: return "failed";
  }
  return "?";
}

inline std::unique_ptr<ProgressSink> ProgressSink::for_item(const std::string&) {
  return std::make_unique<NullProgress>();
}

}  // namespace voiceface
