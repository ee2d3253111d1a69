# AuTrack and everything that makes or reshapes one without a model: OpenFace CSV
# read/write, gap bridging, retiming, shaping (the expression knobs). Depends on common only.
add_library(voiceface_track STATIC au_track.cpp openface_csv.cpp retime.cpp shape.cpp)
add_library(voiceface::track ALIAS voiceface_track)
target_link_libraries(voiceface_track PUBLIC voiceface::common)
voiceface_warnings(voiceface_track)
