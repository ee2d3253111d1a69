#include "exports/exports.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "exports/blendshapes.h"
#include "exports/mouth_cues.h"

namespace voiceface::exports {
namespace fs = std::filesystem;

namespace {

struct FormatInfo {
  ExportFormat format;
  const char* name;
  const char* suffix;
};
const std::vector<FormatInfo>& format_table() {
  static const std::vector<FormatInfo> table = {
      {ExportFormat::rhubarb_tsv, "rhubarb-tsv", ".rhubarb.tsv"},
      {ExportFormat::rhubarb_json, "rhubarb-json", ".rhubarb.json"},
      {ExportFormat::rhubarb_xml, "rhubarb-xml", ".rhubarb.xml"},
      {ExportFormat::arkit_csv, "arkit-csv", ".arkit.csv"},
      {ExportFormat::arkit_json, "arkit-json", ".arkit.json"},
      {ExportFormat::live2d_json, "live2d-json", ".motion3.json"},
  };
  return table;
}
const FormatInfo& info(ExportFormat format) {
  for (const FormatInfo& i : format_table())
    if (i.format == format) return i;
  throw std::logic_error("unknown export format");
}

std::string format_names() {
  std::string names;
  for (const FormatInfo& i : format_table()) names += (names.empty() ? "" : ", ") + std::string(i.name);
  return names;
}

// Rhubarb's times: seconds with two decimals.
std::string centiseconds(int cs) {
  char text[32];
  std::snprintf(text, sizeof text, "%d.%02d", cs / 100, cs % 100);
  return text;
}

std::string fixed(double value, int decimals) {
  char text[48];
  std::snprintf(text, sizeof text, "%.*f", decimals, value);
  return text;
}
// A number rounded for a JSON file: 0.1234 stays 0.1234, not 0.12340000000000001.
double rounded(double value, int decimals) {
  const double scale = std::pow(10.0, decimals);
  return std::round(value * scale) / scale;
}

// JSON with objects and arrays of objects indented, and arrays of scalars on one line
// (a curve's segments, a frame's weights), as Cubism Editor writes motion3.json.
void write_json(const nlohmann::ordered_json& value, std::ostream& out, int depth = 0) {
  const std::string indent(static_cast<std::size_t>(2 * depth + 2), ' '), close(static_cast<std::size_t>(2 * depth), ' ');
  const bool scalars = value.is_array() && std::none_of(value.begin(), value.end(), [](const auto& v) { return v.is_structured(); });
  if (!value.is_structured() || scalars || value.empty()) {
    out << value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    return;
  }
  out << (value.is_object() ? "{\n" : "[\n");
  std::size_t i = 0;
  for (auto it = value.begin(); it != value.end(); ++it, ++i) {
    out << indent;
    if (value.is_object()) out << nlohmann::json(it.key()).dump() << ": ";
    write_json(*it, out, depth + 1);
    out << (i + 1 < value.size() ? ",\n" : "\n");
  }
  out << close << (value.is_object() ? "}" : "]");
}

std::string xml_escaped(const std::string& text) {
  std::string out;
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string sound_file(const ExportContext& context) {
  if (context.sound_file.empty()) return "";
  std::error_code ec;
  const fs::path absolute = fs::absolute(context.sound_file, ec);
  return ec ? context.sound_file : absolute.lexically_normal().string();
}

double duration(const AuTrack& track, const ExportContext& context) {
  return context.duration_seconds ? *context.duration_seconds : track.duration_seconds();
}

void write_rhubarb(const AuTrack& track, ExportFormat format, const ExportContext& context, std::ostream& out) {
  const std::vector<MouthCue> cues = mouth_cues(track, duration(track, context));
  const int end = cues.back().end_cs;
  switch (format) {
    case ExportFormat::rhubarb_tsv:
      // Each cue's start and shape; the last line is the end of the recording, closed (X).
      for (const MouthCue& cue : cues)
        if (cue.end_cs > cue.start_cs) out << centiseconds(cue.start_cs) << '\t' << cue.shape << '\n';
      out << centiseconds(end) << "\tX\n";
      return;
    case ExportFormat::rhubarb_json:
      out << "{\n  \"metadata\": {\n    \"soundFile\": " << nlohmann::json(sound_file(context)).dump()
          << ",\n    \"duration\": " << centiseconds(end) << "\n  },\n  \"mouthCues\": [\n";
      for (std::size_t i = 0; i < cues.size(); ++i)
        out << "    { \"start\": " << centiseconds(cues[i].start_cs) << ", \"end\": " << centiseconds(cues[i].end_cs)
            << ", \"value\": \"" << cues[i].shape << "\" }" << (i + 1 < cues.size() ? ",\n" : "\n");
      out << "  ]\n}\n";
      return;
    default:
      out << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<rhubarbResult>\n  <metadata>\n    <soundFile>"
          << xml_escaped(sound_file(context)) << "</soundFile>\n    <duration>" << centiseconds(end)
          << "</duration>\n  </metadata>\n  <mouthCues>\n";
      for (const MouthCue& cue : cues)
        out << "    <mouthCue start=\"" << centiseconds(cue.start_cs) << "\" end=\"" << centiseconds(cue.end_cs) << "\">"
            << cue.shape << "</mouthCue>\n";
      out << "  </mouthCues>\n</rhubarbResult>\n";
      return;
  }
}

void write_arkit_csv(const AuTrack& track, std::ostream& out) {
  std::string line = "frame,timestamp";
  for (const std::string& name : arkit_blendshape_names()) line += "," + name;
  out << line << '\n';
  for (std::int64_t f = 0; f < track.frames(); ++f) {
    line = std::to_string(f + 1) + "," + fixed(track.rate().time_of(f), 6);
    for (const float w : arkit_weights(track, f)) line += "," + fixed(w, 4);
    out << line << '\n';
  }
}

void write_arkit_json(const AuTrack& track, std::ostream& out) {
  nlohmann::ordered_json frames = nlohmann::ordered_json::array();
  for (std::int64_t f = 0; f < track.frames(); ++f) {
    nlohmann::ordered_json weights = nlohmann::ordered_json::array();
    for (const float w : arkit_weights(track, f)) weights.push_back(rounded(w, 4));
    frames.push_back({{"time", rounded(track.rate().time_of(f), 6)}, {"weights", std::move(weights)}});
  }
  const nlohmann::ordered_json document = {{"format", "arkit-52"},
                                           {"frame_rate", track.rate().to_string()},
                                           {"fps", track.rate().fps()},
                                           {"frame_count", track.frames()},
                                           {"duration", rounded(track.duration_seconds(), 6)},
                                           {"names", arkit_blendshape_names()},
                                           {"frames", std::move(frames)}};
  write_json(document, out);
  out << '\n';
}

// motion3.json: one linear curve per parameter, a point per frame.
void write_live2d(const AuTrack& track, std::ostream& out) {
  const auto& parameters = live2d_parameters();
  std::vector<nlohmann::ordered_json> segments(parameters.size(), nlohmann::ordered_json::array());
  const std::int64_t points = std::max<std::int64_t>(track.frames(), 1);
  for (std::int64_t f = 0; f < points; ++f) {
    const double t = rounded(track.rate().time_of(f), 6);
    const std::vector<float> values =
        track.frames() > 0 ? live2d_values(track, f) : live2d_values(AuTrack(track.rate(), {}, 1), 0);
    for (std::size_t p = 0; p < parameters.size(); ++p) {
      if (f > 0) segments[p].push_back(0);  // a linear segment to this point
      segments[p].push_back(t);
      segments[p].push_back(rounded(values[p], 4));
    }
  }
  nlohmann::ordered_json curves = nlohmann::ordered_json::array();
  for (std::size_t p = 0; p < parameters.size(); ++p)
    curves.push_back({{"Target", "Parameter"}, {"Id", parameters[p].id}, {"Segments", std::move(segments[p])}});
  const auto count = static_cast<std::int64_t>(parameters.size());
  const nlohmann::ordered_json document = {
      {"Version", 3},
      {"Meta",
       {{"Duration", rounded(track.duration_seconds(), 6)},
        {"Fps", track.rate().fps()},
        {"Loop", false},
        {"AreBeziersRestricted", true},
        {"CurveCount", count},
        {"TotalSegmentCount", count * (points - 1)},
        {"TotalPointCount", count * points},
        {"UserDataCount", 0},
        {"TotalUserDataSize", 0}}},
      {"Curves", std::move(curves)}};
  write_json(document, out);
  out << '\n';
}

}  // namespace

const std::vector<ExportFormat>& export_formats() {
  static const std::vector<ExportFormat> formats = [] {
    std::vector<ExportFormat> out;
    for (const FormatInfo& i : format_table()) out.push_back(i.format);
    return out;
  }();
  return formats;
}

std::string to_string(ExportFormat format) { return info(format).name; }
std::string export_suffix(ExportFormat format) { return info(format).suffix; }

ExportFormat parse_export_format(const std::string& name) {
  for (const FormatInfo& i : format_table())
    if (name == i.name) return i.format;
  throw UsageError("unknown export format '" + name + "' (want " + format_names() + ")");
}

ExportRequest parse_export_request(const std::string& spec) {
  const auto colon = spec.find(':');
  if (colon == std::string::npos || colon + 1 == spec.size())
    throw UsageError("--export " + spec + ": want FORMAT:FILE, e.g. rhubarb-tsv:cues.tsv (formats: " + format_names() + ")");
  return {parse_export_format(spec.substr(0, colon)), spec.substr(colon + 1)};
}

void write_export(const AuTrack& track, ExportFormat format, const ExportContext& context, std::ostream& out) {
  switch (format) {
    case ExportFormat::rhubarb_tsv:
    case ExportFormat::rhubarb_json:
    case ExportFormat::rhubarb_xml: write_rhubarb(track, format, context, out); return;
    case ExportFormat::arkit_csv: write_arkit_csv(track, out); return;
    case ExportFormat::arkit_json: write_arkit_json(track, out); return;
    case ExportFormat::live2d_json: write_live2d(track, out); return;
  }
}

void write_export(const AuTrack& track, ExportFormat format, const ExportContext& context, const fs::path& path,
                  Overwrite overwrite) {
  write_file_atomically(path, overwrite, [&](std::ostream& out) { write_export(track, format, context, out); });
}

}  // namespace voiceface::exports
