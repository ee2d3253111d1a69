#!/usr/bin/env bash
# The TTS figures of docs/model.md: espeak-ng speech in several languages (digital silence
# between its phrases), the model's track, and `voiceface check` on each: the lag, and the
# share of silent frames with the mouth open. One command:
#   examples/tts_check.sh [--model FILE] [VOICEFACE]
# prints one line per voice and the pooled silent-frame figure. Needs espeak-ng.
set -euo pipefail
model_args=()
if [[ ${1:-} == --model ]]; then model_args=(--model "$2"); shift 2; fi
voiceface=${1:-build/voiceface}
command -v espeak-ng >/dev/null || { echo "tts_check: espeak-ng is not installed" >&2; exit 3; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

declare -A texts=(
  [en-us]="The weather is lovely today. Shall we walk to the park? I would like that very much."
  [en-gb+m3]="Good evening, everyone. Tonight we talk about trains. They are faster than ever."
  [de]="Guten Morgen. Wie geht es dir heute? Mir geht es gut, danke."
  [fr]="Bonjour à tous. Nous allons parler de la musique. C'est très intéressant."
  [es]="Hola amigos. Hoy vamos a cocinar juntos. Es muy fácil."
  [it]="Buongiorno. Oggi andiamo al mare. Il tempo è bellissimo."
  [ja]="こんにちは。今日はいい天気ですね。散歩に行きましょう。"
)
printf '%-10s %8s %7s %16s %15s\n' voice lag_ms peak_r open_in_silence open_in_speech
silent=0 silent_open=0
for voice in en-us en-gb+m3 de fr es it ja; do
  espeak-ng -v "$voice" -w "$work/$voice.wav" "${texts[$voice]}"
  "$voiceface" --quiet predict "$work/$voice.wav" "${model_args[@]}" -o "$work/$voice.csv"
  "$voiceface" --quiet check "$work/$voice.wav" "$work/$voice.csv" --json > "$work/$voice.json"
  python3 - "$work/$voice.json" "$voice" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
f = lambda v, p: '-' if v is None else f'{v:.{p}f}'
print(f"{sys.argv[2]:<10} {f(d['lag_ms'],1):>8} {f(d['peak_r'],3):>7} {f(d['open_in_silence'],3):>16} {f(d['open_in_speech'],3):>15}")
PY
  read -r s o < <(python3 -c "import json,sys; d=json.load(open(sys.argv[1]))['frames']; print(d['silent'], d['silent_open'])" "$work/$voice.json")
  silent=$((silent + s)) silent_open=$((silent_open + o))
done
python3 -c "import sys; s,o=int(sys.argv[1]),int(sys.argv[2]); print(f'pooled: {o} of {s} silent frames with the mouth open; closed in {100*(s-o)/s:.1f}%')" "$silent" "$silent_open"
