#pragma once
// The subcommands. Each one registers its options on the CLI11 app and returns a
// function that runs it; main() runs the one that was given and maps exceptions to
// exit codes.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli/options.h"
#include "cli/progress_reporters.h"

namespace voiceface::cli {

// What the user sees about a command's life: progress, the result line, the error line.
class Reporter {
public:
  explicit Reporter(const GlobalArgs& args);
  ProgressSink& progress() { return *progress_; }
  void started(const std::string& command, const std::string& input);
  void done(const std::string& output, double seconds);
  void failed(int exit_code, const std::string& message);
  // A note for people (stderr), unless --quiet or JSON progress.
  void note(const std::string& text);

private:
  bool quiet_;
  std::unique_ptr<ProgressSink> progress_;
  JsonProgress* json_ = nullptr;  // when progress_ is JSON
};

struct Command {
  CLI::App* app = nullptr;
  // Runs the command; returns a description of what it wrote.
  std::function<std::string(const GlobalArgs&, Reporter&)> run;
  // The main input, for the "start" event.
  std::function<std::string()> describe_input;
};

std::vector<Command> register_commands(CLI::App& app);
// train and evaluate (training_commands.cpp).
void register_training_commands(CLI::App& app, std::vector<Command>& commands);

}  // namespace voiceface::cli
