#pragma once
// The encoder settings a video output gets from the user's OutputOptions: one place, for
// write_outputs and for the benchmark that encodes frames the same way (tests/bench).
#include <opencv2/core.hpp>

#include "common/frame_rate.h"
#include "mux/mp4_writer.h"
#include "pipeline/render_job.h"

namespace voiceface {

inline mux::VideoSettings video_settings_for(const OutputOptions& outputs, cv::Size size, FrameRate rate,
                                             bool alpha = false) {
  mux::VideoSettings settings;
  settings.width = size.width;
  settings.height = size.height;
  settings.fps = rate;
  settings.crf = outputs.crf;
  settings.preset = outputs.preset;
  settings.threads = outputs.threads;
  settings.container = outputs.video_format;
  settings.alpha = alpha;
  return settings;
}

}  // namespace voiceface
