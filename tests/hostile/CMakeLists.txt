# The hostile corpus (make_corpus.sh: broken, lying and strange inputs made from one real
# take) run through render, make, predict and compare by the real executable, with bounds
# on time and memory; and the output-safety checks (README.md).
#
# The corpus is a CTest fixture: hostile_corpus rebuilds it before any of the cases run
# (about 7 s; it holds sparse files of 5 and 16 GiB that take no disk). A test program
# started by hand makes it itself if it is missing.
set(VOICEFACE_HOSTILE_CORPUS ${CMAKE_CURRENT_BINARY_DIR}/corpus)
add_test(NAME hostile_corpus
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/make_corpus.sh ${VOICEFACE_HOSTILE_CORPUS})
set_tests_properties(hostile_corpus PROPERTIES FIXTURES_SETUP hostile_corpus TIMEOUT 120)

voiceface_test(hostile_tests
  hostile_test.cpp
  hostile_support.cpp
  LIBS voiceface_mp4_probe
  TEST_PREFIX hostile.
  PROPERTIES FIXTURES_REQUIRED hostile_corpus)
target_compile_definitions(hostile_tests PRIVATE
  VOICEFACE_HOSTILE_CORPUS="${VOICEFACE_HOSTILE_CORPUS}"
  VOICEFACE_HOSTILE_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/make_corpus.sh")
# The tests run build/voiceface, so building them builds it.
add_dependencies(hostile_tests voiceface)
