#include "review/kit.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "audio/decode.h"
#include "common/csv.h"
#include "common/error.h"
#include "common/interrupt.h"
#include "pipeline/render_job.h"
#include "pipeline/track_source.h"
#include "review/design.h"
#include "review/kit_readme.h"
#include "review/page.h"
#include "review/pair_renderer.h"
#include "review/sources.h"
#include "review/staged_directory.h"
#include "track/retime.h"

namespace voiceface::review {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

bool needs_track(const SourceSpec& source) { return source.kind == SourceSpec::Kind::truth; }

fs::path track_in_dir(const SourceSpec& source, const Clip& clip) {
  return source.path / (clip.audio.stem().string() + ".csv");
}

// Every input is checked before any rendering: a missing track or model fails at once.
void check_inputs(const PlanOptions& plan, const fs::path& list) {
  std::vector<const Condition*> all;
  for (const auto& c : plan.conditions) all.push_back(&c);
  for (const auto& c : plan.traps) all.push_back(&c);
  std::error_code ec;
  for (std::size_t i = 0; i < plan.clips.size(); ++i) {
    const Clip& clip = plan.clips[i];
    if (!fs::is_regular_file(clip.audio, ec))
      throw InputError(file_message(list.string(), clip.name + ": no such audio file (" + clip.audio.string() + ")"));
    const bool wants_track = plan.design == Design::dcr ||
                             std::any_of(all.begin(), all.end(), [](const Condition* c) { return needs_track(c->source); });
    if (wants_track && clip.track.empty())
      throw InputError(file_message(list.string(), clip.name + ": no 'track' (" +
                                                       (plan.design == Design::dcr ? std::string("the dcr reference")
                                                                                   : std::string("condition truth")) +
                                                       " shows the clip's own OpenFace track)"));
    if (!clip.track.empty() && !fs::is_regular_file(clip.track, ec))
      throw InputError(file_message(list.string(), clip.name + ": no such track file (" + clip.track.string() + ")"));
    for (const Condition* c : all) {
      if (c->source.kind != SourceSpec::Kind::tracks) continue;
      const fs::path csv = track_in_dir(c->source, clip);
      if (!fs::is_regular_file(csv, ec))
        throw InputError(file_message(csv.string(), "no such track: condition " + c->name + " (" + c->source.text +
                                                        ") needs one for " + clip.name));
    }
  }
  std::set<std::string> stems;
  for (const Clip& clip : plan.clips)
    if (!stems.insert(clip.audio.stem().string()).second &&
        std::any_of(all.begin(), all.end(), [](const Condition* c) { return c->source.kind == SourceSpec::Kind::tracks; }))
      throw InputError(file_message(list.string(), "two clips are named " + clip.audio.stem().string() +
                                                       ": tracks:DIR finds a clip's CSV by its name"));
}

// The tracks of one clip, each made once however many stimuli show it.
class ClipFaces {
public:
  // `sound` is `audio` as a source; both must outlive this.
  ClipFaces(const Clip& clip, const AudioClip& audio, const ClipSource& sound, FrameRate rate, std::int64_t frames,
            std::map<fs::path, std::shared_ptr<const model::Model>>& models, int threads)
      : clip_(clip), audio_(audio), sound_(sound), rate_(rate), frames_(frames), models_(models), threads_(threads) {}

