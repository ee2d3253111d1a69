#pragma once
// Drawing the cartoon face with OpenCV: 8-bit BGR, anti-aliased (cv::LINE_AA), every
// coordinate in sub-pixel fixed point (the drawing functions' `shift`), so a face driven
// by slowly changing intensities glides instead of stepping whole pixels.
#include <vector>

#include <opencv2/core.hpp>

#include "render/face_style.h"
#include "render/rig.h"

namespace voiceface::render {

// A face laid out in one region of a canvas. The static shapes are laid out once (in face
// units); paint_static() draws what never moves and lies behind the
// head (shoulders, neck, hair at the back, ears), so a renderer can draw it once into a
// background layer, and paint_dynamic() draws the head and everything the AUs move.
// Drawing never leaves the region. Both are const and keep no state between frames.
class FacePainter {
public:
  FacePainter(const cv::Rect2f& region, const FaceStyle& style);

  void paint_static(cv::Mat& canvas) const;
  // Returns a rectangle holding every pixel it may have changed (within the region), so
  // that a renderer can restore just that much of the static layer for the next frame.
  cv::Rect paint_dynamic(cv::Mat& canvas, const FaceParams& params) const;

  const cv::Rect2f& region() const { return region_; }
  const FaceStyle& style() const { return style_; }

  // Face units (fractions of the region's smaller side, from the head's centre line) ->
  // canvas pixels; pixel centres are at integer coordinates, as OpenCV draws them.
  cv::Point2f to_canvas(cv::Point2f face) const;

  using Shape = std::vector<cv::Point2f>;  // a polygon or polyline in face units

private:
  FaceStyle style_;
  cv::Rect2f region_;
  cv::Point2f origin_;  // the head's centre, in canvas pixels
  float unit_;          // pixels per face unit
  // Shapes that never move, laid out once.
  Shape shirt_, neck_, neck_sides_, back_hair_, back_hair_shadow_, hair_, hair_shine_;
  Shape ear_left_, ear_right_, inner_ear_left_, inner_ear_right_;
};

// One face, both layers, over whatever `canvas` (CV_8UC3) already holds.
void draw_face(cv::Mat& canvas, const cv::Rect2f& region, const FaceParams& params, const FaceStyle& style);

}  // namespace voiceface::render
