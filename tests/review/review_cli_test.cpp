// `voiceface review build` and `review score` as a user runs them, on short excerpts of
// real fixture takes: the kit's layout, its blinding (file names, ffprobe's view of every
// stimulus, the page's text), the stimuli's format, the trap's offset in the pictures,
// the key against the orders, the side-by-side designs, scoring end to end, and bad input
// with its exit codes.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "mux/mp4_probe.h"
#include "support/test_support.h"

namespace voiceface::testing {
namespace {
namespace fs = std::filesystem;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::vector<std::vector<std::string>> read_csv(const fs::path& path) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(read_text(path));
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream f(line);
    std::string field;
    while (std::getline(f, field, ',')) fields.push_back(field);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    rows.push_back(fields);
  }
  return rows;
}

std::string show(const std::vector<std::string>& args, const RunResult& r) {
  std::string line = "voiceface";
  for (const auto& a : args) line += " " + a;
  return line + "\nexit " + std::to_string(r.exit_code) + "\nstderr: " + r.err;
}

// Three takes cut to 1.5 s, under names a rater must never see, a clip list, and the acr
// kit most cases read. CTest runs every case in a process of its own, two at a time, so
// the kit is built once into the build tree, under a lock, and rebuilt when voiceface is
// newer than it; what a case writes goes to its own scratch folder.
class ReviewKit : public ::testing::Test {
protected:
  static void SetUpTestSuite() {
    scratch_ = new ScratchDir;
    fixture_ = binary_dir() / "tests" / "review" / "cli-fixture";
    fs::create_directories(fixture_);
    const int lock = ::open((fixture_.string() + ".lock").c_str(), O_CREAT | O_RDWR, 0644);
    ASSERT_GE(lock, 0);
    ASSERT_EQ(::flock(lock, LOCK_EX), 0);
    const fs::path ready = fixture_ / "ready";
    std::error_code ec;
    // Fresh when written after the last build of voiceface and of this test program.
    const bool fresh = fs::exists(ready, ec) && fs::last_write_time(ready, ec) > fs::last_write_time(binary_dir() / "voiceface", ec) &&
                       fs::last_write_time(ready, ec) > fs::last_write_time(fs::read_symlink("/proc/self/exe", ec), ec);
    if (!fresh) make_fixture();
    ::flock(lock, LOCK_UN);
    ::close(lock);
    const auto takes = ravdess_takes();
    for (int i = 0; i < 3; ++i) track_stems_.push_back(takes[static_cast<std::size_t>(i) * 2].labels.stem().string());
  }
  static void make_fixture() {
    for (const auto& entry : fs::directory_iterator(fixture_)) fs::remove_all(entry.path());
    const auto takes = ravdess_takes();
    std::string list = "audio,track\n";
    const char* names[] = {"clipalpha", "clipbravo", "clipcharlie"};
    for (int i = 0; i < 3; ++i) {
      const fs::path wav = fixture_ / (std::string(names[i]) + ".wav");
      const RunResult cut = run_program("sox", {takes[static_cast<std::size_t>(i) * 2].audio.string(), wav.string(), "trim", "0", "1.5"});
      ASSERT_EQ(cut.exit_code, 0) << cut.err;
      list += wav.filename().string() + "," + takes[static_cast<std::size_t>(i) * 2].labels.string() + "\n";
    }
    write_text(fixture_ / "clips.csv", list);
    // The built-in model's file, named as a condition spec would name a trained model.
    fs::copy_file(source_dir() / "src" / "model" / "default" / "voiceface-default.vfm", fixture_ / "cnnlstmnet.vfm");
    const std::vector<std::string> extra{"--condition", "GroundTruth=truth", "--condition", "OurNet=model:",
                                         "--condition", "CnnLstmNet=model:" + (fixture_ / "cnnlstmnet.vfm").string(),
                                         "--condition", "LoudBase=loudness", "--trap", "LateAudio=offset:+300",
                                         "--trap", "FrozenFace=still", "--question", "fit=How well does the mouth fit the voice?"};
    const RunResult r = build(fixture_ / "kit", extra);
    ASSERT_EQ(r.exit_code, 0) << show(extra, r);
    write_text(fixture_ / "ready", "");
  }
  static void TearDownTestSuite() { delete scratch_; }
  // This case's own folder, and the shared fixture's.
  static fs::path dir() { return scratch_->path(); }
  static fs::path clips() { return fixture_ / "clips.csv"; }

