// The render stage's orchestration below the command line: check_outputs() refuses bad
// targets before any work, and write_outputs() writes MP4 + PNG frames + contact sheet
// all or nothing, with progress. Frames here are flat grey levels that encode their
// number, so every written frame can be traced back to the call that drew it.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "common/error.h"
#include "common/interrupt.h"
#include "mux/mp4_probe.h"
#include "pipeline/render_job.h"
#include "support/test_support.h"

namespace voiceface {
namespace {
namespace fs = std::filesystem;
using testing::ScratchDir;
using testing::tone;

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}


// Records what a job reports.
class RecordingProgress final : public ProgressSink {
public:
  void begin(const std::string& step, long total) override { log.push_back("begin " + step + " " + std::to_string(total)); }
  void advance(long done) override { advances.push_back(done); }
  void end() override { log.push_back("end"); }
  std::vector<std::string> log;
  std::vector<long> advances;
};

constexpr int kGreyStep = 8;  // frame n is grey level n * kGreyStep

class WriteOutputs : public ::testing::Test {
protected:
  FrameFunction grey_frames(std::int64_t fail_at = -1) {
    return [this, fail_at](std::int64_t n) -> const cv::Mat& {
      if (n == fail_at) throw std::runtime_error("drawing failed at frame " + std::to_string(n));
      frame_.create(kSize, CV_8UC3);
      frame_.setTo(cv::Scalar::all(static_cast<double>(n * kGreyStep)));
      return frame_;
    };
  }
  OutputOptions all_outputs() const {
    OutputOptions outputs;
    outputs.video = dir_ / "out.mp4";
    outputs.png_dir = dir_ / "frames";
    outputs.contact_sheet = dir_ / "sheet.png";
    outputs.contact_sheet_frames = 4;
    return outputs;
  }
  static inline const cv::Size kSize{128, 96};
  ScratchDir dir_;
  cv::Mat frame_;
};

TEST_F(WriteOutputs, WritesEveryRequestedOutputWithProgress) {
  const AudioClip audio = tone(1.0);
  RecordingProgress progress;
  write_outputs(ClipSource(audio), FrameRate{30, 1}, 30, kSize, grey_frames(), all_outputs(), progress);
  EXPECT_EQ(names_in(dir_.path()), (std::vector<std::string>{"frames", "out.mp4", "sheet.png"}));

  EXPECT_EQ(progress.log, (std::vector<std::string>{"begin render+encode 30", "end"}));
  ASSERT_EQ(progress.advances.size(), 30u);
  for (std::size_t i = 0; i < progress.advances.size(); ++i) EXPECT_EQ(progress.advances[i], static_cast<long>(i + 1));

  const testing::Mp4Info info = testing::probe_mp4(dir_ / "out.mp4");
  ASSERT_TRUE(info.video() && info.audio());
  EXPECT_EQ(info.video()->decoded_frames, 30);
  EXPECT_EQ(info.video()->width, kSize.width);

  const std::vector<std::string> frames = names_in(dir_ / "frames");
  ASSERT_EQ(frames.size(), 30u);
  for (int n = 0; n < 30; ++n) {
    const cv::Mat png = cv::imread((dir_ / "frames" / frames[static_cast<std::size_t>(n)]).string());
    ASSERT_EQ(png.size(), kSize);
    EXPECT_EQ(png.at<cv::Vec3b>(10, 10), cv::Vec3b::all(static_cast<uchar>(n * kGreyStep))) << frames[n];
  }
  // Four sampled frames, the first and the last among them, in one row.
  const cv::Mat sheet = cv::imread((dir_ / "sheet.png").string());
  ASSERT_FALSE(sheet.empty());
  EXPECT_GT(sheet.cols, 4 * kSize.width);
  EXPECT_LT(sheet.rows, 2 * kSize.height);
}

TEST_F(WriteOutputs, AFailureHalfWayLeavesNoOutputAndNoTemporary) {
  const AudioClip audio = tone(1.0);
  NullProgress progress;
  EXPECT_THROW(write_outputs(ClipSource(audio), FrameRate{30, 1}, 30, kSize, grey_frames(12), all_outputs(), progress),
               std::runtime_error);
  EXPECT_TRUE(names_in(dir_.path()).empty()) << ::testing::PrintToString(names_in(dir_.path()));
}

// Frames are drawn on a thread of their own, a few ahead of the encoder: what goes wrong
// on either side stops both and comes out of write_outputs as it was thrown.
TEST_F(WriteOutputs, ADrawingErrorComesOutWithItsTypeAndMessage) {
  const AudioClip audio = tone(1.0);
  NullProgress progress;
  const FrameFunction failing = [](std::int64_t n) -> const cv::Mat& {
    throw InputError("style.json: cannot draw frame " + std::to_string(n));
  };
  try {
    write_outputs(ClipSource(audio), FrameRate{30, 1}, 30, kSize, failing, all_outputs(), progress);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "style.json: cannot draw frame 0");
  }
  EXPECT_TRUE(names_in(dir_.path()).empty());
}

// An interrupt is noticed at a progress event, on the caller's side (common/interrupt.h).
class StopAtFrame final : public ProgressSink {
public:
  explicit StopAtFrame(long frame) : frame_(frame) {}
  void begin(const std::string&, long) override {}
  void advance(long done) override {
    if (done == frame_) throw Interrupted(2);
  }
  void end() override {}

private:
  long frame_;
};

