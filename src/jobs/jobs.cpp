#include "jobs/jobs.h"

#include <cerrno>
#include <cstring>
#include <initializer_list>
#include <memory>
#include <ostream>

#include "audio/decode.h"
#include "common/error.h"
#include "jobs/run_record.h"
#include "pipeline/image_io.h"
#include "pipeline/track_source.h"
#include "render/contact_sheet.h"
#include "track/openface_csv.h"
#include "track/retime.h"

namespace voiceface::jobs {
namespace fs = std::filesystem;

namespace {

std::string main_output(const OutputOptions& outputs) {
  return outputs.video ? outputs.video->string() : outputs.png_dir ? outputs.png_dir->string() : outputs.contact_sheet->string();
}

// What a job writes about its track besides the frames: the exports and, when a knob is
// set, the run record beside the main output.
struct TrackWork {
  Expression expression;
  std::vector<exports::ExportRequest> exports;
  fs::path record;  // empty: no knob set, no record

  TrackWork(const ExpressionSpec& spec, std::uint64_t seed, const std::vector<std::string>& export_specs,
            const fs::path& main)
      : expression(make_expression(spec, seed)), exports(parse_exports(export_specs)) {
    if (!expression.is_default() && !main.empty()) record = record_path_for(main);
  }
  void plan(std::vector<PlannedOutput>& planned) const {
    plan_exports(exports, planned);
    if (!record.empty()) planned.push_back({record, false});
  }
  // After the main outputs: the exports of `shown` and the record.
  void finish(const AuTrack& shown, const AudioInfo& audio, RunRecord run, Overwrite overwrite) const {
    write_exports(shown, expression, exports, {audio.source, audio.duration_seconds()}, overwrite);
    if (record.empty()) return;
    for (const exports::ExportRequest& e : exports) run.exports.push_back(to_string(e.format) + ":" + e.file.string());
    write_run_record(run, record, overwrite);
  }
};

OutputSpec resolved(OutputSpec spec, const OutputOptions& outputs) {
  if (outputs.video) spec.format = to_string(outputs.video_format);
  return spec;
}

// The files a look reads besides the audio (a style file, a background image): inputs an
// output must not replace.
std::vector<fs::path> look_files(const LookSpec& look) {
  std::vector<fs::path> files;
  if (fs::path(look.style).extension() == ".json") files.emplace_back(look.style);
  if (!look.background.empty() && look.background[0] != '#' && look.background != "transparent")
    files.emplace_back(look.background);
  return files;
}

std::vector<fs::path> with(std::vector<fs::path> files, std::initializer_list<fs::path> more) {
  files.insert(files.end(), more);
  return files;
}

}  // namespace

std::string run_render(const RenderOptions& options, ProgressSink& progress) {
  const cv::Size size = parse_size(options.look.size);
  const FrameRate rate = FrameRate::parse(options.look.fps);
  const FaceLook look = make_look(options.look);
  const OutputOptions outputs = make_outputs(options.outputs, options.threads);
  check_transparency(look, outputs);
  const TrackWork work(options.look.expression, options.look.seed, options.exports, main_output(outputs));
  std::vector<PlannedOutput> planned = planned_outputs(outputs);
  work.plan(planned);
  check_outputs(planned, outputs.overwrite);
  check_outputs_are_not_inputs(planned, with(look_files(options.look), {options.audio, options.track}));

  const AudioFile audio(options.audio);
  const std::int64_t frames = rate.frames_covering(audio.info().duration_seconds());
  const AuTrack track = apply_expression(CsvTrackSource("track", options.track).track_for(audio, rate, frames, progress),
                                         work.expression);
  render_face_video(audio, track, size, look, outputs, progress);
  work.finish(track, audio.info(), {"render", options.audio, options.track, {}, options.look, resolved(options.outputs, outputs), {}, {}},
              outputs.overwrite);
  return main_output(outputs);
}

std::string run_compare(const CompareOptions& options, ProgressSink& progress) {
  if (options.tracks.size() + options.models.size() < 1)
    throw UsageError("compare needs at least one --track LABEL=FILE.csv or --model LABEL=FILE");
  const cv::Size size = parse_size(options.look.size);
  const FrameRate rate = FrameRate::parse(options.look.fps);
  const FaceLook look = make_look(options.look);
  const OutputOptions outputs = make_outputs(options.outputs, options.threads);
  const Expression expression = make_expression(options.look.expression, options.look.seed);
  check_outputs(outputs);
  std::vector<fs::path> inputs = with(look_files(options.look), {options.audio});
  for (const auto& spec : options.tracks) inputs.push_back(split_labelled_path(spec).second);
  for (const auto& spec : options.models) inputs.push_back(split_labelled_path(spec).second);
  check_outputs_are_not_inputs(planned_outputs(outputs), inputs);

  // Every source is opened before any work, so a bad model file fails at once.
  std::vector<std::unique_ptr<TrackSource>> sources;
  for (const auto& spec : options.tracks) {
    auto [label, path] = split_labelled_path(spec);
    if (path.empty()) throw UsageError("--track " + spec + ": give the track file after '=' (LABEL=FILE.csv)");
    sources.push_back(std::make_unique<CsvTrackSource>(label, path));
  }
  for (const auto& spec : options.models) {
    auto [label, path] = split_labelled_path(spec);
    sources.push_back(std::make_unique<ModelTrackSource>(label, load_model_or_default(path), options.threads));
  }

  const AudioFile audio(options.audio);
  const std::int64_t frames = rate.frames_covering(audio.info().duration_seconds());
  std::vector<render::LabelledTrack> tracks;
  for (const auto& source : sources)
    tracks.push_back({source->label(), apply_expression(source->track_for(audio, rate, frames, progress), expression)});
  render_comparison_video(audio, tracks, size, look, outputs, progress);
  return main_output(outputs);
}

std::string run_predict(const PredictOptions& options, ProgressSink& progress, std::ostream& data_out) {
  const FrameRate rate = FrameRate::parse(options.fps);
  const Overwrite overwrite = options.overwrite ? Overwrite::allow : Overwrite::refuse;
  const bool to_stdout = options.output == "-";
  // A track written to stdout has no file to keep a record beside.
  const TrackWork work(options.expression, options.seed, options.exports, to_stdout ? fs::path() : options.output);
  std::vector<PlannedOutput> planned;
  if (!to_stdout) planned.push_back({options.output, false});
  work.plan(planned);
  check_outputs(planned, overwrite);
  check_outputs_are_not_inputs(planned, {options.audio, options.model});
  const auto model = load_model_or_default(options.model);
  const AudioFile audio(options.audio);
  const ModelTrackSource source(model_label(options.model), model, options.threads);
  const AuTrack track = apply_expression(
      source.track_for(audio, rate, rate.frames_covering(audio.info().duration_seconds()), progress), work.expression);
  if (to_stdout) {
    write_openface_csv(track, data_out);
    // A full disk or a closed pipe behind stdout must not pass for success: the stream's
    // state (for std::cout, stdio's) tells after a flush.
    data_out.flush();
    if (!data_out) throw OutputError(file_message("stdout", std::string("cannot write the track: ") + std::strerror(errno)));
  } else {
    write_openface_csv(track, options.output, overwrite);
  }
  LookSpec look;
  look.fps = options.fps;
  look.seed = options.seed;
  look.expression = options.expression;
  work.finish(track, audio.info(), {"predict", options.audio, {}, options.model, look, {}, options.output, {}}, overwrite);
  return to_stdout ? "" : options.output.string();
}

std::string run_make(const MakeOptions& options, ProgressSink& progress) {
  const cv::Size size = parse_size(options.look.size);
  const FrameRate rate = FrameRate::parse(options.look.fps);
  const FaceLook look = make_look(options.look);
  const OutputOptions outputs = make_outputs(options.outputs, options.threads);
  check_transparency(look, outputs);
  const TrackWork work(options.look.expression, options.look.seed, options.exports, main_output(outputs));
  std::vector<PlannedOutput> planned = planned_outputs(outputs);
  if (!options.save_track.empty()) planned.push_back({options.save_track, false});
  work.plan(planned);
  check_outputs(planned, outputs.overwrite);
  check_outputs_are_not_inputs(planned, with(look_files(options.look), {options.input, options.model}));

  const auto model = load_model_or_default(options.model);
  const ModelTrackSource source(model_label(options.model), model, options.threads);
  const AudioFile audio(options.input);
  const AuTrack track = apply_expression(
      source.track_for(audio, rate, rate.frames_covering(audio.info().duration_seconds()), progress), work.expression);
  if (!options.save_track.empty()) write_openface_csv(track, options.save_track, outputs.overwrite);
  render_face_video(audio, track, size, look, outputs, progress);
  work.finish(track, audio.info(),
              {"make", options.input, {}, options.model, options.look, resolved(options.outputs, outputs), options.save_track, {}},
              outputs.overwrite);
  return main_output(outputs);
}

check::SyncReport run_check(const CheckOptions& options, ProgressSink& progress) {
  // The track first: it is the quick one to read, and its mouth AUs are checked at once.
  const AuTrack track = bridge_gaps(read_openface_csv(options.track));
  progress.begin("check", 1);
  const AudioClip audio = decode_audio(options.audio);
  check::SyncReport report = check::sync_report(audio, track, options.track.string());
  progress.advance(1);
  progress.end();
  return report;
}

std::string run_rig_sheet(const RigSheetOptions& options) {
  const FaceLook look = make_look(options.look);
  if (look.transparent) throw UsageError("rig-sheet draws on the style's background: --background transparent is for render, make and batch");
  write_image(render::rig_sheet(look.style, options.tile), options.output,
              options.overwrite ? Overwrite::allow : Overwrite::refuse);
  return options.output.string();
}

}  // namespace voiceface::jobs
