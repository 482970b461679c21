#!/usr/bin/env bash
# The dashboard's npm packages (package.json, package-lock.json): `npm ci` into node_modules/
# when the lock file changed since the last install, then copy the plotting library the service
# serves (Plotly's cartesian bundle: box, scatter, bar) to dashboard/vendor/plotly-cartesian.min.js
# (git-ignored; nothing is fetched at run time).
# Idempotent: with node_modules matching the lock file and the copy in place it changes nothing.
set -euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "${repo_root}"

for tool in node npm; do
  if ! command -v "${tool}" >/dev/null 2>&1; then
    echo "dashboard-deps: '${tool}' not found (scripts/install-deps.sh installs nodejs and npm)" >&2
    exit 1
  fi
done

stamp=node_modules/.drcmpc-lock.sha256
want="$(sha256sum package-lock.json | cut -d' ' -f1)"
if [[ ! -f "${stamp}" || "$(cat "${stamp}")" != "${want}" ]]; then
  echo "dashboard-deps: npm ci (package-lock.json changed or node_modules missing)"
  npm ci --no-audit --no-fund --loglevel=error
  echo "${want}" >"${stamp}"
fi

src=node_modules/plotly.js-cartesian-dist-min/plotly-cartesian.min.js
dst=dashboard/vendor/plotly-cartesian.min.js
if [[ ! -f "${src}" ]]; then
  echo "dashboard-deps: ${src} missing after npm ci" >&2
  exit 1
fi
if ! cmp -s "${src}" "${dst}"; then
  mkdir -p dashboard/vendor
  cp "${src}" "${dst}.tmp.$$"
  mv "${dst}.tmp.$$" "${dst}"
  echo "dashboard-deps: copied ${src} to ${dst}"
fi
