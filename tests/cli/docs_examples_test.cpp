// docs/cli.md cannot rot: every `build/voiceface render|compare|rig-sheet|batch|check ...` command in
// its ```sh blocks is run as written (inputs relative to the repository root, outputs
// moved into a scratch directory) and must succeed and write exactly what it names (the
// exports of `--export FORMAT:FILE` among them, and the run record an expression knob
// adds). Examples of the commands that need a trained model (make, predict, train,
// evaluate) are left to the model's tests; here their input files must exist.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "cli/cli_support.h"

namespace voiceface::testing {
namespace {
namespace fs = std::filesystem;

// The commands in the ```sh blocks, continuation lines joined, split into words the way
// a POSIX shell would for these simple lines (single and double quotes, no expansions).
std::vector<std::vector<std::string>> documented_commands(const fs::path& markdown) {
  std::ifstream in(markdown);
  std::vector<std::vector<std::string>> commands;
  bool in_sh = false;
  std::string line, command;
  while (std::getline(in, line)) {
    if (line.rfind("```", 0) == 0) {
      in_sh = !in_sh && line == "```sh";
      continue;
    }
    if (!in_sh) continue;
    const bool continues = !line.empty() && line.back() == '\\';
    command += continues ? line.substr(0, line.size() - 1) : line;
    if (continues) continue;
    std::vector<std::string> words;
    std::string word;
    bool in_word = false;
    char quote = 0;
    for (const char c : command) {
      if (quote) {
        if (c == quote) quote = 0; else word += c;
      } else if (c == '\'' || c == '"') {
        quote = c;
        in_word = true;
      } else if (c == ' ') {
        if (in_word) words.push_back(word);
        word.clear();
        in_word = false;
      } else {
        word += c;
        in_word = true;
      }
    }
    if (in_word) words.push_back(word);
    if (!words.empty()) commands.push_back(words);
    command.clear();
  }
  return commands;
}

bool is_repository_path(const std::string& text) {
  return text.rfind("tests/data/", 0) == 0 || text.rfind("examples/", 0) == 0;
}

TEST(DocsExamples, EveryCliExampleRunsAsWritten) {
  const auto commands = documented_commands(source_dir() / "docs" / "cli.md");
  const std::set<std::string> output_options{"-o", "--output", "--png-dir", "--contact-sheet", "--csv",
                                             "--json", "--log", "--save-track", "--out-dir", "--report"};
  const std::set<std::string> runnable{"render", "compare", "rig-sheet", "batch", "check"};
  const std::set<std::string> knobs{"--mouth-only", "--smile-bias", "--smoothing", "--no-blinks", "--blink-rate"};
  int ran = 0;
  for (const auto& words : commands) {
    ASSERT_EQ(words.at(0), "build/voiceface") << "docs/cli.md shows a command that is not voiceface: " << words[0];
    ScratchDir out;
    std::vector<std::string> args;
    std::vector<std::string> outputs;
    std::string command, main_output;
    bool knob = false;
    for (std::size_t i = 1; i < words.size(); ++i) {
      knob = knob || knobs.count(words[i]) > 0;
      std::string word = words[i];
      if (command.empty() && word[0] != '-') command = word;
      // Inputs: "path" or "LABEL=path", relative to the repository root.
      const auto eq = word.find('=');
      const std::string path = is_repository_path(word) ? word
                               : eq != std::string::npos && is_repository_path(word.substr(eq + 1)) ? word.substr(eq + 1)
                                                                                                    : "";
      if (!path.empty()) {
        EXPECT_TRUE(fs::exists(source_dir() / path)) << "docs/cli.md names a file that does not exist: " << path;
        word = word.substr(0, word.size() - path.size()) + (source_dir() / path).string();
      }
      args.push_back(word);
      if (words[i] == "--export" && i + 1 < words.size() && words[i + 1].find(':') != std::string::npos) {
        const std::string spec = words[++i];  // FORMAT:FILE
        outputs.push_back(spec.substr(spec.find(':') + 1));
        args.push_back(spec.substr(0, spec.find(':') + 1) + (out / outputs.back()).string());
      } else if (output_options.count(words[i]) && i + 1 < words.size()) {
        outputs.push_back(words[++i]);
        args.push_back((out / outputs.back()).string());
        if (main_output.empty() && (words[i - 1] == "-o" || words[i - 1] == "--png-dir" || words[i - 1] == "--contact-sheet"))
          main_output = outputs.back();
      }
    }
    if (!runnable.count(command)) continue;
    // A knob leaves a record of the run beside the main output (a batch's are inside its directory).
    if (knob && command != "batch") outputs.push_back(fs::path(main_output).replace_extension().string() + ".voiceface.json");
    const RunResult run = run_voiceface(args);
    ++ran;
    EXPECT_EQ(run.exit_code, 0) << show(args, run);
    std::sort(outputs.begin(), outputs.end());
    EXPECT_EQ(list_dir(out.path()), outputs) << show(args, run);
  }
  EXPECT_GE(ran, 9) << "fewer runnable examples than docs/cli.md had when this test was written";
}

}  // namespace
}  // namespace voiceface::testing
