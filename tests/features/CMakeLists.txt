voiceface_test(features_test autocorrelation_test.cpp feature_stream_test.cpp LIBS voiceface::features voiceface::audio)
