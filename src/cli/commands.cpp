#include "cli/commands.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "audio/decode.h"
#include "common/error.h"
#include "model/model_file.h"
#include "model/predictor.h"
#include "pipeline/image_io.h"
#include "pipeline/render_job.h"
#include "pipeline/track_source.h"
#include "render/contact_sheet.h"
#include "track/openface_csv.h"

namespace voiceface::cli {
namespace fs = std::filesystem;

// ---------------------------------------------------------------- reporting

Reporter::Reporter(const GlobalArgs& args) : quiet_(args.quiet) {
  const bool json = args.progress == "json";
  if (json) {
    auto sink = std::make_unique<JsonProgress>(stderr);
    json_ = sink.get();
    progress_ = std::move(sink);
  } else if (args.quiet || args.progress == "none") {
    progress_ = std::make_unique<NullProgress>();
  } else {
    progress_ = std::make_unique<TerminalProgress>(stderr);
  }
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

void Reporter::note(const std::string& text) {
  if (!quiet_ && !json_) std::fprintf(stderr, "voiceface: %s\n", text.c_str());
}

// ---------------------------------------------------------------- shared option groups

namespace {

void add_look_options(CLI::App* cmd, LookArgs& look, const std::string& default_size) {
  look.size = default_size;
  cmd->add_option("--size", look.size, "frame size WIDTHxHEIGHT (even numbers)")->capture_default_str();
  cmd->add_option("--fps", look.fps, "frame rate: 30, 25, 29.97 or 30000/1001")->capture_default_str();
  cmd->add_option("--style", look.style, "built-in style (" + std::string("friendly, anime") +
                                             ") or a style file (.json, see docs/face-rig.md)")
      ->capture_default_str();
  cmd->add_option("--gain", look.gains, "per-AU gain, e.g. --gain AU12=1.5 --gain AU26=0.8")->type_name("AU=G");
  cmd->add_option("--background", look.background, "background colour (#rrggbb) or image file (PNG, JPEG, ...)");
  cmd->add_option("--seed", look.seed, "seed of the procedural blinks")->capture_default_str();
}

void add_output_options(CLI::App* cmd, OutputArgs& out, bool video_required) {
  auto* o = cmd->add_option("-o,--output", out.video, "the MP4 to write");
  if (video_required) o->required();
  cmd->add_option("--png-dir", out.png_dir, "also write every frame as PNG into this directory");
  cmd->add_option("--contact-sheet", out.contact_sheet, "also write a PNG sheet of sampled frames");
  cmd->add_flag("-y,--overwrite", out.overwrite, "replace output files that already exist");
  cmd->add_option("--crf", out.crf, "H.264 quality, 0-51 (lower is better, larger)")->capture_default_str();
  cmd->add_option("--preset", out.preset, "x264 preset (ultrafast ... veryslow)")
      ->check(CLI::IsMember({"ultrafast", "superfast", "veryfast", "faster", "fast", "medium", "slow",
                             "slower", "veryslow"}))
      ->capture_default_str();
}

std::shared_ptr<const model::Model> load_model_or_default(const std::string& path) {
  if (path.empty()) return std::make_shared<const model::Model>(model::load_default_model());
  return std::make_shared<const model::Model>(model::load_model(path));
}

std::string model_label(const std::string& path) {
  return path.empty() ? std::string("voiceface") : fs::path(path).stem().string();
}

// ---------------------------------------------------------------- output safety

// The file a path names, for comparing outputs with each other and with inputs:
// absolute, "..", "." and symbolic links in its existing part resolved.
fs::path resolved(const fs::path& path) {
  std::error_code ec;
  const fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  return ec ? fs::absolute(path).lexically_normal() : p;
}

// Refuses, before any work, outputs that would destroy this run's own inputs or each
// other: an output that is an input would be replaced by what was made from it (with
// --overwrite), two outputs with one name would leave only the last. Empty entries are
// options not given.
void check_output_names(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs) {
  std::vector<std::pair<fs::path, std::string>> seen;
  for (const auto& output : outputs) {
    if (output.empty()) continue;
    const fs::path target = resolved(output);
    for (const auto& [other, name] : seen)
      if (other == target) throw UsageError(output + " is given as two outputs (" + name + " and " + output + ")");
    seen.emplace_back(target, output);
    std::error_code ec;
    for (const auto& input : inputs)
      if (!input.empty() && fs::equivalent(input, output, ec))
        throw OutputError(file_message(output, "is also an input of this command (" + input +
                                                   "); write the output elsewhere"));
  }
}

// The files a look reads (a style file, a background image).
std::vector<std::string> look_inputs(const LookArgs& look) {
  std::vector<std::string> files;
  if (fs::path(look.style).extension() == ".json") files.push_back(look.style);
  if (!look.background.empty() && look.background[0] != '#') files.push_back(look.background);
  return files;
}

std::vector<std::string> output_files(const OutputArgs& out) { return {out.video, out.contact_sheet}; }

std::vector<std::string> joined(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// ---------------------------------------------------------------- render

struct RenderArgs {
  std::string track, audio;
  LookArgs look;
  OutputArgs out;
};

std::string run_render(const RenderArgs& args, const GlobalArgs& global, Reporter& reporter) {
  const cv::Size size = parse_size(args.look.size);
  const FrameRate rate = FrameRate::parse(args.look.fps);
  const FaceLook look = make_look(args.look);
  const OutputOptions outputs = make_outputs(args.out, global.threads);
  check_output_names(output_files(args.out), joined({args.audio, args.track}, look_inputs(args.look)));
  check_outputs(outputs);

  const AudioClip audio = decode_audio(args.audio);
  const std::int64_t frames = rate.frames_covering(audio.duration_seconds());
  const AuTrack track = CsvTrackSource("track", args.track).track_for(audio, rate, frames, reporter.progress());
  render_face_video(audio, track, size, look, outputs, reporter.progress());
  return outputs.video ? outputs.video->string() : outputs.png_dir ? outputs.png_dir->string() : outputs.contact_sheet->string();
}

// ---------------------------------------------------------------- compare

struct CompareArgs {
  std::string audio;
  std::vector<std::string> tracks, models;
  LookArgs look;
  OutputArgs out;
};

std::string run_compare(const CompareArgs& args, const GlobalArgs& global, Reporter& reporter) {
  if (args.tracks.size() + args.models.size() < 1)
    throw UsageError("compare needs at least one --track LABEL=FILE.csv or --model LABEL=FILE");
  const cv::Size size = parse_size(args.look.size);
  const FrameRate rate = FrameRate::parse(args.look.fps);
  const FaceLook look = make_look(args.look);
  const OutputOptions outputs = make_outputs(args.out, global.threads);
  std::vector<std::string> inputs = joined({args.audio}, look_inputs(args.look));
  for (const auto& spec : joined(args.tracks, args.models)) inputs.push_back(split_labelled_path(spec).second.string());
  check_output_names(output_files(args.out), inputs);
  check_outputs(outputs);

  // Every source is opened before any work, so a bad model file fails at once.
  std::vector<std::unique_ptr<TrackSource>> sources;
  for (const auto& spec : args.tracks) {
    auto [label, path] = split_labelled_path(spec);
    if (path.empty()) throw UsageError("--track " + spec + ": give the track file after '=' (LABEL=FILE.csv)");
    sources.push_back(std::make_unique<CsvTrackSource>(label, path));
  }
  for (const auto& spec : args.models) {
    auto [label, path] = split_labelled_path(spec);
    sources.push_back(std::make_unique<ModelTrackSource>(label, load_model_or_default(path.string()), global.threads));
  }

  const AudioClip audio = decode_audio(args.audio);
  const std::int64_t frames = rate.frames_covering(audio.duration_seconds());
  std::vector<render::LabelledTrack> tracks;
  for (const auto& source : sources)
    tracks.push_back({source->label(), source->track_for(audio, rate, frames, reporter.progress())});
  render_comparison_video(audio, tracks, size, look, outputs, reporter.progress());
  return outputs.video ? outputs.video->string() : outputs.png_dir ? outputs.png_dir->string() : outputs.contact_sheet->string();
}

// ---------------------------------------------------------------- predict

struct PredictArgs {
  std::string audio, output, model, fps = "30";
  bool overwrite = false;
};

std::string run_predict(const PredictArgs& args, const GlobalArgs& global, Reporter& reporter) {
  const FrameRate rate = FrameRate::parse(args.fps);
  const Overwrite overwrite = args.overwrite ? Overwrite::allow : Overwrite::refuse;
  if (args.output != "-") {
    check_output_names({args.output}, {args.audio, args.model});
    AtomicOutput probe(args.output, overwrite);  // fail before the work
  }
  const auto model = load_model_or_default(args.model);
  const AudioClip audio = decode_audio(args.audio);
  const ModelTrackSource source(model_label(args.model), model, global.threads);
  const AuTrack track = source.track_for(audio, rate, rate.frames_covering(audio.duration_seconds()), reporter.progress());
  if (args.output == "-") {
    write_openface_csv(track, std::cout);
    // A closed pipe or a full disk behind stdout must not pass for success: cout writes
    // through stdio, whose buffer and error flag tell.
    std::cout.flush();
    if (!std::cout || std::fflush(stdout) != 0 || std::ferror(stdout))
      throw OutputError(file_message("stdout", std::string("cannot write the track: ") + std::strerror(errno)));
    return "";
  }
  write_openface_csv(track, args.output, overwrite);
  return args.output;
}

// ---------------------------------------------------------------- make

struct MakeArgs {
  std::vector<std::string> inputs;
  std::string out_dir, model, save_track;
  LookArgs look;
  OutputArgs out;
};

std::string run_make(const MakeArgs& args, const GlobalArgs& global, Reporter& reporter) {
  const bool batch = !args.out_dir.empty();
  if (batch == !args.out.video.empty())
    throw UsageError("give -o OUT.mp4 for one input, or --out-dir DIR for a batch (not both)");
  if (!batch && args.inputs.size() != 1)
    throw UsageError("several inputs need --out-dir DIR (one MP4 per input, named after it)");
  if (batch && (!args.out.png_dir.empty() || !args.out.contact_sheet.empty() || !args.save_track.empty()))
    throw UsageError("--png-dir, --contact-sheet and --save-track take one input; drop --out-dir");

  // Every input's output is known before the first is made: one name for two inputs
  // (a.wav and b/a.mp3 in a batch), an output that is an input, or an output that exists
  // fails now, not after half the batch. A batch output is DIR/ + the input's file name
  // with .mp4 for its extension, whatever directories or ".." the input's path holds.
  std::vector<std::string> videos;
  for (const auto& input : args.inputs)
    videos.push_back(batch ? (fs::path(args.out_dir) / fs::path(input).stem()).string() + ".mp4" : args.out.video);
  for (std::size_t i = 0; i < videos.size(); ++i)
    for (std::size_t j = 0; j < i; ++j)
      if (resolved(videos[i]) == resolved(videos[j]))
        throw UsageError(args.inputs[j] + " and " + args.inputs[i] + " would both be written to " + videos[i] +
                         "; rename one, or make them in two runs");
  check_output_names(joined(videos, {args.out.contact_sheet, args.save_track}),
                     joined(joined(args.inputs, {args.model}), look_inputs(args.look)));

  const cv::Size size = parse_size(args.look.size);
  const FrameRate rate = FrameRate::parse(args.look.fps);
  const FaceLook look = make_look(args.look);
  const auto model = load_model_or_default(args.model);
  const ModelTrackSource source(model_label(args.model), model, global.threads);
  if (batch) ensure_writable_directory(args.out_dir, true);
  std::vector<OutputOptions> outputs;
  for (const auto& video : videos) {
    OutputArgs out_args = args.out;
    out_args.video = video;
    outputs.push_back(make_outputs(out_args, global.threads));
    check_outputs(outputs.back());
  }
  const Overwrite overwrite = args.out.overwrite ? Overwrite::allow : Overwrite::refuse;
  if (!args.save_track.empty()) AtomicOutput probe(args.save_track, overwrite);

  for (std::size_t i = 0; i < args.inputs.size(); ++i) {
    if (batch) reporter.note("[" + std::to_string(i + 1) + "/" + std::to_string(args.inputs.size()) + "] " + args.inputs[i]);
    const AudioClip audio = decode_audio(args.inputs[i]);
    const AuTrack track = source.track_for(audio, rate, rate.frames_covering(audio.duration_seconds()), reporter.progress());
    if (!args.save_track.empty()) write_openface_csv(track, args.save_track, overwrite);
    render_face_video(audio, track, size, look, outputs[i], reporter.progress());
  }
  return batch ? args.out_dir : args.out.video;
}

// ---------------------------------------------------------------- rig-sheet

struct RigSheetArgs {
  LookArgs look;
  std::string output;
  int tile = 256;
  bool overwrite = false;
};

std::string run_rig_sheet(const RigSheetArgs& args) {
  const FaceLook look = make_look(args.look);
  write_image(render::rig_sheet(look.style, args.tile), args.output,
              args.overwrite ? Overwrite::allow : Overwrite::refuse);
  return args.output;
}

}  // namespace

// ---------------------------------------------------------------- registration

std::vector<Command> register_commands(CLI::App& app) {
  std::vector<Command> commands;

  {
    auto args = std::make_shared<RenderArgs>();
    auto* cmd = app.add_subcommand("render", "render an AU track (OpenFace CSV) with its audio to an MP4");
    cmd->add_option("--track", args->track, "AU track, OpenFace CSV")->required();
    cmd->add_option("--audio", args->audio, "the speech (WAV, FLAC, OGG, MP3, M4A, MP4, ...)")->required();
    add_look_options(cmd, args->look, "512x512");
    add_output_options(cmd, args->out, false);
    commands.push_back({cmd, [args](const GlobalArgs& g, Reporter& r) { return run_render(*args, g, r); },
                        [args] { return args->audio; }});
  }
  {
    auto args = std::make_shared<CompareArgs>();
    auto* cmd = app.add_subcommand("compare", "several tracks' faces side by side over their AU curves");
    cmd->add_option("--audio", args->audio, "the speech")->required();
    cmd->add_option("--track", args->tracks, "LABEL=FILE.csv, an AU track (repeat)")->type_name("LABEL=CSV");
    cmd->add_option("--model", args->models, "LABEL=MODEL, predict a track with a model (repeat; LABEL= alone for the default model)")
        ->type_name("LABEL=MODEL");
    add_look_options(cmd, args->look, "1280x720");
    add_output_options(cmd, args->out, false);
    commands.push_back({cmd, [args](const GlobalArgs& g, Reporter& r) { return run_compare(*args, g, r); },
                        [args] { return args->audio; }});
  }
  {
    auto args = std::make_shared<PredictArgs>();
    auto* cmd = app.add_subcommand("predict", "predict a per-frame AU track (OpenFace CSV) from speech");
    cmd->add_option("audio", args->audio, "the speech")->required();
    cmd->add_option("-o,--output", args->output, "the CSV to write (- for stdout)")->required();
    cmd->add_option("--model", args->model, "model file (default: the built-in model)");
    cmd->add_option("--fps", args->fps, "track frame rate")->capture_default_str();
    cmd->add_flag("-y,--overwrite", args->overwrite, "replace the output if it exists");
    commands.push_back({cmd, [args](const GlobalArgs& g, Reporter& r) { return run_predict(*args, g, r); },
                        [args] { return args->audio; }});
  }
  {
    auto args = std::make_shared<MakeArgs>();
    auto* cmd = app.add_subcommand("make", "speech to talking-face MP4 in one go (predict + render)");
    cmd->add_option("inputs", args->inputs, "the speech file(s)")->required();
    cmd->add_option("--out-dir", args->out_dir, "batch: write INPUT-NAME.mp4 for each input here");
    cmd->add_option("--model", args->model, "model file (default: the built-in model)");
    cmd->add_option("--save-track", args->save_track, "also write the predicted AU track (OpenFace CSV)");
    add_look_options(cmd, args->look, "512x512");
    add_output_options(cmd, args->out, false);
    commands.push_back({cmd, [args](const GlobalArgs& g, Reporter& r) { return run_make(*args, g, r); },
                        [args] { return args->inputs.empty() ? std::string() : args->inputs.front(); }});
  }
  {
    auto args = std::make_shared<RigSheetArgs>();
    auto* cmd = app.add_subcommand("rig-sheet", "a PNG of the face at the rig's extremes (neutral, smile, mouth open, ...)");
    cmd->add_option("--style", args->look.style, "built-in style or style file (.json)")->capture_default_str();
    cmd->add_option("--gain", args->look.gains, "per-AU gain, e.g. AU12=1.5")->type_name("AU=G");
    cmd->add_option("--background", args->look.background, "background colour (#rrggbb) or image");
    cmd->add_option("--tile", args->tile, "size of each face in pixels")->check(CLI::Range(64, 1024))->capture_default_str();
    cmd->add_option("-o,--output", args->output, "the PNG to write")->required();
    cmd->add_flag("-y,--overwrite", args->overwrite, "replace the output if it exists");
    commands.push_back({cmd, [args](const GlobalArgs&, Reporter&) { return run_rig_sheet(*args); },
                        [args] { return args->look.style; }});
  }
  register_training_commands(app, commands);
  return commands;
}

}  // namespace voiceface::cli