  static RunResult build(const fs::path& kit, std::vector<std::string> extra) {
    std::vector<std::string> args{"--quiet", "review", "build", "--out", kit.string(), "--clips", clips().string(),
                                  "--size", "128x128", "--raters", "4", "--seed", "3"};
    args.insert(args.end(), extra.begin(), extra.end());
    return run_voiceface(args);
  }

  static fs::path acr_kit() { return fixture_ / "kit"; }

  // Everything a rater could read that must not give a condition away.
  static std::vector<std::string> secrets() {
    std::vector<std::string> words{"groundtruth", "ournet", "cnnlstmnet", "loudbase", "lateaudio", "frozenface",
                                   "truth", "model", "loudness", "still", "offset", "trap", "voiceface-default",
                                   "clipalpha", "clipbravo", "clipcharlie", "actor", "ravdess", "openface"};
    for (const auto& stem : track_stems_) words.push_back(stem);
    return words;
  }

  static ScratchDir* scratch_;
  static fs::path fixture_;
  static std::vector<std::string> track_stems_;
};
ScratchDir* ReviewKit::scratch_ = nullptr;
fs::path ReviewKit::fixture_;
std::vector<std::string> ReviewKit::track_stems_;

TEST_F(ReviewKit, LayoutKeyAndOrders) {
  const fs::path kit = acr_kit();
  ASSERT_TRUE(fs::is_regular_file(kit / "raters" / "index.html"));
  for (const char* f : {"key.csv", "orders.csv", "kit.json", "README.md"})
    EXPECT_TRUE(fs::is_regular_file(kit / "experimenter" / f)) << f;
  // No temporary folder is left beside the kit.
  for (const auto& entry : fs::directory_iterator(kit.parent_path()))
    EXPECT_NE(entry.path().filename().string()[0], '.') << entry.path();

  const auto key = read_csv(kit / "experimenter" / "key.csv");
  ASSERT_EQ(key[0], (std::vector<std::string>{"stimulus", "clip", "condition", "left", "right", "trap", "expected"}));
  ASSERT_EQ(key.size(), 1u + 3 * 4 + 2);
  std::set<std::string> traps;
  std::map<std::string, int> per_condition;
  for (std::size_t i = 1; i < key.size(); ++i) {
    EXPECT_TRUE(fs::is_regular_file(kit / "raters" / "stimuli" / (key[i][0] + ".mp4"))) << key[i][0];
    per_condition[key[i][2]]++;
    if (key[i][5] == "yes") {
      traps.insert(key[i][0]);
      EXPECT_EQ(key[i][6], "1-2");
    }
  }
  EXPECT_EQ(per_condition["GroundTruth"], 3);
  EXPECT_EQ(per_condition["LoudBase"], 3);
  EXPECT_EQ(traps.size(), 2u);

  const auto manifest = nlohmann::json::parse(read_text(kit / "experimenter" / "kit.json"));
  ASSERT_EQ(manifest["orders"].size(), 4u);
  for (const auto& [rater, order] : manifest["orders"].items()) {
    ASSERT_EQ(order.size(), 14u) << rater;
    std::set<std::string> seen;
    int trap_count = 0;
    for (const auto& id : order) {
      seen.insert(id.get<std::string>());
      trap_count += traps.count(id.get<std::string>()) ? 1 : 0;
    }
    EXPECT_EQ(seen.size(), 14u) << rater << " sees a stimulus twice";
    EXPECT_EQ(trap_count, 2) << rater << " misses a trap";
  }
  // The balance: with 4 conditions and 4 raters, each condition once at each position.
  std::map<std::string, std::string> condition_of;
  for (std::size_t i = 1; i < key.size(); ++i) condition_of[key[i][0]] = key[i][2];
  for (std::size_t p = 0; p < 14; ++p) {
    std::set<std::string> at_p;
    for (const auto& [rater, order] : manifest["orders"].items()) at_p.insert(condition_of[order[p].get<std::string>()]);
    EXPECT_TRUE(at_p.size() == 4u || at_p.size() <= 2u) << "position " << p + 1;  // 4 conditions, or trap slots
  }
  // orders.csv says the same as kit.json.
  const auto orders = read_csv(kit / "experimenter" / "orders.csv");
  EXPECT_EQ(orders.size(), 1u + 4 * 14);
  EXPECT_EQ(orders[1][2], manifest["orders"]["r01"][0].get<std::string>());
  const std::string readme = read_text(kit / "experimenter" / "README.md");
  EXPECT_NE(readme.find("P.910"), std::string::npos);
  EXPECT_NE(readme.find("python3 -m http.server"), std::string::npos);
  EXPECT_NE(readme.find("| LateAudio | `offset:+300`"), std::string::npos) << readme;
}

