#!/usr/bin/env bash
# The run command: install dependencies, build, make the default model when it is missing, print
# the Scenario I demo table, then serve: drcmpc-service --config config/service.json (HTTP on
# 127.0.0.1:8080, DDS on domain 0 over loopback; the dashboard at /, fed by a demo client) until
# Ctrl-C; training and activation need the token in .service-token, made on first start.
# `scripts/run.sh demo` stops after the table. Build output goes to stderr so that the program's
# own stdout stays clean.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "${repo_root}"

bash scripts/build.sh >&2
SKIP_BUILD=1 bash scripts/default-model.sh >&2

build/bin/drcmpc demo --store models --model default
if [[ "${1:-}" == "demo" ]]; then
  exit 0
fi
echo "serving: curl -s localhost:8080/v1/health; docs/service.md (Ctrl-C stops)" >&2
echo "dashboard: http://127.0.0.1:8080/ (docs/dashboard.md), fed by scripts/dashboard-demo.py" >&2
# A short closed-loop drive per planner through the service, once it answers, so that the
# dashboard has plans to show (in the background; it exits when done).
python3 scripts/dashboard-demo.py --url http://127.0.0.1:8080 &
# The Study view's demo study: the smoke study (config/studies/smoke.json, about a minute) and its
# report (the claims table), written beside the dashboard once (dashboard/demo/study/, git-ignored;
# the button "load the demo study"). Made in a folder of its own and moved into place when
# complete, so that the page never sees a summary without its report.
if [[ ! -f dashboard/demo/study/summary.json ]]; then
  (
    tmp=dashboard/demo/study.partial
    rm -rf "${tmp}"
    nice build/bin/drcmpc study --config config/studies/smoke.json --out "${tmp}" --jobs 1 >/dev/null &&
      nice build/bin/drcmpc report "${tmp}" >/dev/null &&
      rm -rf dashboard/demo/study && mv "${tmp}" dashboard/demo/study
  ) 2>"${TMPDIR:-/tmp}/drcmpc-demo-study.log" &
fi
# config/service.json sets no token: the service makes one on first start and keeps it in
# .service-token (git-ignored, readable by its owner only), so that nothing else on this
# machine, a web page in a local browser included, can train or activate models.
echo "token: training and activation need 'Authorization: Bearer \$(cat .service-token)'" >&2
exec build/bin/drcmpc-service --config config/service.json --token-file .service-token
