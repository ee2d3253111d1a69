#include "render/compare_layout.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "render/face_renderer.h"
#include "render/text.h"

namespace voiceface::render {

namespace {

constexpr int kShift = 4;
constexpr double kFixed = 1 << kShift;

// Matplotlib's tab10, which stays distinct for the colour-blind and on a white chart;
// BGR order.
const cv::Scalar kTrackColours[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44},
                                    {40, 39, 214},  {189, 103, 148}, {75, 86, 140}};
const cv::Scalar kCanvas(244, 244, 244), kPanel(255, 255, 255), kPanelEdge(200, 200, 200), kGrid(232, 232, 232),
    kInk(60, 60, 60), kSubtleInk(120, 120, 120);

const char* au_title(const std::string& au) {
  if (au == "AU06") return "AU06 cheek raiser";
  if (au == "AU12") return "AU12 lip corner puller";
  if (au == "AU25") return "AU25 lips part";
  if (au == "AU26") return "AU26 jaw drop";
  return au.c_str();
}

cv::Point fixed(double x, double y) {
  return {static_cast<int>(std::lround(x * kFixed)), static_cast<int>(std::lround(y * kFixed))};
}

std::string seconds_label(double seconds) {
  char text[32];
  std::snprintf(text, sizeof text, std::abs(seconds - std::round(seconds)) < 1e-6 ? "%.0fs" : "%.1fs", seconds);
  return text;
}

}  // namespace

const std::vector<std::string>& CompareRenderer::charted_aus() {
  static const std::vector<std::string> aus = {"AU06", "AU12", "AU25", "AU26"};
  return aus;
}

CompareRenderer::CompareRenderer(cv::Size size, std::vector<LabelledTrack> tracks, FaceStyle style, RigGains gains,
                                 std::uint64_t blink_seed, const cv::Mat* background_image, double window_seconds)
    : size_(size), tracks_(std::move(tracks)), style_(std::move(style)), gains_(std::move(gains)), blinks_(blink_seed) {
  check_frame_size(size);
  if (size.width < 320 || size.height < 240) throw UsageError("the compare layout needs at least 320x240 pixels");
  if (tracks_.empty() || tracks_.size() > std::size(kTrackColours))
    throw UsageError("compare shows 1 to " + std::to_string(std::size(kTrackColours)) + " tracks, not " +
                     std::to_string(tracks_.size()));
  const AuTrack& first = tracks_.front().track;
  if (first.frames() < 1) throw UsageError("track '" + tracks_.front().label + "' has no frames");
  for (const auto& t : tracks_)
    if (t.track.rate() != first.rate() || t.track.frames() != first.frames())
      throw UsageError("track '" + t.label + "' has " + std::to_string(t.track.frames()) + " frames at " +
                       t.track.rate().to_string() + " fps but '" + tracks_.front().label + "' has " +
                       std::to_string(first.frames()) + " at " + first.rate().to_string() +
                       ": retime the tracks to one rate and length first");
  if (!(window_seconds >= 0) || !std::isfinite(window_seconds))
    throw UsageError("the chart window must be a positive number of seconds");
  const double duration = first.duration_seconds();
  if (window_seconds == 0) window_seconds = duration <= kWholeClipSeconds ? duration : kPageSeconds;
  window_ = std::min(window_seconds, duration);

  layout();
  if (background_image) {
    const cv::Rect2f inner = painters_.front().region();
    tile_background_ = cover(*background_image, {static_cast<int>(inner.width), static_cast<int>(inner.height)});
  }
  frame_.create(size_, CV_8UC3);
}

cv::Scalar CompareRenderer::track_colour(std::size_t track) const { return kTrackColours[track % std::size(kTrackColours)]; }

