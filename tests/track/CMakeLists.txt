voiceface_test(track_tests openface_csv_test.cpp retime_test.cpp shape_test.cpp LIBS voiceface::track)
