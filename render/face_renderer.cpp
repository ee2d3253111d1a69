#include "render/face_renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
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
  frame_ = background_.clone();
}

const cv::Mat& FaceRenderer::render(const AuTrack& track, std::int64_t frame) { return render(params(track, frame)); }

const cv::Mat& FaceRenderer::render(const FaceParams& params) {
  // Only what the last frame drew over needs the static layer back: the rest of the
  // frame still is that layer (the whole frame is a copy of it once, at construction).
  if (!moved_.empty()) background_(moved_).copyTo(frame_(moved_));
  moved_ = painter_.paint_dynamic(frame_, params);
  return frame_;
}

// ---------------------------------------------------------------- transparent frames

namespace {
FaceStyle with_background(FaceStyle style, const cv::Scalar& colour) {
  style.background = colour;
  return style;
}
}  // namespace

TransparentFaceRenderer::TransparentFaceRenderer(cv::Size size, const FaceStyle& style, RigGains gains,
                                                 std::uint64_t blink_seed)
    : on_black_(size, with_background(style, cv::Scalar(0, 0, 0)), gains, blink_seed),
      on_white_(size, with_background(style, cv::Scalar(255, 255, 255)), std::move(gains), blink_seed) {
  frame_.create(size, CV_8UC4);
}

const cv::Mat& TransparentFaceRenderer::render(const AuTrack& track, std::int64_t frame) {
  return render(on_black_.params(track, frame));
}

const cv::Mat& TransparentFaceRenderer::render(const FaceParams& params) {
  const cv::Mat& black = on_black_.render(params);
  const cv::Mat& white = on_white_.render(params);
  unmatte(black, white, frame_);
  return frame_;
}

void unmatte(const cv::Mat& on_black, const cv::Mat& on_white, cv::Mat& bgra) {
  CV_Assert(on_black.type() == CV_8UC3 && on_white.type() == CV_8UC3 && on_black.size() == on_white.size());
  bgra.create(on_black.size(), CV_8UC4);
  bool any_clear = false;
  for (int y = 0; y < on_black.rows; ++y) {
    const std::uint8_t* b = on_black.ptr<std::uint8_t>(y);
    const std::uint8_t* w = on_white.ptr<std::uint8_t>(y);
    std::uint8_t* out = bgra.ptr<std::uint8_t>(y);
    for (int x = 0; x < on_black.cols; ++x, b += 3, w += 3, out += 4) {
      // 1 - a = (white - black) / 255, averaged over the channels against rounding.
      const int gap = std::clamp(int(w[0]) - b[0], 0, 255) + std::clamp(int(w[1]) - b[1], 0, 255) +
                      std::clamp(int(w[2]) - b[2], 0, 255);
      const int alpha = 255 - (gap + 1) / 3;
      out[3] = static_cast<std::uint8_t>(alpha);
      if (alpha == 0) {
        any_clear = true;
        out[0] = out[1] = out[2] = 0;
        continue;
      }
      for (int c = 0; c < 3; ++c)  // the straight colour: premultiplied (over black) / a
        out[c] = static_cast<std::uint8_t>(std::min(255, (b[c] * 255 + alpha / 2) / alpha));
    }
  }
  if (!any_clear) return;
  // Fully transparent pixels near the face take its colour there: the premultiplied
  // colour and the alpha, each averaged over a (2 x kEdgePadding + 1)^2 box, divided.
  cv::Mat premultiplied(bgra.size(), CV_32FC4);
  for (int y = 0; y < bgra.rows; ++y) {
    const std::uint8_t* p = bgra.ptr<std::uint8_t>(y);
    float* q = premultiplied.ptr<float>(y);
    for (int x = 0; x < bgra.cols; ++x, p += 4, q += 4) {
      const float a = p[3] / 255.0f;
      q[0] = p[0] * a, q[1] = p[1] * a, q[2] = p[2] * a, q[3] = a;
    }
  }
  const int side = 2 * TransparentFaceRenderer::kEdgePadding + 1;
  cv::boxFilter(premultiplied, premultiplied, -1, cv::Size(side, side), cv::Point(-1, -1), true, cv::BORDER_REPLICATE);
  for (int y = 0; y < bgra.rows; ++y) {
    std::uint8_t* p = bgra.ptr<std::uint8_t>(y);
    const float* q = premultiplied.ptr<float>(y);
    for (int x = 0; x < bgra.cols; ++x, p += 4, q += 4) {
      if (p[3] != 0 || q[3] <= 1e-6f) continue;
      for (int c = 0; c < 3; ++c) p[c] = static_cast<std::uint8_t>(std::clamp(std::lround(q[c] / q[3]), 0L, 255L));
    }
  }
}

cv::Mat composite_over(const cv::Mat& bgra, const cv::Mat& background) {
  CV_Assert(bgra.type() == CV_8UC4 && background.type() == CV_8UC3 && bgra.size() == background.size());
  cv::Mat out(bgra.size(), CV_8UC3);
  for (int y = 0; y < bgra.rows; ++y) {
    const std::uint8_t* f = bgra.ptr<std::uint8_t>(y);
    const std::uint8_t* b = background.ptr<std::uint8_t>(y);
    std::uint8_t* o = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < bgra.cols; ++x, f += 4, b += 3, o += 3)
      for (int c = 0; c < 3; ++c) o[c] = static_cast<std::uint8_t>((f[c] * f[3] + b[c] * (255 - f[3]) + 127) / 255);
  }
  return out;
}

cv::Mat checkerboard(cv::Size size, int square) {
  cv::Mat out(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x)
      out.at<cv::Vec3b>(y, x) = ((x / square + y / square) % 2) ? cv::Vec3b(204, 204, 204) : cv::Vec3b(153, 153, 153);
  return out;
}

}  // namespace voiceface::render
