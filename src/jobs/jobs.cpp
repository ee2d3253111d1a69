#include "jobs/jobs.h"

#include <cerrno>
#include <cstring>
#include <initializer_list>
#include <memory>
#include <ostream>

#include "audio/decode.h"
#include "common/error.h"
#include "pipeline/image_io.h"
#include "pipeline/track_source.h"
#include "render/contact_sheet.h"
#include "track/openface_csv.h"

namespace voiceface::jobs {
namespace fs = std::filesystem;

namespace {

std::string main_output(const OutputOptions& outputs) {
  return outputs.video ? outputs.video->string() : outputs.png_dir ? outputs.png_dir->string() : outputs.contact_sheet->string();
}

// The files a look reads besides the audio (a style file, a background image): inputs an
// output must not replace.
std::vector<fs::path> look_files(const LookSpec& look) {
  std::vector<fs::path> files;
  if (fs::path(look.style).extension() == ".json") files.emplace_back(look.style);
  if (!look.background.empty() && look.background[0] != '#') files.emplace_back(look.background);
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
  check_outputs(outputs);
  check_outputs_are_not_inputs(planned_outputs(outputs), with(look_files(options.look), {options.audio, options.track}));

  const AudioClip audio = decode_audio(options.audio);
  const std::int64_t frames = rate.frames_covering(audio.duration_seconds());
  const AuTrack track = CsvTrackSource("track", options.track).track_for(audio, rate, frames, progress);
  render_face_video(audio, track, size, look, outputs, progress);
  return main_output(outputs);
}

std::string run_compare(const CompareOptions& options, ProgressSink& progress) {
  if (options.tracks.size() + options.models.size() < 1)
    throw UsageError("compare needs at least one --track LABEL=FILE.csv or --model LABEL=FILE");
  const cv::Size size = parse_size(options.look.size);
  const FrameRate rate = FrameRate::parse(options.look.fps);
  const FaceLook look = make_look(options.look);
  const OutputOptions outputs = make_outputs(options.outputs, options.threads);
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

  const AudioClip audio = decode_audio(options.audio);
  const std::int64_t frames = rate.frames_covering(audio.duration_seconds());
  std::vector<render::LabelledTrack> tracks;
  for (const auto& source : sources) tracks.push_back({source->label(), source->track_for(audio, rate, frames, progress)});
  render_comparison_video(audio, tracks, size, look, outputs, progress);
  return main_output(outputs);
}

std::string run_predict(const PredictOptions& options, ProgressSink& progress, std::ostream& data_out) {
  const FrameRate rate = FrameRate::parse(options.fps);
  const Overwrite overwrite = options.overwrite ? Overwrite::allow : Overwrite::refuse;
  const bool to_stdout = options.output == "-";
  if (!to_stdout) {
    check_outputs({{options.output, false}}, overwrite);
    check_outputs_are_not_inputs({{options.output, false}}, {options.audio, options.model});
  }
  const auto model = load_model_or_default(options.model);
  const AudioClip audio = decode_audio(options.audio);
  const ModelTrackSource source(model_label(options.model), model, options.threads);
  const AuTrack track = source.track_for(audio, rate, rate.frames_covering(audio.duration_seconds()), progress);
  if (to_stdout) {
    write_openface_csv(track, data_out);
    // A full disk or a closed pipe behind stdout must not pass for success: the stream's
    // state (for std::cout, stdio's) tells after a flush.
    data_out.flush();
    if (!data_out) throw OutputError(file_message("stdout", std::string("cannot write the track: ") + std::strerror(errno)));
    return "";
  }
  write_openface_csv(track, options.output, overwrite);
  return options.output.string();
}

std::string run_make(const MakeOptions& options, ProgressSink& progress) {
  const cv::Size size = parse_size(options.look.size);
  const FrameRate rate = FrameRate::parse(options.look.fps);
  const FaceLook look = make_look(options.look);
  const OutputOptions outputs = make_outputs(options.outputs, options.threads);
  std::vector<PlannedOutput> planned = planned_outputs(outputs);
  if (!options.save_track.empty()) planned.push_back({options.save_track, false});
  check_outputs(planned, outputs.overwrite);
  check_outputs_are_not_inputs(planned, with(look_files(options.look), {options.input, options.model}));

  const auto model = load_model_or_default(options.model);
  const ModelTrackSource source(model_label(options.model), model, options.threads);
  const AudioClip audio = decode_audio(options.input);
  const AuTrack track = source.track_for(audio, rate, rate.frames_covering(audio.duration_seconds()), progress);
  if (!options.save_track.empty()) write_openface_csv(track, options.save_track, outputs.overwrite);
  render_face_video(audio, track, size, look, outputs, progress);
  return main_output(outputs);
}

std::string run_rig_sheet(const RigSheetOptions& options) {
  const FaceLook look = make_look(options.look);
  write_image(render::rig_sheet(look.style, options.tile), options.output,
              options.overwrite ? Overwrite::allow : Overwrite::refuse);
  return options.output.string();
}

}  // namespace voiceface::jobs
