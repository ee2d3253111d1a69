#!/usr/bin/env bash
# Batch throughput on this machine: N TTS files (espeak-ng, several voices, languages and
# rates, 1.5-5 s each) through `voiceface batch` with --jobs 1 and with --jobs 2, at the
# defaults (512x512, 30 fps, the built-in model). Prints audio minutes per wall minute for
# each, the scaling ratio, and the peak RSS of each run (GNU time) with what the second job
# adds. A benchmark for people, not a test: nothing here passes or fails on a number.
#
#   bash tests/bench/batch_bench.sh [BUILD_DIR] [FILES]      # defaults: build 50
set -euo pipefail
build=${1:-build}
files=${2:-50}
voiceface=$(cd "$build" && pwd)/voiceface
[ -x "$voiceface" ] || { echo "batch_bench: no $voiceface (build first)" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

voices=(en-us en-gb+f3 de fr es it en-us+m3 pt)
sentences=("The quick brown fox jumps over the lazy dog."
           "Kids are talking by the door, and the dogs are sitting by the door."
           "Please call Stella and ask her to bring these things with her from the store."
           "A talking face that follows the voice, frame by frame."
           "Six spoons of fresh snow peas.")
for i in $(seq 0 $((files - 1))); do
  voice=${voices[$((i % ${#voices[@]}))]}
  text=${sentences[$((i % ${#sentences[@]}))]}
  mkdir -p "$work/in/$voice"
  espeak-ng -v "$voice" -s $((130 + (i * 7) % 90)) -w "$work/in/$voice/take-$i.wav" "$text"
done
total=$(for f in "$work"/in/*/*.wav; do soxi -D "$f"; done | awk '{s += $1} END {printf "%.1f", s}')
echo "batch_bench: $files files, $total s of speech, $(nproc) cores"

run() {
  local jobs=$1
  /usr/bin/time -f "%e %M" -o "$work/time-$jobs" \
    "$voiceface" --quiet batch "$work/in" --out-dir "$work/out-$jobs" --jobs "$jobs" --report "$work/report-$jobs.csv"
  read -r wall rss_kb < "$work/time-$jobs"
  local rate
  rate=$(awk -v a="$total" -v w="$wall" 'BEGIN {printf "%.1f", a / w}')
  echo "jobs $jobs: $wall s wall, $rate audio min per wall min, peak RSS $((rss_kb / 1024)) MB"
  echo "$rate" > "$work/rate-$jobs"
  echo "$rss_kb" > "$work/rss-$jobs"
}
run 1
run 2
awk -v a="$(cat "$work/rate-1")" -v b="$(cat "$work/rate-2")" 'BEGIN {printf "scaling, jobs 2 over jobs 1: %.2fx\n", b / a}'
# The workers share one process and one model: what a second job costs is the difference.
echo "memory: $(( $(cat "$work/rss-1") / 1024 )) MB for one job, +$(( ($(cat "$work/rss-2") - $(cat "$work/rss-1")) / 1024 )) MB for the second"
