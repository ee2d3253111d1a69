// The exports (src/exports) read back by parsers written from each format's own
// documentation, not from our writer: Rhubarb Lip Sync's README (TSV, JSON, XML), Apple's
// ARKit blendshape list, Live2D's motion3.json schema (CubismSpecs). Real RAVDESS tracks
// and made-to-order ones with known answers.
#include "exports/exports.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/error.h"
#include "exports/blendshapes.h"
#include "exports/mouth_cues.h"
#include "support/test_support.h"
#include "track/openface_csv.h"
#include "track/retime.h"
#include "track/shape.h"

namespace voiceface::exports {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

const FrameRate k30{30, 1};

AuTrack real_track(std::size_t i = 0) { return bridge_gaps(read_openface_csv(testing::ravdess_takes().at(i).labels)); }

std::string exported(const AuTrack& track, ExportFormat format, const ExportContext& context = {}) {
  std::ostringstream out;
  write_export(track, format, context, out);
  return out.str();
}

// A track that holds AU25/AU26 (and optionally more) at given levels for given times.
struct Stretch {
  double seconds;
  float au25, au26;
};
AuTrack mouth_track(const std::vector<Stretch>& stretches, FrameRate rate = k30) {
  std::int64_t frames = 0;
  std::vector<std::int64_t> ends;
  double t = 0;
  for (const Stretch& s : stretches) ends.push_back(rate.frames_covering(t += s.seconds));
  frames = ends.back();
  AuTrack track(rate, {"AU06", "AU12", "AU25", "AU26"}, frames);
  std::int64_t f = 0;
  for (std::size_t i = 0; i < stretches.size(); ++i)
    for (; f < ends[i]; ++f) {
      track.set_value(f, 2, stretches[i].au25);
      track.set_value(f, 3, stretches[i].au26);
    }
  return track;
}

// ---------------------------------------------------------------- Rhubarb's formats, as documented

struct Cue {
  double start, end;
  std::string shape;
};
const std::set<std::string> kRhubarbShapes = {"A", "B", "C", "D", "E", "F", "G", "H", "X"};

// README "Tab-separated values": each line a timestamp in seconds, a tab, a shape; the
// first timestamp 0.00; the last line the end of the recording with a closed mouth.
std::vector<Cue> parse_rhubarb_tsv(const std::string& text, double* end) {
  std::istringstream in(text);
  std::string line;
  std::vector<std::pair<double, std::string>> rows;
  const std::regex row(R"((\d+\.\d\d)\t([A-HX]))");
  while (std::getline(in, line)) {
    std::smatch m;
    EXPECT_TRUE(std::regex_match(line, m, row)) << "not a Rhubarb TSV line: '" << line << "'";
    if (m.empty()) return {};
    rows.emplace_back(std::stod(m[1]), m[2]);
  }
  EXPECT_GE(rows.size(), 1u);
  EXPECT_EQ(rows.front().first, 0.0);
  EXPECT_TRUE(rows.back().second == "X" || rows.back().second == "A");
  std::vector<Cue> cues;
  for (std::size_t i = 0; i + 1 < rows.size(); ++i) {
    EXPECT_LE(rows[i].first, rows[i + 1].first);
    cues.push_back({rows[i].first, rows[i + 1].first, rows[i].second});
  }
  *end = rows.back().first;
  return cues;
}

// README "JSON format": metadata {soundFile, duration}, mouthCues [{start, end, value}],
// each cue ending where the next starts.
std::vector<Cue> parse_rhubarb_json(const std::string& text, double* duration, std::string* sound_file) {
  const json doc = json::parse(text);
  EXPECT_EQ(doc.size(), 2u);
  const json& meta = doc.at("metadata");
  *sound_file = meta.at("soundFile").get<std::string>();
  *duration = meta.at("duration").get<double>();
  std::vector<Cue> cues;
  for (const json& cue : doc.at("mouthCues")) {
    EXPECT_EQ(cue.size(), 3u);
    cues.push_back({cue.at("start").get<double>(), cue.at("end").get<double>(), cue.at("value").get<std::string>()});
  }
  return cues;
}

// README "XML format": rhubarbResult > metadata (soundFile, duration) and mouthCues >
// mouthCue start= end= with the shape as text.
std::vector<Cue> parse_rhubarb_xml(const std::string& text, double* duration) {
  EXPECT_EQ(text.rfind("<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<rhubarbResult>", 0), 0u);
  std::smatch m;
  EXPECT_TRUE(std::regex_search(text, m, std::regex(R"(<duration>(\d+\.\d\d)</duration>)")));
  *duration = std::stod(m[1]);
  std::vector<Cue> cues;
  const std::regex cue(R"re(<mouthCue start="(\d+\.\d\d)" end="(\d+\.\d\d)">([A-HX])</mouthCue>)re");
  for (auto it = std::sregex_iterator(text.begin(), text.end(), cue); it != std::sregex_iterator(); ++it)
    cues.push_back({std::stod((*it)[1]), std::stod((*it)[2]), (*it)[3]});
  EXPECT_NE(text.find("</mouthCues>\n</rhubarbResult>"), std::string::npos);
  return cues;
}

// What every tool that imports Rhubarb relies on.
void expect_valid_cues(const std::vector<Cue>& cues, double end) {
  ASSERT_FALSE(cues.empty());
  EXPECT_EQ(cues.front().start, 0.0);
  EXPECT_DOUBLE_EQ(cues.back().end, end);
  for (std::size_t i = 0; i < cues.size(); ++i) {
    EXPECT_TRUE(kRhubarbShapes.count(cues[i].shape)) << cues[i].shape;
    EXPECT_GE(cues[i].end - cues[i].start, kMinCueCs / 100.0 - 1e-9) << "cue " << i << " at " << cues[i].start;
    if (i > 0) {
      EXPECT_DOUBLE_EQ(cues[i].start, cues[i - 1].end);
      EXPECT_NE(cues[i].shape, cues[i - 1].shape) << "two cues of one shape at " << cues[i].start;
    }
  }
}

TEST(RhubarbCues, KnownMouthMovementsGiveKnownCues) {
  // Rest, a wide-open vowel, a short closure (a 'b'), a consonant, an open vowel, rest.
  const AuTrack track = mouth_track({{1.0, 0, 0}, {0.5, 3, 2}, {0.2, 0, 0}, {0.3, 1.2, 0}, {0.4, 2, 0.7}, {1.0, 0, 0}});
  double end = 0;
  const auto cues = parse_rhubarb_tsv(exported(track, ExportFormat::rhubarb_tsv), &end);
  ASSERT_EQ(cues.size(), 6u) << exported(track, ExportFormat::rhubarb_tsv);
  const std::vector<std::string> shapes = {"X", "D", "A", "B", "C", "X"};
  const std::vector<double> starts = {0.0, 1.0, 1.5, 1.7, 2.0, 2.4};
  for (std::size_t i = 0; i < cues.size(); ++i) {
    EXPECT_EQ(cues[i].shape, shapes[i]) << i;
    EXPECT_NEAR(cues[i].start, starts[i], 0.011) << i;
  }
  EXPECT_DOUBLE_EQ(end, 3.4);
  expect_valid_cues(cues, end);
}

TEST(RhubarbCues, FlickerShorterThanRhubarbsMinimumIsMerged) {
  // One frame (3.3 cs) of wide-open mouth inside a B, and two frames of closure inside C.
  const AuTrack track =
      mouth_track({{0.5, 0, 0}, {0.3, 1.0, 0.2}, {1 / 30.0, 4, 3}, {0.3, 1.0, 0.2}, {0.3, 2, 0.8}, {2 / 30.0, 0, 0}, {0.3, 2, 0.8}, {0.5, 0, 0}});
  const auto cues = mouth_cues(track, track.duration_seconds());
  for (const MouthCue& cue : cues) EXPECT_GE(cue.end_cs - cue.start_cs, kMinCueCs) << cue.shape << " at " << cue.start();
  std::string shapes;
  for (const MouthCue& cue : cues) shapes += cue.shape;
  EXPECT_EQ(shapes, "XBCX");  // D and A were flicker, absorbed by their neighbours
}

TEST(RhubarbCues, LongClosuresArePausesShortOnesAreA) {
  const AuTrack track = mouth_track({{0.3, 2, 0.8}, {0.2, 0, 0}, {0.3, 2, 0.8}, {0.6, 0, 0}, {0.3, 2, 0.8}});
  std::string shapes;
  for (const MouthCue& cue : mouth_cues(track, track.duration_seconds())) shapes += cue.shape;
  EXPECT_EQ(shapes, "CACXC");
}

TEST(RhubarbCues, RoundedLipsGiveEAndFWhereTheTrackHasThem) {
  AuTrack track(k30, {"AU18", "AU25", "AU26"}, 1);
  track.set_value(0, 0, 2.0f);
  EXPECT_EQ(frame_shape(track, 0), 'F');  // puckered, nearly closed
  track.set_value(0, 2, 1.5f);
  EXPECT_EQ(frame_shape(track, 0), 'E');  // rounded and open
  track.set_value(0, 2, 3.0f);
  EXPECT_EQ(frame_shape(track, 0), 'D');  // wide open wins
  track.set_value(0, 0, 0.0f);
  track.set_value(0, 2, 1.5f);
  EXPECT_EQ(frame_shape(track, 0), 'C');
}

TEST(RhubarbCues, RealTakesInAllThreeFormatsAgree) {
  for (std::size_t take = 0; take < 4; ++take) {
    const AuTrack track = real_track(take);
    const ExportContext context{"take.flac", track.duration_seconds() - 0.013};
    double tsv_end = 0, json_duration = 0, xml_duration = 0;
    std::string sound;
    const auto tsv = parse_rhubarb_tsv(exported(track, ExportFormat::rhubarb_tsv, context), &tsv_end);
    const auto from_json = parse_rhubarb_json(exported(track, ExportFormat::rhubarb_json, context), &json_duration, &sound);
    const auto xml = parse_rhubarb_xml(exported(track, ExportFormat::rhubarb_xml, context), &xml_duration);
    expect_valid_cues(tsv, tsv_end);
    EXPECT_DOUBLE_EQ(tsv_end, std::floor((track.duration_seconds() - 0.013) * 100) / 100);  // truncated to 0.01 s
    EXPECT_EQ(json_duration, tsv_end);
    EXPECT_EQ(xml_duration, tsv_end);
    EXPECT_EQ(sound, fs::absolute("take.flac").string());
    ASSERT_EQ(from_json.size(), tsv.size());
    ASSERT_EQ(xml.size(), tsv.size());
    std::set<std::string> used;
    for (std::size_t i = 0; i < tsv.size(); ++i) {
      EXPECT_EQ(from_json[i].shape, tsv[i].shape);
      EXPECT_EQ(from_json[i].start, tsv[i].start);
      EXPECT_EQ(from_json[i].end, tsv[i].end);
      EXPECT_EQ(xml[i].shape, tsv[i].shape);
      EXPECT_EQ(xml[i].start, tsv[i].start);
      used.insert(tsv[i].shape);
    }
    // Speech shows more than one open shape, and a take starts and ends at rest.
    EXPECT_GE(used.size(), 3u);
    EXPECT_EQ(tsv.front().shape, "X");
  }
}

TEST(RhubarbCues, SpecialCharactersInTheSoundFileAreEscaped) {
  const AuTrack track = mouth_track({{0.5, 0, 0}});
  const ExportContext context{"/tmp/a \"b\" & <c>.wav", {}};
  double duration = 0;
  std::string sound;
  parse_rhubarb_json(exported(track, ExportFormat::rhubarb_json, context), &duration, &sound);
  EXPECT_EQ(sound, "/tmp/a \"b\" & <c>.wav");
  EXPECT_NE(exported(track, ExportFormat::rhubarb_xml, context).find("/tmp/a &quot;b&quot; &amp; &lt;c&gt;.wav"),
            std::string::npos);
}

TEST(RhubarbCues, AnEmptyTrackIsOneEmptyIdleCue) {
  const AuTrack track(k30, {"AU26"}, 0);
  double duration = 0, end = 0;
  std::string sound;
  const auto cues = parse_rhubarb_json(exported(track, ExportFormat::rhubarb_json), &duration, &sound);
  ASSERT_EQ(cues.size(), 1u);
  EXPECT_EQ(cues[0].shape, "X");
  EXPECT_EQ(cues[0].end, 0.0);
  EXPECT_TRUE(parse_rhubarb_tsv(exported(track, ExportFormat::rhubarb_tsv), &end).empty());
  EXPECT_EQ(end, 0.0);
}

// ---------------------------------------------------------------- ARKit

// Apple's ARFaceAnchor.BlendShapeLocation, as listed in ARKit's documentation.
const std::vector<std::string> kArkit52 = {
    "eyeBlinkLeft", "eyeLookDownLeft", "eyeLookInLeft", "eyeLookOutLeft", "eyeLookUpLeft", "eyeSquintLeft",
    "eyeWideLeft", "eyeBlinkRight", "eyeLookDownRight", "eyeLookInRight", "eyeLookOutRight", "eyeLookUpRight",
    "eyeSquintRight", "eyeWideRight", "jawForward", "jawLeft", "jawRight", "jawOpen", "mouthClose", "mouthFunnel",
    "mouthPucker", "mouthLeft", "mouthRight", "mouthSmileLeft", "mouthSmileRight", "mouthFrownLeft", "mouthFrownRight",
    "mouthDimpleLeft", "mouthDimpleRight", "mouthStretchLeft", "mouthStretchRight", "mouthRollLower", "mouthRollUpper",
    "mouthShrugLower", "mouthShrugUpper", "mouthPressLeft", "mouthPressRight", "mouthLowerDownLeft",
    "mouthLowerDownRight", "mouthUpperUpLeft", "mouthUpperUpRight", "browDownLeft", "browDownRight", "browInnerUp",
    "browOuterUpLeft", "browOuterUpRight", "cheekPuff", "cheekSquintLeft", "cheekSquintRight", "noseSneerLeft",
    "noseSneerRight", "tongueOut"};

std::vector<std::vector<std::string>> read_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    rows.emplace_back();
    std::istringstream fields(line);
    std::string field;
    while (std::getline(fields, field, ',')) rows.back().push_back(field);
  }
  return rows;
}

