#pragma once
// The options every command takes (given before or after the command's name).
#include <string>

namespace voiceface::cli {

struct GlobalArgs {
  std::string progress = "auto";  // auto | bar | json | none
  bool quiet = false;
  int threads = 0;  // 0 = all cores
};

}  // namespace voiceface::cli
