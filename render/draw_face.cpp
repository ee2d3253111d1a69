#include "render/draw_face.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <functional>

#include <opencv2/imgproc.hpp>

namespace voiceface::render {

namespace {

using Shape = FacePainter::Shape;
using Curve = std::function<float(float)>;  // y as a function of x, face units

constexpr int kShift = 6;  // 1/64 pixel: motion far below a pixel still shows
constexpr float kFixed = 1 << kShift;
constexpr float kPi = 3.14159265358979f;

// Where the head's centre line sits relative to the region's centre, and the height of
// the region in face units, so shapes can run to the region's bottom edge.
constexpr float kHeadCentreOffset = -0.045f;

cv::Scalar mix(const cv::Scalar& a, const cv::Scalar& b, double t) { return a * (1 - t) + b * t; }
float lerp(float a, float b, float t) { return a + (b - a) * t; }
float clamp01(float v) { return std::clamp(v, 0.0f, 1.0f); }
// (1 - u^2)^power for |u| <= 1, else 0: the family of lid, lip and jaw curves.
float bump(float u, float power) {
  const float base = 1 - u * u;
  return base <= 0 ? 0 : std::pow(base, power);
}

// Rasterises face-unit shapes into one canvas region, clipped to it, in fixed point.
class Pen {
public:
  Pen(cv::Mat& canvas, const cv::Rect2f& region, cv::Point2f origin, float unit) : unit_(unit) {
    const cv::Rect bounds(cv::Point(static_cast<int>(std::floor(region.x)), static_cast<int>(std::floor(region.y))),
                          cv::Point(static_cast<int>(std::ceil(region.x + region.width)),
                                    static_cast<int>(std::ceil(region.y + region.height))));
    const cv::Rect clipped = bounds & cv::Rect(0, 0, canvas.cols, canvas.rows);
    image_ = canvas(clipped);
    offset_ = clipped.tl();
    origin_ = origin - cv::Point2f(static_cast<float>(clipped.x), static_cast<float>(clipped.y));
  }
  bool empty() const { return image_.empty(); }
  // Every canvas pixel drawing through this pen may have changed so far (conservative).
  cv::Rect touched() const { return (touched_ & cv::Rect(0, 0, image_.cols, image_.rows)) + offset_; }
  float pixels(float face_units) const { return face_units * unit_; }

  cv::Point fixed(cv::Point2f p) const {
    return {static_cast<int>(std::lround((origin_.x + p.x * unit_) * kFixed)),
            static_cast<int>(std::lround((origin_.y + p.y * unit_) * kFixed))};
  }
  const std::vector<cv::Point>& fixed(const Shape& shape) const {
    points_.resize(shape.size());
    std::transform(shape.begin(), shape.end(), points_.begin(), [this](cv::Point2f p) { return fixed(p); });
    return points_;
  }

