#include "render/rig.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

#include "common/error.h"
#include "track/shape.h"

namespace voiceface::render {

namespace {

// splitmix64: a tiny, well-mixed hash, identical on every platform (std::
// distributions are not), so a seed gives the same blinks everywhere.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

// Uniform in [0, 1) from 53 bits of the hash.
double unit(std::uint64_t seed, std::int64_t k, std::uint64_t stream) {
  const std::uint64_t h = mix(mix(seed ^ (stream * 0xd1b54a32d192ed03ULL)) + static_cast<std::uint64_t>(k));
  return static_cast<double>(h >> 11) * (1.0 / 9007199254740992.0);
}

// The eyelid over one blink, phase 0..1: a quick close (30%), shut (25%), a slower open.
constexpr double kShutFrom = 0.30, kShutTo = 0.55;
double blink_profile(double phase) {
  auto ease = [](double t) { return t * t * (3 - 2 * t); };
  if (phase <= 0 || phase >= 1) return 0;
  if (phase < kShutFrom) return ease(phase / kShutFrom);
  if (phase <= kShutTo) return 1;
  return 1 - ease((phase - kShutTo) / (1 - kShutTo));
}

float level(float intensity, float gain) {
  const float clamped = std::clamp(std::isfinite(intensity) ? intensity : 0.0f, 0.0f, 5.0f);
  return std::clamp(clamped * gain, 0.0f, 5.0f) / 5.0f;
}

// "au6" / "AU06" -> "AU06"; empty when it is not an AU name at all.
std::string normalise_au(std::string name) {
  for (auto& c : name) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  if (name.size() < 3 || name.size() > 4 || name.compare(0, 2, "AU") != 0) return "";
  for (std::size_t i = 2; i < name.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(name[i]))) return "";
  if (name.size() == 3) name.insert(2, "0");
  return name;
}

std::string rig_au_list() {
  std::string out;
  for (const auto& au : rig_aus()) out += (out.empty() ? "" : ", ") + au;
  return out;
}

}  // namespace

const std::vector<std::string>& rig_aus() {
  static const std::vector<std::string> aus = {"AU01", "AU02", "AU04", "AU06", "AU12", "AU25", "AU26", "AU45"};
  return aus;
}

// ---------------------------------------------------------------- gains

float RigGains::gain(const std::string& au) const {
  const auto it = gains_.find(au);
  return it == gains_.end() ? 1.0f : it->second;
}

void RigGains::set(const std::string& au, float gain) {
  const std::string name = normalise_au(au);
  const auto& aus = rig_aus();
  if (std::find(aus.begin(), aus.end(), name) == aus.end())
    throw UsageError("the face rig has no gain for '" + au + "' (it reads " + rig_au_list() + ")");
  if (!std::isfinite(gain) || gain < 0 || gain > 10)
    throw UsageError("gain for " + name + " must be between 0 and 10");
  gains_[name] = gain;
}

RigGains parse_gains(const std::vector<std::string>& specs) {
  RigGains gains;
  for (const auto& spec : specs) {
    const auto eq = spec.find('=');
    const std::string bad = "invalid gain '" + spec + "' (want AU=GAIN, e.g. AU12=1.5)";
    if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size()) throw UsageError(bad);
    const std::string value = spec.substr(eq + 1);
    char* end = nullptr;
    const double gain = std::strtod(value.c_str(), &end);
    if (end != value.c_str() + value.size() || std::isspace(static_cast<unsigned char>(value[0])))
      throw UsageError(bad);
    gains.set(spec.substr(0, eq), static_cast<float>(gain));
  }
  return gains;
}

// ---------------------------------------------------------------- blinks

