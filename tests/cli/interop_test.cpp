// Outputs that editors and engines take, end to end through build/voiceface on real
// RAVDESS takes: transparent MOV (ProRes 4444) and WebM (VP9) read back by the ffmpeg
// command line (alphaextract, and overlay onto a test picture, checked for halos at the
// face's outline), RGBA PNG frames, batch outputs named for their format, the exports, the
// expression knobs (each changes what it must and nothing else) and the run record that
// reproduces a render.
#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/cli_support.h"

namespace voiceface::testing {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

// A take cut to `seconds` with its OpenFace track: quick, and still real speech and faces.
struct Clip {
  fs::path audio, track;
};
Clip short_clip(const ScratchDir& dir, double seconds = 1.0) {
  const RavdessTake take = shortest_take();
  return {audio_excerpt(take.audio, seconds, dir / "take.wav"), take.labels};
}

std::string frame_name(int n) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06d.png", n);
  return name;
}

// The CSV voiceface wrote, as columns by name.
std::map<std::string, std::vector<double>> read_track(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string field; std::getline(header, field, ',');) names.push_back(field.substr(field.find_first_not_of(' ')));
  std::map<std::string, std::vector<double>> columns;
  while (std::getline(in, line)) {
    std::stringstream row(line);
    std::size_t i = 0;
    for (std::string field; std::getline(row, field, ','); ++i) columns[names.at(i)].push_back(std::stod(field));
  }
  return columns;
}

// ---------------------------------------------------------------- transparent video

// A light outline on a light picture: a dark fringe (colour premultiplied but stored as
// straight) would show there as edge pixels darker than both.
constexpr const char* kLightStyle = R"({"base": "friendly", "colours": {"outline": "#f0ebe0", "hair": "#e8dcc8"}})";
constexpr const char* kPicture = "0xdcd2c0";  // the test picture: light beige

struct Transparent {
  std::string format;
  int alpha_tolerance;   // VP9 codes its alpha plane lossily
  int colour_tolerance;  // grey levels; VP9 at the default CRF rings at sharp edges
  int off_per_mille;     // outline pixels allowed further than that from the truth
};

class TransparentVideo : public ::testing::TestWithParam<Transparent> {};

