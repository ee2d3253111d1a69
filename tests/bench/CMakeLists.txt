# Google Benchmark programs (built with VOICEFACE_BUILD_BENCHMARKS, not run by CTest:
# timings on a shared 2-core machine are for people, not for pass/fail).
find_package(benchmark REQUIRED)

# voiceface_benchmark(NAME sources... LIBS libs...)
function(voiceface_benchmark name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE benchmark::benchmark ${ARG_LIBS})
  voiceface_warnings(${name})
endfunction()

# Encode speed of the MP4 writer on cartoon-like frames (flat colours, anti-aliased
# edges, small motion), as the renderer makes them.
voiceface_benchmark(bench_mp4_writer bench_mp4_writer.cpp
  LIBS voiceface::mux opencv_core opencv_imgproc)

# Predict speed (audio seconds per wall second, 2 threads) of every architecture on a real
# RAVDESS take and on a 60 s concatenation of takes.
voiceface_benchmark(predict_bench predict_bench.cpp LIBS voiceface::model voiceface::audio)
target_compile_definitions(predict_bench PRIVATE VOICEFACE_BENCH_DATA="${PROJECT_SOURCE_DIR}/tests/data")

# Render + encode speed (frames/s) of the real pipeline on a RAVDESS take: FaceRenderer +
# Mp4Writer at 512x512 and 1280x720, and the compare layout at 1280x720.
voiceface_benchmark(pipeline_bench pipeline_bench.cpp
  LIBS voiceface::render voiceface::mux voiceface::audio voiceface::track)
target_compile_definitions(pipeline_bench PRIVATE VOICEFACE_BENCH_DATA="${PROJECT_SOURCE_DIR}/tests/data")

# make against its encode-only ceiling on 60 s of speech, with render, encode and predict
# alone, all measured in one run (ratios, medians of 3 repetitions): docs/performance.md.
add_executable(make_bench make_bench.cpp)
target_link_libraries(make_bench PRIVATE voiceface::jobs voiceface::mux voiceface::audio voiceface::render
  PkgConfig::SNDFILE)
target_compile_definitions(make_bench PRIVATE VOICEFACE_BENCH_DATA="${PROJECT_SOURCE_DIR}/tests/data"
  VOICEFACE_CLI="$<TARGET_FILE:voiceface>")
add_dependencies(make_bench voiceface)
voiceface_warnings(make_bench)

# Training seconds per step and per epoch of every network on one thread, against its
# FLOPs per step and sgemm's throughput measured in the same run: docs/performance.md.
add_executable(train_bench train_bench.cpp)
target_link_libraries(train_bench PRIVATE voiceface::train)
target_compile_definitions(train_bench PRIVATE VOICEFACE_BENCH_DATA="${PROJECT_SOURCE_DIR}/tests/data")
voiceface_warnings(train_bench)