  const AuTrack& track(const SourceSpec& source, ProgressSink& progress) {
    const std::string key = source.key();
    if (auto it = cache_.find(key); it != cache_.end()) return it->second;
    AuTrack made;
    if (source.offset_ms != 0) {
      SourceSpec base = source;
      base.offset_ms = 0;
      made = shift_track(track(base, progress), source.offset_ms);
    } else {
      switch (source.kind) {
        case SourceSpec::Kind::truth:
          made = CsvTrackSource("truth", clip_.track).track_for(sound_, rate_, frames_, progress);
          break;
        case SourceSpec::Kind::tracks:
          made = CsvTrackSource("tracks", track_in_dir(source, clip_)).track_for(sound_, rate_, frames_, progress);
          break;
        case SourceSpec::Kind::model:
          made = ModelTrackSource("model", models_.at(source.path), threads_).track_for(sound_, rate_, frames_, progress);
          break;
        case SourceSpec::Kind::loudness: made = loudness_track(audio_, rate_, frames_); break;
        case SourceSpec::Kind::still: made = still_track(rate_, frames_); break;
      }
      made = select_aus(made, shown_aus(), MissingAu::zero);
    }
    return cache_.emplace(key, std::move(made)).first->second;
  }

private:
  const Clip& clip_;
  const AudioClip& audio_;
  const ClipSource& sound_;
  FrameRate rate_;
  std::int64_t frames_;
  std::map<fs::path, std::shared_ptr<const model::Model>>& models_;
  int threads_;
  std::map<std::string, AuTrack> cache_;
};

std::string fnv_hex(const std::string& text) {
  std::uint64_t hash = 1469598103934665603ull;
  for (const unsigned char c : text) {
    hash ^= c;
    hash *= 1099511628211ull;
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  return hex;
}

std::string key_csv(const Plan& plan) {
  std::string text = "stimulus,clip,condition,left,right,trap,expected\n";
  for (const Stimulus& s : plan.stimuli)
    text += s.id + "," + csv_field(plan.options.clips[s.clip].name) + "," + csv_field(s.condition) + "," + s.left + "," +
            s.right + "," + (s.trap ? "yes" : "") + "," + s.expected + "\n";
  return text;
}

std::string orders_csv(const Plan& plan) {
  std::string text = "rater,position,stimulus\n";
  for (std::size_t r = 0; r < plan.orders.size(); ++r)
    for (std::size_t p = 0; p < plan.orders[r].size(); ++p)
      text += plan.rater_ids[r] + "," + std::to_string(p + 1) + "," + plan.stimuli[plan.orders[r][p]].id + "\n";
  return text;
}

}  // namespace

BuildSummary run_review_build(const BuildOptions& options, ProgressSink& progress) {
  // ---- options and inputs, all checked before any work
  if (options.out.empty()) throw UsageError("review build needs --out KIT");
  if (options.clips.empty()) throw UsageError("review build needs --clips LIST.csv");
  PlanOptions plan_options;
  plan_options.design = parse_design(options.design);
  for (const auto& c : options.conditions) plan_options.conditions.push_back(parse_condition(c, "--condition", false));
  for (const auto& t : options.traps) plan_options.traps.push_back(parse_condition(t, "--trap", true));
  plan_options.raters = options.raters;
  plan_options.seed = options.seed;
  std::vector<Question> questions{overall_question(plan_options.design)};
  for (const auto& text : options.questions) {
    const Question q = parse_question(text);
    auto same = std::find_if(questions.begin(), questions.end(), [&](const Question& x) { return x.id == q.id; });
    if (same == questions.begin()) same->text = q.text;  // rewording `overall`
    else if (same != questions.end()) throw UsageError("--question " + q.id + " is given twice");
    else questions.push_back(q);
  }
  const cv::Size tile = jobs::parse_size(options.look.size);
  const FrameRate rate = FrameRate::parse(options.look.fps);
  jobs::LookSpec look_spec = options.look;
  look_spec.seed = options.seed;
  const FaceLook look = jobs::make_look(look_spec);
  jobs::OutputSpec encode = options.encode;
  encode.video = "probe.mp4";
  OutputOptions outputs = jobs::make_outputs(encode, options.threads);  // checks crf and preset
  const Design design = plan_options.design;
  const cv::Size frame = design == Design::acr ? tile : PairRenderer::frame_size(tile, design == Design::dcr);
  if (design != Design::acr && frame.width > 7680)
    throw UsageError("--size " + options.look.size + ": two faces side by side would be wider than 7680");

  const Overwrite overwrite = options.encode.overwrite ? Overwrite::allow : Overwrite::refuse;
  check_folder_output(options.out, overwrite);
  plan_options.clips = read_clip_list(options.clips);
  check_inputs(plan_options, options.clips);
  std::map<fs::path, std::shared_ptr<const model::Model>> models;
  for (const auto& list : {&plan_options.conditions, &plan_options.traps})
    for (const Condition& c : *list)
      if (c.source.kind == SourceSpec::Kind::model && !models.count(c.source.path))
        models[c.source.path] = load_model_or_default(c.source.path);
  const Plan plan = plan_kit(plan_options);

  // ---- the stimuli
  StagedDirectory kit(options.out, overwrite);
  const fs::path raters_dir = kit.path() / "raters", stimuli_dir = raters_dir / "stimuli",
                 experimenter_dir = kit.path() / "experimenter";
  for (const fs::path& dir : {raters_dir, stimuli_dir, experimenter_dir}) {
    std::error_code ec;
    fs::create_directory(dir, ec);
    if (ec) throw OutputError(file_message(options.out.string(), "cannot create " + dir.filename().string() + ": " + ec.message()));
  }
  std::map<std::string, const SourceSpec*> source_of;
  for (const auto& list : {&plan_options.conditions, &plan_options.traps})
    for (const Condition& c : *list) source_of[c.name] = &c.source;
  const SourceSpec reference = parse_source("truth", "reference", false);
  source_of["reference"] = &reference;

  std::vector<double> clip_seconds(plan.options.clips.size(), 0.0);
  progress.begin("review build", static_cast<long>(plan.stimuli.size()));
  long done = 0;
  for (std::size_t c = 0; c < plan.options.clips.size(); ++c) {
    const Clip& clip = plan.options.clips[c];
    const AudioClip audio = decode_audio(clip.audio);
    const ClipSource sound(audio);
    clip_seconds[c] = audio.duration_seconds();
    const std::int64_t frames = rate.frames_covering(audio.duration_seconds());
    ClipFaces faces(clip, audio, sound, rate, frames, models, options.threads);
    for (const Stimulus& s : plan.stimuli) {
      if (s.clip != c) continue;
      throw_if_interrupted();
      const auto item = progress.for_item(s.id);
      outputs.video = stimuli_dir / (s.id + ".mp4");
      outputs.overwrite = Overwrite::allow;
      try {
        if (design == Design::acr) {
          render_face_video(sound, faces.track(*source_of.at(s.condition), *item), tile, look, outputs, *item);
        } else {
          const AuTrack& left = faces.track(*source_of.at(s.left), *item);
          const AuTrack& right = faces.track(*source_of.at(s.right), *item);
          PairRenderer pair(tile, look, design == Design::dcr ? "reference" : "");
          write_outputs(sound, rate, frames, pair.size(),
                        [&](std::int64_t n) -> const cv::Mat& { return pair.render(left, right, n); }, outputs, *item);
        }
      } catch (const InputError&) {
        std::throw_with_nested(InputError(file_message(clip.audio.string(), "cannot make stimulus " + s.id + " (" + s.condition + ")")));
      }
      progress.advance(++done);
    }
  }
  progress.end();

  // ---- the page and the experimenter's files
  json orders = json::object();
  for (std::size_t r = 0; r < plan.orders.size(); ++r) {
    json ids = json::array();
    for (std::size_t i : plan.orders[r]) ids.push_back(plan.stimuli[i].id);
    orders[plan.rater_ids[r]] = ids;
  }
  const std::string kit_id = fnv_hex(orders.dump() + to_string(design));
  json question_list = json::array();
  for (const Question& q : questions) question_list.push_back({{"id", q.id}, {"text", q.text}});

  PageContent page;
  page.kit_id = kit_id;
  page.design = design;
  page.questions = questions;
  page.orders = orders;
  page.frame = frame;
  write_file(raters_dir / "index.html", rater_page(page), options.out / "raters" / "index.html");

  json manifest;
  manifest["format"] = "voiceface review kit";
  manifest["version"] = 1;
  manifest["kit_id"] = kit_id;
  manifest["design"] = to_string(design);
  manifest["seed"] = options.seed;
  manifest["questions"] = question_list;
  manifest["conditions"] = json::array();
  for (const Condition& c : plan_options.conditions) manifest["conditions"].push_back({{"name", c.name}, {"spec", c.source.text}});
  manifest["traps"] = json::array();
  for (const Stimulus& s : plan.stimuli)
    if (s.trap)
      manifest["traps"].push_back({{"name", s.condition}, {"spec", plan_options.traps[*s.trap].source.text},
                                   {"stimulus", s.id}, {"clip", plan.options.clips[s.clip].name}, {"expected", s.expected}});
  manifest["clips"] = json::array();
  for (std::size_t c = 0; c < plan.options.clips.size(); ++c)
    manifest["clips"].push_back({{"name", plan.options.clips[c].name}, {"seconds", clip_seconds[c]}});
  manifest["cells"] = plan.cells;
  manifest["orders"] = orders;
  manifest["trap_positions"] = plan.trap_positions;
  manifest["settings"] = {{"face_size", options.look.size},
                          {"frame_size", std::to_string(frame.width) + "x" + std::to_string(frame.height)},
                          {"fps", rate.to_string()},
                          {"style", options.look.style},
                          {"gains", options.look.gains},
                          {"background", options.look.background},
                          {"crf", options.encode.crf},
                          {"preset", options.encode.preset}};
  write_file(experimenter_dir / "kit.json", manifest.dump(2) + "\n", options.out / "experimenter" / "kit.json");
  write_file(experimenter_dir / "key.csv", key_csv(plan), options.out / "experimenter" / "key.csv");
  write_file(experimenter_dir / "orders.csv", orders_csv(plan), options.out / "experimenter" / "orders.csv");

  BuildSummary summary;
  summary.kit = options.out;
  summary.stimuli = plan.stimuli.size();
  summary.raters = plan.rater_ids.size();
  summary.per_rater = plan.orders.empty() ? 0 : plan.orders.front().size();
  summary.serve_hint = "python3 -m http.server 8000 --bind 127.0.0.1 --directory " + (options.out / "raters").string() +
                       "  # then open http://127.0.0.1:8000/";
  ReadmeFacts facts{plan, questions, clip_seconds, manifest["settings"], summary.serve_hint};
  write_file(experimenter_dir / "README.md", kit_readme(facts), options.out / "experimenter" / "README.md");

  // Every file a rater gets has one modification time, so that sorting by date groups
  // nothing by the order in which the stimuli were rendered.
  const auto stamp = fs::file_time_type::clock::now();
  std::error_code ec;
  for (const auto& entry : fs::recursive_directory_iterator(raters_dir, ec)) fs::last_write_time(entry.path(), stamp, ec);
  fs::last_write_time(raters_dir, stamp, ec);
  kit.commit();
  return summary;
}

}  // namespace voiceface::review
