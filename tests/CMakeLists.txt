find_package(GTest REQUIRED)
include(GoogleTest)

# Real data beside the checkout (../shared/data), readable by every test; the
# VOICEFACE_DATA environment variable overrides it at run time.
set(VOICEFACE_TEST_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Shared test data")

add_library(voiceface_test_support STATIC support/test_support.cpp)
target_include_directories(voiceface_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(voiceface_test_support PUBLIC voiceface::common GTest::gtest)
target_compile_definitions(voiceface_test_support PRIVATE
  VOICEFACE_TEST_DATA="${VOICEFACE_TEST_DATA}"
  VOICEFACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VOICEFACE_BINARY_DIR="${PROJECT_BINARY_DIR}")

# voiceface_test(NAME sources... LIBS libs... [TEST_PREFIX p] [PROPERTIES prop value ...]):
# one GoogleTest program, its cases registered with CTest one by one (their names
# prefixed with p), labelled with the program's name (ctest -L audio_tests;
# tests/fuzz/ci.sh picks its part of the suite so) and given the properties (e.g.
# FIXTURES_REQUIRED). Label "slow" keeps a case out of the default run.
function(voiceface_test name)
  cmake_parse_arguments(ARG "" "TEST_PREFIX" "LIBS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE voiceface_test_support GTest::gtest_main ${ARG_LIBS})
  voiceface_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${ARG_TEST_PREFIX}"
                       PROPERTIES TIMEOUT 600 LABELS ${name} ${ARG_PROPERTIES})
endfunction()

foreach(area common audio track exports render mux features degrade check model train pipeline jobs cli review slurm fuzz hostile)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

if(VOICEFACE_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
