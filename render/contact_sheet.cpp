#include "render/contact_sheet.h"

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "render/face_renderer.h"
#include "render/rig.h"
#include "render/text.h"

namespace voiceface::render {

namespace {

cv::Mat as_bgr(const cv::Mat& tile, std::size_t index) {
  if (tile.empty() || tile.depth() != CV_8U)
    throw UsageError("contact sheet tile " + std::to_string(index + 1) + " is empty or not 8-bit");
  cv::Mat bgr;
  switch (tile.channels()) {
    case 1: cv::cvtColor(tile, bgr, cv::COLOR_GRAY2BGR); return bgr;
    case 3: return tile;
    case 4: cv::cvtColor(tile, bgr, cv::COLOR_BGRA2BGR); return bgr;
    default: throw UsageError("contact sheet tile " + std::to_string(index + 1) + " has an unsupported channel count");
  }
}

}  // namespace

cv::Mat contact_sheet(const std::vector<cv::Mat>& tiles, const std::vector<std::string>& captions, int columns) {
  if (tiles.empty()) throw UsageError("a contact sheet needs at least one tile");
  if (!captions.empty() && captions.size() != tiles.size())
    throw UsageError("contact sheet: " + std::to_string(captions.size()) + " captions for " +
                     std::to_string(tiles.size()) + " tiles");
  if (columns < 1) throw UsageError("contact sheet: columns must be at least 1");

  cv::Size cell(0, 0);
  for (const auto& t : tiles) cell = {std::max(cell.width, t.cols), std::max(cell.height, t.rows)};
  const int count = static_cast<int>(tiles.size());
  columns = std::min(columns, count);
  const int rows = (count + columns - 1) / columns;
  const int pad = std::max(4, cell.width / 32);
  const int caption = captions.empty() ? 0 : std::clamp(cell.width / 11, 14, 48);

  const cv::Scalar paper(250, 250, 250), frame(200, 200, 200), ink(50, 50, 50);
  cv::Mat sheet(pad + rows * (cell.height + caption + pad), pad + columns * (cell.width + pad), CV_8UC3, paper);
  for (int i = 0; i < count; ++i) {
    const cv::Mat bgr = as_bgr(tiles[static_cast<std::size_t>(i)], static_cast<std::size_t>(i));
    const int cx = pad + (i % columns) * (cell.width + pad), cy = pad + (i / columns) * (cell.height + caption + pad);
    const cv::Rect at(cx + (cell.width - bgr.cols) / 2, cy + (cell.height - bgr.rows) / 2, bgr.cols, bgr.rows);
    bgr.copyTo(sheet(at));
    cv::rectangle(sheet, cv::Rect(at.x - 1, at.y - 1, at.width + 2, at.height + 2), frame, 1, cv::LINE_8);
    if (caption > 0) {
      const cv::Rect box(cx, cy + cell.height + caption / 8, cell.width, caption - caption / 4);
      draw_text(sheet, captions[static_cast<std::size_t>(i)], box, ink, Align::centre, 0.9 * caption / 22.0, 1);
    }
  }
  return sheet;
}

const std::vector<RigPose>& rig_sheet_poses() {
  static const std::vector<RigPose> poses = {
      {"neutral", {}},
      {"AU06 cheek raiser", {{"AU06", 5}}},
      {"AU12 lip corner puller", {{"AU12", 5}}},
      {"AU25 lips part", {{"AU25", 5}}},
      {"AU26 jaw drop", {{"AU26", 5}}},
      {"AU06+AU12 smile", {{"AU06", 5}, {"AU12", 5}}},
      {"AU25+AU26 mouth open", {{"AU25", 5}, {"AU26", 5}}},
      {"AU06+AU12+AU25+AU26", {{"AU06", 5}, {"AU12", 5}, {"AU25", 5}, {"AU26", 5}}},
      {"AU45 blink", {{"AU45", 5}}},
      {"AU01+AU02 brows raised", {{"AU01", 5}, {"AU02", 5}}},
      {"AU04 brows lowered", {{"AU04", 5}}},
      {"talking smile (2-2.5)", {{"AU06", 2}, {"AU12", 2.5f}, {"AU25", 2.5f}, {"AU26", 2}}},
  };
  return poses;
}

cv::Mat rig_sheet(const FaceStyle& style, int tile_size) {
  if (tile_size < 32 || tile_size > 2048) throw UsageError("rig sheet tile size must be 32-2048 pixels");
  FaceRenderer renderer({tile_size, tile_size}, style);
  std::vector<cv::Mat> tiles;
  std::vector<std::string> captions;
  for (const RigPose& pose : rig_sheet_poses()) {
    // A one-frame track with every rig AU (AU45 included, so no procedural blink
    // interferes) at 0 except the pose's.
    AuTrack track(FrameRate{}, rig_aus(), 1);
    for (const auto& [au, value] : pose.intensities) track.set_value(0, *track.index_of(au), value);
    tiles.push_back(renderer.render(track, 0).clone());
    captions.push_back(pose.caption);
  }
  return contact_sheet(tiles, captions, 4);
}

}  // namespace voiceface::render
