#pragma once
// The render stage's orchestration: turn a function "frame n -> image" into the outputs
// the user asked for (a video with the original audio: MP4, MOV or WebM; a directory of
// PNG frames; a contact sheet of sampled frames), with progress, each output written to a
// temporary name and moved into place only when complete. Frames are BGR, or BGRA with
// straight alpha for a transparent background (MOV, WebM and RGBA PNGs keep the alpha).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "audio/audio_source.h"
#include "common/atomic_output.h"
#include "common/frame_rate.h"
#include "common/progress.h"
#include "common/video_format.h"
#include "render/compare_layout.h"
#include "render/face_renderer.h"
#include "track/au_track.h"

namespace voiceface {

struct OutputOptions {
  std::optional<std::filesystem::path> video;          // in video_format
  VideoFormat video_format = VideoFormat::mp4;
  std::optional<std::filesystem::path> png_dir;        // frame_000001.png ...
  std::optional<std::filesystem::path> contact_sheet;  // one PNG of sampled frames
  int contact_sheet_frames = 12;
  Overwrite overwrite = Overwrite::refuse;
  int crf = 20;                        // quality (x264 0-51, VP9 0-63): lower is better and larger
  std::string preset = "veryfast";     // x264 speed/size trade-off (VP9: its speed)
  int threads = 0;                     // 0 = all cores
  bool has_any() const { return video || png_dir || contact_sheet; }
};

// The files and directories `outputs` names, for check_outputs (common/atomic_output.h),
// and that check applied to them.
std::vector<PlannedOutput> planned_outputs(const OutputOptions& outputs);
void check_outputs(const OutputOptions& outputs);

// Renders `frames` frames at `rate` with `draw` and writes the requested outputs. The
// video's sound is `audio` (an AudioFile, or a ClipSource for a clip in memory), read as
// the frames go by.
// `draw(n)` returns the image for frame n (all the same size, even dimensions for video):
// BGR (CV_8UC3), or with `alpha` BGRA with straight alpha (CV_8UC4), which needs a
// format with alpha (UsageError for MP4); the contact sheet shows it over a checkerboard.
using FrameFunction = std::function<const cv::Mat&(std::int64_t frame)>;
void write_outputs(const AudioSource& audio, FrameRate rate, std::int64_t frames, cv::Size size,
                   const FrameFunction& draw, const OutputOptions& outputs, ProgressSink& progress,
                   bool alpha = false);

// How the face looks; everything but the track.
struct FaceLook {
  render::FaceStyle style;
  render::RigGains gains;
  std::uint64_t blink_seed = 1;
  std::optional<cv::Mat> background;  // scaled to cover the frame; else the style's colour
  bool transparent = false;           // no background at all: BGRA frames (render/face_renderer.h)
};

// One face driven by one track, over the whole audio.
void render_face_video(const AudioSource& audio, const AuTrack& track, cv::Size size, const FaceLook& look,
                       const OutputOptions& outputs, ProgressSink& progress);

// Several labelled tracks side by side over a strip chart of their AU curves (on the
// style's background: a transparent look is a UsageError).
void render_comparison_video(const AudioSource& audio, const std::vector<render::LabelledTrack>& tracks,
                             cv::Size size, const FaceLook& look, const OutputOptions& outputs,
                             ProgressSink& progress);

}  // namespace voiceface
