#pragma once
// What each fuzz target does with one input, shared by the libFuzzer programs
// (fuzz_target.cpp) and the ordinary regression test (regression_test.cpp), so that a
// reproducer is replayed through exactly the code the fuzzer ran.
//
// Each function feeds the bytes to one reader of the product, the way the program would
// (as a file where the reader takes a path), then checks what the reader promises for an
// input it accepts. A documented rejection (voiceface::InputError) is a normal outcome and
// comes back as `rejected` with its message. Everything else is a finding and escapes:
// another exception type, a broken promise (FindingError), a crash or a sanitizer report.
#include <stdexcept>
#include <string>
#include <string_view>

namespace voiceface::fuzz {

struct Outcome {
  bool accepted = false;
  std::string error;  // InputError's message when rejected
};

// A reader accepted an input but broke a promise its header makes about the result.
class FindingError : public std::logic_error {
public:
  using std::logic_error::logic_error;
};

// read_openface_csv; an accepted track must write (write_openface_csv) and read back with
// the same frames and AUs.
Outcome openface_csv(std::string_view bytes);
// decode_audio, then to_analysis; the clip must have a rate, channels and whole frames,
// and the analysis signal round(frames * 16000 / rate) samples.
Outcome audio(std::string_view bytes);
// parse_model as given and, when the bytes carry the model magic, again with the CRC-32
// at the end recomputed, so that mutations reach the header and the tensor table instead
// of all dying at the checksum. An accepted model must serialize and parse back.
Outcome model_file(std::string_view bytes);
// load_style_file; an accepted style must draw (FaceRenderer, a small frame, at rest and
// at the rig's extremes).
Outcome style_file(std::string_view bytes);

// The reader a target name ("openface_csv", "audio", "model_file", "style_file") stands
// for; nullptr for an unknown name.
using Reader = Outcome (*)(std::string_view);
Reader reader_named(std::string_view target);

}  // namespace voiceface::fuzz
