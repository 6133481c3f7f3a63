#!/bin/bash
# `anpc study` as a Slurm array job (docs/study.md). Task K of the N tasks runs shard K/N of the
# study into OUT/shard-K. The array's first task also submits the merge: a job that waits for
# the whole array (afterany, so that it runs, and says which shard is missing, even when one
# failed) and combines the shards into OUT, the files one unsharded `anpc study` writes.
#
#   sbatch --array=0-7 examples/slurm/study.sbatch
#   ANPC_SEEDS=1-20 ANPC_OUT=out/study20 sbatch --array=0-7 --cpus-per-task=2 examples/slurm/study.sbatch
#
# Settings from the environment (sbatch passes it on): ANPC (the binary, build/anpc), ANPC_SUITE
# (configs/suites/robustness.yaml), ANPC_OUT (out/study), ANPC_SEEDS (the suite's). Paths are
# relative to the folder sbatch was called from. Each task runs as many runs at once as it has
# CPUs. Logs: slurm-anpc-study-JOB_TASK.log, and the merge's in OUT/merge.log.
#SBATCH --job-name=anpc-study
#SBATCH --array=0-3
#SBATCH --output=slurm-anpc-study-%A_%a.log
set -euo pipefail
anpc=${ANPC:-build/anpc}
suite=${ANPC_SUITE:-configs/suites/robustness.yaml}
out=${ANPC_OUT:-out/study}
seeds=()
if [ -n "${ANPC_SEEDS:-}" ]; then seeds=(--seeds "$ANPC_SEEDS"); fi
k=$SLURM_ARRAY_TASK_ID
n=$SLURM_ARRAY_TASK_COUNT
if [ "$SLURM_ARRAY_TASK_MIN" -ne 0 ] || [ "$SLURM_ARRAY_TASK_MAX" -ne $((n - 1)) ]; then
  echo "study.sbatch: the array must be 0-$((n - 1)) (--array=0-N-1), got" \
    "$SLURM_ARRAY_TASK_MIN-$SLURM_ARRAY_TASK_MAX" >&2
  exit 2
fi
mkdir -p "$out"
if [ "$k" -eq 0 ]; then
  shards=()
  for i in $(seq 0 $((n - 1))); do shards+=("$out/shard-$i"); done
  sbatch --job-name=anpc-study-merge --dependency="afterany:$SLURM_ARRAY_JOB_ID" \
    --output="$out/merge.log" --wrap "$(printf '%q ' "$anpc" merge --out "$out" "${shards[@]}")"
fi
exec "$anpc" study --suite "$suite" "${seeds[@]}" --shard "$k/$n" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --out "$out/shard-$k"
