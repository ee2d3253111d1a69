#include "check/sync_report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <nlohmann/json.hpp>

#include "audio/resample.h"
#include "common/error.h"
#include "features/loudness.h"

namespace voiceface::check {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<std::size_t> mouth_columns(const AuTrack& track, const std::string& track_name,
                                       std::vector<std::string>& names) {
  std::vector<std::size_t> columns;
  for (const char* au : {"AU25", "AU26"}) {
    if (const auto index = track.index_of(au)) {
      columns.push_back(*index);
      names.emplace_back(au);
    }
  }
  if (columns.empty())
    throw InputError(file_message(track_name, "has neither AU25_r nor AU26_r: the mouth opening (AU25 + AU26) cannot be "
                                              "measured"));
  return columns;
}

// The mouth opening at a track frame: the sum of the mouth AUs.
double opening(const AuTrack& track, const std::vector<std::size_t>& columns, std::int64_t frame) {
  double sum = 0.0;
  for (const std::size_t c : columns) sum += track.value(frame, c);
  return sum;
}

// Pearson's r of x[i] and y[i]; NaN when either does not vary.
class Pearson {
public:
  void add(double x, double y) {
    ++n_;
    sx_ += x;
    sy_ += y;
    sxx_ += x * x;
    syy_ += y * y;
    sxy_ += x * y;
  }
  double r() const {
    if (n_ < 2) return kNaN;
    const double n = static_cast<double>(n_);
    const double vx = sxx_ - sx_ * sx_ / n, vy = syy_ - sy_ * sy_ / n;
    // Relative floors: a constant signal leaves rounding noise, not variance.
    if (vx <= 1e-12 * std::max(1.0, sxx_) || vy <= 1e-12 * std::max(1.0, syy_)) return kNaN;
    return (sxy_ - sx_ * sy_ / n) / std::sqrt(vx * vy);
  }

private:
  std::int64_t n_ = 0;
  double sx_ = 0, sy_ = 0, sxx_ = 0, syy_ = 0, sxy_ = 0;
};

// The mouth opening at any time, linearly interpolated between the two frames around it
// (frame n at rate.time_of(n)), and held at the first and last frame beyond them, as the
// renderer holds a track that ends before its audio.
class MouthCurve {
public:
  MouthCurve(const AuTrack& track, const std::vector<std::size_t>& columns) : rate_(track.rate()) {
    values_.reserve(static_cast<std::size_t>(track.frames()));
    for (std::int64_t n = 0; n < track.frames(); ++n) values_.push_back(opening(track, columns, n));
  }
  double last_time() const { return values_.empty() ? -1.0 : rate_.time_of(static_cast<std::int64_t>(values_.size()) - 1); }
  double at(double seconds) const {
    const double position = std::clamp(seconds * rate_.fps(), 0.0, static_cast<double>(values_.size() - 1));
    const auto before = static_cast<std::size_t>(position);
    const std::size_t after = std::min(before + 1, values_.size() - 1);
    const double fraction = position - static_cast<double>(before);
    return values_[before] + (values_[after] - values_[before]) * fraction;
  }
  bool constant() const {
    return values_.empty() || std::all_of(values_.begin(), values_.end(), [&](double v) { return v == values_.front(); });
  }

private:
  FrameRate rate_;
  std::vector<double> values_;
};

// Pearson's r of the envelope (point k at k * step seconds) and the mouth at k * step + lag,
// over every point of the envelope.
double correlate(const std::vector<double>& envelope, const MouthCurve& mouth, double step, double lag) {
  Pearson p;
  for (std::size_t k = 0; k < envelope.size(); ++k) p.add(envelope[k], mouth.at(static_cast<double>(k) * step + lag));
  return p.r();
}

double percentile(std::vector<double> values, double p) {
  std::sort(values.begin(), values.end());
  return values[static_cast<std::size_t>(p * static_cast<double>(values.size() - 1))];
}

void find_lag(const AnalysisSignal& audio, const MouthCurve& mouth, const SyncSettings& s, SyncReport& report) {
  const double step = s.grid_ms / 1000.0;
  const FrameRate grid{static_cast<int>(std::lround(1000.0 / s.grid_ms)), 1};
  const auto points = static_cast<std::int64_t>(std::ceil(audio.duration_seconds() / step));
  const std::vector<float> rms =
      features::loudness_envelope(audio.samples, features::FeatureConfig{}, grid, points,
                                  std::llround(s.window_ms / 1000.0 * AnalysisSignal::kSampleRate));
  const double level = rms.empty() ? 0.0 : percentile(std::vector<double>(rms.begin(), rms.end()), s.level_percentile);
  if (level <= 0.0) {
    report.no_lag_reason = "the audio is silent: there is no loudness for the mouth to follow";
    return;
  }
  if (mouth.constant()) {
    report.no_lag_reason = "the mouth opening never changes: there is no movement to time";
    return;
  }
  // The RMS itself, as loudness-driven lip sync moves a mouth: louder, wider.
  const std::vector<double> envelope(rms.begin(), rms.end());

  // Every lag is scored on the whole envelope against the mouth moved by the lag, its ends
  // held (what a viewer would see of a track moved so): the same points for every lag, so
  // that no lag gains by leaving awkward parts out, and a track moved by D scores at L + D
  // what it scored at L but for the held ends. Lags that would leave less than
  // min_overlap_ms of the track's own frames over the audio are not scored.
  const auto max_steps = static_cast<int>(std::lround(s.max_lag_ms / s.grid_ms));
  const double overlap_needed = s.min_overlap_ms / 1000.0;
  const auto overlap = [&](double lag) {
    return std::min(audio.duration_seconds(), mouth.last_time() - lag) - std::max(0.0, -lag);
  };
  std::vector<double> r(static_cast<std::size_t>(2 * max_steps + 1), kNaN);
  const auto r_at = [&](int lag) { return r[static_cast<std::size_t>(lag + max_steps)]; };
  int lowest = max_steps + 1, highest = -max_steps - 1, best = 0;
  bool any = false;
  for (int lag = -max_steps; lag <= max_steps; ++lag) {
    if (overlap(lag * step) < overlap_needed) continue;
    lowest = std::min(lowest, lag);
    highest = std::max(highest, lag);
    const double value = correlate(envelope, mouth, step, lag * step);
    r[static_cast<std::size_t>(lag + max_steps)] = value;
    if (std::isnan(value)) continue;
    if (!any || value > r_at(best)) best = lag;
    any = true;
  }
  if (lowest > highest) {
    char why[160];
    std::snprintf(why, sizeof why, "the track and the audio overlap by less than %.0f ms: too short to time", s.min_overlap_ms);
    report.no_lag_reason = why;
    return;
  }
  if (!any) {
    report.no_lag_reason = "the loudness or the mouth opening does not vary where the two overlap";
    return;
  }
  // The parabola through the peak and its neighbours puts the maximum between grid points.
  double offset = 0.0;
  if (best > lowest && best < highest && !std::isnan(r_at(best - 1)) && !std::isnan(r_at(best + 1))) {
    const double before = r_at(best - 1), peak = r_at(best), after = r_at(best + 1);
    const double curvature = before - 2.0 * peak + after;
    if (curvature < 0.0) offset = std::clamp(0.5 * (before - after) / curvature, -0.5, 0.5);
  } else {
    report.lag_at_search_limit = best == lowest || best == highest;
  }
  const double lag_seconds = (best + offset) * step;
  report.lag_ms = lag_seconds * 1000.0;
  // r at the refined lag itself, not the parabola's guess at it.
  const double refined = correlate(envelope, mouth, step, lag_seconds);
  report.peak_r = std::isnan(refined) ? r_at(best) : refined;
  // The best other interior local maximum, distinct_peak_ms or more away.
  const auto distinct = static_cast<int>(std::lround(s.distinct_peak_ms / s.grid_ms));
  for (int lag = lowest + 1; lag < highest; ++lag) {
    const double value = r_at(lag);
    if (std::abs(lag - best) < distinct || std::isnan(value) || !(value >= r_at(lag - 1) && value >= r_at(lag + 1))) continue;
    if (!report.second_r || value > *report.second_r) {
      report.second_r = value;
      report.second_lag_ms = lag * s.grid_ms;
    }
  }
  report.ambiguous = report.second_r && *report.second_r >= *report.peak_r - s.ambiguous_r_margin;
}

void classify_frames(const AnalysisSignal& audio, double audio_seconds, const AuTrack& track,
                     const std::vector<std::size_t>& columns, const SyncSettings& s, SyncReport& report) {
  std::int64_t frames = 0;  // those that start within the audio
  while (frames < track.frames() && track.rate().time_of(frames) < audio_seconds) ++frames;
  report.frames = frames;
  if (frames == 0) return;
  const std::vector<float> loudness = features::loudness_envelope(audio.samples, features::FeatureConfig{}, track.rate(), frames);
  std::vector<float> sorted = loudness;
  std::sort(sorted.begin(), sorted.end());
  const double level = sorted[static_cast<std::size_t>(s.level_percentile * static_cast<double>(sorted.size() - 1))];
  const double silent_below = level * std::pow(10.0, s.silence_db / 20.0);
  const double speech_from = level * std::pow(10.0, s.speech_db / 20.0);
  for (std::int64_t n = 0; n < frames; ++n) {
    const double l = loudness[static_cast<std::size_t>(n)];
    const bool open = opening(track, columns, n) >= kMouthOpenThreshold;
    // Digital silence throughout (level 0) is all silent.
    if (level == 0.0 || l < silent_below) {
      ++report.silent_frames;
      report.silent_open += open ? 1 : 0;
    } else if (l >= speech_from) {
      ++report.speech_frames;
      report.speech_open += open ? 1 : 0;
    }
  }
  const auto share = [](std::int64_t part, std::int64_t whole) {
    return whole > 0 ? std::optional<double>(static_cast<double>(part) / static_cast<double>(whole)) : std::nullopt;
  };
  report.open_in_silence = share(report.silent_open, report.silent_frames);
  report.open_in_speech = share(report.speech_open, report.speech_frames);
}

std::string number(std::optional<double> value, const char* format) {
  if (!value) return "null";
  char text[64];
  std::snprintf(text, sizeof text, format, *value);
  return text;
}

// Rounded to 1/scale: no false precision in a file (and 12.3, not 12.300000000000001).
// A lag of 0.1 ms and a share of 0.01% are far below what the figures can tell apart.
std::optional<double> rounded(std::optional<double> value, double scale) {
  if (!value) return std::nullopt;
  const double r = std::round(*value * scale) / scale;
  return r == 0.0 ? 0.0 : r;  // no "-0"
}

nlohmann::json json_number(std::optional<double> value, double scale) {
  const std::optional<double> r = rounded(value, scale);
  return r ? nlohmann::json(*r) : nlohmann::json(nullptr);
}

}  // namespace

