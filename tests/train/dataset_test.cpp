// Pairing audio with AU tracks (by RAVDESS name and by manifest), the split by actor,
// loading real takes, success-0 frames and the normalization statistics.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "common/error.h"
#include "support/test_support.h"
#include "train/batch.h"
#include "train/dataset.h"

namespace voiceface::train {
namespace {
namespace fs = std::filesystem;
using voiceface::testing::ravdess_dir;
using voiceface::testing::ScratchDir;
using voiceface::testing::write_text;

TEST(RavdessName, ParsesTheSevenFields) {
  RavdessName name;
  ASSERT_TRUE(parse_ravdess_name("audio/Actor_07/03-01-03-02-01-02-07.wav", name));
  EXPECT_EQ(name.modality, 3);
  EXPECT_EQ(name.intensity, 2);
  EXPECT_EQ(name.statement, 1);
  EXPECT_EQ(name.repetition, 2);
  EXPECT_EQ(name.actor, 7);
  EXPECT_EQ(name.take_key(), "01-03-02-01-02-07");
  EXPECT_FALSE(parse_ravdess_name("hello.wav", name));
  EXPECT_FALSE(parse_ravdess_name("03-01-03-02-01-02.wav", name));
  EXPECT_FALSE(parse_ravdess_name("03-01-03-02-01-02-x7.wav", name));
}

TEST(RavdessPairing, PairsEveryRealTakeWithItsLabelsByName) {
  int unpaired = -1;
  const std::vector<TakeSource> takes = find_ravdess_takes(ravdess_dir(), &unpaired);
  EXPECT_EQ(takes.size(), voiceface::testing::ravdess_takes().size());
  EXPECT_EQ(unpaired, 0);
  for (const TakeSource& take : takes) {
    RavdessName audio, labels;
    ASSERT_TRUE(parse_ravdess_name(take.audio, audio));
    ASSERT_TRUE(parse_ravdess_name(take.track, labels));
    EXPECT_EQ(audio.modality, 3);
    EXPECT_EQ(labels.modality, 1);
    EXPECT_EQ(audio.take_key(), labels.take_key()) << take.audio;
    EXPECT_EQ(take.actor, audio.actor);
    EXPECT_EQ(take.audio.parent_path().filename().string(), "Actor_" + take.audio.stem().string().substr(18, 2));
  }
  // The same pairs as the data's own manifest.
  std::set<std::pair<std::string, std::string>> ours, listed;
  for (const TakeSource& t : takes) ours.insert({t.audio.filename().string(), t.track.filename().string()});
  for (const auto& t : voiceface::testing::ravdess_takes())
    listed.insert({t.audio.filename().string(), t.labels.filename().string()});
  EXPECT_EQ(ours, listed);
  EXPECT_EQ(actors_of(takes), (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8, 17, 18, 19, 20}));
}

TEST(RavdessPairing, PairsTheWholeCorpus) {
  VOICEFACE_REQUIRE_CORPUS();
  int unpaired = -1;
  const std::vector<TakeSource> takes = find_ravdess_takes(voiceface::testing::corpus_ravdess_dir(), &unpaired);
  EXPECT_EQ(takes.size(), voiceface::testing::corpus_ravdess_takes().size());
  EXPECT_EQ(takes.size(), 159u);  // 20 actors x 8 takes, less the one without labels
  EXPECT_EQ(unpaired, 0);
  EXPECT_EQ(actors_of(takes).size(), 20u);
}

TEST(RavdessPairing, LeavesOutAudioWithoutLabelsAndCountsIt) {
  ScratchDir dir;
  fs::create_directories(dir / "audio" / "Actor_03");
  fs::create_directories(dir / "openface");
  const fs::path real = ravdess_dir();
  fs::copy_file(real / "audio/Actor_03/03-01-03-01-01-01-03.flac", dir / "audio/Actor_03/03-01-03-01-01-01-03.flac");
  fs::copy_file(real / "audio/Actor_03/03-01-03-02-02-01-03.flac", dir / "audio/Actor_03/03-01-03-02-02-01-03.flac");
  fs::copy_file(real / "openface/01-01-03-01-01-01-03.csv", dir / "openface/01-01-03-01-01-01-03.csv");
  // A label for a take whose audio is absent, and a file that is no RAVDESS name.
  fs::copy_file(real / "openface/01-01-03-01-01-01-04.csv", dir / "openface/01-01-03-01-01-01-04.csv");
  write_text(dir / "openface" / "notes.csv", "x\n");
  int unpaired = -1;
  const std::vector<TakeSource> takes = find_ravdess_takes(dir.path(), &unpaired);
  ASSERT_EQ(takes.size(), 1u);
  EXPECT_EQ(takes[0].name(), "03-01-03-01-01-01-03");
  EXPECT_EQ(takes[0].track.filename(), "01-01-03-01-01-01-03.csv");
  EXPECT_EQ(unpaired, 2);
}

TEST(RavdessPairing, RejectsADirectoryWithoutTheLayout) {
  ScratchDir dir;
  try {
    find_ravdess_takes(dir.path());
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(dir.path().string()), std::string::npos);
  }
}

