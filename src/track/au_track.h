#pragma once
// AuTrack: per-frame facial Action Unit intensities (0-5, OpenFace's scale) at a fixed
// frame rate. Every source of expression (an OpenFace CSV, a model's prediction) produces
// one, and the renderer consumes one; it is the seam between prediction and drawing.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/frame_rate.h"

namespace voiceface {

class AuTrack {
public:
  AuTrack() = default;
  // An all-zero, all-valid track of `frames` frames for the named AUs ("AU06", "AU12", ...).
  AuTrack(FrameRate rate, std::vector<std::string> au_names, std::int64_t frames);

  FrameRate rate() const { return rate_; }
  // The same frames at another rate: a recording played faster or slower, every frame's
  // values kept, its time scaled (not retime.h's resampling onto another frame grid).
  AuTrack with_rate(FrameRate rate) const {
    AuTrack played = *this;
    played.rate_ = rate;
    return played;
  }
  const std::vector<std::string>& au_names() const { return au_names_; }
  std::int64_t frames() const { return static_cast<std::int64_t>(valid_.size()); }
  double duration_seconds() const { return rate_.time_of(frames()); }

  // Column of an AU ("AU12"), or nullopt when the track does not carry it.
  std::optional<std::size_t> index_of(const std::string& au) const;
  bool has(const std::string& au) const { return index_of(au).has_value(); }

  float value(std::int64_t frame, std::size_t au_index) const { return values_[offset(frame, au_index)]; }
  void set_value(std::int64_t frame, std::size_t au_index, float v) { values_[offset(frame, au_index)] = v; }
  // The AU's intensity at a frame, or 0 when the track lacks that AU.
  float value_or_zero(std::int64_t frame, const std::string& au) const;

  // A frame is valid when its source trusted it (OpenFace's success = 1). Invalid frames
  // are gaps to bridge, not zeros: see bridge_gaps().
  bool valid(std::int64_t frame) const { return valid_[static_cast<std::size_t>(frame)] != 0; }
  void set_valid(std::int64_t frame, bool v) { valid_[static_cast<std::size_t>(frame)] = v ? 1 : 0; }
  // OpenFace's confidence (0-1); 1 for predicted tracks.
  float confidence(std::int64_t frame) const { return confidence_[static_cast<std::size_t>(frame)]; }
  void set_confidence(std::int64_t frame, float c) { confidence_[static_cast<std::size_t>(frame)] = c; }

  // Row-major frames x AUs, for bulk consumers (training, metrics).
  const std::vector<float>& data() const { return values_; }
  std::vector<float>& data() { return values_; }

private:
  std::size_t offset(std::int64_t frame, std::size_t au) const {
    return static_cast<std::size_t>(frame) * au_names_.size() + au;
  }
  FrameRate rate_;
  std::vector<std::string> au_names_;
  std::vector<float> values_;
  std::vector<std::uint8_t> valid_;
  std::vector<float> confidence_;
};

}  // namespace voiceface