  void fill(const Shape& shape, const cv::Scalar& colour) const {
    if (shape.size() < 3) return;
    const auto& pts = fixed(shape);
    const cv::Point* data = pts.data();
    const int count = static_cast<int>(pts.size());
    touch(pts, 0);
    cv::fillPoly(image_, &data, &count, 1, colour, cv::LINE_AA, kShift);
  }
  // A line of constant width; OpenCV's thickness is whole pixels, which is fine for
  // widths that never animate (positions still move in sub-pixel steps).
  void line(const Shape& shape, bool closed, float width, const cv::Scalar& colour) const {
    if (shape.size() < 2) return;
    const int thickness = std::max(1, static_cast<int>(std::lround(pixels(width))));
    const auto& pts = fixed(shape);
    const cv::Point* data = pts.data();
    const int count = static_cast<int>(pts.size());
    touch(pts, thickness * static_cast<int>(kFixed) / 2);
    cv::polylines(image_, &data, &count, 1, closed, colour, thickness, cv::LINE_AA, kShift);
  }
  // A filled outline: the shape in `fill`, then its edge in `edge`.
  void outlined(const Shape& shape, const cv::Scalar& fill_colour, const cv::Scalar& edge, float width) const {
    fill(shape, fill_colour);
    if (width > 0) line(shape, true, width, edge);
  }
  // A stroke whose width varies along it (brows, lids), drawn as a polygon so that its
  // width is sub-pixel too, with round ends.
  void stroke(const Shape& path, const std::vector<float>& widths, const cv::Scalar& colour) const {
    const std::size_t n = path.size();
    if (n < 2) return;
    Shape outline(2 * n);
    for (std::size_t i = 0; i < n; ++i) {
      const cv::Point2f tangent = path[std::min(i + 1, n - 1)] - path[i == 0 ? 0 : i - 1];
      const float length = std::max(1e-6f, std::hypot(tangent.x, tangent.y));
      const cv::Point2f normal(-tangent.y / length, tangent.x / length);
      outline[i] = path[i] + normal * (widths[i] / 2);
      outline[2 * n - 1 - i] = path[i] - normal * (widths[i] / 2);
    }
    fill(outline, colour);
    disc(path.front(), widths.front() / 2, colour);
    disc(path.back(), widths.back() / 2, colour);
  }
  void disc(cv::Point2f centre, float radius, const cv::Scalar& colour) const {
    const int r = static_cast<int>(std::lround(pixels(radius) * kFixed));
    if (r <= 0) return;
    touch({fixed(centre)}, r);
    cv::circle(image_, fixed(centre), r, colour, cv::FILLED, cv::LINE_AA, kShift);
  }
  void ellipse(cv::Point2f centre, cv::Size2f axes, const cv::Scalar& colour) const {
    const cv::Size a(static_cast<int>(std::lround(pixels(axes.width) * kFixed)),
                     static_cast<int>(std::lround(pixels(axes.height) * kFixed)));
    if (a.width <= 0 || a.height <= 0) return;
    touch({fixed(centre)}, std::max(a.width, a.height));
    cv::ellipse(image_, fixed(centre), a, 0, 0, 360, colour, cv::FILLED, cv::LINE_AA, kShift);
  }

private:
  // Adds the pixels within `reach` (fixed point) of `pts` to touched_, with room for the
  // anti-aliased fringe, which reaches about a pixel past the exact edge.
  void touch(const std::vector<cv::Point>& pts, int reach) const {
    constexpr int kFringe = 2;
    int left = INT_MAX, top = INT_MAX, right = INT_MIN, bottom = INT_MIN;
    for (const cv::Point& p : pts) {
      left = std::min(left, p.x), right = std::max(right, p.x);
      top = std::min(top, p.y), bottom = std::max(bottom, p.y);
    }
    const auto pixel_floor = [](int v) { return v >> kShift; };  // arithmetic shift: floor for negatives too
    const cv::Rect area(cv::Point(pixel_floor(left - reach) - kFringe, pixel_floor(top - reach) - kFringe),
                        cv::Point(pixel_floor(right + reach) + kFringe + 1, pixel_floor(bottom + reach) + kFringe + 1));
    touched_ = touched_.empty() ? area : (touched_ | area);
  }

