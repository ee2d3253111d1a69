# Karras autocorrelation features: plain C++, no torch, so tools and tests that only need
# the features stay light.
add_library(voiceface_features STATIC autocorrelation.cpp loudness.cpp)
add_library(voiceface::features ALIAS voiceface_features)
target_link_libraries(voiceface_features PUBLIC voiceface::common)
voiceface_warnings(voiceface_features)