SyncReport sync_report(const AudioClip& audio, const AuTrack& track, const std::string& track_name,
                       const SyncSettings& settings) {
  SyncReport report;
  const std::vector<std::size_t> columns = mouth_columns(track, track_name, report.mouth_aus);
  report.track_seconds = track.duration_seconds();
  report.audio_seconds = audio.duration_seconds();  // of the file's own samples, not the 16 kHz signal's
  report.duration_diff_ms = (report.track_seconds - report.audio_seconds) * 1000.0;
  const AnalysisSignal analysis = to_analysis(audio);
  find_lag(analysis, MouthCurve(track, columns), settings, report);
  classify_frames(analysis, report.audio_seconds, track, columns, settings, report);
  return report;
}

SyncBand band_of(double lag_ms) {
  if (lag_ms <= Bt1359::kDetectableMouthLateMs && lag_ms >= Bt1359::kDetectableMouthEarlyMs) return SyncBand::undetectable;
  if (lag_ms <= Bt1359::kAcceptableMouthLateMs && lag_ms >= Bt1359::kAcceptableMouthEarlyMs) return SyncBand::detectable;
  return SyncBand::unacceptable;
}

std::string to_string(SyncBand band) {
  switch (band) {
    case SyncBand::undetectable: return "undetectable";
    case SyncBand::detectable: return "detectable";
    case SyncBand::unacceptable: return "unacceptable";
  }
  return "?";
}

