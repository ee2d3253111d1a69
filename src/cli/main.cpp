// voiceface: speech in, talking cartoon face video out.
// This file only parses the command line, runs one command and turns its failure into
// an exit code; the work happens in the libraries (see docs/architecture.md).
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "common/error.h"
#include "common/interrupt.h"

int main(int argc, char** argv) {
  using namespace voiceface;
  using namespace voiceface::cli;

  CLI::App app{"voiceface: speech to a talking cartoon face video (MP4, MOV with alpha, WebM with alpha, PNG frames)"};
  app.set_version_flag("--version", std::string("voiceface ") + VOICEFACE_VERSION);
  app.require_subcommand(1);
  app.fallthrough();

  GlobalArgs global;
  app.add_option("--progress", global.progress, "progress on stderr: auto (a bar on a terminal), bar, json, none")
      ->check(CLI::IsMember({"auto", "bar", "json", "none"}))
      ->capture_default_str();
  app.add_flag("-q,--quiet", global.quiet, "print nothing but errors");
  app.add_option("--threads", global.threads, "CPU threads for prediction and encoding (0 = all cores)")
      ->check(CLI::Range(0, 256))
      ->capture_default_str();

  const auto commands = register_commands(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help/version (code 0) or the parse error
    return code == 0 ? kDone : kUsage;
  }

  // From here on SIGINT and SIGTERM stop the job at its next progress event, so that its
  // temporary files are removed on the way out (common/interrupt.h).
  install_interrupt_handlers();
  Reporter reporter(global);
  const auto started = std::chrono::steady_clock::now();
  try {
    for (const auto& command : commands) {
      if (!command.app->parsed()) continue;
      // A nested command ("review build") is named with its parent.
      const CLI::App* parent = command.app->get_parent();
      const std::string name = parent && parent != &app ? parent->get_name() + " " + command.app->get_name()
                                                         : command.app->get_name();
      reporter.started(name, command.describe_input());
      const CommandResult result = command.run(global, reporter);
      if (result.exit_code != kDone) {
        reporter.failed(result.exit_code, result.failure);
        return result.exit_code;
      }
      reporter.done(result.output, std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
      return kDone;
    }
    return kUsage;
  } catch (const Interrupted& e) {
    reporter.failed(128 + e.signal(), std::string(e.what()) + ": stopped; no partial output was left");
    return 128 + e.signal();
  } catch (const UsageError& e) {
    reporter.failed(kUsage, describe(e));
    return kUsage;
  } catch (const InputError& e) {
    reporter.failed(kBadInput, describe(e));
    return kBadInput;
  } catch (const OutputError& e) {
    reporter.failed(kCannotWrite, describe(e));
    return kCannotWrite;
  } catch (const std::exception& e) {
    reporter.failed(kInternal, "internal error: " + describe(e));
    return kInternal;
  }
}
