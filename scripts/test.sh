#!/usr/bin/env bash
# The test command: build, check formatting, run the whole ctest suite, and print the independent
# oracle's count of checked plans over the suite (docs/testing.md).
# Exit status: the format check's (if it fails), ctest's, or 1 when every test passed but the
# oracle's count is short of its target.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "${repo_root}"

echo "=== dependencies"
bash scripts/install-deps.sh
bash scripts/dashboard-deps.sh

# The container test's image (docker/Dockerfile) takes its programs from this build (--binaries):
# its runtime packages' layers build in the background, beside the host build, so that their
# downloads and layer commits overlap the compile; ctest's container.podman waits for them and
# adds the programs.
mkdir -p build
echo "=== container image: building in the background (build/container-prepare.log)"
bash scripts/container-test.sh --prepare --binaries build/bin >build/container-prepare.log 2>&1 &
prepare_pid=$!
stop_prepare() {
  pkill -P "${prepare_pid}" 2>/dev/null || true
  kill "${prepare_pid}" 2>/dev/null || true
}
trap stop_prepare EXIT

echo "=== build"
bash scripts/build.sh

echo "=== format check (clang-format --dry-run --Werror)"
source_dirs=(core io cli trainer study tests bench service clients wire tuning python)
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  # Tracked files plus untracked files that are not ignored.
  mapfile -t candidates < <(git ls-files --cached --others --exclude-standard -- "${source_dirs[@]}")
else
  # Not a git checkout (e.g. an exported tarball): fall back to every file on disk.
  echo "(not a git work tree: checking every file under ${source_dirs[*]})"
  existing_dirs=()
  for d in "${source_dirs[@]}"; do
    [[ -d "${d}" ]] && existing_dirs+=("${d}")
  done
  candidates=()
  if [[ ${#existing_dirs[@]} -gt 0 ]]; then
    mapfile -t candidates < <(find "${existing_dirs[@]}" -type f)
  fi
fi
format_files=()
for f in "${candidates[@]}"; do
  case "${f}" in
    *.h | *.hpp | *.cpp) [[ -f "${f}" ]] && format_files+=("${f}") ;; # skip deleted files
  esac
done

if [[ ${#format_files[@]} -eq 0 ]]; then
  echo "no C++ files found under ${source_dirs[*]}; nothing to format-check"
else
  badly_formatted=()
  for f in "${format_files[@]}"; do
    if ! clang-format --dry-run --Werror "${f}" >/dev/null 2>&1; then
      badly_formatted+=("${f}")
    fi
  done
  if [[ ${#badly_formatted[@]} -gt 0 ]]; then
    echo "FORMAT CHECK FAILED: ${#badly_formatted[@]} of ${#format_files[@]} file(s) are not clang-format clean:" >&2
    printf '  %s\n' "${badly_formatted[@]}" >&2
    echo "Fix with: clang-format -i ${badly_formatted[*]}" >&2
    echo "First differences:" >&2
    clang-format --dry-run --Werror "${badly_formatted[0]}" 2>&1 | head -n 20 >&2 || true
    exit 1
  fi
  echo "${#format_files[@]} file(s) clang-format clean"
fi

echo "=== tests (ctest)"
# Every process that runs the independent oracle (tests/oracle) adds its count of checked solved
# plans to this ledger; the whole suite's total is printed after ctest's summary.
export DRCMPC_ORACLE_LEDGER="${repo_root}/build/oracle-ledger.tsv"
rm -f "${DRCMPC_ORACLE_LEDGER}"
ctest_log="$(mktemp)"
trap 'rm -f "${ctest_log}"; stop_prepare' EXIT
set +e
# --no-tests=error: an empty test suite is a failure, never a silent pass.
ctest --test-dir build --output-on-failure --no-tests=error -j"$(nproc)" 2>&1 | tee "${ctest_log}"
ctest_rc=${PIPESTATUS[0]}
set -e

if [[ ${ctest_rc} -eq 0 ]] && ! grep -Eq '^100% tests passed, 0 tests failed out of [1-9][0-9]*' "${ctest_log}"; then
  echo "TEST RUN FAILED: ctest exited 0 but printed no '100% tests passed' summary line" >&2
  exit 1
fi

# The oracle's total over the suite (docs/testing.md): at least 1,000 solved plans from tests whose
# count does not depend on the load (service_concurrency_test's does: its solve deadline is on),
# each of the three planners and every obstacle count from 0 to 4+ among them, none failed.
oracle_short=""
if [[ ! -s "${DRCMPC_ORACLE_LEDGER}" ]]; then
  oracle_total="oracle (whole suite): no plans checked (no ledger at ${DRCMPC_ORACLE_LEDGER})"
  oracle_short=yes
elif ! oracle_total="$(awk -F'\t' '
  NF != 6 { print "oracle (whole suite): a malformed ledger line " NR ": " $0; bad = 1; exit 1 }
  { checked += $2; failed += $3; soft += $4
    if ($1 != "service_concurrency_test") steady += $2
    n = split($5, p, ","); for (i = 1; i <= n; ++i) { split(p[i], kv, ":"); planner[kv[1]] += kv[2] }
    n = split($6, o, ","); for (i = 1; i <= n; ++i) { split(o[i], kv, ":"); obstacles[kv[1]] += kv[2] } }
  END {
    if (bad) exit 1
    line = sprintf("oracle (whole suite): %d solved plans checked (%d of them solved_soft, %d outside the concurrency test), %d failed; ", checked, soft, steady, failed)
    short = ""
    for (k = 0; k <= 4; ++k) {
      line = line sprintf("%sobstacles %s%s %d", k ? ", " : "", k, k == 4 ? "+" : "", obstacles[k])
      if (obstacles[k] == 0) short = short " obstacles " k
    }
    split("nmpc cmpc drcmpc", names, " ")
    for (i = 1; i <= 3; ++i) {
      line = line sprintf("%s%s %d", i == 1 ? "; " : ", ", names[i], planner[names[i]])
      if (planner[names[i]] == 0) short = short " " names[i]
    }
    if (steady < 1000) short = short " (under 1,000 plans outside the concurrency test)"
    if (failed > 0) short = short " (failures)"
    print line (short == "" ? "" : "\nshort of the target:" short)
  }' "${DRCMPC_ORACLE_LEDGER}")"; then
  oracle_short=yes
fi
echo "${oracle_total}"
if [[ ${oracle_total} == *"short of the target"* ]]; then oracle_short=yes; fi
if [[ ${ctest_rc} -eq 0 && -n ${oracle_short} ]]; then
  echo "TEST RUN FAILED: the oracle's count over the suite is short of its target (above)" >&2
  exit 1
fi
exit "${ctest_rc}"
