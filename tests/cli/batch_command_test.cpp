// voiceface batch (and make with several inputs) end to end, on real TTS speech made by
// espeak-ng in several voices, rates and languages, in nested folders and several
// formats, with bad files mixed in: fault isolation and exit 5, the report, skipping on a
// rerun, resuming after SIGKILL, a clean stop on SIGINT, collisions, shards and manifests.
#include <gtest/gtest.h>

#include <signal.h>

#include <chrono>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "cli/cli_support.h"

namespace voiceface::testing {
namespace {
namespace fs = std::filesystem;

void speak(const fs::path& out, const std::string& voice, int rate, const std::string& text) {
  fs::create_directories(out.parent_path());
  const RunResult r = run_program("espeak-ng", {"-v", voice, "-s", std::to_string(rate), "-w", out.string(), text});
  if (r.exit_code != 0) throw std::runtime_error("espeak-ng failed: " + r.err);
}

// sox converts `from` into `to` (its format by extension), with `effects` after.
void sox(const fs::path& from, const fs::path& to, const std::vector<std::string>& effects = {}) {
  fs::create_directories(to.parent_path());
  std::vector<std::string> args{from.string(), to.string()};
  args.insert(args.end(), effects.begin(), effects.end());
  const RunResult r = run_program("sox", args);
  if (r.exit_code != 0) throw std::runtime_error("sox failed: " + r.err);
}

// in/ holds 8 good inputs (WAV, FLAC, MP3, 8 and 48 kHz, nested) and 3 bad ones, plus files
// that are no inputs at all (a README, a hidden copy, a track CSV).
struct TtsTree {
  ScratchDir dir;
  fs::path in = dir / "in";
  std::set<std::string> good = {"en/us.mp4", "en/uk-fast.mp4", "de/tag.mp4", "fr/bonjour.mp4",
                                "es/hola.mp4", "nested/deep/eight-k.mp4", "nested/wide.mp4", "flac/long.mp4"};
  std::set<std::string> bad = {"bad/text.mp4", "bad/empty.mp4", "bad/cut.mp4"};
  TtsTree() {
    speak(in / "en/us.wav", "en-us", 160, "The quick brown fox jumps over the lazy dog.");
    speak(in / "en/uk-fast.wav", "en-gb+f3", 220, "Kids are talking by the door.");
    speak(in / "de/tag.wav", "de", 150, "Guten Tag, wie geht es dir?");
    speak(in / "fr/bonjour.wav", "fr", 140, "Bonjour tout le monde.");
    speak(in / "es/hola.wav", "es", 170, "Hola, buenos dias.");
    speak(dir / "tmp/eight.wav", "en-us+m3", 150, "Eight kilohertz telephone speech.");
    sox(dir / "tmp/eight.wav", in / "nested/deep/eight-k.wav", {"rate", "8000"});
    speak(dir / "tmp/wide.wav", "en-us+f2", 150, "Forty eight kilohertz and compressed.");
    sox(dir / "tmp/wide.wav", dir / "tmp/wide48k.wav", {"rate", "48000"});
    const RunResult mp3 = run_program("ffmpeg", {"-nostdin", "-v", "error", "-i", (dir / "tmp/wide48k.wav").string(),
                                                 "-b:a", "64k", (in / "nested/wide.mp3").string()});
    if (mp3.exit_code != 0) throw std::runtime_error("ffmpeg failed: " + mp3.err);
    speak(dir / "tmp/long.wav", "en-us", 130, "Dogs are sitting by the door, and they are happy.");
    sox(dir / "tmp/long.wav", in / "flac/long.flac");
    fs::create_directories(in / "bad");
    write_text(in / "bad/text.wav", "this is not audio\n");
    write_text(in / "bad/empty.wav", "");
    write_text(in / "bad/cut.wav", read_bytes(in / "en/us.wav").substr(0, 30));
    write_text(in / "README.txt", "not an input\n");
    write_text(in / "en/us-track.csv", "not an input either\n");
    fs::create_directories(in / ".cache");
    fs::copy_file(in / "en/us.wav", in / ".cache/hidden.wav");
  }
};

// Every regular file below `dir`, relative, '/'-separated.
std::set<std::string> files_below(const fs::path& dir) {
  std::set<std::string> names;
  if (!fs::exists(dir)) return names;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) names.insert(e.path().lexically_relative(dir).generic_string());
  return names;
}

bool has_temporary(const fs::path& dir) {
  for (const auto& name : files_below(dir))
    if (fs::path(name).filename().string()[0] == '.') return true;
  return false;
}

// The report's rows by input: status and the whole row.
std::map<std::string, std::vector<std::string>> report_rows(const fs::path& report) {
  std::ifstream in(report);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "input,output,status,audio_seconds,wall_seconds,lag_ms,peak_r,open_in_silence,open_in_speech,"
                  "duration_diff_ms,error");
  std::map<std::string, std::vector<std::string>> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::string field;
    bool quoted = false;
    for (const char c : line) {
      if (c == '"') quoted = !quoted;
      else if (c == ',' && !quoted) fields.push_back(std::exchange(field, {}));
      else field += c;
    }
    fields.push_back(field);
    EXPECT_EQ(fields.size(), 11u) << line;
    rows[fields.at(0)] = fields;
  }
  return rows;
}

