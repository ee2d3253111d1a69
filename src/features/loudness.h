#pragma once
// The loudness envelope: what loudness-driven lip sync (Live2D's) moves the mouth with.
// At each video frame it is the RMS of the 16 kHz analysis signal over one frame period
// centred on the frame's time, after the same per-utterance volume normalization the
// network's features get (volume_normalization_gain), so takes recorded at different
// levels agree. Outside the signal is silence: it counts in a window's length and adds
// no energy. The evaluation's "rms loudness" baseline and the review kit's `loudness`
// condition both read it.
#include <cstdint>
#include <vector>

#include "common/frame_rate.h"
#include "features/autocorrelation.h"

namespace voiceface::features {

// The envelope at frames 0..frames-1 of `rate` (frame n at rate.time_of(n)).
std::vector<float> loudness_envelope(const std::vector<float>& analysis_samples, const FeatureConfig& config,
                                     FrameRate rate, std::int64_t frames);

}  // namespace voiceface::features
