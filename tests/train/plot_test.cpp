// The experiment's plotting program: a PNG from CSV columns, and clear failures.
#include <gtest/gtest.h>

#include <fstream>

#include "support/test_support.h"

namespace {
namespace fs = std::filesystem;
using voiceface::testing::binary_dir;
using voiceface::testing::run_program;
using voiceface::testing::ScratchDir;
using voiceface::testing::write_text;

std::string plot_program() { return (binary_dir() / "voiceface_plot").string(); }

TEST(PlotProgram, DrawsTrainingLogsAndOpenFaceTracksToPng) {
  ScratchDir dir;
  write_text(dir / "log.csv", "epoch,val_motion\n1,0.5\n2,nan\n3,0.25\n4,0.2\n");
  // OpenFace's ", " separators, as the label files and `voiceface predict` write them.
  write_text(dir / "track.csv", "frame, timestamp, AU06_r\n1, 0.000, 0.10\n2, 0.033, 0.80\n3, 0.067, 0.40\n");
  const auto result = run_program(plot_program(), {"-o", (dir / "fig.png").string(), "--title", "t", "--logy",
                                                   "--series", "a=" + (dir / "log.csv").string() + ":epoch:val_motion",
                                                   "--series", "b=" + (dir / "track.csv").string() + ":frame:AU06_r"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  std::ifstream png(dir / "fig.png", std::ios::binary);
  char magic[8] = {};
  png.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
}

TEST(PlotProgram, NamesTheMissingColumn) {
  ScratchDir dir;
  write_text(dir / "log.csv", "epoch,val_motion\n1,0.5\n");
  const auto result = run_program(plot_program(), {"-o", (dir / "fig.png").string(), "--series",
                                                   "a=" + (dir / "log.csv").string() + ":epoch:nothing"});
  EXPECT_NE(result.exit_code, 0);
  EXPECT_NE(result.err.find("nothing"), std::string::npos) << result.err;
  EXPECT_FALSE(fs::exists(dir / "fig.png"));
}

}  // namespace
