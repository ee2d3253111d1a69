# Exports of an AU track for other tools: Rhubarb Lip Sync mouth cues (TSV, JSON, XML),
# ARKit blendshapes (CSV, JSON), Live2D motion3.json. Depends on the track alone.
add_library(voiceface_exports STATIC exports.cpp mouth_cues.cpp blendshapes.cpp)
add_library(voiceface::exports ALIAS voiceface_exports)
target_link_libraries(voiceface_exports PUBLIC voiceface::track PRIVATE nlohmann_json::nlohmann_json)
voiceface_warnings(voiceface_exports)