TEST_F(ReviewKit, NothingARaterGetsNamesACondition) {
  const fs::path raters = acr_kit() / "raters";
  std::set<fs::file_time_type> times;
  std::vector<fs::path> videos;
  for (const auto& entry : fs::recursive_directory_iterator(raters)) {
    const std::string relative = fs::relative(entry.path(), raters).generic_string();
    times.insert(fs::last_write_time(entry.path()));
    for (const auto& word : secrets()) EXPECT_EQ(lower(relative).find(word), std::string::npos) << relative << " names " << word;
    if (entry.is_regular_file() && entry.path().extension() == ".mp4") {
      EXPECT_TRUE(relative.size() == 16 && relative.rfind("stimuli/s", 0) == 0) << relative;
      videos.push_back(entry.path());
    }
  }
  EXPECT_EQ(times.size(), 1u) << "rater-side files carry different modification times";
  ASSERT_EQ(videos.size(), 14u);
  for (const fs::path& video : videos) {
    const RunResult probe = run_program("ffprobe", {"-v", "error", "-show_format", "-show_streams", video.string()});
    ASSERT_EQ(probe.exit_code, 0) << probe.err;
    std::string text;
    std::istringstream lines(probe.out);
    // The values ffprobe reports, and the names of the tags (its own field names, such as
    // DISPOSITION:still_image, are ffprobe's words, not the file's); the file name's path
    // is the test's, not the kit's.
    for (std::string line; std::getline(lines, line);) {
      const auto eq = line.find('=');
      if (eq == std::string::npos || line.rfind("filename=", 0) == 0) continue;
      text += lower(line.rfind("TAG:", 0) == 0 ? line : line.substr(eq + 1)) + "\n";
    }
    for (const auto& word : secrets()) EXPECT_EQ(text.find(word), std::string::npos) << video.filename() << " metadata names " << word;
    EXPECT_EQ(text.find("tag:creation_time"), std::string::npos) << video.filename();
    EXPECT_EQ(text.find("tag:title"), std::string::npos) << video.filename();
    EXPECT_NE(text.find("tag:handler_name=videohandler"), std::string::npos) << video.filename();  // the generic one
    // Browsers play it: H.264 4:2:0 8-bit, index first, every stimulus the same size.
    const Mp4Info info = probe_mp4(video);
    EXPECT_TRUE(info.faststart) << video.filename();
    ASSERT_NE(info.video(), nullptr);
    EXPECT_EQ(info.video()->codec_name, "h264");
    EXPECT_EQ(info.video()->pix_fmt, "yuv420p");
    EXPECT_EQ(info.video()->width, 128);
    EXPECT_EQ(info.video()->height, 128);
    ASSERT_NE(info.audio(), nullptr);
    EXPECT_EQ(info.audio()->codec_name, "aac");
  }
  const std::string page = lower(read_text(raters / "index.html"));
  for (const auto& word : secrets()) EXPECT_EQ(page.find(word), std::string::npos) << "the page names " << word;
  EXPECT_EQ(page.find("http://"), page.find("http://127.0.0.1")) << "the page names a host on the network";
  EXPECT_EQ(page.find("<script src"), std::string::npos);
  EXPECT_EQ(page.find("<link"), std::string::npos);
}

// Mean absolute luma difference between two decoded pictures.
double difference(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  double sum = 0;
  for (std::size_t i = 0; i < a.size(); ++i) sum += std::abs(int(a[i]) - int(b[i]));
  return sum / static_cast<double>(a.size());
}

