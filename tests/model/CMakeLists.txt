voiceface_test(model_test network_test.cpp lstm_test.cpp model_file_test.cpp predictor_test.cpp
  LIBS voiceface::model voiceface::audio)