TEST(Arkit, TheFiftyTwoNamesInApplesOrder) { EXPECT_EQ(arkit_blendshape_names(), kArkit52); }

TEST(Arkit, EachAuDrivesItsShapesAndNothingElse) {
  const std::map<std::string, std::set<std::string>> expected = {
      {"AU01", {"browInnerUp"}},
      {"AU02", {"browOuterUpLeft", "browOuterUpRight"}},
      {"AU04", {"browDownLeft", "browDownRight"}},
      {"AU05", {"eyeWideLeft", "eyeWideRight"}},
      {"AU06", {"cheekSquintLeft", "cheekSquintRight"}},
      {"AU07", {"eyeSquintLeft", "eyeSquintRight"}},
      {"AU09", {"noseSneerLeft", "noseSneerRight"}},
      {"AU10", {"mouthUpperUpLeft", "mouthUpperUpRight"}},
      {"AU12", {"mouthSmileLeft", "mouthSmileRight"}},
      {"AU14", {"mouthDimpleLeft", "mouthDimpleRight"}},
      {"AU15", {"mouthFrownLeft", "mouthFrownRight"}},
      {"AU17", {"mouthShrugLower"}},
      {"AU20", {"mouthStretchLeft", "mouthStretchRight"}},
      {"AU23", {"mouthPressLeft", "mouthPressRight"}},
      {"AU25", {"mouthLowerDownLeft", "mouthLowerDownRight"}},
      {"AU26", {"jawOpen", "mouthClose"}},
      {"AU45", {"eyeBlinkLeft", "eyeBlinkRight"}},
  };
  for (const auto& [au, shapes] : expected) {
    AuTrack track(k30, {au}, 1);
    track.set_value(0, 0, 2.5f);
    const std::vector<float> w = arkit_weights(track, 0);
    for (std::size_t i = 0; i < w.size(); ++i) {
      if (shapes.count(kArkit52[i]))
        EXPECT_GT(w[i], 0.0f) << au << " should drive " << kArkit52[i];
      else
        EXPECT_EQ(w[i], 0.0f) << au << " should not drive " << kArkit52[i];
    }
  }
  // The weights: intensity / 5, the rig's eye curve, half the lips' parting.
  AuTrack track(k30, {"AU12", "AU25", "AU26", "AU45"}, 1);
  track.set_value(0, 0, 4.0f);
  track.set_value(0, 1, 1.0f);
  track.set_value(0, 2, 3.0f);
  track.set_value(0, 3, 1.25f);
  const std::vector<float> w = arkit_weights(track, 0);
  const auto at = [&](const char* name) { return w[static_cast<std::size_t>(std::find(kArkit52.begin(), kArkit52.end(), name) - kArkit52.begin())]; };
  EXPECT_FLOAT_EQ(at("mouthSmileLeft"), 0.8f);
  EXPECT_FLOAT_EQ(at("jawOpen"), 0.6f);
  EXPECT_FLOAT_EQ(at("mouthClose"), 0.4f);
  EXPECT_FLOAT_EQ(at("mouthLowerDownRight"), 0.1f);
  EXPECT_FLOAT_EQ(at("eyeBlinkLeft"), 0.5f);
}

