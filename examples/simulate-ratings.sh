#!/usr/bin/env bash
# Synthetic raters for a review kit (docs/review.md): what `review score` is shown before
# real raters have rated anything, and a check of the analysis against known means.
#
#   bash examples/simulate-ratings.sh KIT OUT_DIR NAME=MEAN ... [--seed N]
#
# Writes OUT_DIR/ratings-rNN.csv for every rater sequence of an acr or dcr kit, in the
# page's format (rater,stimulus,question,answer,response_ms). Rater r answers each
# question about a stimulus of condition NAME with round(MEAN + the rater's own bias
# (-0.4 .. +0.4) + noise (-0.75 .. +0.75)), clamped to 1-5; traps get 1 or 2. The last
# rater is careless, a straight-liner who clicks 5 throughout, the traps included, so the
# screening has someone to exclude.
set -euo pipefail
[ $# -ge 3 ] || { echo "usage: $0 KIT OUT_DIR NAME=MEAN ... [--seed N]" >&2; exit 2; }
kit=$1 out=$2
shift 2
seed=1 means=()
while [ $# -gt 0 ]; do
  case $1 in
    --seed) seed=$2; shift 2 ;;
    *=*) means+=("$1"); shift ;;
    *) echo "$0: want NAME=MEAN, not $1" >&2; exit 2 ;;
  esac
done
for f in key.csv orders.csv kit.json; do
  [ -f "$kit/experimenter/$f" ] || { echo "$0: $kit/experimenter/$f: no such file (is $kit a review kit?)" >&2; exit 3; }
done
questions=$(grep -o '"id": "[^"]*"' "$kit/experimenter/kit.json" | cut -d'"' -f4 | tr '\n' ' ')
mkdir -p "$out"
awk -F, -v out="$out" -v seed="$seed" -v means="${means[*]}" -v questions="$questions" '
  BEGIN {
    srand(seed)
    n = split(means, pairs, " ")
    for (i = 1; i <= n; i++) { split(pairs[i], kv, "="); mean[kv[1]] = kv[2] }
    nq = split(questions, question, " ")
  }
  FNR == 1 { next }                                   # headers
  FILENAME ~ /key.csv$/ { condition[$1] = $3; trap[$1] = ($6 == "yes"); next }
  {                                                   # orders.csv: rater,position,stimulus
    rater = $1; s = $3
    if (!(rater in bias)) { bias[rater] = rand() * 0.8 - 0.4; order[++raters] = rater }
    row[rater] = row[rater] s " "
  }
  END {
    careless = order[raters]
    for (r = 1; r <= raters; r++) {
      rater = order[r]
      file = out "/ratings-" rater ".csv"
      print "rater,stimulus,question,answer,response_ms" > file
      m = split(row[rater], seq, " ")
      for (k = 1; k <= m; k++) {
        s = seq[k]
        if (!trap[s] && !(condition[s] in mean)) { print "no mean given for condition " condition[s] > "/dev/stderr"; exit 3 }
        for (q = 1; q <= nq; q++) {
          if (rater == careless) a = 5
          else if (trap[s]) a = 1 + int(rand() * 2)
          else {
            a = int(mean[condition[s]] + bias[rater] + rand() * 1.5 - 0.75 + 0.5)
            a = a < 1 ? 1 : a > 5 ? 5 : a
          }
          printf "%s,%s,%s,%d,%d\n", rater, s, question[q], a, 1500 + int(rand() * 3000) >> file
        }
      }
      close(file)
    }
    printf "wrote %d ratings files to %s (the careless rater: %s)\n", raters, out, careless > "/dev/stderr"
  }
' "$kit/experimenter/key.csv" "$kit/experimenter/orders.csv"
