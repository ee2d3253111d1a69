// Input that cannot be used (exit code 3) and outputs that cannot be written (exit code
// 4): each run names the file and the problem on stderr and leaves nothing behind, not
// even a temporary file.
#include <gtest/gtest.h>

#include <unistd.h>

#include <functional>
#include <sstream>

#include "cli/cli_support.h"
#include "mux/mp4_probe.h"

namespace voiceface::testing {
namespace {
namespace fs = std::filesystem;

// What a bad-input case runs: the files it made in `in`, and which one is at fault.
struct BadInputRun {
  fs::path audio, track;
  std::vector<std::string> extra;  // more options
  fs::path culprit;                // the file the message must name
};

struct BadInput {
  std::string name;
  std::function<BadInputRun(const fs::path& in)> make;
  std::string problem;  // what the message must say about it
};

// The first 0.3 s of a real take and its real track: every case breaks one thing.
BadInputRun good(const fs::path& in) {
  return {audio_excerpt(shortest_take().audio, 0.3, in / "speech.wav"), shortest_take().labels, {}, {}};
}

// Test names (and CTest's) show the case's name, not its bytes.
void PrintTo(const BadInput& c, std::ostream* out) { *out << c.name; }

class BadInputs : public ::testing::TestWithParam<BadInput> {};

TEST_P(BadInputs, ExitThreeNameTheFileAndWriteNothing) {
  ScratchDir in, out;
  const BadInputRun run_spec = GetParam().make(in.path());
  std::vector<std::string> args{"render", "--audio", run_spec.audio.string(), "--track", run_spec.track.string(),
                                "-o", (out / "face.mp4").string(), "--png-dir", (out / "frames").string(),
                                "--contact-sheet", (out / "sheet.png").string()};
  args.insert(args.end(), run_spec.extra.begin(), run_spec.extra.end());
  const RunResult run = run_voiceface(args);
  EXPECT_EQ(run.exit_code, 3) << show(args, run);
  EXPECT_NE(run.err.find(run_spec.culprit.string() + ": "), std::string::npos) << show(args, run);
  EXPECT_NE(run.err.find(GetParam().problem), std::string::npos) << show(args, run);
  EXPECT_TRUE(list_dir(out.path()).empty()) << ::testing::PrintToString(list_dir(out.path()));
}

// A copy of the take's real track with one AU12 value replaced.
BadInputRun garbage_number(const fs::path& in) {
  BadInputRun r = good(in);
  std::stringstream lines(read_bytes(shortest_take().labels));
  std::string text, line;
  for (int n = 1; std::getline(lines, line); ++n) {
    if (n == 6) {
      std::vector<std::string> fields;
      std::stringstream row(line);
      for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
      fields.at(13) = " 1.2.3";  // AU12_r
      line.clear();
      for (std::size_t i = 0; i < fields.size(); ++i) line += (i ? "," : "") + fields[i];
    }
    text += line + "\n";
  }
  r.track = r.culprit = in / "garbage.csv";
  write_text(r.track, text);
  return r;
}

INSTANTIATE_TEST_SUITE_P(
    Render, BadInputs,
    ::testing::Values(
        BadInput{"MissingAudio",
                 [](const fs::path& in) {
                   BadInputRun r = good(in);
                   r.audio = r.culprit = in / "missing.wav";
                   return r;
                 },
                 "no such file"},
        BadInput{"EmptyAudio",
                 [](const fs::path& in) {
                   BadInputRun r = good(in);
                   r.audio = r.culprit = in / "empty.wav";
                   write_text(r.audio, "");
                   return r;
                 },
                 "empty file"},
        BadInput{"WavCutInsideItsHeader",
                 [](const fs::path& in) {
                   BadInputRun r = good(in);
                   r.culprit = in / "cut.wav";
                   write_text(r.culprit, read_bytes(r.audio).substr(0, 30));  // RIFF header + part of 'fmt '
                   r.audio = r.culprit;
                   return r;
                 },
                 "header"},
        BadInput{"TextNamedWav",
                 [](const fs::path& in) {
                   BadInputRun r = good(in);
                   r.audio = r.culprit = in / "notes.wav";
                   write_text(r.audio, "Kids are talking by the door.\nDogs are sitting by the door.\n");
                   return r;
                 },
                 "not an audio file"},
        BadInput{"MissingCsv",
                 [](const fs::path& in) {
                   BadInputRun r = good(in);
                   r.track = r.culprit = in / "missing.csv";
                   return r;
                 },
                 "no such file"},
        BadInput{"CsvWithoutAuColumns",
                 [](const fs::path& in) {
                   BadInputRun r = good(in);
                   r.track = r.culprit = in / "pose.csv";
                   write_text(r.track,
                              "frame, face_id, timestamp, confidence, success, pose_Tx, pose_Ty\n"
                              "1, 0, 0.000, 0.98, 1, 10.5, 3.2\n2, 0, 0.033, 0.98, 1, 10.6, 3.1\n");
                   return r;
                 },
                 "no AU intensity columns"},
        BadInput{"CsvWithGarbageNumbers", garbage_number, "'AU12_r': '1.2.3' is not a finite number"},
        BadInput{"BackgroundThatIsNotAnImage",
                 [](const fs::path& in) {
                   BadInputRun r = good(in);
                   r.culprit = in / "backdrop.png";
                   write_text(r.culprit, "not a picture");
                   r.extra = {"--background", r.culprit.string()};
                   return r;
                 },
                 "cannot read image"}),
    [](const ::testing::TestParamInfo<BadInput>& param) { return param.param.name; });

// ---------------------------------------------------------------- outputs

struct RenderRun {
  std::vector<std::string> args;
  RunResult result;
};

// Renders the first 0.3 s of the shortest take with `outputs` (speech.wav lives in its own
// directory, so output directories hold only what the command wrote).
class Outputs : public ::testing::Test {
protected:
  void SetUp() override { audio_ = audio_excerpt(shortest_take().audio, 0.3, in_ / "speech.wav"); }
  RenderRun render(const std::vector<std::string>& outputs) {
    RenderRun run;
    run.args = {"render", "--audio", audio_.string(), "--track", shortest_take().labels.string()};
    run.args.insert(run.args.end(), outputs.begin(), outputs.end());
    run.result = run_voiceface(run.args);
    return run;
  }
  // Exit code 4, and the message names `target` and says `problem`.
  static void expect_cannot_write(const RenderRun& run, const std::string& target, const std::string& problem) {
    EXPECT_EQ(run.result.exit_code, 4) << show(run.args, run.result);
    EXPECT_NE(run.result.err.find(target + ": "), std::string::npos) << show(run.args, run.result);
    EXPECT_NE(run.result.err.find(problem), std::string::npos) << show(run.args, run.result);
  }
  // Names in a system directory that this process's runs could have made.
  static std::vector<std::string> ours_in(const fs::path& dir, const std::string& stem) {
    std::vector<std::string> found;
    for (const auto& name : list_dir(dir))
      if (name.find(stem) != std::string::npos) found.push_back(name);
    return found;
  }

