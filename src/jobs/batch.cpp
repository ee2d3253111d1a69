#include "jobs/batch.h"

#include <sched.h>
#include <sys/stat.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <thread>

#include <nlohmann/json.hpp>

#include "audio/decode.h"
#include "check/sync_report.h"
#include "common/csv.h"
#include "common/error.h"
#include "common/interrupt.h"
#include "jobs/run_record.h"
#include "pipeline/render_job.h"
#include "pipeline/track_source.h"
#include "track/openface_csv.h"

namespace voiceface::jobs {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------- shards

Shard Shard::parse(const std::string& text) {
  int index = -1, count = 0;
  char slash = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &index, &slash, &count, &extra) != 3 || slash != '/' || count < 1 ||
      index < 0 || index >= count)
    throw UsageError("--shard " + text + ": want I/N with 0 <= I < N, e.g. 0/4");
  return {index, count};
}

bool Shard::contains(const std::string& output_name) const {
  std::uint64_t hash = 1469598103934665603ull;  // FNV-1a 64
  for (const unsigned char c : output_name) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  // FNV's low bits follow the low bits of the last bytes (names that differ in a digit
  // land in the same shard of two); MurmurHash3's finalizer spreads every bit first.
  hash ^= hash >> 33;
  hash *= 0xff51afd7ed558ccdull;
  hash ^= hash >> 33;
  hash *= 0xc4ceb9fe1a85ec53ull;
  hash ^= hash >> 33;
  return static_cast<int>(hash % static_cast<std::uint64_t>(count)) == index;
}

// ---------------------------------------------------------------- finding the inputs

