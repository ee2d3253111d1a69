#pragma once
// Making a track fit the video: bridging OpenFace's gaps, resampling to the output frame
// rate without drift, and picking the AUs a consumer wants.
#include <cstdint>
#include <string>
#include <vector>

#include "common/frame_rate.h"
#include "track/au_track.h"

namespace voiceface {

// Fills every invalid frame (OpenFace success 0: no face found) by linear interpolation,
// per AU, between the nearest valid frames before and after it, and holds the nearest
// valid frame flat before the first and after the last valid one. The result is all
// valid; confidence is kept as it was, so bridged frames still show how little their
// source trusted them. A track with no valid frame at all becomes a neutral face: every
// intensity 0, every frame valid, every confidence 0 (the flag: count_valid_frames() on
// the input is 0); callers that must refuse such a track check count_valid_frames().
AuTrack bridge_gaps(const AuTrack& track);

// Frames with valid() set.
std::int64_t count_valid_frames(const AuTrack& track);

// Resamples the track, after bridge_gaps(), to `frames` frames at `target`: output frame
// n shows source time n / target, located in the source by exact integer arithmetic
// (n * target.den * source.num / (target.num * source.den)), so 29.97 -> 30 fps does
// not drift however long the track; values and confidence are interpolated linearly
// between the two source frames around that time and held at the ends (before the first
// and past the last source frame). An empty source gives a neutral track (zeros,
// confidence 0). Throws std::invalid_argument for a negative frame count.
AuTrack retime(const AuTrack& track, FrameRate target, std::int64_t frames);

// What select_aus() does with an AU the track lacks.
enum class MissingAu {
  error,  // throw InputError naming the AU and listing the ones the track has
  zero,   // add it as a column of zeros (the renderer's neutral for that AU)
};

// A track with exactly the AUs `aus`, in that order (e.g. a model's output columns),
// with the same rate, validity and confidence. By default an AU the track lacks is an
// InputError, since a silent zero column would pass for "never moves"; ask for
// MissingAu::zero where that is the intended meaning. An AU listed twice is a UsageError.
AuTrack select_aus(const AuTrack& track, const std::vector<std::string>& aus,
                   MissingAu missing = MissingAu::error);

}  // namespace voiceface
