cmake_minimum_required(VERSION 3.25)
project(voiceface VERSION 0.1.0 DESCRIPTION "Speech to talking cartoon face video" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(VOICEFACE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(VOICEFACE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
# Hardening builds (tests/fuzz/README.md). One clang build directory can serve both:
#   cmake -S . -B build-asan -DCMAKE_CXX_COMPILER=clang++ -DVOICEFACE_SANITIZE=ON -DVOICEFACE_FUZZ=ON
# SANITIZE: AddressSanitizer + UndefinedBehaviorSanitizer on every target of ours (libraries,
# the program, tests, benchmarks); any UB report aborts. Third-party libraries (libtorch,
# FFmpeg, ...) are not instrumented, but their memory calls go through ASan's allocator.
# FUZZ: the libFuzzer targets of tests/fuzz (clang only); it implies SANITIZE, and every
# target of ours also gets libFuzzer's coverage instrumentation (-fsanitize=fuzzer-no-link)
# so that the fuzzers see inside the readers. The coverage hooks are no-ops outside a fuzzer,
# so the same build runs the test suite too.
option(VOICEFACE_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(VOICEFACE_FUZZ "Build the libFuzzer targets (clang; implies VOICEFACE_SANITIZE)" OFF)
if(VOICEFACE_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VOICEFACE_FUZZ needs clang for libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
if(VOICEFACE_SANITIZE OR VOICEFACE_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(VOICEFACE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# Warnings for our own targets only; third-party headers are included as SYSTEM.
function(voiceface_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
endfunction()

# ---- third-party dependencies (all Debian 12 packages, see .ci/install-deps) ----
find_package(PkgConfig REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
pkg_check_modules(LIBAV REQUIRED IMPORTED_TARGET
  libavformat libavcodec libavutil libswresample libswscale)
find_package(Threads REQUIRED)  # the pipeline draws frames on a thread of its own
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
# pkg-config rather than OpenImageIOConfig.cmake: Debian's config insists on the
# command-line tools (openimageio-tools) being installed, which we do not need.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
find_package(Torch REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# ---- the pipeline, one library per stage; lower stages never include higher ones ----
add_subdirectory(src/common)     # errors, rational time, progress, atomic output files
add_subdirectory(src/audio)      # AudioClip: decode any file, resample for analysis
add_subdirectory(src/track)      # AuTrack: OpenFace CSV read/write, gaps, retiming, shaping
add_subdirectory(src/exports)    # AuTrack -> Rhubarb cues, ARKit blendshapes, Live2D curves
add_subdirectory(render)         # AuTrack frame -> cartoon face image (OpenCV only)
add_subdirectory(src/mux)        # frames + AudioClip -> MP4 (H.264 + AAC)
add_subdirectory(src/features)   # AudioClip -> Karras autocorrelation features
add_subdirectory(src/degrade)    # noisy, reverberant, telephone, codec copies of speech
add_subdirectory(src/check)      # AudioClip + AuTrack -> sync report (lag, mouth open in silence/speech)
add_subdirectory(src/model)      # networks, model file, AudioClip -> AuTrack predictor
add_subdirectory(src/train)      # data sets, losses, trainer, evaluation metrics
add_subdirectory(src/pipeline)   # track sources, rendering to outputs (MP4, PNG frames, sheets)
add_subdirectory(src/jobs)       # the job API: one function per command, batch included
add_subdirectory(src/review)     # impression tests: blinded stimuli, the raters' page, scoring
add_subdirectory(src/cli)        # the voiceface executable: arguments -> jobs, errors -> exit codes
add_subdirectory(examples)       # helper programs of the examples (plots for the paper experiment)

if(VOICEFACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
