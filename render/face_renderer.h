#pragma once
// One face filling a video frame: the rig and the drawing together, with every buffer
// and every static layer (background colour or image, shoulders, neck, hair at the back,
// ears) prepared once, so a frame costs one copy plus the moving parts.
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
};

// Checks a frame size (32..8192 each way); throws UsageError.
void check_frame_size(cv::Size size);
// `image` scaled to cover `size` (keeping its aspect ratio) and cropped centrally, as
// CV_8UC3. Throws InputError for an empty or non-8-bit image.
cv::Mat cover(const cv::Mat& image, cv::Size size);

}  // namespace voiceface::render
