add_library(voiceface_track STATIC au_track.cpp)
add_library(voiceface::track ALIAS voiceface_track)
target_link_libraries(voiceface_track PUBLIC voiceface::common)
voiceface_warnings(voiceface_track)
