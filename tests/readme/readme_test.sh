#!/usr/bin/env bash
# The README's measured blocks (ctest readme.figures and readme.study_tables), checked twice:
# what the generating script prints now must be what the README holds (a determinism check),
# and an independent check recomputes what the README states from the raw data behind it
# (tests/readme/check_figures.py, check_study_tables.py). Both run; either failing fails.
#   tests/readme/readme_test.sh figures        (needs DRCMPC_BIN, as scripts/readme-figures.sh)
#   tests/readme/readme_test.sh study_tables
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
cd "${root}"
status=0
case "${1:-}" in
  figures)
    logs="$(mktemp -d)"
    trap 'rm -rf "${logs}"' EXIT
    bash scripts/readme-figures.sh --check README.md --logs "${logs}" || status=1
    if compgen -G "${logs}/*.jsonl" >/dev/null; then
      python3 tests/readme/check_figures.py README.md "${logs}" config/scenarios/scenario1.json || status=1
    else
      echo "readme_test: scripts/readme-figures.sh kept no episode logs" >&2
      status=1
    fi
    ;;
  study_tables)
    python3 scripts/readme-study-tables.py --check README.md || status=1
    python3 tests/readme/check_study_tables.py README.md docs/results/paper-study/summary.csv \
      config/scenarios || status=1
    ;;
  *)
    echo "usage: $0 figures|study_tables" >&2
    exit 2
    ;;
esac
exit "${status}"
