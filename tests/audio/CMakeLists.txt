voiceface_test(audio_tests decode_test.cpp resample_test.cpp streaming_test.cpp audio_test_util.cpp LIBS voiceface::audio)
