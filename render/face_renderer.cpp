#include "render/face_renderer.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/imgproc.hpp>

#include "common/error.h"

namespace voiceface::render {

cv::Rect2f centred_square(cv::Size size) {
  const float side = static_cast<float>(std::min(size.width, size.height));
  return {(static_cast<float>(size.width) - side) / 2, (static_cast<float>(size.height) - side) / 2, side, side};
}

void check_frame_size(cv::Size size) {
  if (size.width < 32 || size.height < 32 || size.width > 8192 || size.height > 8192)
    throw UsageError("frame size " + std::to_string(size.width) + "x" + std::to_string(size.height) +
                     " is out of range (32x32 to 8192x8192)");
}

cv::Mat cover(const cv::Mat& image, cv::Size size) {
  if (image.empty()) throw InputError("background image is empty");
  if (image.depth() != CV_8U) throw InputError("background image must have 8 bits per channel");
  cv::Mat bgr;
  switch (image.channels()) {
    case 1: cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR); break;
    case 3: bgr = image; break;
    case 4: cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR); break;
    default: throw InputError("background image must have 1, 3 or 4 channels");
  }
  const double scale = std::max(static_cast<double>(size.width) / bgr.cols, static_cast<double>(size.height) / bgr.rows);
  const cv::Size scaled(std::max(size.width, static_cast<int>(std::ceil(bgr.cols * scale - 1e-9))),
                        std::max(size.height, static_cast<int>(std::ceil(bgr.rows * scale - 1e-9))));
  cv::Mat resized;
  // Area averaging when shrinking avoids aliasing; bilinear when enlarging.
  cv::resize(bgr, resized, scaled, 0, 0, scale < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  const cv::Rect crop((scaled.width - size.width) / 2, (scaled.height - size.height) / 2, size.width, size.height);
  return resized(crop).clone();
}

FaceRenderer::FaceRenderer(cv::Size size, FaceStyle style, RigGains gains, std::uint64_t blink_seed,
                           const cv::Mat* background_image)
    : gains_(std::move(gains)), blinks_(blink_seed), painter_((check_frame_size(size), centred_square(size)), style) {
  if (background_image)
    background_ = cover(*background_image, size);
  else
    background_ = cv::Mat(size, CV_8UC3, style.background);
  painter_.paint_static(background_);
  frame_.create(size, CV_8UC3);
}

const cv::Mat& FaceRenderer::render(const AuTrack& track, std::int64_t frame) { return render(params(track, frame)); }

const cv::Mat& FaceRenderer::render(const FaceParams& params) {
  background_.copyTo(frame_);
  painter_.paint_dynamic(frame_, params);
  return frame_;
}

}  // namespace voiceface::render