TEST(Manifest, ReadsPathsRelativeToItselfWithAnActorColumn) {
  ScratchDir dir;
  fs::create_directories(dir / "sub");
  write_text(dir / "sub" / "list.csv",
             "audio,track,actor\n"
             "a/one.wav,b/one.csv,5\n"
             "/abs/two.wav, /abs/two.csv , 9\n");
  const std::vector<TakeSource> takes = read_manifest(dir / "sub" / "list.csv");
  ASSERT_EQ(takes.size(), 2u);
  EXPECT_EQ(takes[0].audio, dir / "sub" / "a/one.wav");
  EXPECT_EQ(takes[0].track, dir / "sub" / "b/one.csv");
  EXPECT_EQ(takes[0].actor, 5);
  EXPECT_EQ(takes[1].audio, fs::path("/abs/two.wav"));
  EXPECT_EQ(takes[1].track, fs::path("/abs/two.csv"));
  EXPECT_EQ(takes[1].actor, 9);
}

TEST(Manifest, FindsColumnsByNameInAnyOrder) {
  ScratchDir dir;
  write_text(dir / "m.csv", "speaker,labels,note,audio\n3,t.csv,x,a.wav\n");
  const std::vector<TakeSource> takes = read_manifest(dir / "m.csv");
  ASSERT_EQ(takes.size(), 1u);
  EXPECT_EQ(takes[0].audio, dir / "a.wav");
  EXPECT_EQ(takes[0].track, dir / "t.csv");
  EXPECT_EQ(takes[0].actor, 3);
  write_text(dir / "bad.csv", "audio,actor\na.wav,1\n");
  EXPECT_THROW(read_manifest(dir / "bad.csv"), InputError);
}

TEST(Manifest, WithoutHeaderTakesTheActorFromARavdessName) {
  ScratchDir dir;
  write_text(dir / "m.csv", "x/03-01-03-01-01-01-12.wav,y/01-01-03-01-01-01-12.csv\nmy.wav,my.csv\n");
  const std::vector<TakeSource> takes = find_takes(dir / "m.csv");
  ASSERT_EQ(takes.size(), 2u);
  EXPECT_EQ(takes[0].actor, 12);
  EXPECT_EQ(takes[1].actor, -1);
}

TEST(Manifest, ReadsTheRavdessManifestAndPairsTheSameFiles) {
  const std::vector<TakeSource> listed = read_manifest(ravdess_dir() / "MANIFEST.csv");
  const std::vector<TakeSource> named = find_ravdess_takes(ravdess_dir());
  ASSERT_EQ(listed.size(), named.size());
  std::set<std::pair<fs::path, fs::path>> a, b;
  for (const auto& t : listed) a.insert({fs::weakly_canonical(t.audio), fs::weakly_canonical(t.track)});
  for (const auto& t : named) b.insert({fs::weakly_canonical(t.audio), fs::weakly_canonical(t.track)});
  EXPECT_EQ(a, b);
  for (const auto& t : listed) EXPECT_GE(t.actor, 1);
}

