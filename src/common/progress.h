#pragma once
// Progress reporting for long work. Stages report into a ProgressSink; the command line
// picks the sink (a terminal bar, JSON lines on stderr, or nothing). Libraries never
// print progress themselves.
#include <string>

namespace voiceface {

class ProgressSink {
public:
  virtual ~ProgressSink() = default;
  // A named step starts (e.g. "decode", "predict", "render"); `total` units of work.
  virtual void begin(const std::string& step, long total) = 0;
  // `done` of the step's `total` units are finished.
  virtual void advance(long done) = 0;
  // The step is finished.
  virtual void end() = 0;
};

// For callers that want no reports (tests, nested work).
class NullProgress final : public ProgressSink {
public:
  void begin(const std::string&, long) override {}
  void advance(long) override {}
  void end() override {}
};

}  // namespace voiceface
