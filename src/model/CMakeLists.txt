# Networks, the model file, the built-in default model and the predictor (libtorch).
add_library(voiceface_model STATIC network.cpp lstm.cpp model_file.cpp default_model.cpp predictor.cpp)
add_library(voiceface::model ALIAS voiceface_model)
# TORCH_CXX_FLAGS (-D_GLIBCXX_USE_CXX11_ABI=1 on Debian) reach us as the torch target's
# INTERFACE_COMPILE_OPTIONS through TORCH_LIBRARIES, so every user of this library is
# compiled with the ABI libtorch was built with.
target_link_libraries(voiceface_model PUBLIC voiceface_features voiceface::track voiceface::audio
  ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json)
voiceface_warnings(voiceface_model)

# The default model is embedded in the binary (default_model_data.cpp, .incbin) so it is
# found wherever the program runs from. The glob is re-checked at every build
# (CONFIGURE_DEPENDS), so adding the file re-runs CMake, and OBJECT_DEPENDS rebuilds the
# embedding object when a retrained file replaces it. Without the file the build still
# works and load_default_model() says none is built in.
file(GLOB VOICEFACE_DEFAULT_MODEL CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/default/voiceface-default.vfm)
if(VOICEFACE_DEFAULT_MODEL)
  target_sources(voiceface_model PRIVATE default_model_data.cpp)
  set_source_files_properties(default_model_data.cpp PROPERTIES
    OBJECT_DEPENDS ${VOICEFACE_DEFAULT_MODEL}
    COMPILE_DEFINITIONS "VOICEFACE_DEFAULT_MODEL_PATH=\"${VOICEFACE_DEFAULT_MODEL}\"")
  target_compile_definitions(voiceface_model PRIVATE VOICEFACE_HAVE_DEFAULT_MODEL=1)
  message(STATUS "voiceface: embedding default model ${VOICEFACE_DEFAULT_MODEL}")
else()
  target_compile_definitions(voiceface_model PRIVATE VOICEFACE_HAVE_DEFAULT_MODEL=0)
  message(STATUS "voiceface: no default model (src/model/default/voiceface-default.vfm); building without one")
endif()
