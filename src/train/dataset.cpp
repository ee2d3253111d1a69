#include "train/dataset.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <exception>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "audio/decode.h"
#include "audio/resample.h"
#include "common/error.h"
#include "track/openface_csv.h"

namespace voiceface::train {
namespace fs = std::filesystem;

namespace {

std::string trim(const std::string& s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) fields.push_back(trim(field));
  if (!line.empty() && line.back() == ',') fields.emplace_back();
  return fields;
}

bool parse_two_digits(const std::string& s, int& value) {
  if (s.size() != 2 || !std::isdigit(static_cast<unsigned char>(s[0])) || !std::isdigit(static_cast<unsigned char>(s[1])))
    return false;
  value = (s[0] - '0') * 10 + (s[1] - '0');
  return true;
}

// Regular files under `dir` (recursively) with the given lower-case extension.
std::vector<fs::path> files_with_extension(const fs::path& dir, const std::string& extension) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    if (entry.is_regular_file() && lower(entry.path().extension().string()) == extension) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

bool is_audio_extension(const std::string& extension) {
  static const std::set<std::string> audio = {".wav", ".flac", ".ogg", ".mp3", ".m4a", ".aiff", ".aif", ".mp4"};
  return audio.count(lower(extension)) > 0;
}

}  // namespace

std::string TakeSource::name() const { return audio.stem().string(); }

std::string RavdessName::take_key() const {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%02d-%02d-%02d-%02d-%02d-%02d", channel, emotion, intensity, statement,
                repetition, actor);
  return buffer;
}

bool parse_ravdess_name(const fs::path& file, RavdessName& name) {
  const std::vector<std::string> parts = [&] {
    std::vector<std::string> out;
    std::stringstream in(file.stem().string());
    std::string part;
    while (std::getline(in, part, '-')) out.push_back(part);
    return out;
  }();
  if (parts.size() != 7) return false;
  RavdessName parsed;
  int* fields[] = {&parsed.modality, &parsed.channel, &parsed.emotion, &parsed.intensity,
                   &parsed.statement, &parsed.repetition, &parsed.actor};
  for (std::size_t i = 0; i < 7; ++i)
    if (!parse_two_digits(parts[i], *fields[i])) return false;
  if (parsed.actor < 1) return false;
  name = parsed;
  return true;
}

std::vector<TakeSource> find_ravdess_takes(const fs::path& dir, int* unpaired) {
  const fs::path audio_dir = dir / "audio", label_dir = dir / "openface";
  if (!fs::is_directory(audio_dir) || !fs::is_directory(label_dir))
    throw InputError(file_message(dir.string(), "not a RAVDESS-layout data directory (needs audio/ and openface/)"));

  // Label files by take key; modality 01 (audio-video) preferred over 02 (video only)
  // when both exist, since the audio-video recording is the one the audio came from.
  std::map<std::string, std::pair<int, fs::path>> labels;
  int unmatched = 0;
  for (const fs::path& csv : files_with_extension(label_dir, ".csv")) {
    RavdessName name;
    if (!parse_ravdess_name(csv, name) || (name.modality != 1 && name.modality != 2)) continue;
    auto [it, inserted] = labels.emplace(name.take_key(), std::make_pair(name.modality, csv));
    if (!inserted && name.modality < it->second.first) it->second = {name.modality, csv};
  }

  std::vector<TakeSource> takes;
  std::set<std::string> used;
  for (const auto& entry : fs::recursive_directory_iterator(audio_dir)) {
    if (!entry.is_regular_file() || !is_audio_extension(entry.path().extension().string())) continue;
    RavdessName name;
    if (!parse_ravdess_name(entry.path(), name) || (name.modality != 3 && name.modality != 1)) continue;
    const auto it = labels.find(name.take_key());
    if (it == labels.end()) {
      ++unmatched;
      continue;
    }
    if (!used.insert(name.take_key()).second) continue;  // the same take as another audio file
    takes.push_back({entry.path(), it->second.second, name.actor});
  }
  unmatched += static_cast<int>(labels.size() - used.size());
  if (takes.empty()) throw InputError(file_message(dir.string(), "no audio file pairs with a label file by RAVDESS name"));
  std::sort(takes.begin(), takes.end(), [](const TakeSource& a, const TakeSource& b) {
    return a.actor != b.actor ? a.actor < b.actor : a.name() < b.name();
  });
  if (unpaired) *unpaired = unmatched;
  return takes;
}

