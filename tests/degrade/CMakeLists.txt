voiceface_test(degrade_tests degrade_test.cpp LIBS voiceface::degrade voiceface::audio voiceface::features)
