// `voiceface predict` and `voiceface make` end to end with the built-in model, as a user
// runs them: real RAVDESS speech in, an OpenFace-format track or a finished MP4 out.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli/cli_support.h"
#include "mux/mp4_probe.h"
#include "track/openface_csv.h"

namespace voiceface::testing {
namespace {
namespace fs = std::filesystem;

const std::vector<std::string> kDefaultAus{"AU06", "AU12", "AU25", "AU26"};

fs::path default_model_file() { return source_dir() / "src" / "model" / "default" / "voiceface-default.vfm"; }

void expect_track_in_range(const AuTrack& track) {
  for (std::int64_t n = 0; n < track.frames(); ++n)
    for (std::size_t a = 0; a < track.au_names().size(); ++a) {
      EXPECT_GE(track.value(n, a), 0.0f);
      EXPECT_LE(track.value(n, a), 5.0f);
    }
}

TEST(PredictCommand, RealTakeGivesOneFramePerVideoFrame) {
  const RavdessTake take = shortest_take();
  const Wav wav = read_wav(take.audio);
  ScratchDir dir;
  const std::vector<std::string> args{"--quiet", "predict", take.audio.string(), "-o", (dir / "track.csv").string()};
  const RunResult result = run_voiceface(args);
  ASSERT_EQ(result.exit_code, 0) << show(args, result);

  const AuTrack track = read_openface_csv(dir / "track.csv");
  EXPECT_EQ(track.rate(), (FrameRate{30, 1}));
  EXPECT_EQ(track.frames(), frames_covering(wav.frames(), wav.sample_rate, FrameRate{30, 1}));
  EXPECT_EQ(track.au_names(), kDefaultAus);
  expect_track_in_range(track);
  // A real take moves the mouth: the jaw is not a constant.
  const std::size_t jaw = *track.index_of("AU26");
  float lowest = 5, highest = 0;
  for (std::int64_t n = 0; n < track.frames(); ++n) {
    lowest = std::min(lowest, track.value(n, jaw));
    highest = std::max(highest, track.value(n, jaw));
  }
  EXPECT_GT(highest - lowest, 0.3f);
}

TEST(PredictCommand, OtherFrameRatesAndStdout) {
  const RavdessTake take = shortest_take();
  const Wav wav = read_wav(take.audio);
  const std::vector<std::string> args{"--quiet", "predict", take.audio.string(), "-o", "-", "--fps", "29.97"};
  const RunResult result = run_voiceface(args);
  ASSERT_EQ(result.exit_code, 0) << show(args, result);
  ScratchDir dir;
  write_text(dir / "stdout.csv", result.out);
  const AuTrack track = read_openface_csv(dir / "stdout.csv");
  EXPECT_EQ(track.frames(), frames_covering(wav.frames(), wav.sample_rate, FrameRate{30000, 1001}));
  EXPECT_EQ(track.rate(), (FrameRate{30000, 1001}));
}

TEST(PredictCommand, NamedModelFileGivesTheSameTrackAsTheBuiltInOne) {
  const RavdessTake take = shortest_take();
  ScratchDir dir;
  const RunResult builtin = run_voiceface({"--quiet", "predict", take.audio.string(), "-o", "-"});
  const RunResult named =
      run_voiceface({"--quiet", "predict", take.audio.string(), "-o", "-", "--model", default_model_file().string()});
  ASSERT_EQ(builtin.exit_code, 0) << builtin.err;
  ASSERT_EQ(named.exit_code, 0) << named.err;
  EXPECT_EQ(builtin.out, named.out);
}

TEST(PredictCommand, BadModelFileIsBadInputAndLeavesNothing) {
  const RavdessTake take = shortest_take();
  ScratchDir dir;
  write_text(dir / "model.vfm", "this is not a model");
  const std::vector<std::string> args{"predict", take.audio.string(), "-o", (dir / "track.csv").string(),
                                      "--model", (dir / "model.vfm").string()};
  const RunResult result = run_voiceface(args);
  EXPECT_EQ(result.exit_code, 3) << show(args, result);
  EXPECT_NE(result.err.find("model.vfm"), std::string::npos) << result.err;
  EXPECT_EQ(list_dir(dir.path()), std::vector<std::string>{"model.vfm"});
}

TEST(MakeCommand, SpeechToFinishedVideo) {
  const RavdessTake take = shortest_take();
  const Wav wav = read_wav(take.audio);
  ScratchDir dir;
  const std::vector<std::string> args{"--quiet", "make", take.audio.string(), "-o", (dir / "face.mp4").string(),
                                      "--save-track", (dir / "face.csv").string()};
  const RunResult result = run_voiceface(args);
  ASSERT_EQ(result.exit_code, 0) << show(args, result);

  const Mp4Info info = probe_mp4(dir / "face.mp4");
  const std::int64_t frames = frames_covering(wav.frames(), wav.sample_rate, FrameRate{30, 1});
  expect_finished_video(info, 512, 512, frames, wav.sample_rate);

  // The saved track is the one the video was drawn from: same frame count.
  EXPECT_EQ(read_openface_csv(dir / "face.csv").frames(), frames);
  EXPECT_EQ(list_dir(dir.path()), (std::vector<std::string>{"face.csv", "face.mp4"}));
}

TEST(MakeCommand, BatchWritesOneVideoPerInput) {
  const RavdessTake first = shortest_take(), second = second_shortest_take();
  ScratchDir dir;
  const fs::path out = dir / "clips";
  const std::vector<std::string> args{"--quiet", "make", first.audio.string(), second.audio.string(),
                                      "--out-dir", out.string(), "--size", "256x256"};
  const RunResult result = run_voiceface(args);
  ASSERT_EQ(result.exit_code, 0) << show(args, result);
  const std::vector<std::string> expected{first.audio.stem().string() + ".mp4", second.audio.stem().string() + ".mp4"};
  std::vector<std::string> sorted = expected;
  std::sort(sorted.begin(), sorted.end());
  EXPECT_EQ(list_dir(out), sorted);
  for (const auto& name : expected) {
    const Mp4Info info = probe_mp4(out / name);
    ASSERT_TRUE(info.video());
    EXPECT_EQ(info.video()->width, 256);
  }
}

TEST(MakeCommand, SeveralInputsNeedAnOutputDirectory) {
  const RavdessTake first = shortest_take(), second = second_shortest_take();
  ScratchDir dir;
  const std::vector<std::string> args{"make", first.audio.string(), second.audio.string(), "-o",
                                      (dir / "x.mp4").string()};
  const RunResult result = run_voiceface(args);
  EXPECT_EQ(result.exit_code, 2) << show(args, result);
  EXPECT_TRUE(list_dir(dir.path()).empty());
}

}  // namespace
}  // namespace voiceface::testing