namespace {

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

bool has_audio_extension(const fs::path& path) {
  static const std::set<std::string> known = {".wav", ".wave", ".flac", ".ogg", ".oga", ".opus", ".mp3", ".m4a",
                                              ".aac", ".aif", ".aiff", ".aifc", ".caf", ".mp4", ".mov", ".mkv",
                                              ".webm", ".wma", ".amr", ".au", ".snd", ".w64", ".rf64"};
  return known.count(lower(path.extension().string())) > 0;
}

// The first bytes of the containers the decoder reads, for files whose name says nothing.
bool has_audio_magic(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::array<char, 12> head{};
  in.read(head.data(), head.size());
  const std::string b(head.data(), static_cast<std::size_t>(in.gcount()));
  const auto at = [&](std::size_t pos, const char* tag) { return b.compare(pos, std::strlen(tag), tag) == 0; };
  if (b.size() < 4) return false;
  if ((at(0, "RIFF") || at(0, "RIFX")) && b.size() >= 12 && at(8, "WAVE")) return true;
  if (at(0, "RF64") || at(0, "fLaC") || at(0, "OggS") || at(0, "ID3") || at(0, "caff") || at(0, "#!AMR")) return true;
  if (at(0, "FORM") && b.size() >= 12 && (at(8, "AIFF") || at(8, "AIFC"))) return true;
  if (b.size() >= 8 && at(4, "ftyp")) return true;                                     // MP4, M4A, MOV
  if (at(0, "\x1a\x45\xdf\xa3")) return true;                                         // Matroska, WebM
  const auto u0 = static_cast<unsigned char>(b[0]), u1 = static_cast<unsigned char>(b[1]);
  return u0 == 0xff && (u1 & 0xe0) == 0xe0 && (u1 & 0x06) != 0;                       // an MPEG audio frame
}

bool is_hidden(const fs::path& relative) {
  for (const auto& part : relative) {
    const std::string name = part.string();
    if (!name.empty() && name[0] == '.' && name != "." && name != "..") return true;
  }
  return false;
}

// "a/b/x.wav" -> "a/b/x.mp4" (or .mov, .webm)
std::string output_name_for(const fs::path& relative_audio, VideoFormat format) {
  fs::path name = relative_audio;
  name.replace_extension(extension_of(format));
  return name.lexically_normal().generic_string();
}

// True when `relative` stays below its base: not absolute, no ".." after normalising.
bool stays_inside(const fs::path& relative) {
  if (relative.empty() || relative.is_absolute() || relative.has_root_name() || relative.has_root_directory()) return false;
  const fs::path normal = relative.lexically_normal();
  return !normal.empty() && *normal.begin() != ".." && normal != ".";
}

std::vector<std::string> split_gains(const std::string& cell) {
  std::vector<std::string> gains;
  std::string token;
  for (const char c : cell + " ") {
    if (c == ' ' || c == ';') {
      if (!token.empty()) gains.push_back(token);
      token.clear();
    } else {
      token += c;
    }
  }
  return gains;
}

void read_manifest(const fs::path& manifest, const std::string& format_flag, std::vector<BatchItem>& items) {
  const VideoFormat batch_format = resolve_video_format(format_flag, "");
  std::ifstream in(manifest, std::ios::binary);
  if (!in) throw UsageError(file_message(manifest.string(), "cannot read the manifest"));
  CsvReader csv(in);
  if (!csv.has_header()) throw UsageError(file_message(manifest.string(), "empty manifest (want a header row with an 'audio' column)"));
  if (!csv.has_column("audio"))
    throw UsageError(file_message(manifest.string(), "line 1: no 'audio' column (columns: audio, output, style, gain, model, track)"));
  const fs::path base = manifest.parent_path();
  const auto path_in_manifest = [&](const std::string& text) { return text.empty() ? fs::path() : (base / text).lexically_normal(); };
  while (csv.next()) {
    const auto field = [&](const char* name) { return csv.field(name); };
    const std::string where = "line " + std::to_string(csv.line()) + ": ";
    const std::string audio = field("audio");
    if (audio.empty()) throw UsageError(file_message(manifest.string(), where + "no audio file named"));
    BatchItem item;
    item.audio = path_in_manifest(audio);
    if (const std::string output = field("output"); !output.empty()) {
      if (!stays_inside(output))
        throw UsageError(file_message(manifest.string(), where + "output '" + output +
                                                             "' must be a relative path inside the output directory"));
      fs::path name = fs::path(output).lexically_normal();
      if (name.extension().empty()) name += extension_of(batch_format);
      try {
        item.format = resolve_video_format(format_flag, name);
      } catch (const UsageError& e) {
        throw UsageError(file_message(manifest.string(), where + e.what()));
      }
      item.name = name.generic_string();
    } else {
      const fs::path relative = fs::path(audio).lexically_normal();
      item.format = batch_format;
      item.name = stays_inside(relative) ? output_name_for(relative, batch_format)
                                         : output_name_for(relative.filename(), batch_format);
    }
    item.track = path_in_manifest(field("track"));
    item.model = path_in_manifest(field("model"));
    item.style = field("style");
    if (!item.style.empty() && fs::path(item.style).extension() == ".json") item.style = path_in_manifest(item.style).string();
    item.gains = split_gains(field("gain"));
    items.push_back(std::move(item));
  }
}

void find_in_directory(const fs::path& dir, VideoFormat format, std::vector<BatchItem>& items) {
  std::vector<fs::path> found;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec), end; it != end;
       it.increment(ec)) {
    if (ec) break;
    const fs::path relative = it->path().lexically_relative(dir);
    if (is_hidden(relative)) {
      if (it->is_directory(ec)) it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file(ec)) continue;
    if (has_audio_extension(it->path()) || has_audio_magic(it->path())) found.push_back(relative);
  }
  if (ec) throw UsageError(file_message(dir.string(), "cannot list the directory: " + ec.message()));
  std::sort(found.begin(), found.end());
  for (const fs::path& relative : found) {
    BatchItem item;
    item.audio = dir / relative;
    item.format = format;
    item.name = output_name_for(relative, format);
    items.push_back(std::move(item));
  }
}

}  // namespace

