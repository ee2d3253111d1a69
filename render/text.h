#pragma once
// Captions and labels: OpenCV's Hershey fonts, anti-aliased, scaled to fit a box. The
// Hershey fonts draw ASCII only; other characters come out as '?'.
#include <string>

#include <opencv2/core.hpp>

namespace voiceface::render {

enum class Align { left, centre, right };

// Draws `text` vertically centred in `box`, as large as fits its height and width (never
// above `max_scale`), and returns the scale used (0 when nothing fits).
double draw_text(cv::Mat& image, const std::string& text, const cv::Rect& box, const cv::Scalar& colour,
                 Align align = Align::centre, double max_scale = 8.0, int thickness = 1);

// The scale at which `text` fits `box` (as draw_text would choose it).
double fitting_scale(const std::string& text, const cv::Size& box, double max_scale = 8.0, int thickness = 1);

}  // namespace voiceface::render
