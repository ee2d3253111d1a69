# The common layer: exact frame times, atomic outputs, the one output check, interrupts,
# video format names.
voiceface_test(common_tests frame_rate_test.cpp atomic_output_test.cpp output_check_test.cpp interrupt_test.cpp
  video_format_test.cpp
  LIBS voiceface::common)
