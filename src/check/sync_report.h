#pragma once
// The sync report: how well a track's mouth follows its audio, without a ground-truth
// track to compare with. It answers four questions a viewer's eye asks:
//
//  - lag_ms: at what lag does the mouth opening (AU25 + AU26) best follow the audio's
//    loudness envelope? Positive = the mouth moves LATER than the sound (audio early),
//    negative = the mouth moves before the sound (audio late). Found by normalized
//    cross-correlation (Pearson's r) of the loudness with the mouth opening on a 10 ms
//    grid, to well below one video frame (SyncSettings says how); peak_r is r there.
//  - open_in_silence: the share of silent frames in which the mouth is open.
//  - open_in_speech: the share of speech frames in which the mouth is open.
//  - duration_diff_ms: the track's duration minus the audio's.
//
// The mouth is open in a frame when AU25 + AU26 >= kMouthOpenThreshold (1.0 on OpenFace's
// 0-5 scale; FACS intensity 1 is "trace", the weakest visible level). A track with only one
// of the two AUs uses that one; a track with neither is an InputError.
//
// ITU-R BT.1359 gives the limits the lag is judged by: a lag is detectable beyond +45 ms
// (sound before picture, here the mouth late) or -125 ms (sound after picture), and
// unacceptable beyond +90 ms / -185 ms. band_of() says which side of them a lag is on.
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "audio/audio_clip.h"
#include "track/au_track.h"

namespace voiceface::check {

inline constexpr float kMouthOpenThreshold = 1.0f;

// How the figures are made; every constant is one a reader of a report may need to know.
struct SyncSettings {
  // The correlation grid: the loudness envelope and the mouth signal every 10 ms, so that
  // the lag's peak is located in 10 ms steps and then refined by a parabola through the
  // peak and its two neighbours (a few ms; a video frame at 30 fps is 33.3 ms).
  double grid_ms = 10.0;
  // The envelope's RMS window: one 30 fps video frame (33.3 ms), what a frame's mouth is
  // drawn from; shorter windows follow single pitch periods.
  double window_ms = 1000.0 / 30.0;
  // Lags searched: -250..+250 ms, beyond BT.1359's acceptability (+90 / -185 ms) with room
  // to spare, so that a lag outside it is still found or, if larger, reported at the
  // limit (lag_at_search_limit). Not wider: over a few seconds of speech the correlation
  // also peaks where whole blocks of speech and of mouth movement line up a syllable or
  // two away (300-450 ms on the fixture, for OpenFace's tracks and the model's alike),
  // and such a peak can be higher than the true one. Every lag is scored on the whole
  // envelope against the mouth moved by it, its ends held; a lag that leaves less than
  // min_overlap_ms of the track's own frames over the audio is not scored.
  double max_lag_ms = 250.0;
  double min_overlap_ms = 1000.0;
  // Speech is nearly periodic in its syllables (4-6 a second), so the correlation has side
  // peaks a syllable (150-250 ms) either side of the true one, and a track whose mouth
  // follows the sound poorly can put a side peak on top. The best other peak at least
  // this far from the best one is reported beside it; when its r is within
  // ambiguous_r_margin of the best, the text says the lag is ambiguous.
  double distinct_peak_ms = 100.0;
  double ambiguous_r_margin = 0.05;
  // Silence and speech, per track frame, from the loudness envelope at the frame relative
  // to the file's speech level (the 95th percentile of the frames' loudness, so that one
  // click does not decide it): silent below -40 dB of it (the features' own
  // active-speech rule, features/autocorrelation.h), speech at or above -20 dB. Frames in
  // between (onsets, breaths, reverb tails) count as neither: whether a mouth should be
  // open there is no clear yes or no.
  double level_percentile = 0.95;
  double silence_db = -40.0;
  double speech_db = -20.0;
};

struct SyncReport {
  // The lag and the Pearson r at it; empty when the lag is undefined, with the reason
  // (the mouth never moves, the audio is silent, the two overlap too little).
  std::optional<double> lag_ms;
  std::optional<double> peak_r;
  std::string no_lag_reason;
  // The best lag lay at the end of the searched range: the true lag may be larger.
  bool lag_at_search_limit = false;
  // The best other local maximum of r, distinct_peak_ms or more from the best (on the
  // 10 ms grid, not refined); empty when there is none.
  std::optional<double> second_lag_ms, second_r;
  // second_r is within ambiguous_r_margin of peak_r: the lag cannot be told from the other.
  bool ambiguous = false;

  std::vector<std::string> mouth_aus;  // the AUs the mouth opening sums: {"AU25", "AU26"} or one of them
  // Track frames that start within the audio (the ones classified), and the counts.
  std::int64_t frames = 0;
  std::int64_t silent_frames = 0, silent_open = 0;
  std::int64_t speech_frames = 0, speech_open = 0;
  // silent_open / silent_frames and speech_open / speech_frames; empty without such frames.
  std::optional<double> open_in_silence, open_in_speech;

  double track_seconds = 0.0;  // frames / rate
  double audio_seconds = 0.0;
  double duration_diff_ms = 0.0;  // track minus audio
};

// The report for `track` (gaps bridged already, at any frame rate) against its audio,
// analysed at 16 kHz mono (to_analysis). `track_name` names the track in an InputError
// (neither AU25 nor AU26).
SyncReport sync_report(const AudioClip& audio, const AuTrack& track, const std::string& track_name,
                       const SyncSettings& settings = {});

// ITU-R BT.1359's thresholds, in this report's sign (positive = mouth late = audio early).
struct Bt1359 {
  static constexpr double kDetectableMouthLateMs = 45.0;
  static constexpr double kDetectableMouthEarlyMs = -125.0;
  static constexpr double kAcceptableMouthLateMs = 90.0;
  static constexpr double kAcceptableMouthEarlyMs = -185.0;
};

enum class SyncBand {
  undetectable,  // within -125..+45 ms
  detectable,    // beyond that but within -185..+90 ms: noticed, still acceptable
  unacceptable,  // beyond -185 or +90 ms
};
SyncBand band_of(double lag_ms);
// "undetectable", "detectable", "unacceptable"
std::string to_string(SyncBand band);

// The five figures by name, as the check's JSON and the batch report's columns carry them:
// lag_ms, peak_r, open_in_silence, open_in_speech, duration_diff_ms (empty = null).
std::vector<std::pair<std::string, std::optional<double>>> sync_figures(const SyncReport& report);

// For people (and scripts that grep): the figures, one a line, with BT.1359's limits
// beside the lag and the band it is in.
std::string sync_report_text(const SyncReport& report);
// One JSON object: the five figures, the band and limits, the counts behind the shares.
std::string sync_report_json(const SyncReport& report);

}  // namespace voiceface::check
