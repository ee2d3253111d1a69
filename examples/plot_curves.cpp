// voiceface_plot: line plots of CSV columns to a PNG, with OpenCV only (no Python, no
// gnuplot), for examples/paper_experiment.sh's figures.
//
//   voiceface_plot -o fig.png --title "Validation motion term" --xlabel epoch --ylabel M
//     --series "CNN 520 ms=runs/cnn-520.csv:epoch:val_motion" --series "..." [--logy]
// (one command line)
//
// A series is LABEL=FILE:XCOLUMN:YCOLUMN. Files are CSV with a header line; fields may be
// padded with spaces (OpenFace writes ", "), so the training logs and the AU tracks
// (`voiceface predict`, OpenFace's own CSVs) plot directly. Rows whose x or y is not a
// finite number leave a gap in the line.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace {

struct Series {
  std::string label;
  std::vector<double> x, y;  // NaN y = gap
};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string f;
  while (std::getline(in, f, ',')) fields.push_back(trim(f));
  return fields;
}

double number(const std::string& text) {
  if (text.empty()) return std::numeric_limits<double>::quiet_NaN();
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  return (end && *end == '\0' && std::isfinite(v)) ? v : std::numeric_limits<double>::quiet_NaN();
}

// "LABEL=FILE:X:Y" -> the series read from FILE. Throws std::runtime_error on problems.
Series read_series(const std::string& spec) {
  const auto eq = spec.find('=');
  const auto colon_y = spec.rfind(':');
  const auto colon_x = colon_y == std::string::npos || colon_y == 0 ? std::string::npos : spec.rfind(':', colon_y - 1);
  if (eq == std::string::npos || colon_x == std::string::npos || colon_x < eq)
    throw std::runtime_error("series '" + spec + "' is not LABEL=FILE:XCOLUMN:YCOLUMN");
  Series series;
  series.label = spec.substr(0, eq);
  const std::string file = spec.substr(eq + 1, colon_x - eq - 1);
  const std::string x_name = spec.substr(colon_x + 1, colon_y - colon_x - 1);
  const std::string y_name = spec.substr(colon_y + 1);
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file + ": cannot read");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(file + ": empty");
  const std::vector<std::string> header = split(line);
  const auto column = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::runtime_error(file + ": no column '" + name + "'");
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t xc = column(x_name), yc = column(y_name);
  while (std::getline(in, line)) {
    const std::vector<std::string> fields = split(line);
    if (fields.size() <= std::max(xc, yc)) continue;
    const double x = number(fields[xc]);
    if (std::isnan(x)) continue;
    series.x.push_back(x);
    series.y.push_back(number(fields[yc]));
  }
  if (series.x.empty()) throw std::runtime_error(file + ": no rows to plot");
  return series;
}

// 1, 2, 5 x 10^k steps giving about `target` ticks over [lo, hi].
double tick_step(double lo, double hi, int target) {
  const double raw = (hi - lo) / std::max(1, target);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * magnitude >= raw) return m * magnitude;
  return 10 * magnitude;
}

std::string tick_label(double v, double step) {
  char buffer[32];
  const int decimals = step >= 1 ? 0 : static_cast<int>(std::ceil(-std::log10(step) - 1e-9));
  std::snprintf(buffer, sizeof buffer, "%.*f", std::min(decimals, 6), v);
  return buffer;
}

const cv::Scalar kPalette[] = {{180, 119, 31}, {14, 127, 255}, {44, 160, 44}, {40, 39, 214},
                               {189, 103, 148}, {75, 86, 140}, {194, 119, 227}, {127, 127, 127}};

void put_text(cv::Mat& image, const std::string& text, cv::Point at, double scale, int thickness = 1,
              cv::Scalar colour = {30, 30, 30}) {
  cv::putText(image, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, thickness, cv::LINE_AA);
}