TEST(Arkit, CsvAndJsonCarryTheSameWeightsAtTheTracksRate) {
  const AuTrack track = real_track();
  const auto rows = read_csv(exported(track, ExportFormat::arkit_csv));
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(track.frames()) + 1);
  std::vector<std::string> header = {"frame", "timestamp"};
  header.insert(header.end(), kArkit52.begin(), kArkit52.end());
  EXPECT_EQ(rows[0], header);
  const json doc = json::parse(exported(track, ExportFormat::arkit_json));
  EXPECT_EQ(doc.at("names").get<std::vector<std::string>>(), kArkit52);
  EXPECT_EQ(doc.at("frame_rate").get<std::string>(), "30000/1001");
  EXPECT_EQ(doc.at("frame_count").get<std::int64_t>(), track.frames());
  ASSERT_EQ(doc.at("frames").size(), static_cast<std::size_t>(track.frames()));
  for (std::int64_t f = 0; f < track.frames(); ++f) {
    const auto& row = rows[static_cast<std::size_t>(f + 1)];
    ASSERT_EQ(row.size(), 54u);
    EXPECT_EQ(std::stoll(row[0]), f + 1);
    EXPECT_NEAR(std::stod(row[1]), f * 1001.0 / 30000, 1e-6);
    const json& frame = doc.at("frames").at(static_cast<std::size_t>(f));
    EXPECT_NEAR(frame.at("time").get<double>(), f * 1001.0 / 30000, 1e-6);
    const std::vector<float> expected = arkit_weights(track, f);
    for (std::size_t i = 0; i < 52; ++i) {
      const double csv = std::stod(row[i + 2]), from_json = frame.at("weights").at(i).get<double>();
      ASSERT_NEAR(csv, expected[i], 5e-5) << kArkit52[i] << " frame " << f;
      ASSERT_NEAR(from_json, csv, 1e-9) << kArkit52[i] << " frame " << f;
      ASSERT_GE(csv, 0.0);
      ASSERT_LE(csv, 1.0);
    }
  }
}