  mutable cv::Mat image_;
  cv::Point offset_;  // image_'s top left corner in the canvas
  cv::Point2f origin_;
  float unit_;
  mutable std::vector<cv::Point> points_;  // conversion buffer, reused
  mutable cv::Rect touched_;               // in image_ coordinates
};

Shape ellipse_arc(cv::Point2f centre, float rx, float ry, float from, float to, int n) {
  Shape out(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const float a = from + (to - from) * static_cast<float>(i) / static_cast<float>(n - 1);
    out[static_cast<std::size_t>(i)] = {centre.x + rx * std::cos(a), centre.y + ry * std::sin(a)};
  }
  return out;
}

Shape bezier(cv::Point2f a, cv::Point2f control, cv::Point2f b, int n) {
  Shape out(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const float t = static_cast<float>(i) / static_cast<float>(n - 1);
    out[static_cast<std::size_t>(i)] = a * ((1 - t) * (1 - t)) + control * (2 * (1 - t) * t) + b * (t * t);
  }
  return out;
}

Shape mirrored(const Shape& shape) {
  Shape out(shape.rbegin(), shape.rend());
  for (auto& p : out) p.x = -p.x;
  return out;
}

void append(Shape& to, const Shape& from) { to.insert(to.end(), from.begin(), from.end()); }

// Sample positions across [-1, 1], denser at the ends where lid and lip curves turn.
// Built once for every count (a function-local static is initialised thread-safely).
const std::vector<float>& spread(int n) {
  static const std::vector<std::vector<float>> table = [] {
    std::vector<std::vector<float>> t(64);
    for (int count = 2; count < 64; ++count)
      for (int i = 0; i < count; ++i)
        t[static_cast<std::size_t>(count)].push_back(-std::cos(kPi * static_cast<float>(i) / static_cast<float>(count - 1)));
    return t;
  }();
  return table.at(static_cast<std::size_t>(n));
}

// The part of an ellipse between two curves (above `bottom`, below `top`): how irises,
// highlights, teeth and tongue stay inside an eye or a mouth without masks. Each column of
// the ellipse is clamped to the band; columns where nothing is left are trimmed, and an
// empty shape comes back when less than `min_height` remains anywhere.
Shape clip_ellipse(cv::Point2f centre, float rx, float ry, const Curve& top, const Curve& bottom, float min_height,
                   int n = 21) {
  const auto& u = spread(n);
  std::vector<float> xs(u.size()), ts(u.size()), bs(u.size());
  float tallest = 0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    const float x = centre.x + rx * u[i];
    const float half = ry * std::sqrt(std::max(0.0f, 1 - u[i] * u[i]));
    float t = std::max(centre.y - half, top(x));
    float b = std::min(centre.y + half, bottom(x));
    if (t > b) t = b = std::clamp(centre.y, b, t);
    xs[i] = x, ts[i] = t, bs[i] = b;
    tallest = std::max(tallest, b - t);
  }
  if (tallest < min_height) return {};
  std::size_t first = 0, last = u.size() - 1;
  while (first + 1 < last && bs[first + 1] - ts[first + 1] <= 0) ++first;
  while (last > first + 1 && bs[last - 1] - ts[last - 1] <= 0) --last;
  Shape out;
  for (std::size_t i = first; i <= last; ++i) out.push_back({xs[i], ts[i]});
  for (std::size_t i = last + 1; i-- > first;) out.push_back({xs[i], bs[i]});
  return out;
}

// ---------------------------------------------------------------- the head

float head_top(const FaceStyle& s) { return -0.55f * s.head_height; }
float chin_rest(const FaceStyle& s) { return 0.45f * s.head_height; }

// The head outline, clockwise from the left ear line: a half ellipse over the crown and a
// jaw curve whose depth (the chin) follows the jaw.
Shape head_outline(const FaceStyle& s, float chin) {
  const float rx = s.head_width / 2, top = -head_top(s);
  Shape out = ellipse_arc({0, 0}, rx, top, kPi, 2 * kPi, 33);
  out.pop_back();
  // Jaw: y = chin * (1 - |u|^p)^q; p -> 1 makes the chin pointed, 2 round.
  const float p = 2.0f - 0.8f * s.jaw_taper, q = 0.5f + 0.2f * s.jaw_taper;
  const auto& u = spread(33);
  for (std::size_t i = u.size(); i-- > 0;) {
    const float a = std::abs(u[i]);
    out.push_back({rx * u[i], chin * std::pow(std::max(0.0f, 1 - std::pow(a, p)), q)});
  }
  out.pop_back();
  return out;
}

// ---------------------------------------------------------------- hair

Shape hair_shape(const FaceStyle& s) {
  if (s.hair_style == Hair::none) return {};
  const float rx = s.head_width / 2, top = -head_top(s);
  const float hx = rx + 0.028f, hy = top + 0.04f, cy = -0.02f;  // the hair's outer ellipse
  // Outer edge, left temple over the crown to the right temple.
  Shape out = ellipse_arc({0, cy}, hx, hy, kPi - 0.12f, 2 * kPi + 0.12f, 41);
  // Inner edge (the hairline or fringe), right to left; built for the right half and
  // mirrored so the hair is symmetric.
  Shape right;
  switch (s.fringe) {
    case Fringe::none:
      right = ellipse_arc({0, cy}, rx * 0.93f, top * 0.68f, 0.12f, -kPi / 2, 16);
      right.front() = {rx * 0.97f, 0.02f};
      break;
    case Fringe::curtain: {
      right.push_back({rx * 0.97f, 0.03f});
      right.push_back({rx * 0.93f, -0.04f});
      append(right, bezier({rx * 0.88f, -0.10f}, {rx * 0.45f, -0.125f}, {rx * 0.04f, -0.25f}, 14));
      right.push_back({0.0f, -0.23f});
      break;
    }
    case Fringe::blunt: {
      right.push_back({rx * 0.96f, 0.06f});
      right.push_back({rx * 0.86f, 0.05f});
      append(right, bezier({rx * 0.84f, -0.02f}, {rx * 0.84f, -0.125f}, {rx * 0.62f, -0.125f}, 8));
      right.push_back({0.0f, -0.125f});
      break;
    }
    case Fringe::spiky: {
      // Side lock in front of the ear down to the cheek, then tapering spikes whose tips
      // stop above the brows; a centre spike keeps the fringe symmetric.
      right.push_back({rx * 1.02f, 0.06f});
      append(right, bezier({rx * 1.01f, 0.10f}, {rx * 1.0f, 0.20f}, {rx * 0.93f, 0.25f}, 6));
      append(right, bezier({rx * 0.91f, 0.19f}, {rx * 0.87f, 0.05f}, {rx * 0.86f, -0.06f}, 6));
      const float tips[] = {0.62f, 0.31f};
      const float valleys[] = {0.84f, 0.46f, 0.15f};
      const float tip_y = -0.13f, valley_y = -0.225f;
      for (int k = 0; k < 2; ++k) {
        append(right, bezier({rx * valleys[k], valley_y + 0.03f * (k == 0)}, {rx * (valleys[k] - 0.02f), tip_y + 0.04f},
                             {rx * tips[k], tip_y - 0.005f * k}, 5));
        append(right, bezier({rx * tips[k], tip_y - 0.005f * k}, {rx * (tips[k] - 0.05f), tip_y - 0.03f},
                             {rx * valleys[k + 1], valley_y}, 5));
      }
      append(right, bezier({rx * 0.15f, valley_y}, {rx * 0.06f, tip_y - 0.04f}, {0.0f, tip_y + 0.012f}, 5));
      break;
    }
  }
  Shape left = mirrored(right);
  // right runs outside-in; the polygon walks the inner edge right to left, so right
  // first, then the mirrored left half (which runs centre-out), skipping the shared centre.
  append(out, right);
  if (!left.empty() && std::abs(left.front().x) < 1e-6f) left.erase(left.begin());
  append(out, left);
  return out;
}

// Hair behind the head, falling to the shoulders.
Shape back_hair_shape(const FaceStyle& s) {
  if (s.hair_style != Hair::long_hair) return {};
  const float rx = s.head_width / 2, top = -head_top(s);
  const float hx = rx + 0.03f, hy = top + 0.04f, cy = -0.02f;
  Shape out = ellipse_arc({0, cy}, hx, hy, kPi, 2 * kPi, 31);
  // Down the right side, flaring a little, a rounded bottom edge, up the left side.
  append(out, bezier({hx, cy + 0.02f}, {hx + 0.035f, 0.20f}, {hx + 0.045f, 0.40f}, 8));
  append(out, bezier({hx + 0.03f, 0.45f}, {0.0f, 0.49f}, {-hx - 0.03f, 0.45f}, 9));
  append(out, bezier({-hx - 0.045f, 0.40f}, {-hx - 0.035f, 0.20f}, {-hx, cy + 0.02f}, 8));
  return out;
}

}  // namespace

