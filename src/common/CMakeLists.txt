add_library(voiceface_common STATIC atomic_output.cpp csv.cpp error.cpp frame_rate.cpp interrupt.cpp video_format.cpp)
add_library(voiceface::common ALIAS voiceface_common)
target_include_directories(voiceface_common PUBLIC ${PROJECT_SOURCE_DIR}/src)
voiceface_warnings(voiceface_common)
