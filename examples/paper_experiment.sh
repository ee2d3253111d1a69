#!/usr/bin/env bash
# The paper's experiment in one command (Omichi et al., JSAI 2020, section 4; see
# docs/results.md): CNN 520 ms, LSTM 520 ms, CNN-LSTM 520 ms and CNN-LSTM 1040 ms trained on
# RAVDESS actors 01-16 for AU06 + AU12 and validated on actors 17-20, then
#   figures/fig2-train-position.png  fig2b-train-motion.png   (paper figure 2, + motion)
#   figures/fig3-val-position.png    fig4-val-motion.png      (paper figures 3 and 4)
#   figures/fig5-au06.png            fig6-au12.png            (paper figures 5 and 6: one
#                                    validation clip, ground truth vs CNN vs CNN-LSTM 1040)
#   results.md                       the results table (loss terms, per-AU metrics, baselines)
# under the output directory, with the models, logs and evaluation reports beside them.
#
# Usage: examples/paper_experiment.sh [--epochs N] [--out DIR] [--build DIR] [--data DIR]
#                                      [--jobs 1|2] [--with-ours N] [--quick]
#   --epochs N  epochs per network (default 50: the paper ran 500; 50 take the whole
#               experiment about 70 minutes on two CPU cores, see docs/results.md)
#   --jobs 2    (default) two trainings at a time, one thread each: the LSTMs' many small
#               steps use a core better alone than split over two; --jobs 1 runs them one
#               after the other on all cores
#   --with-ours N  also train our cnn-bilstm-seq for N epochs on the same task (its epoch
#               is 16 minibatches of whole takes, so it needs more of them) and add it to
#               the table and to figures 5 and 6
#   --quick     a smoke test of this script: actors 1-2 against 17, 2 epochs
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
epochs=50
out=paper-experiment
build="$root/build"
data="${VOICEFACE_DATA:-$root/../shared/data}/ravdess"  # the full corpus (README: "The full corpus")
jobs=2
quick=0
ours_epochs=0
while [ $# -gt 0 ]; do
  case "$1" in
    --epochs) epochs=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    --data) data=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --with-ours) ours_epochs=$2; shift 2 ;;
    --quick) quick=1; shift ;;
    -h|--help) sed -n '2,25p' "$0"; exit 0 ;;
    *) echo "paper_experiment: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done

if [ ! -d "$data/audio" ] || [ ! -d "$data/openface" ]; then
  echo "paper_experiment: $data: not the RAVDESS corpus (audio/ and openface/); set VOICEFACE_DATA or --data (README: \"The full corpus\")" >&2
  exit 3
fi

voiceface="$build/voiceface"
plot="$build/voiceface_plot"
if [ ! -x "$voiceface" ] || [ ! -x "$plot" ]; then
  echo "paper_experiment: building voiceface and voiceface_plot in $build" >&2
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build" --target voiceface voiceface_plot -j 2 >/dev/null
fi

split=(--val-actors 17,18,19,20)
actors=17,18,19,20
if [ "$quick" = 1 ]; then
  split=(--train-actors 1,2 --val-actors 17)
  actors=17
  epochs=2
  [ "$ours_epochs" -gt 0 ] && ours_epochs=2
fi
mkdir -p "$out"/{models,logs,eval,tracks,figures}
started=$(date +%s)

# One validation clip for figures 5 and 6: actor 17's first take.
clip=03-01-03-01-01-01-17
clip_audio="$data/audio/Actor_17/$clip.wav"
clip_labels="$data/openface/01${clip#03}.csv"

