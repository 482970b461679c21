#!/usr/bin/env bash
# A study as a Slurm job array, one shard per array task; the merge and report follow as a job
# that depends on the array (docs/study.md, "Sharding and clusters", has the whole recipe):
#
#   export OUT=/cluster/drcmpc/paper CONFIG=config/studies/paper.json MODEL=/cluster/drcmpc/model.json
#   jid=$(sbatch --parsable --array=1-16 config/studies/slurm_array.sh)
#   sbatch --dependency=afterok:${jid} --kill-on-invalid-dep=yes --job-name=drcmpc-merge \
#     --output=drcmpc-merge-%j.log --wrap \
#     'build/bin/drcmpc study merge "$OUT/merged" "$OUT"/shard-* && build/bin/drcmpc report "$OUT/merged"'
#
# Submit from the repository root on a file system every node shares: a batch script runs from
# a copy in the node's spool directory, so build/bin/drcmpc and relative paths resolve against
# the submission directory (the job's working directory), never against this file's location.
# Environment (sbatch passes the submitting shell's exported variables to the job):
#   OUT      the study directory; task K writes $OUT/shard-K (default ${SCRATCH:-$HOME}/drcmpc-study)
#   CONFIG   the study configuration (default config/studies/paper.json)
#   MODEL    one model file that every shard reads (recommended: the merge refuses shards whose
#            model digests differ, so give all shards the same file rather than letting each
#            node make or pick its own); unset: the configuration's model
#   SHARDS   the shard count n; needed only when the array is not 1-n, e.g. to rerun shards
#            3 and 7 of 16: SHARDS=16 sbatch --array=3,7 config/studies/slurm_array.sh
#   DRCMPC   the drcmpc binary (default build/bin/drcmpc)
# Array task K runs shard K/n (--shard K/n) with $SLURM_CPUS_PER_TASK worker processes.
#
# Requeue: the task is requeueable (--requeue: after a node failure or preemption Slurm starts it
# again, and `scontrol requeue JOBID_K` does the same by hand). A restarted task runs the same
# command into the same $OUT/shard-K, which resumes: finished runs are kept, only the others
# run. Its log is appended to (--open-mode=append), so it keeps every attempt.
#SBATCH --job-name=drcmpc-study
#SBATCH --array=1-16
#SBATCH --cpus-per-task=4
#SBATCH --mem=4G
#SBATCH --time=04:00:00
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --output=drcmpc-study-%A_%a.log
set -euo pipefail

fail() {
  echo "slurm_array.sh: $*" >&2
  exit 2
}

[[ -n "${SLURM_ARRAY_TASK_ID:-}" ]] ||
  fail "not a job array task: submit with sbatch --array=1-N config/studies/slurm_array.sh"

# The shard count: SHARDS, or the array's size when the array is 1..n. SLURM_ARRAY_TASK_COUNT
# counts tasks, not indices, so an array like 1-16:2 or 3,7 says nothing about n: refuse it.
if [[ -n "${SHARDS:-}" ]]; then
  [[ "${SHARDS}" =~ ^[1-9][0-9]*$ ]] || fail "SHARDS must be a positive integer, not '${SHARDS}'"
  N="${SHARDS}"
else
  if [[ "${SLURM_ARRAY_TASK_MIN:-}" != 1 || "${SLURM_ARRAY_TASK_COUNT:-}" != "${SLURM_ARRAY_TASK_MAX:-}" ]]; then
    fail "the array is not 1-n (tasks ${SLURM_ARRAY_TASK_MIN}..${SLURM_ARRAY_TASK_MAX}," \
      "${SLURM_ARRAY_TASK_COUNT} of them): set SHARDS=n to name the shard count"
  fi
  N="${SLURM_ARRAY_TASK_MAX}"
fi
K="${SLURM_ARRAY_TASK_ID}"
((K >= 1 && K <= N)) || fail "array task ${K} is not a shard of ${N} (task ids are 1..${N})"

CONFIG="${CONFIG:-config/studies/paper.json}"
OUT="${OUT:-${SCRATCH:-$HOME}/drcmpc-study}"
DRCMPC="${DRCMPC:-build/bin/drcmpc}"
[[ -x "${DRCMPC}" ]] ||
  fail "${DRCMPC} is not an executable in $(pwd): submit from the repository root on a shared" \
    "file system, or set DRCMPC"
model_args=()
[[ -n "${MODEL:-}" ]] && model_args=(--model "${MODEL}")

echo "slurm_array.sh: task ${SLURM_ARRAY_JOB_ID}_${K} (attempt $((${SLURM_RESTART_COUNT:-0} + 1)))" \
  "on ${HOSTNAME}: shard ${K}/${N} of ${CONFIG} into ${OUT}/shard-${K}, model ${MODEL:-of the configuration}"
mkdir -p "${OUT}"
exec "${DRCMPC}" study --config "${CONFIG}" --out "${OUT}/shard-${K}" \
  --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard "${K}/${N}" "${model_args[@]}"