std::vector<BatchItem> plan_batch(const BatchOptions& options) {
  if (options.inputs.empty()) throw UsageError("batch needs at least one input (audio files, directories, manifest CSVs)");
  if (options.out_dir.empty()) throw UsageError("batch needs --out-dir DIR");
  const VideoFormat format = resolve_video_format(options.encode.format, "");
  std::vector<BatchItem> all;
  for (const fs::path& input : options.inputs) {
    std::error_code ec;
    if (fs::is_directory(input, ec)) {
      find_in_directory(input, format, all);
    } else if (lower(input.extension().string()) == ".csv") {
      read_manifest(input, options.encode.format, all);
    } else {  // an audio file, or a name that will fail as one (and be reported)
      BatchItem item;
      item.audio = input;
      item.format = format;
      item.name = output_name_for(input.filename(), format);
      all.push_back(std::move(item));
    }
  }
  // Two inputs, one output: a usage error before any work, naming both. The same file
  // reached twice (named and found in its directory) is one input.
  std::map<std::string, const BatchItem*> by_name;
  std::vector<BatchItem> shard;
  std::set<std::string> duplicates_dropped;
  for (const BatchItem& item : all) {
    const auto [it, fresh] = by_name.emplace(item.name, &item);
    if (!fresh) {
      std::error_code ec;
      if (fs::equivalent(it->second->audio, item.audio, ec) || it->second->audio == item.audio) continue;
      throw UsageError("inputs " + it->second->audio.string() + " and " + item.audio.string() + " would both write " +
                       (options.out_dir / item.name).string() + " (rename one, or give it an 'output' in a manifest)");
    }
    if (!options.shard.contains(item.name)) continue;
    BatchItem planned = item;
    planned.output = options.out_dir / item.name;
    shard.push_back(std::move(planned));
  }
  // An output that is one of the inputs (make clip.mp4 --out-dir .) would be replaced by
  // what was made from it: refused, before any work. Files are told apart by device and
  // inode, so that a batch of thousands costs one stat per input and per output.
  std::map<std::pair<dev_t, ino_t>, const BatchItem*> input_files;
  for (const BatchItem& item : all) {
    struct stat st {};
    if (::stat(item.audio.c_str(), &st) == 0) input_files.emplace(std::make_pair(st.st_dev, st.st_ino), &item);
  }
  for (const BatchItem& item : shard) {
    struct stat st {};
    if (::stat(item.output.c_str(), &st) != 0) continue;
    const auto same = input_files.find({st.st_dev, st.st_ino});
    if (same != input_files.end())
      throw OutputError(file_message(item.output.string(), "is also an input of this batch (" +
                                                               same->second->audio.string() + "); write the outputs elsewhere"));
  }
  return shard;
}

std::string BatchSummary::text() const {
  char line[160];
  std::snprintf(line, sizeof line, "%zu done, %zu skipped, %zu failed, %.1f audio min in %.1f s", done, skipped, failed,
                audio_seconds / 60.0, wall_seconds);
  return line;
}

// ---------------------------------------------------------------- the report

namespace {

// One row per finished input, written as it finishes: a killed batch leaves a valid
// report of what it finished. An existing report is appended to (a resumed batch adds
// the rows of its own run), so it is a log of every run over these outputs.
class BatchReport {
public:
  explicit BatchReport(const fs::path& path) : path_(path) {
    if (path.empty()) return;
    const std::string ext = lower(path.extension().string());
    if (ext != ".csv" && ext != ".jsonl")
      throw UsageError("--report " + path.string() + ": the report is .csv or .jsonl");
    jsonl_ = ext == ".jsonl";
    std::error_code ec;
    if (fs::is_directory(path, ec)) throw OutputError(file_message(path.string(), "is a directory"));
    ensure_writable_directory(path.has_parent_path() ? path.parent_path() : fs::path("."), true);
    const bool fresh = !fs::exists(path, ec) || fs::file_size(path, ec) == 0;
    file_.reset(std::fopen(path.c_str(), "ab"));
    if (!file_) throw OutputError(file_message(path.string(), "cannot open the report for writing"));
    if (fresh && !jsonl_) {
      // The error stays the last column: it is the one that may hold commas, and tools
      // that split rows naively (tests/slurm) take the rest of the line for it.
      std::string header = "input,output,status,audio_seconds,wall_seconds";
      for (const auto& figure : check::sync_figures({})) header += "," + figure.first;
      write_line(header + ",error\n");
    }
  }

