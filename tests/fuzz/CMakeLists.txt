# Fuzzing (README.md here): the readers' libFuzzer programs, built with VOICEFACE_FUZZ, and
# in every build the regression test that replays their findings and the seed corpus.
find_package(ZLIB REQUIRED)  # crc32, to mend a mutated model file's checksum

# What each target does with one input; shared by the fuzzers and the regression test.
add_library(voiceface_fuzz_readers STATIC readers.cpp)
target_include_directories(voiceface_fuzz_readers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voiceface_fuzz_readers
  PUBLIC voiceface::track voiceface::audio voiceface::model voiceface_style_file
  PRIVATE ZLIB::ZLIB)
voiceface_warnings(voiceface_fuzz_readers)

# The model-file seeds: small random-weight models written by the product's own save_model.
add_executable(make_model_seeds make_model_seeds.cpp)
target_link_libraries(make_model_seeds PRIVATE voiceface::model)
voiceface_warnings(make_model_seeds)

voiceface_test(fuzz_regression_test regression_test.cpp LIBS voiceface_fuzz_readers PkgConfig::LIBAV)
add_dependencies(fuzz_regression_test make_model_seeds)

set(VOICEFACE_FUZZ_TARGETS openface_csv audio model_file style_file)
if(VOICEFACE_FUZZ)
  foreach(reader ${VOICEFACE_FUZZ_TARGETS})
    add_executable(fuzz_${reader} fuzz_target.cpp)
    target_compile_definitions(fuzz_${reader} PRIVATE VOICEFACE_FUZZ_TARGET="${reader}")
    target_compile_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(fuzz_${reader} PRIVATE voiceface_fuzz_readers)
    voiceface_warnings(fuzz_${reader})
    list(APPEND fuzzers fuzz_${reader})
  endforeach()
  # `cmake --build B --target fuzzers`: what tests/fuzz/run.sh needs.
  add_custom_target(fuzzers DEPENDS ${fuzzers} make_model_seeds)
endif()
