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

// The same envelope sampled more finely than its window: at points 0..points-1 of `rate`,
// each the RMS over `window_samples` (16 kHz samples) centred on the point. The sync check
// (check/sync_report.h) samples a video frame's window every 10 ms, so that a lag can be
// found to well below one frame. The one above is this with one frame period as window.
std::vector<float> loudness_envelope(const std::vector<float>& analysis_samples, const FeatureConfig& config,
                                     FrameRate rate, std::int64_t points, std::int64_t window_samples);

}  // namespace voiceface::features
