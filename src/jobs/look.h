#pragma once
// How a video looks and how it is encoded, as a user (or a batch manifest row) spells it,
// and the parsers that turn those words into the pipeline's types.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "pipeline/render_job.h"

namespace voiceface::jobs {

struct LookSpec {
  std::string size = "512x512";
  std::string fps = "30";
  std::string style = "friendly";  // a built-in style name, or a .json style file
  std::vector<std::string> gains;  // "AU12=1.5"
  std::string background;          // "#rrggbb" or an image file
  std::uint64_t seed = 1;          // procedural blinks
};

struct OutputSpec {
  std::filesystem::path video;  // MP4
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
FaceLook make_look(const LookSpec& spec);
// UsageError when nothing is to be written or the encoder settings are out of range.
OutputOptions make_outputs(const OutputSpec& spec, int threads);

}  // namespace voiceface::jobs
