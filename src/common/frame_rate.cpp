#include "common/frame_rate.h"

#include <cmath>
#include <numeric>

#include "common/error.h"

namespace voiceface {

std::int64_t FrameRate::frames_covering(double seconds) const {
  if (seconds <= 0) return 0;
  // A tiny tolerance so that 3.0 s at 30 fps is 90 frames, not 91 from rounding noise.
  return static_cast<std::int64_t>(std::ceil(seconds * num / den - 1e-9));
}

std::int64_t FrameRate::frame_at(double seconds) const {
  if (seconds <= 0) return 0;
  return static_cast<std::int64_t>(std::floor(seconds * num / den + 1e-9));
}

std::string FrameRate::to_string() const {
  if (den == 1) return std::to_string(num);
  return std::to_string(num) + "/" + std::to_string(den);
}

FrameRate FrameRate::from_fps(double fps) {
  if (!(fps > 0) || fps > 1000) throw UsageError("frame rate must be between 0 and 1000 fps");
  for (int base : {24, 30, 48, 60, 120}) {
    const double ntsc = base * 1000.0 / 1001.0;
    if (std::abs(fps - ntsc) < ntsc * 5e-4) return {base * 1000, 1001};
  }
  const double rounded = std::round(fps);
  if (rounded >= 1 && std::abs(fps - rounded) < fps * 5e-4) return {static_cast<int>(rounded), 1};
  int num = static_cast<int>(std::lround(fps * 1000));
  int den = 1000;
  const int g = std::gcd(num, den);
  return {num / g, den / g};
}

FrameRate FrameRate::parse(const std::string& text) {
  const auto bad = [&] { return UsageError("invalid frame rate '" + text + "' (want e.g. 30, 29.97 or 30000/1001)"); };
  try {
    const auto slash = text.find('/');
    if (slash != std::string::npos) {
      std::size_t used_num = 0, used_den = 0;
      const int num = std::stoi(text.substr(0, slash), &used_num);
      const int den = std::stoi(text.substr(slash + 1), &used_den);
      if (used_num != slash || used_den != text.size() - slash - 1 || num <= 0 || den <= 0 ||
          static_cast<double>(num) / den > 1000)
        throw bad();
      const int g = std::gcd(num, den);
      return {num / g, den / g};
    }
    std::size_t used = 0;
    const double fps = std::stod(text, &used);
    if (used != text.size() || !(fps > 0) || fps > 1000) throw bad();
    return from_fps(fps);
  } catch (const std::logic_error&) {  // stoi/stod: invalid_argument, out_of_range
    throw bad();
  }
}

}  // namespace voiceface
