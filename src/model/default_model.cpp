// The built-in default model: the bytes of src/model/default/voiceface-default.vfm, placed
// in the binary's read-only data by default_model_data.cpp when that file existed at build
// time (see src/model/CMakeLists.txt).
#include "common/error.h"
#include "model/model_file.h"

#if VOICEFACE_HAVE_DEFAULT_MODEL
extern "C" const char voiceface_default_model_begin[];
extern "C" const char voiceface_default_model_end[];
#endif

namespace voiceface::model {

bool has_default_model() { return VOICEFACE_HAVE_DEFAULT_MODEL != 0; }

Model load_default_model() {
#if VOICEFACE_HAVE_DEFAULT_MODEL
  return parse_model(std::string(voiceface_default_model_begin, voiceface_default_model_end),
                     "built-in default model");
#else
  throw InputError("no default model is built into this voiceface; pass --model FILE");
#endif
}

}  // namespace voiceface::model
