voiceface_test(features_test autocorrelation_test.cpp LIBS voiceface::features voiceface::audio)