TEST_P(TransparentVideo, AlphaIsCleanTheSoundIsInSyncAndOverlayLeavesNoHalo) {
  const Transparent t = GetParam();
  ScratchDir dir;
  const Clip clip = short_clip(dir);
  write_text(dir / "light.json", kLightStyle);
  const fs::path video = dir / ("face." + t.format);
  const auto render = [&](const std::string& background, const fs::path& frames, const fs::path& out = {}) {
    std::vector<std::string> a = {"render", "--track", clip.track.string(), "--audio", clip.audio.string(),
                                  "--size", "160x160", "--style", (dir / "light.json").string(),
                                  "--background", background, "--png-dir", frames.string()};
    if (!out.empty()) a.insert(a.end(), {"-o", out.string()});
    return a;
  };
  const std::vector<std::string> args = render("transparent", dir / "frames", video);
  const RunResult run = run_voiceface(args);
  ASSERT_EQ(run.exit_code, 0) << show(args, run);

  // The streams: the container's codecs with alpha, every frame, audio and video together.
  const Wav wav = read_wav(clip.audio);
  const std::int64_t frames = frames_covering(wav.frames(), wav.sample_rate, FrameRate{30, 1});
  const Mp4Info info = probe_mp4(video);
  ASSERT_TRUE(info.video() && info.audio());
  EXPECT_EQ(info.video()->codec_name, t.format == "mov" ? "prores" : "vp9");
  EXPECT_EQ(info.audio()->codec_name, t.format == "mov" ? "pcm_s16le" : "opus");
  EXPECT_TRUE(info.video()->alpha) << info.video()->decoded_pix_fmt;
  EXPECT_EQ(info.video()->decoded_frames, frames);
  EXPECT_DOUBLE_EQ(info.video()->first_frame_time, 0.0);
  EXPECT_NEAR(info.audio()->first_frame_time, 0.0, 1e-9);
  const double video_seconds = frames / 30.0, audio_seconds = static_cast<double>(info.audio()->decoded_samples) / 48000;
  EXPECT_NEAR(audio_seconds, wav.seconds(), 1e-3);
  EXPECT_GE(video_seconds, audio_seconds - 1e-6);
  EXPECT_LT(video_seconds - audio_seconds, 1.0 / 30);  // the video covers the audio, within a frame
  EXPECT_NEAR(info.duration, video_seconds, t.format == "mov" ? 1e-6 : 0.008);

  // The alpha plane as ffmpeg extracts it: 0 around the face, 255 on it, edges between.
  const std::vector<std::string> decoder =
      t.format == "webm" ? std::vector<std::string>{"-c:v", "libvpx-vp9"} : std::vector<std::string>{};
  std::vector<std::string> extract = {"-v", "error"};
  extract.insert(extract.end(), decoder.begin(), decoder.end());
  extract.insert(extract.end(), {"-i", video.string(), "-vf", "alphaextract", "-frames:v", "3", "-pix_fmt", "gray",
                                 (dir / "alpha_%03d.png").string()});
  const RunResult extracted = run_program("ffmpeg", extract);
  ASSERT_EQ(extracted.exit_code, 0) << extracted.err;
  for (int n = 1; n <= 3; ++n) {
    char name[32];
    std::snprintf(name, sizeof name, "alpha_%03d.png", n);
    const cv::Mat alpha = cv::imread((dir / name).string(), cv::IMREAD_GRAYSCALE);
    const cv::Mat ours = cv::imread((dir / "frames" / frame_name(n)).string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(ours.type(), CV_8UC4);
    ASSERT_EQ(alpha.size(), ours.size());
    EXPECT_EQ(alpha.at<std::uint8_t>(2, 2), 0);                 // a corner: background
    EXPECT_EQ(alpha.at<std::uint8_t>(80, 80), 255);             // the middle of the face
    int background = 0, face = 0, edges = 0, off = 0;
    for (int y = 0; y < alpha.rows; ++y)
      for (int x = 0; x < alpha.cols; ++x) {
        const int a = alpha.at<std::uint8_t>(y, x), expected = ours.at<cv::Vec4b>(y, x)[3];
        background += a == 0;
        face += a == 255;
        edges += a > 0 && a < 255;
        off += std::abs(a - expected) > t.alpha_tolerance;
      }
    EXPECT_GT(background, 160 * 160 / 5) << name;
    EXPECT_GT(face, 160 * 160 / 5) << name;
    EXPECT_GT(edges, 100) << name;  // anti-aliased, not cut out
    EXPECT_LT(off, 160 * 160 / 200) << name << ": the alpha differs from the frames drawn";
  }

  // ffmpeg's overlay composites the video over the test picture. At the face's outline
  // (where ffmpeg's alpha is strictly between 0 and 255) each pixel must be what the face
  // drawn straight onto that picture shows, and lie between the face's own colour and the
  // picture's, never darker than both. The face's colour there comes from the face drawn
  // over black (its premultiplied colour) divided by ffmpeg's alpha: nothing of the
  // product's matting is taken on trust.
  std::vector<std::string> overlay = {"-v", "error", "-f", "lavfi", "-i",
                                      std::string("color=c=") + kPicture + ":s=160x160:r=30"};
  overlay.insert(overlay.end(), decoder.begin(), decoder.end());
  overlay.insert(overlay.end(), {"-i", video.string(), "-filter_complex", "[0][1]overlay=shortest=1", "-frames:v", "3",
                                 (dir / "over_%03d.png").string()});
  const RunResult composited = run_program("ffmpeg", overlay);
  ASSERT_EQ(composited.exit_code, 0) << composited.err;
  for (const auto& [background, frame_dir] : {std::pair<std::string, std::string>{"#" + std::string(kPicture).substr(2), "truth"},
                                              std::pair<std::string, std::string>{"#000000", "black"}}) {
    const std::vector<std::string> opaque = render(background, dir / frame_dir);
    const RunResult drawn = run_voiceface(opaque);
    ASSERT_EQ(drawn.exit_code, 0) << show(opaque, drawn);
  }
  const auto grey = [](const cv::Mat& bgr) {
    cv::Mat g;
    cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
    return g;
  };
  const int picture = grey(cv::Mat(1, 1, CV_8UC3, cv::Scalar(0xc0, 0xd2, 0xdc))).at<std::uint8_t>(0, 0);
  int edge_pixels = 0, off_truth = 0, darker = 0, wrong_would_fail = 0;
  double truth_error = 0, signed_error = 0;
  for (int n = 1; n <= 3; ++n) {
    char name[32];
    std::snprintf(name, sizeof name, "over_%03d.png", n);
    const cv::Mat over = grey(cv::imread((dir / name).string(), cv::IMREAD_COLOR));
    const cv::Mat truth = grey(read_png(dir / "truth" / frame_name(n)));
    const cv::Mat premultiplied = grey(read_png(dir / "black" / frame_name(n)));
    std::snprintf(name, sizeof name, "alpha_%03d.png", n);
    const cv::Mat alpha = cv::imread((dir / name).string(), cv::IMREAD_GRAYSCALE);
    for (int y = 0; y < 160; ++y)
      for (int x = 0; x < 160; ++x) {
        const int a = alpha.at<std::uint8_t>(y, x);
        if (a < 24 || a > 232) continue;  // the outline's anti-aliased pixels
        ++edge_pixels;
        const int c = over.at<std::uint8_t>(y, x), g = truth.at<std::uint8_t>(y, x);
        const double face = std::min(255.0, premultiplied.at<std::uint8_t>(y, x) * 255.0 / a);
        truth_error += std::abs(c - g);
        signed_error += c - g;
        off_truth += std::abs(c - g) > t.colour_tolerance;
        darker += c < std::min(face, double(picture)) - t.colour_tolerance;
        // What a fringe looks like: the colour premultiplied twice (stored premultiplied,
        // composited as straight): the test must see it.
        wrong_would_fail += a / 255.0 * premultiplied.at<std::uint8_t>(y, x) + (1 - a / 255.0) * picture <
                            std::min(face, double(picture)) - t.colour_tolerance;
      }
  }
  // For people: how close the composite came. Not asserted beyond the checks below.
  std::fprintf(stderr, "[ halo ] %s: %d outline pixels, mean |error| %.2f, mean error %+.2f, %d off, %d darker\n",
               t.format.c_str(), edge_pixels, truth_error / std::max(edge_pixels, 1), signed_error / std::max(edge_pixels, 1),
               off_truth, darker);
  ASSERT_GT(edge_pixels, 200);
  EXPECT_LT(truth_error / edge_pixels, t.colour_tolerance / 2.0) << "the composite against the face drawn over the picture";
  EXPECT_LE(off_truth, edge_pixels * t.off_per_mille / 1000) << off_truth << " of " << edge_pixels << " outline pixels";
  EXPECT_LE(darker, edge_pixels / 100) << darker << " of " << edge_pixels << " outline pixels darker than face and picture";
  EXPECT_GT(wrong_would_fail, edge_pixels / 10);  // the check has teeth
}

INSTANTIATE_TEST_SUITE_P(Formats, TransparentVideo,
                         ::testing::Values(Transparent{"mov", 1, 6, 10}, Transparent{"webm", 12, 20, 50}),
                         [](const auto& test) { return test.param.format; });

TEST(TransparentOutputs, PngFramesAreRgbaAndTheSheetIsOverACheckerboard) {
  ScratchDir dir;
  const Clip clip = short_clip(dir, 0.3);
  const std::vector<std::string> args = {"render", "--track", clip.track.string(), "--audio", clip.audio.string(),
                                         "--size", "128x96", "--background", "transparent",
                                         "--png-dir", (dir / "frames").string(), "--contact-sheet",
                                         (dir / "sheet.png").string()};
  const RunResult run = run_voiceface(args);
  ASSERT_EQ(run.exit_code, 0) << show(args, run);
  EXPECT_EQ(list_dir(dir / "frames").size(), 9u);
  const cv::Mat frame = cv::imread((dir / "frames" / frame_name(1)).string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(frame.type(), CV_8UC4);
  EXPECT_EQ(frame.at<cv::Vec4b>(0, 0)[3], 0);
  EXPECT_EQ(frame.at<cv::Vec4b>(48, 64)[3], 255);
  const cv::Mat sheet = cv::imread((dir / "sheet.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(sheet.type(), CV_8UC3);
  // The checkerboard's two greys show where the frames are transparent.
  EXPECT_GT(count_near(sheet, {153, 153, 153}, 0), 100);
  EXPECT_GT(count_near(sheet, {204, 204, 204}, 0), 100);
}

// ---------------------------------------------------------------- batch

TEST(InteropBatch, OutputsMirrorNamesWithTheFormatsExtensionAndExportsBesideThem) {
  ScratchDir dir;
  fs::create_directories(dir / "in" / "a");
  audio_excerpt(shortest_take().audio, 0.6, dir / "in" / "x.wav");
  audio_excerpt(second_shortest_take().audio, 0.6, dir / "in" / "a" / "y.wav");
  const std::vector<std::string> args = {"batch", (dir / "in").string(), "--out-dir", (dir / "out").string(),
                                         "--format", "webm", "--background", "transparent", "--size", "96x96",
                                         "--export", "rhubarb-tsv", "--export", "arkit-json", "--export",
                                         "live2d-json", "--smoothing", "40", "--jobs", "1"};
  const RunResult run = run_voiceface(args);
  ASSERT_EQ(run.exit_code, 0) << show(args, run);
  EXPECT_EQ(list_dir(dir / "out"), (std::vector<std::string>{"a", "x.arkit.json", "x.motion3.json", "x.rhubarb.tsv",
                                                             "x.voiceface.json", "x.webm"}));
  EXPECT_EQ(list_dir(dir / "out" / "a"), (std::vector<std::string>{"y.arkit.json", "y.motion3.json", "y.rhubarb.tsv",
                                                                   "y.voiceface.json", "y.webm"}));
  EXPECT_TRUE(probe_mp4(dir / "out" / "a" / "y.webm").video()->alpha);
  const json arkit = json::parse(read_bytes(dir / "out" / "x.arkit.json"));
  EXPECT_EQ(arkit.at("frames").size(), static_cast<std::size_t>(probe_mp4(dir / "out" / "x.webm").video()->decoded_frames));
  const json record = json::parse(read_bytes(dir / "out" / "x.voiceface.json"));
  EXPECT_EQ(record.at("expression").at("smoothing_ms").get<double>(), 40.0);

  // A transparent batch into MP4s is refused before any work.
  const std::vector<std::string> mp4 = {"batch", (dir / "in").string(), "--out-dir", (dir / "out2").string(),
                                        "--background", "transparent"};
  const RunResult refused = run_voiceface(mp4);
  EXPECT_EQ(refused.exit_code, 2) << show(mp4, refused);
  EXPECT_NE(refused.err.find("--format mov or webm"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(dir / "out2"));
}

// ---------------------------------------------------------------- exports

TEST(InteropExports, PredictWritesEveryFormatOfTheTrackItWrites) {
  ScratchDir dir;
  const fs::path audio = audio_excerpt(shortest_take().audio, 1.2, dir / "take.wav");
  const std::vector<std::string> args = {
      "predict", audio.string(), "-o", (dir / "t.csv").string(),
      "--export", "rhubarb-tsv:" + (dir / "c.tsv").string(), "--export", "rhubarb-json:" + (dir / "c.json").string(),
      "--export", "rhubarb-xml:" + (dir / "c.xml").string(), "--export", "arkit-csv:" + (dir / "a.csv").string(),
      "--export", "arkit-json:" + (dir / "a.json").string(), "--export", "live2d-json:" + (dir / "m.motion3.json").string()};
  const RunResult run = run_voiceface(args);
  ASSERT_EQ(run.exit_code, 0) << show(args, run);
  EXPECT_EQ(list_dir(dir.path()), (std::vector<std::string>{"a.csv", "a.json", "c.json", "c.tsv", "c.xml",
                                                            "m.motion3.json", "t.csv", "take.wav"}));  // no record: no knob
  const auto track = read_track(dir / "t.csv");
  const std::size_t frames = track.at("AU26_r").size();
  // ARKit's jawOpen is the track's AU26 / 5, frame for frame; the track's rate is kept.
  std::ifstream in(dir / "a.csv");
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("frame,timestamp,eyeBlinkLeft,", 0), 0u);
  std::vector<std::string> names;
  std::stringstream hs(header);
  for (std::string f; std::getline(hs, f, ',');) names.push_back(f);
  const std::size_t jaw = static_cast<std::size_t>(std::find(names.begin(), names.end(), "jawOpen") - names.begin());
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream ls(line);
    for (std::string f; std::getline(ls, f, ',');) fields.push_back(f);
    EXPECT_NEAR(std::stod(fields.at(jaw)), track.at("AU26_r").at(rows) / 5, 0.002) << "frame " << rows;
    EXPECT_NEAR(std::stod(fields.at(1)), track.at("timestamp").at(rows), 0.0006);
    ++rows;
  }
  EXPECT_EQ(rows, frames);
  const json live2d = json::parse(read_bytes(dir / "m.motion3.json"));
  EXPECT_EQ(live2d.at("Meta").at("TotalPointCount").get<std::size_t>(), 5 * frames);
  const json cues = json::parse(read_bytes(dir / "c.json"));
  EXPECT_EQ(cues.at("metadata").at("soundFile").get<std::string>(), fs::absolute(audio).string());
  EXPECT_NEAR(cues.at("metadata").at("duration").get<double>(), 1.2, 0.011);
  EXPECT_EQ(read_bytes(dir / "c.tsv").rfind("0.00\t", 0), 0u);
}

TEST(InteropExports, AnExportThatExistsIsRefusedBeforeAnyWork) {
  ScratchDir dir;
  const Clip clip = short_clip(dir, 0.3);
  write_text(dir / "cues.tsv", "mine");
  const std::vector<std::string> args = {"render", "--track", clip.track.string(), "--audio", clip.audio.string(),
                                         "-o", (dir / "face.mp4").string(), "--export",
                                         "rhubarb-tsv:" + (dir / "cues.tsv").string()};
  const RunResult run = run_voiceface(args);
  EXPECT_EQ(run.exit_code, 4) << show(args, run);
  EXPECT_NE(run.err.find("cues.tsv: already exists"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir / "face.mp4"));
  EXPECT_EQ(read_bytes(dir / "cues.tsv"), "mine");
}

// ---------------------------------------------------------------- the knobs

class Knobs : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    dir_ = new ScratchDir;
    audio_ = new fs::path(audio_excerpt(shortest_take().audio, 1.5, *dir_ / "take.wav"));
    baseline_ = new std::map<std::string, std::vector<double>>(predict({}, "baseline"));
  }
  static void TearDownTestSuite() {
    delete baseline_;
    delete audio_;
    delete dir_;
  }
  // The track predict writes with these knobs, and its record (null without one).
  static std::map<std::string, std::vector<double>> predict(const std::vector<std::string>& knobs, const std::string& name,
                                                            json* record = nullptr) {
    std::vector<std::string> args = {"predict", audio_->string(), "-o", (*dir_ / (name + ".csv")).string()};
    args.insert(args.end(), knobs.begin(), knobs.end());
    const RunResult run = run_voiceface(args);
    EXPECT_EQ(run.exit_code, 0) << show(args, run);
    const fs::path record_file = *dir_ / (name + ".voiceface.json");
    EXPECT_EQ(fs::exists(record_file), !knobs.empty()) << "a record is written exactly when a knob is set";
    if (record && fs::exists(record_file)) *record = json::parse(read_bytes(record_file));
    return read_track(*dir_ / (name + ".csv"));
  }
  // Every column but `changed` equal to the baseline's; each of `changed` different. (The
  // presence columns, AUxx_c, follow their intensities and are not compared.)
  static void expect_changes(const std::map<std::string, std::vector<double>>& track, const std::set<std::string>& changed) {
    for (const auto& [name, values] : *baseline_) {
      if (name.size() > 2 && name.compare(name.size() - 2, 2, "_c") == 0) continue;
      ASSERT_TRUE(track.count(name)) << name;
      if (changed.count(name))
        EXPECT_NE(track.at(name), values) << name << " should change";
      else
        EXPECT_EQ(track.at(name), values) << name << " should not change";
    }
  }
  static inline ScratchDir* dir_ = nullptr;
  static inline fs::path* audio_ = nullptr;
  static inline std::map<std::string, std::vector<double>>* baseline_ = nullptr;
};

TEST_F(Knobs, SmileBiasMovesTheSmileAndNothingElse) {
  json record;
  const auto track = predict({"--smile-bias", "0.4"}, "smile", &record);
  expect_changes(track, {"AU06_r", "AU12_r"});
  for (std::size_t f = 0; f < track.at("AU12_r").size(); ++f)
    EXPECT_NEAR(track.at("AU12_r")[f], std::min(5.0, baseline_->at("AU12_r")[f] + 1.0), 0.011);
  EXPECT_EQ(record.at("expression").at("smile_bias").get<double>(), 0.4);
}

TEST_F(Knobs, SmoothingSmoothsEveryAuButChangesNoFrameOrTime) {
  const auto track = predict({"--smoothing", "80"}, "smooth");
  expect_changes(track, {"AU06_r", "AU12_r", "AU25_r", "AU26_r"});
  EXPECT_EQ(track.at("timestamp"), baseline_->at("timestamp"));
  const auto roughness = [](const std::vector<double>& v) {
    double sum = 0;
    for (std::size_t i = 1; i < v.size(); ++i) sum += std::abs(v[i] - v[i - 1]);
    return sum;
  };
  EXPECT_LT(roughness(track.at("AU26_r")), 0.8 * roughness(baseline_->at("AU26_r")));
}

TEST_F(Knobs, MouthOnlyHoldsTheUpperFaceAndKeepsTheMouth) {
  const auto track = predict({"--mouth-only"}, "mouth");
  expect_changes(track, {"AU06_r"});
  for (const double v : track.at("AU06_r")) EXPECT_EQ(v, 0.0);
  ASSERT_TRUE(track.count("AU45_r"));  // eyes held open: no procedural blinks on re-render
  for (const double v : track.at("AU45_r")) EXPECT_EQ(v, 0.0);
}

TEST_F(Knobs, NoBlinksAndBlinkRateOnlyTouchTheEyes) {
  const auto open = predict({"--no-blinks"}, "open");
  expect_changes(open, {});
  for (const double v : open.at("AU45_r")) EXPECT_EQ(v, 0.0);
  json record;
  const auto blinking = predict({"--blink-rate", "60", "--seed", "2"}, "blinking", &record);
  expect_changes(blinking, {});
  int closed = 0;
  for (const double v : blinking.at("AU45_r")) closed += v >= 2.0;
  EXPECT_GE(closed, 1);  // 1.5 s at a blink a second
  EXPECT_EQ(record.at("expression").at("blink_rate").get<double>(), 60.0);
  EXPECT_EQ(record.at("look").at("seed").get<int>(), 2);
}

TEST(KnobsInPixels, NoBlinksChangesOnlyTheEyes) {
  ScratchDir dir;
  const RavdessTake take = shortest_take();  // the actor blinks in this take (AU45 in the track)
  const auto render = [&](const std::string& name, const std::vector<std::string>& knobs) {
    std::vector<std::string> args = {"render", "--track", take.labels.string(), "--audio", take.audio.string(),
                                     "--size", "128x128", "--png-dir", (dir / name).string()};
    args.insert(args.end(), knobs.begin(), knobs.end());
    const RunResult run = run_voiceface(args);
    EXPECT_EQ(run.exit_code, 0) << show(args, run);
  };
  render("default", {});
  render("open", {"--no-blinks"});
  int differing_frames = 0;
  cv::Rect box;
  for (const std::string& name : list_dir(dir / "default")) {
    const cv::Mat a = read_png(dir / "default" / name), b = read_png(dir / "open" / name);
    if (count_differing(a, b) == 0) continue;
    ++differing_frames;
    box |= differing_box(a, b);
  }
  EXPECT_GT(differing_frames, 0);  // the blinks are gone ...
  // ... and nothing moved but the eyes: the eye line of the 128-pixel face, well above the mouth.
  EXPECT_GE(box.y, 40) << box;
  EXPECT_LE(box.y + box.height, 80) << box;
}

// ---------------------------------------------------------------- the record reproduces the render

TEST(RunRecord, ItsArgumentsMakeTheSameOutputsAgain) {
  ScratchDir dir;
  const fs::path audio = audio_excerpt(shortest_take().audio, 0.8, dir / "take.wav");
  fs::create_directories(dir / "first");
  const std::vector<std::string> args = {"make", audio.string(), "-o", (dir / "first" / "face.mp4").string(),
                                         "--png-dir", (dir / "first" / "frames").string(), "--save-track",
                                         (dir / "first" / "face.csv").string(), "--size", "96x96", "--smile-bias",
                                         "-0.3", "--smoothing", "50", "--blink-rate", "30", "--seed", "5",
                                         "--gain", "AU26=1.4"};
  const RunResult run = run_voiceface(args);
  ASSERT_EQ(run.exit_code, 0) << show(args, run);
  const json record = json::parse(read_bytes(dir / "first" / "face.voiceface.json"));
  EXPECT_EQ(record.at("command").get<std::string>(), "make");
  // The recorded arguments, with the outputs moved to a second directory.
  std::vector<std::string> again = record.at("arguments").get<std::vector<std::string>>();
  for (std::string& a : again) {
    const auto at = a.find("/first/");
    if (at != std::string::npos) a.replace(at, 7, "/second/");
  }
  fs::create_directories(dir / "second");
  const RunResult rerun = run_voiceface(again);
  ASSERT_EQ(rerun.exit_code, 0) << show(again, rerun);
  EXPECT_EQ(read_bytes(dir / "second" / "face.csv"), read_bytes(dir / "first" / "face.csv"));
  const std::vector<std::string> frames = list_dir(dir / "first" / "frames");
  ASSERT_EQ(list_dir(dir / "second" / "frames"), frames);
  for (const std::string& f : frames)
    EXPECT_EQ(count_differing(read_png(dir / "first" / "frames" / f), read_png(dir / "second" / "frames" / f)), 0) << f;
  EXPECT_TRUE(fs::exists(dir / "second" / "face.voiceface.json"));
}

}  // namespace
}  // namespace voiceface::testing
