#pragma once
// Evaluation of a model on held-out actors, per AU on OpenFace's 0-5 scale (metrics.h),
// side by side with two baselines fitted on the training actors:
//  - "training mean": predicts every AU's mean over the training actors' valid frames,
//    a constant (its correlations are undefined; its CCC is 0);
//  - "rms loudness" (mouth-opening AUs only: AU25, AU26, AU27): the audio's RMS envelope,
//    mapped to the AU by a least-squares line on the training actors, clamped to 0-5.
//    This is what loudness-driven lip sync (Live2D's) does. The envelope at a label frame
//    is the RMS of the 16 kHz signal over one frame period centred on the frame's time,
//    after the same per-utterance volume normalization the network's features get
//    (features::volume_normalization_gain), so takes recorded at different levels agree.
// The model's predictions come from model::predict_track (the product's inference path)
// at the label track's frame rate, so frame n of both is at the same time.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/atomic_output.h"
#include "common/progress.h"
#include "degrade/degrade.h"
#include "track/au_track.h"
#include "train/dataset.h"
#include "train/metrics.h"

namespace voiceface::model {
struct Model;
}

namespace voiceface::train {

inline constexpr const char* kModelPredictor = "model";
inline constexpr const char* kMeanPredictor = "training mean";
inline constexpr const char* kLoudnessPredictor = "rms loudness";

// AU25 (lips part), AU26 (jaw drop), AU27 (mouth stretch): the AUs loudness can drive.
bool is_mouth_opening_au(const std::string& au);

// The RMS envelope of a take at each of its label frames (see above).
std::vector<float> loudness_envelope(const Take& take);

struct Baselines {
  std::vector<std::string> aus;
  std::vector<float> training_mean;             // per AU
  std::vector<std::optional<LinearFit>> loudness;  // per AU; set for mouth-opening AUs
  std::vector<int> actors;                      // the actors they were fitted on
};
// Fits both baselines on the valid frames of `takes`.
Baselines fit_baselines(const Dataset& data, const std::vector<std::size_t>& takes);

// The model's prediction for every label frame of a take, at the label track's rate,
// clamped to 0-5 (model::predict_track on the take's precomputed features).
// `rest_in_pauses`: model::PredictOptions's, on as in the product.
AuTrack predict_take(const model::Model& model, const Take& take, int threads = 0, bool rest_in_pauses = true);

struct EvaluationRow {
  std::string condition = "clean";  // what the evaluated audio went through (degrade/degrade.h)
  std::string au;
  std::string predictor;  // kModelPredictor, kMeanPredictor, kLoudnessPredictor
  AuMetrics metrics;
};

struct EvaluationReport {
  std::string model;                   // what was evaluated (a path, or "built-in default")
  std::vector<std::string> aus;
  std::vector<int> actors;             // evaluated on
  std::vector<int> baseline_actors;    // baselines fitted on
  std::int64_t takes = 0;
  std::vector<std::string> conditions; // in the order asked for
  std::vector<EvaluationRow> rows;     // per condition, per AU: model, training mean, (rms loudness)

  // The row of an AU and predictor under `condition` (empty: the first condition).
  const EvaluationRow* find(const std::string& au, const std::string& predictor, const std::string& condition = "") const;
};

// Evaluates the model on the takes of `actors` in `data` (which must hold the model's
// AUs), the baselines fitted on `baseline_actors`' takes (empty: the model's recorded
// training actors that `data` holds, else every actor of `data` not evaluated on).
// UsageError when no take of `actors` is in the data, the baseline actors overlap them, or
// the data lack one of the model's AUs. Progress: "evaluate", one unit per take and condition.
//
// Under each of `conditions` (empty: clean only) the evaluated takes' audio is degraded
// (degrade/degrade.h; babble from the baseline actors' takes, so never the evaluated
// voices), and the model and the loudness baseline hear the degraded audio; the labels
// and the baselines' fits stay those of the clean takes. The noise of a condition on a take
// depends on `degrade_seed`, the condition's name and the take, not on the list's order.
struct EvaluateConditions {
  std::vector<degrade::Condition> conditions;
  std::uint64_t degrade_seed = 1;
  // The predictor's mouth rest in the pauses (model/predictor.h), on as `predict` has it;
  // off (`evaluate --no-rest`) measures the network's own output.
  bool rest_in_pauses = true;
};
EvaluationReport evaluate(const model::Model& model, const Dataset& data, const std::vector<int>& actors,
                          ProgressSink& progress, const std::vector<int>& baseline_actors = {}, int threads = 0,
                          const EvaluateConditions& degraded = {});

// What `voiceface evaluate` needs in one call.
struct EvaluateOptions {
  std::filesystem::path model;         // empty = the built-in default model
  std::filesystem::path data;          // RAVDESS-layout directory or manifest CSV
  std::vector<int> actors{17, 18, 19, 20};
  std::vector<int> baseline_actors;    // see evaluate()
  EvaluateConditions degraded;         // --degrade (empty: clean only)
  std::filesystem::path csv_output;    // optional
  std::filesystem::path json_output;   // optional
  bool overwrite = false;
  int threads = 0;
};
// Loads the model and the data (the evaluated and the baseline actors only), evaluates,
// and writes the CSV / JSON outputs asked for.
EvaluationReport run_evaluation(const EvaluateOptions& options, ProgressSink& progress);

// A table for people: one line per AU and predictor, a block per condition, and with
// several conditions a summary of the model's figures under each.
std::string format_table(const EvaluationReport& report);
// One header line, then one row per EvaluationRow: condition,au,predictor,clips,frames,mae,rmse,
// pearson,ccc,mae_clip_mean,rmse_clip_mean,pearson_clip_mean,ccc_clip_mean,velocity_rmse,
// jitter_predicted,jitter_truth (undefined values empty).
std::string format_csv(const EvaluationReport& report);
nlohmann::json to_json(const EvaluationReport& report);
nlohmann::json to_json(const AuMetrics& metrics);  // undefined values null
void write_text_file(const std::string& text, const std::filesystem::path& path, Overwrite overwrite);

}  // namespace voiceface::train
