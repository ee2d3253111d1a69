#pragma once
// How a video looks and how it is encoded, as a user (or a batch manifest row) spells it,
// and the parsers that turn those words into the pipeline's types.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/expression.h"
#include "pipeline/render_job.h"

namespace voiceface::jobs {

// The expression knobs (docs/cli.md, "Expression"): what they do to the track.
struct ExpressionSpec {
  bool mouth_only = false;           // --mouth-only
  double smile_bias = 0.0;           // --smile-bias, -1..1
  double smoothing_ms = 0.0;         // --smoothing MS
  bool no_blinks = false;            // --no-blinks
  std::optional<double> blink_rate;  // --blink-rate PER_MIN
};

// The pipeline's Expression for these knobs and a blink seed; UsageError for values out
// of range or knobs that contradict each other.
Expression make_expression(const ExpressionSpec& spec, std::uint64_t seed);

struct LookSpec {
  std::string size = "512x512";
  std::string fps = "30";
  std::string style = "friendly";  // a built-in style name, or a .json style file
  std::vector<std::string> gains;  // "AU12=1.5"
  std::string background;          // "#rrggbb", an image file, or "transparent"
  std::uint64_t seed = 1;          // procedural blinks
  ExpressionSpec expression;
};

struct OutputSpec {
  std::filesystem::path video;  // MP4, MOV or WebM
  std::string format;           // "mp4", "mov", "webm"; empty: from the video's extension (else mp4)
  std::filesystem::path png_dir;
  std::filesystem::path contact_sheet;
  bool overwrite = false;
  int crf = 20;
  std::string preset = "veryfast";
};

// "512x512" -> Size; throws UsageError on anything else, odd sizes included (H.264 in
// yuv420p needs even dimensions).
cv::Size parse_size(const std::string& text);

// Reads style and background files: InputError naming the file when they are bad.
// "--background transparent" gives a transparent look.
FaceLook make_look(const LookSpec& spec);
// UsageError when nothing is to be written, the encoder settings are out of range, or
// --format contradicts the video's extension.
OutputOptions make_outputs(const OutputSpec& spec, int threads);
// UsageError when a transparent look would go into a video without alpha (MP4).
void check_transparency(const FaceLook& look, const OutputOptions& outputs);

// "FORMAT:FILE" export specs, parsed; UsageError for a bad one.
std::vector<exports::ExportRequest> parse_exports(const std::vector<std::string>& specs);
// Where the exports go, for check_outputs.
void plan_exports(const std::vector<exports::ExportRequest>& requests, std::vector<PlannedOutput>& planned);

}  // namespace voiceface::jobs
