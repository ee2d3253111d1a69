// `voiceface train` and `voiceface evaluate`: thin wrappers over src/train.
#include <cstdio>
#include <iostream>
#include <sstream>
#include <type_traits>

#include "cli/commands.h"
#include "common/error.h"
#include "degrade/degrade.h"
#include "model/model_spec.h"
#include "train/dataset.h"
#include "train/evaluate.h"
#include "train/trainer.h"

namespace voiceface::cli {
namespace {

// An empty option means "not given" (the library's default applies).
std::vector<int> actors_or_none(const std::string& text) {
  return text.empty() ? std::vector<int>{} : train::parse_actor_list(text);
}

std::string join_command_line(const CLI::App& cmd) {
  std::string line = "voiceface " + cmd.get_name();
  for (const auto* option : cmd.get_options()) {
    if (option->count() == 0 || option->get_name() == "--help") continue;
    if (option->get_expected_min() == 0) {  // a flag: its name says it all
      line += " " + option->get_name();
      continue;
    }
    for (const auto& value : option->results()) line += " " + option->get_name() + " " + value;
  }
  return line;
}

template <typename T>
std::string join_list(const std::vector<T>& items) {
  std::string text;
  for (const auto& item : items) {
    if (!text.empty()) text += ",";
    if constexpr (std::is_same_v<T, std::string>) text += item; else text += std::to_string(item);
  }
  return text;
}

// Defaults come from train::TrainOptions so that the library and the command agree.
struct TrainArgs {
  const train::TrainOptions defaults{};
  std::string data, arch = model::to_string(defaults.arch), aus = join_list(defaults.aus),
                    val_actors = join_list(defaults.val_actors), train_actors;
  int window_ms = defaults.window_ms, epochs = defaults.epochs, batch = defaults.batch,
      batch_takes = defaults.batch_takes;
  double learning_rate = defaults.learning_rate;
  std::uint64_t seed = defaults.seed;
  std::string output, log, resume, augment = defaults.augment.text();
  double augment_share = defaults.augment.share;
  bool overwrite = false;
};

struct EvaluateArgs {
  std::string model, data, actors = "17,18,19,20", baseline_actors, csv, json, degrade;
  std::uint64_t degrade_seed = 1;
  bool no_rest = false, overwrite = false;
};

}  // namespace

void register_training_commands(CLI::App& app, std::vector<Command>& commands) {
  {
    auto args = std::make_shared<TrainArgs>();
    auto* cmd = app.add_subcommand("train", "train a model on speech with OpenFace AU tracks");
    cmd->add_option("--data", args->data, "RAVDESS-layout directory (audio/, openface/) or a manifest CSV")->required();
    cmd->add_option("--arch", args->arch, "network: cnn, lstm, cnn-lstm (the paper's), cnn-bilstm or cnn-bilstm-seq")->capture_default_str();
    cmd->add_option("--window-ms", args->window_ms, "audio window per frame")->check(CLI::IsMember({520, 1040}))->capture_default_str();
    cmd->add_option("--aus", args->aus, "AUs to learn, comma-separated")->capture_default_str();
    cmd->add_option("--epochs", args->epochs, "epochs in total (a resumed run continues to this)")->check(CLI::Range(1, 100000))->capture_default_str();
    cmd->add_option("--batch", args->batch, "consecutive-frame pairs per minibatch (window networks)")->check(CLI::Range(1, 4096))->capture_default_str();
    cmd->add_option("--batch-takes", args->batch_takes, "whole takes per minibatch (cnn-bilstm-seq)")->check(CLI::Range(1, 4096))->capture_default_str();
    cmd->add_option("--val-actors", args->val_actors, "validation actors, comma-separated")->capture_default_str();
    cmd->add_option("--train-actors", args->train_actors, "training actors (default: every other actor)");
    cmd->add_option("--lr", args->learning_rate, "Adam learning rate")->capture_default_str();
    cmd->add_option("--seed", args->seed, "seed for initialization, shuffling and augmentation")->capture_default_str();
    cmd->add_option("--augment", args->augment,
                    std::string("hear training takes through random degradations each epoch: none, all, or some of ") +
                        train::kAugmentFamilies)
        ->capture_default_str();
    cmd->add_option("--augment-share", args->augment_share, "share of the training takes degraded each epoch")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    cmd->add_option("-o,--output", args->output, "the best model (by validation loss), .vfm")->required();
    cmd->add_option("--log", args->log, "per-epoch CSV log (train/validation position and motion terms, seconds)");
    cmd->add_option("--resume", args->resume, "continue from a checkpoint (OUTPUT.last.vfm) or a model file");
    cmd->add_flag("-y,--overwrite", args->overwrite, "replace existing model, log and checkpoint files");
    commands.push_back({cmd,
                        [args, cmd](const GlobalArgs& global, Reporter& reporter) {
                          train::TrainOptions options;
                          options.data = args->data;
                          options.arch = model::parse_architecture(args->arch);
                          options.window_ms = args->window_ms;
                          options.aus = train::parse_au_list(args->aus);
                          options.epochs = args->epochs;
                          options.batch = args->batch;
                          options.batch_takes = args->batch_takes;
                          options.val_actors = actors_or_none(args->val_actors);
                          options.train_actors = actors_or_none(args->train_actors);
                          options.learning_rate = args->learning_rate;
                          options.seed = args->seed;
                          options.augment = train::parse_augment_recipe(args->augment);
                          options.augment.share = args->augment_share;
                          options.threads = global.threads;
                          options.output = args->output;
                          options.log_csv = args->log;
                          options.resume = args->resume;
                          options.overwrite = args->overwrite;
                          options.command_line = join_command_line(*cmd);
                          options.on_epoch = [&reporter](const train::EpochRecord& e) {
                            reporter.progress().metrics("epoch", {{"epoch", e.epoch},
                                                                  {"train_position", e.train_position},
                                                                  {"train_motion", e.train_motion},
                                                                  {"val_position", e.val_position},
                                                                  {"val_motion", e.val_motion},
                                                                  {"score", e.score},
                                                                  {"best", e.best ? 1.0 : 0.0},
                                                                  {"seconds", e.seconds}});
                            char line[200];
                            std::snprintf(line, sizeof line,
                                          "epoch %d: train P %.4f M %.4f | val P %.4f M %.4f | score %.4f%s | %.1f s",
                                          e.epoch, e.train_position, e.train_motion, e.val_position, e.val_motion,
                                          e.score, e.best ? " (best)" : "", e.seconds);
                            reporter.progress().note(line);
                          };
                          const train::TrainResult result = train::train_model(options, reporter.progress());
                          char summary[200];
                          std::snprintf(summary, sizeof summary, "best epoch %d (score %.4f), %.1f s per epoch",
                                        result.best_epoch, result.best_score, result.seconds_per_epoch);
                          reporter.progress().note(summary);
                          return CommandResult{result.model_path.string()};
                        },
                        [args] { return args->data; }});
  }
  {
    auto args = std::make_shared<EvaluateArgs>();
    auto* cmd = app.add_subcommand("evaluate", "per-AU metrics of a model on held-out actors, beside baselines");
    cmd->add_option("--model", args->model, "model file (default: the built-in model)");
    cmd->add_option("--data", args->data, "RAVDESS-layout directory or a manifest CSV")->required();
    cmd->add_option("--actors", args->actors, "actors to evaluate on, comma-separated")->capture_default_str();
    cmd->add_option("--baseline-actors", args->baseline_actors,
                    "actors the baselines are fitted on (default: the model's training actors)");
    cmd->add_option("--degrade", args->degrade,
                    "also under these conditions, comma-separated, e.g. clean,noise-white:20,noise-babble:10,"
                    "reverb:0.5,telephone,mp3:64,opus:16 (docs/model.md lists them)");
    cmd->add_option("--degrade-seed", args->degrade_seed, "seed of the noise and rooms --degrade draws")
        ->capture_default_str();
    cmd->add_flag("--no-rest", args->no_rest,
                  "measure the network's own mouth in the pauses (without the predictor's rest there)");
    cmd->add_option("--csv", args->csv, "also write the table as CSV");
    cmd->add_option("--json", args->json, "also write the report as JSON");
    cmd->add_flag("-y,--overwrite", args->overwrite, "replace existing CSV/JSON files");
    commands.push_back({cmd,
                        [args](const GlobalArgs& global, Reporter& reporter) {
                          train::EvaluateOptions options;
                          options.model = args->model;
                          options.data = args->data;
                          options.actors = actors_or_none(args->actors);
                          options.baseline_actors = actors_or_none(args->baseline_actors);
                          if (!args->degrade.empty())
                            options.degraded.conditions = degrade::parse_condition_list(args->degrade);
                          options.degraded.degrade_seed = args->degrade_seed;
                          options.degraded.rest_in_pauses = !args->no_rest;
                          options.csv_output = args->csv;
                          options.json_output = args->json;
                          options.overwrite = args->overwrite;
                          options.threads = global.threads;
                          const train::EvaluationReport report = train::run_evaluation(options, reporter.progress());
                          std::cout << train::format_table(report) << std::flush;  // the data: stdout
                          return CommandResult{args->csv.empty() ? args->json : args->csv};
                        },
                        [args] { return args->data; }});
  }
}

}  // namespace voiceface::cli
