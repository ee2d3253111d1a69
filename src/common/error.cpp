#include "common/error.h"

namespace voiceface {

std::string file_message(const std::string& path, const std::string& problem) {
  return path + ": " + problem;
}

namespace {
std::string cut(std::string_view text, std::size_t max_chars, const char* quote) {
  if (text.size() <= max_chars) return quote + std::string(text) + quote;
  return quote + std::string(text.substr(0, max_chars)) + "..." + quote + " (" + std::to_string(text.size()) +
         " characters)";
}
}  // namespace

std::string excerpt(std::string_view text, std::size_t max_chars) { return cut(text, max_chars, ""); }
std::string quoted_excerpt(std::string_view text, std::size_t max_chars) { return cut(text, max_chars, "'"); }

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
