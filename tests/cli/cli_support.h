#pragma once
// What the command-line tests share: short real clips, reading outputs back with tools
// other than the product's own (libsndfile, OpenCV's PNG codec, the libav probe), and
// listing what a command left behind in a directory.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "common/frame_rate.h"
#include "mux/mp4_probe.h"
#include "support/test_support.h"

namespace voiceface::testing {

// The take with the fewest label frames in MANIFEST.csv: a real end-to-end run that
// stays quick.
RavdessTake shortest_take();
// The second shortest: a different actor's track for comparisons.
RavdessTake second_shortest_take();

// The first `seconds` of `audio`, cut by sox into `out` (a fixture; the product never
// runs tools). Returns `out`.
std::filesystem::path audio_excerpt(const std::filesystem::path& audio, double seconds,
                                    const std::filesystem::path& out);

// A WAV read with libsndfile, mixed to mono.
struct Wav {
  int sample_rate = 0;
  int channels = 0;
  std::vector<float> mono;
  std::int64_t frames() const { return static_cast<std::int64_t>(mono.size()); }
  double seconds() const { return static_cast<double>(mono.size()) / sample_rate; }
};
Wav read_wav(const std::filesystem::path& path);

// ceil(samples / sample_rate * rate), in integers: the frame count a video covering the
// whole audio must have.
std::int64_t frames_covering(std::int64_t samples, int sample_rate, FrameRate rate);

// The finished video a command writes, as a player sees it: H.264 yuv420p at width x
// height with `frames` decoded frames, AAC at `sample_rate`, both streams starting at 0
// and ending within a 30 fps frame of each other, "moov" before "mdat" (faststart).
void expect_finished_video(const Mp4Info& info, int width, int height, std::int64_t frames, int sample_rate);

// Every name in `dir`, hidden ones (temporary files) included, sorted.
std::vector<std::string> list_dir(const std::filesystem::path& dir);
std::string read_bytes(const std::filesystem::path& path);

// True when the file starts with the 8-byte PNG signature.
bool has_png_signature(const std::filesystem::path& path);
// The image decoded by OpenCV as 8-bit BGR; empty if it is not a readable image.
cv::Mat read_png(const std::filesystem::path& path);

// Pixels (any channel) that differ between two images of the same size, and the box
// around them (empty when none do).
int count_differing(const cv::Mat& a, const cv::Mat& b);
cv::Rect differing_box(const cv::Mat& a, const cv::Mat& b);
// Pixels of `image` within `tolerance` (per channel) of `bgr`, inside `roi`.
int count_near(const cv::Mat& image, const cv::Scalar& bgr, int tolerance, cv::Rect roi = {});

// The command line and what it printed, for failure messages.
std::string show(const std::vector<std::string>& args, const RunResult& result);

}  // namespace voiceface::testing
