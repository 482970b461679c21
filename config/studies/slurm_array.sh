#!/usr/bin/env bash
# Example Slurm batch script: the paper study as a job array, one shard per array task.
#
#   sbatch --array=1-16 config/studies/slurm_array.sh          # 16 shards
#   sbatch --dependency=afterok:<JOBID> --wrap \
#     'build/bin/drcmpc study merge "$OUT/merged" "$OUT"/shard-* && build/bin/drcmpc report "$OUT/merged"'
#
# Run from the repository root on a shared file system (every node must see build/, the model
# and $OUT). Each task writes its own directory $OUT/shard-K; a task that is preempted or
# requeued (--requeue) simply resumes: the same command with the same --out skips finished runs.
# All shards must use the same model (the merge compares model digests): pass a model file that
# every node reads (MODEL=path/model.json), or a store that does not change during the study.
# See docs/study.md ("Sharding and clusters").
#SBATCH --job-name=drcmpc-study
#SBATCH --array=1-16
#SBATCH --cpus-per-task=4
#SBATCH --mem=4G
#SBATCH --time=04:00:00
#SBATCH --requeue
#SBATCH --output=drcmpc-study-%A_%a.log
set -euo pipefail

CONFIG="${CONFIG:-config/studies/paper.json}"
OUT="${OUT:-${SCRATCH:-$HOME}/drcmpc-study}"
# The shard count is the array's size (SLURM_ARRAY_TASK_COUNT needs Slurm >= 20.x).
N="${SLURM_ARRAY_TASK_COUNT:-$((SLURM_ARRAY_TASK_MAX - SLURM_ARRAY_TASK_MIN + 1))}"
K="$((SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN + 1))"
model_args=()
[[ -n "${MODEL:-}" ]] && model_args=(--model "${MODEL}")

mkdir -p "${OUT}"
exec build/bin/drcmpc study --config "${CONFIG}" --out "${OUT}/shard-${K}" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard "${K}/${N}" "${model_args[@]}"
