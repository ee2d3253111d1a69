// OpenFace CSV reading and writing, on the real RAVDESS tracks and on files built here
// in OpenFace's documented layouts.
#include "track/openface_csv.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "common/error.h"
#include "support/test_support.h"
#include "track/retime.h"

namespace voiceface {
namespace {
namespace fs = std::filesystem;
using testing::ScratchDir;
using testing::write_text;

const std::vector<std::string> kOpenFaceAus = {"AU01", "AU02", "AU04", "AU05", "AU06", "AU07",
                                               "AU09", "AU10", "AU12", "AU14", "AU15", "AU17",
                                               "AU20", "AU23", "AU25", "AU26", "AU45"};
const FrameRate kNtsc{30000, 1001};

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> split(const std::string& line, char sep = ',') {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string field;
  while (std::getline(ss, field, sep)) {
    const auto b = field.find_first_not_of(' ');
    out.push_back(b == std::string::npos ? "" : field.substr(b));
  }
  return out;
}

// A deliberately naive reference reader (iostreams, fixed RAVDESS layout) to check the
// fast one against: rows of the 17 AU_r values.
std::vector<std::vector<float>> naive_au_rows(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::vector<float>> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto f = split(line);
    std::vector<float> row;
    for (int i = 5; i < 22; ++i) row.push_back(std::stof(f[static_cast<std::size_t>(i)]));
    rows.push_back(row);
  }
  return rows;
}

template <typename F>
std::string input_error_message(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("wrong exception type: ") + e.what();
  }
  return "no exception";
}

// ---------------------------------------------------------------- real data

// Every track of a RAVDESS directory reads as a naive parse of the same text does.
void expect_every_track_reads(const std::vector<testing::RavdessTake>& takes) {
  double seconds = 0;
  for (const auto& take : takes) {
    SCOPED_TRACE(take.labels.string());
    const auto start = std::chrono::steady_clock::now();
    const AuTrack track = read_openface_csv(take.labels);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    EXPECT_EQ(track.frames(), take.frames);
    EXPECT_EQ(track.rate().num, 30000);
    EXPECT_EQ(track.rate().den, 1001);
    EXPECT_EQ(track.au_names(), kOpenFaceAus);
    const auto reference = naive_au_rows(take.labels);
    ASSERT_EQ(static_cast<std::int64_t>(reference.size()), track.frames());
    for (std::int64_t f = 0; f < track.frames(); ++f) {
      EXPECT_TRUE(track.valid(f));
      EXPECT_GE(track.confidence(f), 0.0f);
      EXPECT_LE(track.confidence(f), 1.0f);
      for (std::size_t a = 0; a < kOpenFaceAus.size(); ++a) {
        const float v = track.value(f, a);
        EXPECT_GE(v, -0.5f);
        EXPECT_LE(v, 5.0f);
        EXPECT_EQ(v, reference[static_cast<std::size_t>(f)][a]) << "frame " << f << " " << kOpenFaceAus[a];
      }
    }
  }
  // Information for the report, not a timed assertion.
  std::printf("parsed %zu RAVDESS tracks in %.1f ms\n", takes.size(), seconds * 1000);
}

TEST(OpenFaceCsv, ReadsEveryFixtureTrack) {
  const auto takes = testing::ravdess_takes();
  ASSERT_EQ(takes.size(), 24u);
  expect_every_track_reads(takes);
}

TEST(OpenFaceCsv, ReadsEveryCorpusTrack) {
  VOICEFACE_REQUIRE_CORPUS();
  const auto takes = testing::corpus_ravdess_takes();
  ASSERT_EQ(takes.size(), 159u);
  expect_every_track_reads(takes);
}

