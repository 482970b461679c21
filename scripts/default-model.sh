#!/usr/bin/env bash
# Make the default CKME model (models/default) when it is missing: install dependencies, build,
# then `drcmpc train --config config/train/default.json --store models --name default`
# (about a minute on 2 cores). FORCE=1 publishes a new version even when one exists.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "${repo_root}"

if [[ "${SKIP_BUILD:-0}" != 1 ]]; then
  bash scripts/build.sh >&2
fi
if_missing=(--if-missing)
[[ "${FORCE:-0}" == 1 ]] && if_missing=()
build/bin/drcmpc train --config config/train/default.json --store "${MODEL_STORE:-models}" \
  --name default "${if_missing[@]}"
