#pragma once
// The design of an impression test (ITU-T P.910): which stimuli there are and in which
// order each rater sees them. Pure planning, no rendering: kit.h renders what this plans.
//
//  - Conditions are "NAME=SPEC"; traps likewise, with a known right answer.
//  - acr: one stimulus per clip and condition. dcr: the same, each shown beside the
//    reference (the clip's own track, `truth`). ab: one stimulus per clip, unordered pair
//    of conditions and side (both orders are rendered); a rater sees each (clip, pair)
//    once, on the side (rater + clip + pair) % 2 gives, so that across raters every pair
//    is seen in both orders.
//  - A rater's regular stimuli are grouped in blocks of k (k = conditions, or pairs for
//    ab), each block holding every condition (pair) once; the condition at position i of
//    block b for rater r is perm[(williams[i] + r + b) % k]: a Latin square over raters,
//    so over every k consecutive raters each condition is exactly once at each position.
//    Clips are assigned at random (seeded) within that pattern and then swapped, among
//    stimuli of the same condition, until no clip comes twice in a row.
//  - Traps sit at the same positions in every rater's sequence (one in each stretch of
//    the sequence, chosen by the seed), so the regular positions are the same for all and
//    the balance holds in absolute positions too; which trap goes where varies by rater.
//  - Stimulus ids (s001, s002, ...) are given in a seeded random order: they say nothing
//    of clip or condition.
// Everything random comes from one seed through our own Fisher-Yates on mt19937_64, so
// a seed gives the same kit on every platform.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace voiceface::review {

enum class Design { acr, dcr, ab };
Design parse_design(const std::string& text);  // UsageError
const char* to_string(Design design);

// Where a face's track comes from.
struct SourceSpec {
  enum class Kind { truth, model, tracks, loudness, still };
  Kind kind = Kind::still;
  std::filesystem::path path;  // model: the .vfm (empty: the built-in model); tracks: the directory
  int offset_ms = 0;           // the audio this much later than the face (traps: offset:+300)
  std::string text;            // as written
  // A key that is the same for specs that give the same track for a clip.
  std::string key() const;
};

// "truth", "model:FILE", "model:", "tracks:DIR", "loudness", "still", and for traps also
// "offset:MS" (the built-in model's face, audio MS later; a sign is allowed) and
// "offset:MS:SPEC" (SPEC's face). UsageError starting with `option` (the option and its
// value, e.g. "--trap late=offset:soon") otherwise.
SourceSpec parse_source(const std::string& spec, const std::string& option, bool allow_offset);

struct Condition {
  std::string name;
  SourceSpec source;
};
// "NAME=SPEC"; the name is letters, digits, '-', '_', '+' and '.' (it is a CSV field and
// a report label). UsageError naming `option`.
Condition parse_condition(const std::string& text, const std::string& option, bool allow_offset);

struct Clip {
  std::string name;              // as the list writes the audio (the key's `clip`)
  std::filesystem::path audio;   // resolved against the list's directory
  std::filesystem::path track;   // empty when the list gives none
};
// The clip list: a header row with `audio` (required) and `track` columns, paths relative
// to the list. InputError naming the file (and line) when it is missing or malformed.
std::vector<Clip> read_clip_list(const std::filesystem::path& list);

struct Question {
  std::string id;    // "overall", "fit", ...: letters, digits, '_' and '-'
  std::string text;  // shown to raters
};
// The question every design asks, in this design's words.
Question overall_question(Design design);
// "ID=TEXT"; UsageError.
Question parse_question(const std::string& text);

// The answers of a design's scale, best first (acr, dcr: "5" .. "1"; ab: "left", "none",
// "right"), with the words raters see.
struct ScalePoint {
  std::string value, label;
};
const std::vector<ScalePoint>& answer_scale(Design design);

// The answer a trap is known to have: on `overall`, 1 or 2 (acr, dcr), or the side that
// does not show the trap (ab).
std::string expected_answer(Design design, const std::string& trap_side);

struct Stimulus {
  std::string id;                    // "s001"
  std::size_t clip = 0;              // index into the clips
  std::string condition;             // acr/dcr: the condition; ab: "LEFT|RIGHT"; a trap: its name
  std::string left, right;           // dcr: "reference" and the condition; ab: condition or trap names
  std::optional<std::size_t> trap;   // index into the traps
  std::string trap_side;             // ab traps: "left" or "right"
  std::size_t cell = 0;              // the balanced unit: condition (acr, dcr) or pair (ab); not for traps
  std::string expected;              // traps: expected_answer()
};

struct PlanOptions {
  Design design = Design::acr;
  std::vector<Clip> clips;
  std::vector<Condition> conditions;
  std::vector<Condition> traps;
  int raters = 24;
  std::uint64_t seed = 1;
};

struct Plan {
  PlanOptions options;
  std::vector<std::string> cells;                 // names of the balanced units, in order
  std::vector<Stimulus> stimuli;                  // sorted by id
  std::vector<std::string> rater_ids;             // r01, r02, ...
  std::vector<std::vector<std::size_t>> orders;   // per rater: indices into stimuli
  std::vector<std::size_t> trap_positions;        // positions in every sequence that hold a trap

  const Stimulus& stimulus(const std::string& id) const;
};

// Checks the options (UsageError: too few clips or conditions, duplicate names, dcr
// without a track for every clip, ab with fewer than two conditions, ...) and plans.
Plan plan_kit(const PlanOptions& options);

// The Williams design's first row for k treatments: 0, 1, k-1, 2, k-2, ...
std::vector<std::size_t> williams_row(std::size_t k);

}  // namespace voiceface::review