std::vector<std::vector<std::uint8_t>> luma_frames(const fs::path& video) {
  std::vector<std::vector<std::uint8_t>> frames;
  for_each_video_frame(video, [&](const DecodedPicture& p) {
    std::vector<std::uint8_t> plane;
    for (int y = 0; y < p.height; ++y) plane.insert(plane.end(), p.luma + y * p.luma_stride, p.luma + y * p.luma_stride + p.width);
    frames.push_back(std::move(plane));
  });
  return frames;
}

TEST_F(ReviewKit, TheOffsetTrapShowsTheModelsFaceAheadOfItsVoice) {
  const auto key = read_csv(acr_kit() / "experimenter" / "key.csv");
  std::string late, clip;
  for (std::size_t i = 1; i < key.size(); ++i)
    if (key[i][2] == "LateAudio") late = key[i][0], clip = key[i][1];
  std::string same;
  for (std::size_t i = 1; i < key.size(); ++i)
    if (key[i][2] == "OurNet" && key[i][1] == clip) same = key[i][0];
  ASSERT_FALSE(late.empty() || same.empty());
  const auto trap = luma_frames(acr_kit() / "raters" / "stimuli" / (late + ".mp4"));
  const auto ours = luma_frames(acr_kit() / "raters" / "stimuli" / (same + ".mp4"));
  ASSERT_EQ(trap.size(), ours.size());
  // Audio 300 ms late at 30 fps: frame n of the trap is frame n + 9 of the model's face.
  // Medians over the frames keep a blink (on the same schedule in both) from deciding it.
  std::vector<double> shifted, aligned;
  for (std::size_t n = 0; n + 9 < trap.size(); ++n) {
    shifted.push_back(difference(trap[n], ours[n + 9]));
    aligned.push_back(difference(trap[n], ours[n]));
  }
  std::sort(shifted.begin(), shifted.end());
  std::sort(aligned.begin(), aligned.end());
  EXPECT_LT(shifted[shifted.size() / 2], aligned[aligned.size() / 2])
      << "the trap's face does not lead the model's by 9 frames";
}

TEST_F(ReviewKit, SideBySideDesigns) {
  const fs::path dcr = dir() / "kit-dcr";
  const RunResult built = build(dcr, {"--design", "dcr", "--condition", "OurNet=model:", "--condition", "LoudBase=loudness",
                                      "--trap", "FrozenFace=still"});
  ASSERT_EQ(built.exit_code, 0) << built.err;
  const auto key = read_csv(dcr / "experimenter" / "key.csv");
  for (std::size_t i = 1; i < key.size(); ++i) {
    EXPECT_EQ(key[i][3], "reference");
    EXPECT_EQ(key[i][4], key[i][2]);
    const Mp4Info info = probe_mp4(dcr / "raters" / "stimuli" / (key[i][0] + ".mp4"));
    EXPECT_EQ(info.video()->width, 256);   // two faces
    EXPECT_EQ(info.video()->height, 152);  // and the band with "reference"
  }
  EXPECT_NE(read_text(dcr / "raters" / "index.html").find("Imperceptible"), std::string::npos);

  const fs::path ab = dir() / "kit-ab";
  const RunResult built_ab = build(ab, {"--design", "ab", "--condition", "OurNet=model:", "--condition", "LoudBase=loudness",
                                        "--trap", "FrozenFace=still"});
  ASSERT_EQ(built_ab.exit_code, 0) << built_ab.err;
  const auto ab_key = read_csv(ab / "experimenter" / "key.csv");
  ASSERT_EQ(ab_key.size(), 1u + 3 * 2 + 2);  // both orders of the pair on 3 clips; the trap on both sides
  std::set<std::string> orders;
  for (std::size_t i = 1; i < ab_key.size(); ++i) {
    const Mp4Info info = probe_mp4(ab / "raters" / "stimuli" / (ab_key[i][0] + ".mp4"));
    EXPECT_EQ(info.video()->width, 256);
    EXPECT_EQ(info.video()->height, 128);  // unlabelled
    if (ab_key[i][5] != "yes") orders.insert(ab_key[i][3] + "|" + ab_key[i][4]);
    else EXPECT_EQ(ab_key[i][6], ab_key[i][3] == "FrozenFace" ? "right" : "left");
  }
  EXPECT_EQ(orders, (std::set<std::string>{"OurNet|LoudBase", "LoudBase|OurNet"}));
}

