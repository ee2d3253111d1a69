#!/usr/bin/env bash
# Makes the hostile corpus: files that are broken, lying or merely strange, each made from
# one real RAVDESS take (tests/data/ravdess) by a recipe here, so that the corpus is never
# a pile of unexplained binaries. tests/hostile/README.md lists what each file is and what
# voiceface must do with it; hostile_test.cpp runs the commands on them.
#
#   bash tests/hostile/make_corpus.sh OUT_DIR
#
# Needs bash, coreutils (printf, head, tail, dd, truncate, od, cat), awk, sed, gzip (its
# trailer is the CRC-32 the model file uses), sox and ffmpeg: what a Debian machine with
# voiceface's test dependencies has. No python. OUT_DIR is replaced as a whole: the corpus
# is built beside it and renamed into place, so a half-made corpus is never used.
set -euo pipefail

if [[ $# -ne 1 ]]; then
  echo "usage: $0 OUT_DIR" >&2
  exit 2
fi
out_dir=$(realpath -m -- "$1")
here=$(cd "$(dirname "$0")" && pwd)
ravdess="$here/../data/ravdess"
model="$here/../../src/model/default/voiceface-default.vfm"

build="$out_dir.part-$$"
rm -rf "$build"
mkdir -p "$build"
trap 'rm -rf "$build"' EXIT
cd "$build"

# ---------------------------------------------------------------- helpers

# Little-endian integers as raw bytes (the WAV and model headers are little-endian).
le() {  # le BYTES VALUE
  local bytes=$1 value=$2 i
  for ((i = 0; i < bytes; i++)); do
    printf "\\x$(printf %02x $(((value >> (8 * i)) & 255)))"
  done
}

# A canonical 44-byte WAV header: RIFF, a 16-byte 'fmt ' chunk, and a 'data' chunk of
# DATA_BYTES. The header is written by hand (not by sox) so that it can lie.
wav_header() {  # wav_header FORMAT(1 PCM, 3 float) CHANNELS RATE BITS DATA_BYTES
  local format=$1 channels=$2 rate=$3 bits=$4 data=$5
  local align=$((channels * bits / 8))
  printf 'RIFF'; le 4 $(((36 + data) & 0xFFFFFFFF)); printf 'WAVEfmt '
  le 4 16; le 2 "$format"; le 2 "$channels"; le 4 "$rate"; le 4 $(((rate * align) & 0xFFFFFFFF))
  le 2 "$align"; le 2 "$bits"
  printf 'data'; le 4 "$data"
}

# Overwrites bytes at OFFSET of FILE with the printf-escaped BYTES, in place.
patch() {  # patch FILE OFFSET BYTES
  printf "$3" | dd of="$1" bs=1 seek="$2" conv=notrunc status=none
}

size_of() { wc -c <"$1" | tr -d ' '; }

first_two_thirds() {  # first_two_thirds FILE OUT
  head -c $(($(size_of "$1") * 2 / 3)) "$1" >"$2"
}

ffmpeg_quiet() { ffmpeg -nostdin -hide_banner -loglevel error -y "$@"; }

# Appends the model file's CRC-32 (IEEE, little-endian) of everything in FILE so far.
# gzip's 8-byte trailer is that CRC followed by the length.
append_crc() {  # append_crc FILE
  local crc
  gzip -c <"$1" >"$1.gz"
  crc=$(od -An -tx1 -j $(($(size_of "$1.gz") - 8)) -N 4 "$1.gz" | tr -d ' \n' | sed 's/../\\x&/g')
  rm "$1.gz"
  printf "$crc" >>"$1"
}

# Rebuilds a model file from a JSON header and the default model's tensors: magic,
# VERSION, sizes, header, payload, CRC.
model_file() {  # model_file VERSION HEADER_FILE PAYLOAD_FILE OUT
  printf 'VFMODEL\x1a' >"$4"
  le 4 "$1" >>"$4"
  le 8 "$(size_of "$2")" >>"$4"
  le 8 "$(size_of "$3")" >>"$4"
  cat "$2" "$3" >>"$4"
  append_crc "$4"
}

# ---------------------------------------------------------------- the real material

# The take with the fewest frames in MANIFEST.csv (as tests/cli's shortest_take()).
IFS=, read -r take_audio take_labels < <(awk -F, 'NR > 1 { print $3 "," $1 "," $2 }' "$ravdess/MANIFEST.csv" |
                                           sort -t, -k1,1n | sed -n 1p | cut -d, -f2,3)
# 0.4 s of speech (12 frames at 30 fps): every case breaks one thing about it. The take's
# opening is quiet, so the excerpt starts at 1 s, inside the sentence.
sox "$ravdess/$take_audio" speech.wav trim 1 0.4
sox "$ravdess/$take_audio" speech-1s.wav trim 1 1
cp "$ravdess/$take_labels" speech.csv
sox speech.wav -t s16 speech.s16          # raw 16-bit samples, for hand-made headers
sox speech.wav -t f32 speech.f32          # raw 32-bit float samples
ffmpeg_quiet -i speech.wav -c:a libmp3lame -b:a 128k speech.mp3
# A video with the speech as its sound track (the index at the end, as ffmpeg writes it).
ffmpeg_quiet -f lavfi -i color=c=gray:s=64x64:r=25 -i speech.wav -shortest \
  -c:v libx264 -preset ultrafast -pix_fmt yuv420p -c:a aac -b:a 96k speech.mp4

# Every format from 1 s of speech, to be cut short (0.4 s of Ogg Vorbis would be mostly
# its 3.5 KB of codec headers).
sox speech-1s.wav long.flac
sox speech-1s.wav long.ogg
ffmpeg_quiet -i speech-1s.wav -c:a libmp3lame -b:a 128k long.mp3
ffmpeg_quiet -i speech-1s.wav -c:a aac -b:a 96k long.m4a
ffmpeg_quiet -i speech-1s.wav -c:a aac -b:a 96k -movflags +faststart long-faststart.m4a
ffmpeg_quiet -f lavfi -i color=c=gray:s=64x64:r=25 -i speech-1s.wav -shortest \
  -c:v libx264 -preset ultrafast -pix_fmt yuv420p -c:a aac -b:a 96k long.mp4
cp speech-1s.wav long.wav

# ---------------------------------------------------------------- audio

: >audio-zero-length.wav
wav_header 1 1 48000 16 0 >audio-header-only.wav            # a valid header, no samples

# Cut short, as by an interrupted download or copy: the first two thirds of each file.
for ext in wav flac ogg mp3 m4a mp4; do
  first_two_thirds "long.$ext" "audio-cut-short.$ext"
done
first_two_thirds long-faststart.m4a audio-cut-short-faststart.m4a  # its index comes first
rm long.*

cp speech.mp3 audio-mp3-named.wav                           # content sniffed, not the name
printf 'Kids are talking by the door.\nDogs are sitting by the door.\n' >audio-text-named.wav

# 32-bit float WAVs with one impossible sample: NaN at sample 4800 (0.1 s), +infinity at
# sample 9600 (0.2 s), and 1e30 (finite, 600 dB above full scale) at sample 4800.
float_wav() {  # float_wav OUT SAMPLE LE_BYTES
  cp speech.f32 "$1.raw"
  patch "$1.raw" $((4 * $2)) "$3"
  { wav_header 3 1 48000 32 "$(size_of "$1.raw")"; cat "$1.raw"; } >"$1"
  rm "$1.raw"
}
float_wav audio-float-nan.wav 4800 '\x00\x00\xc0\x7f'
float_wav audio-float-infinity.wav 9600 '\x00\x00\x80\x7f'
float_wav audio-float-huge.wav 4800 '\xca\xf2\x49\x71'

{ wav_header 1 1 48000 16 2; head -c 2 speech.s16; } >audio-one-sample.wav

# Headers that lie about the sample rate, over the same 0.4 s of samples.
pcm_wav() {  # pcm_wav OUT RATE
  { wav_header 1 1 "$2" 16 "$(size_of speech.s16)"; cat speech.s16; } >"$1"
}
pcm_wav audio-rate-0hz.wav 0
pcm_wav audio-rate-1hz.wav 1
pcm_wav audio-rate-10mhz.wav 10000000

sox speech.wav audio-32-channels.wav channels 32

# 1 s of samples under a header that claims 10 hours (48 kHz, 16-bit mono).
sox speech-1s.wav -t s16 speech-1s.s16
{ wav_header 1 1 48000 16 $((10 * 3600 * 48000 * 2)); cat speech-1s.s16; } >audio-claims-10-hours.wav

# ---------------------------------------------------------------- AU tracks (CSV)

# speech.csv with line N's field F (1-based) replaced by VALUE.
csv_with_field() {  # csv_with_field OUT LINE FIELD VALUE
  awk -v line="$2" -v field="$3" -v value="$4" 'BEGIN { FS = OFS = ", " }
    NR == line { $field = value } { print }' speech.csv >"$1"
}
csv_with_field csv-non-numeric.csv 6 14 'lots'               # AU12_r
csv_with_field csv-nan.csv 6 14 'nan'
awk 'NR == 6 { sub(/, [^,]*$/, "") } { print }' speech.csv >csv-missing-field.csv
sed '1s/AU25_r/AU12_r/' speech.csv >csv-duplicate-column.csv
# One field of a million digits (too long for a command-line argument: spliced in).
row=$(awk -v line=6 'BEGIN { FS = OFS = ", " } NR == line { $14 = "@"; print }' speech.csv)
{
  head -5 speech.csv
  printf '%s' "${row%@*}"
  head -c 1000000 /dev/zero | tr '\0' 7
  printf '%s\n' "${row#*@}"
  tail -n +7 speech.csv
} >csv-overlong-field.csv
awk 'NR == 6 { held = $0; next } NR == 7 { print; print held; next } { print }' speech.csv >csv-unsorted.csv
awk 'NR == 6 { print } { print }' speech.csv >csv-repeated-frame.csv
sed 's/$/\r/' speech.csv >csv-crlf.csv
{ printf '\xef\xbb\xbf'; cat speech.csv; } >csv-bom.csv
: >csv-empty.csv
head -1 speech.csv >csv-header-only.csv
# Ten million frames (92 hours at 30 fps, 170 MB): two columns suffice to be a track.
{
  echo 'timestamp, AU12_r'
  seq 0 9999999 | awk '{ printf "%.3f, 0.5\n", $1 / 30 }'
} >csv-10-million-rows.csv
# 5 GiB of nothing (sparse: no disk used), not one line end in it.
truncate -s 5G csv-sparse-5gib.csv

# ---------------------------------------------------------------- model files

model_size=$(size_of "$model")
header_size=$(od -An -tu8 -j 12 -N 8 "$model" | tr -d ' ')
payload_size=$(od -An -tu8 -j 20 -N 8 "$model" | tr -d ' ')
bytes() {  # bytes FILE OFFSET COUNT: COUNT bytes of FILE from OFFSET
  dd if="$1" bs=65536 iflag=skip_bytes,count_bytes skip="$2" count="$3" status=none
}
bytes "$model" 28 "$header_size" >model.header
bytes "$model" $((28 + header_size)) "$payload_size" >model.payload

head -c $((model_size / 2)) "$model" >model-truncated.vfm
cp "$model" model-flipped-byte.vfm                           # one bit of one weight
offset=$((28 + header_size + payload_size / 2))
byte=$(od -An -tu1 -j "$offset" -N 1 "$model" | tr -d ' ')
patch model-flipped-byte.vfm "$offset" "\\x$(printf %02x $((byte ^ 1)))"
model_file 2 model.header model.payload model-future-version.vfm   # a well-formed version 2
# The header says cnn-bilstm (the window network); the tensors are cnn-bilstm-seq's.
sed '0,/"architecture": "cnn-bilstm-seq"/s//"architecture": "cnn-bilstm"/' model.header >other.header
model_file 1 other.header model.payload model-other-architecture.vfm
# An LSTM that reads 2e9 autocorrelation lags per frame: a network of 2e9 x 4 x hidden
# weights if anyone built it. The tensors are still the default model's.
sed -e '0,/"architecture": "cnn-bilstm-seq"/s//"architecture": "lstm"/' \
    -e 's/"coefficients": 32/"coefficients": 2000000000/' \
    -e 's/"frame_samples": 256/"frame_samples": 2000000000/' model.header >absurd.header
model_file 1 absurd.header model.payload model-absurd-shape.vfm
# A preamble that claims a 16 EiB header.
{ printf 'VFMODEL\x1a'; le 4 1; printf '\xff\xff\xff\xff\xff\xff\xff\xff'; le 8 0; } >model-huge-header-claim.vfm
# 16 GiB (sparse) behind a real magic and version: must not be read into memory.
{ printf 'VFMODEL\x1a'; le 4 1; } >model-sparse-16gib.vfm
truncate -s 16G model-sparse-16gib.vfm
printf 'not a model\n' >model-text.vfm
rm model.header model.payload other.header absurd.header

# ---------------------------------------------------------------- style files

printf '{"base": 3}\n' >style-base-number.json
printf '{"colours": "red"}\n' >style-colours-string.json
printf '{"proportions": {"eye_width": "big"}}\n' >style-proportion-string.json
printf '{"ears": "yes"}\n' >style-ears-string.json
printf '[1, 2, 3]\n' >style-array.json
printf '{"base": "anime",\n' >style-unterminated.json
# 100 000 nested arrays: deep enough to overflow a recursive parser's stack.
{ head -c 100000 /dev/zero | tr '\0' '['; head -c 100000 /dev/zero | tr '\0' ']'; } >style-deeply-nested.json
truncate -s 5G style-sparse-5gib.json

# ---------------------------------------------------------------- names

cp speech.wav 'with space.wav'
cp speech.wav 'ünïcödé 話.wav'
cp speech.wav -- '-dash.wav'
cp speech.csv -- '-dash.csv'

rm speech.s16 speech.f32 speech-1s.s16 speech-1s.wav
cd - >/dev/null
trap - EXIT
rm -rf "$out_dir"
mv "$build" "$out_dir"
