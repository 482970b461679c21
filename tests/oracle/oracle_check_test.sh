#!/usr/bin/env bash
# drcmpc-oracle-check on plans of `drcmpc plan` (tests/oracle/oracle_check_main.cpp): the plans of
# the three planners in Scenario I, solved without a solve deadline, pass; the DRCMPC plan with one
# state moved 1 cm, or its first DR bound lowered, fails (exit 1, saying what); an answer that is
# not solved is passed over (exit 0, saying so); a missing or malformed file is bad input (exit 2,
# naming it).
set -euo pipefail
check=$1
drcmpc_bin=$2
source_dir=$3
work=$(mktemp -d /tmp/drcmpc-oracle-check-XXXXXX)
trap 'rm -rf "${work}"' EXIT
fail() {
  echo "FAIL: $*" >&2
  exit 1
}

"${drcmpc_bin}" fixture-model --out "${work}/model.json" >/dev/null
# config/planner.json without its wall-clock solve deadline: a loaded machine must not turn a
# feasible plan into a fallback.
python3 -c '
import json, sys
c = json.load(open(sys.argv[1]))
c["solver"]["max_cpu_time"] = 3600.0
json.dump(c, open(sys.argv[2], "w"), indent=2)
' "${source_dir}/config/planner.json" "${work}/planner.json"

for planner in nmpc cmpc drcmpc; do
  cat >"${work}/request-${planner}.json" <<JSON
{"request_id": "check-${planner}", "planner": "${planner}", "report_support": true,
 "ego": {"px": 0, "py": 0.5, "theta": 0, "v": 10},
 "obstacles": [{"id": "obstacle-1", "px": 10, "py": 0.5, "theta": 0, "v": 1}]}
JSON
  "${drcmpc_bin}" plan --model "${work}/model.json" --config "${work}/planner.json" \
    "${work}/request-${planner}.json" >"${work}/response-${planner}.json" 2>/dev/null ||
    fail "drcmpc plan (${planner}) exited $?"
  python3 -c 'import json, sys; sys.exit(json.load(open(sys.argv[1]))["status"] != "solved")' \
    "${work}/response-${planner}.json" ||
    fail "the ${planner} plan is not solved: $(head -c 300 "${work}/response-${planner}.json")"
  out=$("${check}" --model "${work}/model.json" --request "${work}/request-${planner}.json" \
    --response "${work}/response-${planner}.json" --config "${work}/planner.json") ||
    fail "the ${planner} plan fails the oracle: ${out}"
  echo "${out}"
  [[ ${out} == *"check-${planner}: ok"* ]] || fail "no verdict for ${planner}: ${out}"
done

# The suite's tally (docs/testing.md): a passing check appends one line to the ledger it is given
# (program, checked, failed, solved_soft, per planner, per obstacle count).
ledger="${work}/ledger.tsv"
DRCMPC_ORACLE_LEDGER="${ledger}" "${check}" --model "${work}/model.json" \
  --request "${work}/request-drcmpc.json" --response "${work}/response-drcmpc.json" \
  --config "${work}/planner.json" >/dev/null || fail "the DRCMPC plan fails the oracle"
[[ "$(cat "${ledger}")" == $'drcmpc-oracle-check\t1\t0\t0\tdrcmpc:1\t1:1' ]] ||
  fail "the ledger line is not the one check: $(cat -A "${ledger}")"

# Corruptions of the DRCMPC plan, one at a time: each must fail the oracle with exit 1.
corrupt() {
  local name=$1 edit=$2
  python3 -c '
import json, sys
r = json.load(open(sys.argv[1]))
exec(sys.argv[3])
json.dump(r, open(sys.argv[2], "w"))
' "${work}/response-drcmpc.json" "${work}/${name}.json" "${edit}"
  local code=0
  # A plan broken on purpose must fail, and must not count in the suite's oracle tally (an empty
  # DRCMPC_ORACLE_LEDGER: nothing is appended).
  out=$(DRCMPC_ORACLE_LEDGER= "${check}" --model "${work}/model.json" --request "${work}/request-drcmpc.json" \
    --response "${work}/${name}.json" --config "${work}/planner.json") || code=$?
  echo "${name}: exit ${code}: ${out}"
  [[ ${code} == 1 ]] || fail "${name}: exit ${code} (want 1): ${out}"
  [[ ${out} == *FAILED* ]] || fail "${name}: no failure in the verdict: ${out}"
}
corrupt state_moved 'r["states"][3][1] += 0.01'
corrupt bound_lowered 'r["risk"][0][0] -= 1.0'
corrupt control_out_of_box 'r["controls"][2][0] = 5.0'

# Not solved: nothing to check, said so, exit 0.
python3 -c '
import json, sys
r = json.load(open(sys.argv[1])); r["status"] = "fallback"; r["states"][3][1] += 0.01
json.dump(r, open(sys.argv[2], "w"))
' "${work}/response-drcmpc.json" "${work}/fallback.json"
out=$("${check}" --model "${work}/model.json" --request "${work}/request-drcmpc.json" \
  --response "${work}/fallback.json" --config "${work}/planner.json") ||
  fail "a fallback answer: exit $? (want 0): ${out}"
[[ ${out} == *"not solved"* ]] || fail "a fallback answer is not said to be unchecked: ${out}"

# Bad input: exit 2, the message naming the file.
code=0
"${check}" --model "${work}/no-such-model.json" --request "${work}/request-drcmpc.json" \
  --response "${work}/response-drcmpc.json" 2>"${work}/err.txt" >/dev/null || code=$?
[[ ${code} == 2 ]] || fail "a missing model file: exit ${code} (want 2)"
grep -q "no-such-model.json" "${work}/err.txt" || fail "the error does not name the file: $(cat "${work}/err.txt")"
echo '{"request_id": ' >"${work}/broken.json"
code=0
"${check}" --model "${work}/model.json" --request "${work}/request-drcmpc.json" \
  --response "${work}/broken.json" 2>"${work}/err.txt" >/dev/null || code=$?
[[ ${code} == 2 ]] || fail "a malformed response file: exit ${code} (want 2)"
grep -q "broken.json" "${work}/err.txt" || fail "the error does not name the file: $(cat "${work}/err.txt")"
echo "drcmpc-oracle-check: 3 plans passed, 3 corruptions failed, a fallback passed over, bad input refused"