int text_width(const std::string& text, double scale, int thickness = 1) {
  int baseline = 0;
  return cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, scale, thickness, &baseline).width;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Line plots of CSV columns to a PNG"};
  std::string output, title, xlabel, ylabel;
  std::vector<std::string> specs;
  bool logy = false;
  int width = 960, height = 600;
  double ymin = std::numeric_limits<double>::quiet_NaN(), ymax = std::numeric_limits<double>::quiet_NaN();
  app.add_option("-o,--output", output, "PNG to write")->required();
  app.add_option("--series", specs, "LABEL=FILE:XCOLUMN:YCOLUMN (repeat)")->required();
  app.add_option("--title", title, "title");
  app.add_option("--xlabel", xlabel, "x axis label");
  app.add_option("--ylabel", ylabel, "y axis label");
  app.add_flag("--logy", logy, "logarithmic y axis");
  app.add_option("--ymin", ymin, "lower end of the y axis");
  app.add_option("--ymax", ymax, "upper end of the y axis");
  app.add_option("--width", width, "image width")->check(CLI::Range(200, 4000));
  app.add_option("--height", height, "image height")->check(CLI::Range(150, 4000));
  CLI11_PARSE(app, argc, argv);

  try {
    std::vector<Series> all;
    for (const std::string& spec : specs) all.push_back(read_series(spec));

    // Data ranges.
    double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
    const auto transform = [&](double y) { return logy ? std::log10(y) : y; };
    for (const Series& s : all)
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        x0 = std::min(x0, s.x[i]);
        x1 = std::max(x1, s.x[i]);
        if (std::isnan(s.y[i]) || (logy && s.y[i] <= 0)) continue;
        y0 = std::min(y0, transform(s.y[i]));
        y1 = std::max(y1, transform(s.y[i]));
      }
    if (!std::isfinite(y0)) throw std::runtime_error("no finite y values to plot");
    if (!std::isnan(ymin)) y0 = transform(ymin);
    if (!std::isnan(ymax)) y1 = transform(ymax);
    if (x1 <= x0) x1 = x0 + 1;
    if (y1 <= y0) {
      y0 -= 0.5;
      y1 += 0.5;
    } else {
      const double pad = 0.05 * (y1 - y0);
      if (std::isnan(ymin)) y0 -= pad;
      if (std::isnan(ymax)) y1 += pad;
    }

    const int left = 90, right = 24, top = title.empty() ? 24 : 52, legend_row = 22;
    int legend_rows = 1;
    {
      int x = left;
      for (const Series& s : all) {
        const int entry = 42 + text_width(s.label, 0.5) + 24;
        if (x + entry > width - right && x > left) {
          x = left;
          ++legend_rows;
        }
        x += entry;
      }
    }
    const int bottom = 78 + (legend_rows - 1) * legend_row;
    cv::Mat image(height, width, CV_8UC3, cv::Scalar(255, 255, 255));
    const cv::Rect plot(left, top, width - left - right, height - top - bottom);
    const auto px = [&](double x) { return plot.x + (x - x0) / (x1 - x0) * plot.width; };
    const auto py = [&](double y) { return plot.y + plot.height - (y - y0) / (y1 - y0) * plot.height; };
    constexpr int kShift = 4;  // sub-pixel line positions
    const auto point = [&](double x, double y) {
      return cv::Point(static_cast<int>(std::lround(px(x) * (1 << kShift))),
                       static_cast<int>(std::lround(py(y) * (1 << kShift))));
    };

    // Grid and ticks.
    const double xs = tick_step(x0, x1, 8);
    for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-9 * xs; x += xs) {
      const int X = static_cast<int>(std::lround(px(x)));
      cv::line(image, {X, plot.y}, {X, plot.y + plot.height}, {232, 232, 232}, 1);
      const std::string label = tick_label(x, xs);
      put_text(image, label, {X - text_width(label, 0.45) / 2, plot.y + plot.height + 20}, 0.45);
    }
    if (logy) {
      for (double e = std::floor(y0); e <= y1; e += 1.0) {
        for (int m = 1; m < 10; ++m) {
          const double y = e + std::log10(m);
          if (y < y0 || y > y1) continue;
          const int Y = static_cast<int>(std::lround(py(y)));
          cv::line(image, {plot.x, Y}, {plot.x + plot.width, Y}, m == 1 ? cv::Scalar(215, 215, 215) : cv::Scalar(240, 240, 240), 1);
          if (m == 1) {
            char label[32];
            std::snprintf(label, sizeof label, "%g", std::pow(10.0, e));
            put_text(image, label, {plot.x - 8 - text_width(label, 0.45), Y + 5}, 0.45);
          }
        }
      }
    } else {
      const double ys = tick_step(y0, y1, 6);
      for (double y = std::ceil(y0 / ys) * ys; y <= y1 + 1e-9 * ys; y += ys) {
        const int Y = static_cast<int>(std::lround(py(y)));
        cv::line(image, {plot.x, Y}, {plot.x + plot.width, Y}, {232, 232, 232}, 1);
        const std::string label = tick_label(std::abs(y) < 1e-12 * ys ? 0.0 : y, ys);
        put_text(image, label, {plot.x - 8 - text_width(label, 0.45), Y + 5}, 0.45);
      }
    }
    cv::rectangle(image, plot, {90, 90, 90}, 1);

    // The series; values beyond a fixed axis end are drawn at the end.
    for (std::size_t s = 0; s < all.size(); ++s) {
      const cv::Scalar colour = kPalette[s % std::size(kPalette)];
      std::vector<cv::Point> run;
      const auto flush = [&] {
        if (run.size() == 1) cv::circle(image, run[0], 2 << kShift, colour, cv::FILLED, cv::LINE_AA, kShift);
        if (run.size() > 1) cv::polylines(image, run, false, colour, 2, cv::LINE_AA, kShift);
        run.clear();
      };
      for (std::size_t i = 0; i < all[s].x.size(); ++i) {
        const double y = all[s].y[i];
        if (std::isnan(y) || (logy && y <= 0)) {
          flush();
          continue;
        }
        run.push_back(point(all[s].x[i], std::clamp(transform(y), y0, y1)));
      }
      flush();
    }

    // Legend below the x axis label, never over the data: entries left to right, wrapping.
    {
      int x = plot.x, y = plot.y + plot.height + 68;
      for (std::size_t s = 0; s < all.size(); ++s) {
        const int entry = 42 + text_width(all[s].label, 0.5) + 24;
        if (x + entry > width - right && x > plot.x) {
          x = plot.x;
          y += legend_row;
        }
        cv::line(image, {x, y - 5}, {x + 34, y - 5}, kPalette[s % std::size(kPalette)], 2, cv::LINE_AA);
        put_text(image, all[s].label, {x + 42, y}, 0.5);
        x += entry;
      }
    }

    // Title and axis labels (the y label drawn sideways).
    if (!title.empty()) put_text(image, title, {(width - text_width(title, 0.7, 2)) / 2, 32}, 0.7, 2);
    if (!xlabel.empty())
      put_text(image, xlabel, {plot.x + (plot.width - text_width(xlabel, 0.55)) / 2, plot.y + plot.height + 40}, 0.55);
    if (!ylabel.empty()) {
      const int w = text_width(ylabel, 0.55) + 8;
      cv::Mat label(28, w, CV_8UC3, cv::Scalar(255, 255, 255));
      put_text(label, ylabel, {4, 20}, 0.55);
      cv::Mat rotated;
      cv::rotate(label, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
      const int ty = std::max(0, plot.y + (plot.height - rotated.rows) / 2);
      if (ty + rotated.rows <= height) rotated.copyTo(image(cv::Rect(6, ty, rotated.cols, rotated.rows)));
    }

    if (!cv::imwrite(output, image)) throw std::runtime_error(output + ": cannot write the PNG");
  } catch (const std::exception& e) {
    std::cerr << "voiceface_plot: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
