#include "render/text.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace voiceface::render {

namespace {
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
}

double fitting_scale(const std::string& text, const cv::Size& box, double max_scale, int thickness) {
  if (text.empty() || box.width <= 0 || box.height <= 0) return 0;
  int baseline = 0;
  const cv::Size unit = cv::getTextSize(text, kFont, 1.0, thickness, &baseline);
  // Letters with descenders need the baseline's room below the text height.
  const double by_height = box.height / static_cast<double>(unit.height + baseline);
  const double by_width = box.width / static_cast<double>(std::max(1, unit.width));
  return std::max(0.0, std::min({max_scale, by_height, by_width}));
}

double draw_text(cv::Mat& image, const std::string& text, const cv::Rect& box, const cv::Scalar& colour, Align align,
                 double max_scale, int thickness) {
  const double scale = fitting_scale(text, box.size(), max_scale, thickness);
  if (scale < 0.2) return 0;  // illegible: draw nothing rather than a smudge
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, kFont, scale, thickness, &baseline);
  int x = box.x;
  if (align == Align::centre) x = box.x + (box.width - size.width) / 2;
  if (align == Align::right) x = box.x + box.width - size.width;
  const int y = box.y + (box.height + size.height - baseline) / 2;
  cv::putText(image, text, {x, y}, kFont, scale, colour, thickness, cv::LINE_AA);
  return scale;
}

}  // namespace voiceface::render
