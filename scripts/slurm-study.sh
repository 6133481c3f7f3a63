#!/usr/bin/env bash
# `anpc study` on a Slurm cluster (docs/study.md): an array job of SHARDS tasks, task K running
# shard K/SHARDS into OUT/shard-K, then a job that merges the shards into OUT, the same files
# one `anpc study` run writes (the merge checks that every shard is there, of the same suite).
#
#   scripts/slurm-study.sh SHARDS OUT [--wait] [--anpc PATH] -- STUDY ARGS
#   e.g. scripts/slurm-study.sh 8 out/study -- --suite configs/suites/robustness.yaml --seeds 1-20
#
# Each task runs as many runs at once as it has CPUs (--cpus-per-task; 1 by default). Options for
# sbatch (a partition, a time limit, --cpus-per-task) go in ANPC_SBATCH_ARGS. With --wait the
# script returns when the merge has ended, with the merge's exit code (3: written, some runs
# lost the robot). Logs: OUT/slurm/.
set -euo pipefail
usage() {
  echo "usage: scripts/slurm-study.sh SHARDS OUT [--wait] [--anpc PATH] -- STUDY ARGS" >&2
  exit 2
}
[ $# -ge 2 ] || usage
shards=$1
out=$2
shift 2
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || {
  echo "slurm-study: SHARDS must be a positive integer, got '$shards'" >&2
  exit 2
}
wait_flag=()
anpc="$(cd "$(dirname "$0")/.." && pwd)/build/anpc"
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
  case "$1" in
    --wait) wait_flag=(--wait) ;;
    --anpc)
      [ $# -ge 2 ] || usage
      anpc=$2
      shift
      ;;
    *) usage ;;
  esac
  shift
done
[ $# -gt 0 ] && shift # the --
for a in "$@"; do
  case "$a" in
    --out | --shard | --merge) echo "slurm-study: give $a to the script, not in STUDY ARGS" >&2 && exit 2 ;;
  esac
done
command -v sbatch >/dev/null || {
  echo "slurm-study: sbatch not found (a Slurm client is needed)" >&2
  exit 2
}
[ -x "$anpc" ] || {
  echo "slurm-study: $anpc is not an executable (build it with make cli, or give --anpc)" >&2
  exit 2
}
anpc=$(realpath "$anpc")
mkdir -p "$out/slurm"
out=$(realpath "$out")

# The study's arguments, quoted for the job scripts' shell.
args=$(printf ' %q' "$@")
read -r -a extra <<<"${ANPC_SBATCH_ARGS:-}"
array=$(sbatch --parsable "${extra[@]}" --job-name=anpc-study --array="1-$shards" \
  --output="$out/slurm/shard-%a.log" \
  --wrap "exec $(printf %q "$anpc") study$args --jobs \${SLURM_CPUS_PER_TASK:-1} --shard \$SLURM_ARRAY_TASK_ID/$shards --out $(printf %q "$out")/shard-\$SLURM_ARRAY_TASK_ID")
array=${array%%;*}
dirs=$(for k in $(seq 1 "$shards"); do printf '%s/shard-%d,' "$out" "$k"; done)
dirs=${dirs%,}
echo "submitted the array job $array: $shards shards of the study into $out/shard-K"
# afterany: the merge runs even when a shard failed, and then says which one is missing.
set +e
merge=$(sbatch --parsable "${wait_flag[@]}" "${extra[@]}" --job-name=anpc-study-merge \
  --dependency="afterany:$array" --output="$out/slurm/merge.log" \
  --wrap "exec $(printf %q "$anpc") study$args --merge $(printf %q "$dirs") --out $(printf %q "$out")")
status=$?
set -e
if [ ${#wait_flag[@]} -eq 0 ]; then
  [ $status -eq 0 ] || exit $status
  echo "submitted the merge job ${merge%%;*}: OUT/{study.csv,summary.md,report.html} when it ends (log: $out/slurm/merge.log)"
else
  echo "the merge ended with exit code $status (log: $out/slurm/merge.log)"
  exit $status
fi
