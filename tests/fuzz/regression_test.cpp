// The fuzzers' findings and their seed corpora, replayed in the ordinary build through the
// very code the fuzz targets run (readers.h):
//  - every reproducer under tests/fuzz/regressions/<target>/ is rejected with the clean
//    InputError its entry in kRegressions names (a crash, a sanitizer report, another
//    exception type or a broken promise fails the test);
//  - every file tests/fuzz/make_seeds.sh makes from the committed fixtures is accepted.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <string>
#include <vector>

extern "C" {
#include <libavutil/mem.h>
}

#include "audio/decode.h"
#include "readers.h"
#include "support/test_support.h"

// The out-of-memory findings (kRegressions) are rejected with or without their fixes in a build
// that lets a 2 GB allocation through untouched; in the ASan build this test refuses any
// single allocation above the fuzzers' -malloc_limit_mb, so they fail there if they regress.
#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VOICEFACE_ASAN 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(VOICEFACE_ASAN)
extern "C" const char* __asan_default_options() { return "max_allocation_size_mb=1024"; }
#endif

namespace voiceface::fuzz {
namespace {
namespace fs = std::filesystem;

const std::vector<std::string> kTargets = {"openface_csv", "audio", "model_file", "style_file"};

struct Regression {
  std::string target;   // the fuzz target that found it
  std::string file;     // under tests/fuzz/regressions/<target>/
  std::string message;  // a fragment of the InputError the reader must now throw
};

// One entry per reproducer file; add a row with every new file (tests/fuzz/README.md).
const std::vector<Regression> kRegressions = {
    // FFmpeg's WAV demuxer (libsndfile rejects the file first) allocated the 1.4 GB that a
    // LIST/INFO tag declares, in a 508-byte file: libav's allocations are now capped
    // (configure_libav), and libsndfile's explanation is the one reported.
    {"audio", "wav-info-tag-1.4GB.wav", "No 'data' chunk marker"},
    // A 122-byte WAV announcing 46 channels at 2.1 GHz: decode_audio reserved the 2.1 GB its
    // duration implies before finding no samples. The reservation is now capped; since the
    // next finding, the rate is refused too (by libsndfile's reader, whose message wins),
    // but the FFmpeg fallback still reserves before it decodes.
    {"audio", "wav-2GHz-46-channels.wav", "unsupported sample rate 2097160000 Hz"},
    // A float WAV at 1 Hz: to_analysis asked libswresample for 16000 samples per sample,
    // which it refused, and its std::runtime_error escaped. Rates now stop at 1 kHz and
    // 768 kHz (decode.h).
    {"audio", "wav-f32-stereo-1Hz.wav", "unsupported sample rate 1 Hz (want 1000 to 768000)"},
    // AU45_r = -1e39 is a finite double but no float: the track held -inf, which
    // write_openface_csv refuses (std::invalid_argument). Now out of range at the reader.
    {"openface_csv", "au-beyond-float.csv", "line 2: column 'AU45_r': '-1e39' is out of range"},
    // "1e788{": nlohmann's parser throws out_of_range (406, number overflow), not
    // parse_error, which was all parse_style caught.
    {"style_file", "number-overflow-1e788.json", "invalid JSON: [json.exception.out_of_range.406] number overflow"},
    // Found by reading model_file.cpp, confirmed with the model_file target (10 minutes of
    // fuzzing had not reached them); header-only files, since the header is read first.
    // get<int> of 1e300: an undefined float-to-int conversion (UBSan).
    {"model_file", "frame-samples-1e300.vfm", "feature frame_samples is 1e+300, not a whole number from 1 to 16000"},
    // The same in the tensor table (get<std::vector<std::int64_t>>).
    {"model_file", "tensor-size-1e300.vfm", "corrupt tensor table: a tensor size is 1e+300"},
    // An LSTM over 10^8 coefficients: make_network asked for 400 GB and torch's
    // c10::Error escaped. Frame lengths, hops and coefficients now stop at 16000.
    {"model_file", "lstm-over-1e8-coefficients.vfm", "feature frame_samples is 100000000, not a whole number from 1 to 16000"},
};

fs::path regressions_dir() { return testing::source_dir() / "tests" / "fuzz" / "regressions"; }

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

class FuzzTarget : public ::testing::TestWithParam<std::string> {};

TEST_P(FuzzTarget, EveryReproducerIsRejectedCleanly) {
  const Reader reader = reader_named(GetParam());
  ASSERT_NE(reader, nullptr);
  for (const Regression& r : kRegressions) {
    if (r.target != GetParam()) continue;
    SCOPED_TRACE(r.file);
    const Outcome outcome = reader(read_bytes(regressions_dir() / r.target / r.file));
    EXPECT_FALSE(outcome.accepted);
    EXPECT_NE(outcome.error.find(r.message), std::string::npos) << outcome.error;
  }
}

TEST_P(FuzzTarget, EverySeedIsAccepted) {
  const Reader reader = reader_named(GetParam());
  ASSERT_NE(reader, nullptr);
  testing::ScratchDir dir;
  const auto made = testing::run_program(
      "bash", {(testing::source_dir() / "tests" / "fuzz" / "make_seeds.sh").string(), dir.path().string(),
               testing::binary_dir().string(), GetParam()});
  ASSERT_EQ(made.exit_code, 0) << made.err;
  std::size_t seeds = 0;
  for (const auto& entry : fs::directory_iterator(dir / GetParam())) {
    SCOPED_TRACE(entry.path().filename().string());
    const Outcome outcome = reader(read_bytes(entry.path()));
    EXPECT_TRUE(outcome.accepted) << outcome.error;
    ++seeds;
  }
  EXPECT_GE(seeds, 2u) << "make_seeds.sh made too few " << GetParam() << " seeds";
}

INSTANTIATE_TEST_SUITE_P(Readers, FuzzTarget, ::testing::ValuesIn(kTargets),
                         [](const ::testing::TestParamInfo<std::string>& param_info) { return param_info.param; });

// What the fix of the FFmpeg one changes is that libav takes no such allocation, which
// the normal build cannot see; so check the cap itself too.
TEST(FuzzRegressions, LibavAllocationsAreCapped) {
  configure_libav();
  void* too_big = av_malloc(kLibavMaxAlloc + 1);
  EXPECT_EQ(too_big, nullptr);
  av_free(too_big);
  void* frame_plane = av_malloc(std::size_t{64} << 20);  // the largest the muxer needs
  EXPECT_NE(frame_plane, nullptr);
  av_free(frame_plane);
}

// A reproducer without an entry would never be replayed, and an entry without its file
// would pass by reading nothing.
TEST(FuzzRegressions, EveryFileHasAnEntryAndEveryEntryAFile) {
  std::set<std::string> listed;
  for (const Regression& r : kRegressions) {
    EXPECT_TRUE(std::find(kTargets.begin(), kTargets.end(), r.target) != kTargets.end()) << r.target;
    EXPECT_TRUE(fs::is_regular_file(regressions_dir() / r.target / r.file)) << r.target << "/" << r.file;
    listed.insert(r.target + "/" + r.file);
  }
  if (!fs::exists(regressions_dir())) return;
  for (const auto& entry : fs::recursive_directory_iterator(regressions_dir())) {
    if (!entry.is_regular_file()) continue;
    const std::string name = fs::relative(entry.path(), regressions_dir()).generic_string();
    EXPECT_EQ(listed.count(name), 1u) << name << " has no entry in kRegressions";
  }
}

}  // namespace
}  // namespace voiceface::fuzz
