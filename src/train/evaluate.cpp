#include "train/evaluate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>

#include "common/error.h"
#include "features/autocorrelation.h"
#include "features/loudness.h"
#include "model/predictor.h"
#include "train/augment.h"

namespace voiceface::train {

namespace {

std::string join(const std::vector<int>& values) {
  std::string text;
  for (int v : values) text += (text.empty() ? "" : ",") + std::to_string(v);
  return text;
}

std::string cell(double v, int width, int precision) {
  char buffer[64];
  if (!std::isfinite(v)) std::snprintf(buffer, sizeof buffer, "%*s", width, "-");
  else std::snprintf(buffer, sizeof buffer, "%*.*f", width, precision, v);
  return buffer;
}

std::string csv_value(double v) {
  if (!std::isfinite(v)) return "";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

nlohmann::json finite_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// The training actors the trainer recorded in the model file.
std::vector<int> recorded_training_actors(const model::Model& model) {
  std::vector<int> actors;
  const auto data = model.info.find("data");
  if (data == model.info.end() || !data->is_object()) return actors;
  const auto train = data->find("train_actors");
  if (train == data->end() || !train->is_array()) return actors;
  for (const auto& a : *train)
    if (a.is_number_integer()) actors.push_back(a.get<int>());
  return actors;
}

}  // namespace

bool is_mouth_opening_au(const std::string& au) { return au == "AU25" || au == "AU26" || au == "AU27"; }

std::vector<float> loudness_envelope(const Take& take) {
  return features::loudness_envelope(take.signal.samples, take.features.config, take.labels.rate(), take.frames());
}

Baselines fit_baselines(const Dataset& data, const std::vector<std::size_t>& takes) {
  Baselines baselines;
  baselines.aus = data.aus;
  const AuStatistics stats = au_statistics(data, takes);
  baselines.training_mean = stats.mean;
  baselines.loudness.resize(data.aus.size());
  for (std::size_t t : takes)
    if (data.takes[t].source.actor >= 1) baselines.actors.push_back(data.takes[t].source.actor);
  std::sort(baselines.actors.begin(), baselines.actors.end());
  baselines.actors.erase(std::unique(baselines.actors.begin(), baselines.actors.end()), baselines.actors.end());

  bool any_mouth = false;
  for (const std::string& au : data.aus) any_mouth = any_mouth || is_mouth_opening_au(au);
  if (!any_mouth) return baselines;
  std::vector<std::vector<float>> envelopes;
  for (std::size_t t : takes) envelopes.push_back(loudness_envelope(data.takes[t]));
  for (std::size_t a = 0; a < data.aus.size(); ++a) {
    if (!is_mouth_opening_au(data.aus[a])) continue;
    std::vector<double> x, y;
    for (std::size_t i = 0; i < takes.size(); ++i) {
      const Take& take = data.takes[takes[i]];
      for (std::int64_t n = 0; n < take.frames(); ++n) {
        if (!take.labels.valid(n)) continue;
        x.push_back(envelopes[i][static_cast<std::size_t>(n)]);
        y.push_back(take.labels.value(n, a));
      }
    }
    baselines.loudness[a] = fit_line(x, y);
  }
  return baselines;
}

AuTrack predict_take(const model::Model& model, const Take& take, int threads, bool rest_in_pauses) {
  // The take's features were computed for some window; only the per-frame parameters must
  // match the model's, the window is cut by the predictor.
  features::AutocorrelationFrames frames = take.features;
  if (frames.config.frame_samples != model.spec.features.frame_samples ||
      frames.config.hop_samples != model.spec.features.hop_samples ||
      frames.config.coefficients != model.spec.features.coefficients)
    throw UsageError("the data's features differ from the model's (" + take.source.name() + ")");
  frames.config.window_ms = model.spec.features.window_ms;
  model::PredictOptions options;
  options.fps = take.labels.rate();
  options.threads = threads;
  options.rest_in_pauses = rest_in_pauses;
  NullProgress quiet;
  return model::predict_track(model, frames, take.frames(), options, quiet);
}

const EvaluationRow* EvaluationReport::find(const std::string& au, const std::string& predictor,
                                            const std::string& condition) const {
  const std::string wanted = !condition.empty() ? condition : conditions.empty() ? std::string("clean") : conditions.front();
  for (const EvaluationRow& row : rows)
    if (row.au == au && row.predictor == predictor && row.condition == wanted) return &row;
  return nullptr;
}

EvaluationReport evaluate(const model::Model& model, const Dataset& data, const std::vector<int>& actors,
                          ProgressSink& progress, const std::vector<int>& baseline_actors, int threads,
                          const EvaluateConditions& degraded) {
  if (actors.empty()) throw UsageError("no actors to evaluate on");
  std::vector<std::size_t> model_columns;  // the data's column of each model AU
  for (const std::string& au : model.spec.aus) {
    const auto it = std::find(data.aus.begin(), data.aus.end(), au);
    if (it == data.aus.end()) throw UsageError("the evaluation data were loaded without the model's " + au);
    model_columns.push_back(static_cast<std::size_t>(it - data.aus.begin()));
  }
  const std::vector<std::size_t> eval_takes = take_indices(data, actors, true);
  if (eval_takes.empty()) throw UsageError("no takes of actors " + join(actors) + " in the data");

  std::vector<int> fit_actors = baseline_actors;
  if (fit_actors.empty()) {
    for (int a : recorded_training_actors(model))
      if (std::find(actors.begin(), actors.end(), a) == actors.end()) fit_actors.push_back(a);
  }
  std::vector<std::size_t> fit_takes =
      fit_actors.empty() ? take_indices(data, actors, false) : take_indices(data, fit_actors, true);
  for (int a : fit_actors)
    if (std::find(actors.begin(), actors.end(), a) != actors.end())
      throw UsageError("actor " + std::to_string(a) + " is both evaluated and used to fit the baselines");
  if (fit_takes.empty()) throw UsageError("no takes to fit the baselines on (no actor besides " + join(actors) + ")");
  const Baselines baselines = fit_baselines(data, fit_takes);

  EvaluationReport report;
  report.aus = model.spec.aus;
  report.actors = actors;
  std::sort(report.actors.begin(), report.actors.end());
  report.baseline_actors = baselines.actors;
  report.takes = static_cast<std::int64_t>(eval_takes.size());

  std::vector<degrade::Condition> conditions = degraded.conditions;
  if (conditions.empty()) conditions.push_back(degrade::Condition{});
  for (const degrade::Condition& c : conditions) report.conditions.push_back(c.name());
  // Babble: the baseline actors' voices, never the evaluated ones.
  degrade::Voices babble_voices;
  for (std::size_t t : fit_takes) babble_voices.push_back(&data.takes[t].signal.samples);

  const std::size_t n_aus = model.spec.aus.size();
  progress.begin("evaluate", static_cast<long>(eval_takes.size() * conditions.size()));
  long done = 0;
  for (const degrade::Condition& condition : conditions) {
    // Per model AU, the clips of each predictor.
    std::vector<std::vector<ClipSeries>> model_clips(n_aus), mean_clips(n_aus), loudness_clips(n_aus);
    for (std::size_t t : eval_takes) {
      const Take& clean = data.takes[t];
      std::optional<Take> heard;
      if (condition.kind != degrade::Kind::clean) {
        // Seeded by the condition's name and the take: the same noise whatever the list.
        std::string key = condition.name() + "/" + clean.source.name();
        std::seed_seq sequence(key.begin(), key.end());
        std::mt19937_64 rng(static_cast<std::uint64_t>(std::mt19937_64(sequence)()) ^ degraded.degrade_seed);
        heard.emplace(degraded_take(clean, {AugmentStep{condition, 0}}, rng, babble_voices, data.features));
      }
      const Take& take = heard ? *heard : clean;
      const AuTrack predicted = predict_take(model, take, threads, degraded.rest_in_pauses);
      const std::vector<float> envelope = loudness_envelope(take);
      for (std::size_t a = 0; a < n_aus; ++a) {
        const std::size_t column = model_columns[a];
        ClipSeries ours, mean, loud;
        for (std::int64_t n = 0; n < take.frames(); ++n) {
          const float truth = take.labels.value(n, column);
          const std::uint8_t valid = take.labels.valid(n) ? 1 : 0;
          for (ClipSeries* clip : {&ours, &mean, &loud}) {
            clip->truth.push_back(truth);
            clip->valid.push_back(valid);
          }
          ours.predicted.push_back(predicted.value(n, a));
          mean.predicted.push_back(baselines.training_mean[column]);
          if (baselines.loudness[column]) {
            const LinearFit& fit = *baselines.loudness[column];
            const double v = fit.intercept + fit.slope * envelope[static_cast<std::size_t>(n)];
            loud.predicted.push_back(static_cast<float>(std::clamp(v, 0.0, 5.0)));
          }
        }
        model_clips[a].push_back(std::move(ours));
        mean_clips[a].push_back(std::move(mean));
        if (baselines.loudness[column]) loudness_clips[a].push_back(std::move(loud));
      }
      progress.advance(++done);
    }
    for (std::size_t a = 0; a < n_aus; ++a) {
      const std::string& au = model.spec.aus[a];
      const std::string name = condition.name();
      report.rows.push_back({name, au, kModelPredictor, compute_au_metrics(model_clips[a])});
      report.rows.push_back({name, au, kMeanPredictor, compute_au_metrics(mean_clips[a])});
      if (!loudness_clips[a].empty())
        report.rows.push_back({name, au, kLoudnessPredictor, compute_au_metrics(loudness_clips[a])});
    }
  }
  progress.end();
  return report;
}

EvaluationReport run_evaluation(const EvaluateOptions& options, ProgressSink& progress) {
  if (options.data.empty()) throw UsageError("no evaluation data given");
  // Check the outputs before the work.
  std::vector<PlannedOutput> planned;
  for (const std::filesystem::path& path : {options.csv_output, options.json_output})
    if (!path.empty()) planned.push_back({path, false});
  check_outputs(planned, options.overwrite ? Overwrite::allow : Overwrite::refuse);
  const model::Model model = options.model.empty() ? model::load_default_model() : model::load_model(options.model);

  const std::vector<TakeSource> all = find_takes(options.data);
  // Only the actors the evaluation needs are loaded.
  std::vector<int> fit_actors = options.baseline_actors;
  if (fit_actors.empty()) {
    for (int a : recorded_training_actors(model))
      if (std::find(options.actors.begin(), options.actors.end(), a) == options.actors.end()) fit_actors.push_back(a);
  }
  std::vector<TakeSource> needed = select_actors(all, options.actors, true);
  const std::vector<TakeSource> fit = fit_actors.empty() ? select_actors(all, options.actors, false)
                                                         : select_actors(all, fit_actors, true);
  needed.insert(needed.end(), fit.begin(), fit.end());
  if (needed.empty()) throw UsageError("the data hold no take of the actors asked for");
  const Dataset data = load_dataset(needed, model.spec.aus, model.spec.features, progress);

  EvaluationReport report =
      evaluate(model, data, options.actors, progress, fit_actors, options.threads, options.degraded);
  report.model = options.model.empty() ? std::string("built-in default") : options.model.string();
  const Overwrite overwrite = options.overwrite ? Overwrite::allow : Overwrite::refuse;
  if (!options.csv_output.empty()) write_text_file(format_csv(report), options.csv_output, overwrite);
  if (!options.json_output.empty()) write_text_file(to_json(report).dump(2) + "\n", options.json_output, overwrite);
  return report;
}

std::string format_table(const EvaluationReport& report) {
  std::int64_t frames = 0;
  if (!report.rows.empty()) frames = report.rows.front().metrics.frames;
  std::ostringstream out;
  out << "Evaluation of " << (report.model.empty() ? std::string("the model") : report.model) << " on actors "
      << join(report.actors) << " (" << report.takes << " takes, " << frames << " valid frames); baselines fitted on actors "
      << join(report.baseline_actors) << "\n";
  out << "AU scale 0-5. r, CCC: per-clip mean and pooled over all frames. vel RMSE: error of frame-to-frame change.\n";
  out << "jitter: mean |second difference| of the prediction; truth jitter is OpenFace's own.\n\n";
  char header[256];
  std::snprintf(header, sizeof header, "%-5s %-14s%7s%7s%8s%8s%9s%9s%9s%8s%8s\n", "AU", "predictor", "MAE", "RMSE",
                "r clip", "r pool", "CCC clip", "CCC pool", "vel RMSE", "jitter", "truth j");
  const bool several = report.conditions.size() > 1 || (report.conditions.size() == 1 && report.conditions[0] != "clean");
  for (const std::string& condition : report.conditions) {
    if (several) out << "Condition: " << condition << "\n";
    out << header;
    for (const EvaluationRow& row : report.rows) {
      if (row.condition != condition) continue;
      const AuMetrics& m = row.metrics;
      char name[64];
      std::snprintf(name, sizeof name, "%-5s %-14s", row.au.c_str(), row.predictor.c_str());
      out << name << cell(m.mae, 7, 3) << cell(m.rmse, 7, 3) << cell(m.pearson_clip_mean, 8, 3) << cell(m.pearson, 8, 3)
          << cell(m.ccc_clip_mean, 9, 3) << cell(m.ccc, 9, 3) << cell(m.velocity_rmse, 9, 3)
          << cell(m.jitter_predicted, 8, 3) << cell(m.jitter_truth, 8, 3) << "\n";
    }
    if (several) out << "\n";
  }
  if (report.conditions.size() > 1) {
    // The robustness at a glance: the model's pooled CCC and per-take r under each
    // condition, and the loudness baseline's CCC where there is one.
    out << "Summary: model CCC pool / r clip per condition (loudness baseline CCC pool in brackets)\n";
    char line[256];
    std::snprintf(line, sizeof line, "%-20s", "condition");
    out << line;
    for (const std::string& au : report.aus) {
      std::snprintf(line, sizeof line, "%24s", au.c_str());
      out << line;
    }
    out << "\n";
    for (const std::string& condition : report.conditions) {
      std::snprintf(line, sizeof line, "%-20s", condition.c_str());
      out << line;
      for (const std::string& au : report.aus) {
        const EvaluationRow* ours = report.find(au, kModelPredictor, condition);
        const EvaluationRow* loud = report.find(au, kLoudnessPredictor, condition);
        std::string text = cell(ours->metrics.ccc, 0, 3) + " / " + cell(ours->metrics.pearson_clip_mean, 0, 3);
        if (loud) text += " (" + cell(loud->metrics.ccc, 0, 3) + ")";
        std::snprintf(line, sizeof line, "%24s", text.c_str());
        out << line;
      }
      out << "\n";
    }
  }
  return out.str();
}

std::string format_csv(const EvaluationReport& report) {
  std::ostringstream out;
  out << "condition,au,predictor,clips,frames,mae,rmse,pearson,ccc,mae_clip_mean,rmse_clip_mean,pearson_clip_mean,"
         "ccc_clip_mean,velocity_rmse,jitter_predicted,jitter_truth\n";
  for (const EvaluationRow& row : report.rows) {
    const AuMetrics& m = row.metrics;
    out << row.condition << ',' << row.au << ',' << row.predictor << ',' << m.clips << ',' << m.frames;
    for (double v : {m.mae, m.rmse, m.pearson, m.ccc, m.mae_clip_mean, m.rmse_clip_mean, m.pearson_clip_mean,
                     m.ccc_clip_mean, m.velocity_rmse, m.jitter_predicted, m.jitter_truth})
      out << ',' << csv_value(v);
    out << '\n';
  }
  return out.str();
}

nlohmann::json to_json(const AuMetrics& m) {
  return {{"clips", m.clips},
          {"frames", m.frames},
          {"mae", finite_or_null(m.mae)},
          {"rmse", finite_or_null(m.rmse)},
          {"pearson", finite_or_null(m.pearson)},
          {"ccc", finite_or_null(m.ccc)},
          {"mae_clip_mean", finite_or_null(m.mae_clip_mean)},
          {"rmse_clip_mean", finite_or_null(m.rmse_clip_mean)},
          {"pearson_clip_mean", finite_or_null(m.pearson_clip_mean)},
          {"ccc_clip_mean", finite_or_null(m.ccc_clip_mean)},
          {"velocity_rmse", finite_or_null(m.velocity_rmse)},
          {"jitter_predicted", finite_or_null(m.jitter_predicted)},
          {"jitter_truth", finite_or_null(m.jitter_truth)}};
}

nlohmann::json to_json(const EvaluationReport& report) {
  // "aus" holds the first condition's figures (clean unless --degrade says otherwise);
  // "conditions" holds every condition's, by name.
  nlohmann::json conditions = nlohmann::json::object();
  for (const EvaluationRow& row : report.rows) conditions[row.condition]["aus"][row.au][row.predictor] = to_json(row.metrics);
  const std::string first = report.conditions.empty() ? std::string("clean") : report.conditions.front();
  return {{"model", report.model},
          {"actors", report.actors},
          {"baseline_actors", report.baseline_actors},
          {"takes", report.takes},
          {"condition_order", report.conditions},
          {"aus", conditions.contains(first) ? conditions[first]["aus"] : nlohmann::json::object()},
          {"conditions", conditions}};
}

void write_text_file(const std::string& text, const std::filesystem::path& path, Overwrite overwrite) {
  AtomicOutput out(path, overwrite);
  {
    std::ofstream file(out.temp_path(), std::ios::binary);
    file << text;
    file.flush();
    if (!file) throw OutputError(file_message(path.string(), "cannot write"));
  }
  out.commit();
}

}  // namespace voiceface::train
