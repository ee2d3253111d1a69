#!/usr/bin/env bash
# The README's first command: install everything (Debian 12 packages), build voiceface,
# and turn the bundled example speech into a talking-face video with the default model.
#   usage (as root): bash examples/quickstart.sh        -> hello.mp4 in the current directory
set -euo pipefail
repo=$(cd "$(dirname "$0")/.." && pwd)

bash "$repo/.ci/install-deps"
cmake -S "$repo" -B "$repo/build" -DCMAKE_BUILD_TYPE=Release
cmake --build "$repo/build" -j "$(nproc)" --target voiceface

"$repo/build/voiceface" make "$repo/examples/hello.wav" -o hello.mp4 --overwrite \
  --contact-sheet hello-sheet.png
echo "Play it: hello.mp4 (a contact sheet of its frames: hello-sheet.png)"
