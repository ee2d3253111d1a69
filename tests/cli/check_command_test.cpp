// voiceface check end to end on real RAVDESS takes: the text and the JSON report, a track
// shifted by whole frames in its CSV (no product code involved in the shift), the default
// model's own prediction, --fail-outside and its exit code, and bad input.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli/cli_support.h"

namespace voiceface::testing {
namespace {
namespace fs = std::filesystem;

// A take whose OpenFace track the check times clearly (it is what the library tests call
// a clear take: lag within BT.1359's detectability, r >= 0.5), and short.
RavdessTake clear_take() {
  for (const RavdessTake& take : ravdess_takes())
    if (take.labels.filename() == "01-01-03-01-01-01-18.csv") return take;
  throw std::runtime_error("the fixture lacks Actor 18's first take");
}

nlohmann::json check_json(const fs::path& audio, const fs::path& track) {
  const std::vector<std::string> args{"check", audio.string(), track.string(), "--json"};
  const RunResult run = run_voiceface(args);
  EXPECT_EQ(run.exit_code, 0) << show(args, run);
  return nlohmann::json::parse(run.out);
}

// The OpenFace CSV with every AU column moved `frames` rows later (earlier when negative),
// the first or last row repeated into the gap; frame numbers and timestamps stay.
void write_shifted_csv(const fs::path& from, const fs::path& to, int frames) {
  std::ifstream in(from);
  std::string header;
  std::getline(in, header);
  std::vector<std::vector<std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> fields;
    std::stringstream ss(line);
    for (std::string field; std::getline(ss, field, ',');) fields.push_back(field);
    rows.push_back(fields);
  }
  std::ofstream out(to);
  out << header << "\n";
  const auto count = static_cast<int>(rows.size());
  for (int n = 0; n < count; ++n) {
    const std::vector<std::string>& source = rows[static_cast<std::size_t>(std::clamp(n - frames, 0, count - 1))];
    for (std::size_t c = 0; c < source.size(); ++c)
      out << (c ? "," : "") << (c < 5 ? rows[static_cast<std::size_t>(n)][c] : source[c]);  // frame..success stay
    out << "\n";
  }
}

TEST(CheckCommand, PrintsTheFiveFiguresWithBt1359sLimitsBesideTheLag) {
  const RavdessTake take = clear_take();
  const std::vector<std::string> args{"check", take.audio.string(), take.labels.string()};
  const RunResult run = run_voiceface(args);
  ASSERT_EQ(run.exit_code, 0) << show(args, run);
  std::istringstream lines(run.out);
  std::vector<std::string> names;
  for (std::string line; std::getline(lines, line);) names.push_back(line.substr(0, line.find(' ')));
  EXPECT_EQ(names, (std::vector<std::string>{"lag_ms", "peak_r", "open_in_silence", "open_in_speech", "duration_diff_ms",
                                             "limits"}))
      << run.out;
  for (const char* limit : {"+45", "-125", "+90", "-185", "BT.1359", "undetectable"})
    EXPECT_NE(run.out.find(limit), std::string::npos) << limit << " missing from\n" << run.out;
  EXPECT_EQ(run.err.find("error"), std::string::npos) << run.err;
}

TEST(CheckCommand, JsonIsOneObjectWithTheFiguresTheBandAndTheLimits) {
  const RavdessTake take = clear_take();
  const nlohmann::json j = check_json(take.audio, take.labels);
  for (const char* key : {"lag_ms", "peak_r", "open_in_silence", "open_in_speech", "duration_diff_ms"})
    ASSERT_TRUE(j.contains(key) && j[key].is_number()) << key << " in " << j.dump();
  EXPECT_EQ(j["limits"]["detectable_ms"], nlohmann::json::parse("[-125.0, 45.0]"));
  EXPECT_EQ(j["limits"]["acceptable_ms"], nlohmann::json::parse("[-185.0, 90.0]"));
  EXPECT_EQ(j["band"], "undetectable");
  EXPECT_EQ(j["within_detectability"], true);
  // The OpenFace track and its audio are the same recording's: equally long to 0.1 ms.
  EXPECT_NEAR(j["duration_diff_ms"].get<double>(), 0.0, 0.1);
  const auto& f = j["frames"];
  EXPECT_NEAR(j["open_in_silence"].get<double>(), f["silent_open"].get<double>() / f["silent"].get<double>(), 1e-4);
  EXPECT_NEAR(j["open_in_speech"].get<double>(), f["speech_open"].get<double>() / f["speech"].get<double>(), 1e-4);
  EXPECT_EQ(f["classified"].get<int>(), take.frames);
}

TEST(CheckCommand, FindsATrackShiftedByThreeFramesEitherWay) {
  // Three frames at 29.97 fps are 100.1 ms. The tolerance, 15 ms, is the library test's.
  const RavdessTake take = clear_take();
  ScratchDir dir;
  const double base = check_json(take.audio, take.labels)["lag_ms"].get<double>();
  for (const int frames : {3, -3}) {
    const fs::path moved = dir / ("shifted" + std::to_string(frames) + ".csv");
    write_shifted_csv(take.labels, moved, frames);
    const nlohmann::json j = check_json(take.audio, moved);
    EXPECT_NEAR(j["lag_ms"].get<double>() - base, frames * 1001.0 / 30.0, 15.0) << j.dump();
  }
}

TEST(CheckCommand, TheDefaultModelsPredictionChecksInSync) {
  const RavdessTake take = clear_take();
  ScratchDir dir;
  const std::vector<std::string> predict{"--threads", "2", "predict", take.audio.string(), "-o", (dir / "p.csv").string()};
  const RunResult made = run_voiceface(predict);
  ASSERT_EQ(made.exit_code, 0) << show(predict, made);
  const nlohmann::json j = check_json(take.audio, dir / "p.csv");
  std::cout << "default model on " << take.audio.filename().string() << ": " << j.dump() << "\n";
  ASSERT_TRUE(j["lag_ms"].is_number()) << j.dump();
  EXPECT_EQ(j["within_detectability"], true) << j.dump();
  EXPECT_GE(j["peak_r"].get<double>(), 0.3) << j.dump();
  // The mouth is open more in speech than in silence, and the track covers the audio to
  // within one frame (its last frame starts before the audio ends).
  EXPECT_LT(j["open_in_silence"].get<double>(), j["open_in_speech"].get<double>()) << j.dump();
  EXPECT_GE(j["duration_diff_ms"].get<double>(), 0.0);
  EXPECT_LT(j["duration_diff_ms"].get<double>(), 1000.0 / 30.0);
}

TEST(CheckCommand, FailOutsideExitsSixBeyondTheLimitAndStillPrintsTheReport) {
  const RavdessTake take = clear_take();
  ScratchDir dir;
  write_shifted_csv(take.labels, dir / "late.csv", 6);  // 200 ms: beyond +90, unacceptable
  const std::vector<std::string> late{"check", take.audio.string(), (dir / "late.csv").string(), "--fail-outside", "acceptable"};
  const RunResult run = run_voiceface(late);
  EXPECT_EQ(run.exit_code, 6) << show(late, run);
  EXPECT_NE(run.out.find("lag_ms"), std::string::npos) << run.out;
  EXPECT_NE(run.err.find("unacceptable"), std::string::npos) << run.err;
  const std::vector<std::string> good{"check", take.audio.string(), take.labels.string(), "--fail-outside", "detectable"};
  EXPECT_EQ(run_voiceface(good).exit_code, 0);
}

TEST(CheckCommand, BadInputNamesTheFileAndExitsThree) {
  const RavdessTake take = clear_take();
  ScratchDir dir;
  const RunResult missing = run_voiceface({"check", (dir / "nope.wav").string(), take.labels.string()});
  EXPECT_EQ(missing.exit_code, 3) << missing.err;
  EXPECT_NE(missing.err.find("nope.wav"), std::string::npos) << missing.err;
  EXPECT_TRUE(missing.out.empty()) << missing.out;

  write_text(dir / "smile.csv", "frame, face_id, timestamp, confidence, success, AU06_r, AU12_r\n"
                                "1, 0, 0.000, 0.98, 1, 0.5, 1.2\n2, 0, 0.033, 0.98, 1, 0.6, 1.3\n");
  const RunResult no_mouth = run_voiceface({"check", take.audio.string(), (dir / "smile.csv").string()});
  EXPECT_EQ(no_mouth.exit_code, 3) << no_mouth.err;
  EXPECT_NE(no_mouth.err.find("smile.csv"), std::string::npos) << no_mouth.err;
  EXPECT_NE(no_mouth.err.find("AU25"), std::string::npos) << no_mouth.err;

  const RunResult no_track = run_voiceface({"check", take.audio.string(), (dir / "none.csv").string()});
  EXPECT_EQ(no_track.exit_code, 3) << no_track.err;
  EXPECT_NE(no_track.err.find("none.csv"), std::string::npos) << no_track.err;

  EXPECT_EQ(run_voiceface({"check", take.audio.string()}).exit_code, 2);
  EXPECT_EQ(run_voiceface({"check", take.audio.string(), take.labels.string(), "--fail-outside", "sometimes"}).exit_code, 2);
}

}  // namespace
}  // namespace voiceface::testing
