#!/usr/bin/env bash
# Makes the fuzz targets' seed corpora from the committed fixtures (nothing generated is
# committed):
#   bash tests/fuzz/make_seeds.sh OUT_DIR BUILD_DIR [TARGET...]
# writes OUT_DIR/<target>/ for each target (default: all four). Needs ffmpeg (.ci/install-deps)
# for the audio seeds and BUILD_DIR/tests/fuzz/make_model_seeds for the model seeds.
# Every seed is a valid input its reader accepts (tests/fuzz/regression_test.cpp checks).
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
if [ $# -lt 2 ]; then
  echo "usage: $0 OUT_DIR BUILD_DIR [TARGET...]" >&2
  exit 2
fi
out=$1
build=$2
shift 2
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(openface_csv audio model_file style_file)

# OpenFace tracks: two whole fixture files (24 KB each) and, since small inputs mutate
# faster, variants of the first rows of others in the forms the reader documents
# (CRLF, a BOM, a gap of success 0, no confidence/success columns, a single frame).
seed_openface_csv() {
  local dir=$1 csvs=("$src"/tests/data/ravdess/openface/*.csv)
  cp "${csvs[0]}" "$dir/whole-a.csv"
  cp "${csvs[1]}" "$dir/whole-b.csv"
  head -n 6 "${csvs[2]}" >"$dir/five-rows.csv"
  head -n 6 "${csvs[3]}" | sed 's/$/\r/' >"$dir/crlf.csv"
  { printf '\xEF\xBB\xBF'; head -n 4 "${csvs[4]}"; } >"$dir/bom.csv"
  # success is the 5th field of FeatureExtraction's output: rows 2 and 3 become a gap.
  head -n 5 "${csvs[5]}" | awk -F', ' -v OFS=', ' 'NR == 3 || NR == 4 { $5 = "0" } { print }' >"$dir/gap.csv"
  head -n 6 "${csvs[6]}" | cut -d, -f1,2,3,6- >"$dir/no-confidence-success.csv"
  head -n 2 "${csvs[7]}" >"$dir/one-frame.csv"
}

# Audio: 0.1 s of a fixture take (and of examples/hello.wav) in each container and sample
# format the decoder meets: libsndfile's (WAV, FLAC, Ogg, AIFF) and FFmpeg's (MP3, M4A, ...).
seed_audio() {
  local dir=$1 take="$src/tests/data/ravdess/audio/Actor_01/03-01-03-01-01-01-01.flac"
  local cut=(-nostdin -loglevel error -y -ss 1.0 -t 0.1 -i "$take" -map_metadata -1)
  ffmpeg "${cut[@]}" -c:a pcm_s16le "$dir/s16-48k.wav"
  ffmpeg "${cut[@]}" -ar 8000 -c:a pcm_u8 "$dir/u8-8k.wav"
  ffmpeg "${cut[@]}" -ar 44100 -ac 2 -c:a pcm_f32le "$dir/f32-stereo.wav"
  ffmpeg "${cut[@]}" -ar 16000 -c:a flac "$dir/16k.flac"
  ffmpeg "${cut[@]}" -ar 22050 -c:a libvorbis "$dir/vorbis.ogg"
  ffmpeg "${cut[@]}" -c:a pcm_s24be -f aiff "$dir/s24.aiff"
  ffmpeg "${cut[@]}" -ar 24000 -c:a libmp3lame -b:a 32k "$dir/lame.mp3"
  ffmpeg "${cut[@]}" -c:a aac -b:a 32k "$dir/aac.m4a"
  ffmpeg "${cut[@]}" -c:a libopus -b:a 16k "$dir/opus.opus"
  ffmpeg -nostdin -loglevel error -y -t 0.1 -i "$src/examples/hello.wav" -map_metadata -1 -c:a pcm_s16le "$dir/hello.wav"
}

seed_model_file() {
  local dir=$1 maker="$build/tests/fuzz/make_model_seeds"
  if [ ! -x "$maker" ]; then
    echo "make_seeds.sh: no $maker (build the make_model_seeds target)" >&2
    return 1
  fi
  "$maker" "$dir" >/dev/null
}

# Styles: the example in docs/face-rig.md, the built-in bases, and one that sets every
# top-level key from the tests' style.
seed_style_file() {
  local dir=$1
  awk '/^```json$/ { on = 1; next } /^```$/ { on = 0 } on' "$src/docs/face-rig.md" >"$dir/face-rig-example.json"
  echo '{}' >"$dir/empty.json"
  echo '{"base": "friendly"}' >"$dir/friendly.json"
  echo '{"base": "anime", "hair": "long", "fringe": "blunt", "ears": false}' >"$dir/anime-long.json"
  echo '{"hair": "none", "colours": {"skin": "#FFCC99"}, "proportions": {"eye_width": 0.12}}' >"$dir/bald.json"
}

for target in "${targets[@]}"; do
  case $target in
    openface_csv | audio | model_file | style_file) ;;
    *) echo "make_seeds.sh: unknown target '$target'" >&2; exit 2 ;;
  esac
  rm -rf "${out:?}/$target"
  mkdir -p "$out/$target"
  "seed_$target" "$out/$target"
done
