// Planning a batch: which files are inputs, where their outputs go, how shards split
// them, what a manifest says, and which plans are refused before any work.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>

#include "common/error.h"
#include "jobs/batch.h"
#include "support/test_support.h"

namespace voiceface::jobs {
namespace {
namespace fs = std::filesystem;
using voiceface::testing::ScratchDir;
using voiceface::testing::write_text;

std::vector<std::string> names(const std::vector<BatchItem>& items) {
  std::vector<std::string> out;
  for (const BatchItem& item : items) out.push_back(item.name);
  return out;
}

// The name a file found in its actor directory gets: "Actor_NN/03-....mp4".
std::string output_name_for_test(const fs::path& audio) {
  return (audio.parent_path().filename() / audio.filename()).replace_extension(".mp4").generic_string();
}

BatchOptions options_for(std::vector<fs::path> inputs, const fs::path& out) {
  BatchOptions options;
  options.inputs = std::move(inputs);
  options.out_dir = out;
  return options;
}

// A real take copied under a few names: what the planner sees is names and first bytes.
void copy_take(const fs::path& to) {
  fs::create_directories(to.parent_path());
  fs::copy_file(voiceface::testing::ravdess_takes().at(0).audio, to);
}

TEST(BatchPlan, DirectoriesMirrorRecursivelyAndPassOverHiddenAndNonAudioFiles) {
  ScratchDir dir;
  copy_take(dir / "in/a/b/x.flac");
  copy_take(dir / "in/top.FLAC");
  copy_take(dir / "in/no-extension");        // audio by its first bytes
  write_text(dir / "in/notes.wav", "text");  // audio by its name: an input that will fail
  write_text(dir / "in/readme.txt", "text");
  write_text(dir / "in/track.csv", "frame, AU12_r\n");
  copy_take(dir / "in/.hidden/y.flac");
  copy_take(dir / "in/a/.x.123456.part.flac");  // a temporary file of ours
  const auto items = plan_batch(options_for({dir / "in"}, dir / "out"));
  EXPECT_EQ(names(items), (std::vector<std::string>{"a/b/x.mp4", "no-extension.mp4", "notes.mp4", "top.mp4"}));
  EXPECT_EQ(items[0].audio, dir / "in/a/b/x.flac");
  EXPECT_EQ(items[0].output, dir / "out/a/b/x.mp4");
}

TEST(BatchPlan, OutputsTakeTheFormatsExtensionAndManifestNamesTheirOwn) {
  ScratchDir dir;
  copy_take(dir / "in/a/x.flac");
  copy_take(dir / "in/y.flac");
  BatchOptions options = options_for({dir / "in", dir / "in/y.flac"}, dir / "out");
  options.encode.format = "webm";
  const auto items = plan_batch(options);
  EXPECT_EQ(names(items), (std::vector<std::string>{"a/x.webm", "y.webm"}));
  for (const BatchItem& item : items) EXPECT_EQ(item.format, VideoFormat::webm);

  // A manifest row's output keeps its extension, which says its format; without one it
  // gets the batch's.
  write_text(dir / "list.csv", "audio,output\nin/y.flac,plain\nin/y.flac,cut.mov\n");
  const auto rows = plan_batch(options_for({dir / "list.csv"}, dir / "out"));
  EXPECT_EQ(names(rows), (std::vector<std::string>{"plain.mp4", "cut.mov"}));
  EXPECT_EQ(rows[1].format, VideoFormat::mov);
  // ... and a row whose extension contradicts --format is refused, naming the line.
  BatchOptions webm = options_for({dir / "list.csv"}, dir / "out");
  webm.encode.format = "webm";
  try {
    plan_batch(webm);
    FAIL() << "no exception";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("list.csv: line 3"), std::string::npos) << e.what();
  }
}

TEST(BatchPlan, ShardsPartitionByOutputNameWhateverTheOrderAndAddingMovesNothing) {
  ScratchDir dir;
  std::vector<fs::path> files;
  for (int i = 0; i < 40; ++i) files.push_back(dir / ("take-" + std::to_string(i) + ".wav"));
  std::map<std::string, int> shard_of;
  for (int s = 0; s < 4; ++s) {
    BatchOptions options = options_for(files, dir / "out");
    options.shard = Shard::parse(std::to_string(s) + "/4");
    for (const auto& name : names(plan_batch(options))) {
      EXPECT_TRUE(shard_of.emplace(name, s).second) << name << " in two shards";
    }
  }
  EXPECT_EQ(shard_of.size(), files.size());
  // Roughly even: names that differ only in a digit or two spread over every shard.
  std::map<int, int> per_shard;
  for (const auto& [name, s] : shard_of) ++per_shard[s];
  ASSERT_EQ(per_shard.size(), 4u);
  for (const auto& [s, count] : per_shard) {
    EXPECT_GE(count, 5) << "shard " << s;
    EXPECT_LE(count, 15) << "shard " << s;
  }
  // The fixture's RAVDESS names (alike but for a few digits) split over two shards too.
  std::map<int, int> halves;
  for (const auto& take : voiceface::testing::ravdess_takes()) {
    const std::string name = output_name_for_test(take.audio);
    ++halves[Shard::parse("0/2").contains(name) ? 0 : 1];
  }
  EXPECT_GE(halves[0], 6);
  EXPECT_GE(halves[1], 6);
  // Another order and ten more inputs: every old input keeps its shard.
  std::vector<fs::path> more(files.rbegin(), files.rend());
  for (int i = 40; i < 50; ++i) more.push_back(dir / ("take-" + std::to_string(i) + ".wav"));
  for (int s = 0; s < 4; ++s) {
    BatchOptions options = options_for(more, dir / "out");
    options.shard = Shard::parse(std::to_string(s) + "/4");
    for (const auto& name : names(plan_batch(options)))
      if (shard_of.count(name)) {
        EXPECT_EQ(shard_of[name], s) << name;
      }
  }
  EXPECT_THROW(Shard::parse("4/4"), UsageError);
  EXPECT_THROW(Shard::parse("1"), UsageError);
  EXPECT_THROW(Shard::parse("-1/2"), UsageError);
  EXPECT_THROW(Shard::parse("0/0"), UsageError);
}

TEST(BatchPlan, ManifestColumnsByNameWithQuotesBomAndPathsRelativeToIt) {
  ScratchDir dir;
  fs::create_directories(dir / "m");
  write_text(dir / "m/list.csv",
             "\xef\xbb\xbf" "track,Audio,output,gain,style\r\n"
             "t.csv,sub/a.wav,,AU12=1.5;AU26=0.8,look.json\r\n"
             ",\"with, comma.wav\",custom/name,,anime\r\n"
             ",/abs/elsewhere.wav,,,\r\n"
             "\r\n"
             ",../up.wav,,,\r\n");
  const auto items = plan_batch(options_for({dir / "m/list.csv"}, dir / "out"));
  ASSERT_EQ(items.size(), 4u);
  EXPECT_EQ(items[0].audio, dir / "m/sub/a.wav");
  EXPECT_EQ(items[0].name, "sub/a.mp4");
  EXPECT_EQ(items[0].track, dir / "m/t.csv");
  EXPECT_EQ(items[0].gains, (std::vector<std::string>{"AU12=1.5", "AU26=0.8"}));
  EXPECT_EQ(items[0].style, (dir / "m/look.json").string());
  EXPECT_EQ(items[1].audio, dir / "m/with, comma.wav");
  EXPECT_EQ(items[1].name, "custom/name.mp4");
  EXPECT_EQ(items[1].style, "anime");
  // Audio outside the manifest's directory: the output is named after the file alone.
  EXPECT_EQ(items[2].name, "elsewhere.mp4");
  EXPECT_EQ(items[3].audio, dir / "up.wav");
  EXPECT_EQ(items[3].name, "up.mp4");
  for (const BatchItem& item : items) EXPECT_EQ(item.output, dir / "out" / item.name);
}

TEST(BatchPlan, RefusesEscapesCollisionsAndManifestsWithoutAudio) {
  ScratchDir dir;
  for (const std::string output : {"../x.mp4", "/tmp/x.mp4", "a/../../x.mp4", "."}) {
    write_text(dir / "m.csv", "audio,output\na.wav," + output + "\n");
    try {
      plan_batch(options_for({dir / "m.csv"}, dir / "out"));
      ADD_FAILURE() << output << " was accepted";
    } catch (const UsageError& e) {
      EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
    }
  }
  write_text(dir / "noaudio.csv", "file,output\na.wav,b\n");
  EXPECT_THROW(plan_batch(options_for({dir / "noaudio.csv"}, dir / "out")), UsageError);
  // Two different files, one output name.
  try {
    plan_batch(options_for({dir / "a/take.wav", dir / "b/take.flac"}, dir / "out"));
    ADD_FAILURE() << "collision accepted";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("a/take.wav"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("b/take.flac"), std::string::npos) << e.what();
  }
  // The same file reached twice is one input.
  copy_take(dir / "in/x.flac");
  EXPECT_EQ(plan_batch(options_for({dir / "in", dir / "in/x.flac"}, dir / "out")).size(), 1u);
  EXPECT_THROW(plan_batch(options_for({}, dir / "out")), UsageError);
}

}  // namespace
}  // namespace voiceface::jobs
