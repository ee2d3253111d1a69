// AtomicOutput: readers never see half a file; a failure leaves the target as it was.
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

std::string read(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(AtomicOutput, WritesBesideTheTargetAndRenamesOnCommit) {
  ScratchDir dir;
  {
    AtomicOutput out(dir / "take.mp4");
    EXPECT_EQ(out.temp_path().parent_path(), dir.path());
    const std::string name = out.temp_path().filename().string();
    EXPECT_EQ(name.front(), '.');                     // hidden while it is written
    EXPECT_EQ(out.temp_path().extension(), ".mp4");   // libraries that pick by extension still do
    write_text(out.temp_path(), "complete");
    EXPECT_FALSE(fs::exists(dir / "take.mp4"));
    out.commit();
  }
  EXPECT_EQ(read(dir / "take.mp4"), "complete");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(AtomicOutput, AFailureLeavesTheTargetAsItWasAndNoTemporary) {
  ScratchDir dir;
  write_text(dir / "take.mp4", "the user's");
  try {
    AtomicOutput out(dir / "take.mp4", Overwrite::allow);
    write_text(out.temp_path(), "half");
    throw std::runtime_error("the encoder failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(read(dir / "take.mp4"), "the user's");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(AtomicOutput, RefusesAnExistingTargetUnlessAllowedAndAMissingDirectory) {
  ScratchDir dir;
  write_text(dir / "take.mp4", "x");
  EXPECT_THROW(AtomicOutput(dir / "take.mp4"), OutputError);
  EXPECT_NO_THROW(AtomicOutput(dir / "take.mp4", Overwrite::allow));
  EXPECT_THROW(AtomicOutput(dir / "missing" / "take.mp4", Overwrite::allow), OutputError);
  fs::create_directory(dir / "adir");
  EXPECT_THROW(AtomicOutput(dir / "adir", Overwrite::allow), OutputError);
  EXPECT_NO_THROW(ensure_writable_directory(dir / "made/here", true));
  EXPECT_TRUE(fs::is_directory(dir / "made/here"));
  EXPECT_THROW(ensure_writable_directory(dir / "take.mp4", false), OutputError);
}

}  // namespace
}  // namespace voiceface
