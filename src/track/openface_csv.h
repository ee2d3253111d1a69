#pragma once
// OpenFace 2.x FeatureExtraction CSVs: the AU track format voiceface reads (labels, user
// tracks) and writes (predictions), so that a voiceface track can stand wherever an
// OpenFace file stands.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <iosfwd>

#include "common/atomic_output.h"
#include "track/au_track.h"

namespace voiceface {

// Reads an OpenFace CSV: the 40-column AU output or the ~700-column full output (and any
// other column selection), columns found by name. Every `AUxx_r` column becomes an AU of
// the track, in file order; `AUxx_c` columns are ignored (presence follows intensity).
// Rows with `success` 0 become invalid frames (gaps for bridge_gaps()); `confidence` is
// kept (1 when the column is absent). The frame rate is the exact rational that
// reproduces the `timestamp` column (29.97 fps -> 30000/1001); a one-frame file is taken
// as 30 fps. Rows are frames in file order: one face per file, as FeatureExtraction
// writes (a multi-face file fails on its repeated timestamps).
// Throws InputError "path: problem" (with the line number where one applies) for a
// missing or unreadable file, an empty file, a missing header, no `timestamp` column,
// no `AUxx_r` column, a row with the wrong number of fields, a field it reads (timestamp,
// success, confidence, AUxx_r) that is not a finite number (confidence and AUxx_r are
// kept as float, so beyond +-3.4e38 is out of range), a `success` other than 0/1,
// or timestamps that do not increase. The other ~680 columns of a full-output file are
// counted but not parsed. The file is read in blocks, not held in memory.
// Limits, so that time and memory stay bounded whatever the file (InputError beyond them,
// found before reading or at the line that crosses them; docs/track-format.md):
// at most kMaxCsvBytes in the file, kMaxCsvLineBytes in a line, kMaxTrackFrames rows.
// Values quoted in messages are cut to 40 characters.
inline constexpr std::uintmax_t kMaxCsvBytes = std::uintmax_t{4} << 30;  // 4 GiB
inline constexpr std::size_t kMaxCsvLineBytes = 64 * 1024;              // full output: ~8 KB
inline constexpr std::int64_t kMaxTrackFrames = 4'000'000;              // 37 hours at 30 fps
AuTrack read_openface_csv(const std::filesystem::path& path);

// Writes the track in OpenFace's AU-output layout:
//   frame, face_id, timestamp, confidence, success, AUxx_r ..., AUxx_c ...
// with ", " separators; frame counts from 1, timestamp = (frame - 1) / rate with 3
// decimals, confidence and intensities with 2 decimals (OpenFace's precision). AUs are
// written in OpenFace's order (sorted by name: AU01, AU02, ..., AU45), restricted to the
// AUs the track has. OpenFace's `_c` columns come from a separate classifier; ours are
// derived from intensity: 1 where the intensity is >= kPresenceThreshold, else 0
// (FACS intensity 1 is "trace", the weakest visible level). Invalid frames are written
// with success 0 and whatever values the track holds for them.
// The file version writes through AtomicOutput (temp file + rename): throws OutputError
// if the target exists and `overwrite` is refuse, or if it cannot be written.
inline constexpr float kPresenceThreshold = 1.0f;
void write_openface_csv(const AuTrack& track, const std::filesystem::path& path,
                        Overwrite overwrite = Overwrite::refuse);
void write_openface_csv(const AuTrack& track, std::ostream& out);

}  // namespace voiceface