// ---------------------------------------------------------------- layout

FacePainter::FacePainter(const cv::Rect2f& region, const FaceStyle& style) : style_(style), region_(region) {
  unit_ = std::min(region.width, region.height);
  // Pixel centres sit at integer coordinates, so the visual centre of a w-pixel span
  // starting at x is x + w/2 - 0.5: the mirror axis that makes a symmetric face
  // symmetric pixel for pixel.
  origin_ = {region.x + region.width / 2 - 0.5f, region.y + region.height / 2 - 0.5f + kHeadCentreOffset * unit_};

  const FaceStyle& s = style_;
  const float rx = s.head_width / 2;
  const float bottom = (region.height / unit_) / 2 - kHeadCentreOffset + 0.02f;  // past the region's edge

  // Shirt: shoulders sloping away from a round collar, to the region's bottom edge.
  const float nx = 0.13f * s.head_width;
  {
    const float sx = std::min(0.50f, rx * 1.65f);
    Shape right = bezier({0.0f, 0.385f}, {nx + 0.06f, 0.385f}, {sx * 0.62f, 0.425f}, 8);
    append(right, bezier({sx * 0.66f, 0.43f}, {sx * 0.93f, 0.46f}, {sx, 0.56f}, 8));
    right.push_back({sx, bottom});
    shirt_ = mirrored(right);
    append(shirt_, right);
  }
  // Neck: into the collar.
  {
    neck_ = {{-nx, 0.0f}, {nx, 0.0f}};
    neck_sides_ = bezier({nx, 0.345f}, {nx * 0.9f, 0.41f}, {0.0f, 0.415f}, 7);
    append(neck_sides_, bezier({0.0f, 0.415f}, {-nx * 0.9f, 0.41f}, {-nx, 0.345f}, 7));
    append(neck_, neck_sides_);
  }
  back_hair_ = back_hair_shape(s);
  if (!back_hair_.empty()) {
    // The shadowed inside of the hair, seen between the jaw and the shoulders.
    back_hair_shadow_ = ellipse_arc({0, 0.05f}, rx * 1.02f, 0.34f, 0, kPi, 21);
    back_hair_shadow_.push_back({-rx * 1.02f, -0.02f});
    back_hair_shadow_.push_back({rx * 1.02f, -0.02f});
  }
  hair_ = hair_shape(s);
  if (!hair_.empty()) {
    const float top = -head_top(s);
    hair_shine_ = ellipse_arc({0, -0.02f}, (rx + 0.028f) * 0.70f, (top + 0.04f) * 0.80f, kPi * 1.27f, kPi * 1.73f, 19);
  }
  if (s.ears) {
    const cv::Point2f centre(rx - 0.008f, 0.035f);
    ear_right_ = ellipse_arc(centre, 0.048f, 0.072f, 0, 2 * kPi, 25);
    ear_right_.pop_back();
    inner_ear_right_ = ellipse_arc(centre + cv::Point2f(0.006f, 0.0f), 0.022f, 0.042f, -kPi * 0.45f, kPi * 0.45f, 9);
    ear_left_ = mirrored(ear_right_);
    inner_ear_left_ = mirrored(inner_ear_right_);
  }
}