  void add(const ItemOutcome& outcome) {
    if (!file_) return;
    char numbers[64];
    std::string line;
    // Every row has the sync columns; an item without figures leaves them null (empty).
    std::map<std::string, std::optional<double>> sync;
    for (const auto& figure : outcome.sync) sync[figure.first] = figure.second;
    const auto figures = check::sync_figures({});
    if (jsonl_) {
      nlohmann::json row{{"input", outcome.input},
                         {"output", outcome.output},
                         {"status", to_string(outcome.status)},
                         {"audio_seconds", outcome.audio_seconds},
                         {"wall_seconds", outcome.wall_seconds},
                         {"error", outcome.error}};
      for (const auto& figure : figures) {
        const std::optional<double>& value = sync[figure.first];
        row[figure.first] = value ? nlohmann::json(*value) : nlohmann::json(nullptr);
      }
      line = row.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
    } else {
      std::snprintf(numbers, sizeof numbers, "%.3f,%.3f", outcome.audio_seconds, outcome.wall_seconds);
      line = csv_field(outcome.input) + "," + csv_field(outcome.output) + "," + to_string(outcome.status) + "," + numbers;
      for (const auto& figure : figures) {
        const std::optional<double>& value = sync[figure.first];
        std::snprintf(numbers, sizeof numbers, "%.10g", value.value_or(0.0));  // figures come rounded
        line += "," + (value ? std::string(numbers) : std::string());
      }
      line += "," + csv_field(outcome.error) + "\n";
    }
    write_line(line);
  }

private:
  void write_line(const std::string& line) {
    // One write per row, flushed at once: a row is in the file whole or not at all.
    if (std::fwrite(line.data(), 1, line.size(), file_.get()) != line.size() || std::fflush(file_.get()) != 0)
      throw OutputError(file_message(path_.string(), "cannot write the report"));
  }
  struct Closer {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };
  fs::path path_;
  bool jsonl_ = false;
  std::unique_ptr<std::FILE, Closer> file_;
};

// ---------------------------------------------------------------- doing one input

// Removes what a killed run left of `target`: our temporary names ".<stem>.<digits>.part<ext>".
void remove_stale_temporaries(const fs::path& target) {
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  const std::string prefix = "." + target.stem().string() + ".", suffix = ".part" + target.extension().string();
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= prefix.size() + suffix.size() || name.compare(0, prefix.size(), prefix) != 0 ||
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string tag = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    if (!tag.empty() && tag.find_first_not_of("0123456789") == std::string::npos) fs::remove(entry.path(), ec);
  }
}

fs::path beside(const fs::path& video, const std::string& suffix_and_extension) {
  fs::path p = video;
  p.replace_extension();
  return fs::path(p.string() + suffix_and_extension);
}

