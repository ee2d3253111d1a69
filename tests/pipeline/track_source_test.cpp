// The CSV track source on real OpenFace tracks (29.97 fps) and the LABEL=path specs
// that name track sources on the command line.
#include <gtest/gtest.h>

#include "common/error.h"
#include "pipeline/track_source.h"
#include "support/test_support.h"
#include "track/openface_csv.h"

namespace voiceface {
namespace {

TEST(SplitLabelledPath, LabelAndPath) {
  EXPECT_EQ(split_labelled_path("OpenFace=gt.csv"), (std::pair<std::string, std::filesystem::path>{"OpenFace", "gt.csv"}));
  // Only the first '=' separates: paths may contain more.
  EXPECT_EQ(split_labelled_path("A=runs/x=1.csv"), (std::pair<std::string, std::filesystem::path>{"A", "runs/x=1.csv"}));
  // Labels may have spaces (they are captions).
  EXPECT_EQ(split_labelled_path("CNN LSTM=m.vfm").first, "CNN LSTM");
}

TEST(SplitLabelledPath, BarePathIsLabelledByItsStem) {
  EXPECT_EQ(split_labelled_path("tracks/01-01-03-01-01-01-01.csv"),
            (std::pair<std::string, std::filesystem::path>{"01-01-03-01-01-01-01", "tracks/01-01-03-01-01-01-01.csv"}));
}

TEST(SplitLabelledPath, EmptyPathMeansTheCallersDefault) {
  // `compare --model Ours=` asks for the built-in model.
  EXPECT_EQ(split_labelled_path("Ours="), (std::pair<std::string, std::filesystem::path>{"Ours", ""}));
}

TEST(SplitLabelledPath, EmptyLabelIsAUsageError) {
  EXPECT_THROW(split_labelled_path("=gt.csv"), UsageError);
  EXPECT_THROW(split_labelled_path("="), UsageError);
}

TEST(CsvTrackSource, RetimesARealTrackToTheOutputRateAndLength) {
  const auto take = testing::ravdess_takes().at(0);
  const AuTrack original = read_openface_csv(take.labels);
  ASSERT_EQ(original.rate(), (FrameRate{30000, 1001}));
  const CsvTrackSource source("OpenFace", take.labels);
  EXPECT_EQ(source.label(), "OpenFace");

  // 20 frames more than the file has: the end is held.
  const std::int64_t frames = original.frames() + 20;
  NullProgress progress;
  const AuTrack track = source.track_for(ClipSource(AudioClip{}), FrameRate{30, 1}, frames, progress);
  EXPECT_EQ(track.rate(), (FrameRate{30, 1}));
  ASSERT_EQ(track.frames(), frames);
  EXPECT_EQ(track.au_names(), original.au_names());
  const std::size_t au12 = *track.index_of("AU12");
  EXPECT_FLOAT_EQ(track.value(0, au12), original.value(0, au12));  // both at t = 0
  for (std::int64_t f = frames - 15; f < frames; ++f)
    EXPECT_FLOAT_EQ(track.value(f, au12), original.value(original.frames() - 1, au12)) << f;
}

TEST(CsvTrackSource, MissingFileIsAnInputErrorNamingIt) {
  testing::ScratchDir dir;
  const CsvTrackSource source("x", dir / "none.csv");
  NullProgress progress;
  try {
    source.track_for(ClipSource(AudioClip{}), FrameRate{30, 1}, 10, progress);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind((dir / "none.csv").string() + ": ", 0), 0u) << e.what();
  }
}

}  // namespace
}  // namespace voiceface