TEST_F(ReviewKit, ScoresSyntheticRatingsEndToEnd) {
  const fs::path kit = acr_kit();
  const auto key = read_csv(kit / "experimenter" / "key.csv");
  const auto manifest = nlohmann::json::parse(read_text(kit / "experimenter" / "kit.json"));
  // Every rater gives each condition one score on every clip (GroundTruth 5, OurNet 4,
  // CnnLstmNet 3, LoudBase 2), but r02 rates CnnLstmNet 4 on its first clip; traps 1, except
  // r04's 5 on the still face, which excludes it.
  const std::map<std::string, int> base{{"GroundTruth", 5}, {"OurNet", 4}, {"CnnLstmNet", 3}, {"LoudBase", 2}};
  std::map<std::string, std::vector<std::string>> row_of;
  for (std::size_t i = 1; i < key.size(); ++i) row_of[key[i][0]] = key[i];
  std::vector<std::string> files;
  for (const auto& [rater, order] : manifest["orders"].items()) {
    std::string csv = "rater,stimulus,question,answer,response_ms\n";
    bool bumped = false;
    for (const auto& id_json : order) {
      const std::string id = id_json.get<std::string>();
      const auto& row = row_of[id];
      int answer = row[5] == "yes" ? 1 : base.at(row[2]);
      if (row[5] == "yes" && rater == "r04" && row[2] == "FrozenFace") answer = 5;
      if (rater == "r02" && row[2] == "CnnLstmNet" && !bumped) answer = 4, bumped = true;
      csv += rater + "," + id + ",overall," + std::to_string(answer) + ",1200\n";
      csv += rater + "," + id + ",fit,3,800\n";
    }
    const fs::path file = dir() / ("ratings-" + rater + ".csv");
    write_text(file, csv);
    files.push_back(file.string());
  }
  const fs::path report = dir() / "report", json = dir() / "scores.json";
  std::vector<std::string> args{"--quiet", "review", "score", "--kit", kit.string(), "-o", report.string(), "--json", json.string()};
  args.insert(args.end(), files.begin(), files.end());
  const RunResult scored = run_voiceface(args);
  ASSERT_EQ(scored.exit_code, 0) << show(args, scored);
  for (const char* f : {"report.md", "report.json", "mos-overall.png", "mos-fit.png"})
    EXPECT_TRUE(fs::is_regular_file(report / f)) << f;
  const auto doc = nlohmann::json::parse(read_text(json));
  ASSERT_EQ(doc["excluded"].size(), 1u);
  EXPECT_EQ(doc["excluded"][0]["rater"], "r04");
  // Kept: r01-r03, 3 clips each: n = 9. GroundTruth all 5: MOS 5, no spread.
  EXPECT_EQ(doc["conditions"]["GroundTruth"]["n"], 9);
  EXPECT_DOUBLE_EQ(doc["conditions"]["GroundTruth"]["mos"].get<double>(), 5.0);
  EXPECT_DOUBLE_EQ(doc["conditions"]["LoudBase"]["mos"].get<double>(), 2.0);
  // CnnLstmNet: eight 3s and one 4: mean 28/9, SD 1/3, interval +- 2.3060041 * (1/3) / 3.
  const auto& cnn = doc["conditions"]["CnnLstmNet"];
  EXPECT_NEAR(cnn["mos"].get<double>(), 28.0 / 9, 1e-9);
  EXPECT_NEAR(cnn["ci95"][0].get<double>(), 28.0 / 9 - 2.3060041 / 9, 1e-6);
  EXPECT_NEAR(cnn["ci95"][1].get<double>(), 28.0 / 9 + 2.3060041 / 9, 1e-6);
  const std::string md = read_text(report / "report.md");
  EXPECT_NE(md.find("| r04 | answered 5 to trap FrozenFace"), std::string::npos) << md;
  EXPECT_NE(md.find("| CnnLstmNet | 9 | 3 | 3.11 |"), std::string::npos) << md;
  // The report is not written over without --overwrite.
  const RunResult again = run_voiceface(args);
  EXPECT_EQ(again.exit_code, 4) << again.err;
}

