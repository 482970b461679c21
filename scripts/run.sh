#!/usr/bin/env bash
# The run command: build, then run the drcmpc demo (later: the service).
# Build output goes to stderr so that the program's own stdout stays clean.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "${repo_root}"

bash scripts/build.sh >&2

exec build/bin/drcmpc demo "$@"