// ---------------------------------------------------------------- Live2D motion3.json

// motion3.schema.json: additionalProperties false everywhere; required keys.
void expect_motion3_schema(const json& doc) {
  const std::set<std::string> top = {"Version", "Meta", "Curves", "UserData"};
  const std::set<std::string> meta = {"Duration", "Fps", "Loop", "AreBeziersRestricted", "FadeInTime", "FadeOutTime",
                                      "CurveCount", "TotalSegmentCount", "TotalPointCount", "UserDataCount",
                                      "TotalUserDataSize"};
  const std::set<std::string> curve = {"Target", "Id", "FadeInTime", "FadeOutTime", "Segments"};
  for (const auto& [key, value] : doc.items()) EXPECT_TRUE(top.count(key)) << key;
  for (const char* key : {"Version", "Meta", "Curves"}) EXPECT_TRUE(doc.contains(key)) << key;
  for (const auto& [key, value] : doc.at("Meta").items()) EXPECT_TRUE(meta.count(key)) << key;
  for (const char* key : {"Duration", "Fps", "CurveCount", "TotalSegmentCount", "TotalPointCount"})
    EXPECT_TRUE(doc.at("Meta").at(key).is_number()) << key;
  for (const json& c : doc.at("Curves")) {
    for (const auto& [key, value] : c.items()) EXPECT_TRUE(curve.count(key)) << key;
    EXPECT_TRUE(c.at("Target").is_string());
    EXPECT_TRUE(c.at("Id").is_string());
    EXPECT_TRUE(c.at("Segments").is_array());
    EXPECT_FALSE(c.at("Segments").empty());  // "Curves can't be empty"
  }
}

