#pragma once
// The compare layout: several tracks' faces side by side, each labelled, over a strip
// chart of the tracks' AU06/AU12/AU25/AU26 curves with a moving playhead (the paper's
// figures 5-6, animated). One colour per track throughout: its label, the frame around
// its face, its curves and its playhead marker.
//
// The chart (and every face's static layer) is drawn once per chart page; a frame costs
// one copy, the faces' moving parts and the playhead.
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "render/draw_face.h"
#include "render/face_style.h"
#include "render/rig.h"
#include "track/au_track.h"

namespace voiceface::render {

struct LabelledTrack {
  std::string label;  // ASCII (Hershey fonts)
  AuTrack track;
};

class CompareRenderer {
public:
  // 1 to 6 tracks, all at the same rate with the same number of frames (at least one):
  // the caller retimes them. `window_seconds` is the chart's time span: 0 shows the whole
  // clip when it is at most kWholeClipSeconds long and pages of kPageSeconds otherwise;
  // a positive value pages at that span (the whole clip when it is shorter). Throws
  // UsageError for a bad track set, size (see check_frame_size(); at least 320x240
  // here) or window; InputError for an unusable background image (see cover()).
  CompareRenderer(cv::Size size, std::vector<LabelledTrack> tracks, FaceStyle style, RigGains gains = {},
                  std::uint64_t blink_seed = 1, const cv::Mat* background_image = nullptr,
                  double window_seconds = 0);

  // Frame n (0 <= n < frames(), else UsageError). The reference stays valid, and is
  // overwritten, until the next call.
  const cv::Mat& render(std::int64_t frame);

  std::int64_t frames() const { return tracks_.front().track.frames(); }
  FrameRate rate() const { return tracks_.front().track.rate(); }
  cv::Size size() const { return size_; }

  // The layout, for tests and for callers that add overlays.
  static const std::vector<std::string>& charted_aus();  // AU06, AU12, AU25, AU26
  const std::vector<cv::Rect>& face_boxes() const { return face_boxes_; }    // per track, frame included
  const std::vector<cv::Rect>& label_boxes() const { return label_boxes_; }  // per track
  const std::vector<cv::Rect>& plot_boxes() const { return plot_boxes_; }    // per charted AU: the 0-5 axes
  const std::vector<cv::Rect>& panel_boxes() const { return panel_boxes_; }  // per charted AU: title, axes, ticks
  cv::Scalar track_colour(std::size_t track) const;
  static cv::Scalar playhead_colour() { return {40, 40, 40}; }
  // The playhead's x in canvas pixels (sub-pixel) in a chart panel at `frame`, and the
  // chart page's span in seconds.
  double playhead_x(std::int64_t frame, std::size_t panel) const;
  double window_seconds() const { return window_; }

  // The size the layout is designed for (labels legible, faces 400 px).
  static cv::Size default_size() { return {1280, 720}; }

  static constexpr double kWholeClipSeconds = 30;
  static constexpr double kPageSeconds = 10;

private:
  void layout();
  void draw_page(std::int64_t page);
  void draw_panel(std::size_t panel, double start);
  std::int64_t page_of(std::int64_t frame) const;
  double x_at(std::size_t panel, double seconds, double start) const;
  double y_at(std::size_t panel, float intensity) const;

  cv::Size size_;
  std::vector<LabelledTrack> tracks_;
  FaceStyle style_;
  RigGains gains_;
  BlinkSchedule blinks_;
  cv::Mat tile_background_;  // the background image covering one face box, if given
  double window_ = 0;

  std::vector<cv::Rect> face_boxes_, label_boxes_, plot_boxes_, panel_boxes_;
  std::vector<FacePainter> painters_;
  std::int64_t page_ = -1;
  cv::Mat page_canvas_;  // background, labels, static face layers and the page's chart
  cv::Mat frame_;
};

}  // namespace voiceface::render