TEST_F(WriteOutputs, AStopOnTheEncodingSideStopsTheDrawingAndLeavesNothing) {
  const AudioClip audio = tone(10.0);
  std::atomic<std::int64_t> drawn{0};
  const FrameFunction grey = grey_frames();
  const FrameFunction counted = [&](std::int64_t n) -> const cv::Mat& {
    ++drawn;
    return grey(n);
  };
  StopAtFrame progress(5);
  EXPECT_THROW(write_outputs(ClipSource(audio), FrameRate{30, 1}, 300, kSize, counted, all_outputs(), progress), Interrupted);
  // The drawing ran at most a small queue ahead of frame 5, not on to frame 300.
  EXPECT_GE(drawn.load(), 5);
  EXPECT_LE(drawn.load(), 16);
  EXPECT_TRUE(names_in(dir_.path()).empty()) << ::testing::PrintToString(names_in(dir_.path()));
}

TEST_F(WriteOutputs, AnExistingFrameDirectoryKeepsTheUsersOtherFiles) {
  fs::create_directory(dir_ / "frames");
  testing::write_text(dir_ / "frames" / "notes.txt", "mine");
  testing::write_text(dir_ / "frames" / "frame_000001.png", "an old frame");
  OutputOptions outputs;
  outputs.png_dir = dir_ / "frames";
  outputs.overwrite = Overwrite::allow;
  NullProgress progress;
  write_outputs(ClipSource(tone(0.1)), FrameRate{30, 1}, 3, kSize, grey_frames(), outputs, progress);
  EXPECT_EQ(names_in(dir_ / "frames"),
            (std::vector<std::string>{"frame_000001.png", "frame_000002.png", "frame_000003.png", "notes.txt"}));
  EXPECT_FALSE(cv::imread((dir_ / "frames" / "frame_000001.png").string()).empty());  // replaced by a real frame
  EXPECT_EQ(names_in(dir_.path()), std::vector<std::string>{"frames"});  // no temporary directory left
}

TEST_F(WriteOutputs, NoFramesIsAnInputErrorNamingTheAudio) {
  OutputOptions outputs;
  outputs.video = dir_ / "out.mp4";
  NullProgress progress;
  try {
    write_outputs(ClipSource(tone(0.0)), FrameRate{30, 1}, 0, kSize, grey_frames(), outputs, progress);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("tone: ", 0), 0u) << e.what();
  }
  EXPECT_TRUE(names_in(dir_.path()).empty());
}

// ---------------------------------------------------------------- check_outputs

TEST(CheckOutputs, AcceptsNewTargetsAndCreatesNothing) {
  ScratchDir dir;
  OutputOptions outputs;
  outputs.video = dir / "a.mp4";
  outputs.png_dir = dir / "frames";
  outputs.contact_sheet = dir / "sheet.png";
  EXPECT_NO_THROW(check_outputs(outputs));
  fs::create_directory(dir / "frames");  // an existing empty frame directory is fine too
  EXPECT_NO_THROW(check_outputs(outputs));
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"frames"});
  EXPECT_TRUE(names_in(dir / "frames").empty());
}

TEST(CheckOutputs, RefusesExistingFilesUnlessOverwriting) {
  ScratchDir dir;
  testing::write_text(dir / "a.mp4", "old");
  OutputOptions outputs;
  outputs.video = dir / "a.mp4";
  EXPECT_THROW(check_outputs(outputs), OutputError);
  outputs.overwrite = Overwrite::allow;
  EXPECT_NO_THROW(check_outputs(outputs));

  OutputOptions sheet;
  sheet.contact_sheet = dir / "a.mp4";
  EXPECT_THROW(check_outputs(sheet), OutputError);
}

TEST(CheckOutputs, FrameDirectoryProblems) {
  ScratchDir dir;
  auto check = [](const fs::path& png_dir, Overwrite overwrite) {
    OutputOptions outputs;
    outputs.png_dir = png_dir;
    outputs.overwrite = overwrite;
    check_outputs(outputs);
  };
  testing::write_text(dir / "file", "x");
  EXPECT_THROW(check(dir / "file", Overwrite::allow), OutputError);  // not a directory, even with overwrite
  fs::create_directory(dir / "full");
  testing::write_text(dir / "full" / "frame_000001.png", "x");
  EXPECT_THROW(check(dir / "full", Overwrite::refuse), OutputError);
  EXPECT_NO_THROW(check(dir / "full", Overwrite::allow));
  EXPECT_THROW(check(dir / "missing" / "frames", Overwrite::allow), OutputError);
  try {
    check(dir / "file" / "frames", Overwrite::refuse);
    FAIL() << "no exception";
  } catch (const OutputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "file").string() + ": not a directory");
  }
}

TEST(CheckOutputs, MissingDirectoriesNameTheDirectory) {
  ScratchDir dir;
  OutputOptions outputs;
  outputs.contact_sheet = dir / "missing" / "sheet.png";
  try {
    check_outputs(outputs);
    FAIL() << "no exception";
  } catch (const OutputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "missing").string() + ": output directory does not exist");
  }
  EXPECT_TRUE(names_in(dir.path()).empty());
}

}  // namespace
}  // namespace voiceface
