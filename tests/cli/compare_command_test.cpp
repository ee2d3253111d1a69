// `voiceface compare` with two CSV track sources (OpenFace's track of the take and
// another actor's), and `voiceface rig-sheet`.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "cli/cli_support.h"
#include "mux/mp4_probe.h"
#include "render/compare_layout.h"
#include "render/face_style.h"

namespace voiceface::testing {
namespace {
namespace fs = std::filesystem;

std::vector<std::string> compare_args(const fs::path& audio, const std::string& first_label,
                                      std::vector<std::string> more) {
  std::vector<std::string> args{"compare", "--audio", audio.string(),
                                "--track", first_label + "=" + shortest_take().labels.string(),
                                "--track", "Other=" + second_shortest_take().labels.string()};
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

TEST(CompareCommand, TwoTracksOfARealTakeToMp4) {
  const RavdessTake take = shortest_take();
  ScratchDir dir;
  const fs::path out = dir / "cmp.mp4";
  const auto args = compare_args(take.audio, "OpenFace", {"-o", out.string()});
  const RunResult run = run_voiceface(args);
  ASSERT_EQ(run.exit_code, 0) << show(args, run);
  EXPECT_EQ(list_dir(dir.path()), std::vector<std::string>{"cmp.mp4"});

  // The other take has a different length: both tracks are retimed to this audio.
  ASSERT_NE(take.frames, second_shortest_take().frames);
  const Wav source = read_wav(take.audio);
  const std::int64_t frames = frames_covering(source.frames(), source.sample_rate, FrameRate{30, 1});
  const Mp4Info info = probe_mp4(out);
  ASSERT_EQ(info.streams.size(), 2u);
  expect_finished_video(info, 1280, 720, frames, source.sample_rate);  // the layout's default size
  ASSERT_TRUE(info.video());
  EXPECT_EQ(info.video()->frame_rate, (FrameRate{30, 1}));
  const std::vector<float> decoded = decode_audio_mono(out);
  EXPECT_GT(best_alignment(source.mono, decoded, 64).correlation, 0.95);
}

TEST(CompareCommand, LabelsComeFromTheCommandLineAndSitInTheirBoxes) {
  ScratchDir dir;
  const fs::path audio = audio_excerpt(shortest_take().audio, 0.1, dir / "clip.wav");
  auto first_frame = [&](const std::string& label) {
    const fs::path frames = dir / label;
    const auto args = compare_args(audio, label, {"--png-dir", frames.string()});
    const RunResult run = run_voiceface(args);
    EXPECT_EQ(run.exit_code, 0) << show(args, run);
    return read_png(frames / "frame_000001.png");
  };
  const cv::Mat openface = first_frame("OpenFace"), renamed = first_frame("Xyzzy");
  ASSERT_FALSE(openface.empty());
  ASSERT_FALSE(renamed.empty());
  ASSERT_EQ(openface.size(), cv::Size(1280, 720));

  // Where the layout puts the labels at this size for two tracks, and their colours.
  std::vector<render::LabelledTrack> two;
  for (const char* label : {"a", "b"}) two.push_back({label, AuTrack(FrameRate{30, 1}, {"AU12"}, 3)});
  const render::CompareRenderer layout({1280, 720}, two, render::builtin_style("friendly"));
  const cv::Rect first_label = layout.label_boxes().at(0), second_label = layout.label_boxes().at(1);

  // Renaming the first track changes its label's pixels and nothing else (give or take
  // the anti-aliased fringe of the glyphs, which may spill a pixel past the box).
  const cv::Rect changed = differing_box(openface, renamed);
  ASSERT_GT(changed.area(), 0) << "the label given on the command line is not drawn";
  const cv::Rect label_area(first_label.x - 2, first_label.y - 2, first_label.width + 4, first_label.height + 4);
  EXPECT_EQ(changed & label_area, changed) << "changed " << changed << ", label box " << first_label;

  // Each label is drawn in its track's colour (bold text has solid cores).
  EXPECT_GT(count_near(openface, layout.track_colour(0), 8, first_label), 50);
  EXPECT_GT(count_near(openface, layout.track_colour(1), 8, second_label), 50);
  EXPECT_EQ(count_near(openface, layout.track_colour(1), 8, first_label), 0);
}

TEST(CompareCommand, TrackWithoutAFileIsAUsageError) {
  ScratchDir dir;
  const fs::path out = dir / "cmp.mp4";
  const std::vector<std::string> args{"compare", "--audio", shortest_take().audio.string(), "--track", "OpenFace=",
                                      "-o", out.string()};
  const RunResult run = run_voiceface(args);
  EXPECT_EQ(run.exit_code, 2) << show(args, run);
  EXPECT_NE(run.err.find("OpenFace="), std::string::npos) << run.err;
  EXPECT_TRUE(list_dir(dir.path()).empty());
}

TEST(RigSheetCommand, WritesAPngOfThePosesAtTheTileSize) {
  ScratchDir dir;
  auto sheet = [&](const std::string& name, std::vector<std::string> more) {
    std::vector<std::string> args{"rig-sheet", "-o", (dir / name).string()};
    args.insert(args.end(), more.begin(), more.end());
    const RunResult run = run_voiceface(args);
    EXPECT_EQ(run.exit_code, 0) << show(args, run);
    EXPECT_TRUE(has_png_signature(dir / name));
    return read_png(dir / name);
  };
  const cv::Mat big = sheet("sheet.png", {});
  const cv::Mat small = sheet("small.png", {"--tile", "128", "--style", "anime"});
  EXPECT_EQ(list_dir(dir.path()), (std::vector<std::string>{"sheet.png", "small.png"}));
  ASSERT_FALSE(big.empty());
  ASSERT_FALSE(small.empty());
  // Twelve poses in four columns of 256 px tiles (the default), captions under each row.
  EXPECT_GT(big.cols, 4 * 256);
  EXPECT_LT(big.cols, 4 * 300);
  EXPECT_GT(big.rows, 3 * 256);
  EXPECT_LT(big.rows, 3 * 320);
  // Half the tile, about half the sheet.
  EXPECT_NEAR(static_cast<double>(small.cols) / big.cols, 0.5, 0.05);
  EXPECT_NEAR(static_cast<double>(small.rows) / big.rows, 0.5, 0.05);
}

}  // namespace
}  // namespace voiceface::testing