// The spec's segment encoding: a first point, then per segment an identifier (0 linear,
// 1 bezier, 2 stepped, 3 inverse stepped) and 1 point (3 for a bezier).
struct Curve {
  std::vector<std::pair<double, double>> points;
  int segments = 0;
};
Curve decode_segments(const json& flat) {
  Curve curve;
  std::size_t i = 0;
  curve.points.emplace_back(flat.at(0).get<double>(), flat.at(1).get<double>());
  for (i = 2; i < flat.size();) {
    const int id = flat.at(i).get<int>();
    EXPECT_TRUE(id >= 0 && id <= 3);
    const int points = id == 1 ? 3 : 1;
    for (int p = 0; p < points; ++p)
      curve.points.emplace_back(flat.at(i + 1 + 2 * p).get<double>(), flat.at(i + 2 + 2 * p).get<double>());
    i += 1 + 2 * static_cast<std::size_t>(points);
    ++curve.segments;
  }
  EXPECT_EQ(i, flat.size());
  return curve;
}

TEST(Live2d, Motion3FollowsTheSchemaAndItsCounts) {
  const AuTrack track = with_au(real_track(), "AU45");
  const json doc = json::parse(exported(track, ExportFormat::live2d_json));
  expect_motion3_schema(doc);
  EXPECT_EQ(doc.at("Version").get<int>(), 3);
  const json& meta = doc.at("Meta");
  EXPECT_NEAR(meta.at("Fps").get<double>(), 30000.0 / 1001, 1e-9);
  EXPECT_NEAR(meta.at("Duration").get<double>(), track.duration_seconds(), 1e-6);
  EXPECT_EQ(meta.at("CurveCount").get<std::size_t>(), doc.at("Curves").size());
  int segments = 0;
  std::size_t points = 0;
  std::vector<std::string> ids;
  for (const json& c : doc.at("Curves")) {
    EXPECT_EQ(c.at("Target").get<std::string>(), "Parameter");
    ids.push_back(c.at("Id").get<std::string>());
    const Curve curve = decode_segments(c.at("Segments"));
    segments += curve.segments;
    points += curve.points.size();
    ASSERT_EQ(curve.points.size(), static_cast<std::size_t>(track.frames()));
    const std::size_t p = ids.size() - 1;
    for (std::int64_t f = 0; f < track.frames(); ++f) {
      const auto [t, v] = curve.points[static_cast<std::size_t>(f)];
      ASSERT_NEAR(t, track.rate().time_of(f), 1e-6);
      ASSERT_NEAR(v, live2d_values(track, f)[p], 5e-5) << ids.back() << " frame " << f;
      ASSERT_GE(v, live2d_parameters()[p].min);
      ASSERT_LE(v, live2d_parameters()[p].max);
    }
  }
  EXPECT_EQ(meta.at("TotalSegmentCount").get<int>(), segments);
  EXPECT_EQ(meta.at("TotalPointCount").get<std::size_t>(), points);
  EXPECT_EQ(ids, (std::vector<std::string>{"ParamMouthOpenY", "ParamMouthForm", "ParamEyeLOpen", "ParamEyeROpen", "ParamCheek"}));
}

