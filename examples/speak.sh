#!/usr/bin/env bash
# Makes the bundled example speech, examples/hello.wav, with espeak-ng (TTS output is what
# most voiceface users convert). Run it again to remake the file; the committed copy keeps
# the quick start independent of the installed espeak-ng version.
#   usage: examples/speak.sh [OUT.wav] [TEXT]
set -euo pipefail
out=${1:-"$(dirname "$0")/hello.wav"}
text=${2:-"Hello! I am a cartoon face, and I smile when I talk. Give me any voice, and I will speak it."}
espeak-ng -v en-us+f3 -s 150 -w "$out" "$text"
echo "wrote $out" >&2