cv::Point2f FacePainter::to_canvas(cv::Point2f face) const { return origin_ + face * unit_; }

void FacePainter::paint_static(cv::Mat& canvas) const {
  CV_Assert(canvas.type() == CV_8UC3);
  const Pen pen(canvas, region_, origin_, unit_);
  if (pen.empty()) return;
  const FaceStyle& s = style_;
  const float ow = s.outline_width;
  if (!back_hair_.empty()) {
    pen.outlined(back_hair_, s.hair, s.outline, ow);
    pen.fill(back_hair_shadow_, mix(s.hair, cv::Scalar(0, 0, 0), 0.28));
  }
  pen.outlined(shirt_, s.shirt, s.outline, ow);
  pen.fill(neck_, s.skin_shade);
  pen.line(neck_sides_, false, ow, s.outline);
  pen.line({neck_.front(), neck_.front() + cv::Point2f(0, 0.345f)}, false, ow, s.outline);
  pen.line({neck_[1], neck_[1] + cv::Point2f(0, 0.345f)}, false, ow, s.outline);
  if (s.ears) {
    pen.outlined(ear_left_, s.skin, s.outline, ow);
    pen.outlined(ear_right_, s.skin, s.outline, ow);
    const std::vector<float> widths(inner_ear_left_.size(), ow * 1.2f);
    pen.stroke(inner_ear_left_, widths, s.skin_shade);
    pen.stroke(inner_ear_right_, widths, s.skin_shade);
  }
}

namespace {

// ---------------------------------------------------------------- eyes

struct Eye {
  float cx, cy, half_width;
  float up, down;           // rest opening above and below the centre
  float roundness;          // upper lid exponent
  float cheek, closure;