# name arch window threads [epochs]: train, evaluate on the validation actors, predict the clip.
run() {
  local name=$1 arch=$2 window=$3 threads=$4 n=${5:-$epochs}
  local t0; t0=$(date +%s)
  "$voiceface" --progress none --threads "$threads" train --data "$data" --arch "$arch" --window-ms "$window" \
    --aus AU06,AU12 --epochs "$n" --batch 32 "${split[@]}" --seed 1 \
    -o "$out/models/$name.vfm" --log "$out/logs/$name.csv" -y >"$out/logs/$name.out" 2>&1 || {
    echo "paper_experiment: training $name failed; see $out/logs/$name.out" >&2
    tail -5 "$out/logs/$name.out" >&2
    return 1
  }
  local t1; t1=$(date +%s)
  "$voiceface" --progress none --threads "$threads" evaluate --model "$out/models/$name.vfm" --data "$data" \
    --actors "$actors" --csv "$out/eval/$name.csv" --json "$out/eval/$name.json" -y \
    >"$out/eval/$name.txt" 2>"$out/eval/$name.err"
  "$voiceface" --progress none --threads "$threads" predict "$clip_audio" --model "$out/models/$name.vfm" \
    --fps 30000/1001 -o "$out/tracks/$name-$clip.csv" -y 2>>"$out/eval/$name.err"
  echo "paper_experiment: $name trained in $(( t1 - t0 )) s, evaluated in $(( $(date +%s) - t1 )) s" >&2
}

echo "paper_experiment: training 4 networks, $epochs epochs each, into $out" >&2
if [ "$jobs" = 1 ]; then
  run cnn-520 cnn 520 0
  run lstm-520 lstm 520 0
  run cnn-lstm-520 cnn-lstm 520 0
  run cnn-lstm-1040 cnn-lstm 1040 0
else
  # CNN-LSTM 1040 costs about as much per epoch as the other three together.
  run cnn-lstm-1040 cnn-lstm 1040 1 &
  long=$!
  (run cnn-520 cnn 520 1 && run cnn-lstm-520 cnn-lstm 520 1 && run lstm-520 lstm 520 1) &
  rest=$!
  status=0
  wait "$long" || status=1
  wait "$rest" || status=1
  [ "$status" = 0 ] || exit 1
fi
networks=(cnn-520 lstm-520 cnn-lstm-520 cnn-lstm-1040)
if [ "$ours_epochs" -gt 0 ]; then
  run cnn-bilstm-seq cnn-bilstm-seq 520 "$([ "$jobs" = 1 ] && echo 0 || echo 1)" "$ours_epochs"
  networks+=(cnn-bilstm-seq)
fi
trained=$(date +%s)

echo "paper_experiment: plotting" >&2
fig="$out/figures"
series() {  # column names...: one --series per network
  local column=$1; shift
  for name in "$@"; do
    case $name in
      cnn-520) label="CNN 520 ms" ;; lstm-520) label="LSTM 520 ms" ;;
      cnn-lstm-520) label="CNN-LSTM 520 ms" ;; cnn-lstm-1040) label="CNN-LSTM 1040 ms" ;;
      cnn-bilstm-seq) label="CNN-BiLSTM-seq (ours)" ;;
    esac
    printf -- '--series\n%s=%s:epoch:%s\n' "$label" "$out/logs/$name.csv" "$column"
  done
}
mapfile -t all4 < <(series train_position cnn-520 lstm-520 cnn-lstm-520)
"$plot" -o "$fig/fig2-train-position.png" --title "Training: position term (paper figure 2)" \
  --xlabel epoch --ylabel "position term P (normalized AU units)" "${all4[@]}"
mapfile -t all4 < <(series train_motion cnn-520 lstm-520 cnn-lstm-520 cnn-lstm-1040)
"$plot" -o "$fig/fig2b-train-motion.png" --title "Training: motion term" \
  --xlabel epoch --ylabel "motion term M (normalized AU units)" "${all4[@]}"
mapfile -t val3 < <(series val_position cnn-520 cnn-lstm-520 cnn-lstm-1040)
"$plot" -o "$fig/fig3-val-position.png" --title "Validation: position term (paper figure 3)" \
  --xlabel epoch --ylabel "position term P (normalized AU units)" "${val3[@]}"
