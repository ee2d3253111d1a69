#include "cli/cli_support.h"

#include <sndfile.h>

#include <algorithm>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace voiceface::testing {
namespace fs = std::filesystem;

void expect_finished_video(const Mp4Info& info, int width, int height, std::int64_t frames, int sample_rate) {
  const Mp4StreamInfo* video = info.video();
  const Mp4StreamInfo* audio = info.audio();
  ASSERT_TRUE(video && audio);
  EXPECT_EQ(video->codec_name, "h264");
  EXPECT_EQ(video->pix_fmt, "yuv420p");
  EXPECT_EQ(video->width, width);
  EXPECT_EQ(video->height, height);
  EXPECT_EQ(video->decoded_frames, frames);
  EXPECT_EQ(audio->codec_name, "aac");
  EXPECT_EQ(audio->sample_rate, sample_rate);
  EXPECT_DOUBLE_EQ(video->start_time, 0.0);
  EXPECT_DOUBLE_EQ(audio->start_time, 0.0);
  EXPECT_NEAR(video->duration, audio->duration, 1.0 / 30);
  EXPECT_TRUE(info.faststart);
}

namespace {
std::vector<RavdessTake> takes_by_length() {
  std::vector<RavdessTake> takes = ravdess_takes();
  std::stable_sort(takes.begin(), takes.end(),
                   [](const RavdessTake& a, const RavdessTake& b) { return a.frames < b.frames; });
  if (takes.size() < 2) throw std::runtime_error("MANIFEST.csv lists fewer than two takes");
  return takes;
}

struct SndfileClose {
  void operator()(SNDFILE* f) const { sf_close(f); }
};
}  // namespace

RavdessTake shortest_take() { return takes_by_length()[0]; }
RavdessTake second_shortest_take() { return takes_by_length()[1]; }

fs::path audio_excerpt(const fs::path& audio, double seconds, const fs::path& out) {
  const RunResult sox = run_program("sox", {audio.string(), out.string(), "trim", "0", std::to_string(seconds)});
  if (sox.exit_code != 0) throw std::runtime_error("sox failed: " + sox.err);
  return out;
}

Wav read_wav(const fs::path& path) {
  SF_INFO info{};
  std::unique_ptr<SNDFILE, SndfileClose> file(sf_open(path.c_str(), SFM_READ, &info));
  if (!file) throw std::runtime_error(path.string() + ": " + sf_strerror(nullptr));
  std::vector<float> interleaved(static_cast<std::size_t>(info.frames * info.channels));
  const sf_count_t got = sf_readf_float(file.get(), interleaved.data(), info.frames);
  Wav wav;
  wav.sample_rate = info.samplerate;
  wav.channels = info.channels;
  wav.mono.resize(static_cast<std::size_t>(got));
  for (sf_count_t i = 0; i < got; ++i) {
    float sum = 0;
    for (int c = 0; c < info.channels; ++c) sum += interleaved[static_cast<std::size_t>(i * info.channels + c)];
    wav.mono[static_cast<std::size_t>(i)] = sum / static_cast<float>(info.channels);
  }
  return wav;
}

std::int64_t frames_covering(std::int64_t samples, int sample_rate, FrameRate rate) {
  const std::int64_t numerator = samples * rate.num;
  const std::int64_t denominator = static_cast<std::int64_t>(sample_rate) * rate.den;
  return (numerator + denominator - 1) / denominator;
}

std::vector<std::string> list_dir(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string read_bytes(const fs::path& path) { return read_text(path); }

bool has_png_signature(const fs::path& path) {
  static const std::string signature("\x89PNG\r\n\x1a\n", 8);
  return read_bytes(path).compare(0, signature.size(), signature) == 0;
}

cv::Mat read_png(const fs::path& path) { return cv::imread(path.string(), cv::IMREAD_COLOR); }

int count_differing(const cv::Mat& a, const cv::Mat& b) {
  CV_Assert(a.size() == b.size() && a.type() == b.type() && a.type() == CV_8UC3);
  cv::Mat diff, any;
  cv::absdiff(a, b, diff);
  cv::transform(diff, any, cv::Matx13f(1, 1, 1));
  return cv::countNonZero(any);
}

cv::Rect differing_box(const cv::Mat& a, const cv::Mat& b) {
  CV_Assert(a.size() == b.size() && a.type() == b.type() && a.type() == CV_8UC3);
  cv::Mat diff, any;
  cv::absdiff(a, b, diff);
  cv::transform(diff, any, cv::Matx13f(1, 1, 1));
  std::vector<cv::Point> points;
  cv::findNonZero(any, points);
  return points.empty() ? cv::Rect() : cv::boundingRect(points);
}

int count_near(const cv::Mat& image, const cv::Scalar& bgr, int tolerance, cv::Rect roi) {
  if (roi.area() == 0) roi = cv::Rect(0, 0, image.cols, image.rows);
  roi &= cv::Rect(0, 0, image.cols, image.rows);
  cv::Mat mask;
  const cv::Scalar low(bgr[0] - tolerance, bgr[1] - tolerance, bgr[2] - tolerance);
  const cv::Scalar high(bgr[0] + tolerance, bgr[1] + tolerance, bgr[2] + tolerance);
  cv::inRange(image(roi), low, high, mask);
  return cv::countNonZero(mask);
}

std::string show(const std::vector<std::string>& args, const RunResult& result) {
  std::string text = "voiceface";
  for (const auto& a : args) text += " " + a;
  text += "\n  exit code " + std::to_string(result.exit_code) + "\n  stdout: " + result.out + "\n  stderr: " + result.err;
  return text;
}

}  // namespace voiceface::testing
