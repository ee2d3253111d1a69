# The sync report (voiceface check, batch --report): how well a track's mouth follows its
# audio's loudness, with no ground truth. Reads an AudioClip's analysis signal and an
# AuTrack; depends on the audio, features and track stages, nothing above them.
add_library(voiceface_check STATIC sync_report.cpp)
add_library(voiceface::check ALIAS voiceface_check)
target_link_libraries(voiceface_check
  PUBLIC voiceface::audio voiceface::features voiceface::track
  PRIVATE nlohmann_json::nlohmann_json)
voiceface_warnings(voiceface_check)
