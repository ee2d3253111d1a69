#pragma once
// Rhubarb Lip Sync's mouth cues from a continuous AU track, so that every tool that
// imports Rhubarb's output (Moho, OpenToonz, Spine, After Effects and Blender scripts)
// animates a 2D mouth from voiceface unchanged. docs/track-format.md describes the
// shapes, the thresholds and the hold times.
//
// Rhubarb's shapes: A closed (P, B, M), B slightly open with clenched teeth, C open,
// D wide open, E slightly rounded, F puckered, G upper teeth on the lower lip (F, V),
// H tongue behind the upper teeth (L), X idle (pauses).
#include <cstdint>
#include <vector>

#include "track/au_track.h"

namespace voiceface::exports {

// How far open the mouth is at a frame, on the AU scale (0-5): AU26 + 0.5 x AU25 (the
// jaw drop, plus half the lips' parting), clamped to 0-5. Rhubarb's shapes and Live2D's
// ParamMouthOpenY both follow it.
float mouth_opening(const AuTrack& track, std::int64_t frame);
// How rounded the lips are (0-5): the larger of AU18 (lip pucker) and AU22 (lip
// funneler); 0 when the track has neither (OpenFace and voiceface's model never do).
float lip_rounding(const AuTrack& track, std::int64_t frame);

// Thresholds on mouth_opening() and lip_rounding().
inline constexpr float kOpeningB = 0.5f;   // below: closed (A, or X in a pause)
inline constexpr float kOpeningC = 1.2f;   // below: B
inline constexpr float kOpeningD = 2.2f;   // below: C; from here on: D
inline constexpr float kRounded = 1.5f;    // lip rounding from which E (open) or F (nearly closed)

// The shape one frame shows on its own: 'A' .. 'F' (X is given to pauses later).
char frame_shape(const AuTrack& track, std::int64_t frame);

// Times are whole centiseconds, as Rhubarb's are.
inline constexpr int kMinCueCs = 8;    // no cue shorter (Rhubarb: 7 cs per shape, 8 cs per segment)
inline constexpr int kPauseCs = 35;    // a closed mouth held longer than this is a pause: X

struct MouthCue {
  int start_cs = 0;
  int end_cs = 0;
  char shape = 'X';
  double start() const { return start_cs / 100.0; }
  double end() const { return end_cs / 100.0; }
};

// The cues for the whole track, covering [0, duration] with duration truncated to a
// whole centisecond (Rhubarb's rule; pass the audio's duration, or the track's):
//  1. each frame's shape (frame_shape), frame n starting at n / rate rounded to 1 cs;
//  2. runs of one shape become cues; a cue shorter than kMinCueCs is merged into the
//     neighbour whose mouth is closest to it (openness order A/X < B, F < C, E < D; the
//     longer neighbour on a tie), shortest first, until none is shorter (or one is left);
//  3. a closed cue (A) longer than kPauseCs, or at the very start or end, becomes X.
// Consecutive cues never share a shape. A duration under 1 cs gives one empty X cue.
std::vector<MouthCue> mouth_cues(const AuTrack& track, double duration_seconds);

}  // namespace voiceface::exports
