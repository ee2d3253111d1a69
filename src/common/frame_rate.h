#pragma once
// Frame rates as exact rationals. Frame n of a track or a video is at time n / rate,
// computed from integers every time, never by accumulating float seconds (29.97 fps is
// 30000/1001, and a float step drifts by a frame within minutes).
#include <cstdint>
#include <string>

namespace voiceface {

struct FrameRate {
  int num = 30;  // frames ...
  int den = 1;   // ... per this many seconds

  double fps() const { return static_cast<double>(num) / den; }
  // Start time of frame n in seconds.
  double time_of(std::int64_t n) const { return static_cast<double>(n) * den / num; }
  // Number of frames needed so that the last one starts before `seconds` ends:
  // ceil(seconds * rate), so a video covers the whole audio.
  std::int64_t frames_covering(double seconds) const;
  // The frame showing time t (floor(t * rate)), for t >= 0.
  std::int64_t frame_at(double seconds) const;
  // "30", "30000/1001".
  std::string to_string() const;

  // Parses "30", "29.97", "30000/1001", "25/1". Common NTSC decimals (23.976, 29.97,
  // 59.94) become their exact /1001 rationals. Throws UsageError on anything else
  // that is not a positive rate up to 1000 fps.
  static FrameRate parse(const std::string& text);
  // The exact rational nearest to a measured rate (e.g. from CSV timestamps): the NTSC
  // rates and integers when within 0.05%, otherwise a rational over 1000.
  static FrameRate from_fps(double fps);

  friend bool operator==(FrameRate a, FrameRate b) {
    return static_cast<std::int64_t>(a.num) * b.den == static_cast<std::int64_t>(b.num) * a.den;
  }
  friend bool operator!=(FrameRate a, FrameRate b) { return !(a == b); }
};

}  // namespace voiceface