std::vector<std::pair<std::string, std::optional<double>>> sync_figures(const SyncReport& report) {
  return {{"lag_ms", rounded(report.lag_ms, 10)},
          {"peak_r", rounded(report.peak_r, 1000)},
          {"open_in_silence", rounded(report.open_in_silence, 10000)},
          {"open_in_speech", rounded(report.open_in_speech, 10000)},
          {"duration_diff_ms", rounded(report.duration_diff_ms, 10)}};
}

std::string sync_report_text(const SyncReport& r) {
  std::string text;
  const auto line = [&](const std::string& name, const std::string& value, const std::string& note) {
    char row[96];
    std::snprintf(row, sizeof row, "%-17s %9s", name.c_str(), value.c_str());
    text += row;
    if (!note.empty()) text += "  " + note;
    text += "\n";
  };
  std::string lag_note;
  if (r.lag_ms) {
    const SyncBand band = band_of(*r.lag_ms);
    lag_note = std::string(*r.lag_ms >= 0 ? "mouth late (audio early)" : "mouth early (audio late)") + "; BT.1359: " +
               (band == SyncBand::undetectable   ? "undetectable (within +45/-125 ms)"
                : band == SyncBand::detectable ? "detectable (beyond +45/-125 ms), acceptable (within +90/-185 ms)"
                                                : "unacceptable (beyond +90/-185 ms)");
    if (r.lag_at_search_limit) lag_note += "; at the end of the searched range, the true lag may be larger";
    if (r.ambiguous) {
      char other[120];
      std::snprintf(other, sizeof other, "; ambiguous: at %+.0f ms r is %.3f too", *r.second_lag_ms, *r.second_r);
      lag_note += other;
    }
  } else {
    lag_note = "undefined: " + r.no_lag_reason;
  }
  line("lag_ms", number(r.lag_ms, "%+.1f"), lag_note);
  line("peak_r", number(r.peak_r, "%.3f"), r.peak_r ? "Pearson r of loudness and mouth opening at that lag" : "");
  const std::string mouth = r.mouth_aus.size() == 2 ? "AU25 + AU26" : r.mouth_aus.front();
  line("open_in_silence", number(r.open_in_silence, "%.3f"),
       std::to_string(r.silent_open) + " of " + std::to_string(r.silent_frames) + " silent frames with the mouth open (" +
           mouth + " >= 1.0)");
  line("open_in_speech", number(r.open_in_speech, "%.3f"),
       std::to_string(r.speech_open) + " of " + std::to_string(r.speech_frames) + " speech frames");
  char durations[96];
  std::snprintf(durations, sizeof durations, "track %.3f s, audio %.3f s", r.track_seconds, r.audio_seconds);
  line("duration_diff_ms", number(r.duration_diff_ms, "%+.1f"), durations);
  text += "limits (ITU-R BT.1359, + = mouth late): detectable beyond +45 / -125 ms, unacceptable beyond +90 / -185 ms\n";
  return text;
}