TEST_F(ReviewKit, BadInputIsNamedWithItsExitCode) {
  const auto expect = [&](const std::vector<std::string>& args, int code, const std::string& words) {
    const RunResult r = run_voiceface(args);
    EXPECT_EQ(r.exit_code, code) << show(args, r);
    EXPECT_NE(r.err.find(words), std::string::npos) << show(args, r);
  };
  const std::string list = clips().string();
  const std::string kit = (dir() / "never").string();
  const std::vector<std::string> head{"review", "build", "--out", kit, "--size", "128x128"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> args = head;
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  };
  expect(with({"--clips", (dir() / "missing.csv").string(), "--condition", "a=still"}), 3, "missing.csv: cannot read the clip list");
  write_text(dir() / "noaudio.csv", "sound,track\nx.wav,\n");
  expect(with({"--clips", (dir() / "noaudio.csv").string(), "--condition", "a=still"}), 3, "noaudio.csv: line 1: no 'audio' column");
  const std::string alpha = (fixture_ / "clipalpha.wav").string(), bravo = (fixture_ / "clipbravo.wav").string();
  write_text(dir() / "notrack.csv", "audio\n" + alpha + "\n" + bravo + "\n");
  expect(with({"--clips", (dir() / "notrack.csv").string(), "--condition", "a=truth"}), 3, "notrack.csv: " + alpha + ": no 'track'");
  write_text(dir() / "noclip.csv", "audio\n" + alpha + "\nnothere.wav\n");
  expect(with({"--clips", (dir() / "noclip.csv").string(), "--condition", "a=still"}), 3, "noclip.csv: nothere.wav: no such audio file");
  expect(with({"--clips", list, "--condition", "a=guess"}), 2, "--condition a=guess: unknown source");
  expect(with({"--clips", list, "--condition", "a=still", "--design", "ab"}), 2, "at least two --condition");
  expect(with({"--clips", list, "--condition", "a=model:" + (dir() / "nomodel.vfm").string()}), 3, "nomodel.vfm");
  expect(with({"--clips", list, "--condition", "a=tracks:" + dir().string()}), 3, "no such track: condition a");
  EXPECT_FALSE(fs::exists(kit));
  // An existing kit is kept without --overwrite, and replaced with it.
  const fs::path small = dir() / "kit-small";
  ASSERT_EQ(build(small, {"--condition", "a=still"}).exit_code, 0);
  write_text(small / "experimenter" / "note.txt", "mine");
  expect({"review", "build", "--out", small.string(), "--clips", list, "--condition", "b=still", "--size", "128x128"}, 4,
         "--overwrite");
  EXPECT_TRUE(fs::exists(small / "experimenter" / "note.txt"));
  ASSERT_EQ(build(small, {"--condition", "b=still", "--overwrite"}).exit_code, 0);
  EXPECT_FALSE(fs::exists(small / "experimenter" / "note.txt"));
  EXPECT_NE(read_text(small / "experimenter" / "key.csv").find(",b,"), std::string::npos);
  const fs::path built = acr_kit();
  // Ratings that do not fit the kit.
  write_text(dir() / "bad-ratings.csv", "rater,stimulus,question,answer,response_ms\nr01,s001,overall,6,100\n");
  expect({"review", "score", "--kit", built.string(), (dir() / "bad-ratings.csv").string(), "-o", (dir() / "r1").string()}, 3,
         "bad-ratings.csv: line 2: answer '6' is not on the acr scale");
  write_text(dir() / "stranger.csv", "rater,stimulus,question,answer,response_ms\nr99,s001,overall,3,100\n");
  expect({"review", "score", "--kit", built.string(), (dir() / "stranger.csv").string(), "-o", (dir() / "r2").string()}, 3,
         "stranger.csv: line 2: rater 'r99'");
  expect({"review", "score", "--kit", (dir() / "nokit").string(), (dir() / "stranger.csv").string(), "-o", (dir() / "r3").string()},
         3, "nokit: no such kit folder");
}

}  // namespace
}  // namespace voiceface::testing
