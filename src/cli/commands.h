#pragma once
// The subcommands. Each one registers its options on the CLI11 app and returns a
// function that maps them onto a job (src/jobs) and runs it; main() runs the one that was
// given and maps exceptions to exit codes.
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/options.h"
#include "cli/progress_reporters.h"
#include "jobs/look.h"

namespace voiceface::cli {

// Documented in docs/cli.md; tests check each.
enum ExitCode {
  kDone = 0,
  kInternal = 1,
  kUsage = 2,
  kBadInput = 3,
  kCannotWrite = 4,
  kSomeInputsFailed = 5,
  kOutOfSync = 6,  // check --fail-outside: the lag is beyond the limit asked for, or undefined
};

// What the user sees about a command's life: progress, the result line, the error line.
class Reporter {
public:
  explicit Reporter(const GlobalArgs& args);
  // The sink every job reports into (notes included); it also stops the job on a signal.
  ProgressSink& progress() { return *interruptible_; }
  void started(const std::string& command, const std::string& input);
  void done(const std::string& output, double seconds);
  void failed(int exit_code, const std::string& message);

private:
  bool quiet_;
  std::unique_ptr<ProgressSink> sink_;
  std::unique_ptr<ProgressSink> interruptible_;
  JsonProgress* json_ = nullptr;  // when sink_ is JSON
};

// What a command did: the main output it wrote (for the "done" line) and its exit code
// (0, or kSomeInputsFailed for a batch, kOutOfSync for a check), with the line that says
// why when it is not 0.
struct CommandResult {
  CommandResult(std::string written = {}, int code = kDone, std::string why = {})
      : output(std::move(written)), exit_code(code), failure(std::move(why)) {}
  std::string output;
  int exit_code;
  std::string failure;
};

struct Command {
  CLI::App* app = nullptr;
  std::function<CommandResult(const GlobalArgs&, Reporter&)> run;
  // The main input, for the "start" event.
  std::function<std::string()> describe_input;
};

std::vector<Command> register_commands(CLI::App& app);
// train and evaluate (training_commands.cpp).
void register_training_commands(CLI::App& app, std::vector<Command>& commands);
// review build and review score (review_commands.cpp).
void register_review_commands(CLI::App& app, std::vector<Command>& commands);

// The option groups several commands share: how the face looks (--size, --fps, --style,
// --gain, --background and, unless the command seeds more than the blinks, --seed) and
// how it is encoded (--overwrite, --crf, --preset).
void add_look_options(CLI::App* cmd, jobs::LookSpec& look, const std::string& default_size,
                      const std::string& size_help = "frame size WIDTHxHEIGHT (even numbers)", bool with_seed = true);
void add_encode_options(CLI::App* cmd, jobs::OutputSpec& out);

}  // namespace voiceface::cli
