#include "exports/mouth_cues.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>
#include <tuple>

#include "exports/intensity.h"

namespace voiceface::exports {

namespace {

// How open each shape's mouth is, for choosing which neighbour absorbs a short cue.
int openness(char shape) {
  switch (shape) {
    case 'B': case 'F': return 1;
    case 'C': case 'E': return 2;
    case 'D': return 3;
    default: return 0;  // A, X
  }
}

int centiseconds(double seconds) { return static_cast<int>(std::lround(seconds * 100.0)); }

}  // namespace

float mouth_opening(const AuTrack& track, std::int64_t frame) {
  return std::min(5.0f, intensity(track, frame, "AU26") + 0.5f * intensity(track, frame, "AU25"));
}

float lip_rounding(const AuTrack& track, std::int64_t frame) {
  return std::max(intensity(track, frame, "AU18"), intensity(track, frame, "AU22"));
}

char frame_shape(const AuTrack& track, std::int64_t frame) {
  const float open = mouth_opening(track, frame);
  if (open >= kOpeningD) return 'D';
  if (lip_rounding(track, frame) >= kRounded) return open < kOpeningC ? 'F' : 'E';
  if (open >= kOpeningC) return 'C';
  if (open >= kOpeningB) return 'B';
  return 'A';
}

std::vector<MouthCue> mouth_cues(const AuTrack& track, double duration_seconds) {
  const int end = std::max(0, static_cast<int>(std::floor(duration_seconds * 100.0 + 1e-9)));
  if (end == 0) return {MouthCue{0, 0, 'X'}};

  // 1-2. Runs of one shape, frame starts rounded to centiseconds.
  std::vector<MouthCue> runs;
  for (std::int64_t f = 0; f < track.frames(); ++f) {
    const int start = centiseconds(track.rate().time_of(f));
    if (start >= end) break;
    const char shape = frame_shape(track, f);
    if (!runs.empty() && runs.back().shape == shape) continue;
    if (!runs.empty() && runs.back().start_cs == start) {  // a frame shorter than 1 cs
      runs.back().shape = shape;
      continue;
    }
    if (!runs.empty()) runs.back().end_cs = start;
    runs.push_back({start, end, shape});
  }
  if (runs.empty()) return {MouthCue{0, end, 'X'}};
  runs.front().start_cs = 0;
  runs.back().end_cs = end;

  // Merge short cues, shortest first, through an index-linked list and an ordered set.
  const int n = static_cast<int>(runs.size());
  std::vector<int> prev(n), next(n);
  std::vector<bool> removed(static_cast<std::size_t>(n), false);
  for (int i = 0; i < n; ++i) {
    prev[i] = i - 1;
    next[i] = i + 1 < n ? i + 1 : -1;
  }
  const auto length = [&](int i) { return runs[i].end_cs - runs[i].start_cs; };
  std::set<std::tuple<int, int, int>> by_length;  // (length, start, index)
  for (int i = 0; i < n; ++i) by_length.insert({length(i), runs[i].start_cs, i});
  int alive = n;
  const auto unlink = [&](int i) {
    if (prev[i] >= 0) next[prev[i]] = next[i];
    if (next[i] >= 0) prev[next[i]] = prev[i];
    by_length.erase({length(i), runs[i].start_cs, i});
    removed[static_cast<std::size_t>(i)] = true;
    --alive;
  };
  // `into` takes over `from`'s time (they are neighbours).
  const auto absorb = [&](int into, int from) {
    by_length.erase({length(into), runs[into].start_cs, into});
    const int start = std::min(runs[into].start_cs, runs[from].start_cs);
    const int stop = std::max(runs[into].end_cs, runs[from].end_cs);
    unlink(from);
    runs[into].start_cs = start;
    runs[into].end_cs = stop;
    by_length.insert({length(into), runs[into].start_cs, into});
  };
  while (alive > 1) {
    const auto [shortest, start, i] = *by_length.begin();
    (void)start;
    if (shortest >= kMinCueCs) break;
    const int left = prev[i], right = next[i];
    int into = left < 0 ? right : right < 0 ? left : -1;
    if (into < 0) {
      const int dl = std::abs(openness(runs[left].shape) - openness(runs[i].shape));
      const int dr = std::abs(openness(runs[right].shape) - openness(runs[i].shape));
      into = dl != dr ? (dl < dr ? left : right) : (length(right) > length(left) ? right : left);
    }
    absorb(into, i);
    // The short cue is gone; if its neighbours now share a shape they are one cue.
    for (const int side : {prev[into], next[into]})
      if (side >= 0 && runs[side].shape == runs[into].shape) absorb(into, side);
  }

  // The list keeps the runs' order, so its head is the first run still there.
  std::vector<MouthCue> cues;
  int first = 0;
  while (removed[static_cast<std::size_t>(first)]) ++first;
  for (int i = first; i >= 0; i = next[i]) cues.push_back(runs[static_cast<std::size_t>(i)]);

  // 3. Pauses: long closed stretches, and the closed mouth before and after speaking.
  for (std::size_t i = 0; i < cues.size(); ++i) {
    MouthCue& cue = cues[i];
    if (cue.shape == 'A' && (cue.end_cs - cue.start_cs > kPauseCs || i == 0 || i + 1 == cues.size())) cue.shape = 'X';
  }
  return cues;
}

}  // namespace voiceface::exports
