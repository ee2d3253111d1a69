#pragma once
// One face filling a video frame: the rig and the drawing together, with every buffer
// and every static layer (background colour or image, shoulders, neck, hair at the back,
// ears) prepared once, so a frame costs the moving parts plus restoring the static layer
// where the previous frame's moving parts were (not a copy of the whole frame).
#include <cstdint>

#include <opencv2/core.hpp>

#include "render/draw_face.h"
#include "render/face_style.h"
#include "render/rig.h"
#include "track/au_track.h"

namespace voiceface::render {

// The largest square region centred in a frame: where FaceRenderer puts the face.
cv::Rect2f centred_square(cv::Size size);

// `background_image` (CV_8UC1/3/4, any size; may be null) is scaled to cover the frame and
// cropped centrally; without it the style's background colour fills the frame. Sizes
// from 32x32 to 8192x8192; throws UsageError otherwise, InputError for a background
// image that is empty or not 8-bit.
class FaceRenderer {
public:
  FaceRenderer(cv::Size size, FaceStyle style, RigGains gains = {}, std::uint64_t blink_seed = 1,
               const cv::Mat* background_image = nullptr);

  // The frame for `frame` of `track` (see rig() for frames past the end). The reference
  // stays valid, and is overwritten, until the next render call.
  const cv::Mat& render(const AuTrack& track, std::int64_t frame);
  // A frame for given face parameters, bypassing the rig.
  const cv::Mat& render(const FaceParams& params);

  FaceParams params(const AuTrack& track, std::int64_t frame) const { return rig(track, frame, gains_, blinks_); }
  cv::Size size() const { return background_.size(); }
  const FaceStyle& style() const { return painter_.style(); }
  const FacePainter& painter() const { return painter_; }

private:
  RigGains gains_;
  BlinkSchedule blinks_;
  FacePainter painter_;
  cv::Mat background_;  // background + static face layer
  cv::Mat frame_;
  cv::Rect moved_;      // where the last frame's moving parts were drawn into frame_
};

// The same face over nothing: frames are BGRA (CV_8UC4) with straight (unassociated)
// alpha, 255 where the face covers a pixel, 0 where nothing does, and in between along
// the anti-aliased edges, whose colour is the face's own (no dark fringe when composited).
//
// How: the face is drawn twice, over black and over white. Every drawing call blends
// linearly with what is under it (OpenCV's anti-aliasing: pixel' = colour x coverage +
// pixel x (1 - coverage)), so each pixel over a background B is F + (1 - a) x B for a
// premultiplied colour F and an alpha a that do not depend on B: over black it is F,
// over white F + (1 - a) x 255. That gives a exactly (to 8-bit rounding) and the straight
// colour F / a, with no change to the drawing code. Fully transparent pixels take the
// colour of the face nearest them (within kEdgePadding pixels; black beyond), so that
// 4:2:0 chroma and lossy codecs do not pull an edge towards black either.
class TransparentFaceRenderer {
public:
  TransparentFaceRenderer(cv::Size size, const FaceStyle& style, RigGains gains = {}, std::uint64_t blink_seed = 1);

  const cv::Mat& render(const AuTrack& track, std::int64_t frame);
  const cv::Mat& render(const FaceParams& params);
  cv::Size size() const { return on_black_.size(); }

  static constexpr int kEdgePadding = 4;

private:
  FaceRenderer on_black_, on_white_;
  cv::Mat frame_;
};

// Straight-alpha BGRA from one picture drawn over black and over white (CV_8UC3 each, the
// same size), as TransparentFaceRenderer does it, into `bgra` (CV_8UC4).
void unmatte(const cv::Mat& on_black, const cv::Mat& on_white, cv::Mat& bgra);
// `bgra` (straight alpha) over `background` (CV_8UC3, the same size), as CV_8UC3.
cv::Mat composite_over(const cv::Mat& bgra, const cv::Mat& background);
// A grey checkerboard (CV_8UC3) of `square`-pixel squares: what shows transparency in a
// contact sheet.
cv::Mat checkerboard(cv::Size size, int square = 16);

// Checks a frame size (32..8192 each way); throws UsageError.
void check_frame_size(cv::Size size);
// `image` scaled to cover `size` (keeping its aspect ratio) and cropped centrally, as
// CV_8UC3. Throws InputError for an empty or non-8-bit image.
cv::Mat cover(const cv::Mat& image, cv::Size size);

}  // namespace voiceface::render