void CompareRenderer::layout() {
  const int w = size_.width, h = size_.height, n = static_cast<int>(tracks_.size());
  const int margin = std::max(4, static_cast<int>(std::lround(h * 0.014)));
  const int chart_height = static_cast<int>(std::lround(h * 0.36));
  const int label_height = std::clamp(static_cast<int>(std::lround(h * 0.055)), 16, 64);
  const int tile_width = (w - (n + 1) * margin) / n;
  const int top_bottom = h - chart_height - margin;  // the faces' area ends here
  const int face_side = std::max(16, std::min(tile_width, top_bottom - margin - label_height - margin / 2));
  const int border = std::max(2, face_side / 120);

  for (int i = 0; i < n; ++i) {
    const int x0 = margin + i * (tile_width + margin);
    label_boxes_.push_back({x0, margin, tile_width, label_height});
    face_boxes_.push_back({x0 + (tile_width - face_side) / 2, margin + label_height + margin / 2, face_side, face_side});
    const cv::Rect inner(face_boxes_.back().x + border, face_boxes_.back().y + border, face_side - 2 * border,
                         face_side - 2 * border);
    painters_.emplace_back(cv::Rect2f(inner), style_);
  }

  const cv::Rect chart(margin, h - chart_height, w - 2 * margin, chart_height - margin);
  const int panel_width = (chart.width - margin) / 2, panel_height = (chart.height - margin) / 2;
  const int title = std::max(12, static_cast<int>(std::lround(panel_height * 0.19)));
  const int ticks = std::max(10, static_cast<int>(std::lround(title * 0.8)));
  const int axis = std::max(12, static_cast<int>(std::lround(title * 1.1)));
  for (int k = 0; k < 4; ++k) {
    const cv::Rect panel(chart.x + (k % 2) * (panel_width + margin), chart.y + (k / 2) * (panel_height + margin),
                         panel_width, panel_height);
    panel_boxes_.push_back(panel);
    plot_boxes_.push_back({panel.x + axis, panel.y + title, panel.width - axis - axis / 2, panel.height - title - ticks});
  }
}

std::int64_t CompareRenderer::page_of(std::int64_t frame) const {
  if (window_ >= tracks_.front().track.duration_seconds()) return 0;
  return static_cast<std::int64_t>(std::floor(rate().time_of(frame) / window_ + 1e-9));
}

double CompareRenderer::x_at(std::size_t panel, double seconds, double start) const {
  const cv::Rect& plot = plot_boxes_[panel];
  return plot.x + (seconds - start) / window_ * (plot.width - 1);
}

double CompareRenderer::y_at(std::size_t panel, float intensity) const {
  const cv::Rect& plot = plot_boxes_[panel];
  const float v = std::clamp(std::isfinite(intensity) ? intensity : 0.0f, 0.0f, 5.0f);
  return plot.y + (plot.height - 1) * (1.0 - v / 5.0);
}

double CompareRenderer::playhead_x(std::int64_t frame, std::size_t panel) const {
  return x_at(panel, rate().time_of(frame), static_cast<double>(page_of(frame)) * window_);
}

void CompareRenderer::draw_panel(std::size_t k, double start) {
  cv::Mat& canvas = page_canvas_;
  const cv::Rect& panel = panel_boxes_[k];
  const cv::Rect& plot = plot_boxes_[k];
  cv::rectangle(canvas, panel, kPanel, cv::FILLED);
  cv::rectangle(canvas, panel, kPanelEdge, 1);
  const int title = plot.y - panel.y;
  draw_text(canvas, au_title(charted_aus()[k]), {plot.x, panel.y + title / 6, plot.width, title * 2 / 3}, kInk,
            Align::left, 2.0, 1);

  // Intensity grid 0..5 with the axis ends labelled.
  for (int v = 0; v <= 5; ++v) {
    const double y = y_at(k, static_cast<float>(v));
    cv::line(canvas, fixed(plot.x, y), fixed(plot.x + plot.width - 1, y), v == 0 ? kPanelEdge : kGrid, 1, cv::LINE_AA,
             kShift);
  }
  const int axis = plot.x - panel.x;
  for (const int v : {0, 5}) {
    const int y = static_cast<int>(std::lround(y_at(k, static_cast<float>(v))));
    draw_text(canvas, std::to_string(v), {panel.x + 2, y - title / 3, axis - 6, title * 2 / 3}, kSubtleInk, Align::right,
              2.0, 1);
  }
  // Time ticks: the smallest round step giving at most six.
  double step = 0.5;
  for (const double s : {0.5, 1.0, 2.0, 5.0, 10.0, 15.0, 30.0, 60.0, 120.0, 300.0, 600.0}) {
    step = s;
    if (window_ / s <= 6) break;
  }
  const int tick_area = panel.y + panel.height - (plot.y + plot.height);
  for (double t = std::ceil(start / step) * step; t <= start + window_ + 1e-9; t += step) {
    const double x = x_at(k, t, start);
    cv::line(canvas, fixed(x, plot.y), fixed(x, plot.y + plot.height - 1), kGrid, 1, cv::LINE_AA, kShift);
    const int label_width = std::max(20, tick_area * 3);
    const int left = std::clamp(static_cast<int>(std::lround(x)) - label_width / 2, panel.x, panel.x + panel.width - label_width);
    draw_text(canvas, seconds_label(t), {left, plot.y + plot.height + tick_area / 8, label_width, tick_area * 3 / 4},
              kSubtleInk, Align::centre, 2.0, 1);
  }

  // The curves: each track that has the AU, over the page (one frame either side so the
  // line runs to the edges of the page).
  const int thickness = std::max(1, static_cast<int>(std::lround(size_.height / 360.0)));
  const FrameRate r = rate();
  const std::int64_t first = std::max<std::int64_t>(0, r.frame_at(start) - 1);
  const std::int64_t last = std::min<std::int64_t>(frames() - 1, r.frame_at(start + window_) + 1);
  cv::Mat plot_area = canvas(plot);  // clip curves to the axes
  std::vector<cv::Point> points;
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const AuTrack& track = tracks_[i].track;
    const auto au = track.index_of(charted_aus()[k]);
    if (!au) continue;
    points.clear();
    for (std::int64_t f = first; f <= last; ++f)
      points.push_back(fixed(x_at(k, r.time_of(f), start) - plot.x, y_at(k, track.value(f, *au)) - plot.y));
    if (points.size() == 1) points.push_back(points.front());
    cv::polylines(plot_area, points, false, track_colour(i), thickness, cv::LINE_AA, kShift);
  }
}

