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

Expression make_expression(const ExpressionSpec& spec, std::uint64_t seed) {
  Expression e;
  e.shaping.mouth_only = spec.mouth_only;
  e.shaping.smile_bias = spec.smile_bias;
  e.shaping.smoothing_ms = spec.smoothing_ms;
  e.shaping.eyes_open = spec.no_blinks;
  e.blink_rate = spec.blink_rate;
  e.seed = seed;
  e.check();
  return e;
}

FaceLook make_look(const LookSpec& spec) {
  FaceLook look;
  const std::filesystem::path style_path(spec.style);
  look.style = style_path.extension() == ".json" ? render::load_style_file(style_path)
                                                 : render::builtin_style(spec.style);
  look.gains = render::parse_gains(spec.gains);
  look.blink_seed = spec.seed;
  if (spec.background == "transparent")
    look.transparent = true;
  else if (looks_like_colour(spec.background))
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
  out.video_format = resolve_video_format(spec.format, spec.video);
  const int max_crf = out.video_format == VideoFormat::webm ? 63 : 51;
  if (spec.crf < 0 || spec.crf > max_crf)
    throw UsageError("--crf must be 0-" + std::to_string(max_crf) + " for " + to_string(out.video_format));
  out.crf = spec.crf;
  out.preset = spec.preset;
  out.threads = threads;
  if (!out.has_any()) throw UsageError("nothing to write: give -o FILE.mp4, --png-dir DIR or --contact-sheet FILE.png");
  return out;
}

void check_transparency(const FaceLook& look, const OutputOptions& outputs) {
  if (look.transparent && outputs.video && !supports_alpha(outputs.video_format))
    throw UsageError(file_message(outputs.video->string(), "an MP4 (H.264) cannot be transparent: with --background "
                                                           "transparent write --format mov (ProRes 4444) or webm (VP9), "
                                                           "or PNG frames (--png-dir)"));
}

std::vector<exports::ExportRequest> parse_exports(const std::vector<std::string>& specs) {
  std::vector<exports::ExportRequest> requests;
  for (const std::string& spec : specs) requests.push_back(exports::parse_export_request(spec));
  return requests;
}

void plan_exports(const std::vector<exports::ExportRequest>& requests, std::vector<PlannedOutput>& planned) {
  for (const exports::ExportRequest& r : requests) planned.push_back({r.file, false});
}

}  // namespace voiceface::jobs
