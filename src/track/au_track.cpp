#include "track/au_track.h"

#include <algorithm>

namespace voiceface {

AuTrack::AuTrack(FrameRate rate, std::vector<std::string> au_names, std::int64_t frames)
    : rate_(rate),
      au_names_(std::move(au_names)),
      values_(static_cast<std::size_t>(frames) * au_names_.size(), 0.0f),
      valid_(static_cast<std::size_t>(frames), 1),
      confidence_(static_cast<std::size_t>(frames), 1.0f) {}

std::optional<std::size_t> AuTrack::index_of(const std::string& au) const {
  const auto it = std::find(au_names_.begin(), au_names_.end(), au);
  if (it == au_names_.end()) return std::nullopt;
  return static_cast<std::size_t>(it - au_names_.begin());
}

float AuTrack::value_or_zero(std::int64_t frame, const std::string& au) const {
  const auto i = index_of(au);
  return i ? value(frame, *i) : 0.0f;
}

}  // namespace voiceface
