#!/usr/bin/env bash
# A real one-node Slurm cluster (Debian's slurm-wlm and munge, started here as root in a
# temporary directory) runs examples/slurm/voiceface-array.sbatch as a two-task job array
# over a manifest of espeak-ng speech in nested folders, with the real `voiceface batch`:
#   - every input's MP4 exists exactly once, mirrored under OUT_DIR, with H.264 + AAC;
#   - the two tasks' reports together have one row per input, each `done`;
#   - no hidden temporary file (.NAME.*.part*) is left;
#   - resubmitting the same array renders nothing: the reports gain one `skipped` row per
#     input after the first run's rows, and no output changes;
#   - a failing input comes back through Slurm as exit code 5, and its report row says so;
#   - the script refuses, with exit 2, to run without its arguments or outside an array.
# Where Slurm cannot be brought up, the test prints why (the daemons' logs) and fails.
#
#   usage: bash tests/slurm/slurm_array_test.sh PATH/TO/voiceface
set -uo pipefail

started=$(date +%s.%N)
repo=$(cd "$(dirname "$0")/../.." && pwd)
array_script=$repo/examples/slurm/voiceface-array.sbatch
me=slurm_array_test

if [ $# -ne 1 ] || [ ! -x "$1" ]; then
  echo "usage: $me.sh PATH/TO/voiceface (an executable; got '${1:-}')" >&2
  exit 2
fi
voiceface=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")

# Nothing of an enclosing Slurm job (if the suite itself runs inside one) may leak in.
for var in $(compgen -v SLURM_); do unset "$var"; done

tmp=$(mktemp -d /tmp/voiceface-slurm.XXXXXX)
chmod 700 "$tmp"
daemon_pids=()
sbatch_pid=

show_logs() {
  local log
  for log in "$tmp"/log/*.log "$tmp"/jobs/*.out; do
    [ -f "$log" ] || continue
    echo "---- last lines of $log"
    tail -n 25 "$log"
  done
}

elapsed() { awk -v s="$started" -v e="$(date +%s.%N)" 'BEGIN { printf "%.1f s", e - s }'; }

fail() {
  echo "$me: FAIL after $(elapsed): $*" >&2
  show_logs >&2
  exit 1
}

cleanup() {
  local pid
  [ -n "$sbatch_pid" ] && kill -TERM "$sbatch_pid" 2>/dev/null
  # Jobs first, through our own controller, so that no task outlives the daemons.
  if [ ${#daemon_pids[@]} -gt 0 ] && [ -n "${SLURM_CONF:-}" ]; then
    scancel --quiet --partition=debug 2>/dev/null
    for _ in $(seq 1 20); do
      [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.5
    done
  fi
  for pid in "${daemon_pids[@]}"; do kill -TERM "$pid" 2>/dev/null; done
  for pid in "${daemon_pids[@]}"; do
    for _ in $(seq 1 20); do kill -0 "$pid" 2>/dev/null || break; sleep 0.25; done
    kill -KILL "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
  done
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

for tool in munged mungekey munge unmunge slurmctld slurmd sbatch sinfo squeue scancel \
            espeak-ng soxi ffprobe sha256sum; do
  command -v "$tool" >/dev/null ||
    fail "$tool is not installed (bash .ci/install-deps installs slurm-wlm, munge, espeak-ng, sox, ffmpeg)"
done
[ "$(id -u)" -eq 0 ] || fail "the cluster is started as root (SlurmdUser=root); run as root, as CI does"

# ---- 1. The array script's own refusals, without Slurm -------------------------------
expect_refusal() {  # WHAT PATTERN ENV... -- ARGS...: exit 2 and a message matching PATTERN
  local what=$1 pattern=$2 envs=() err rc
  shift 2
  while [ "$1" != -- ]; do envs+=("$1"); shift; done
  shift
  err=$(env VOICEFACE="$voiceface" "${envs[@]}" bash "$array_script" "$@" 2>&1 >/dev/null)
  rc=$?
  [ "$rc" -eq 2 ] || fail "array script $what: exit $rc, expected 2 ($err)"
  grep -q -- "$pattern" <<<"$err" || fail "array script $what: message does not say '$pattern': $err"
}
in_array=(SLURM_ARRAY_TASK_ID=0 SLURM_ARRAY_TASK_COUNT=2 SLURM_ARRAY_TASK_MIN=0 SLURM_ARRAY_TASK_MAX=1)
expect_refusal "without arguments" "INPUT and OUT_DIR are required" "${in_array[@]}" --
expect_refusal "with one argument" "INPUT and OUT_DIR are required" "${in_array[@]}" -- "$tmp/in"
expect_refusal "outside an array" "SLURM_ARRAY_TASK_ID is not set" -- "$tmp/in" "$tmp/out"
expect_refusal "on an array not 0-based" "must be 0-<N-1>" SLURM_ARRAY_TASK_ID=1 SLURM_ARRAY_TASK_COUNT=2 \
  SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_MAX=2 -- "$tmp/in" "$tmp/out"
expect_refusal "given --shard" "set by this script" "${in_array[@]}" -- "$tmp/in" "$tmp/out" --shard 0/1
expect_refusal "without a program" "cannot run" "${in_array[@]}" VOICEFACE="$tmp/no-such-voiceface" -- \
  "$tmp/in" "$tmp/out"

# ---- 2. Speech: espeak-ng in several voices and rates, in nested folders -----------
corpus=$tmp/corpus
sentences=("Hello there." "Good morning to you." "See you soon." "It is a lovely day."
           "Thank you very much." "Where is the station?")
voices=(en-us en+f3 de fr)
folders=(english/us english/us/female german french/paris)
rel_inputs=()
n=0
for v in "${!voices[@]}"; do
  for s in "${!sentences[@]}"; do
    voice=${voices[$v]}
    folder=${folders[$(( (v + s) % ${#folders[@]} ))]}
    rate=$((140 + 20 * (s % 3)))
    rel=$folder/take-$v-$s.wav
    mkdir -p "$corpus/$folder"
    espeak-ng -v "$voice" -s "$rate" -w "$corpus/$rel" "${sentences[$s]}" ||
      fail "espeak-ng -v $voice could not speak"
    seconds=$(soxi -D "$corpus/$rel") || fail "soxi cannot read $rel"
    awk -v d="$seconds" 'BEGIN { exit !(d >= 0.5 && d <= 3.5) }' ||
      fail "$rel lasts $seconds s, not 1-3 s"
    rel_inputs+=("$rel")
    n=$((n + 1))
  done
done
[ "$n" -ge 20 ] || fail "only $n speech files"
manifest=$corpus/manifest.csv
{ echo audio; printf '%s\n' "${rel_inputs[@]}"; } > "$manifest"
expected_outputs=$(printf '%s\n' "${rel_inputs[@]}" | sed 's/\.wav$/.mp4/' | sort)

# ---- 3. The cluster: munged, slurmctld, slurmd on this host -------------------------
mkdir -p "$tmp"/{etc,munge,state,spool,run,log,jobs}
chmod 700 "$tmp/munge"

free_port() {  # a TCP port on 127.0.0.1 that nothing listens on
  local port
  while :; do
    port=$((20000 + RANDOM % 30000))
    (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null || { echo "$port"; return; }
  done
}

mungekey --create --keyfile="$tmp/munge/munge.key" >/dev/null 2>&1 ||
  fail "mungekey could not create a key"
munge_socket=$tmp/munge/munge.socket
munged --foreground --force --key-file="$tmp/munge/munge.key" --socket="$munge_socket" \
  --pid-file="$tmp/munge/munged.pid" --seed-file="$tmp/munge/munged.seed" \
  --log-file="$tmp/log/munged.log" >>"$tmp/log/munged.log" 2>&1 &
daemon_pids+=($!)
for _ in $(seq 1 40); do [ -S "$munge_socket" ] && break; sleep 0.25; done
munge -n -S "$munge_socket" | unmunge -S "$munge_socket" >/dev/null 2>&1 ||
  fail "munged does not answer on $munge_socket"

node_line=$(slurmd -C 2>/dev/null | head -n 1)
node=$(sed -n 's/^NodeName=\([^ ]*\).*/\1/p' <<<"$node_line")
node_cpus=$(sed -n 's/.* CPUs=\([0-9]*\).*/\1/p' <<<"$node_line")
[ -n "$node" ] && [ -n "$node_cpus" ] || fail "slurmd -C says nothing usable: $node_line"
cpus=$(( node_cpus < 2 ? node_cpus : 2 ))

export SLURM_CONF=$tmp/etc/slurm.conf
cat > "$SLURM_CONF" <<EOF
ClusterName=voiceface-test
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$munge_socket
SlurmUser=root
SlurmdUser=root
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
MailProg=/bin/true
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/run/slurmctld.pid
SlurmdPidFile=$tmp/run/slurmd.pid
SlurmctldDebug=info
SlurmdDebug=info
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF

# In the foreground (so that the PIDs are theirs) with no LogFile, they log to stderr.
slurmctld -D -i >>"$tmp/log/slurmctld.log" 2>&1 &
daemon_pids+=($!)
slurmd -D -N "$node" >>"$tmp/log/slurmd.log" 2>&1 &
daemon_pids+=($!)

state=
for _ in $(seq 1 120); do
  state=$(sinfo -h -N -n "$node" -o %T 2>/dev/null)
  [ "$state" = idle ] && break
  for pid in "${daemon_pids[@]}"; do
    kill -0 "$pid" 2>/dev/null || fail "a Slurm daemon (pid $pid) exited while starting"
  done
  sleep 0.5
done
[ "$state" = idle ] || fail "node $node is not idle after 60 s (sinfo says '${state:-nothing}')"
echo "$me: Slurm is up: node $node, $cpus CPUs, partition debug"

# ---- helpers for the runs -----------------------------------------------------------
# submit OUT_DIR INPUT [batch options]: the array script as a two-task array, waited for;
# sets job_id and job_rc.
submit() {
  local out=$1 input=$2 submitted
  shift 2
  # In the background, so that a signal to this script is handled at once (a foreground
  # command would hold it back until sbatch returns).
  (cd "$tmp/jobs" && exec timeout 300 sbatch --wait --array=0-1 --cpus-per-task=1 \
    --export=ALL,VOICEFACE="$voiceface" "$array_script" "$input" "$out" "$@") >"$tmp/sbatch.out" 2>&1 &
  sbatch_pid=$!
  wait "$sbatch_pid"
  job_rc=$?
  sbatch_pid=
  submitted=$(cat "$tmp/sbatch.out")
  [ "$job_rc" -eq 124 ] && fail "the array job did not finish within 300 s"
  job_id=$(sed -n 's/^Submitted batch job \([0-9]*\)$/\1/p' <<<"$submitted")
  [ -n "$job_id" ] || fail "sbatch did not submit: $submitted"
  local task
  for task in 0 1; do
    [ -f "$tmp/jobs/voiceface-${job_id}_$task.out" ] ||
      fail "no log voiceface-${job_id}_$task.out from array task $task"
    grep -q "shard $task/2" "$tmp/jobs/voiceface-${job_id}_$task.out" ||
      fail "array task $task did not run shard $task/2"
  done
}

# report_rows OUT_DIR INPUT_BASE [SKIP0 SKIP1]: the rows of OUT_DIR/report-0.csv and
# report-1.csv as "INPUT OUTPUT STATUS ERROR", INPUT relative to INPUT_BASE and OUTPUT to
# OUT_DIR, leaving out the first SKIPn rows of report-n (a report is appended to, run
# after run). The columns are found by name in the header. Paths here have no commas or
# quotes; the error is the last column and may have both.
report_rows() {
  local out=$1 base=$2 skip=(${3:-0} ${4:-0}) task
  for task in 0 1; do
    [ -f "$out/report-$task.csv" ] || fail "array task $task wrote no $out/report-$task.csv"
    awk -v out="$out/" -v base="$base/" -v skip="${skip[$task]}" -F, '
      function unquote(s) { gsub(/^"|"$/, "", s); return s }
      function rel(s, prefix) { return index(s, prefix) == 1 ? substr(s, length(prefix) + 1) : s }
      NR == 1 {
        for (i = 1; i <= NF; i++) col[unquote($i)] = i
        if (!("input" in col) || !("output" in col) || !("status" in col) || !("error" in col)) {
          print "BAD-HEADER " $0; exit
        }
        next
      }
      FNR - 1 > skip {
        error = $(col["error"])
        for (i = col["error"] + 1; i <= NF; i++) error = error "," $i
        print rel(unquote($(col["input"])), base), rel(unquote($(col["output"])), out),
              unquote($(col["status"])), unquote(error)
      }' "$out/report-$task.csv"
  done
}

snapshot() {  # every file under OUT_DIR but the reports: path, mtime, checksum
  (cd "$1" && find . -type f ! -name 'report-*.csv' -printf '%P %T@\n' | sort |
     while read -r path mtime; do echo "$path $mtime $(sha256sum < "$path" | cut -c1-64)"; done)
}

# ---- 4. First run: everything rendered ----------------------------------------------
out=$tmp/out
submit "$out" "$manifest" --size 256x256
[ "$job_rc" -eq 0 ] || fail "the array job exited with $job_rc, expected 0"

outputs=$(cd "$out" && find . -type f -name '*.mp4' -printf '%P\n' | sort)
[ "$outputs" = "$expected_outputs" ] ||
  fail "the outputs are not one MP4 per input, mirrored:$(diff <(echo "$expected_outputs") <(echo "$outputs"))"
while read -r rel; do
  streams=$(ffprobe -v error -show_entries stream=codec_name -of default=nw=1:nk=1 "$out/$rel" | sort | tr '\n' ' ')
  [ "$streams" = "aac h264 " ] || fail "$rel has streams '$streams', expected h264 + aac"
done <<<"$outputs"

leftovers=$(find "$tmp/out" -name '.*.part*')
[ -z "$leftovers" ] || fail "temporary files left: $leftovers"

rows=$(report_rows "$out" "$corpus")
grep -q '^BAD-HEADER' <<<"$rows" && fail "a report lacks input/output/status/error columns: $rows"
[ "$(wc -l <<<"$rows")" -eq "$n" ] || fail "the reports have $(wc -l <<<"$rows") rows for $n inputs: $rows"
[ "$(awk '{ print $1 }' <<<"$rows" | sort)" = "$(printf '%s\n' "${rel_inputs[@]}" | sort)" ] ||
  fail "the reports' inputs are not the manifest's, once each: $rows"
[ "$(awk '{ print $2 }' <<<"$rows" | sort)" = "$expected_outputs" ] ||
  fail "the reports' outputs are not the MP4s written: $rows"
awk '$3 != "done" { bad = 1 } END { exit bad }' <<<"$rows" || fail "not every row is done: $rows"
for task in 0 1; do
  [ "$(wc -l < "$out/report-$task.csv")" -ge 2 ] || fail "shard $task/2 got no input"
done
echo "$me: job $job_id rendered $n inputs in 2 array tasks"

# ---- 5. Resubmitted: nothing to do, nothing touched ---------------------------------
before=$(snapshot "$out")
first_rows=()
for task in 0 1; do
  cp "$out/report-$task.csv" "$tmp/first-report-$task.csv"
  first_rows+=($(( $(wc -l < "$out/report-$task.csv") - 1 )))
done
submit "$out" "$manifest" --size 256x256
[ "$job_rc" -eq 0 ] || fail "the resubmitted array job exited with $job_rc, expected 0"
for task in 0 1; do  # the first run's rows stay, the new run's follow
  cmp -s -n "$(stat -c %s "$tmp/first-report-$task.csv")" "$tmp/first-report-$task.csv" "$out/report-$task.csv" ||
    fail "the resubmission did not keep the first run's rows of report-$task.csv"
done
rows=$(report_rows "$out" "$corpus" "${first_rows[@]}")
[ "$(wc -l <<<"$rows")" -eq "$n" ] || fail "the new rows of the reports are $(wc -l <<<"$rows") for $n inputs: $rows"
[ "$(awk '{ print $2 }' <<<"$rows" | sort)" = "$expected_outputs" ] ||
  fail "the new rows are not one per output: $rows"
awk '$3 != "skipped" { bad = 1 } END { exit bad }' <<<"$rows" ||
  fail "the resubmission did not skip every input: $rows"
after=$(snapshot "$out")
[ "$before" = "$after" ] || fail "the resubmission changed outputs:$(diff <(echo "$before") <(echo "$after"))"
echo "$me: job $job_id skipped all $n inputs and changed nothing"

# ---- 6. A failing input: exit 5 through Slurm, named in the report ------------------
bad=$tmp/bad
mkdir -p "$bad/speech"
cp "$corpus/${rel_inputs[0]}" "$bad/speech/good.wav"
echo "this is not a WAV file" > "$bad/speech/broken.wav"
printf 'audio\nspeech/good.wav\nspeech/broken.wav\n' > "$bad/manifest.csv"
submit "$tmp/out-bad" "$bad/manifest.csv" --size 256x256
[ "$job_rc" -eq 5 ] || fail "an array with a failing input exited with $job_rc, expected 5"
rows=$(report_rows "$tmp/out-bad" "$bad")
grep -qx 'speech/good.wav speech/good.mp4 done ' <<<"$rows" || fail "the good input is not done: $rows"
grep -q '^speech/broken.wav [^ ]* failed [^ ]' <<<"$rows" ||
  fail "the broken input is not failed with an error: $rows"
[ -f "$tmp/out-bad/speech/good.mp4" ] && [ ! -e "$tmp/out-bad/speech/broken.mp4" ] ||
  fail "expected speech/good.mp4 only: $(cd "$tmp/out-bad" && find . -type f)"
leftovers=$(find "$tmp/out-bad" -name '.*.part*')
[ -z "$leftovers" ] || fail "temporary files left: $leftovers"
grep -q "some inputs failed" "$tmp/jobs/voiceface-${job_id}"_*.out ||
  fail "no task log says that some inputs failed"
echo "$me: job $job_id exited 5 for its failing input, named in its report"

echo "$me: PASS in $(elapsed)"
