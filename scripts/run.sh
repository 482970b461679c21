#!/usr/bin/env bash
# The run command: install dependencies, build, make the default model when it is missing, then
# run the demo (later: the planning service with its dashboard).
# Build output goes to stderr so that the program's own stdout stays clean.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "${repo_root}"

bash scripts/build.sh >&2
SKIP_BUILD=1 bash scripts/default-model.sh >&2

exec build/bin/drcmpc demo --store models --model default "$@"
