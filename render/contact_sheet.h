#pragma once
// Contact sheets: images in a captioned grid. rig_sheet() is the face rig's reference
// card (docs/face-rig.md shows one per built-in style); the pipeline uses contact_sheet()
// for sampled frames of a video.
#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "render/face_style.h"

namespace voiceface::render {

// Tiles (CV_8UC3; CV_8UC1 and CV_8UC4 are converted) in `columns` columns, row by row,
// each in a cell the size of the largest tile, with its caption centred beneath it
// (`captions` is empty, or one per tile). Throws UsageError for no tiles, an empty or
// non-8-bit tile, a caption count that does not match, or columns < 1.
cv::Mat contact_sheet(const std::vector<cv::Mat>& tiles, const std::vector<std::string>& captions, int columns);

// One pose of the rig sheet: a caption and the AU intensities (0-5) that make it.
struct RigPose {
  std::string caption;
  std::map<std::string, float> intensities;
};
// neutral, AU06, AU12, AU25, AU26, AU06+AU12, AU25+AU26, all four, a blink (AU45), brows
// raised (AU01+AU02), brows lowered (AU04), and a mid-strength talking smile.
const std::vector<RigPose>& rig_sheet_poses();

// The poses above drawn through the rig in `style`, `tile_size` pixels square each, in
// four columns. Throws UsageError for a tile size outside 32-2048.
cv::Mat rig_sheet(const FaceStyle& style, int tile_size);

}  // namespace voiceface::render
