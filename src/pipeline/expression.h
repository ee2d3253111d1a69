#pragma once
// The expression knobs between a track source and the face (and the exports): what
// --mouth-only, --smile-bias, --smoothing, --no-blinks and --blink-rate do to a track,
// in one place for every job. The track this makes is the one the face shows, the one
// --save-track/--track-out write, and the one the exports are made from.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/atomic_output.h"
#include "exports/exports.h"
#include "track/au_track.h"
#include "track/shape.h"

namespace voiceface {

struct Expression {
  TrackShaping shaping;              // mouth-only, smile bias, smoothing, eyes open (--no-blinks)
  std::optional<double> blink_rate;  // procedural blinks at this rate a minute, replacing the track's AU45
  std::uint64_t seed = 1;            // of the procedural blinks (--seed)

  // No knob set (the seed alone changes nothing in the track).
  bool is_default() const { return shaping.is_identity() && !blink_rate; }
  // UsageError: a knob out of range, or --blink-rate with --no-blinks or --mouth-only.
  void check() const;
};

// The track the face shows: `shaping` applied (track/shape.h), then with a blink rate
// the procedural blinks written into AU45 (render/rig.h, with_procedural_blinks).
AuTrack apply_expression(const AuTrack& track, const Expression& expression);

// What the exports are made of: the shown track, with the blinks a renderer would add
// to a track without AU45 (the default procedural schedule for `expression.seed`) written
// into AU45, so ARKit's eyeBlink and Live2D's eye curves blink as the video does.
AuTrack track_for_exports(const AuTrack& shown, const Expression& expression);

// Writes every requested export of `shown` (see track_for_exports).
void write_exports(const AuTrack& shown, const Expression& expression,
                   const std::vector<exports::ExportRequest>& requests, const exports::ExportContext& context,
                   Overwrite overwrite);

}  // namespace voiceface