TEST(OpenFaceCsv, KnownValuesOfTheFirstRavdessTake) {
  // Actor 01's first take, first row: 1, 0, 0.000, 0.98, 1, 0.00, 0.00, 0.26, 0.00, 0.79, 2.19 ...
  const AuTrack track = read_openface_csv(testing::ravdess_dir() / "openface/01-01-03-01-01-01-01.csv");
  EXPECT_FLOAT_EQ(track.confidence(0), 0.98f);
  EXPECT_FLOAT_EQ(track.value(0, *track.index_of("AU04")), 0.26f);
  EXPECT_FLOAT_EQ(track.value(0, *track.index_of("AU06")), 0.79f);
  EXPECT_FLOAT_EQ(track.value(0, *track.index_of("AU07")), 2.19f);
  EXPECT_FLOAT_EQ(track.value(1, *track.index_of("AU06")), 0.78f);
}

// Our writer reproduces OpenFace's own text for every column they share: write a RAVDESS
// track back out and compare with the original, field by field.
TEST(OpenFaceCsv, WrittenRavdessTrackMatchesOpenFaceText) {
  const fs::path original = testing::ravdess_takes().front().labels;
  std::ostringstream written;
  write_openface_csv(read_openface_csv(original), written);

  std::istringstream ours(written.str());
  std::ifstream theirs(original);
  std::string our_line, their_line;
  std::getline(ours, our_line);
  std::getline(theirs, their_line);
  const auto our_header = split(our_line), their_header = split(their_line);
  // OpenFace has AU28_c from its classifier and no AU28_r; ours derives _c from _r.
  std::vector<std::string> expected_header = their_header;
  expected_header.erase(std::find(expected_header.begin(), expected_header.end(), "AU28_c"));
  EXPECT_EQ(our_header, expected_header);

  int rows = 0;
  while (std::getline(theirs, their_line)) {
    ASSERT_TRUE(std::getline(ours, our_line));
    const auto a = split(our_line), b = split(their_line);
    for (std::size_t i = 0; i < 22; ++i) {
      if (i == 2) {  // timestamp: OpenFace divides by 29.97, we by 30000/1001
        EXPECT_NEAR(std::stod(a[i]), std::stod(b[i]), 0.0011);
        EXPECT_EQ(a[i].size(), b[i].size()) << "3 decimals like OpenFace";
      } else {
        EXPECT_EQ(a[i], b[i]) << "row " << rows + 1 << " column " << their_header[i];
      }
    }
    ++rows;
  }
  EXPECT_FALSE(std::getline(ours, our_line));
  EXPECT_EQ(rows, testing::ravdess_takes().front().frames);
}

// ---------------------------------------------------------------- round trip

TEST(OpenFaceCsv, WriteReadRoundTripKeepsValuesAndValidity) {
  ScratchDir dir;
  AuTrack track = read_openface_csv(testing::ravdess_takes()[5].labels);
  track.set_valid(3, false);
  track.set_valid(4, false);
  track.set_confidence(3, 0.05f);
  track.set_valid(track.frames() - 1, false);
  const fs::path out = dir / "track.csv";
  write_openface_csv(track, out);
  const AuTrack back = read_openface_csv(out);

  EXPECT_EQ(back.rate(), track.rate());
  EXPECT_EQ(back.au_names(), track.au_names());
  ASSERT_EQ(back.frames(), track.frames());
  for (std::int64_t f = 0; f < track.frames(); ++f) {
    EXPECT_EQ(back.valid(f), track.valid(f)) << f;
    EXPECT_NEAR(back.confidence(f), track.confidence(f), 0.005 + 1e-6);
    for (std::size_t a = 0; a < track.au_names().size(); ++a)
      EXPECT_EQ(back.value(f, a), track.value(f, a));  // already 2-decimal values: exact
  }
}