// What stays the same for every item: parsed options and the models, loaded once.
class BatchRunner {
public:
  explicit BatchRunner(const BatchOptions& options) : options_(options) {
    const bool comparing = !options.compare.empty();
    size_ = parse_size(options.look.size.empty() ? (comparing ? "1280x720" : "512x512") : options.look.size);
    rate_ = FrameRate::parse(options.look.fps);
    default_look_ = make_look(options.look);
    expression_ = make_expression(options.look.expression, options.look.seed);
    for (const std::string& name : options.exports) exports_.push_back(exports::parse_export_format(name));
    OutputSpec probe = options.encode;
    probe.video = "probe";
    make_outputs(probe, 0);  // the encoder settings, checked once
    for (const std::string& spec : options.compare) {
      auto [label, what] = split_labelled_path(spec);
      const std::string text = what.string();
      if (text == "truth") {
        comparison_.push_back({label, nullptr});
      } else if (text.rfind("model:", 0) == 0) {
        comparison_.push_back({label, model(text.substr(6))});
      } else {
        throw UsageError("--compare " + spec + ": want LABEL=truth, LABEL=model:FILE or LABEL=model: (the built-in model)");
      }
    }
    if (!comparing) model(options.model);  // a bad model file fails before any work
  }

  void set_threads(int threads) { threads_ = threads; }

  // Everything an item writes besides its video, beside it.
  struct Extras {
    fs::path sheet, track;
    std::vector<exports::ExportRequest> exports;
    fs::path record;
  };
  Extras extras(const BatchItem& item) const {
    Extras x;
    if (options_.contact_sheets) x.sheet = beside(item.output, "-sheet.png");
    if (options_.tracks) x.track = beside(item.output, ".csv");
    for (const exports::ExportFormat f : exports_) x.exports.push_back({f, beside(item.output, exports::export_suffix(f))});
    if (!expression_.is_default()) x.record = record_path_for(item.output);
    return x;
  }
  // Every file an item writes.
  std::vector<fs::path> files(const BatchItem& item) const {
    const Extras x = extras(item);
    std::vector<fs::path> all = {item.output};
    for (const fs::path& p : {x.sheet, x.track, x.record})
      if (!p.empty()) all.push_back(p);
    for (const auto& e : x.exports) all.push_back(e.file);
    return all;
  }
  // UsageError before any work: a transparent batch writing an MP4.
  void check_formats(const std::vector<BatchItem>& items) const {
    for (const BatchItem& item : items)
      if (default_look_.transparent && !supports_alpha(item.format))
        throw UsageError(file_message(item.output.string(), "an MP4 (H.264) cannot be transparent: with --background "
                                                            "transparent give --format mov or webm"));
  }

  ItemOutcome run(const BatchItem& item, ProgressSink& progress) {
    const auto started = Clock::now();
    ItemOutcome outcome;
    outcome.input = item.audio.string();
    outcome.output = item.output.string();
    const auto finish = [&](ItemStatus status, std::string error = {}) {
      outcome.status = status;
      if (status != ItemStatus::done) outcome.sync.clear();  // an item that failed after its report vouches for nothing
      outcome.error = std::move(error);
      outcome.wall_seconds = std::chrono::duration<double>(Clock::now() - started).count();
      return outcome;
    };
    std::error_code ec;
    if (!options_.encode.overwrite && fs::exists(item.output, ec)) return finish(ItemStatus::skipped);
    try {
      render_item(item, outcome, progress);
      return finish(ItemStatus::done);
    } catch (const Interrupted&) {
      throw;
    } catch (const InputError& e) {
      return finish(ItemStatus::failed, describe(e));
    } catch (const OutputError& e) {
      return finish(ItemStatus::failed, describe(e));
    } catch (const UsageError& e) {  // a manifest row's own style, gain or model
      return finish(ItemStatus::failed, describe(e));
    } catch (const std::exception& e) {  // isolated: the batch goes on, the error is reported
      return finish(ItemStatus::failed, "internal error: " + describe(e));
    }
  }

private:
  struct Compared {
    std::string label;
    std::shared_ptr<const model::Model> model;  // null: the row's own track ("truth")
  };

  std::shared_ptr<const model::Model> model(const fs::path& path) {
    const std::lock_guard<std::mutex> lock(models_mutex_);
    auto& slot = models_[path];
    if (!slot) slot = load_model_or_default(path);
    return slot;
  }