BlinkSchedule::BlinkSchedule(std::uint64_t seed, double per_minute)
    : seed_(seed),
      per_minute_(per_minute),
      period_(per_minute > 0 ? 60.0 / per_minute : 0.0),
      // kJitterSeconds x (kBlinksPerMinute / rate): exactly 1.2 s at the default rate.
      jitter_(per_minute > 0 ? kJitterSeconds * (kBlinksPerMinute / per_minute) : 0.0) {
  if (!std::isfinite(per_minute) || per_minute < 0 || per_minute > kMaxBlinksPerMinute)
    throw UsageError("blink rate must be between 0 and " + std::to_string(static_cast<int>(kMaxBlinksPerMinute)) +
                     " a minute");
}

Blink BlinkSchedule::blink(std::int64_t k) const {
  const double jitter = (2 * unit(seed_, k, 1) - 1) * jitter_;
  const double duration = kMinDuration + unit(seed_, k, 2) * (kMaxDuration - kMinDuration);
  return {(static_cast<double>(k) + 0.5) * period_ + jitter, duration};
}

std::vector<Blink> BlinkSchedule::blinks_between(double from, double to) const {
  std::vector<Blink> out;
  if (period_ <= 0) return out;
  // Blink k starts within the jitter of its grid point, so only a few k can overlap.
  const auto first = static_cast<std::int64_t>(
      std::max(0.0, std::floor((from - jitter_ - kMaxDuration) / period_ - 0.5)));
  const auto last = static_cast<std::int64_t>(std::ceil((to + jitter_) / period_));
  for (std::int64_t k = first; k <= last; ++k) {
    const Blink b = blink(k);
    if (b.start < to && b.start + b.duration > from) out.push_back(b);
  }
  return out;
}

double BlinkSchedule::closure(double from, double to) const {
  double most = 0;
  for (const Blink& b : blinks_between(from, to)) {
    // The profile rises, stays shut, then falls, so its maximum over [from, to] is at
    // the point of the interval nearest the shut phase.
    const double shut_from = b.start + kShutFrom * b.duration, shut_to = b.start + kShutTo * b.duration;
    for (const double t : {std::clamp(shut_from, from, to), std::clamp(shut_to, from, to)})
      most = std::max(most, blink_profile((t - b.start) / b.duration));
  }
  return most;
}

double BlinkSchedule::closure_at(FrameRate rate, std::int64_t frame) const {
  return closure(rate.time_of(frame), rate.time_of(frame + 1));
}

// ---------------------------------------------------------------- the rig

float eye_closure_from_au45(float intensity) { return ::voiceface::eye_closure_from_au45(intensity); }

AuTrack with_procedural_blinks(const AuTrack& track, const BlinkSchedule& blinks) {
  std::size_t au45 = 0;
  AuTrack out = with_au(track, "AU45", &au45);
  for (std::int64_t f = 0; f < out.frames(); ++f) {
    const auto closure = static_cast<float>(blinks.closure_at(out.rate(), f));
    out.set_value(f, au45, closure > 0 ? au45_for_eye_closure(closure) : 0.0f);
  }
  return out;
}

FaceParams rig(const AuTrack& track, std::int64_t frame, const RigGains& gains, const BlinkSchedule& blinks) {
  FaceParams p;
  const std::int64_t n = track.frames() == 0 ? -1 : std::clamp<std::int64_t>(frame, 0, track.frames() - 1);
  auto au = [&](const char* name) { return n < 0 ? 0.0f : level(track.value_or_zero(n, name), gains.gain(name)); };
  p.brow_inner_raise = au("AU01");
  p.brow_outer_raise = au("AU02");
  p.brow_lower = au("AU04");
  p.cheek_raise = au("AU06");
  p.smile = au("AU12");
  p.lips_part = au("AU25");
  p.jaw_drop = au("AU26");
  if (n >= 0 && track.has("AU45")) {
    // The 0-5 level scaled back to an intensity so the AU45 curve applies after the gain.
    p.eye_closure = eye_closure_from_au45(au("AU45") * 5.0f);
  } else {
    p.eye_closure = static_cast<float>(blinks.closure_at(track.rate(), std::max<std::int64_t>(frame, 0)));
  }
  return p;
}

}  // namespace voiceface::render
