#pragma once
// Where the benchmarks find their speech: the RAVDESS fixture every clone has
// (tests/data/ravdess), so that figures compare across machines; VOICEFACE_DATA points a
// run at another RAVDESS-layout directory (the full corpus) instead.
#include <cstdlib>
#include <filesystem>

namespace voiceface::bench {

inline std::filesystem::path ravdess_dir() {
  const char* env = std::getenv("VOICEFACE_DATA");
  return std::filesystem::path(env && *env ? env : VOICEFACE_BENCH_DATA) / "ravdess";
}

}  // namespace voiceface::bench
