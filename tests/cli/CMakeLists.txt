# The voiceface executable run as a user runs it (tests/support's run_voiceface): render,
# compare and rig-sheet end to end on real RAVDESS takes, the command line itself, bad
# input and unwritable outputs with their exit codes, and the progress events.
# Outputs are read back independently of the product: MP4s with the libav probe, PNGs
# with OpenCV's codecs, the source WAVs with libsndfile.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs)

voiceface_test(cli_tests
  cli_support.cpp
  render_command_test.cpp
  compare_command_test.cpp
  command_line_test.cpp
  bad_input_test.cpp
  progress_test.cpp
  docs_examples_test.cpp
  make_predict_command_test.cpp
  corpus_test.cpp
  batch_command_test.cpp
  check_command_test.cpp
  interop_test.cpp
  LIBS voiceface_mp4_probe voiceface::render opencv_imgcodecs PkgConfig::SNDFILE nlohmann_json::nlohmann_json)
# The tests run build/voiceface, so building them builds it.
add_dependencies(cli_tests voiceface)
