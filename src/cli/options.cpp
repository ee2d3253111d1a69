#include "cli/options.h"

#include <cstdio>

#include "common/error.h"
#include "pipeline/image_io.h"
#include "render/style_file.h"

namespace voiceface::cli {

cv::Size parse_size(const std::string& text) {
  int width = 0, height = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &width, &x, &height, &extra) != 3 || (x != 'x' && x != 'X'))
    throw UsageError("invalid size '" + text + "' (want WIDTHxHEIGHT, e.g. 512x512)");
  if (width < 64 || height < 64 || width > 7680 || height > 4320)
    throw UsageError("size " + text + " is out of range (64x64 to 7680x4320)");
  if (width % 2 || height % 2)
    throw UsageError("size " + text + " must have an even width and height (H.264 4:2:0)");
  return {width, height};
}

namespace {
bool looks_like_colour(const std::string& text) { return !text.empty() && text[0] == '#'; }
}  // namespace

FaceLook make_look(const LookArgs& args) {
  FaceLook look;
  const std::filesystem::path style_path(args.style);
  look.style = style_path.extension() == ".json" ? render::load_style_file(style_path)
                                                 : render::builtin_style(args.style);
  look.gains = render::parse_gains(args.gains);
  look.blink_seed = args.seed;
  if (looks_like_colour(args.background))
    look.style.background = render::parse_colour(args.background);
  else if (!args.background.empty())
    look.background = read_image_bgr(args.background);
  return look;
}

OutputOptions make_outputs(const OutputArgs& args, int threads) {
  OutputOptions out;
  if (!args.video.empty()) out.video = args.video;
  if (!args.png_dir.empty()) out.png_dir = args.png_dir;
  if (!args.contact_sheet.empty()) out.contact_sheet = args.contact_sheet;
  out.overwrite = args.overwrite ? Overwrite::allow : Overwrite::refuse;
  if (args.crf < 0 || args.crf > 51) throw UsageError("--crf must be 0-51");
  out.crf = args.crf;
  out.preset = args.preset;
  out.threads = threads;
  if (!out.has_any()) throw UsageError("nothing to write: give -o FILE.mp4, --png-dir DIR or --contact-sheet FILE.png");
  return out;
}

}  // namespace voiceface::cli