TEST(Manifest, ReportsTheLineOfAMalformedEntry) {
  ScratchDir dir;
  write_text(dir / "m.csv", "audio,track\na.wav,a.csv\nlonely.wav\n");
  try {
    read_manifest(dir / "m.csv");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("line 3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("m.csv"), std::string::npos) << e.what();
  }
  write_text(dir / "empty.csv", "audio,track\n");
  EXPECT_THROW(read_manifest(dir / "empty.csv"), InputError);
  EXPECT_THROW(read_manifest(dir / "missing.csv"), InputError);
  EXPECT_THROW(find_takes(dir / "missing"), InputError);
}

TEST(ActorSplit, SeparatesActorsNeverClips) {
  const std::vector<TakeSource> takes = find_ravdess_takes(ravdess_dir());
  const std::vector<int> val{17, 18, 19, 20};
  const auto validation = select_actors(takes, val, true);
  const auto training = select_actors(takes, val, false);
  EXPECT_EQ(validation.size() + training.size(), takes.size());
  EXPECT_EQ(actors_of(validation), val);
  for (const auto& t : training) EXPECT_TRUE(t.actor >= 1 && t.actor <= 16) << t.name();
  // Unknown actors are never validation actors.
  const std::vector<TakeSource> unknown{{"a.wav", "a.csv", -1}};
  EXPECT_TRUE(select_actors(unknown, val, true).empty());
  EXPECT_EQ(select_actors(unknown, val, false).size(), 1u);
}

TEST(Lists, ParseAuAndActorLists) {
  EXPECT_EQ(parse_au_list("AU06,au12, AU25_r"), (std::vector<std::string>{"AU06", "AU12", "AU25"}));
  EXPECT_THROW(parse_au_list("AU6"), UsageError);
  EXPECT_THROW(parse_au_list("AU06,AU06"), UsageError);
  EXPECT_THROW(parse_au_list(""), UsageError);
  EXPECT_EQ(parse_actor_list("17,18, 19,20"), (std::vector<int>{17, 18, 19, 20}));
  EXPECT_TRUE(parse_actor_list("").empty());
  EXPECT_THROW(parse_actor_list("17,x"), UsageError);
  EXPECT_THROW(parse_actor_list("0"), UsageError);
}

TEST(LoadDataset, KeepsTheRequestedAusInOrderAndAlignsFramesToTime) {
  const std::vector<TakeSource> all = find_ravdess_takes(ravdess_dir());
  const std::vector<TakeSource> some(all.begin(), all.begin() + 2);
  NullProgress quiet;
  const Dataset data = load_dataset(some, {"AU26", "AU06"}, features::FeatureConfig{}, quiet);
  ASSERT_EQ(data.takes.size(), 2u);
  const Take& take = data.takes[0];
  EXPECT_EQ(take.labels.au_names(), (std::vector<std::string>{"AU26", "AU06"}));
  // The label rate is OpenFace's 29.97 fps; frame n sits at (n) / 29.97 s.
  EXPECT_EQ(take.labels.rate(), (FrameRate{30000, 1001}));
  EXPECT_NEAR(take.frame_time(30), 30 * 1001.0 / 30000.0, 1e-9);
  // Values are the CSV's: line 2 (frame 1) of the label file, columns AU26_r and AU06_r.
  std::ifstream csv(take.source.track);
  std::string header, first;
  std::getline(csv, header);
  std::getline(csv, first);
  std::vector<std::string> names, values;
  for (std::stringstream h(header); h.good();) {
    std::string field;
    std::getline(h, field, ',');
    names.push_back(field.substr(field.find_first_not_of(' ')));
  }
  for (std::stringstream v(first); v.good();) {
    std::string field;
    std::getline(v, field, ',');
    values.push_back(field);
  }
  const auto column = [&](const std::string& name) {
    return std::stof(values[static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin())]);
  };
  EXPECT_FLOAT_EQ(take.labels.value(0, 0), column("AU26_r"));
  EXPECT_FLOAT_EQ(take.labels.value(0, 1), column("AU06_r"));
  // The features cover the audio: 8 ms frames over the 16 kHz signal.
  EXPECT_GT(take.features.count, 0);
  EXPECT_EQ(take.features.count, (static_cast<std::int64_t>(take.signal.samples.size()) - 256) / 128 + 1);
}

TEST(LoadDataset, NamesTheTakeWhenAnAuIsMissing) {
  const std::vector<TakeSource> all = find_ravdess_takes(ravdess_dir());
  NullProgress quiet;
  try {
    load_dataset({all[0]}, {"AU99"}, features::FeatureConfig{}, quiet);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string text = describe(e);
    EXPECT_NE(text.find(all[0].name()), std::string::npos) << text;
    EXPECT_NE(text.find("AU99"), std::string::npos) << text;
  }
}

// A real label file with frames 10..14 marked success 0 and their AUs set absurdly high.
TakeSource take_with_failed_frames(const ScratchDir& dir, const TakeSource& real) {
  std::ifstream in(real.track);
  std::ostringstream out;
  std::string line;
  int row = -1;
  while (std::getline(in, line)) {
    if (row >= 10 && row <= 14) {
      std::vector<std::string> fields;
      std::stringstream ss(line);
      std::string f;
      while (std::getline(ss, f, ',')) fields.push_back(f);
      fields[4] = " 0";                                          // success
      for (std::size_t i = 5; i < 22; ++i) fields[i] = " 5.00";  // AUxx_r
      line.clear();
      for (std::size_t i = 0; i < fields.size(); ++i) line += (i ? "," : "") + fields[i];
    }
    out << line << "\n";
    ++row;
  }
  TakeSource copy = real;
  copy.track = dir / real.track.filename();
  write_text(copy.track, out.str());
  return copy;
}

