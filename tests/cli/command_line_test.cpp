// The command line itself: --help on every command, --version, and the command lines
// that are wrong (exit code 2, a message saying what is wrong, nothing written).
#include <gtest/gtest.h>

#include <map>

#include "cli/cli_support.h"

namespace voiceface::testing {
namespace {
namespace fs = std::filesystem;

TEST(CommandLine, HelpOfEveryCommandListsItsOptions) {
  // The options each command's --help must show (docs/cli.md documents them all).
  const std::vector<std::string> look{"--size", "--fps", "--style", "--gain", "--background", "--seed",
                                      "--mouth-only", "--smile-bias", "--smoothing", "--no-blinks", "--blink-rate"};
  const std::vector<std::string> outputs{"-o,--output", "--png-dir", "--contact-sheet", "-y,--overwrite", "--format",
                                         "--crf", "--preset"};
  auto join = [](std::vector<std::string> a, const std::vector<std::string>& b, const std::vector<std::string>& c) {
    a.insert(a.end(), b.begin(), b.end());
    a.insert(a.end(), c.begin(), c.end());
    return a;
  };
  const std::map<std::string, std::vector<std::string>> commands{
      {"", {"--version", "--progress", "--quiet", "--threads", "render", "compare", "predict", "make", "rig-sheet",
            "check", "train", "evaluate", "review"}},
      {"check", {"audio", "track", "--json", "--fail-outside"}},
      {"render", join({"--track", "--audio", "--export"}, look, outputs)},
      {"compare", join({"--audio", "--track", "--model"}, look, outputs)},
      {"make", join({"inputs", "--out-dir", "--model", "--save-track", "--export"}, look, outputs)},
      {"batch", join({"inputs", "--out-dir", "--track-out", "--export", "--format", "--crf", "--preset"}, look, {})},
      {"predict", {"audio", "-o,--output", "--model", "--fps", "-y,--overwrite", "--seed", "--export", "--mouth-only",
                   "--smile-bias", "--smoothing", "--no-blinks", "--blink-rate"}},
      {"rig-sheet", {"--style", "--gain", "--background", "--tile", "-o,--output", "-y,--overwrite"}},
      {"train", {"--data", "--arch", "--epochs", "-o,--output"}},
      {"evaluate", {"--model", "--data", "--actors"}},
      {"review", {"build", "score"}},
      {"review build", {"--out", "--clips", "--condition", "--design", "--raters", "--seed", "--trap", "--question",
                        "--size", "--fps", "--style", "--gain", "--background", "-y,--overwrite", "--crf", "--preset"}},
      {"review score", {"--kit", "ratings", "-o,--output", "--json", "-y,--overwrite"}},
  };
  for (const auto& [command, options] : commands) {
    std::vector<std::string> args;
    for (std::size_t from = 0; from < command.size();) {  // "review build": a command and its subcommand
      const std::size_t space = std::min(command.find(' ', from), command.size());
      args.push_back(command.substr(from, space - from));
      from = space + 1;
    }
    args.push_back("--help");
    const RunResult run = run_voiceface(args);
    EXPECT_EQ(run.exit_code, 0) << show(args, run);
    EXPECT_NE(run.out.find("Usage:"), std::string::npos) << show(args, run);
    EXPECT_EQ(run.err, "") << show(args, run);
    for (const auto& option : options)
      EXPECT_NE(run.out.find(option), std::string::npos) << "'" << option << "' missing from\n" << show(args, run);
  }
}

TEST(CommandLine, Version) {
  const RunResult run = run_voiceface({"--version"});
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_EQ(run.out, "voiceface 0.1.0\n");
}

// A command line that must be refused with exit code 2: the message on stderr contains
// `mentions`, and the output directory stays empty.
struct BadCommandLine {
  std::string name;
  std::vector<std::string> args;  // "OUT" stands for the output file
  std::string mentions;
};

// Test names (and CTest's) show the case's name, not its bytes.
void PrintTo(const BadCommandLine& c, std::ostream* out) { *out << c.name; }

class BadCommandLines : public ::testing::TestWithParam<BadCommandLine> {};

TEST_P(BadCommandLines, ExitWithUsageErrorAndWriteNothing) {
  ScratchDir dir;
  std::vector<std::string> args = GetParam().args;
  for (auto& a : args) {
    if (a == "OUT") a = (dir / "out.mp4").string();
    if (a == "AUDIO") a = shortest_take().audio.string();
    if (a == "TRACK") a = shortest_take().labels.string();
  }
  const RunResult run = run_voiceface(args);
  EXPECT_EQ(run.exit_code, 2) << show(args, run);
  EXPECT_NE(run.err.find(GetParam().mentions), std::string::npos) << show(args, run);
  EXPECT_EQ(run.out, "");
  EXPECT_TRUE(list_dir(dir.path()).empty()) << ::testing::PrintToString(list_dir(dir.path()));
}

INSTANTIATE_TEST_SUITE_P(
    CommandLine, BadCommandLines,
    ::testing::Values(
        BadCommandLine{"NoSubcommand", {}, "subcommand"},
        BadCommandLine{"UnknownOption", {"render", "--track", "TRACK", "--audio", "AUDIO", "-o", "OUT", "--colour", "red"},
                       "--colour"},
        BadCommandLine{"MissingRequiredOption", {"render", "--audio", "AUDIO", "-o", "OUT"}, "--track"},
        BadCommandLine{"NothingToWrite", {"render", "--track", "TRACK", "--audio", "AUDIO"}, "-o"},
        BadCommandLine{"OddSize", {"render", "--track", "TRACK", "--audio", "AUDIO", "-o", "OUT", "--size", "513x512"},
                       "513x512 must have an even width"},
        BadCommandLine{"GarbageSize", {"render", "--track", "TRACK", "--audio", "AUDIO", "-o", "OUT", "--size", "big"},
                       "invalid size 'big'"},
        BadCommandLine{"GarbageFps", {"render", "--track", "TRACK", "--audio", "AUDIO", "-o", "OUT", "--fps", "fast"},
                       "invalid frame rate 'fast'"},
        BadCommandLine{"BadGain", {"render", "--track", "TRACK", "--audio", "AUDIO", "-o", "OUT", "--gain", "AU12"},
                       "invalid gain 'AU12'"},
        BadCommandLine{"UnknownFormat", {"render", "--track", "TRACK", "--audio", "AUDIO", "-o", "OUT", "--format", "gif"},
                       "--format"},
        BadCommandLine{"FormatContradictsTheName",
                       {"render", "--track", "TRACK", "--audio", "AUDIO", "-o", "OUT", "--format", "webm"}, "out.webm"},
        BadCommandLine{"TransparentMp4",
                       {"render", "--track", "TRACK", "--audio", "AUDIO", "-o", "OUT", "--background", "transparent"},
                       "--format mov"},
        BadCommandLine{"TransparentCompare",
                       {"compare", "--audio", "AUDIO", "--track", "TRACK", "-o", "OUT", "--background", "transparent"},
                       "compare draws its chart"},
        BadCommandLine{"TransparentRigSheet", {"rig-sheet", "-o", "OUT", "--background", "transparent"},
                       "rig-sheet draws on the style's background"},
        BadCommandLine{"SmileBiasOutOfRange",
                       {"render", "--track", "TRACK", "--audio", "AUDIO", "-o", "OUT", "--smile-bias", "1.5"}, "--smile-bias"},
        BadCommandLine{"NegativeSmoothing",
                       {"render", "--track", "TRACK", "--audio", "AUDIO", "-o", "OUT", "--smoothing", "-20"}, "--smoothing"},
        BadCommandLine{"BlinkRateAndNoBlinks",
                       {"render", "--track", "TRACK", "--audio", "AUDIO", "-o", "OUT", "--blink-rate", "10", "--no-blinks"},
                       "contradict"},
        BadCommandLine{"BlinkRateTooHigh",
                       {"render", "--track", "TRACK", "--audio", "AUDIO", "-o", "OUT", "--blink-rate", "100"}, "blink rate"},
        BadCommandLine{"UnknownExport",
                       {"render", "--track", "TRACK", "--audio", "AUDIO", "-o", "OUT", "--export", "papagayo:x.dat"},
                       "unknown export format 'papagayo'"},
        BadCommandLine{"ExportWithoutFile",
                       {"render", "--track", "TRACK", "--audio", "AUDIO", "-o", "OUT", "--export", "rhubarb-tsv"},
                       "FORMAT:FILE"},
        BadCommandLine{"BatchExportWithFile",
                       {"batch", "AUDIO", "--out-dir", "OUT", "--export", "rhubarb-tsv:x.tsv"}, "give the format alone"}),
    [](const ::testing::TestParamInfo<BadCommandLine>& param) { return param.param.name; });

}  // namespace
}  // namespace voiceface::testing