  void render_item(const BatchItem& item, ItemOutcome& outcome, ProgressSink& progress) {
    FaceLook look = default_look_;
    if (!item.style.empty() || !item.gains.empty()) {
      LookSpec spec = options_.look;
      if (!item.style.empty()) spec.style = item.style;
      spec.gains.insert(spec.gains.end(), item.gains.begin(), item.gains.end());
      look = make_look(spec);
    }
    const Extras extra = extras(item);
    OutputSpec spec = options_.encode;
    spec.video = item.output;
    spec.format = to_string(item.format);
    spec.contact_sheet = extra.sheet;
    const OutputOptions outputs = make_outputs(spec, threads_);
    const fs::path& track_file = extra.track;
    // Decoded first, so that an input that is not audio leaves no empty directory behind.
    // Held whole: the sync report below reads the clip's analysis signal at once.
    const AudioClip audio = decode_audio(item.audio);
    const ClipSource sound(audio);
    outcome.audio_seconds = audio.duration_seconds();
    ensure_writable_directory(item.output.parent_path(), true);
    std::vector<PlannedOutput> planned = planned_outputs(outputs);
    if (!track_file.empty()) planned.push_back({track_file, false});
    plan_exports(extra.exports, planned);
    if (!extra.record.empty()) planned.push_back({extra.record, false});
    check_outputs(planned, outputs.overwrite);
    const std::int64_t frames = rate_.frames_covering(audio.duration_seconds());
    if (comparison_.empty()) {
      const fs::path model_file = item.model.empty() ? options_.model : item.model;
      const AuTrack track = apply_expression(
          !item.track.empty() ? CsvTrackSource("track", item.track).track_for(sound, rate_, frames, progress)
                              : ModelTrackSource(model_label(model_file), model(model_file), threads_)
                                    .track_for(sound, rate_, frames, progress),
          expression_);
      if (!track_file.empty()) write_openface_csv(track, track_file, outputs.overwrite);
      render_face_video(sound, track, size_, look, outputs, progress);
      // The sync report of what the video shows. A model without AU25 and AU26 draws a
      // closed mouth; that is no reason to fail the item, so its columns stay empty.
      if (track.has("AU25") || track.has("AU26"))
        outcome.sync = check::sync_figures(check::sync_report(audio, track, item.audio.string()));
      write_exports(track, expression_, extra.exports, {audio.source, audio.duration_seconds()}, outputs.overwrite);
      if (!extra.record.empty()) write_run_record(record_of(item, spec, track_file, extra), extra.record, outputs.overwrite);
      return;
    }
    std::vector<render::LabelledTrack> tracks;
    for (const Compared& source : comparison_) {
      if (source.model) {
        tracks.push_back({source.label, apply_expression(ModelTrackSource(source.label, source.model, threads_)
                                                             .track_for(sound, rate_, frames, progress),
                                                         expression_)});
      } else {
        if (item.track.empty())
          throw InputError(file_message(item.audio.string(), "--compare " + source.label +
                                                                 "=truth needs the manifest's 'track' column for this row"));
        tracks.push_back({source.label,
                          apply_expression(CsvTrackSource(source.label, item.track).track_for(sound, rate_, frames, progress),
                                           expression_)});
      }
    }
    render_comparison_video(sound, tracks, size_, look, outputs, progress);
  }

  // The record of one item: the make (or render, for a manifest row's track) it amounts to.
  RunRecord record_of(const BatchItem& item, const OutputSpec& spec, const fs::path& track_file, const Extras& extra) const {
    RunRecord r;
    r.command = item.track.empty() ? "make" : "render";
    r.audio = item.audio;
    r.track = item.track;
    r.model = item.model.empty() ? options_.model : item.model;
    r.look = options_.look;
    r.look.size = std::to_string(size_.width) + "x" + std::to_string(size_.height);
    if (!item.style.empty()) r.look.style = item.style;
    r.look.gains.insert(r.look.gains.end(), item.gains.begin(), item.gains.end());
    r.outputs = spec;
    r.track_file = item.track.empty() ? track_file : fs::path();
    for (const auto& e : extra.exports) r.exports.push_back(exports::to_string(e.format) + ":" + e.file.string());
    return r;
  }

