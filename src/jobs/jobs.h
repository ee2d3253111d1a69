#pragma once
// The product's jobs: what each voiceface command does, as a library. Every command line
// (and any other program) is a client of these functions; the CLI only maps arguments
// onto the options structs and exceptions onto exit codes.
//
// Each run function owns, in this order: reading and checking its options (UsageError),
// checking every output before any long work (check_outputs), the work itself with its
// progress events, and writing each output through a temporary file renamed into place.
// It returns the path of the main thing it wrote, for the "done" line.
//
// Jobs that draw or write a track run it through the expression knobs first (LookSpec's
// ExpressionSpec: pipeline/expression.h): the face, --save-track and the exports all show
// that track. When a knob is set, the job also records its settings beside its main
// output (run_record.h), so the render can be reproduced.
//
// Failures are exceptions (common/error.h): UsageError, InputError, OutputError, and
// Interrupted (common/interrupt.h) when a signal stopped the work. batch.h's run_batch
// reports per-input failures in its summary instead.
#include <filesystem>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

#include "check/sync_report.h"
#include "common/progress.h"
#include "jobs/look.h"

namespace voiceface::jobs {

// render: an AU track file (OpenFace CSV) and its audio to a face video.
struct RenderOptions {
  std::filesystem::path track, audio;
  LookSpec look;
  OutputSpec outputs;
  std::vector<std::string> exports;  // "FORMAT:FILE" (exports/exports.h): of the track the face shows
  int threads = 0;  // 0 = all cores
};
std::string run_render(const RenderOptions& options, ProgressSink& progress);

// compare: several tracks' faces side by side over their AU curves.
struct CompareOptions {
  std::filesystem::path audio;
  std::vector<std::string> tracks;  // "LABEL=FILE.csv"
  std::vector<std::string> models;  // "LABEL=MODEL.vfm"; "LABEL=" is the built-in model
  LookSpec look;
  OutputSpec outputs;
  int threads = 0;
};
std::string run_compare(const CompareOptions& options, ProgressSink& progress);

// predict: the AU track a model hears in the audio, as OpenFace CSV.
struct PredictOptions {
  std::filesystem::path audio;
  std::filesystem::path output;  // "-" writes to `data_out`
  std::filesystem::path model;   // empty: the built-in model
  std::string fps = "30";
  ExpressionSpec expression;         // applied to the track written
  std::uint64_t seed = 1;            // of the blinks written into the exports (and a --blink-rate)
  std::vector<std::string> exports;  // "FORMAT:FILE"
  bool overwrite = false;
  int threads = 0;
};
std::string run_predict(const PredictOptions& options, ProgressSink& progress, std::ostream& data_out);

// make: speech to a face video (predict + render) for one input. Several inputs or an
// output directory are a batch (batch.h).
struct MakeOptions {
  std::filesystem::path input;
  std::filesystem::path model;       // empty: the built-in model
  std::filesystem::path save_track;  // also write the predicted track here
  LookSpec look;
  OutputSpec outputs;
  std::vector<std::string> exports;  // "FORMAT:FILE"
  int threads = 0;
};
std::string run_make(const MakeOptions& options, ProgressSink& progress);

// check: the sync report of a track against its audio (check/sync_report.h): the lag at
// which the mouth best follows the loudness, the mouth open in silence and in speech, the
// duration difference. The track is read as render reads it (gaps bridged) but kept at
// its own rate and length, since its length is one of the things checked. Writes nothing.
struct CheckOptions {
  std::filesystem::path audio, track;
};
check::SyncReport run_check(const CheckOptions& options, ProgressSink& progress);

// rig-sheet: the face at the rig's extremes, one PNG.
struct RigSheetOptions {
  LookSpec look;
  std::filesystem::path output;
  int tile = 256;
  bool overwrite = false;
};
std::string run_rig_sheet(const RigSheetOptions& options);

}  // namespace voiceface::jobs