mapfile -t val3 < <(series val_motion cnn-520 cnn-lstm-520 cnn-lstm-1040)
"$plot" -o "$fig/fig4-val-motion.png" --title "Validation: motion term (paper figure 4)" \
  --xlabel epoch --ylabel "motion term M (normalized AU units)" "${val3[@]}"
for au in AU06 AU12; do
  n=5; [ "$au" = AU12 ] && n=6
  ours=()
  [ "$ours_epochs" -gt 0 ] && ours=(--series "CNN-BiLSTM-seq (ours)=$out/tracks/cnn-bilstm-seq-$clip.csv:frame:${au}_r")
  "$plot" -o "$fig/fig$n-${au,,}.png" --title "$au of validation clip $clip (paper figure $n)" \
    --xlabel "frame (29.97 fps)" --ylabel "$au intensity (0-5)" \
    --series "ground truth (OpenFace)=$clip_labels:frame:${au}_r" \
    --series "CNN 520 ms=$out/tracks/cnn-520-$clip.csv:frame:${au}_r" \
    --series "CNN-LSTM 1040 ms=$out/tracks/cnn-lstm-1040-$clip.csv:frame:${au}_r" "${ours[@]}"
done

# The results table.
{
  echo "# Paper experiment: results"
  echo
  echo "$epochs epochs per network of the paper's (cnn-bilstm-seq: $ours_epochs epochs of whole-take"
  echo "minibatches, 8 takes each, if trained), batch 32 pairs, Adam 1e-3, seed 1; AU06 + AU12;"
  echo "validation actors $actors. Loss terms in normalized AU units (see src/train/trainer.h)."
  echo
  echo "| network | s/epoch | best epoch | train P (last) | train M (last) | val P (best ep.) | val M (best ep.) | val M (min) |"
  echo "|---|---|---|---|---|---|---|---|"
  for name in "${networks[@]}"; do
    awk -F, -v name="$name" 'NR > 1 {
        secs += $11; n++; last_tp = $2; last_tm = $3
        if ($12 == 1) { best = $1; bp = $4; bm = $5 }
        if (n == 1 || $5 < minm) minm = $5
      }
      END { printf "| %s | %.1f | %d | %.4f | %.5f | %.4f | %.5f | %.5f |\n", name, secs / n, best, last_tp, last_tm, bp, bm, minm }' \
      "$out/logs/$name.csv"
  done
  echo
  # evaluate's CSV: condition, au, predictor, clips, frames, mae, rmse, pearson, ccc,
  # mae/rmse/pearson/ccc per-clip means, velocity_rmse, jitter_predicted, jitter_truth.
  echo "Per-AU validation metrics on the 0-5 scale (best checkpoint of each network; r and CCC:"
  echo "per-clip mean / pooled; jitter = mean |second difference|; OpenFace's own jitter in the last column):"
  echo
  echo "| AU | predictor | MAE | RMSE | r clip | r pooled | CCC clip | CCC pooled | velocity RMSE | jitter | OpenFace jitter |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|"
  for au in AU06 AU12; do
    for name in "${networks[@]}"; do
      awk -F, -v au="$au" -v name="$name" '
        function f(v) { return v == "" ? "-" : sprintf("%.3f", v) }
        $1 == "clean" && $2 == au && $3 == "model" {
          printf "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", au, name, f($6), f($7), f($12), f($8), f($13), f($9), f($14), f($15), f($16) }' \
        "$out/eval/$name.csv"
    done
    awk -F, -v au="$au" '
      function f(v) { return v == "" ? "-" : sprintf("%.3f", v) }
      $1 == "clean" && $2 == au && $3 == "training mean" {
        printf "| %s | training mean | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", au, f($6), f($7), f($12), f($8), f($13), f($9), f($14), f($15), f($16) }' \
      "$out/eval/cnn-520.csv"
  done
  echo
  echo "Wall time: training, evaluation and prediction $(( trained - started )) s, everything $(( $(date +%s) - started )) s."
} >"$out/results.md"

echo "paper_experiment: done in $(( $(date +%s) - started )) s; see $out/results.md and $out/figures/" >&2