TEST(OpenFaceCsv, RoundTripOfArbitraryValuesIsExactToTwoDecimals) {
  ScratchDir dir;
  // Our own AU order, at 25 fps: the file comes out in OpenFace's order.
  AuTrack track(FrameRate{25, 1}, {"AU26", "AU06", "AU12"}, 250);
  for (std::int64_t f = 0; f < track.frames(); ++f)
    for (std::size_t a = 0; a < 3; ++a)
      track.set_value(f, a, static_cast<float>(2.5 + 2.5 * std::sin(0.37 * static_cast<double>(f) + a)));
  track.set_value(7, 0, -0.004f);  // noise below zero prints as 0.00, not -0.00
  const fs::path out = dir / "ours.csv";
  write_openface_csv(track, out);

  const std::string text = slurp(out);
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "frame, face_id, timestamp, confidence, success, AU06_r, AU12_r, AU26_r, AU06_c, AU12_c, AU26_c");
  EXPECT_EQ(text.find("-0.00"), std::string::npos);

  const AuTrack back = read_openface_csv(out);
  EXPECT_EQ(back.rate(), (FrameRate{25, 1}));
  EXPECT_EQ(back.au_names(), (std::vector<std::string>{"AU06", "AU12", "AU26"}));
  ASSERT_EQ(back.frames(), track.frames());
  for (std::int64_t f = 0; f < track.frames(); ++f)
    for (const auto& au : track.au_names())
      EXPECT_NEAR(back.value_or_zero(f, au), track.value_or_zero(f, au), 0.005 + 1e-6) << f << au;
}

TEST(OpenFaceCsv, PresenceColumnsFollowTheDocumentedThreshold) {
  AuTrack track(FrameRate{30, 1}, {"AU12"}, 3);
  track.set_value(0, 0, kPresenceThreshold - 0.01f);
  track.set_value(1, 0, kPresenceThreshold);
  track.set_value(2, 0, 4.2f);
  std::ostringstream out;
  write_openface_csv(track, out);
  EXPECT_EQ(out.str(),
            "frame, face_id, timestamp, confidence, success, AU12_r, AU12_c\n"
            "1, 0, 0.000, 1.00, 1, 0.99, 0.00\n"
            "2, 0, 0.033, 1.00, 1, 1.00, 1.00\n"
            "3, 0, 0.067, 1.00, 1, 4.20, 1.00\n");
}

TEST(OpenFaceCsv, FrameRateIsInferredExactly) {
  ScratchDir dir;
  for (const FrameRate rate : {FrameRate{30, 1}, FrameRate{25, 1}, FrameRate{24000, 1001}, kNtsc,
                               FrameRate{60, 1}, FrameRate{25, 2}, FrameRate{15, 1}}) {
    SCOPED_TRACE(rate.to_string());
    for (const std::int64_t frames : {3, 40, 1000, 18000}) {
      // At 3-decimal timestamps a few frames cannot tell 29.97 from 30 (they differ by
      // 1 ms after 30 frames); such short tracks read as the integer rate.
      if (rate.den == 1001 && frames < 30) continue;
      AuTrack track(rate, {"AU12"}, frames);
      const std::string name =
          std::to_string(rate.num) + "-" + std::to_string(rate.den) + "_" + std::to_string(frames);
      const fs::path out = dir / (name + ".csv");
      write_openface_csv(track, out);
      EXPECT_EQ(read_openface_csv(out).rate(), rate) << frames << " frames";
    }
  }
  // RAVDESS's README formula, timestamp = (frame - 1) / 29.97, is 1 ppm off 30000/1001:
  // still NTSC, on a 3-second take and over 10 minutes (where it is 0.6 ms off).
  for (const int frames : {104, 17982}) {
    std::string text = "frame, timestamp, success, AU12_r\n";
    char row[64];
    for (int f = 1; f <= frames; ++f) {
      std::snprintf(row, sizeof row, "%d, %.3f, 1, 0.5\n", f, (f - 1) / 29.97);
      text += row;
    }
    write_text(dir / "ntsc.csv", text);
    const AuTrack ntsc = read_openface_csv(dir / "ntsc.csv");
    EXPECT_EQ(ntsc.rate().num, 30000) << frames;
    EXPECT_EQ(ntsc.rate().den, 1001) << frames;
  }

  // The ambiguous case: 3 frames of 30000/1001 print exactly like 3 frames of 30.
  write_openface_csv(AuTrack(kNtsc, {"AU12"}, 3), dir / "short.csv");
  EXPECT_EQ(read_openface_csv(dir / "short.csv").rate(), (FrameRate{30, 1}));

  write_text(dir / "one.csv", "frame, timestamp, AU12_r\n1, 0.000, 2.0\n");
  const AuTrack one = read_openface_csv(dir / "one.csv");
  EXPECT_EQ(one.frames(), 1);
  EXPECT_EQ(one.rate(), (FrameRate{30, 1}));
}