TEST(Live2d, ParametersFollowTheirAus) {
  AuTrack track(k30, {"AU06", "AU12", "AU15", "AU25", "AU26", "AU45"}, 1);
  auto values = [&] { return live2d_values(track, 0); };
  EXPECT_EQ(values(), (std::vector<float>{0, 0, 1, 1, 0}));
  track.set_value(0, 4, 1.5f);
  track.set_value(0, 3, 3.0f);
  EXPECT_FLOAT_EQ(values()[0], 1.0f);  // (1.5 + 1.5) / 3
  track.set_value(0, 1, 1.5f);
  EXPECT_FLOAT_EQ(values()[1], 0.5f);
  track.set_value(0, 2, 5.0f);
  EXPECT_FLOAT_EQ(values()[1], -1.0f);  // a frown, clamped
  track.set_value(0, 5, 2.0f);
  EXPECT_EQ(values()[2], 0.0f);
  EXPECT_EQ(values()[3], 0.0f);
  track.set_value(0, 0, 2.5f);
  EXPECT_FLOAT_EQ(values()[4], 0.5f);
}

TEST(Live2d, AOneFrameTrackIsOnePointPerCurve) {
  const AuTrack track(k30, {"AU26"}, 1);
  const json doc = json::parse(exported(track, ExportFormat::live2d_json));
  expect_motion3_schema(doc);
  EXPECT_EQ(doc.at("Meta").at("TotalSegmentCount").get<int>(), 0);
  EXPECT_EQ(doc.at("Meta").at("TotalPointCount").get<int>(), 5);
}