namespace voiceface::testing {
namespace {

// TTS leaves digital silence between its phrases; the mouth must rest there (docs/model.md,
// "The mouth rests in the pauses"), measured by `voiceface check` as a user would.
TEST(PredictCommand, TtsSpeechKeepsTheMouthClosedInItsSilences) {
  if (run_program("espeak-ng", {"--version"}).exit_code != 0) GTEST_SKIP() << "espeak-ng is not installed";
  ScratchDir dir;
  int silent = 0, open = 0;
  for (const auto& [voice, text] :
       {std::pair<std::string, std::string>{"en-us", "The weather is lovely today. Shall we walk to the park?"},
        {"de", "Guten Morgen. Wie geht es dir heute? Mir geht es gut, danke."}}) {
    const fs::path wav = dir / (voice + ".wav"), csv = dir / (voice + ".csv");
    ASSERT_EQ(run_program("espeak-ng", {"-v", voice, "-w", wav.string(), text}).exit_code, 0);
    const std::vector<std::string> predict{"--threads", "1", "predict", wav.string(), "-o", csv.string()};
    const RunResult predicted = run_voiceface(predict);
    ASSERT_EQ(predicted.exit_code, 0) << show(predict, predicted);
    const std::vector<std::string> check{"check", wav.string(), csv.string(), "--json"};
    const RunResult checked = run_voiceface(check);
    ASSERT_EQ(checked.exit_code, 0) << show(check, checked);
    const nlohmann::json report = nlohmann::json::parse(checked.out);
    silent += report["frames"]["silent"].get<int>();
    open += report["frames"]["silent_open"].get<int>();
    // The lag: within two frames (docs/model.md gives the figures per voice).
    EXPECT_LT(std::abs(report["lag_ms"].get<double>()), 2 * 1000.0 / 30) << voice;
  }
  EXPECT_GE(silent, 20);
  EXPECT_LE(open, silent * 3 / 100) << open << " of " << silent << " silent frames with the mouth open";
}

}  // namespace
}  // namespace voiceface::testing