TEST(OpenFaceCsv, WriteRefusesToOverwriteUnlessAsked) {
  ScratchDir dir;
  const AuTrack track(FrameRate{30, 1}, {"AU12"}, 10);
  const fs::path out = dir / "t.csv";
  write_openface_csv(track, out);
  EXPECT_THROW(write_openface_csv(track, out), OutputError);
  EXPECT_NO_THROW(write_openface_csv(track, out, Overwrite::allow));
  EXPECT_THROW(write_openface_csv(track, dir / "missing-dir" / "t.csv"), OutputError);
  // Nothing but the one finished file: no temporaries left behind.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

// ---------------------------------------------------------------- full output

// A FeatureExtraction full-output file in model.md's column order, with the AU rows of a
// real RAVDESS take and every other column filled with plausible numbers.
std::string full_output_csv(const fs::path& ravdess_csv, bool with_face_id, const std::string& eol,
                            int failed_row) {
  std::vector<std::string> header = {"frame"};
  if (with_face_id) header.push_back("face_id");
  for (const char* c : {"timestamp", "confidence", "success"}) header.push_back(c);
  for (const char* c : {"gaze_0_x", "gaze_0_y", "gaze_0_z", "gaze_1_x", "gaze_1_y", "gaze_1_z",
                        "gaze_angle_x", "gaze_angle_y"})
    header.push_back(c);
  for (const char* axis : {"x", "y", "X", "Y", "Z"})
    for (int i = 0; i < 56; ++i) header.push_back(std::string("eye_lmk_") + axis + "_" + std::to_string(i));
  for (const char* c : {"pose_Tx", "pose_Ty", "pose_Tz", "pose_Rx", "pose_Ry", "pose_Rz"}) header.push_back(c);
  for (const char* axis : {"x", "y", "X", "Y", "Z"})
    for (int i = 0; i < 68; ++i) header.push_back(std::string(axis) + "_" + std::to_string(i));
  for (const char* c : {"p_scale", "p_rx", "p_ry", "p_rz", "p_tx", "p_ty"}) header.push_back(c);
  for (int i = 0; i < 34; ++i) header.push_back("p_" + std::to_string(i));
  const std::size_t au_start = header.size();

  std::ifstream in(ravdess_csv);
  std::string line;
  std::getline(in, line);
  const auto src_header = split(line);
  for (std::size_t i = 5; i < src_header.size(); ++i) header.push_back(src_header[i]);

  std::string text;
  for (std::size_t i = 0; i < header.size(); ++i) text += (i ? ", " : "") + header[i];
  text += eol;
  int row = 0;
  while (std::getline(in, line)) {
    const auto f = split(line);
    ++row;
    std::vector<std::string> out = {f[0]};
    if (with_face_id) out.push_back(f[1]);
    out.push_back(f[2]);
    out.push_back(row == failed_row ? "0.03" : f[3]);
    out.push_back(row == failed_row ? "0" : f[4]);
    for (std::size_t i = out.size(); i < au_start; ++i)
      out.push_back(std::to_string(-150.0 + 0.37 * static_cast<double>(i) + row));
    for (std::size_t i = 5; i < f.size(); ++i) out.push_back(row == failed_row ? "0.00" : f[i]);
    for (std::size_t i = 0; i < out.size(); ++i) text += (i ? ", " : "") + out[i];
    text += eol;
  }
  return text;
}

TEST(OpenFaceCsv, FullOutputFileReadsTheSameAus) {
  ScratchDir dir;
  const auto take = testing::ravdess_takes()[10];
  const AuTrack au_only = read_openface_csv(take.labels);
  const std::string text = full_output_csv(take.labels, true, "\n", -1);
  EXPECT_GT(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(text.find('\n')), ','), 700);
  write_text(dir / "full.csv", text);
  const AuTrack full = read_openface_csv(dir / "full.csv");

  EXPECT_EQ(full.rate(), au_only.rate());
  EXPECT_EQ(full.au_names(), au_only.au_names());
  EXPECT_EQ(full.frames(), au_only.frames());
  EXPECT_EQ(full.data(), au_only.data());
  for (std::int64_t f = 0; f < full.frames(); ++f) EXPECT_EQ(full.confidence(f), au_only.confidence(f));
}

