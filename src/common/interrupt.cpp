#include "common/interrupt.h"

#include <csignal>

#include <atomic>
#include <cstring>

namespace voiceface {
namespace {

std::atomic<int> g_signal{0};

extern "C" void record_signal(int signal) {
  int expected = 0;
  g_signal.compare_exchange_strong(expected, signal);  // the first signal is the one reported
}

// Owns the sink it wraps (the item's sink from the inner sink) and checks like its parent.
class OwningInterruptible final : public ProgressSink {
public:
  explicit OwningInterruptible(std::unique_ptr<ProgressSink> inner) : inner_(std::move(inner)), checked_(*inner_) {}
  void begin(const std::string& step, long total) override { checked_.begin(step, total); }
  void advance(long done) override { checked_.advance(done); }
  void end() override { checked_.end(); }
  void note(const std::string& text) override { checked_.note(text); }
  void metrics(const std::string& name, const Metrics& values) override { checked_.metrics(name, values); }

private:
  std::unique_ptr<ProgressSink> inner_;
  InterruptibleProgress checked_;
};

}  // namespace

Interrupted::Interrupted(int signal)
    : std::runtime_error(std::string("interrupted by ") + (signal == SIGINT ? "SIGINT" : signal == SIGTERM ? "SIGTERM" : "a signal")),
      signal_(signal) {}

void install_interrupt_handlers() {
  struct sigaction action;
  std::memset(&action, 0, sizeof action);
  action.sa_handler = record_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

int interrupt_signal() { return g_signal.load(); }

void throw_if_interrupted() {
  if (const int signal = g_signal.load()) throw Interrupted(signal);
}

void InterruptibleProgress::begin(const std::string& step, long total) {
  throw_if_interrupted();
  inner_.begin(step, total);
}

void InterruptibleProgress::advance(long done) {
  throw_if_interrupted();
  inner_.advance(done);
}

void InterruptibleProgress::end() {
  throw_if_interrupted();
  inner_.end();
}

std::unique_ptr<ProgressSink> InterruptibleProgress::for_item(const std::string& item) {
  return std::make_unique<OwningInterruptible>(inner_.for_item(item));
}

}  // namespace voiceface
