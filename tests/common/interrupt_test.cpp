// A signal stops the work at its next progress event; nothing else is disturbed.
#include <gtest/gtest.h>

#include <csignal>

#include "common/interrupt.h"

namespace voiceface {
namespace {

struct Counting final : ProgressSink {
  int events = 0;
  std::string last_note;
  void begin(const std::string&, long) override { ++events; }
  void advance(long) override { ++events; }
  void end() override { ++events; }
  void note(const std::string& text) override { last_note = text; }
};

TEST(Interrupt, ProgressAfterASignalThrowsInterruptedWithTheSignal) {
  install_interrupt_handlers();
  Counting inner;
  InterruptibleProgress progress(inner);
  progress.begin("render", 10);
  progress.advance(1);
  EXPECT_EQ(inner.events, 2);
  EXPECT_EQ(interrupt_signal(), 0);
  std::raise(SIGTERM);  // recorded, not fatal
  EXPECT_EQ(interrupt_signal(), SIGTERM);
  try {
    progress.advance(2);
    FAIL() << "no Interrupted";
  } catch (const Interrupted& e) {
    EXPECT_EQ(e.signal(), SIGTERM);
    EXPECT_STREQ(e.what(), "interrupted by SIGTERM");
  }
  EXPECT_EQ(inner.events, 2);  // the event that noticed it was not forwarded
  progress.note("still said");  // notes are not work: they pass
  EXPECT_EQ(inner.last_note, "still said");
  EXPECT_THROW(progress.for_item("x")->begin("predict", 1), Interrupted);
}

}  // namespace
}  // namespace voiceface