TEST(OpenFaceCsv, ToleratesNoFaceIdCrlfAndTrailingEmptyLines) {
  ScratchDir dir;
  const auto take = testing::ravdess_takes()[20];
  const AuTrack au_only = read_openface_csv(take.labels);
  write_text(dir / "crlf.csv", "\xEF\xBB\xBF" + full_output_csv(take.labels, false, "\r\n", 5) + "\r\n\r\n");
  const AuTrack crlf = read_openface_csv(dir / "crlf.csv");
  EXPECT_EQ(crlf.rate(), kNtsc);
  EXPECT_EQ(crlf.au_names(), au_only.au_names());
  ASSERT_EQ(crlf.frames(), au_only.frames());
  EXPECT_FALSE(crlf.valid(4));  // row 5 had success 0
  for (std::int64_t f = 0; f < crlf.frames(); ++f) {
    if (f == 4) continue;
    EXPECT_TRUE(crlf.valid(f));
    for (std::size_t a = 0; a < au_only.au_names().size(); ++a) EXPECT_EQ(crlf.value(f, a), au_only.value(f, a));
  }
}

TEST(OpenFaceCsv, FailedFramesAreGapsThatBridgeByInterpolation) {
  ScratchDir dir;
  write_text(dir / "gaps.csv",
             "frame, face_id, timestamp, confidence, success, AU06_r, AU12_r\n"
             "1, 0, 0.000, 0.02, 0, 0.00, 0.00\n"
             "2, 0, 0.033, 0.97, 1, 1.00, 2.00\n"
             "3, 0, 0.067, 0.10, 0, 0.00, 0.00\n"
             "4, 0, 0.100, 0.10, 0, 0.00, 0.00\n"
             "5, 0, 0.133, 0.10, 0, 0.00, 0.00\n"
             "6, 0, 0.167, 0.98, 1, 3.00, 4.00\n"
             "7, 0, 0.200, 0.05, 0, 0.00, 0.00\n");
  const AuTrack track = read_openface_csv(dir / "gaps.csv");
  ASSERT_EQ(track.frames(), 7);
  EXPECT_EQ(count_valid_frames(track), 2);
  EXPECT_FALSE(track.valid(0));
  EXPECT_TRUE(track.valid(1));
  EXPECT_FLOAT_EQ(track.confidence(2), 0.10f);

  const AuTrack bridged = bridge_gaps(track);
  EXPECT_EQ(count_valid_frames(bridged), 7);
  const std::vector<float> au06 = {1.0f, 1.0f, 1.5f, 2.0f, 2.5f, 3.0f, 3.0f};
  const std::vector<float> au12 = {2.0f, 2.0f, 2.5f, 3.0f, 3.5f, 4.0f, 4.0f};
  for (std::int64_t f = 0; f < 7; ++f) {
    EXPECT_FLOAT_EQ(bridged.value(f, 0), au06[static_cast<std::size_t>(f)]) << f;
    EXPECT_FLOAT_EQ(bridged.value(f, 1), au12[static_cast<std::size_t>(f)]) << f;
  }
}

// ---------------------------------------------------------------- bad input

struct BadCsv {
  std::string name;
  std::string text;
  std::string problem;  // part of the message after "path: "
};