std::vector<TakeSource> read_manifest(const fs::path& manifest) {
  std::ifstream in(manifest);
  if (!in) throw InputError(file_message(manifest.string(), "cannot read the manifest"));
  const fs::path base = manifest.parent_path();
  int audio_column = 0, track_column = 1, actor_column = -1;
  std::vector<TakeSource> takes;
  std::string line;
  int line_number = 0;
  bool first = true;
  while (std::getline(in, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (trim(line).empty() || trim(line)[0] == '#') continue;
    const std::vector<std::string> fields = split_commas(line);
    if (first) {
      first = false;
      const bool header = std::any_of(fields.begin(), fields.end(), [](const std::string& f) { return lower(f) == "audio"; });
      if (header) {  // a header names the columns
        audio_column = track_column = actor_column = -1;
        for (std::size_t i = 0; i < fields.size(); ++i) {
          const std::string column = lower(fields[i]);
          if (column == "audio") audio_column = static_cast<int>(i);
          if (column == "track" || column == "labels" || column == "label") track_column = static_cast<int>(i);
          if (column == "actor" || column == "speaker") actor_column = static_cast<int>(i);
        }
        if (track_column < 0)
          throw InputError(file_message(manifest.string(), "line " + std::to_string(line_number) +
                                                               ": header has no track (or labels) column"));
        continue;
      }
    }
    const int needed = std::max({audio_column, track_column, actor_column}) + 1;
    if (static_cast<int>(fields.size()) < std::max(needed, 2) || fields[static_cast<std::size_t>(audio_column)].empty() ||
        fields[static_cast<std::size_t>(track_column)].empty())
      throw InputError(file_message(manifest.string(), "line " + std::to_string(line_number) +
                                                           ": expected an audio path and a track path"));
    TakeSource take;
    take.audio = fs::path(fields[static_cast<std::size_t>(audio_column)]);
    take.track = fs::path(fields[static_cast<std::size_t>(track_column)]);
    if (take.audio.is_relative()) take.audio = base / take.audio;
    if (take.track.is_relative()) take.track = base / take.track;
    if (actor_column >= 0 && !fields[static_cast<std::size_t>(actor_column)].empty()) {
      const std::string& text = fields[static_cast<std::size_t>(actor_column)];
      try {
        std::size_t used = 0;
        take.actor = std::stoi(text, &used);
        if (used != text.size() || take.actor < 1) throw std::invalid_argument(text);
      } catch (const std::exception&) {
        throw InputError(file_message(manifest.string(), "line " + std::to_string(line_number) + ": actor '" + text +
                                                             "' is not a positive integer"));
      }
    } else {
      RavdessName name;
      if (parse_ravdess_name(take.audio, name)) take.actor = name.actor;
    }
    takes.push_back(std::move(take));
  }
  if (takes.empty()) throw InputError(file_message(manifest.string(), "the manifest lists no takes"));
  return takes;
}

std::vector<TakeSource> find_takes(const fs::path& data, int* unpaired) {
  if (fs::is_directory(data)) return find_ravdess_takes(data, unpaired);
  if (!fs::exists(data)) throw InputError(file_message(data.string(), "no such data directory or manifest"));
  if (unpaired) *unpaired = 0;
  return read_manifest(data);
}

std::vector<TakeSource> select_actors(const std::vector<TakeSource>& takes, const std::vector<int>& actors, bool keep) {
  std::vector<TakeSource> selected;
  for (const TakeSource& take : takes) {
    const bool listed = take.actor >= 1 && std::find(actors.begin(), actors.end(), take.actor) != actors.end();
    if (listed == keep) selected.push_back(take);
  }
  return selected;
}

std::vector<int> actors_of(const std::vector<TakeSource>& takes) {
  std::set<int> actors;
  for (const TakeSource& take : takes)
    if (take.actor >= 1) actors.insert(take.actor);
  return {actors.begin(), actors.end()};
}

std::int64_t Dataset::valid_frames() const {
  std::int64_t count = 0;
  for (const Take& take : takes)
    for (std::int64_t n = 0; n < take.frames(); ++n) count += take.labels.valid(n) ? 1 : 0;
  return count;
}

std::int64_t Dataset::valid_pairs() const {
  std::int64_t count = 0;
  for (const Take& take : takes)
    for (std::int64_t n = 0; n + 1 < take.frames(); ++n) count += take.labels.valid(n) && take.labels.valid(n + 1) ? 1 : 0;
  return count;
}

namespace {

Take load_take(const TakeSource& source, const std::vector<std::string>& aus, const features::FeatureConfig& config) {
  Take take;
  take.source = source;
  take.signal = to_analysis(decode_audio(source.audio));
  take.features = features::autocorrelation_frames(take.signal, config);

  const AuTrack track = read_openface_csv(source.track);
  std::vector<std::size_t> columns;
  for (const std::string& au : aus) {
    const auto column = track.index_of(au);
    if (!column) throw InputError(file_message(source.track.string(), "has no " + au + "_r column"));
    columns.push_back(*column);
  }
  take.labels = AuTrack(track.rate(), aus, track.frames());
  for (std::int64_t n = 0; n < track.frames(); ++n) {
    for (std::size_t a = 0; a < columns.size(); ++a) take.labels.set_value(n, a, track.value(n, columns[a]));
    take.labels.set_valid(n, track.valid(n));
    take.labels.set_confidence(n, track.confidence(n));
  }
  return take;
}

}  // namespace

Dataset load_dataset(const std::vector<TakeSource>& takes, const std::vector<std::string>& aus,
                     const features::FeatureConfig& features, ProgressSink& progress) {
  if (aus.empty()) throw UsageError("no AUs to train or evaluate");
  features.validate();
  Dataset data;
  data.aus = aus;
  data.features = features;
  data.takes.reserve(takes.size());
  progress.begin("load data", static_cast<long>(takes.size()));
  for (const TakeSource& source : takes) {
    try {
      data.takes.push_back(load_take(source, aus, features));
    } catch (const std::exception&) {
      std::throw_with_nested(InputError("take " + source.name() + " (" + source.audio.string() + ", " +
                                        source.track.string() + ")"));
    }
    progress.advance(static_cast<long>(data.takes.size()));
  }
  progress.end();
  return data;
}

AuStatistics au_statistics(const Dataset& data, const std::vector<std::size_t>& takes) {
  const std::size_t n_aus = data.aus.size();
  AuStatistics stats;
  std::vector<double> sum(n_aus, 0.0), sum_sq(n_aus, 0.0);
  // Two passes (mean first) so the variance of values near a large mean keeps its digits.
  for (std::size_t t : takes) {
    const Take& take = data.takes.at(t);
    for (std::int64_t n = 0; n < take.frames(); ++n) {
      if (!take.labels.valid(n)) continue;
      ++stats.frames;
      for (std::size_t a = 0; a < n_aus; ++a) sum[a] += take.labels.value(n, a);
    }
  }
  stats.mean.assign(n_aus, 0.0f);
  stats.stddev.assign(n_aus, 1.0f);
  if (stats.frames == 0) return stats;
  std::vector<double> mean(n_aus);
  for (std::size_t a = 0; a < n_aus; ++a) mean[a] = sum[a] / static_cast<double>(stats.frames);
  for (std::size_t t : takes) {
    const Take& take = data.takes[t];
    for (std::int64_t n = 0; n < take.frames(); ++n) {
      if (!take.labels.valid(n)) continue;
      for (std::size_t a = 0; a < n_aus; ++a) {
        const double d = take.labels.value(n, a) - mean[a];
        sum_sq[a] += d * d;
      }
    }
  }
  for (std::size_t a = 0; a < n_aus; ++a) {
    const double sd = std::sqrt(sum_sq[a] / static_cast<double>(stats.frames));
    stats.mean[a] = static_cast<float>(mean[a]);
    stats.stddev[a] = sd > 1e-6 ? static_cast<float>(sd) : 1.0f;
  }
  return stats;
}

std::vector<std::size_t> take_indices(const Dataset& data, const std::vector<int>& actors, bool keep) {
  std::vector<std::size_t> indices;
  for (std::size_t i = 0; i < data.takes.size(); ++i) {
    const int actor = data.takes[i].source.actor;
    const bool listed = actor >= 1 && std::find(actors.begin(), actors.end(), actor) != actors.end();
    if (listed == keep) indices.push_back(i);
  }
  return indices;
}

std::vector<std::string> parse_au_list(const std::string& text) {
  std::vector<std::string> aus;
  for (std::string field : split_commas(text)) {
    if (field.empty()) continue;
    std::string name = field;
    for (char& c : name) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (name.size() > 2 && name.substr(name.size() - 2) == "_R") name.resize(name.size() - 2);
    const bool well_formed = name.size() == 4 && name.compare(0, 2, "AU") == 0 &&
                             std::isdigit(static_cast<unsigned char>(name[2])) &&
                             std::isdigit(static_cast<unsigned char>(name[3]));
    if (!well_formed) throw UsageError("'" + field + "' is not an AU name like AU06");
    if (std::find(aus.begin(), aus.end(), name) != aus.end()) throw UsageError("AU " + name + " is listed twice");
    aus.push_back(name);
  }
  if (aus.empty()) throw UsageError("the AU list '" + text + "' names no AU");
  return aus;
}

std::vector<int> parse_actor_list(const std::string& text) {
  std::vector<int> actors;
  for (const std::string& field : split_commas(text)) {
    if (field.empty()) continue;
    std::size_t used = 0;
    int actor = 0;
    try {
      actor = std::stoi(field, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != field.size() || actor < 1) throw UsageError("'" + field + "' is not an actor number (1, 2, ...)");
    if (std::find(actors.begin(), actors.end(), actor) == actors.end()) actors.push_back(actor);
  }
  return actors;
}

}  // namespace voiceface::train
