#pragma once
// Two faces side by side in one frame, for the dcr (reference | condition) and ab (left |
// right) designs: each face exactly as FaceRenderer draws it alone at the tile size, with
// the same style, gains and blink schedule on both sides, so the two differ only in
// their tracks. With a label (dcr's "reference"), a band above the faces carries it over
// the left face; the right one is never labelled.
#include <cstdint>
#include <optional>
#include <string>

#include <opencv2/core.hpp>

#include "pipeline/render_job.h"
#include "render/face_renderer.h"

namespace voiceface::review {

class PairRenderer {
public:
  PairRenderer(cv::Size tile, const FaceLook& look, const std::string& left_label);
  // The frame: 2 x tile wide, tile high plus the band when there is a label.
  cv::Size size() const { return frame_.size(); }
  static cv::Size frame_size(cv::Size tile, bool labelled);
  const cv::Mat& render(const AuTrack& left, const AuTrack& right, std::int64_t frame);

private:
  render::FaceRenderer left_, right_;
  cv::Mat frame_;
  int band_ = 0;
};

}  // namespace voiceface::review
