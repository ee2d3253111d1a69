#pragma once
// Stopping cleanly on SIGINT and SIGTERM. The handler only records the signal; long work
// notices it at its next progress event (InterruptibleProgress) or between batch items,
// and throws Interrupted, so that every AtomicOutput on the way up removes its temporary
// file and no half-written output is left. main() turns Interrupted into 128 + signal
// (130 for SIGINT, 143 for SIGTERM), as shells do.
#include <memory>
#include <stdexcept>
#include <string>

#include "common/progress.h"

namespace voiceface {

class Interrupted : public std::runtime_error {
public:
  explicit Interrupted(int signal);
  int signal() const { return signal_; }

private:
  int signal_;
};

// Installs the handlers for SIGINT and SIGTERM (idempotent).
void install_interrupt_handlers();
// The signal received so far, or 0.
int interrupt_signal();
// Throws Interrupted if a signal has been received.
void throw_if_interrupted();

// Forwards every event to `inner`, checking for a signal first.
class InterruptibleProgress final : public ProgressSink {
public:
  explicit InterruptibleProgress(ProgressSink& inner) : inner_(inner) {}
  void begin(const std::string& step, long total) override;
  void advance(long done) override;
  void end() override;
  void note(const std::string& text) override { inner_.note(text); }
  void metrics(const std::string& name, const Metrics& values) override { inner_.metrics(name, values); }
  void item_started(std::size_t index, std::size_t count, const std::string& input) override {
    inner_.item_started(index, count, input);
  }
  void item_finished(std::size_t index, std::size_t count, const ItemOutcome& outcome) override {
    inner_.item_finished(index, count, outcome);
  }
  std::unique_ptr<ProgressSink> for_item(const std::string& item) override;

private:
  ProgressSink& inner_;
};

}  // namespace voiceface
