#include "jobs/look.h"

#include <cstdio>

#include "common/error.h"
#include "pipeline/image_io.h"
#include "render/style_file.h"

namespace voiceface::jobs {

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

FaceLook make_look(const LookSpec& spec) {
  FaceLook look;
  const std::filesystem::path style_path(spec.style);
  look.style = style_path.extension() == ".json" ? render::load_style_file(style_path)
                                                 : render::builtin_style(spec.style);
  look.gains = render::parse_gains(spec.gains);
  look.blink_seed = spec.seed;
  if (looks_like_colour(spec.background))
    look.style.background = render::parse_colour(spec.background);
  else if (!spec.background.empty())
    look.background = read_image_bgr(spec.background);
  return look;
}

OutputOptions make_outputs(const OutputSpec& spec, int threads) {
  OutputOptions out;
  if (!spec.video.empty()) out.video = spec.video;
  if (!spec.png_dir.empty()) out.png_dir = spec.png_dir;
  if (!spec.contact_sheet.empty()) out.contact_sheet = spec.contact_sheet;
  out.overwrite = spec.overwrite ? Overwrite::allow : Overwrite::refuse;
  if (spec.crf < 0 || spec.crf > 51) throw UsageError("--crf must be 0-51");
  out.crf = spec.crf;
  out.preset = spec.preset;
  out.threads = threads;
  if (!out.has_any()) throw UsageError("nothing to write: give -o FILE.mp4, --png-dir DIR or --contact-sheet FILE.png");
  return out;
}

}  // namespace voiceface::jobs
