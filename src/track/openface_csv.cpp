#include "track/openface_csv.h"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <numeric>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <unordered_map>
#include <utility>
#include <vector>

#include "common/error.h"

namespace voiceface {
namespace fs = std::filesystem;

namespace {

std::string_view trim(std::string_view s) {
  const auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

bool is_blank(std::string_view s) { return s.find_first_not_of(" \t\r\n") == std::string_view::npos; }

// Splits the header on ',', each name trimmed of the space OpenFace writes after the comma.
void split_fields(std::string_view line, std::vector<std::string_view>& fields) {
  fields.clear();
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      fields.push_back(trim(line.substr(start)));
      return;
    }
    fields.push_back(trim(line.substr(start, comma - start)));
    start = comma + 1;
  }
}

// The row version: fills fields[col] only where wanted[col] (a full-output row has ~700
// fields and we read ~20 of them) and returns how many fields the row has.
std::size_t split_wanted(std::string_view line, const std::vector<char>& wanted,
                         std::vector<std::string_view>& fields) {
  std::size_t col = 0;
  const char* p = line.data();
  const char* const end = p + line.size();
  while (true) {
    const auto* comma = static_cast<const char*>(std::memchr(p, ',', static_cast<std::size_t>(end - p)));
    const char* field_end = comma ? comma : end;
    if (col < wanted.size() && wanted[col])
      fields[col] = trim(std::string_view(p, static_cast<std::size_t>(field_end - p)));
    ++col;
    if (!comma) return col;
    p = comma + 1;
  }
}

// std::from_chars: no locale, no allocation, and it rejects trailing junk, which
// iostreams and strtod would need extra care for.
std::optional<double> parse_finite(std::string_view text) {
  double value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc() || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

// Digits after the decimal point, i.e. the precision the timestamps were rounded to.
int decimals_of(std::string_view number) {
  const auto dot = number.find('.');
  if (dot == std::string_view::npos) return 0;
  int n = 0;
  for (std::size_t i = dot + 1; i < number.size() && number[i] >= '0' && number[i] <= '9'; ++i) ++n;
  return n;
}

// "AU12_r" -> "AU12"; anything else -> nullopt. OpenFace names its AUs AU<digits>.
std::optional<std::string> intensity_au(std::string_view column) {
  if (column.size() < 5 || column.substr(0, 2) != "AU" || column.substr(column.size() - 2) != "_r")
    return std::nullopt;
  const auto digits = column.substr(2, column.size() - 4);
  if (!std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
    return std::nullopt;
  return std::string(column.substr(0, column.size() - 2));
}

bool is_au_name(const std::string& name) { return intensity_au(name + "_r").has_value(); }

// How far frame i at `rate`, offset by the first timestamp, strays from the timestamps:
// the largest deviation, or nullopt once one exceeds `tolerance` (one unit of the printed
// precision, since both ends are rounded) plus `drift` (a fraction of the elapsed time).
std::optional<double> misfit(FrameRate rate, const std::vector<double>& timestamps, double tolerance,
                             double drift) {
  const double t0 = timestamps.front();
  double worst = 0;
  for (std::size_t i = 1; i < timestamps.size(); ++i) {
    const double elapsed = timestamps[i] - t0;
    const double d = std::abs(elapsed - rate.time_of(static_cast<std::int64_t>(i)));
    if (d > tolerance + drift * elapsed) return std::nullopt;
    worst = std::max(worst, d);
  }
  return worst;
}

// The exact frame rate behind a column of rounded timestamps. A plain average
// (frames / span) of 3-decimal timestamps is off by up to 0.05% on a 3-second take, enough
// to misread 29.97 as 30 or as 2997/100; instead take the rate that reproduces every
// timestamp: a common video rate if one does (the closest fit; integers win ties, which
// only happen on tracks too short to tell 30 from 29.97), else the simplest rational.
// Common rates may drift 2 ppm from the timestamps, so that a file timed by dividing by
// 29.97 (1 ppm from 30000/1001, as RAVDESS's README describes) still reads as NTSC, as
// FrameRate::parse("29.97") does; 29.97 and 30 are 1000 ppm apart.
FrameRate infer_rate(const std::vector<double>& timestamps, int decimals, const std::string& path) {
  if (timestamps.size() < 2) return FrameRate{30, 1};
  const double span = timestamps.back() - timestamps.front();
  const double estimate = static_cast<double>(timestamps.size() - 1) / span;
  if (!(estimate <= 1000))
    throw InputError(file_message(path, "timestamps imply " + std::to_string(std::lround(estimate)) +
                                            " fps (want seconds, at most 1000 fps)"));
  const double tolerance = std::pow(10.0, -decimals) * (1 + 1e-6);

  static const FrameRate common[] = {{24, 1},  {25, 1},  {30, 1},  {50, 1},  {60, 1},  {15, 1},
                                     {12, 1},  {10, 1},  {20, 1},  {48, 1},  {90, 1},  {100, 1},
                                     {120, 1}, {24000, 1001}, {30000, 1001}, {60000, 1001}};
  std::optional<FrameRate> best;
  double best_misfit = 0;
  for (const FrameRate& c : common) {
    const auto m = misfit(c, timestamps, tolerance, 2e-6);
    if (m && (!best || *m < best_misfit - 1e-9)) {
      best = c;
      best_misfit = *m;
    }
  }
  if (best) return *best;

  for (int den = 1; den <= 1001; ++den) {
    const long long num = std::llround(estimate * den);
    if (num < 1 || num > 1000LL * den) continue;
    const int g = std::gcd(static_cast<int>(num), den);
    const FrameRate r{static_cast<int>(num) / g, den / g};
    if (misfit(r, timestamps, tolerance, 0)) return r;
  }
  // Uneven timestamps (a live capture with jitter): the nearest tidy rate is the best a
  // fixed-rate track can do.
  return FrameRate::from_fps(estimate);
}

// Lines of a file read in 1 MiB blocks: a 10-minute full-output CSV is 150 MB, which
// need not sit in memory at once. A line (without its "\n" or "\r\n") stays valid until
// the next call.
class LineReader {
public:
  explicit LineReader(const fs::path& path) : name_(path.string()) {
    std::error_code ec;
    const auto status = fs::status(path, ec);
    if (!fs::exists(status)) throw InputError(file_message(name_, "no such file"));
    if (fs::is_directory(status)) throw InputError(file_message(name_, "is a directory, not a CSV file"));
    if (fs::is_regular_file(status)) {
      const auto size = fs::file_size(path, ec);
      if (!ec && size > kMaxCsvBytes)
        throw InputError(file_message(name_, "is " + std::to_string(size) + " bytes; an AU track is at most " +
                                                 std::to_string(kMaxCsvBytes >> 30) + " GiB (docs/track-format.md)"));
    }
    file_.reset(std::fopen(path.c_str(), "rb"));
    if (!file_) throw InputError(file_message(name_, std::string("cannot open: ") + std::strerror(errno)));
  }

  std::optional<std::string_view> next() {
    while (true) {
      const auto nl = buffer_.find('\n', pos_);
      if (nl != std::string::npos) {
        if (nl - pos_ > kMaxCsvLineBytes) too_long();
        return take(nl, nl + 1);
      }
      // Without this a file with no line end (a binary, a sparse file of zeros) would be
      // read into memory whole, looking for one.
      if (buffer_.size() - pos_ > kMaxCsvLineBytes) too_long();
      if (eof_) {
        if (pos_ == buffer_.size()) return std::nullopt;
        return take(buffer_.size(), buffer_.size());  // a last line without "\n"
      }
      buffer_.erase(0, pos_);
      pos_ = 0;
      const std::size_t old_size = buffer_.size();
      buffer_.resize(old_size + kBlock);
      const std::size_t got = std::fread(buffer_.data() + old_size, 1, kBlock, file_.get());
      buffer_.resize(old_size + got);
      if (got < kBlock) {
        if (std::ferror(file_.get()))
          throw InputError(file_message(name_, std::string("cannot read: ") + std::strerror(errno)));
        eof_ = true;
      }
    }
  }
  int line_number() const { return line_number_; }

private:
  static constexpr std::size_t kBlock = 1 << 20;
  [[noreturn]] void too_long() const {
    throw InputError(file_message(name_, "line " + std::to_string(line_number_ + 1) + ": longer than " +
                                             std::to_string(kMaxCsvLineBytes) +
                                             " bytes (a row of OpenFace's full output is about 8 KB): not an "
                                             "AU track, or damaged"));
  }
  std::string_view take(std::size_t line_end, std::size_t next_pos) {
    std::string_view line(buffer_.data() + pos_, line_end - pos_);
    pos_ = next_pos;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (++line_number_ == 1 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);  // BOM
    return line;
  }
  struct Close {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  std::string name_;
  std::unique_ptr<std::FILE, Close> file_;
  std::string buffer_;
  std::size_t pos_ = 0;
  bool eof_ = false;
  int line_number_ = 0;
};

}  // namespace

AuTrack read_openface_csv(const fs::path& path) {
  const std::string name = path.string();
  LineReader reader(path);
  int line_number = 0;
  const auto fail = [&](const std::string& problem) {
    return InputError(file_message(name, "line " + std::to_string(line_number) + ": " + problem));
  };

  // ---- header: find the columns we need by name ----
  std::vector<std::string> column_names;
  {
    std::optional<std::string_view> header;
    while ((header = reader.next()) && is_blank(*header)) {
    }
    if (!header) throw InputError(file_message(name, "empty file"));
    line_number = reader.line_number();
    std::vector<std::string_view> fields;
    split_fields(*header, fields);
    if (std::all_of(fields.begin(), fields.end(), [](std::string_view f) { return parse_finite(f).has_value(); }))
      throw fail("no header row (the first line holds numbers; want OpenFace's column names)");
    column_names.assign(fields.begin(), fields.end());
  }
  const std::size_t columns = column_names.size();
  std::unordered_map<std::string_view, std::size_t> column_of;
  for (std::size_t i = 0; i < columns; ++i) {
    if (column_names[i].empty()) continue;
    if (!column_of.emplace(column_names[i], i).second)
      throw fail("column " + quoted_excerpt(column_names[i]) + " appears twice in the header");
  }
  const auto find_column = [&](std::string_view col) -> std::optional<std::size_t> {
    const auto it = column_of.find(col);
    if (it == column_of.end()) return std::nullopt;
    return it->second;
  };
  const auto timestamp_col = find_column("timestamp");
  if (!timestamp_col) throw fail("no 'timestamp' column (is this an OpenFace FeatureExtraction CSV?)");
  const auto success_col = find_column("success");
  const auto confidence_col = find_column("confidence");

  std::vector<std::string> au_names;
  std::vector<std::size_t> au_cols;
  for (std::size_t i = 0; i < columns; ++i) {
    if (auto au = intensity_au(column_names[i])) {
      au_names.push_back(std::move(*au));
      au_cols.push_back(i);
    }
  }
  if (au_names.empty())
    throw fail("no AU intensity columns (AU01_r, AU12_r, ...); run FeatureExtraction with -aus");
  std::vector<char> wanted(columns, 0);
  for (std::size_t col : au_cols) wanted[col] = 1;
  for (const auto& col : {timestamp_col, success_col, confidence_col})
    if (col) wanted[*col] = 1;

  // ---- rows ----
  std::vector<float> values;
  std::vector<double> timestamps;
  std::vector<std::uint8_t> valid;
  std::vector<float> confidence;
  int timestamp_decimals = 99;
  std::vector<std::string_view> fields(columns);
  const auto number = [&](std::size_t col) {
    const auto v = parse_finite(fields[col]);
    if (!v)
      throw fail("column " + quoted_excerpt(column_names[col]) + ": " + quoted_excerpt(fields[col]) +
                 " is not a finite number");
    return *v;
  };
  // Confidence and intensities are kept as float: a double beyond float's range (1e39)
  // would become infinite, which no later stage can draw or write.
  const auto single = [&](std::size_t col) {
    const double v = number(col);
    if (std::abs(v) > std::numeric_limits<float>::max())
      throw fail("column " + quoted_excerpt(column_names[col]) + ": " + quoted_excerpt(fields[col]) + " is out of range");
    return static_cast<float>(v);
  };
  int blank_line = 0;  // a blank line seen; harmless at the end, damage with data after it
  while (auto line = reader.next()) {
    line_number = reader.line_number();
    if (is_blank(*line)) {
      if (!blank_line) blank_line = line_number;
      continue;
    }
    if (blank_line) {
      line_number = blank_line;
      throw fail("empty line inside the data");
    }
    if (static_cast<std::int64_t>(timestamps.size()) == kMaxTrackFrames)
      throw fail("more than " + std::to_string(kMaxTrackFrames) +
                 " frames (37 hours at 30 fps); an AU track is at most that long (docs/track-format.md)");
    const std::size_t count = split_wanted(*line, wanted, fields);
    if (count != columns)
      throw fail(std::to_string(count) + " fields, but the header has " + std::to_string(columns));

    const double t = number(*timestamp_col);
    if (!timestamps.empty() && !(t > timestamps.back()))
      throw fail("timestamp " + excerpt(fields[*timestamp_col]) +
                 " does not increase (one face per file, frames in order)");
    timestamps.push_back(t);
    timestamp_decimals = std::min(timestamp_decimals, decimals_of(fields[*timestamp_col]));

    bool ok = true;
    if (success_col) {
      const double s = number(*success_col);
      if (s != 0 && s != 1) throw fail("success must be 0 or 1, not " + excerpt(fields[*success_col]));
      ok = s == 1;
    }
    valid.push_back(ok ? 1 : 0);
    confidence.push_back(confidence_col ? single(*confidence_col) : 1.0f);
    for (std::size_t col : au_cols) values.push_back(single(col));
  }
  if (timestamps.empty()) throw InputError(file_message(name, "no frames after the header"));

  const auto frames = static_cast<std::int64_t>(timestamps.size());
  AuTrack track(infer_rate(timestamps, timestamp_decimals, name), std::move(au_names), frames);
  track.data() = std::move(values);
  for (std::int64_t f = 0; f < frames; ++f) {
    track.set_valid(f, valid[static_cast<std::size_t>(f)] != 0);
    track.set_confidence(f, confidence[static_cast<std::size_t>(f)]);
  }
  return track;
}

namespace {

// Fixed-point text like OpenFace's setprecision(n) << fixed, but "-0.00" for a tiny
// negative noise value is written "0.00".
void append_fixed(std::string& out, double value, int decimals) {
  std::array<char, 64> buf{};
  const auto [end, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), value, std::chars_format::fixed, decimals);
  if (ec != std::errc()) throw std::invalid_argument("AU track value too large to write: " + std::to_string(value));
  std::string_view text(buf.data(), static_cast<std::size_t>(end - buf.data()));
  if (text.front() == '-' && text.find_first_not_of("-0.") == std::string_view::npos) text.remove_prefix(1);
  out += text;
}

}  // namespace

void write_openface_csv(const AuTrack& track, std::ostream& out) {
  // OpenFace sorts its AU names, which for AU<two digits> is numeric order.
  std::vector<std::size_t> order(track.au_names().size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return track.au_names()[a] < track.au_names()[b]; });
  for (const auto& au : track.au_names())
    if (!is_au_name(au))
      throw std::invalid_argument("AU track column '" + au + "' is not an AU name like AU12; cannot write it");

  std::string text = "frame, face_id, timestamp, confidence, success";
  for (std::size_t i : order) text += ", " + track.au_names()[i] + "_r";
  for (std::size_t i : order) text += ", " + track.au_names()[i] + "_c";
  text += '\n';
  out.write(text.data(), static_cast<std::streamsize>(text.size()));

  for (std::int64_t f = 0; f < track.frames(); ++f) {
    text.clear();
    text += std::to_string(f + 1);
    text += ", 0, ";
    append_fixed(text, track.rate().time_of(f), 3);
    text += ", ";
    append_fixed(text, track.confidence(f), 2);
    text += track.valid(f) ? ", 1" : ", 0";
    for (std::size_t i : order) {
      const float v = track.value(f, i);
      if (!std::isfinite(v))
        throw std::invalid_argument("AU track frame " + std::to_string(f) + " " + track.au_names()[i] +
                                    " is not a finite number");
      text += ", ";
      append_fixed(text, v, 2);
    }
    for (std::size_t i : order) text += track.value(f, i) >= kPresenceThreshold ? ", 1.00" : ", 0.00";
    text += '\n';
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
  }
}

void write_openface_csv(const AuTrack& track, const fs::path& path, Overwrite overwrite) {
  write_file_atomically(path, overwrite, [&](std::ostream& file) { write_openface_csv(track, file); });
}

}  // namespace voiceface