  float top_open(float u) const { return cy - up * bump(u, roundness); }
  float bottom_raised(float u) const {
    // AU06 pushes the lower lid up, most in the middle: at full strength it arcs upwards,
    // the crescent of a smiling eye.
    return cy + down * bump(u, 0.6f) - cheek * 1.15f * down * bump(u, 1.0f);
  }
  float closed(float u) const { return cy + down * (0.30f - 0.75f * cheek) * bump(u, 1.0f); }
  float u_of(float x) const { return (x - cx) / half_width; }
  float top(float x) const {
    const float u = u_of(x);
    return lerp(top_open(u), closed(u), closure);
  }
  float bottom(float x) const {
    const float u = u_of(x);
    return std::max(top(x), lerp(bottom_raised(u), closed(u), closure));
  }
};

void paint_eye(const Pen& pen, const FaceStyle& s, const FaceParams& p, float side) {
  Eye eye{side * s.eye_spacing / 2, s.eye_y, s.eye_width / 2, s.eye_height * 0.55f, s.eye_height * 0.45f,
          s.eye_roundness, clamp01(p.cheek_raise), clamp01(p.eye_closure)};
  const Curve top = [&](float x) { return eye.top(x); };
  const Curve bottom = [&](float x) { return eye.bottom(x); };
  const float half_pixel = 0.5f / pen.pixels(1.0f);
  const auto& u = spread(25);

  Shape opening;
  float widest = 0;
  for (float ui : u) opening.push_back({eye.cx + ui * eye.half_width, eye.top(eye.cx + ui * eye.half_width)});
  for (std::size_t i = u.size(); i-- > 0;) {
    const float x = eye.cx + u[i] * eye.half_width;
    opening.push_back({x, eye.bottom(x)});
    widest = std::max(widest, eye.bottom(x) - eye.top(x));
  }
  // A shut eye draws no white at all (not even anti-aliased slivers).
  if (widest > half_pixel) {
    pen.fill(opening, s.eye_white);
    const cv::Point2f iris(eye.cx, eye.cy + 0.04f * s.eye_height);
    const float irx = s.iris_width * eye.half_width, iry = s.iris_height * s.eye_height / 2;
    pen.fill(clip_ellipse(iris, irx, iry, top, bottom, half_pixel), s.iris_ring);
    pen.fill(clip_ellipse(iris, irx * 0.84f, iry * 0.87f, top, bottom, half_pixel), s.iris);
    // A lighter lower half gives the iris depth.
    pen.fill(clip_ellipse(iris + cv::Point2f(0, iry * 0.35f), irx * 0.62f, iry * 0.42f, top, bottom, half_pixel),
             mix(s.iris, cv::Scalar(255, 255, 255), 0.22));
    pen.fill(clip_ellipse(iris, irx * 0.42f, iry * 0.45f, top, bottom, half_pixel), s.pupil);
    // Catch lights, mirrored between the eyes (towards the outer corner, up) so that a
    // symmetric expression draws a symmetric face.
    pen.fill(clip_ellipse(iris + cv::Point2f(side * irx * 0.36f, -iry * 0.40f), irx * 0.30f, irx * 0.30f, top, bottom,
                          half_pixel),
             s.highlight);
    pen.fill(clip_ellipse(iris + cv::Point2f(-side * irx * 0.38f, iry * 0.42f), irx * 0.13f, irx * 0.13f, top, bottom,
                          half_pixel),
             s.highlight);
    // A soft lower lid line across the middle of the eye.
    Shape lower;
    std::vector<float> lower_widths;
    for (float ui : u) {
      if (std::abs(ui) > 0.62f) continue;
      const float x = eye.cx + ui * eye.half_width;
      lower.push_back({x, eye.bottom(x)});
      lower_widths.push_back(s.outline_width * (0.55f + 0.45f * eye.cheek) * (1 - std::abs(ui) * 0.9f) *
                             std::min(1.0f, (widest / half_pixel) / 6));
    }
    pen.stroke(lower, lower_widths, mix(s.skin, s.outline, 0.55));
  }

  // The upper lid (lash line), thicker towards the outer corner; it is the whole eye when
  // shut.
  Shape lid;
  std::vector<float> widths;
  for (float ui : u) {
    const float x = eye.cx + ui * eye.half_width * 1.04f;
    lid.push_back({x, eye.top(x) - 0.0015f});
    const float outer = (side * ui + 1) / 2;
    widths.push_back(std::max(s.outline_width, s.lash_thickness) * (0.45f + 0.55f * outer) * bump(ui * 0.93f, 0.15f));
  }
  pen.stroke(lid, widths, s.outline);
  if (s.lash_thickness > s.outline_width * 1.5f) {
    // A flick of lashes at the outer corner.
    const cv::Point2f corner = lid.back().x * side > lid.front().x * side ? lid.back() : lid.front();
    const cv::Point2f tip = corner + cv::Point2f(side * s.eye_width * 0.16f, -s.eye_height * (0.14f + 0.1f * eye.closure));
    pen.stroke(bezier(corner - cv::Point2f(side * s.eye_width * 0.08f, 0.0f), corner, tip, 6),
               {s.lash_thickness * 0.9f, s.lash_thickness * 0.8f, s.lash_thickness * 0.65f, s.lash_thickness * 0.5f,
                s.lash_thickness * 0.35f, s.lash_thickness * 0.2f},
               s.outline);
  }
}

void paint_brow(const Pen& pen, const FaceStyle& s, const FaceParams& p, float side) {
  if (s.brow_length <= 0 || s.brow_thickness <= 0) return;
  const float inner_raise = clamp01(p.brow_inner_raise), outer_raise = clamp01(p.brow_outer_raise);
  const float lower = clamp01(p.brow_lower);
  const float base = s.eye_y - s.eye_height * 0.55f - s.brow_gap;
  const float centre_x = s.eye_spacing / 2 + s.brow_length * 0.05f;
  // AU01 lifts the inner ends (worry), AU02 the outer ends (surprise together with AU01),
  // AU04 pulls the inner ends down and together (a frown).
  const cv::Point2f inner(side * (centre_x - s.brow_length * 0.5f + lower * 0.015f),
                          base - inner_raise * 0.042f - outer_raise * 0.01f + lower * 0.045f);
  const cv::Point2f outer(side * (centre_x + s.brow_length * 0.5f),
                          base + 0.006f - outer_raise * 0.042f - inner_raise * 0.01f + lower * 0.012f);
  const cv::Point2f arch = (inner + outer) * 0.5f +
                           cv::Point2f(0, -0.026f - 0.008f * (inner_raise + outer_raise) + 0.018f * lower);
  const Shape path = bezier(inner, arch, outer, 13);
  std::vector<float> widths;
  for (std::size_t i = 0; i < path.size(); ++i)
    widths.push_back(s.brow_thickness * (1.0f - 0.55f * static_cast<float>(i) / static_cast<float>(path.size() - 1)));
  pen.stroke(path, widths, s.brows);
}

// ---------------------------------------------------------------- mouth

struct Mouth {
  float half_width, corner_y, depth, up, down;
  // The centre line: the lips' meeting line, curved up at the corners by a smile.
  float mid(float u) const { return corner_y + depth * bump(u, 1.0f); }
  float top(float u) const { return mid(u) - up * bump(u, 0.5f); }
  float bottom(float u) const { return mid(u) + down * bump(u, 0.65f); }
};

Mouth mouth_of(const FaceStyle& s, const FaceParams& p) {
  const float smile = clamp01(p.smile), lips = clamp01(p.lips_part), jaw = clamp01(p.jaw_drop);
  Mouth m{};
  // AU12 pulls the corners out and up; a dropped jaw without a smile narrows the mouth
  // towards an "o".
  m.half_width = s.mouth_width / 2 * (1 + 0.28f * smile - 0.12f * jaw * (1 - smile));
  m.corner_y = s.mouth_y - 0.045f * smile + 0.012f * jaw;
  m.depth = (0.004f + 0.012f * smile) + 0.045f * smile - 0.012f * jaw;
  const float open = 0.028f * lips + s.jaw_travel * jaw;
  // Most of the opening is the jaw carrying the lower lip down; a smile lifts the upper
  // lip too, flattening its edge across the teeth (the open-smile "D").
  m.up = open * 0.2f + smile * std::min(open * 0.6f, std::max(0.0f, m.depth) * 0.9f);
  m.down = open - m.up + 0.3f * smile * std::min(open, 0.04f);
  return m;
}

void paint_mouth(const Pen& pen, const FaceStyle& s, const FaceParams& p) {
  const Mouth m = mouth_of(s, p);
  const float w = m.half_width;
  const auto& u = spread(27);
  const float half_pixel = 0.5f / pen.pixels(1.0f);

  auto at = [&](float x) { return x / w; };
  const Curve top = [&](float x) { return m.top(at(x)); };
  const Curve bottom = [&](float x) { return m.bottom(at(x)); };

  if (s.lip_thickness > 0) {
    Shape lips;
    for (float ui : u) lips.push_back({ui * w, m.top(ui) - s.lip_thickness * 0.8f * bump(ui, 0.5f)});
    for (std::size_t i = u.size(); i-- > 0;) lips.push_back({u[i] * w, m.bottom(u[i]) + s.lip_thickness * 1.25f * bump(u[i], 0.5f)});
    pen.fill(lips, s.lips);
  }

  Shape opening;
  float widest = 0;
  for (float ui : u) opening.push_back({ui * w, m.top(ui)});
  for (std::size_t i = u.size(); i-- > 0;) {
    opening.push_back({u[i] * w, m.bottom(u[i])});
    widest = std::max(widest, m.bottom(u[i]) - m.top(u[i]));
  }
  // The lip line first: around an open mouth the interior then covers its inner half, so
  // the line frames the opening instead of eating a narrow one.
  pen.line(opening, true, s.outline_width * 0.8f, s.mouth_line);
  if (widest > half_pixel) {
    pen.fill(opening, s.mouth_interior);
    // Tongue resting on the floor of the mouth; upper teeth hanging from the upper lip.
    // Both scale with the opening, and fade in as it grows, so that a slightly open
    // mouth reads as a dark gap and the dark interior always shows.
    const float gap = m.bottom(0) - m.top(0);
    const float grown = std::sqrt(std::min(1.0f, gap / 0.03f));
    const float tongue_height = 0.28f * gap * grown;
    if (tongue_height > half_pixel)
      pen.fill(clip_ellipse({0, m.bottom(0) + tongue_height * 0.55f}, w * 0.62f, tongue_height * 1.55f, top, bottom,
                            half_pixel),
               s.tongue);
    const float teeth = std::min(0.017f + 0.006f * clamp01(p.smile), 0.36f * gap * grown);
    if (teeth > half_pixel) {
      Shape band;
      const float reach = 0.80f;
      for (float ui : u) band.push_back({ui * w * reach, m.top(ui * reach) - half_pixel});
      for (std::size_t i = u.size(); i-- > 0;) {
        const float ui = u[i] * reach;
        band.push_back({ui * w, std::min(m.top(ui) + teeth * bump(u[i], 0.25f), m.bottom(ui))});
      }
      pen.fill(band, s.teeth);
    }
  }

  // Smile creases at the corners fade in with AU12.
  const float crease = clamp01((clamp01(p.smile) - 0.3f) * 2.5f);
  if (crease > 0) {
    for (const float side : {-1.0f, 1.0f}) {
      const cv::Point2f corner(side * w, m.corner_y);
      const Shape arc = bezier(corner + cv::Point2f(side * 0.006f, -0.016f), corner + cv::Point2f(side * 0.022f, 0.0f),
                               corner + cv::Point2f(side * 0.008f, 0.016f), 7);
      pen.stroke(arc, std::vector<float>(arc.size(), s.outline_width * 0.7f), mix(s.skin, s.mouth_line, crease * 0.8));
    }
  }
}

}  // namespace