void CompareRenderer::draw_page(std::int64_t page) {
  page_canvas_.create(size_, CV_8UC3);
  page_canvas_.setTo(kCanvas);
  for (std::size_t i = 0; i < tracks_.size(); ++i) {
    const cv::Rect& box = face_boxes_[i];
    const cv::Scalar colour = track_colour(i);
    // Label in the track's colour; bold where there is room for it.
    const cv::Rect& label = label_boxes_[i];
    draw_text(page_canvas_, tracks_[i].label, label, colour, Align::centre, label.height / 26.0,
              label.height >= 24 ? 2 : 1);
    // The face's frame in the track's colour, then its background and static layer.
    cv::rectangle(page_canvas_, box, colour, cv::FILLED);
    const cv::Rect2f inner = painters_[i].region();
    const cv::Rect inner_box(static_cast<int>(inner.x), static_cast<int>(inner.y), static_cast<int>(inner.width),
                             static_cast<int>(inner.height));
    cv::Mat tile = page_canvas_(inner_box);
    if (!tile_background_.empty())
      tile_background_.copyTo(tile);
    else
      tile.setTo(style_.background);
    painters_[i].paint_static(page_canvas_);
  }
  const double start = static_cast<double>(page) * window_;
  for (std::size_t k = 0; k < panel_boxes_.size(); ++k) draw_panel(k, start);
  page_ = page;
}

const cv::Mat& CompareRenderer::render(std::int64_t frame) {
  if (frame < 0 || frame >= frames())
    throw UsageError("frame " + std::to_string(frame) + " is outside the comparison's " + std::to_string(frames()) +
                     " frames");
  const std::int64_t page = page_of(frame);
  if (page != page_) draw_page(page);
  page_canvas_.copyTo(frame_);

  for (std::size_t i = 0; i < tracks_.size(); ++i)
    painters_[i].paint_dynamic(frame_, rig(tracks_[i].track, frame, gains_, blinks_));

  const int thickness = std::max(1, static_cast<int>(std::lround(size_.height / 480.0)));
  const double radius = std::max(2.5, size_.height / 200.0);
  for (std::size_t k = 0; k < plot_boxes_.size(); ++k) {
    const cv::Rect& plot = plot_boxes_[k];
    const double x = playhead_x(frame, k);
    cv::line(frame_, fixed(x, plot.y), fixed(x, plot.y + plot.height - 1), playhead_colour(), thickness, cv::LINE_AA,
             kShift);
    // Where each track is now, in its colour.
    for (std::size_t i = 0; i < tracks_.size(); ++i) {
      const auto au = tracks_[i].track.index_of(charted_aus()[k]);
      if (!au) continue;
      const cv::Point at = fixed(x, y_at(k, tracks_[i].track.value(frame, *au)));
      cv::circle(frame_, at, static_cast<int>(std::lround((radius + 1.5) * kFixed)), kPanel, cv::FILLED, cv::LINE_AA, kShift);
      cv::circle(frame_, at, static_cast<int>(std::lround(radius * kFixed)), track_colour(i), cv::FILLED, cv::LINE_AA, kShift);
    }
  }
  return frame_;
}

}  // namespace voiceface::render
