#include "common/error.h"

namespace voiceface {

std::string file_message(const std::string& path, const std::string& problem) {
  return path + ": " + problem;
}

std::string describe(const std::exception& e) {
  std::string text = e.what();
  try {
    std::rethrow_if_nested(e);
  } catch (const std::exception& inner) {
    text += ": " + describe(inner);
  } catch (...) {
    text += ": unknown error";
  }
  return text;
}

}  // namespace voiceface