TEST(OpenFaceCsv, BadFilesThrowInputErrorNamingTheFileAndLine) {
  ScratchDir dir;
  const std::string header = "frame, face_id, timestamp, confidence, success, AU06_r, AU12_r\n";
  const std::vector<BadCsv> cases = {
      {"empty.csv", "", "empty file"},
      {"blank.csv", "\n  \r\n\n", "empty file"},
      {"header-only.csv", header, "no frames"},
      {"no-header.csv", "1, 0, 0.000, 0.98, 1, 0.5, 0.7\n", "line 1: no header"},
      {"no-timestamp.csv", "frame, confidence, success, AU06_r\n1, 0.9, 1, 0.5\n", "line 1: no 'timestamp'"},
      {"no-aus.csv",
       "frame, face_id, timestamp, confidence, success, pose_Tx, pose_Ty, AU06_c\n1, 0, 0.000, 0.9, 1, 3.0, 4.0, 1\n",
       "line 1: no AU intensity columns"},
      {"garbage.csv", header + "1, 0, 0.000, 0.98, 1, 0.50, 0.70\n2, 0, 0.033, 0.98, 1, 0.50, happy\n",
       "line 3: column 'AU12_r': 'happy' is not a finite number"},
      {"nan.csv", header + "1, 0, 0.000, 0.98, 1, nan, 0.70\n", "line 2: column 'AU06_r': 'nan'"},
      {"inf.csv", header + "1, 0, 0.000, 0.98, 1, 0.5, -inf\n", "line 2: column 'AU12_r': '-inf'"},
      {"trailing-junk.csv", header + "1, 0, 0.000, 0.98, 1, 0.5x, 0.7\n", "line 2: column 'AU06_r': '0.5x'"},
      {"empty-field.csv", header + "1, 0, , 0.98, 1, 0.5, 0.7\n", "line 2: column 'timestamp': ''"},
      {"short-row.csv", header + "1, 0, 0.000, 0.98, 1, 0.5, 0.7\n2, 0, 0.033, 0.98, 1, 0.5\n",
       "line 3: 6 fields, but the header has 7"},
      {"long-row.csv", header + "1, 0, 0.000, 0.98, 1, 0.5, 0.7, 9\n", "line 2: 8 fields, but the header has 7"},
      {"bad-success.csv", header + "1, 0, 0.000, 0.98, 2, 0.5, 0.7\n", "line 2: success must be 0 or 1"},
      {"time-backwards.csv", header + "1, 0, 0.033, 0.98, 1, 0.5, 0.7\n2, 0, 0.000, 0.98, 1, 0.5, 0.7\n",
       "line 3: timestamp 0.000 does not increase"},
      {"blank-inside.csv", header + "1, 0, 0.000, 0.98, 1, 0.5, 0.7\n\n2, 0, 0.033, 0.98, 1, 0.5, 0.7\n",
       "line 3: empty line"},
      {"too-fast.csv", header + "1, 0, 0.0000, 0.98, 1, 0.5, 0.7\n2, 0, 0.0001, 0.98, 1, 0.5, 0.7\n",
       "timestamps imply 10000"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.name);
    const fs::path path = dir / c.name;
    write_text(path, c.text);
    const std::string message = input_error_message([&] { read_openface_csv(path); });
    EXPECT_EQ(message.rfind(path.string() + ": ", 0), 0u) << message;
    EXPECT_NE(message.find(c.problem), std::string::npos) << message;
  }
}

TEST(OpenFaceCsv, MissingOrUnreadableFilesThrowInputError) {
  ScratchDir dir;
  const fs::path missing = dir / "nope.csv";
  EXPECT_EQ(input_error_message([&] { read_openface_csv(missing); }), missing.string() + ": no such file");
  const std::string as_dir = input_error_message([&] { read_openface_csv(dir.path()); });
  EXPECT_EQ(as_dir.rfind(dir.path().string() + ": ", 0), 0u) << as_dir;
  EXPECT_NE(as_dir.find("directory"), std::string::npos) << as_dir;
}

}  // namespace
}  // namespace voiceface
