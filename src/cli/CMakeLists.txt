add_executable(voiceface main.cpp commands.cpp training_commands.cpp review_commands.cpp progress_reporters.cpp)
target_compile_definitions(voiceface PRIVATE VOICEFACE_VERSION="${PROJECT_VERSION}")
target_link_libraries(voiceface PRIVATE
  voiceface::jobs voiceface::review voiceface::train CLI11::CLI11 nlohmann_json::nlohmann_json)
# The executable sits at the top of the build tree: build/voiceface.
set_target_properties(voiceface PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
voiceface_warnings(voiceface)
install(TARGETS voiceface RUNTIME DESTINATION bin)