cv::Rect FacePainter::paint_dynamic(cv::Mat& canvas, const FaceParams& p) const {
  CV_Assert(canvas.type() == CV_8UC3);
  const Pen pen(canvas, region_, origin_, unit_);
  if (pen.empty()) return {};
  const FaceStyle& s = style_;
  const float ow = s.outline_width;
  const float jaw = clamp01(p.jaw_drop), lips = clamp01(p.lips_part);

  // Head; the chin follows the jaw (a little less than the lower lip does).
  pen.outlined(head_outline(s, chin_rest(s) + s.jaw_travel * 0.8f * jaw + 0.01f * lips), s.skin, s.outline, ow);

  // Blush on the cheeks: AU06 lifts it and warms it. Soft edges from concentric rings of
  // skin mixed with the blush colour (the blush only ever lies on skin).
  const float cheek = clamp01(p.cheek_raise);
  if (s.blush_size > 0 && s.blush_strength > 0) {
    const float strength = s.blush_strength * (0.55f + 0.45f * cheek);
    for (const float side : {-1.0f, 1.0f}) {
      const cv::Point2f centre(side * (s.eye_spacing / 2 + 0.025f), s.eye_y + s.eye_height * 0.5f + 0.045f - 0.03f * cheek);
      const float rx = s.blush_size * (1 + 0.15f * cheek), ry = rx * 0.55f;
      for (int ring = 0; ring < 4; ++ring) {
        const float scale = 1.0f - 0.16f * static_cast<float>(ring);
        pen.ellipse(centre, {rx * scale, ry * scale}, mix(s.skin, s.blush, strength * (0.35f + 0.22f * static_cast<float>(ring))));
      }
    }
  }

  if (!hair_.empty()) {
    pen.outlined(hair_, s.hair, s.outline, ow);
    if (!hair_shine_.empty()) {
      std::vector<float> widths;
      for (std::size_t i = 0; i < hair_shine_.size(); ++i) {
        const float t = static_cast<float>(i) / static_cast<float>(hair_shine_.size() - 1);
        widths.push_back(0.016f * bump(2 * t - 1, 0.8f) + 0.001f);
      }
      pen.stroke(hair_shine_, widths, s.hair_shine);
    }
  }

  paint_eye(pen, s, p, -1);
  paint_eye(pen, s, p, 1);
  paint_brow(pen, s, p, -1);
  paint_brow(pen, s, p, 1);

  if (s.nose_size > 0) {
    const float n = s.nose_size;
    const Shape nose = bezier({-n * 0.45f, s.nose_y - n * 0.1f}, {0.0f, s.nose_y + n * 0.55f}, {n * 0.45f, s.nose_y - n * 0.1f}, 9);
    pen.stroke(nose, std::vector<float>(nose.size(), ow * 0.9f), mix(s.skin_shade, s.outline, 0.45));
  }
  paint_mouth(pen, s, p);
  return pen.touched();
}

void draw_face(cv::Mat& canvas, const cv::Rect2f& region, const FaceParams& params, const FaceStyle& style) {
  const FacePainter painter(region, style);
  painter.paint_static(canvas);
  painter.paint_dynamic(canvas, params);
}

}  // namespace voiceface::render
