#pragma once
// review build: the material of an impression test (ITU-T P.910), blinded and in
// balanced random order, as one folder:
//
//   KIT/raters/index.html           the page raters open (self-contained; their sequences
//                                   are embedded; it works from file://)
//   KIT/raters/stimuli/s001.mp4 ... the stimuli: H.264 4:2:0 8-bit + AAC, faststart, all
//                                   the same size and settings
//   KIT/experimenter/key.csv        stimulus,clip,condition,left,right,trap,expected
//   KIT/experimenter/orders.csv     rater,position,stimulus
//   KIT/experimenter/kit.json       everything `review score` reads
//   KIT/experimenter/README.md      what was built, how to run the session and score it,
//                                   the P.910 report items known so far
//
// Nothing a rater receives names a condition, a model or a clip: stimulus names are
// random, the MP4s carry no title and the same encoder tags whatever their condition,
// the page holds stimulus ids only, and every rater-side file has the same mtime. The
// kit is built in a hidden sibling folder and renamed into place when complete; an
// existing KIT is replaced only with `overwrite`.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/progress.h"
#include "jobs/look.h"

namespace voiceface::review {

struct BuildOptions {
  std::filesystem::path out;               // KIT
  std::filesystem::path clips;             // LIST.csv: audio, track
  std::vector<std::string> conditions;     // NAME=SPEC (design.h)
  std::vector<std::string> traps;          // NAME=SPEC, offset:MS[:SPEC] allowed
  std::vector<std::string> questions;      // ID=TEXT, asked after `overall` (which they may reword)
  std::string design = "acr";
  int raters = 24;
  std::uint64_t seed = 1;                  // orders, names, trap clips and the blinks
  jobs::LookSpec look;                     // `size` is one face's; its `seed` is replaced by `seed`
  jobs::OutputSpec encode;                 // crf, preset, overwrite (of KIT)
  int threads = 0;
};

struct BuildSummary {
  std::filesystem::path kit;
  std::size_t stimuli = 0, per_rater = 0, raters = 0;
  std::string serve_hint;  // the one-line http.server way in
};

BuildSummary run_review_build(const BuildOptions& options, ProgressSink& progress);

}  // namespace voiceface::review
