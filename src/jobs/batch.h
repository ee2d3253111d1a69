#pragma once
// batch: many inputs to many face videos, in one process, trusted with a night's work.
//
//  - Inputs are audio files, directories (searched recursively: a file is an input when
//    its extension is an audio or video one or its first bytes are an audio container's;
//    hidden files and directories, our temporary files among them, are passed over) and
//    manifest CSVs (a header row; `audio` required; optional `output`, `style`, `gain`,
//    `model`, `track`; relative paths are relative to the manifest).
//  - Outputs mirror each input's path below the directory or manifest it was found
//    through (`a/b/x.wav` -> `OUT/a/b/x.mp4`, or `.mov`/`.webm` with --format); a file named directly, or a manifest row
//    whose audio lies outside the manifest's directory, gives `OUT/x.mp4`. Nothing is
//    written outside OUT: a manifest `output` that is absolute or climbs out with `..` is
//    a UsageError, and so are two inputs that would write the same output (both named),
//    all before any work starts; an output that is one of the inputs (the same file) is an
//    OutputError then too, even with `overwrite`.
//  - `--shard I/N` keeps the inputs whose output name (relative to OUT) hashes to I
//    (FNV-1a 64 through MurmurHash3's finalizer, mod N): the same partition whatever the
//    order of listing, and adding an input moves no other input between shards.
//  - A bounded pool of `jobs` workers shares one loaded model; each holds one input's
//    audio, track and frames at a time, so memory does not grow with the number of inputs.
//    The CPU budget (`threads`, 0 = the cores this process may use) is split between them
//    for prediction and encoding.
//  - An output that exists is skipped (`overwrite` redoes it); a finished output is
//    complete by construction (AtomicOutput), and the temporary files of this batch's
//    outputs that a killed run left behind are removed first.
//  - One bad input never stops the batch: it is reported with its error and the rest
//    are done. A signal (SIGINT/SIGTERM) stops it cleanly: no new input is started, the
//    ones in progress are abandoned with their temporary files, and Interrupted is thrown.
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "common/progress.h"
#include "jobs/look.h"

namespace voiceface::jobs {

struct Shard {
  int index = 0, count = 1;
  // "I/N" with 0 <= I < N; UsageError otherwise.
  static Shard parse(const std::string& text);
  bool contains(const std::string& output_name) const;
};

struct BatchOptions {
  std::vector<std::filesystem::path> inputs;
  std::filesystem::path out_dir;
  std::filesystem::path model;  // empty: the built-in model
  LookSpec look;                // an empty size: 512x512, or 1280x720 with `compare`
  OutputSpec encode;            // crf, preset and overwrite; its paths are not used
  bool contact_sheets = false;  // also OUT/.../x-sheet.png
  bool tracks = false;          // also OUT/.../x.csv, the track each video shows
  std::vector<std::string> exports;  // export format names: also OUT/.../x.rhubarb.tsv, x.arkit.json, ...
  // Non-empty: every output is a side-by-side comparison of these, "LABEL=truth" (the
  // manifest row's `track`), "LABEL=model:FILE" or "LABEL=model:" (the built-in model).
  std::vector<std::string> compare;
  int jobs = 0;     // workers; 0 = one per core
  int threads = 0;  // CPU budget for all workers together; 0 = all cores
  Shard shard;
  std::filesystem::path report;  // .csv or .jsonl; appended to when it exists
};

// One input of the plan.
struct BatchItem {
  std::filesystem::path audio;
  std::string name;               // the output relative to OUT, '/'-separated: "a/b/x.mp4" (.mov, .webm)
  VideoFormat format = VideoFormat::mp4;
  std::filesystem::path output;   // OUT / name
  std::filesystem::path track;    // manifest `track`: render it instead of predicting
  std::filesystem::path model;    // manifest `model` (empty: the batch's)
  std::string style;              // manifest `style` (empty: the batch's)
  std::vector<std::string> gains; // manifest `gain`, added after the batch's
};

// Every input the options name, in order, this shard's only, checked for collisions
// over all shards. UsageError for a bad manifest or a collision.
std::vector<BatchItem> plan_batch(const BatchOptions& options);

struct BatchSummary {
  std::size_t done = 0, skipped = 0, failed = 0;
  double audio_seconds = 0.0, wall_seconds = 0.0;
  // "18 done, 2 skipped, 2 failed, 14.2 audio min in 41.0 s"
  std::string text() const;
};

// Plans, then does every item; reports each through `progress` (item events, a "batch"
// step over the items, notes) and the report file. Throws before any work for bad
// options or an unwritable OUT (UsageError, OutputError), and Interrupted on a signal.
BatchSummary run_batch(const BatchOptions& options, ProgressSink& progress);

}  // namespace voiceface::jobs
