#!/usr/bin/env bash
# Runs the fuzz targets, one after another, each for SECONDS:
#   bash tests/fuzz/run.sh SECONDS [TARGET...]      (targets: openface_csv audio model_file style_file)
# Builds nothing: the fuzzers come from the clang build directory $VOICEFACE_FUZZ_BUILD
# (default build-asan, relative to the repository root), configured with -DVOICEFACE_FUZZ=ON
# and built with `cmake --build DIR --target fuzzers`. Everything it writes stays under
# DIR/fuzz: seeds/<target> (made by make_seeds.sh when absent), corpus/<target> (the working
# corpus, kept between runs), findings/<target> (libFuzzer's crash-/leak-/timeout-/oom-
# files) and logs/<target>.log. Exits 1 if any target found something, 2 on misuse.
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
all_targets=(openface_csv audio model_file style_file)

if [ $# -lt 1 ] || ! [[ $1 =~ ^[0-9]+$ ]] || [ "$1" -lt 1 ]; then
  echo "usage: $0 SECONDS [TARGET...]   (targets: ${all_targets[*]})" >&2
  exit 2
fi
seconds=$1
shift
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all_targets[@]}")

build=${VOICEFACE_FUZZ_BUILD:-build-asan}
[[ $build = /* ]] || build="$src/$build"
work="$build/fuzz"
for target in "${targets[@]}"; do
  if [[ " ${all_targets[*]} " != *" $target "* ]]; then
    echo "run.sh: unknown target '$target' (targets: ${all_targets[*]})" >&2
    exit 2
  fi
  if [ ! -x "$build/tests/fuzz/fuzz_$target" ]; then
    echo "run.sh: no $build/tests/fuzz/fuzz_$target; configure $build with -DVOICEFACE_FUZZ=ON" \
      "and run: cmake --build $build --target fuzzers" >&2
    exit 2
  fi
done

# Sanitizer settings (README.md, "Suppressions"): the user's own ASAN_OPTIONS etc. win.
# shellcheck source=tests/fuzz/sanitizer_env.sh
source "$src/tests/fuzz/sanitizer_env.sh"

status=0
summary=()
for target in "${targets[@]}"; do
  seeds="$work/seeds/$target"
  corpus="$work/corpus/$target"
  findings="$work/findings/$target"
  log="$work/logs/$target.log"
  [ -d "$seeds" ] || bash "$src/tests/fuzz/make_seeds.sh" "$work/seeds" "$build" "$target"
  mkdir -p "$corpus" "$findings" "$(dirname "$log")"
  inputs=("$corpus" "$seeds")
  [ -d "$src/tests/fuzz/regressions/$target" ] && inputs+=("$src/tests/fuzz/regressions/$target")

  echo "run.sh: fuzzing $target for $seconds s (log: $log)"
  marker=$(mktemp)
  start=$(date +%s)
  rc=0
  # The first directory is the one libFuzzer adds new inputs to; the others are only read.
  # -malloc_limit_mb: no single allocation of a reader may take 1 GiB on inputs this small.
  nice -n 10 "$build/tests/fuzz/fuzz_$target" "${inputs[@]}" \
    -dict="$src/tests/fuzz/dict/$target.dict" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 \
    -artifact_prefix="$findings/" -print_final_stats=1 >"$log" 2>&1 || rc=$?
  elapsed=$(($(date +%s) - start))

  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  units=$(find "$corpus" -type f | wc -l)
  bytes=$(du -sb "$corpus" | cut -f1)
  new=$(find "$findings" -type f -newer "$marker" \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) | sort)
  rm -f "$marker"
  count=$(printf '%s' "$new" | grep -c . || true)
  if [ "$rc" -ne 0 ] || [ "$count" -gt 0 ]; then
    status=1
    echo "run.sh: $target FOUND something (libFuzzer exit $rc); the report:"
    grep -m1 -B2 -A30 -E '^==[0-9]+==ERROR|^FINDING|runtime error|ALARM|out-of-memory|deadly signal' "$log" || tail -n 40 "$log"
    [ -n "$new" ] && printf '  reproducer: %s\n' $new
  fi
  summary+=("$(printf '%-13s %6s s %12s execs %6s inputs (%s bytes) %3s findings' \
    "$target" "$elapsed" "${execs:-?}" "$units" "$bytes" "$count")")
done

echo "run.sh: summary (corpora and findings under $work)"
printf '  %s\n' "${summary[@]}"
exit "$status"
