#!/usr/bin/env bash
# One task of a Slurm job array that renders a share of a batch with `voiceface batch`.
# Task I of N renders shard I/N; the N shards together cover every input exactly once.
#
#   sbatch --array=0-<N-1> examples/slurm/voiceface-array.sbatch INPUT OUT_DIR [batch options]
#
# INPUT is an audio file, a directory (searched recursively) or a manifest CSV; OUT_DIR
# receives the MP4s (mirroring INPUT's layout) and this task's report, OUT_DIR/report-I.csv.
# The batch options are `voiceface batch`'s (--model, --style, --size, --overwrite, ...);
# --shard and --report are set here; --jobs (inputs at once) and --threads (CPU threads
# for all of them) default to the task's CPUs.
#
# The program is $VOICEFACE if set (sbatch passes the submitting shell's environment on),
# else `voiceface` from PATH. The task exits with voiceface's exit code: 0 every input
# rendered or already there, 5 some inputs failed (their rows in the reports say
# status=failed and why), 2 bad usage, 3 bad input, 4 OUT_DIR not writable, 130/143
# interrupted. Resubmitting the same array renders only what is missing.
# See docs/batch.md.
#SBATCH --job-name=voiceface
#SBATCH --output=voiceface-%A_%a.out
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
set -uo pipefail

me=voiceface-array
usage="usage: sbatch --array=0-<N-1> $me.sbatch INPUT OUT_DIR [voiceface batch options]"

if [ $# -lt 2 ] || [ -z "$1" ] || [ -z "$2" ]; then
  echo "$me: INPUT and OUT_DIR are required" >&2
  echo "$usage" >&2
  exit 2
fi
if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "$me: SLURM_ARRAY_TASK_ID is not set: this script is one task of a job array;" \
       "submit it with sbatch --array=0-<N-1>" >&2
  echo "$usage" >&2
  exit 2
fi

input=$1
out_dir=$2
shift 2

# Shard I/N: I is the task's index, N the array's size, so the array must be 0..N-1.
# To rerun only some tasks of an N-task array (sbatch --array=3,5 ...), say N with
# VOICEFACE_SHARDS=N.
task=$SLURM_ARRAY_TASK_ID
if [ -n "${VOICEFACE_SHARDS:-}" ]; then
  shards=$VOICEFACE_SHARDS
  if ! [[ $shards =~ ^[1-9][0-9]*$ ]] || [ "$task" -ge "$shards" ]; then
    echo "$me: task $task does not fit VOICEFACE_SHARDS=$shards (it must be a count greater than every task index)" >&2
    exit 2
  fi
else
  shards=${SLURM_ARRAY_TASK_COUNT:-}
  if [ -z "$shards" ] || [ "${SLURM_ARRAY_TASK_MIN:-}" != 0 ] ||
     [ "${SLURM_ARRAY_TASK_MAX:-}" != $((shards - 1)) ]; then
    echo "$me: the array must be 0-<N-1> with every index (this one: min ${SLURM_ARRAY_TASK_MIN:-?}," \
         "max ${SLURM_ARRAY_TASK_MAX:-?}, ${shards:-?} tasks); to run only some tasks of an N-task" \
         "array, set VOICEFACE_SHARDS=N" >&2
    exit 2
  fi
fi

# The task's CPUs, not the node's: voiceface would otherwise take every core it sees.
cpus=${SLURM_CPUS_PER_TASK:-1}
jobs_option=(--jobs "$cpus")
threads_option=(--threads "$cpus")
for arg in "$@"; do
  case $arg in
    --shard|--shard=*|--report|--report=*)
      echo "$me: $arg is set by this script (shard $task/$shards, report $out_dir/report-$task.csv)" >&2
      exit 2 ;;
    --jobs|--jobs=*) jobs_option=() ;;
    --threads|--threads=*) threads_option=() ;;
  esac
done

program=${VOICEFACE:-voiceface}
if ! command -v "$program" >/dev/null 2>&1; then
  echo "$me: cannot run '$program': set VOICEFACE to the voiceface executable or put voiceface on PATH" >&2
  exit 2
fi

# OpenMP (the BLAS under the model) would start a thread per core of the node in every
# worker; voiceface's --threads share out the task's CPUs instead.
export OMP_NUM_THREADS=${OMP_NUM_THREADS:-1}

echo "$me: job ${SLURM_ARRAY_JOB_ID:-?} task $task: shard $task/$shards on $(hostname -s), $cpus CPUs"
"$program" "${threads_option[@]}" batch "$input" --out-dir "$out_dir" --shard "$task/$shards" \
  --report "$out_dir/report-$task.csv" "${jobs_option[@]}" "$@"
status=$?
case $status in
  0) echo "$me: task $task: done (report: $out_dir/report-$task.csv)" ;;
  5) echo "$me: task $task: some inputs failed: the rows with status failed in $out_dir/report-$task.csv say which and why" >&2 ;;
  *) echo "$me: task $task: voiceface exited with $status" >&2 ;;
esac
exit "$status"