std::string sync_report_json(const SyncReport& r) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, value] : sync_figures(r)) j[name] = value ? nlohmann::json(*value) : nlohmann::json(nullptr);
  if (r.lag_ms) {
    const SyncBand band = band_of(*r.lag_ms);
    j["band"] = to_string(band);
    j["within_detectability"] = band == SyncBand::undetectable;
    j["within_acceptability"] = band != SyncBand::unacceptable;
  } else {
    j["band"] = nullptr;
    j["within_detectability"] = nullptr;
    j["within_acceptability"] = nullptr;
  }
  j["no_lag_reason"] = r.lag_ms ? nlohmann::json(nullptr) : nlohmann::json(r.no_lag_reason);
  j["lag_at_search_limit"] = r.lag_at_search_limit;
  j["second_peak"] = r.second_lag_ms ? nlohmann::json{{"lag_ms", *r.second_lag_ms}, {"r", *rounded(r.second_r, 1000)}}
                                     : nlohmann::json(nullptr);
  j["ambiguous"] = r.ambiguous;
  j["limits"] = {{"detectable_ms", {Bt1359::kDetectableMouthEarlyMs, Bt1359::kDetectableMouthLateMs}},
                 {"acceptable_ms", {Bt1359::kAcceptableMouthEarlyMs, Bt1359::kAcceptableMouthLateMs}}};
  j["mouth_aus"] = r.mouth_aus;
  j["frames"] = {{"classified", r.frames},
                 {"silent", r.silent_frames},
                 {"silent_open", r.silent_open},
                 {"speech", r.speech_frames},
                 {"speech_open", r.speech_open}};
  j["track_seconds"] = json_number(r.track_seconds, 1000);
  j["audio_seconds"] = json_number(r.audio_seconds, 1000);
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace voiceface::check
