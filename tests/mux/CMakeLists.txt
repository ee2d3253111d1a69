# The MP4 probe: libavformat/libavcodec reading back what voiceface wrote. A library so
# that every end-to-end test (render, compare, make) checks its MP4 the same way.
add_library(voiceface_mp4_probe STATIC mp4_probe.cpp)
target_include_directories(voiceface_mp4_probe PUBLIC ${PROJECT_SOURCE_DIR}/tests)  # "mux/mp4_probe.h"
target_link_libraries(voiceface_mp4_probe PUBLIC voiceface::common PRIVATE PkgConfig::LIBAV)
voiceface_warnings(voiceface_mp4_probe)

# The source WAVs are read with libsndfile directly, so these tests do not depend on the
# audio stage.
voiceface_test(test_mp4_writer test_mp4_writer.cpp
  LIBS voiceface::mux voiceface_mp4_probe PkgConfig::SNDFILE)