std::vector<std::string> batch_args(const TtsTree& tree, const fs::path& out, std::vector<std::string> more = {},
                                    const std::string& size = "128x128") {
  std::vector<std::string> args{"--threads", "2", "batch", tree.in.string(), "--out-dir", out.string(), "--size", size};
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

class Batch : public ::testing::Test {
protected:
  static void SetUpTestSuite() { tree_ = new TtsTree; }
  static void TearDownTestSuite() {
    delete tree_;
    tree_ = nullptr;
  }
  static TtsTree* tree_;
};
TtsTree* Batch::tree_ = nullptr;

TEST_F(Batch, DoesEveryGoodInputReportsTheBadOnesAndExitsFive) {
  ScratchDir out_root;
  const fs::path out = out_root / "clips", report = out_root / "report.csv";
  const auto args = batch_args(*tree_, out, {"--jobs", "2", "--report", report.string()});
  const RunResult run = run_voiceface(args);
  EXPECT_EQ(run.exit_code, 5) << show(args, run);
  // Outputs mirror the inputs' paths; the bad inputs and the non-inputs write nothing,
  // not even a directory.
  EXPECT_EQ(files_below(out), tree_->good);
  EXPECT_FALSE(fs::exists(out / "bad"));
  for (const std::string& name : tree_->good) {
    SCOPED_TRACE(name);
    const Mp4Info info = probe_mp4(out / name);
    ASSERT_TRUE(info.video() && info.audio());
    EXPECT_EQ(info.video()->width, 128);
    EXPECT_GT(info.video()->decoded_frames, 10);
  }
  // One row per input: done for the good, failed with the file and the problem for the bad.
  const auto rows = report_rows(report);
  EXPECT_EQ(rows.size(), tree_->good.size() + tree_->bad.size());
  for (const auto& [input, row] : rows) {
    const std::string name = fs::path(row[1]).lexically_relative(out).generic_string();
    if (tree_->good.count(name)) {
      EXPECT_EQ(row[2], "done") << input;
      EXPECT_GT(std::stod(row[3]), 0.5) << input;  // audio seconds
      EXPECT_TRUE(row[10].empty()) << input;
      // The sync report of the predicted track: a lag and shares, and a track that covers
      // the audio to within one 30 fps frame.
      for (std::size_t column = 5; column < 10; ++column) EXPECT_FALSE(row[column].empty()) << input << " column " << column;
      EXPECT_GE(std::stod(row[9]), 0.0) << input;
      EXPECT_LT(std::stod(row[9]), 1000.0 / 30) << input;
    } else {
      EXPECT_TRUE(tree_->bad.count(name)) << name;
      EXPECT_EQ(row[2], "failed") << input;
      EXPECT_NE(row[10].find(input + ": "), std::string::npos) << row[10];
      for (std::size_t column = 5; column < 10; ++column) EXPECT_TRUE(row[column].empty()) << input << " column " << column;
    }
  }
  EXPECT_NE(run.err.find("8 done, 0 skipped, 3 failed"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("failed: " + (tree_->in / "bad/text.wav").string() + ": not an audio file"), std::string::npos)
      << run.err;

  // A rerun skips everything that is there and tries the bad ones again; the report grows.
  const RunResult again = run_voiceface(args);
  EXPECT_EQ(again.exit_code, 5) << show(args, again);
  EXPECT_NE(again.err.find("0 done, 8 skipped, 3 failed"), std::string::npos) << again.err;
  std::ifstream lines(report);
  EXPECT_EQ(std::count(std::istreambuf_iterator<char>(lines), std::istreambuf_iterator<char>(), '\n'), 1 + 2 * 11);
}

TEST_F(Batch, ResumesAfterSigkillWithExactlyTheOutputsOfAnUninterruptedRun) {
  ScratchDir out_root;
  const fs::path out = out_root / "clips";
  const auto args = batch_args(*tree_, out, {"--jobs", "1"}, "512x512");
  bool saw_temporary = false;
  {
    BackgroundRun run(args);
    // Killed while an output is being written: its temporary file is there.
    for (int i = 0; i < 3000 && !saw_temporary; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      saw_temporary = has_temporary(out) && !files_below(out).empty();
    }
    run.signal(SIGKILL);
    EXPECT_EQ(run.wait().exit_code, 128 + SIGKILL);
  }
  ASSERT_TRUE(saw_temporary) << "the batch finished before it could be killed mid-output";
  EXPECT_TRUE(has_temporary(out));
  EXPECT_LT(files_below(out).size(), tree_->good.size() + 1);

  const RunResult rerun = run_voiceface(args);
  EXPECT_EQ(rerun.exit_code, 5) << show(args, rerun);
  EXPECT_EQ(files_below(out), tree_->good);  // no temporary file left, nothing missing
  for (const std::string& name : tree_->good) EXPECT_TRUE(probe_mp4(out / name).video()) << name;
}

TEST_F(Batch, SigintStopsCleanlyAndLeavesNoPartialFile) {
  ScratchDir out_root;
  const fs::path out = out_root / "clips";
  BackgroundRun run(batch_args(*tree_, out, {"--jobs", "1"}, "512x512"));
  bool writing = false;
  for (int i = 0; i < 3000 && !writing; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    writing = has_temporary(out);
  }
  ASSERT_TRUE(writing);
  run.signal(SIGINT);
  const RunResult result = run.wait();
  EXPECT_EQ(result.exit_code, 130) << result.err;
  EXPECT_NE(result.err.find("interrupted by SIGINT"), std::string::npos) << result.err;
  EXPECT_FALSE(has_temporary(out)) << ::testing::PrintToString(files_below(out));
  for (const std::string& name : files_below(out)) EXPECT_TRUE(probe_mp4(out / name).video()) << name;
  EXPECT_LT(files_below(out).size(), tree_->good.size());
}

TEST_F(Batch, ShardsCoverEveryInputExactlyOnce) {
  ScratchDir out_root;
  const fs::path out = out_root / "clips";
  std::map<std::string, int> seen;
  for (int shard = 0; shard < 3; ++shard) {
    const fs::path report = out_root / ("report-" + std::to_string(shard) + ".csv");
    const auto args = batch_args(*tree_, out, {"--shard", std::to_string(shard) + "/3", "--report", report.string()});
    const RunResult run = run_voiceface(args);
    EXPECT_TRUE(run.exit_code == 0 || run.exit_code == 5) << show(args, run);
    for (const auto& [input, row] : report_rows(report)) {
      ++seen[input];
      EXPECT_NE(row[2], "skipped") << input;  // no shard did another's work
    }
  }
  EXPECT_EQ(seen.size(), tree_->good.size() + tree_->bad.size());
  for (const auto& [input, count] : seen) EXPECT_EQ(count, 1) << input;
  EXPECT_EQ(files_below(out), tree_->good);
  const RunResult bad = run_voiceface(batch_args(*tree_, out, {"--shard", "3/3"}));
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
}

TEST_F(Batch, TwoInputsForOneOutputAreAUsageErrorBeforeAnyWork) {
  ScratchDir dir;
  fs::create_directories(dir / "a");
  fs::create_directories(dir / "b");
  fs::copy_file(tree_->in / "en/us.wav", dir / "a/take.wav");
  fs::copy_file(tree_->in / "de/tag.wav", dir / "b/take.flac");
  const std::vector<std::string> args{"batch", (dir / "a/take.wav").string(), (dir / "b/take.flac").string(),
                                      "--out-dir", (dir / "out").string()};
  const RunResult run = run_voiceface(args);
  EXPECT_EQ(run.exit_code, 2) << show(args, run);
  EXPECT_NE(run.err.find((dir / "a/take.wav").string()), std::string::npos) << run.err;
  EXPECT_NE(run.err.find((dir / "b/take.flac").string()), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST_F(Batch, ManifestRowsWithOutputsTracksAndStylesStayInsideTheOutputDirectory) {
  ScratchDir dir;
  fs::create_directories(dir / "list");
  const RavdessTake take = shortest_take();
  write_text(dir / "list/manifest.csv",
             "audio,output,style,gain,track\n"
             + (tree_->in / "en/us.wav").string() + ",,anime,AU12=1.5,\n"
             + "../in-copy.wav,named/by-hand,,," + "\n"
             + "\"" + take.audio.string() + "\",truth.mp4,,," + take.labels.string() + "\n");
  fs::copy_file(tree_->in / "de/tag.wav", dir / "in-copy.wav");
  const fs::path out = dir / "out";
  const fs::path report = dir / "report.csv";
  const std::vector<std::string> args{"batch", (dir / "list/manifest.csv").string(), "--out-dir", out.string(),
                                      "--size", "128x128", "--track-out", "--report", report.string()};
  const RunResult run = run_voiceface(args);
  EXPECT_EQ(run.exit_code, 0) << show(args, run);
  // An audio outside the manifest's directory gives OUT/NAME.mp4; `output` names it.
  EXPECT_EQ(files_below(out), (std::set<std::string>{"us.mp4", "us.csv", "named/by-hand.mp4", "named/by-hand.csv",
                                                     "truth.mp4", "truth.csv"}));
  // The row with a track renders that track, not a prediction: the CSV written is OpenFace's.
  EXPECT_NE(read_bytes(out / "truth.csv").find("AU45_r"), std::string::npos);
  // Its report row carries the sync report of the track the video shows (retimed to 30 fps
  // and to the audio's length), the same as `check` gives for the track written beside it.
  const auto rows = report_rows(report);
  ASSERT_EQ(rows.count(take.audio.string()), 1u);
  const std::vector<std::string>& row = rows.at(take.audio.string());
  const std::vector<std::string> check{"check", take.audio.string(), (out / "truth.csv").string(), "--json"};
  const RunResult checked = run_voiceface(check);
  ASSERT_EQ(checked.exit_code, 0) << show(check, checked);
  const nlohmann::json j = nlohmann::json::parse(checked.out);
  const char* names[] = {"lag_ms", "peak_r", "open_in_silence", "open_in_speech", "duration_diff_ms"};
  // The CSV keeps two decimals of each intensity: the figures agree to what that can move.
  const double tolerance[] = {1.0, 0.01, 0.02, 0.02, 0.05};
  for (std::size_t i = 0; i < 5; ++i) {
    ASSERT_FALSE(row[5 + i].empty()) << names[i];
    EXPECT_NEAR(std::stod(row[5 + i]), j[names[i]].get<double>(), tolerance[i]) << names[i];
  }

  // An output that climbs out of OUT is refused before any work.
  write_text(dir / "list/escape.csv", "audio,output\n" + (tree_->in / "en/us.wav").string() + ",../../evil.mp4\n");
  const RunResult escape = run_voiceface({"batch", (dir / "list/escape.csv").string(), "--out-dir", (dir / "out2").string()});
  EXPECT_EQ(escape.exit_code, 2) << escape.err;
  EXPECT_NE(escape.err.find("line 2"), std::string::npos) << escape.err;
  EXPECT_FALSE(fs::exists(dir / "evil.mp4"));
  EXPECT_FALSE(fs::exists(dir / "out2"));
}

TEST_F(Batch, CompareMakesEveryRowASideBySideOfTruthAndModelWithAJsonlReport) {
  ScratchDir dir;
  const RavdessTake a = shortest_take(), b = second_shortest_take();
  write_text(dir / "validation.csv", "audio,track\n" + a.audio.string() + "," + a.labels.string() + "\n" +
                                         b.audio.string() + "," + b.labels.string() + "\n" +
                                         (tree_->in / "en/us.wav").string() + ",\n");
  const fs::path out = dir / "out", report = dir / "report.jsonl";
  const std::vector<std::string> args{"batch", (dir / "validation.csv").string(), "--out-dir", out.string(),
                                      "--compare", "OpenFace=truth", "--compare", "Ours=model:", "--report",
                                      report.string(), "--size", "640x360"};
  const RunResult run = run_voiceface(args);
  EXPECT_EQ(run.exit_code, 5) << show(args, run);  // the TTS row has no track to compare with
  const std::set<std::string> expected{fs::path(a.audio).replace_extension(".mp4").filename().string(),
                                       fs::path(b.audio).replace_extension(".mp4").filename().string()};
  EXPECT_EQ(files_below(out), expected);
  for (const std::string& name : expected) {
    const Mp4Info info = probe_mp4(out / name);
    ASSERT_TRUE(info.video()) << name;
    EXPECT_EQ(info.video()->width, 640);
    EXPECT_EQ(info.video()->height, 360);
  }
  std::ifstream lines(report);
  std::map<std::string, int> statuses;
  for (std::string line; std::getline(lines, line);) {
    const nlohmann::json row = nlohmann::json::parse(line);
    for (const char* key : {"input", "output", "status", "audio_seconds", "wall_seconds", "error"})
      EXPECT_TRUE(row.contains(key)) << line;
    // A side-by-side shows several tracks, no one track to report the sync of.
    for (const char* key : {"lag_ms", "peak_r", "open_in_silence", "open_in_speech", "duration_diff_ms"})
      EXPECT_TRUE(row.contains(key) && row[key].is_null()) << line;
    ++statuses[row["status"].get<std::string>()];
    if (row["status"] == "failed") {
      EXPECT_NE(row["error"].get<std::string>().find("'track' column"), std::string::npos) << line;
    }
  }
  EXPECT_EQ(statuses, (std::map<std::string, int>{{"done", 2}, {"failed", 1}}));
  const RunResult bad = run_voiceface({"batch", (dir / "validation.csv").string(), "--out-dir", out.string(),
                                       "--compare", "X=magic"});
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
}

TEST_F(Batch, AnOutputDirectoryThatCannotBeMadeIsExitFourBeforeAnyWork) {
  ScratchDir dir;
  write_text(dir / "taken", "a file where the directory should go");
  const std::vector<std::string> args{"batch", (tree_->in / "en").string(), "--out-dir", (dir / "taken").string()};
  const RunResult run = run_voiceface(args);
  EXPECT_EQ(run.exit_code, 4) << show(args, run);
  EXPECT_NE(run.err.find((dir / "taken").string() + ": "), std::string::npos) << run.err;
  EXPECT_EQ(read_bytes(dir / "taken"), "a file where the directory should go");
}

TEST_F(Batch, MakeWithSeveralInputsIsTheSameBatch) {
  ScratchDir out_root;
  const fs::path out = out_root / "clips";
  const std::vector<std::string> args{"make", (tree_->in / "en/us.wav").string(), (tree_->in / "bad/text.wav").string(),
                                      (tree_->in / "fr/bonjour.wav").string(), "--out-dir", out.string(),
                                      "--size", "128x128"};
  const RunResult run = run_voiceface(args);
  EXPECT_EQ(run.exit_code, 5) << show(args, run);
  EXPECT_EQ(files_below(out), (std::set<std::string>{"us.mp4", "bonjour.mp4"}));
  EXPECT_NE(run.err.find("2 done, 0 skipped, 1 failed"), std::string::npos) << run.err;
  const RunResult again = run_voiceface(args);
  EXPECT_NE(again.err.find("0 done, 2 skipped, 1 failed"), std::string::npos) << again.err;
}

TEST_F(Batch, JsonEventsNameTheItemTheyReferTo) {
  ScratchDir out_root;
  const std::vector<std::string> args{"--progress=json", "batch", (tree_->in / "en").string(), "--out-dir",
                                      (out_root / "clips").string(), "--size", "128x128", "--jobs", "2"};
  const RunResult run = run_voiceface(args);
  ASSERT_EQ(run.exit_code, 0) << show(args, run);
  std::istringstream lines(run.err);
  int item_done = 0, item_progress = 0;
  for (std::string line; std::getline(lines, line);) {
    ASSERT_EQ(line.front(), '{') << line;
    if (line.find("\"event\":\"item-done\"") != std::string::npos) {
      ++item_done;
      EXPECT_NE(line.find("\"item\":\"" + (tree_->in / "en").string()), std::string::npos) << line;
    }
    if (line.find("\"event\":\"progress\"") != std::string::npos && line.find("\"item\":") != std::string::npos)
      ++item_progress;
  }
  EXPECT_EQ(item_done, 2);
  EXPECT_GT(item_progress, 4);
  EXPECT_NE(run.err.find("\"event\":\"note\",\"text\":\"2 done, 0 skipped, 0 failed"), std::string::npos) << run.err;
}

}  // namespace
}  // namespace voiceface::testing
