#pragma once
// Exports of an AU track for the tools a talking face goes on to: Rhubarb Lip Sync's
// mouth cues (TSV, JSON, XML) for 2D animation tools, ARKit's 52 blendshapes (CSV, JSON)
// for engines, Live2D parameters (a motion3.json curve file). A library below the jobs
// that depends on the track alone; every file is written through AtomicOutput.
// docs/track-format.md shows each format with an example.
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "common/atomic_output.h"
#include "track/au_track.h"

namespace voiceface::exports {

enum class ExportFormat { rhubarb_tsv, rhubarb_json, rhubarb_xml, arkit_csv, arkit_json, live2d_json };

// "rhubarb-tsv", ... in the order above.
const std::vector<ExportFormat>& export_formats();
std::string to_string(ExportFormat format);
// UsageError naming the formats for an unknown name.
ExportFormat parse_export_format(const std::string& name);
// What a batch names an input's export beside its video: NAME + this.
// ".rhubarb.tsv", ".rhubarb.json", ".rhubarb.xml", ".arkit.csv", ".arkit.json", ".motion3.json"
std::string export_suffix(ExportFormat format);

struct ExportRequest {
  ExportFormat format;
  std::filesystem::path file;
};
// "FORMAT:FILE" (e.g. "arkit-json:face.json"); UsageError otherwise.
ExportRequest parse_export_request(const std::string& spec);

// What the files say about where the track came from.
struct ExportContext {
  std::string sound_file;                  // Rhubarb's metadata.soundFile (made absolute)
  std::optional<double> duration_seconds;  // the audio's; the track's when absent
};

// Writes the export to `out`, or to `path` through AtomicOutput (OutputError when it
// cannot; `overwrite` as for every output).
void write_export(const AuTrack& track, ExportFormat format, const ExportContext& context, std::ostream& out);
void write_export(const AuTrack& track, ExportFormat format, const ExportContext& context,
                  const std::filesystem::path& path, Overwrite overwrite);

}  // namespace voiceface::exports