  const BatchOptions& options_;
  Expression expression_;
  std::vector<exports::ExportFormat> exports_;
  cv::Size size_;
  FrameRate rate_{30, 1};
  FaceLook default_look_;
  std::vector<Compared> comparison_;
  int threads_ = 1;
  std::mutex models_mutex_;
  std::map<fs::path, std::shared_ptr<const model::Model>> models_;
};

// The cores this process may run on (its CPU affinity: what Slurm, taskset or a container
// gives it), not every core of the machine.
int cores() {
  cpu_set_t allowed;
  if (sched_getaffinity(0, sizeof allowed, &allowed) == 0) return std::max(1, CPU_COUNT(&allowed));
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

}  // namespace

// ---------------------------------------------------------------- the pool

BatchSummary run_batch(const BatchOptions& options, ProgressSink& progress) {
  const auto started = Clock::now();
  const std::vector<BatchItem> items = plan_batch(options);
  if (options.jobs < 0) throw UsageError("--jobs must be 0 (one per core) or more");
  BatchRunner runner(options);
  runner.check_formats(items);
  ensure_writable_directory(options.out_dir, true);
  BatchReport report(options.report);
  for (const BatchItem& item : items)
    for (const fs::path& file : runner.files(item)) remove_stale_temporaries(file);

  const int budget = options.threads > 0 ? options.threads : cores();
  const int jobs = static_cast<int>(std::min<std::size_t>(std::max<std::size_t>(items.size(), 1),
                                                          static_cast<std::size_t>(options.jobs > 0 ? options.jobs : cores())));
  runner.set_threads(std::max(1, budget / jobs));

  BatchSummary summary;
  std::mutex mutex;  // guards `progress`, `report` and `summary`
  std::atomic<std::size_t> next{0};
  std::size_t finished = 0;
  std::exception_ptr stop;  // an Interrupted, or a report that cannot be written
  progress.begin("batch", static_cast<long>(items.size()));

  const auto worker = [&] {
    for (;;) {
      if (interrupt_signal()) return;
      {
        const std::lock_guard<std::mutex> lock(mutex);
        if (stop) return;
      }
      const std::size_t i = next.fetch_add(1);
      if (i >= items.size()) return;
      const BatchItem& item = items[i];
      std::unique_ptr<ProgressSink> item_progress;
      {
        const std::lock_guard<std::mutex> lock(mutex);
        progress.item_started(i, items.size(), item.audio.string());
        item_progress = progress.for_item(item.audio.string());
      }
      try {
        const ItemOutcome outcome = runner.run(item, *item_progress);
        const std::lock_guard<std::mutex> lock(mutex);
        report.add(outcome);
        (outcome.status == ItemStatus::done ? summary.done : outcome.status == ItemStatus::skipped ? summary.skipped : summary.failed)++;
        summary.audio_seconds += outcome.audio_seconds;
        progress.item_finished(i, items.size(), outcome);
        progress.advance(static_cast<long>(++finished));
      } catch (...) {  // Interrupted, or the report failed: stop taking new work
        const std::lock_guard<std::mutex> lock(mutex);
        if (!stop) stop = std::current_exception();
        return;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < jobs; ++j) pool.emplace_back(worker);
  worker();
  for (auto& thread : pool) thread.join();
  if (stop) std::rethrow_exception(stop);
  throw_if_interrupted();
  progress.end();
  summary.wall_seconds = std::chrono::duration<double>(Clock::now() - started).count();
  return summary;
}

}  // namespace voiceface::jobs
