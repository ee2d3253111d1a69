# Degraded copies of speech (noise, babble, reverberation, the telephone band, lossy
# codecs, level and speed changes) for training augmentation and robustness evaluation.
add_library(voiceface_degrade STATIC degrade.cpp)
add_library(voiceface::degrade ALIAS voiceface_degrade)
target_link_libraries(voiceface_degrade
  PUBLIC voiceface::common
  PRIVATE voiceface::audio voiceface::features PkgConfig::LIBAV)
voiceface_warnings(voiceface_degrade)
