#include "jobs/run_record.h"

#include <ostream>

#include <nlohmann/json.hpp>

namespace voiceface::jobs {
namespace fs = std::filesystem;

fs::path record_path_for(const fs::path& main_output) {
  fs::path base = main_output;
  while (!base.empty() && !base.has_filename()) base = base.parent_path();  // "frames/" -> "frames"
  return fs::path(base).replace_extension().string() + ".voiceface.json";
}

namespace {

std::string number(double value) {
  std::string text = nlohmann::json(value).dump();
  if (text.size() > 2 && text.compare(text.size() - 2, 2, ".0") == 0) text.resize(text.size() - 2);
  return text;
}

// The knobs as options: only those that differ from the defaults.
void add_expression(const ExpressionSpec& e, std::vector<std::string>& args) {
  if (e.mouth_only) args.push_back("--mouth-only");
  if (e.smile_bias != 0) args.insert(args.end(), {"--smile-bias", number(e.smile_bias)});
  if (e.smoothing_ms != 0) args.insert(args.end(), {"--smoothing", number(e.smoothing_ms)});
  if (e.no_blinks) args.push_back("--no-blinks");
  if (e.blink_rate) args.insert(args.end(), {"--blink-rate", number(*e.blink_rate)});
}

}  // namespace

std::vector<std::string> reproducing_arguments(const RunRecord& r) {
  std::vector<std::string> args = {r.command};
  if (r.command == "render") {
    args.insert(args.end(), {"--track", r.track.string(), "--audio", r.audio.string()});
  } else {
    args.push_back(r.audio.string());
    if (!r.model.empty()) args.insert(args.end(), {"--model", r.model.string()});
  }
  if (r.command == "predict") {
    args.insert(args.end(), {"-o", r.track_file.string(), "--fps", r.look.fps});
  } else {
    const OutputSpec& o = r.outputs;
    if (!o.video.empty()) args.insert(args.end(), {"-o", o.video.string()});
    if (!o.png_dir.empty()) args.insert(args.end(), {"--png-dir", o.png_dir.string()});
    if (!o.contact_sheet.empty()) args.insert(args.end(), {"--contact-sheet", o.contact_sheet.string()});
    if (!r.track_file.empty()) args.insert(args.end(), {"--save-track", r.track_file.string()});
    if (!o.format.empty()) args.insert(args.end(), {"--format", o.format});
    args.insert(args.end(), {"--crf", std::to_string(o.crf), "--preset", o.preset});
    args.insert(args.end(), {"--size", r.look.size, "--fps", r.look.fps, "--style", r.look.style});
    for (const std::string& g : r.look.gains) args.insert(args.end(), {"--gain", g});
    if (!r.look.background.empty()) args.insert(args.end(), {"--background", r.look.background});
  }
  args.insert(args.end(), {"--seed", std::to_string(r.look.seed)});
  add_expression(r.look.expression, args);
  for (const std::string& e : r.exports) args.insert(args.end(), {"--export", e});
  return args;
}

void write_run_record(const RunRecord& r, const fs::path& path, Overwrite overwrite) {
  const ExpressionSpec& e = r.look.expression;
  nlohmann::ordered_json outputs = nlohmann::ordered_json::object();
  const auto add_output = [&](const char* name, const fs::path& p) {
    if (!p.empty()) outputs[name] = p.string();
  };
  add_output("video", r.outputs.video);
  add_output("png_dir", r.outputs.png_dir);
  add_output("contact_sheet", r.outputs.contact_sheet);
  add_output("track", r.track_file);
  nlohmann::ordered_json inputs = {{"audio", r.audio.string()}};
  if (!r.track.empty()) inputs["track"] = r.track.string();
  if (r.track.empty()) inputs["model"] = r.model.empty() ? "built-in" : r.model.string();
  nlohmann::ordered_json look = {{"fps", r.look.fps}, {"seed", r.look.seed}};
  if (r.command != "predict") {
    look["size"] = r.look.size;
    look["style"] = r.look.style;
    look["gains"] = r.look.gains;
    look["background"] = r.look.background;
    look["format"] = r.outputs.format;
  }
  const std::vector<std::string> args = reproducing_arguments(r);
  const nlohmann::ordered_json record = {
      {"voiceface", VOICEFACE_VERSION},
      {"command", r.command},
      {"inputs", inputs},
      {"look", look},
      {"expression",
       {{"mouth_only", e.mouth_only},
        {"smile_bias", e.smile_bias},
        {"smoothing_ms", e.smoothing_ms},
        {"no_blinks", e.no_blinks},
        {"blink_rate", e.blink_rate ? nlohmann::ordered_json(*e.blink_rate) : nlohmann::ordered_json()}}},
      {"outputs", outputs},
      {"exports", r.exports},
      {"arguments", args},
  };
  write_file_atomically(path, overwrite, [&](std::ostream& out) { out << record.dump(2) << '\n'; });
}

}  // namespace voiceface::jobs
