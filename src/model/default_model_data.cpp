// Embeds the default model file in the binary (compiled only when the file exists; see
// src/model/CMakeLists.txt, which passes its absolute path), so the program needs no path
// to find its model.
#include "common/embed_file.h"

#ifndef VOICEFACE_DEFAULT_MODEL_PATH
#error "VOICEFACE_DEFAULT_MODEL_PATH must name the model file to embed"
#endif

VOICEFACE_EMBED_FILE(voiceface_default_model, VOICEFACE_DEFAULT_MODEL_PATH);
