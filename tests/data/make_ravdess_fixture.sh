#!/usr/bin/env bash
# Rebuilds tests/data/ravdess, the small excerpt of the RAVDESS corpus that the test suite
# runs on when the full corpus is not there: 24 takes, two of each of actors 01-08 and
# 17-20 (the development split's training and validation actors), the audio losslessly
# re-encoded as FLAC (the same 16-bit samples, a sixth of the size), the OpenFace CSVs
# copied unchanged, and a MANIFEST.csv in the corpus's own format.
#
#   bash tests/data/make_ravdess_fixture.sh [CORPUS_DIR]   # default ../shared/data/ravdess
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
corpus=${1:-${VOICEFACE_DATA:-$here/../../../shared/data}/ravdess}
out=$here/ravdess
[ -f "$corpus/MANIFEST.csv" ] || { echo "make_ravdess_fixture: no $corpus/MANIFEST.csv" >&2; exit 3; }

# Two takes per actor: normal intensity, statement 1, repetition 1; and strong intensity,
# statement 2, repetition 1. Different sentences and intensities, the same for everyone.
takes=()
for actor in 01 02 03 04 05 06 07 08 17 18 19 20; do
  takes+=("03-01-03-01-01-01-$actor" "03-01-03-02-02-01-$actor")
done

tmp=$(mktemp -d "$here/.ravdess-fixture.XXXXXX")
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/openface"
echo "audio,labels,frames" > "$tmp/MANIFEST.csv"
for take in "${takes[@]}"; do
  actor=${take: -2}
  label=01-${take#03-}
  row=$(grep "/$take.wav," "$corpus/MANIFEST.csv") || { echo "make_ravdess_fixture: $take is not in $corpus/MANIFEST.csv" >&2; exit 3; }
  frames=${row##*,}
  mkdir -p "$tmp/audio/Actor_$actor"
  sox "$corpus/audio/Actor_$actor/$take.wav" "$tmp/audio/Actor_$actor/$take.flac"
  cp "$corpus/openface/$label.csv" "$tmp/openface/$label.csv"
  echo "audio/Actor_$actor/$take.flac,openface/$label.csv,$frames" >> "$tmp/MANIFEST.csv"
done
rm -rf "$out"
mv "$tmp" "$out"
trap - EXIT
echo "make_ravdess_fixture: ${#takes[@]} takes in $out ($(du -sh "$out" | cut -f1))"
