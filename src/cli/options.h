#pragma once
// Option values shared by several commands, and their parsers. Each command's own
// options live beside its run function in commands.h.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "cli/progress_reporters.h"
#include "common/frame_rate.h"
#include "pipeline/render_job.h"

namespace voiceface::cli {

// Everything that says how the video looks and where it goes.
struct LookArgs {
  std::string size = "512x512";
  std::string fps = "30";
  std::string style = "friendly";  // a built-in style name, or a .json style file
  std::vector<std::string> gains;  // "AU12=1.5"
  std::string background;          // "#rrggbb" or an image file
  std::uint64_t seed = 1;          // procedural blinks
};

struct OutputArgs {
  std::string video;  // -o
  std::string png_dir;
  std::string contact_sheet;
  bool overwrite = false;
  int crf = 20;
  std::string preset = "veryfast";
};

struct GlobalArgs {
  std::string progress = "auto";  // auto | bar | json | none
  bool quiet = false;
  int threads = 0;  // 0 = all cores
};

// "512x512" -> Size; throws UsageError on anything else, odd sizes included (H.264 in
// yuv420p needs even dimensions).
cv::Size parse_size(const std::string& text);

// Turns parsed arguments into the pipeline's types (reads style and background files).
FaceLook make_look(const LookArgs& args);
OutputOptions make_outputs(const OutputArgs& args, int threads);

}  // namespace voiceface::cli
