#include "track/retime.h"

#include <algorithm>
#include <numeric>
#include <optional>
#include <string>
#include <stdexcept>

#include "common/error.h"

namespace voiceface {

namespace {

// n * a / b for the retime mapping can exceed 64 bits for long tracks at rates parsed as
// large rationals; 128-bit intermediates keep it exact for every representable rate.
__extension__ using Wide = __int128;

AuTrack neutral(FrameRate rate, const std::vector<std::string>& aus, std::int64_t frames) {
  AuTrack out(rate, aus, frames);
  for (std::int64_t f = 0; f < frames; ++f) out.set_confidence(f, 0.0f);
  return out;
}

}  // namespace

std::int64_t count_valid_frames(const AuTrack& track) {
  std::int64_t n = 0;
  for (std::int64_t f = 0; f < track.frames(); ++f) n += track.valid(f) ? 1 : 0;
  return n;
}

AuTrack bridge_gaps(const AuTrack& track) {
  const std::int64_t frames = track.frames();
  const std::size_t aus = track.au_names().size();
  if (frames > 0 && count_valid_frames(track) == 0) return neutral(track.rate(), track.au_names(), frames);

  AuTrack out = track;
  std::int64_t previous = -1;  // last valid frame seen
  std::int64_t f = 0;
  while (f < frames) {
    if (track.valid(f)) {
      previous = f++;
      continue;
    }
    std::int64_t next = f;  // first valid frame after this gap, or frames
    while (next < frames && !track.valid(next)) ++next;
    for (std::int64_t g = f; g < next; ++g) {
      for (std::size_t a = 0; a < aus; ++a) {
        float v = 0;
        if (previous < 0) {
          v = track.value(next, a);
        } else if (next == frames) {
          v = track.value(previous, a);
        } else {
          const double w = static_cast<double>(g - previous) / static_cast<double>(next - previous);
          v = static_cast<float>((1 - w) * track.value(previous, a) + w * track.value(next, a));
        }
        out.set_value(g, a, v);
      }
      out.set_valid(g, true);
    }
    f = next;
  }
  return out;
}

AuTrack retime(const AuTrack& track, FrameRate target, std::int64_t frames) {
  if (frames < 0) throw std::invalid_argument("retime: negative frame count " + std::to_string(frames));
  if (track.frames() == 0) return neutral(target, track.au_names(), frames);
  const AuTrack source = bridge_gaps(track);
  const FrameRate from = source.rate();
  const std::size_t aus = source.au_names().size();
  const std::int64_t last = source.frames() - 1;

  // Source position of output frame n: n * a / b source frames.
  std::int64_t a = static_cast<std::int64_t>(target.den) * from.num;
  std::int64_t b = static_cast<std::int64_t>(target.num) * from.den;
  const std::int64_t g = std::gcd(a, b);
  a /= g;
  b /= g;

  AuTrack out(target, source.au_names(), frames);
  for (std::int64_t n = 0; n < frames; ++n) {
    const Wide position = static_cast<Wide>(n) * a;
    const auto i = static_cast<std::int64_t>(std::min<Wide>(position / b, last));
    const double w = i == last ? 0.0 : static_cast<double>(position % b) / static_cast<double>(b);
    const std::int64_t j = std::min(i + 1, last);
    for (std::size_t k = 0; k < aus; ++k)
      out.set_value(n, k, static_cast<float>((1 - w) * source.value(i, k) + w * source.value(j, k)));
    out.set_confidence(n, static_cast<float>((1 - w) * source.confidence(i) + w * source.confidence(j)));
  }
  return out;
}

AuTrack select_aus(const AuTrack& track, const std::vector<std::string>& aus, MissingAu missing) {
  std::vector<std::optional<std::size_t>> columns;
  for (std::size_t i = 0; i < aus.size(); ++i) {
    if (std::find(aus.begin(), aus.begin() + static_cast<std::ptrdiff_t>(i), aus[i]) !=
        aus.begin() + static_cast<std::ptrdiff_t>(i))
      throw UsageError("AU " + aus[i] + " is listed twice");
    const auto column = track.index_of(aus[i]);
    if (!column && missing == MissingAu::error) {
      std::string has;
      for (const auto& name : track.au_names()) has += (has.empty() ? "" : ", ") + name;
      throw InputError("the track has no " + aus[i] + " (it has " + (has.empty() ? "no AUs" : has) + ")");
    }
    columns.push_back(column);
  }

  AuTrack out(track.rate(), aus, track.frames());
  for (std::int64_t f = 0; f < track.frames(); ++f) {
    for (std::size_t k = 0; k < columns.size(); ++k)
      if (columns[k]) out.set_value(f, k, track.value(f, *columns[k]));
    out.set_valid(f, track.valid(f));
    out.set_confidence(f, track.confidence(f));
  }
  return out;
}

}  // namespace voiceface
