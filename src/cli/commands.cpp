#include "cli/commands.h"

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "check/sync_report.h"
#include "common/error.h"
#include "common/interrupt.h"
#include "exports/exports.h"
#include "jobs/batch.h"
#include "jobs/jobs.h"

namespace voiceface::cli {
namespace fs = std::filesystem;

// ---------------------------------------------------------------- reporting

Reporter::Reporter(const GlobalArgs& args) : quiet_(args.quiet) {
  if (args.progress == "json") {
    auto sink = std::make_unique<JsonProgress>(stderr);
    json_ = sink.get();
    sink_ = std::move(sink);
  } else if (args.quiet) {
    sink_ = std::make_unique<NullProgress>();
  } else {
    sink_ = std::make_unique<TerminalProgress>(stderr, args.progress != "none");
  }
  interruptible_ = std::make_unique<InterruptibleProgress>(*sink_);
}

void Reporter::started(const std::string& command, const std::string& input) {
  if (json_) json_->command_started(command, input);
}

void Reporter::done(const std::string& output, double seconds) {
  if (json_) {
    json_->command_done(output, seconds);
  } else if (!quiet_ && !output.empty()) {
    std::fprintf(stderr, "voiceface: wrote %s (%.1f s)\n", output.c_str(), seconds);
  }
}

void Reporter::failed(int exit_code, const std::string& message) {
  // With JSON progress every stderr line is JSON: the error event carries the message.
  if (json_) {
    json_->command_failed(exit_code, message);
    return;
  }
  // The error line is printed even with --quiet: a silent failure helps nobody.
  std::fprintf(stderr, "voiceface: error: %s\n", message.c_str());
}

// ---------------------------------------------------------------- shared option groups

// The expression knobs (docs/cli.md, "Expression").
static void add_expression_options(CLI::App* cmd, jobs::ExpressionSpec& e) {
  cmd->add_flag("--mouth-only", e.mouth_only, "hold the upper face (brows, cheeks, eyes) neutral; no blinks");
  cmd->add_option("--smile-bias", e.smile_bias, "mood offset on AU06 and AU12, -1 (glum) to 1 (beaming)")
      ->capture_default_str();
  cmd->add_option("--smoothing", e.smoothing_ms, "zero-phase Gaussian smoothing of the track, sigma in ms (0 = off)")
      ->type_name("MS")
      ->capture_default_str();
  cmd->add_flag("--no-blinks", e.no_blinks, "eyes stay open (the track's AU45 and procedural blinks off)");
  cmd->add_option_function<double>(
         "--blink-rate", [&e](const double& rate) { e.blink_rate = rate; },
         "procedural blinks at this many a minute (0-60), replacing the track's own")
      ->type_name("PER_MIN");
}

void add_look_options(CLI::App* cmd, jobs::LookSpec& look, const std::string& default_size, const std::string& size_help,
                      bool with_seed) {
  look.size = default_size;
  auto* size = cmd->add_option("--size", look.size, size_help);
  if (!default_size.empty()) size->capture_default_str();
  cmd->add_option("--fps", look.fps, "frame rate: 30, 25, 29.97 or 30000/1001")->capture_default_str();
  cmd->add_option("--style", look.style, "built-in style (" + std::string("friendly, anime") +
                                             ") or a style file (.json, see docs/face-rig.md)")
      ->capture_default_str();
  cmd->add_option("--gain", look.gains, "per-AU gain, e.g. --gain AU12=1.5 --gain AU26=0.8")->type_name("AU=G");
  cmd->add_option("--background", look.background,
                  "background colour (#rrggbb), image file (PNG, JPEG, ...) or 'transparent' (mov, webm, PNG frames)");
  // A command that seeds more than the blinks (review) also keeps the expression its own.
  if (with_seed) {
    cmd->add_option("--seed", look.seed, "seed of the procedural blinks")->capture_default_str();
    add_expression_options(cmd, look.expression);
  }
}

void add_encode_options(CLI::App* cmd, jobs::OutputSpec& out) {
  cmd->add_flag("-y,--overwrite", out.overwrite, "replace output files that already exist");
  cmd->add_option("--format", out.format,
                  "video format: mp4 (H.264 + AAC), mov (ProRes 4444 + PCM, alpha), webm (VP9 + Opus, alpha); "
                  "default: from the output's extension, else mp4")
      ->check(CLI::IsMember({"mp4", "mov", "webm"}));
  cmd->add_option("--crf", out.crf, "quality: H.264 0-51, VP9 0-63 (lower is better, larger)")->capture_default_str();
  cmd->add_option("--preset", out.preset, "x264 preset (ultrafast ... veryslow)")
      ->check(CLI::IsMember({"ultrafast", "superfast", "veryfast", "faster", "fast", "medium", "slow",
                             "slower", "veryslow"}))
      ->capture_default_str();
}

namespace {

void add_output_options(CLI::App* cmd, jobs::OutputSpec& out) {
  cmd->add_option("-o,--output", out.video, "the video to write (.mp4, .mov, .webm)");
  cmd->add_option("--png-dir", out.png_dir, "also write every frame as PNG into this directory");
  cmd->add_option("--contact-sheet", out.contact_sheet, "also write a PNG sheet of sampled frames");
  add_encode_options(cmd, out);
}

// The summary line and the exit code of a batch: 5 when some inputs failed.
CommandResult finish_batch(const jobs::BatchOptions& options, const jobs::BatchSummary& summary, Reporter& reporter) {
  reporter.progress().note(summary.text());
  if (summary.failed == 0) return {options.out_dir.string()};
  return {options.out_dir.string(), kSomeInputsFailed, "some inputs failed (see the lines above, or the report)"};
}

// ---------------------------------------------------------------- make

void add_export_option(CLI::App* cmd, std::vector<std::string>& exports, bool batch) {
  cmd->add_option("--export", exports,
                  batch ? "also write this export of each track beside its video: rhubarb-tsv, rhubarb-json, rhubarb-xml, "
                          "arkit-csv, arkit-json, live2d-json (repeat)"
                        : "also write an export of the track: FORMAT:FILE, FORMAT one of rhubarb-tsv, rhubarb-json, "
                          "rhubarb-xml, arkit-csv, arkit-json, live2d-json (repeat)")
      ->type_name(batch ? "FORMAT" : "FORMAT:FILE");
}

// A batch's --export names formats only: its files are named after each video.
std::vector<std::string> batch_exports(const std::vector<std::string>& specs) {
  for (const std::string& spec : specs) {
    if (spec.find(':') != std::string::npos)
      throw UsageError("--export " + spec + ": a batch names each export after its video; give the format alone");
    exports::parse_export_format(spec);
  }
  return specs;
}

struct MakeArgs {
  std::vector<std::string> inputs;
  std::string out_dir, model, save_track;
  jobs::LookSpec look;
  jobs::OutputSpec out;
  std::vector<std::string> exports;
};

CommandResult run_make(const MakeArgs& args, const GlobalArgs& global, Reporter& reporter) {
  const bool batch = !args.out_dir.empty();
  if (batch == !args.out.video.empty())
    throw UsageError("give -o OUT.mp4 for one input, or --out-dir DIR for a batch (not both)");
  if (!batch && args.inputs.size() != 1)
    throw UsageError("several inputs need --out-dir DIR (one MP4 per input, named after it)");
  if (batch && (!args.out.png_dir.empty() || !args.out.contact_sheet.empty() || !args.save_track.empty()))
    throw UsageError("--png-dir, --contact-sheet and --save-track take one input; drop --out-dir (or use voiceface batch)");
  if (!batch) {
    jobs::MakeOptions options;
    options.input = args.inputs.front();
    options.model = args.model;
    options.save_track = args.save_track;
    options.look = args.look;
    options.outputs = args.out;
    options.exports = args.exports;
    options.threads = global.threads;
    return {jobs::run_make(options, reporter.progress())};
  }
  // Several inputs are a batch, with the batch's fault isolation, skipping and exit 5.
  jobs::BatchOptions options;
  options.inputs.assign(args.inputs.begin(), args.inputs.end());
  options.out_dir = args.out_dir;
  options.model = args.model;
  options.look = args.look;
  options.encode = args.out;
  options.exports = batch_exports(args.exports);
  options.threads = global.threads;
  return finish_batch(options, jobs::run_batch(options, reporter.progress()), reporter);
}

// ---------------------------------------------------------------- batch

struct BatchArgs {
  std::vector<std::string> inputs;
  std::string shard = "0/1";
  jobs::BatchOptions options;
  std::string out_dir, model, report;
};

CommandResult run_batch(BatchArgs args, const GlobalArgs& global, Reporter& reporter) {
  jobs::BatchOptions& options = args.options;
  options.inputs.assign(args.inputs.begin(), args.inputs.end());
  options.out_dir = args.out_dir;
  options.model = args.model;
  options.report = args.report;
  options.shard = jobs::Shard::parse(args.shard);
  options.exports = batch_exports(options.exports);
  options.threads = global.threads;
  return finish_batch(options, jobs::run_batch(options, reporter.progress()), reporter);
}

// ---------------------------------------------------------------- check

struct CheckArgs {
  jobs::CheckOptions options;
  bool json = false;
  std::string fail_outside;  // "", "detectable" or "acceptable"
};

// The report on stdout (it is the command's data); with --fail-outside, exit 6 when the
// lag is beyond that limit or cannot be measured, since then sync cannot be vouched for.
CommandResult run_check(const CheckArgs& args, Reporter& reporter) {
  const check::SyncReport report = jobs::run_check(args.options, reporter.progress());
  const std::string text = args.json ? check::sync_report_json(report) + "\n" : check::sync_report_text(report);
  std::fwrite(text.data(), 1, text.size(), stdout);
  if (std::fflush(stdout) != 0) throw OutputError(file_message("stdout", "cannot write the report"));
  if (args.fail_outside.empty()) return {};
  if (!report.lag_ms) return {"", kOutOfSync, "the lag is undefined (" + report.no_lag_reason + ")"};
  const check::SyncBand band = check::band_of(*report.lag_ms);
  const bool outside = args.fail_outside == "detectable" ? band != check::SyncBand::undetectable
                                                         : band == check::SyncBand::unacceptable;
  if (!outside) return {};
  char why[160];
  std::snprintf(why, sizeof why, "lag %+.1f ms is %s by ITU-R BT.1359 (--fail-outside %s)", *report.lag_ms,
                check::to_string(band).c_str(), args.fail_outside.c_str());
  return {"", kOutOfSync, why};
}

}  // namespace

// ---------------------------------------------------------------- registration

std::vector<Command> register_commands(CLI::App& app) {
  std::vector<Command> commands;

  {
    auto args = std::make_shared<jobs::RenderOptions>();
    auto* cmd = app.add_subcommand("render", "render an AU track (OpenFace CSV) with its audio to an MP4");
    cmd->add_option("--track", args->track, "AU track, OpenFace CSV")->required();
    cmd->add_option("--audio", args->audio, "the speech (WAV, FLAC, OGG, MP3, M4A, MP4, ...)")->required();
    add_look_options(cmd, args->look, "512x512");
    add_output_options(cmd, args->outputs);
    add_export_option(cmd, args->exports, false);
    commands.push_back({cmd,
                        [args](const GlobalArgs& g, Reporter& r) {
                          args->threads = g.threads;
                          return CommandResult{jobs::run_render(*args, r.progress())};
                        },
                        [args] { return args->audio.string(); }});
  }
  {
    auto args = std::make_shared<jobs::CompareOptions>();
    auto* cmd = app.add_subcommand("compare", "several tracks' faces side by side over their AU curves");
    cmd->add_option("--audio", args->audio, "the speech")->required();
    cmd->add_option("--track", args->tracks, "LABEL=FILE.csv, an AU track (repeat)")->type_name("LABEL=CSV");
    cmd->add_option("--model", args->models, "LABEL=MODEL, predict a track with a model (repeat; LABEL= alone for the default model)")
        ->type_name("LABEL=MODEL");
    add_look_options(cmd, args->look, "1280x720");
    add_output_options(cmd, args->outputs);
    commands.push_back({cmd,
                        [args](const GlobalArgs& g, Reporter& r) {
                          args->threads = g.threads;
                          return CommandResult{jobs::run_compare(*args, r.progress())};
                        },
                        [args] { return args->audio.string(); }});
  }
  {
    auto args = std::make_shared<jobs::PredictOptions>();
    auto* cmd = app.add_subcommand("predict", "predict a per-frame AU track (OpenFace CSV) from speech");
    cmd->add_option("audio", args->audio, "the speech")->required();
    cmd->add_option("-o,--output", args->output, "the CSV to write (- for stdout)")->required();
    cmd->add_option("--model", args->model, "model file (default: the built-in model)");
    cmd->add_option("--fps", args->fps, "track frame rate")->capture_default_str();
    cmd->add_option("--seed", args->seed, "seed of the blinks the exports carry (and of --blink-rate's)")->capture_default_str();
    add_expression_options(cmd, args->expression);
    add_export_option(cmd, args->exports, false);
    cmd->add_flag("-y,--overwrite", args->overwrite, "replace the outputs if they exist");
    commands.push_back({cmd,
                        [args](const GlobalArgs& g, Reporter& r) {
                          args->threads = g.threads;
                          return CommandResult{jobs::run_predict(*args, r.progress(), std::cout)};
                        },
                        [args] { return args->audio.string(); }});
  }
  {
    auto args = std::make_shared<MakeArgs>();
    auto* cmd = app.add_subcommand("make", "speech to talking-face MP4 in one go (predict + render)");
    cmd->add_option("inputs", args->inputs, "the speech file(s)")->required();
    cmd->add_option("--out-dir", args->out_dir, "several inputs: write INPUT-NAME.mp4 for each here (as voiceface batch does)");
    cmd->add_option("--model", args->model, "model file (default: the built-in model)");
    cmd->add_option("--save-track", args->save_track, "also write the predicted AU track (OpenFace CSV)");
    add_look_options(cmd, args->look, "512x512");
    add_output_options(cmd, args->out);
    add_export_option(cmd, args->exports, false);
    commands.push_back({cmd, [args](const GlobalArgs& g, Reporter& r) { return run_make(*args, g, r); },
                        [args] { return args->inputs.empty() ? std::string() : args->inputs.front(); }});
  }
  {
    auto args = std::make_shared<BatchArgs>();
    auto* cmd = app.add_subcommand("batch", "many inputs (files, directories, manifest CSVs) to one MP4 each, resumable");
    cmd->add_option("inputs", args->inputs, "audio files, directories (searched recursively) and manifest CSVs")->required();
    cmd->add_option("--out-dir", args->out_dir, "where the outputs go, mirroring the inputs' paths")->required();
    cmd->add_option("--jobs", args->options.jobs, "inputs done at once (0 = one per core)")->capture_default_str();
    cmd->add_option("--shard", args->shard, "do only part I of N (0-based), e.g. 0/4; shards 0..N-1 cover every input once")
        ->capture_default_str();
    cmd->add_option("--report", args->report, "one row per input (.csv or .jsonl), appended as each finishes");
    cmd->add_option("--model", args->model, "model file (default: the built-in model)");
    add_look_options(cmd, args->options.look, "", "frame size WIDTHxHEIGHT (default 512x512; 1280x720 with --compare)");
    add_encode_options(cmd, args->options.encode);
    cmd->add_flag("--contact-sheet", args->options.contact_sheets, "also write NAME-sheet.png beside each video");
    cmd->add_flag("--track-out", args->options.tracks, "also write NAME.csv, the AU track each video shows");
    add_export_option(cmd, args->options.exports, true);
    cmd->add_option("--compare", args->options.compare,
                    "make side-by-side videos: LABEL=truth (the manifest's track), LABEL=model:FILE, LABEL=model: (repeat)")
        ->type_name("LABEL=SPEC");
    commands.push_back({cmd, [args](const GlobalArgs& g, Reporter& r) { return run_batch(*args, g, r); },
                        [args] { return args->inputs.empty() ? std::string() : args->inputs.front(); }});
  }
  {
    auto args = std::make_shared<CheckArgs>();
    auto* cmd = app.add_subcommand("check", "sync report of a track against its audio: lag of the mouth behind the loudness, "
                                            "mouth open in silence and speech, duration difference (ITU-R BT.1359 limits)");
    cmd->add_option("audio", args->options.audio, "the speech")->required();
    cmd->add_option("track", args->options.track, "the AU track (OpenFace CSV) to check")->required();
    cmd->add_flag("--json", args->json, "print one JSON object instead of text");
    cmd->add_option("--fail-outside", args->fail_outside,
                    "exit 6 when the lag is beyond BT.1359's detectability (+45/-125 ms) or acceptability (+90/-185 ms) "
                    "limit, or undefined")
        ->check(CLI::IsMember({"detectable", "acceptable"}));
    commands.push_back({cmd, [args](const GlobalArgs&, Reporter& r) { return run_check(*args, r); },
                        [args] { return args->options.audio.string(); }});
  }
  {
    auto args = std::make_shared<jobs::RigSheetOptions>();
    auto* cmd = app.add_subcommand("rig-sheet", "a PNG of the face at the rig's extremes (neutral, smile, mouth open, ...)");
    cmd->add_option("--style", args->look.style, "built-in style or style file (.json)")->capture_default_str();
    cmd->add_option("--gain", args->look.gains, "per-AU gain, e.g. AU12=1.5")->type_name("AU=G");
    cmd->add_option("--background", args->look.background, "background colour (#rrggbb) or image");
    cmd->add_option("--tile", args->tile, "size of each face in pixels")->check(CLI::Range(64, 1024))->capture_default_str();
    cmd->add_option("-o,--output", args->output, "the PNG to write")->required();
    cmd->add_flag("-y,--overwrite", args->overwrite, "replace the output if it exists");
    commands.push_back({cmd, [args](const GlobalArgs&, Reporter&) { return CommandResult{jobs::run_rig_sheet(*args)}; },
                        [args] { return args->look.style; }});
  }
  register_training_commands(app, commands);
  register_review_commands(app, commands);
  return commands;
}

}  // namespace voiceface::cli