// ---------------------------------------------------------------- names and files

TEST(ExportFiles, FormatNamesAndRequests) {
  for (const ExportFormat f : export_formats()) EXPECT_EQ(parse_export_format(to_string(f)), f);
  EXPECT_EQ(export_suffix(ExportFormat::live2d_json), ".motion3.json");
  const ExportRequest r = parse_export_request("rhubarb-tsv:out/cues.tsv");
  EXPECT_EQ(r.format, ExportFormat::rhubarb_tsv);
  EXPECT_EQ(r.file, "out/cues.tsv");
  EXPECT_EQ(parse_export_request("arkit-json:C:x.json").file, "C:x.json");  // only the first colon splits
  for (const char* bad : {"rhubarb-tsv", "rhubarb-tsv:", "papagayo:x.dat", ":x.tsv"}) EXPECT_THROW(parse_export_request(bad), UsageError) << bad;
}

TEST(ExportFiles, WrittenAtomicallyAndNeverOverAnExistingFile) {
  testing::ScratchDir dir;
  const AuTrack track = mouth_track({{0.5, 1, 1}});
  write_export(track, ExportFormat::rhubarb_tsv, {}, dir / "cues.tsv", Overwrite::refuse);
  std::ifstream in(dir / "cues.tsv");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), exported(track, ExportFormat::rhubarb_tsv));
  EXPECT_THROW(write_export(track, ExportFormat::rhubarb_tsv, {}, dir / "cues.tsv", Overwrite::refuse), OutputError);
  EXPECT_NO_THROW(write_export(track, ExportFormat::arkit_csv, {}, dir / "cues.tsv", Overwrite::allow));
  EXPECT_THROW(write_export(track, ExportFormat::arkit_csv, {}, dir / "missing" / "a.csv", Overwrite::refuse), OutputError);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);  // no temporary left
}

}  // namespace
}  // namespace voiceface::exports
