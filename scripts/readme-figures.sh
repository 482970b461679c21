#!/usr/bin/env bash
# The README's measured tables that are deterministic, regenerated from the current build:
# Scenario I with the default model, each planner against each obstacle behaviour, offline
# (`drcmpc simulate` has no solve deadline unless asked, so an outcome depends on the seed and
# the model only). The default model is trained from config/train/default.json (seeded, so the
# same build trains the same model).
#
#   scripts/readme-figures.sh                 prints the block
#   scripts/readme-figures.sh --check README.md   fails (exit 1, with a diff) when the block
#                                             between the markers in README.md differs
#   scripts/readme-figures.sh --write README.md   replaces that block
#   ... --logs DIR                            also keeps the nine episode logs in DIR
#                                             (PLANNER-BEHAVIOUR.jsonl), for
#                                             tests/readme/check_figures.py
#
# Environment: DRCMPC_BIN (default build/bin/drcmpc); MODEL_STORE, a store that already holds
# "default" to reuse (default: a temporary store, trained here, about a minute on 2 cores).
# Timings are not in the block: they depend on the machine, and the README gives them with
# their date and load.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "${repo_root}"
drcmpc="${DRCMPC_BIN:-build/bin/drcmpc}"
mode="print"
target=""
logs=""
usage() {
  echo "usage: $0 [--check FILE | --write FILE] [--logs DIR]" >&2
  exit 2
}
while [[ $# -gt 0 ]]; do
  case "$1" in
    --check | --write)
      [[ $# -ge 2 ]] || usage
      mode="${1#--}"
      target="$2"
      shift
      ;;
    --logs)
      [[ $# -ge 2 ]] || usage
      logs="$2"
      shift
      ;;
    *) usage ;;
  esac
  shift
done
[[ -x "${drcmpc}" ]] || { echo "readme-figures: no ${drcmpc} (build first)" >&2; exit 2; }

work="$(mktemp -d)"
trap 'rm -rf "${work}"' EXIT
store="${MODEL_STORE:-${work}/models}"
"${drcmpc}" train --config config/train/default.json --store "${store}" --name default \
  --if-missing >"${work}/train.txt"

for behavior in neutral cooperative adversarial; do
  for planner in nmpc cmpc drcmpc; do
    model=()
    [[ "${planner}" != nmpc ]] && model=(--store "${store}" --model default)
    epsilon=()
    [[ "${planner}" == drcmpc ]] && epsilon=(--epsilon 0.1)
    "${drcmpc}" simulate --scenario config/scenarios/scenario1.json --planner "${planner}" \
      --behavior "${behavior}" "${model[@]}" "${epsilon[@]}" \
      --out "${work}/${planner}-${behavior}.jsonl" >/dev/null
  done
done

if [[ -n "${logs}" ]]; then
  mkdir -p "${logs}"
  cp "${work}"/*.jsonl "${logs}/"
fi

python3 - "${work}" >"${work}/block.md" <<'PY'
import json, sys
work = sys.argv[1]
planners = [("nmpc", "NMPC"), ("cmpc", "CMPC"), ("drcmpc", "DRCMPC (epsilon 0.1)")]
rows, largest, plans, solved = [], 0, 0, 0
for behavior in ["neutral", "cooperative", "adversarial"]:
    d = {}
    for key, _ in planners:
        with open(f"{work}/{key}-{behavior}.jsonl") as f:
            summary = [json.loads(line) for line in f if line.strip()][-1]
        assert summary["record"] == "summary", "the last line of a log is its summary"
        d[key] = min(summary["min_distance_m"].values())
        plans += sum(summary["statuses"].values())
        solved += summary["statuses"].get("solved", 0)
    if d["drcmpc"] > max(d["nmpc"], d["cmpc"]):
        largest += 1
    rows.append(f"| {behavior} | " + " | ".join(f"{d[k]:.3f}" for k, _ in planners) + " |")
print("| behaviour | " + " | ".join(t for _, t in planners) + " |")
print("|---|---|---|---|")
print("\n".join(rows))
print()
print(f"{solved} of the {plans} plans of these nine episodes were `solved`. DRCMPC keeps the "
      f"largest margin in {largest} of the 3 rows.")
PY

begin='<!-- readme-figures: scenario1 (scripts/readme-figures.sh) -->'
end='<!-- /readme-figures -->'
case "${mode}" in
  print) cat "${work}/block.md" ;;
  check | write)
    python3 - "${target}" "${work}/block.md" "${mode}" "${begin}" "${end}" <<'PY'
import difflib, sys
target, block_file, mode, begin, end = sys.argv[1:6]
text = open(target).read()
block = open(block_file).read()
if begin not in text or end not in text:
    sys.exit(f"readme-figures: {target} has no block between '{begin}' and '{end}'")
head, rest = text.split(begin, 1)
current, tail = rest.split(end, 1)
current = current.strip("\n") + "\n"
if mode == "write":
    open(target, "w").write(head + begin + "\n" + block + end + tail)
    sys.exit(0)
if current != block:
    sys.stdout.writelines(difflib.unified_diff(current.splitlines(True), block.splitlines(True),
                                               f"{target} (as written)", "scripts/readme-figures.sh (measured now)"))
    sys.exit(f"readme-figures: the Scenario I table in {target} is stale; "
             f"rerun scripts/readme-figures.sh --write {target}")
print(f"readme-figures: {target} matches the current build")
PY
    ;;
esac