  ScratchDir in_, out_;
  fs::path audio_;
};

TEST_F(Outputs, DirectoryThatDoesNotExist) {
  const fs::path target = out_ / "missing" / "face.mp4";
  expect_cannot_write(render({"-o", target.string()}), (out_ / "missing").string(), "does not exist");
  EXPECT_TRUE(list_dir(out_.path()).empty());  // and it was not created
}

TEST_F(Outputs, ParentThatIsARegularFile) {
  write_text(out_ / "notes.txt", "a file, not a directory");
  expect_cannot_write(render({"-o", (out_ / "notes.txt" / "face.mp4").string()}), (out_ / "notes.txt").string(),
                      "not a directory");
  EXPECT_EQ(list_dir(out_.path()), std::vector<std::string>{"notes.txt"});
  EXPECT_EQ(read_bytes(out_ / "notes.txt"), "a file, not a directory");
}

// Root may write anywhere on disk, but not into /proc or /sys. Where they are mounted
// read-write (as here) the directory looks writable and the video's own temporary file is
// what cannot be created: the message still names the file asked for. Where they are
// mounted read-only (some containers), or for a user other than root, the directory check
// refuses first and names the directory.
TEST_F(Outputs, PseudoFileSystemsRootCannotWrite) {
  const std::string stem = "voiceface-test-" + std::to_string(::getpid());
  auto expect_refused = [&](const std::vector<std::string>& outputs, const fs::path& target, const std::string& problem) {
    const RenderRun run = render(outputs);
    EXPECT_EQ(run.result.exit_code, 4) << show(run.args, run.result);
    const bool names_target = run.result.err.find(target.string() + ": " + problem) != std::string::npos;
    const bool names_directory =
        run.result.err.find(target.parent_path().string() + ": output directory is not writable") != std::string::npos;
    EXPECT_TRUE(names_target || names_directory) << show(run.args, run.result);
    EXPECT_TRUE(ours_in(target.parent_path(), stem).empty()) << ::testing::PrintToString(ours_in(target.parent_path(), stem));
  };
  for (const fs::path& dir : {fs::path("/proc"), fs::path("/sys")})
    expect_refused({"-o", (dir / (stem + ".mp4")).string()}, dir / (stem + ".mp4"), "cannot write the video");
  const fs::path frames = fs::path("/proc") / (stem + "-frames");
  expect_refused({"--png-dir", frames.string()}, frames, "cannot create");
}

TEST_F(Outputs, ExistingFileIsKeptWithoutOverwriteAndReplacedWithIt) {
  const fs::path target = out_ / "face.mp4";
  write_text(target, "an older video the user cares about");
  const RenderRun refused = render({"-o", target.string()});
  expect_cannot_write(refused, target.string(), "already exists");
  EXPECT_NE(refused.result.err.find("--overwrite"), std::string::npos) << refused.result.err;  // says what to do
  EXPECT_EQ(read_bytes(target), "an older video the user cares about");
  EXPECT_EQ(list_dir(out_.path()), std::vector<std::string>{"face.mp4"});

  const RenderRun replaced = render({"-o", target.string(), "--overwrite"});
  ASSERT_EQ(replaced.result.exit_code, 0) << show(replaced.args, replaced.result);
  EXPECT_EQ(list_dir(out_.path()), std::vector<std::string>{"face.mp4"});
  const Mp4Info info = probe_mp4(target);  // a video now, 0.3 s at 30 fps
  ASSERT_TRUE(info.video());
  EXPECT_EQ(info.video()->decoded_frames, 9);
}

TEST_F(Outputs, NonEmptyFrameDirectoryIsKeptWithoutOverwrite) {
  const fs::path frames = out_ / "frames";
  fs::create_directory(frames);
  write_text(frames / "frame_000001.png", "the user's own");
  expect_cannot_write(render({"--png-dir", frames.string()}), frames.string(), "is not empty");
  EXPECT_EQ(list_dir(frames), std::vector<std::string>{"frame_000001.png"});
  EXPECT_EQ(read_bytes(frames / "frame_000001.png"), "the user's own");
  EXPECT_EQ(list_dir(out_.path()), std::vector<std::string>{"frames"});
}

}  // namespace
}  // namespace voiceface::testing
