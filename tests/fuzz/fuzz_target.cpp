// One libFuzzer program per reader: CMake compiles this file once per target with
// VOICEFACE_FUZZ_TARGET naming the reader (readers.h). A documented rejection is a normal
// outcome; any other exception escaping the reader is reported with its type and message
// and aborts, which libFuzzer records as a crash (an artifact to reproduce).
#include <cxxabi.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <string_view>
#include <typeinfo>

#include "readers.h"

#ifndef VOICEFACE_FUZZ_TARGET
#error "compile with -DVOICEFACE_FUZZ_TARGET=\"<reader name>\""
#endif

namespace {

[[noreturn]] void report(const char* type, const char* what) {
  std::fprintf(stderr, "FINDING: %s escaped the %s reader: %s\n", type, VOICEFACE_FUZZ_TARGET, what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto reader = voiceface::fuzz::reader_named(VOICEFACE_FUZZ_TARGET);
  if (!reader) report("no reader", "unknown target name");
  try {
    reader(std::string_view(reinterpret_cast<const char*>(data), size));
  } catch (const std::exception& e) {
    int status = 0;
    const std::unique_ptr<char, decltype(&std::free)> type(
        abi::__cxa_demangle(typeid(e).name(), nullptr, nullptr, &status), &std::free);
    report(type ? type.get() : typeid(e).name(), e.what());
  } catch (...) {
    report("a non-std exception", "");
  }
  return 0;
}
