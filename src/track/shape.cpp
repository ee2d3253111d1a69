#include "track/shape.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"

namespace voiceface {

const std::vector<std::string>& upper_face_aus() {
  static const std::vector<std::string> aus = {"AU01", "AU02", "AU04", "AU05", "AU06",
                                               "AU07", "AU43", "AU45", "AU46"};
  return aus;
}

void TrackShaping::check() const {
  if (!std::isfinite(smile_bias) || smile_bias < -1.0 || smile_bias > 1.0)
    throw UsageError("--smile-bias must be between -1 and 1");
  if (!std::isfinite(smoothing_ms) || smoothing_ms < 0.0 || smoothing_ms > kMaxSmoothingMs)
    throw UsageError("--smoothing must be between 0 and " + std::to_string(static_cast<int>(kMaxSmoothingMs)) + " ms");
}

float eye_closure_from_au45(float intensity) { return std::clamp((intensity - 0.5f) / 1.5f, 0.0f, 1.0f); }
float au45_for_eye_closure(float closure) { return 0.5f + 1.5f * std::clamp(closure, 0.0f, 1.0f); }

AuTrack with_au(const AuTrack& track, const std::string& au, std::size_t* index) {
  if (const auto i = track.index_of(au)) {
    if (index) *index = *i;
    return track;
  }
  std::vector<std::string> names = track.au_names();
  names.push_back(au);
  AuTrack out(track.rate(), names, track.frames());
  const std::size_t old_count = track.au_names().size();
  for (std::int64_t f = 0; f < track.frames(); ++f) {
    for (std::size_t a = 0; a < old_count; ++a) out.set_value(f, a, track.value(f, a));
    out.set_valid(f, track.valid(f));
    out.set_confidence(f, track.confidence(f));
  }
  if (index) *index = old_count;
  return out;
}

AuTrack smooth_track(const AuTrack& track, double sigma_ms, const std::vector<std::string>& keep) {
  if (!(sigma_ms > 0.0) || track.frames() < 2) return track;
  const double sigma = sigma_ms / 1000.0 * track.rate().fps();  // in frames
  const int radius = static_cast<int>(std::ceil(3.0 * sigma));
  if (radius < 1) return track;
  std::vector<double> kernel(static_cast<std::size_t>(2 * radius + 1));
  for (int k = -radius; k <= radius; ++k)
    kernel[static_cast<std::size_t>(k + radius)] = std::exp(-0.5 * (k * k) / (sigma * sigma));

  AuTrack out = track;
  const std::int64_t frames = track.frames();
  for (std::size_t a = 0; a < track.au_names().size(); ++a) {
    if (std::find(keep.begin(), keep.end(), track.au_names()[a]) != keep.end()) continue;
    for (std::int64_t f = 0; f < frames; ++f) {
      double sum = 0, weight = 0;
      const std::int64_t from = std::max<std::int64_t>(0, f - radius), to = std::min<std::int64_t>(frames - 1, f + radius);
      for (std::int64_t g = from; g <= to; ++g) {
        const double w = kernel[static_cast<std::size_t>(g - f + radius)];
        sum += w * track.value(g, a);
        weight += w;
      }
      out.set_value(f, a, static_cast<float>(sum / weight));
    }
  }
  return out;
}

AuTrack shape_track(const AuTrack& track, const TrackShaping& shaping) {
  shaping.check();
  AuTrack out = track;
  if (shaping.smile_bias != 0.0) {
    const auto offset = static_cast<float>(kSmileBiasScale * shaping.smile_bias);
    for (const char* au : {"AU06", "AU12"}) {
      std::size_t i = 0;
      if (!out.has(au)) {
        if (offset <= 0) continue;  // nothing to lower
        out = with_au(out, au, &i);
      } else {
        i = *out.index_of(au);
      }
      for (std::int64_t f = 0; f < out.frames(); ++f) out.set_value(f, i, std::clamp(out.value(f, i) + offset, 0.0f, 5.0f));
    }
  }
  out = smooth_track(out, shaping.smoothing_ms);
  const auto hold_at_zero = [&](const std::string& au, bool add) {
    std::size_t i = 0;
    if (out.has(au)) {
      i = *out.index_of(au);
    } else if (add) {
      out = with_au(out, au, &i);
    } else {
      return;
    }
    for (std::int64_t f = 0; f < out.frames(); ++f) out.set_value(f, i, 0.0f);
  };
  if (shaping.mouth_only)
    for (const auto& au : upper_face_aus()) hold_at_zero(au, false);
  if (shaping.mouth_only || shaping.eyes_open) hold_at_zero("AU45", true);
  return out;
}

}  // namespace voiceface
