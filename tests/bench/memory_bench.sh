#!/usr/bin/env bash
# Peak memory of `voiceface make` and `voiceface predict` against the input's length: the
# RAVDESS fixture's 24 takes joined end to end, looped and cut to 1, 10 and 60 minutes
# (48 kHz mono 16-bit WAV, as the takes are), each run once under GNU time at the defaults
# (512x512, 30 fps, the built-in model, all cores). Prints the peak resident set size
# ("Maximum resident set size"), the wall time and the CPU time (user + system: on a
# shared machine the steadier of the two) of each run, then the 60/10 minute ratio of the
# peaks. A benchmark for people, not a test: nothing here passes or fails on a
# number (docs/performance.md, "Memory on long inputs", has the figures and what they are
# made of).
#
#   bash tests/bench/memory_bench.sh [BUILD_DIR] [MINUTES...]   # defaults: build 1 10 60
#
# The 60-minute input is a 330 MB WAV and its make takes a while (about as long as the
# audio on a 2-core CPU): VOICEFACE_BENCH_DIR=DIR keeps the inputs there between runs
# (default: a temporary directory, removed at the end); VOICEFACE_BENCH_COMMANDS="make"
# runs only that command (default "make predict"). Runs at `nice -n 19`.
set -euo pipefail
build=${1:-build}
shift || true
minutes=("$@")
[ ${#minutes[@]} -gt 0 ] || minutes=(1 10 60)
voiceface=$(cd "$build" && pwd)/voiceface
[ -x "$voiceface" ] || { echo "memory_bench: no $voiceface (build first)" >&2; exit 2; }
here=$(cd "$(dirname "$0")" && pwd)
fixture=$here/../data/ravdess
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
inputs=${VOICEFACE_BENCH_DIR:-$out/inputs}
mkdir -p "$inputs"

# One round of every take in MANIFEST.csv order (about 90 s), then each length from it.
round=$inputs/round.wav
if [ ! -f "$round" ]; then
  mapfile -t takes < <(tail -n +2 "$fixture/MANIFEST.csv" | cut -d, -f1 | sed "s|^|$fixture/|")
  sox "${takes[@]}" "$round"
fi
round_seconds=$(soxi -D "$round")
for m in "${minutes[@]}"; do
  input=$inputs/speech-${m}min.wav
  [ -f "$input" ] && continue
  repeats=$(awk -v m="$m" -v r="$round_seconds" 'BEGIN {print int(m * 60 / r)}')
  sox "$round" "$input" repeat "$repeats" trim 0 "$((m * 60))"
done

echo "memory_bench: $voiceface, $(nproc) cores"
printf '%-8s %-8s %10s %10s %10s\n' command minutes "peak MB" "wall s" "CPU s"
declare -A peak
read -r -a commands <<< "${VOICEFACE_BENCH_COMMANDS:-make predict}"
for command in "${commands[@]}"; do
  for m in "${minutes[@]}"; do
    input=$inputs/speech-${m}min.wav
    if [ "$command" = make ]; then
      args=(make "$input" -o "$out/face.mp4" --overwrite)
    else
      args=(predict "$input" -o "$out/track.csv" --overwrite)
    fi
    nice -n 19 /usr/bin/time -v -o "$out/time.txt" "$voiceface" --quiet "${args[@]}"
    rss_kb=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$out/time.txt")
    wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$out/time.txt" |
           awk -F: '{s = 0; for (i = 1; i <= NF; ++i) s = s * 60 + $i; printf "%.1f", s}')
    cpu=$(awk -F': ' '/User time|System time/ {s += $2} END {printf "%.1f", s}' "$out/time.txt")
    peak[$command-$m]=$rss_kb
    printf '%-8s %-8s %10d %10s %10s\n' "$command" "$m" "$((rss_kb / 1024))" "$wall" "$cpu"
  done
done
for command in "${commands[@]}"; do
  if [ -n "${peak[$command-10]:-}" ] && [ -n "${peak[$command-60]:-}" ]; then
    awk -v c="$command" -v a="${peak[$command-10]}" -v b="${peak[$command-60]}" \
      'BEGIN {printf "%s: peak at 60 min / peak at 10 min = %.2f\n", c, b / a}'
  fi
done
