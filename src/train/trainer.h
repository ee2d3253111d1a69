#pragma once
// Training a network on speech audio and OpenFace AU tracks (Omichi et al. 2020 / Karras
// et al. 2017): position + motion loss on minibatches of consecutive-frame pairs, Adam,
// split by actor, seeded, the best epoch by validation loss kept as a model file.
//
// Units in the log and the model file:
//  - position / motion: the paper's terms (losses.h) in NORMALIZED AU units, the space the
//    network predicts in ((AU - training mean) / training stddev), averaged per frame (P)
//    and per consecutive-frame pair (M), WITHOUT the running-average normalization (that is
//    an optimization device whose scale drifts during training, so it is not comparable
//    across epochs or architectures).
//  - position_au / motion_au: the same terms on OpenFace's 0-5 scale.
//  - Training columns are averages over the epoch's minibatches (the network changes while
//    they are taken); validation columns are computed after the epoch on every valid frame
//    (P) and every valid consecutive pair (M) of the validation actors.
//  - score: the checkpoint criterion, val_position / P0 + val_motion / M0, where P0 and M0
//    are the terms of the training-mean predictor (a constant: position = the validation
//    targets' spread, motion = their frame-to-frame motion) on the same validation frames.
//    Each term is measured against doing nothing, so they weigh equally, as Karras's
//    running-average normalization makes them weigh equally in training. Lower is better;
//    1 + 1 = 2 is the constant predictor. Without validation actors the training terms
//    take their place.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/progress.h"
#include "model/model_spec.h"
#include "train/augment.h"
#include "train/dataset.h"

namespace voiceface::train {

struct EpochRecord {
  int epoch = 0;  // 1-based
  double train_position = 0, train_motion = 0, train_position_au = 0, train_motion_au = 0;
  double val_position = 0, val_motion = 0, val_position_au = 0, val_motion_au = 0;
  double score = 0;
  double seconds = 0;  // wall time of the epoch: training and validation
  bool best = false;   // the checkpoint kept so far
};

struct TrainOptions {
  std::filesystem::path data;            // RAVDESS-layout directory or manifest CSV (dataset.h)
  model::Architecture arch = model::Architecture::cnn_lstm;
  int window_ms = 520;                   // 520 or 1040
  std::vector<std::string> aus{"AU06", "AU12", "AU25", "AU26"};
  int epochs = 30;                       // total; a resumed run continues up to this many
  int batch = 32;                        // consecutive-frame pairs per minibatch (64 windows)
  int batch_takes = 4;                   // sequence networks: whole takes per minibatch (an
                                         // epoch visits every training take once)
  std::vector<int> val_actors{17, 18, 19, 20};
  std::vector<int> train_actors;         // empty = every actor not in val_actors (and unknown ones)
  double learning_rate = 1e-3;           // Adam (defaults otherwise: betas 0.9/0.999, eps 1e-8)
  std::uint64_t seed = 1;                // network initialization (torch) and shuffling (mt19937)
  int threads = 0;                       // at::set_num_threads; 0 = all cores
  std::filesystem::path output;          // best model (model file, ".vfm")
  std::filesystem::path log_csv;         // per-epoch log; empty = none
  // The latest epoch's state, for resuming: a model file plus "<checkpoint>.adam" with the
  // optimizer. Empty = "<output stem>.last<ext>" beside the output.
  std::filesystem::path checkpoint;
  std::filesystem::path resume;          // continue from this checkpoint (or any model file)
  bool overwrite = false;                // replace existing output / log / checkpoint files
  int max_batches_per_epoch = 0;         // 0 = every pair each epoch (tests use a few)
  double clip_grad_norm = 0;             // 0 = off (the paper does not clip)
  AugmentRecipe augment;                 // none by default (the paper trains on clean takes)
  std::string command_line;              // recorded in the model file
  std::string commit;                    // recorded in the model file; empty = read from the .git
                                         // of the working directory, else of the program's
  // Called after each epoch with its record, e.g. to print a line; may be empty.
  std::function<void(const EpochRecord&)> on_epoch;
};

// A training step allocates and frees the same few large buffers every time (an LSTM's
// gates for a minibatch are 33 MB at 1040 ms). glibc serves blocks over its mmap threshold
// (32 MB at most, however it adapts) with fresh mappings, so each step paid for mapping,
// zeroing and unmapping them again: 12 to 16% of the CPU time, in the kernel
// (docs/performance.md, "Training"). This keeps blocks up to 512 MB in the heap, reused from
// step to step (process-wide: mallopt). train_model calls it; so does the training benchmark.
void keep_large_blocks_in_the_heap();

struct TrainResult {
  std::vector<EpochRecord> epochs;  // all epochs, resumed ones included
  int best_epoch = 0;
  double best_score = 0;
  std::filesystem::path model_path, checkpoint_path;
  nlohmann::json data_summary;
  double seconds_per_epoch = 0;  // mean over the epochs this run trained
  bool optimizer_restored = false;  // on resume: whether Adam's state was found and loaded
};

// Trains, writing the best model to options.output (model::save_model), the latest state
// to the checkpoint, and the log CSV after every epoch. Throws UsageError for bad options
// (no training takes, no validation takes for the given actors, a resume file whose
// architecture, window or AUs differ), InputError for unreadable data, OutputError when an
// output exists and overwrite is off or cannot be written. Progress: "load data", then one
// step per epoch ("epoch 3/30", one unit per minibatch).
TrainResult train_model(const TrainOptions& options, ProgressSink& progress);
// The same on data already loaded (options.data is then only recorded): lets tests and
// tools train several networks on one load. The data's AUs must equal options.aus.
TrainResult train_model(const TrainOptions& options, const Dataset& data, ProgressSink& progress);

// "<dir>/<stem>.last<ext>".
std::filesystem::path default_checkpoint_path(const std::filesystem::path& output);

// The commit checked out in the git work tree containing `start` (walking up to its .git),
// read from the files (no git process); empty when there is none.
std::string find_git_commit(const std::filesystem::path& start);

// The log CSV's header and one row, as train_model writes them.
std::string epoch_csv_header();
std::string epoch_csv_row(const EpochRecord& record);

// The licence note stored in every model trained on RAVDESS.
extern const char* const kRavdessLicenceNote;

}  // namespace voiceface::train
