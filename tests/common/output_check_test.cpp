// The one check every job makes before its long work: what it accepts and refuses, and
// that it creates nothing.
#include <gtest/gtest.h>

#include <fstream>

#include "common/atomic_output.h"
#include "common/error.h"
#include "support/test_support.h"

namespace voiceface {
namespace {
namespace fs = std::filesystem;
using voiceface::testing::ScratchDir;
using voiceface::testing::write_text;

TEST(CheckOutputs, AcceptsNewFilesAndDirectoriesAndCreatesNothing) {
  ScratchDir dir;
  EXPECT_NO_THROW(check_outputs({{dir / "a.mp4", false}, {dir / "frames", true}, {dir / "s.png", false}}, Overwrite::refuse));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(CheckOutputs, RefusesWhatExistsUnlessOverwriteAndNamesIt) {
  ScratchDir dir;
  write_text(dir / "a.mp4", "mine");
  try {
    check_outputs({{dir / "new.csv", false}, {dir / "a.mp4", false}}, Overwrite::refuse);
    FAIL() << "no error";
  } catch (const OutputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "a.mp4").string() + ": already exists (pass --overwrite to replace it)");
  }
  EXPECT_NO_THROW(check_outputs({{dir / "a.mp4", false}}, Overwrite::allow));
  fs::create_directory(dir / "frames");
  write_text(dir / "frames/frame_000001.png", "x");
  EXPECT_THROW(check_outputs({{dir / "frames", true}}, Overwrite::refuse), OutputError);
  EXPECT_NO_THROW(check_outputs({{dir / "frames", true}}, Overwrite::allow));
  std::ifstream kept(dir / "a.mp4");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(kept), {}), "mine");
}

TEST(CheckOutputs, RefusesMissingDirectoriesFilesInTheWayAndTheSameOutputTwice) {
  ScratchDir dir;
  EXPECT_THROW(check_outputs({{dir / "missing/a.mp4", false}}, Overwrite::allow), OutputError);
  fs::create_directory(dir / "d");
  EXPECT_THROW(check_outputs({{dir / "d", false}}, Overwrite::allow), OutputError);  // a directory where a file goes
  write_text(dir / "f", "x");
  EXPECT_THROW(check_outputs({{dir / "f", true}}, Overwrite::allow), OutputError);  // a file where a directory goes
  EXPECT_THROW(check_outputs({{dir / "a.mp4", false}, {dir / "./a.mp4", false}}, Overwrite::allow), UsageError);
}

}  // namespace
}  // namespace voiceface
