// What a script sees on stderr: --progress=json gives one JSON object per line (start,
// progress, notes, training metrics, done; error on a failure), --quiet gives nothing on
// success.
#include <gtest/gtest.h>

#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "cli/cli_support.h"

namespace voiceface::testing {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

// Every line of `text` parsed as JSON; a line that does not parse fails the test.
std::vector<json> json_lines(const std::string& text) {
  std::vector<json> events;
  std::stringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    try {
      events.push_back(json::parse(line));
    } catch (const json::parse_error& e) {
      ADD_FAILURE() << "not JSON: '" << line << "' (" << e.what() << ")";
    }
  }
  return events;
}

class Progress : public ::testing::Test {
protected:
  void SetUp() override { audio_ = audio_excerpt(shortest_take().audio, 0.5, in_ / "speech.wav"); }
  std::vector<std::string> render(const std::string& global, const fs::path& audio, const fs::path& out) const {
    return {global, "render", "--audio", audio.string(), "--track", shortest_take().labels.string(), "-o", out.string()};
  }
  ScratchDir in_, out_;
  fs::path audio_;
};

TEST_F(Progress, JsonEventsOfASuccessfulRun) {
  const fs::path out = out_ / "face.mp4";
  const auto args = render("--progress=json", audio_, out);
  const RunResult run = run_voiceface(args);
  ASSERT_EQ(run.exit_code, 0) << show(args, run);
  EXPECT_EQ(run.out, "");
  const std::vector<json> events = json_lines(run.err);
  ASSERT_GE(events.size(), 3u) << run.err;

  EXPECT_EQ(events.front().at("event"), "start");
  EXPECT_EQ(events.front().at("command"), "render");
  EXPECT_EQ(events.front().at("input"), audio_.string());
  EXPECT_EQ(events.back().at("event"), "done");
  EXPECT_EQ(events.back().at("output"), out.string());
  EXPECT_GE(events.back().at("seconds").get<double>(), 0.0);

  // In between only progress events; within each step the fraction never goes back,
  // done/total agree with it, and every step reaches 1.
  std::map<std::string, double> last_fraction;
  std::vector<std::string> steps;
  for (std::size_t i = 1; i + 1 < events.size(); ++i) {
    const json& e = events[i];
    ASSERT_EQ(e.at("event"), "progress") << e.dump();
    const std::string step = e.at("step");
    const double fraction = e.at("fraction");
    EXPECT_DOUBLE_EQ(fraction, e.at("done").get<double>() / e.at("total").get<double>()) << e.dump();
    if (!last_fraction.count(step)) {
      steps.push_back(step);
      last_fraction[step] = 0;
    }
    EXPECT_GE(fraction, last_fraction[step]) << e.dump();
    EXPECT_LE(fraction, 1.0) << e.dump();
    last_fraction[step] = fraction;
  }
  EXPECT_EQ(steps, (std::vector<std::string>{"read track", "render+encode"}));
  for (const auto& [step, fraction] : last_fraction) EXPECT_EQ(fraction, 1.0) << step;
}

TEST_F(Progress, JsonErrorEventCarriesTheExitCodeAndTheMessage) {
  const fs::path missing = in_ / "missing.wav";
  const auto args = render("--progress=json", missing, out_ / "face.mp4");
  const RunResult run = run_voiceface(args);
  EXPECT_EQ(run.exit_code, 3) << show(args, run);
  const std::vector<json> events = json_lines(run.err);
  ASSERT_FALSE(events.empty());
  EXPECT_EQ(events.front().at("event"), "start");
  const json& error = events.back();
  EXPECT_EQ(error.at("event"), "error");
  EXPECT_EQ(error.at("exit_code"), 3);
  EXPECT_NE(error.at("message").get<std::string>().find(missing.string() + ": no such file"), std::string::npos)
      << error.dump();
  EXPECT_TRUE(list_dir(out_.path()).empty());

  // A value the command itself rejects (found after parsing) is an error event too.
  auto bad_size = render("--progress=json", audio_, out_ / "face.mp4");
  bad_size.insert(bad_size.end(), {"--size", "100x101"});
  const RunResult usage = run_voiceface(bad_size);
  EXPECT_EQ(usage.exit_code, 2) << show(bad_size, usage);
  const std::vector<json> usage_events = json_lines(usage.err);
  ASSERT_FALSE(usage_events.empty());
  EXPECT_EQ(usage_events.back().at("event"), "error");
  EXPECT_EQ(usage_events.back().at("exit_code"), 2);
}

TEST_F(Progress, QuietPrintsNothingOnSuccessButStillTheError) {
  const fs::path out = out_ / "face.mp4";
  const auto args = render("--quiet", audio_, out);
  const RunResult run = run_voiceface(args);
  ASSERT_EQ(run.exit_code, 0) << show(args, run);
  EXPECT_EQ(run.err, "");
  EXPECT_EQ(run.out, "");
  EXPECT_TRUE(fs::exists(out));

  const auto again = render("-q", audio_, out);  // exists now, no --overwrite
  const RunResult refused = run_voiceface(again);
  EXPECT_EQ(refused.exit_code, 4);
  EXPECT_NE(refused.err.find(out.string() + ": already exists"), std::string::npos) << refused.err;
}

TEST_F(Progress, JsonCarriesEveryTrainingEpochAsMetricsAndNotes) {
  // Two epochs on actor 1's two takes, validated on actor 17's: a few seconds.
  const std::vector<std::string> args{"--progress=json", "--threads", "1", "train", "--data", ravdess_dir().string(),
                                      "--arch", "cnn", "--aus", "AU06,AU12", "--epochs", "2", "--train-actors", "1",
                                      "--val-actors", "17", "-o", (out_ / "m.vfm").string()};
  const RunResult run = run_voiceface(args);
  ASSERT_EQ(run.exit_code, 0) << show(args, run);
  std::vector<json> epochs;
  int notes = 0;
  for (const json& event : json_lines(run.err)) {
    if (event["event"] == "metrics") epochs.push_back(event);
    if (event["event"] == "note") ++notes;
  }
  ASSERT_EQ(epochs.size(), 2u) << run.err;
  for (int e = 0; e < 2; ++e) {
    EXPECT_EQ(epochs[e]["name"], "epoch");
    const json& values = epochs[e]["values"];
    EXPECT_EQ(values["epoch"], e + 1);
    for (const char* key : {"train_position", "train_motion", "val_position", "val_motion", "score", "seconds"})
      EXPECT_GT(values[key].get<double>(), 0.0) << key;
  }
  EXPECT_EQ(notes, 3);  // a line per epoch and the summary, for people reading the log
  EXPECT_EQ(json_lines(run.err).back()["event"], "done");
}

}  // namespace
}  // namespace voiceface::testing
