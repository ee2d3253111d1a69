# The audio input stage: decode any file to an AudioClip (libsndfile for WAV/FLAC/Ogg/AIFF,
# libavformat/libavcodec for the rest), and derive the 16 kHz mono analysis signal
# (libswresample).
add_library(voiceface_audio STATIC decode.cpp resample.cpp)
add_library(voiceface::audio ALIAS voiceface_audio)
target_link_libraries(voiceface_audio
  PUBLIC voiceface::common
  PRIVATE PkgConfig::SNDFILE PkgConfig::LIBAV)
voiceface_warnings(voiceface_audio)
