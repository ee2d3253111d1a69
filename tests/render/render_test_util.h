#pragma once
// Helpers for the renderer's tests: real RAVDESS tracks, tracks made to order, styles
// whose key colours are unique so that pixels can be attributed, and pixel counting.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "render/face_style.h"
#include "support/test_support.h"
#include "track/au_track.h"
#include "track/openface_csv.h"

namespace voiceface::testing {

// A track of `frames` frames at `rate` holding the given AUs at constant intensities.
inline AuTrack constant_track(const std::map<std::string, float>& intensities, std::int64_t frames = 1,
                              FrameRate rate = FrameRate{30, 1}) {
  std::vector<std::string> names;
  for (const auto& [au, value] : intensities) names.push_back(au);
  AuTrack track(rate, names, frames);
  for (std::int64_t f = 0; f < frames; ++f)
    for (const auto& [au, value] : intensities) track.set_value(f, *track.index_of(au), value);
  return track;
}

// The first `frames` frames of a track (the compare layout needs equal lengths).
inline AuTrack first_frames(const AuTrack& track, std::int64_t frames) {
  AuTrack out(track.rate(), track.au_names(), frames);
  for (std::int64_t f = 0; f < frames; ++f) {
    for (std::size_t a = 0; a < track.au_names().size(); ++a) out.set_value(f, a, track.value(f, a));
    out.set_valid(f, track.valid(f));
  }
  return out;
}

// A built-in style with the colours the tests count set to values nothing else uses.
inline render::FaceStyle marked(const std::string& name) {
  render::FaceStyle s = render::builtin_style(name);
  s.eye_white = {0, 255, 0};
  s.mouth_interior = {255, 0, 255};
  s.mouth_line = {0, 255, 255};
  s.teeth = {255, 255, 1};
  s.tongue = {1, 0, 255};
  return s;
}

// Pixels exactly `bgr` inside `roi` (the whole image when empty).
inline int count_colour(const cv::Mat& image, const cv::Scalar& bgr, cv::Rect roi = {}) {
  if (roi.area() == 0) roi = cv::Rect(0, 0, image.cols, image.rows);
  roi &= cv::Rect(0, 0, image.cols, image.rows);
  const cv::Vec3b want(static_cast<uchar>(bgr[0]), static_cast<uchar>(bgr[1]), static_cast<uchar>(bgr[2]));
  int count = 0;
  for (int y = roi.y; y < roi.y + roi.height; ++y)
    for (int x = roi.x; x < roi.x + roi.width; ++x) count += image.at<cv::Vec3b>(y, x) == want;
  return count;
}

inline std::vector<cv::Point> pixels_of(const cv::Mat& image, const cv::Scalar& bgr, cv::Rect roi) {
  roi &= cv::Rect(0, 0, image.cols, image.rows);
  const cv::Vec3b want(static_cast<uchar>(bgr[0]), static_cast<uchar>(bgr[1]), static_cast<uchar>(bgr[2]));
  std::vector<cv::Point> out;
  for (int y = roi.y; y < roi.y + roi.height; ++y)
    for (int x = roi.x; x < roi.x + roi.width; ++x)
      if (image.at<cv::Vec3b>(y, x) == want) out.emplace_back(x, y);
  return out;
}

// Real OpenFace tracks of the fixture's RAVDESS takes, every `step`-th take.
inline std::vector<AuTrack> ravdess_tracks(std::size_t step = 1) {
  std::vector<AuTrack> tracks;
  const auto takes = ravdess_takes();
  for (std::size_t i = 0; i < takes.size(); i += step) tracks.push_back(read_openface_csv(takes[i].labels));
  return tracks;
}

}  // namespace voiceface::testing
