#include "review/pair_renderer.h"

#include <algorithm>

#include "render/text.h"

namespace voiceface::review {
namespace {

int band_height(cv::Size tile) { return std::max(24, tile.height / 8 / 2 * 2); }

const cv::Mat* background_of(const FaceLook& look) { return look.background ? &*look.background : nullptr; }

}  // namespace

cv::Size PairRenderer::frame_size(cv::Size tile, bool labelled) {
  return {tile.width * 2, tile.height + (labelled ? band_height(tile) : 0)};
}

PairRenderer::PairRenderer(cv::Size tile, const FaceLook& look, const std::string& left_label)
    : left_(tile, look.style, look.gains, look.blink_seed, background_of(look)),
      right_(tile, look.style, look.gains, look.blink_seed, background_of(look)),
      band_(left_label.empty() ? 0 : band_height(tile)) {
  const cv::Size size = frame_size(tile, !left_label.empty());
  frame_.create(size, CV_8UC3);
  const cv::Scalar background = look.style.background;
  frame_.setTo(background);
  if (!left_label.empty()) {
    // Dark text on a light background, light text on a dark one.
    const double luminance = 0.114 * background[0] + 0.587 * background[1] + 0.299 * background[2];
    const cv::Scalar ink = luminance > 128 ? cv::Scalar(30, 30, 30) : cv::Scalar(235, 235, 235);
    const int margin = std::max(2, band_ / 6);
    render::draw_text(frame_, left_label, cv::Rect(0, margin, tile.width, band_ - 2 * margin), ink, render::Align::centre,
                      8.0, std::max(1, band_ / 24));
  }
}

const cv::Mat& PairRenderer::render(const AuTrack& left, const AuTrack& right, std::int64_t frame) {
  const cv::Mat& a = left_.render(left, frame);
  a.copyTo(frame_(cv::Rect(0, band_, a.cols, a.rows)));
  const cv::Mat& b = right_.render(right, frame);
  b.copyTo(frame_(cv::Rect(a.cols, band_, b.cols, b.rows)));
  return frame_;
}

}  // namespace voiceface::review
