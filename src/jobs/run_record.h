#pragma once
// The record a job leaves beside its main output when an expression knob was set
// (NAME.voiceface.json): the inputs, the look, the knobs and the command line that makes
// the same output again, so a render can be reproduced from the file alone. Without a
// knob the command's defaults say it all, and no record is written.
#include <filesystem>
#include <string>
#include <vector>

#include "common/atomic_output.h"
#include "jobs/look.h"

namespace voiceface::jobs {

struct RunRecord {
  std::string command;                // "render", "make", "predict"; a batch records "make" per input
  std::filesystem::path audio;
  std::filesystem::path track;        // render: the AU track file (else empty)
  std::filesystem::path model;        // make/predict: the model file; empty: the built-in model
  LookSpec look;                      // predict: only fps, seed and the expression count
  OutputSpec outputs;                 // -o, --png-dir, --contact-sheet, --format (render, make)
  std::filesystem::path track_file;   // make: --save-track; predict: -o
  std::vector<std::string> exports;   // "FORMAT:FILE"
};

// x.mp4 -> x.voiceface.json, frames/ -> frames.voiceface.json, track.csv -> track.voiceface.json
std::filesystem::path record_path_for(const std::filesystem::path& main_output);

// The voiceface arguments that make the same outputs again (the program name not
// included; add --overwrite, or change the outputs, to run them where they exist).
std::vector<std::string> reproducing_arguments(const RunRecord& record);

// Writes the record as JSON through AtomicOutput.
void write_run_record(const RunRecord& record, const std::filesystem::path& path, Overwrite overwrite);

}  // namespace voiceface::jobs
