#!/usr/bin/env bash
# ctest study.slurm: the smoke study through a real Slurm, a one-node cluster on this machine
# (scripts/slurm-local.sh), with the commands docs/study.md gives a user:
#   1. the smoke study as a job array of 4 shards (config/studies/slurm_array.sh), then merge
#      and report as a job that depends on the array; the merged summary.csv equals the
#      unsharded study's (without the measured solve times) and the report is written;
#   2. requeue: one task is cancelled (scancel) after some of its runs, then requeued
#      (scontrol requeue); it resumes (keeps exactly the runs it had finished, leaves their
#      files untouched, runs only the others) and the merge still equals the unsharded study.
# The cluster is stopped and every file removed on exit, pass or fail. Nothing is skipped: no
# Slurm, or a cluster that does not come up, is a failure.
# Takes about 2-2.5 minutes on two busy cores (137-152 s measured with the smoke study's former
# 42 runs, 127 s with its 82 since the dial, load average 8-10): the smoke study three times
# (unsharded, sharded, requeued).
# Usage: slurm_test.sh DRCMPC_BINARY SOURCE_DIR
set -euo pipefail

if [[ $# -ne 2 ]]; then
  echo "usage: slurm_test.sh DRCMPC_BINARY SOURCE_DIR" >&2
  exit 2
fi
drcmpc_bin="$(realpath "$1")"
src="$(realpath "$2")"
shards=4
# Longest wait for one job or state change [s]: generous, the machine is shared.
patience=600

t0=${SECONDS}
step() { echo "slurm-test: $* (+$((SECONDS - t0)) s)"; }

work="$(mktemp -d /tmp/drcmpc-slurm-test.XXXXXX)"
chmod 755 "${work}" # munged's socket must be reachable through every directory above it
export SLURM_LOCAL_DIR="${work}/cluster"
cleanup() {
  local rc=$?
  if [[ ${rc} -ne 0 && -d "${SLURM_LOCAL_DIR}/log" ]]; then
    echo "--- the cluster's logs (last lines)" >&2
    tail -n 15 "${SLURM_LOCAL_DIR}"/log/*.log >&2 || true
    for f in "${work}"/repo/*.log; do
      if [[ -f "${f}" ]]; then
        echo "--- ${f##*/}" >&2
        tail -n 15 "${f}" >&2
      fi
    done
  fi
  bash "${src}/scripts/slurm-local.sh" stop >/dev/null || echo "slurm-test: stopping the cluster failed" >&2
  rm -rf "${work}"
  exit "${rc}"
}
trap cleanup EXIT

fail() {
  echo "slurm-test: FAILED: $*" >&2
  exit 1
}

# The commands below are docs/study.md's: fail if the documentation drifts from them. (Single
# quotes: the text as the documentation shows it, expanded only when run.)
# shellcheck disable=SC2016
submit_array='jid=$(sbatch --parsable --array=1-4 --cpus-per-task=1 --mem=1G config/studies/slurm_array.sh)'
merge_options='--kill-on-invalid-dep=yes --job-name=drcmpc-merge'
merge_wrap="'build/bin/drcmpc study merge \"\$OUT/merged\" \"\$OUT\"/shard-* && build/bin/drcmpc report \"\$OUT/merged\"'"
# shellcheck disable=SC2016
for line in "${submit_array}" "${merge_options}" "${merge_wrap}" 'scontrol requeue ${jid}_K' \
  'scontrol update JobId=${jid}_K StartTime=now'; do
  grep -qF -- "${line}" "${src}/docs/study.md" || fail "docs/study.md does not show: ${line}"
done

# A repository root as a user's shared file system has it: build/bin/drcmpc and config/.
repo="${work}/repo"
mkdir -p "${repo}/build/bin" "${work}/nfs"
ln -s "${drcmpc_bin}" "${repo}/build/bin/drcmpc"
ln -s "${src}/config" "${repo}/config"
cd "${repo}"

step "starting the one-node cluster"
bash "${src}/scripts/slurm-local.sh" start || fail "scripts/slurm-local.sh start"
# shellcheck disable=SC1091
source "${SLURM_LOCAL_DIR}/env.sh"

# One model file for every shard (and the unsharded reference): the smoke study's fixture.
export MODEL="${work}/nfs/model.json" CONFIG=config/studies/smoke.json
build/bin/drcmpc fixture-model --out "${MODEL}" --samples 8 --seed 7 >/dev/null

step "the unsharded smoke study (the reference)"
build/bin/drcmpc study --config "${CONFIG}" --out "${work}/reference" --model "${MODEL}" \
  --jobs 2 >"${work}/reference.log" 2>&1 || fail "the unsharded study: $(tail -n 5 "${work}/reference.log")"
total_runs="$(($(wc -l <"${work}/reference/summary.csv") - 1))"
((total_runs == 82)) || fail "the smoke study has ${total_runs} runs, expected 82"

# summary.csv without the measured solve times (every other column is a function of the seed).
deterministic_csv() {
  python3 - "$1" <<'EOF'
import csv, sys
rows = list(csv.reader(open(sys.argv[1], newline="")))
keep = [i for i, name in enumerate(rows[0]) if not name.startswith("solve_ms")]
assert len(keep) < len(rows[0]), "summary.csv has no solve_ms columns"
for r in rows:
    print(",".join(r[i] for i in keep))
EOF
}

# The merged study equals the reference: summary.csv (deterministic columns), mmd.csv, logs.
check_merged() {
  local merged="$1"
  [[ -s "${merged}/summary.csv" ]] || fail "${merged}/summary.csv was not written"
  diff <(deterministic_csv "${work}/reference/summary.csv") <(deterministic_csv "${merged}/summary.csv") ||
    fail "the merged summary.csv differs from the unsharded study's"
  cmp "${work}/reference/mmd.csv" "${merged}/mmd.csv" || fail "the merged mmd.csv differs"
  local logs
  logs="$(find "${merged}/runs" -name '*.jsonl' | wc -l)"
  ((logs == total_runs)) || fail "the merged study has ${logs} run logs, not ${total_runs}"
  [[ -s "${merged}/report/index.html" && -s "${merged}/report/report.md" ]] ||
    fail "the report was not written into ${merged}/report"
}

# The merge and report job after the jobs DEPS, waited for (sbatch --wait); its log must say
# that the merge is complete.
submit_merge() {
  local deps="$1" what="$2" merge_id
  merge_id="$(eval "timeout ${patience} sbatch --parsable --wait --dependency=afterok:${deps} \
    ${merge_options} --output=drcmpc-merge-%j.log --wrap ${merge_wrap}")" ||
    fail "${what}: the merge job failed or its dependency never held ($(job_field "${merge_id%%;*}" Reason))"
  merge_id="${merge_id%%;*}"
  grep -q "^complete: " "drcmpc-merge-${merge_id}.log" ||
    fail "${what}: drcmpc-merge-${merge_id}.log does not say the merge is complete"
}

job_field() { # job_field JOBID FIELD: e.g. JobState
  scontrol -o show job "$1" 2>/dev/null | tr ' ' '\n' | sed -n "s/^$2=//p" | head -n 1
}

# --- 1. The job array and the dependent merge, as docs/study.md tells a user.
export OUT="${work}/nfs/study"
step "case 1: sbatch --array=1-${shards} config/studies/slurm_array.sh, merge after it"
array_start=${SECONDS}
eval "${submit_array}"
jid="${jid%%;*}"
[[ "${jid}" =~ ^[0-9]+$ ]] || fail "sbatch printed no job id: '${jid}'"
submit_merge "${jid}" "case 1"
array_seconds=$((SECONDS - array_start))
for ((k = 1; k <= shards; k++)); do
  state="$(job_field "${jid}_${k}" JobState)"
  [[ "${state}" == COMPLETED ]] || fail "array task ${jid}_${k} is ${state:-unknown}, not COMPLETED"
  log="drcmpc-study-${jid}_${k}.log"
  grep -q "shard ${k}/${shards}" "${log}" || fail "${log} (the script's --output) lacks shard ${k}/${shards}"
done
check_merged "${OUT}/merged"
step "case 1 passed: 4 shards and the merge in ${array_seconds} s; the merge equals the unsharded study"

# --- 2. A task cancelled mid-run, requeued: it resumes from its finished runs.
export OUT="${work}/nfs/requeue"
step "case 2: cancel task 1 after some of its runs, requeue it"
eval "${submit_array}"
jid="${jid%%;*}"
task="${jid}_1"
shard_dir="${OUT}/shard-1"
shard_runs=$(((total_runs + shards - 1) / shards)) # shard 1 of 4 holds ceil(82/4) runs
count_logs() { find "${shard_dir}/runs" -name '*.jsonl' 2>/dev/null | wc -l; }
deadline=$((SECONDS + patience))
until (($(count_logs) >= 2)); do
  ((SECONDS < deadline)) || fail "task ${task} finished no two runs in ${patience} s"
  sleep 0.2
done
scancel "${task}"
until [[ "$(job_field "${task}" JobState)" == CANCELLED ]]; do
  ((SECONDS < deadline)) || fail "task ${task} is not CANCELLED after scancel"
  sleep 0.2
done
# The task's processes end with it (SIGTERM, SIGKILL after KillWait): wait for its step's
# socket (named by the task's own job id) to go.
task_job_id="$(job_field "${task}" JobId)"
until ! compgen -G "${SLURM_LOCAL_DIR}/spool/localhost_${task_job_id}.*" >/dev/null; do
  ((SECONDS < deadline)) || fail "task ${task}'s processes outlive its cancellation"
  sleep 0.2
done
finished="$(count_logs)"
((finished < shard_runs)) || fail "task ${task} finished all ${shard_runs} runs before it was cancelled"
before="$(find "${shard_dir}/runs" -name '*.jsonl' -printf '%f %i %T@\n' | sort)"
step "task ${task} cancelled after ${finished} of its ${shard_runs} runs; requeueing it"
scontrol requeue "${task}" || fail "scontrol requeue ${task}"
# Slurm holds a requeued job for 120 s; a user who wants it now says so.
scontrol update JobId="${task}" StartTime=now || fail "scontrol update JobId=${task} StartTime=now"
# The cancelled task spoils afterok on the whole array even once requeued: depend on the tasks.
deps="$(seq -s: -f "${jid}_%g" 1 "${shards}")"
submit_merge "${deps}" "case 2"

[[ "$(job_field "${task}" JobState)" == COMPLETED ]] || fail "the requeued task did not complete"
[[ "$(job_field "${task}" Restarts)" == 1 ]] || fail "task ${task} was not restarted once"
log="drcmpc-study-${task}.log"
{ grep -q "(attempt 1)" "${log}" && grep -q "(attempt 2)" "${log}"; } ||
  fail "${log} does not keep both attempts (--open-mode=append)"
grep -q "CANCELLED" "${log}" || fail "${log} does not show the cancellation"
python3 - "${shard_dir}/timing.json" "${finished}" "${shard_runs}" <<'EOF' || fail "task ${task} did not resume"
import json, sys
last = json.load(open(sys.argv[1]))["history"][-1]
finished, runs = int(sys.argv[2]), int(sys.argv[3])
assert last["kept"] == finished and last["ran"] == runs - finished, (
    f"the restarted shard kept {last['kept']} and ran {last['ran']} runs; "
    f"expected {finished} kept and {runs - finished} run")
EOF
after="$(find "${shard_dir}/runs" -name '*.jsonl' -printf '%f %i %T@\n' | sort)"
while read -r entry; do
  grep -qxF "${entry}" <<<"${after}" || fail "the finished run ${entry%% *} was rewritten after the requeue"
done <<<"${before}"
check_merged "${OUT}/merged"
step "case 2 passed: the requeued task kept its ${finished} finished runs, ran the other $((shard_runs - finished)); the merge equals the unsharded study"

# --- The cluster stops and leaves nothing running.
mapfile -t pids < <(cat "${SLURM_LOCAL_DIR}"/run/*.pid)
bash "${src}/scripts/slurm-local.sh" stop || fail "scripts/slurm-local.sh stop"
for pid in "${pids[@]}"; do
  if kill -0 "${pid}" 2>/dev/null && [[ "$(ps -o stat= -p "${pid}")" != Z* ]]; then
    fail "process ${pid} ($(ps -o comm= -p "${pid}")) still runs after stop"
  fi
done
[[ ! -e "${SLURM_LOCAL_DIR}" ]] || fail "stop left ${SLURM_LOCAL_DIR}"
step "passed (the smoke study as 4 array tasks + merge + report: ${array_seconds} s)"
