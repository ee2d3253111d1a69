#pragma once
// Training and evaluation data: which audio file goes with which AU track, whose voice it
// is (the split is by speaker, never by clip), and each take loaded once into what the
// trainer and the evaluator read: the 16 kHz signal, its autocorrelation frames, and the
// label track restricted to the AUs asked for.
//
// Two ways to name data:
//  - a directory in the RAVDESS layout (../shared/data/ravdess): audio/**/03-01-03-I-S-R-NN.wav
//    paired by name with openface/01-01-03-I-S-R-NN.csv. RAVDESS names are seven two-digit
//    fields (modality-channel-emotion-intensity-statement-repetition-actor); an audio file
//    (modality 03, or 01 for audio taken from an audio-video file) and a label file
//    (modality 01 or 02) are the same take when the other six fields agree. The actor is
//    the last field.
//  - a manifest CSV for any other data: one take per line, "audio,track[,actor]", paths
//    relative to the manifest's directory (absolute ones kept). An optional header line
//    names the columns in any order (audio; track or labels; optionally actor or speaker;
//    other columns such as RAVDESS's "frames" are ignored). Without an actor column the
//    actor is read from a RAVDESS file name when there is one, else it is unknown (-1):
//    such takes always count as training data.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "audio/audio_clip.h"
#include "common/progress.h"
#include "features/autocorrelation.h"
#include "track/au_track.h"

namespace voiceface::train {

// One take: an audio file and the AU track measured on the same recording.
struct TakeSource {
  std::filesystem::path audio;
  std::filesystem::path track;
  int actor = -1;  // -1 = unknown
  std::string name() const;  // the audio file's stem, for messages and reports
};

// The fields of a RAVDESS file name, or parse failure.
struct RavdessName {
  int modality = 0, channel = 0, emotion = 0, intensity = 0, statement = 0, repetition = 0, actor = 0;
  // The six fields that identify a take across modalities, "01-03-01-01-01-07".
  std::string take_key() const;
};
// Parses the stem of `file` ("03-01-03-01-01-01-07.wav"); false if it is not a RAVDESS name.
bool parse_ravdess_name(const std::filesystem::path& file, RavdessName& name);

// Every take of a RAVDESS-layout directory whose audio has a label file, sorted by actor
// then name. Audio without labels (and labels without audio) are left out and counted in
// `unpaired` when given. Throws InputError if `dir` lacks audio/ or openface/, or pairs nothing.
std::vector<TakeSource> find_ravdess_takes(const std::filesystem::path& dir, int* unpaired = nullptr);
// The takes a manifest lists, in file order. Throws InputError naming the file and line for
// an unreadable file, a line without two fields, or a file with no takes. Missing audio or
// track files are reported when the take is loaded.
std::vector<TakeSource> read_manifest(const std::filesystem::path& manifest);
// A directory is read as the RAVDESS layout, a file as a manifest.
std::vector<TakeSource> find_takes(const std::filesystem::path& data, int* unpaired = nullptr);

// The takes of the given actors (keep = true) or of every other actor (keep = false);
// unknown actors (-1) are never "the given actors", so they always land in the second set.
std::vector<TakeSource> select_actors(const std::vector<TakeSource>& takes, const std::vector<int>& actors, bool keep);
// The distinct known actors of `takes`, ascending.
std::vector<int> actors_of(const std::vector<TakeSource>& takes);

// A loaded take.
struct Take {
  TakeSource source;
  AnalysisSignal signal;                        // 16 kHz mono, for baselines
  features::AutocorrelationFrames features;     // per audio frame, computed once
  // Label frames: the track restricted to the requested AUs in the requested order, at its
  // own frame rate; label frame n is at time labels.rate().time_of(n) (the OpenFace
  // timestamp; the reader checks that they agree). Frames with success 0 are invalid.
  AuTrack labels;

  std::int64_t frames() const { return labels.frames(); }
  double frame_time(std::int64_t n) const { return labels.rate().time_of(n); }
};

struct Dataset {
  std::vector<std::string> aus;
  features::FeatureConfig features;  // window_ms is irrelevant here: windows are cut later
  std::vector<Take> takes;
  int unpaired_files = 0;  // RAVDESS layout: audio or label files left out for want of a partner

  std::int64_t valid_frames() const;
  // Consecutive frame pairs (n, n+1) with both frames valid: Karras's training samples.
  std::int64_t valid_pairs() const;
};

// Decodes, resamples and featurizes every take, keeping the named AUs of its track.
// Throws InputError (nested with the take's file names) when a file cannot be read or a
// track lacks one of the AUs. Progress: step "load data", one unit per take.
Dataset load_dataset(const std::vector<TakeSource>& takes, const std::vector<std::string>& aus,
                     const features::FeatureConfig& features, ProgressSink& progress);

// Per-AU mean and standard deviation (population) of the valid label frames of `takes`,
// on the 0-5 scale. A constant AU gets stddev 1 so normalization never divides by zero.
struct AuStatistics {
  std::vector<float> mean, stddev;
  std::int64_t frames = 0;
};
AuStatistics au_statistics(const Dataset& data, const std::vector<std::size_t>& takes);

// Indices of the takes in `data` whose actor is (keep) or is not (!keep) in `actors`.
std::vector<std::size_t> take_indices(const Dataset& data, const std::vector<int>& actors, bool keep);

// "AU06,AU12" -> {"AU06", "AU12"}; "17,18" -> {17, 18}. UsageError on malformed input
// (AU names must look like AUnn; actors must be positive integers).
std::vector<std::string> parse_au_list(const std::string& text);
std::vector<int> parse_actor_list(const std::string& text);

}  // namespace voiceface::train
