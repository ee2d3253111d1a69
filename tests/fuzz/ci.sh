#!/usr/bin/env bash
# CI's sanitizer step, after .ci/run's Release build and suite (which installs the packages):
#   bash tests/fuzz/ci.sh
# 1. configures and builds the clang ASan + UBSan + libFuzzer directory ($VOICEFACE_FUZZ_BUILD,
#    default build-asan), only the test programs below and the fuzzers;
# 2. runs those programs' tests (not labelled slow) under the sanitizers;
# 3. runs each fuzz target for $VOICEFACE_CI_FUZZ_SECONDS (default 30) through run.sh,
#    which also replays tests/fuzz/regressions.
# Exits non-zero if a test fails, a sanitizer reports, or a fuzzer finds something; the
# fuzzers run whatever the tests did.
set -euo pipefail
cd "$(dirname "$0")/../.."

build=${VOICEFACE_FUZZ_BUILD:-build-asan}
jobs=${VOICEFACE_CI_JOBS:-$(nproc)}

# The part of the suite that runs under the sanitizers (README.md here, "Sanitizers in CI",
# says why): the test programs of the stages that read untrusted files or do their own
# index and buffer arithmetic, and of model_test all but the cases whose time goes into
# libtorch's arithmetic, which ASan cannot see into.
programs=(
  audio_tests track_tests features_test degrade_tests check_tests
  render_rig_test render_draw_test render_style_file_test render_layout_test
  test_mp4_writer model_test fuzz_regression_test
)
torch_bound='^(Predictor|AllArchitectures/EveryNetwork)\.'

started=$(date +%s)
phase() { echo "ci.sh: $1 after $(($(date +%s) - started)) s"; }

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S . -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DVOICEFACE_SANITIZE=ON -DVOICEFACE_FUZZ=ON -DVOICEFACE_BUILD_BENCHMARKS=OFF "${launcher[@]}"
cmake --build "$build" -j "$jobs" --target "${programs[@]}" fuzzers
phase "built"

# shellcheck source=tests/fuzz/sanitizer_env.sh
source tests/fuzz/sanitizer_env.sh
export OMP_NUM_THREADS=1  # as in .ci/run: one Torch/OpenBLAS thread per test process
labels=$(IFS='|'; echo "${programs[*]}")
status=0
ctest --test-dir "$build" --output-on-failure -j "$jobs" -LE slow -L "^($labels)\$" -E "$torch_bound" || status=1
phase "tests run"

# The fuzzers run even when a test failed, so that one CI run reports both.
bash tests/fuzz/run.sh "${VOICEFACE_CI_FUZZ_SECONDS:-30}" || status=1
phase "fuzzed"
exit "$status"
