#pragma once
// An AU's intensity at a frame as every export reads it: 0 when the track lacks the AU
// or the value is not finite, clamped to OpenFace's 0-5 scale.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "track/au_track.h"

namespace voiceface::exports {

inline float intensity(const AuTrack& track, std::int64_t frame, const char* au) {
  const float v = track.value_or_zero(frame, au);
  return std::isfinite(v) ? std::clamp(v, 0.0f, 5.0f) : 0.0f;
}

}  // namespace voiceface::exports
