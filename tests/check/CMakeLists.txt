# The sync report on real RAVDESS speech and its OpenFace tracks: the lag of the true
# tracks, tracks shifted by known amounts, digital silence with the mouth closed and
# open, cut tracks, and the cases where a lag is undefined. Durations are read back with
# libsndfile, not with the product's decoder.
voiceface_test(check_tests sync_report_test.cpp LIBS voiceface::check PkgConfig::SNDFILE)