TEST(LoadDataset, LeavesSuccessZeroFramesOutOfPairsAndStatistics) {
  ScratchDir dir;
  const std::vector<TakeSource> all = find_ravdess_takes(ravdess_dir());
  NullProgress quiet;
  const Dataset clean = load_dataset({all[0]}, {"AU06", "AU12"}, features::FeatureConfig{}, quiet);
  const Dataset failed =
      load_dataset({take_with_failed_frames(dir, all[0])}, {"AU06", "AU12"}, features::FeatureConfig{}, quiet);
  const std::int64_t frames = clean.takes[0].frames();
  EXPECT_EQ(failed.valid_frames(), frames - 5);
  EXPECT_EQ(failed.valid_pairs(), frames - 1 - 6);  // pairs (9,10) ... (14,15) are gone
  for (const FrameRef& ref : valid_pairs(failed, {0})) {
    EXPECT_TRUE(ref.frame + 1 < 10 || ref.frame > 14) << ref.frame;
  }
  for (const FrameRef& ref : valid_frames(failed, {0})) EXPECT_TRUE(ref.frame < 10 || ref.frame > 14);
  // An epoch's disjoint pairs: valid, each frame at most once, nearly every valid frame used.
  std::mt19937 rng(3);
  for (int epoch = 0; epoch < 4; ++epoch) {
    const std::vector<FrameRef> pairs = epoch_pairs(failed, {0}, rng);
    std::set<std::uint32_t> used;
    for (const FrameRef& ref : pairs) {
      EXPECT_TRUE(ref.frame + 1 < 10 || ref.frame > 14) << ref.frame;
      EXPECT_TRUE(used.insert(ref.frame).second && used.insert(ref.frame + 1).second) << ref.frame;
    }
    EXPECT_GE(static_cast<std::int64_t>(used.size()), failed.valid_frames() - 3);
  }

  // Statistics over the valid frames only: the 5.0s of the failed frames do not count.
  const AuStatistics with_failures = au_statistics(failed, {0});
  double sum = 0;
  std::int64_t n = 0;
  for (std::int64_t f = 0; f < frames; ++f) {
    if (f >= 10 && f <= 14) continue;
    sum += clean.takes[0].labels.value(f, 0);
    ++n;
  }
  EXPECT_EQ(with_failures.frames, n);
  EXPECT_NEAR(with_failures.mean[0], sum / static_cast<double>(n), 1e-5);
}

TEST(Statistics, ComeFromTheTakesGivenOnly) {
  const std::vector<TakeSource> all = find_ravdess_takes(ravdess_dir());
  const std::vector<TakeSource> actor1 = select_actors(all, {1}, true), actor17 = select_actors(all, {17}, true);
  std::vector<TakeSource> both = actor1;
  both.insert(both.end(), actor17.begin(), actor17.end());
  NullProgress quiet;
  const Dataset data = load_dataset(both, {"AU06", "AU12"}, features::FeatureConfig{}, quiet);
  const std::vector<std::size_t> train = take_indices(data, {17}, false), val = take_indices(data, {17}, true);
  ASSERT_EQ(train.size(), actor1.size());
  ASSERT_EQ(val.size(), actor17.size());
  const AuStatistics from_train = au_statistics(data, train);
  // By hand over actor 1's valid frames.
  for (std::size_t a = 0; a < 2; ++a) {
    double sum = 0, sq = 0;
    std::int64_t n = 0;
    for (std::size_t t : train)
      for (std::int64_t f = 0; f < data.takes[t].frames(); ++f) {
        sum += data.takes[t].labels.value(f, a);
        ++n;
      }
    const double mean = sum / static_cast<double>(n);
    for (std::size_t t : train)
      for (std::int64_t f = 0; f < data.takes[t].frames(); ++f)
        sq += std::pow(data.takes[t].labels.value(f, a) - mean, 2);
    EXPECT_NEAR(from_train.mean[a], mean, 1e-5);
    EXPECT_NEAR(from_train.stddev[a], std::sqrt(sq / static_cast<double>(n)), 1e-5);
  }
  const AuStatistics from_all = au_statistics(data, take_indices(data, {}, false));
  EXPECT_GT(std::abs(from_all.mean[0] - from_train.mean[0]), 1e-3);  // actor 17 would have moved it
}

}  // namespace
}  // namespace voiceface::train
