#!/usr/bin/env bash
# Install the Debian packages listed in scripts/packages.txt that are not installed yet.
# Usage: install-deps.sh [GROUP...]   (no group: all of them; groups are '[name]' lines there)
# Idempotent: when everything is present it touches nothing (no apt-get at all).
set -euo pipefail

script_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
pkg_file="${script_dir}/packages.txt"

if [[ ! -r "${pkg_file}" ]]; then
  echo "install-deps: cannot read ${pkg_file}" >&2
  exit 1
fi

# Groups: the arguments ('build', 'runtime', 'test', ...); none means every group.
mapfile -t known_groups < <(sed -n 's/^[[:space:]]*\[\([a-z-]*\)\].*/\1/p' "${pkg_file}")
wanted=" ${*} "
for g in "$@"; do
  if [[ " ${known_groups[*]} " != *" ${g} "* ]]; then
    echo "install-deps: unknown group '${g}' (${pkg_file} has: ${known_groups[*]})" >&2
    exit 2
  fi
done

# Package names of the wanted groups: strip comments and whitespace, drop blank lines; a name
# listed in two groups is installed once.
mapfile -t packages < <(sed -e 's/#.*//' -e 's/[[:space:]]//g' -e '/^$/d' "${pkg_file}" |
  awk -v wanted="${wanted}" '/^\[/ { g = substr($0, 2, length($0) - 2); next }
    wanted == "  " || index(wanted, " " g " ") { if (!seen[$0]++) print }')
if [[ ${#packages[@]} -eq 0 ]]; then
  echo "install-deps: ${pkg_file} lists no packages for '${*}'; nothing to do"
  exit 0
fi

# Names that an installed package provides count as installed: a machine whose Node.js comes
# from another Debian repository has a nodejs package that provides (and conflicts with) npm,
# and installing Debian's npm there would replace that Node.js.
provided=" $(dpkg-query -W -f='${db:Status-Abbrev}|${Provides}\n' 2>/dev/null |
  sed -n 's/^ii *|//p' | sed -e 's/([^)]*)//g' -e 's/[,|]/ /g' | tr -s ' \n' ' ') "

missing=()
for pkg in "${packages[@]}"; do
  status="$(dpkg-query -W -f='${Status}' "${pkg}" 2>/dev/null || true)"
  if [[ "${status}" != "install ok installed" && "${provided}" != *" ${pkg} "* ]]; then
    missing+=("${pkg}")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages already installed; nothing to do"
  exit 0
fi

# Root runs apt-get directly; anyone else goes through sudo (non-interactive without a tty,
# so CI fails fast instead of hanging on a password prompt).
as_root=()
if [[ "$(id -u)" -ne 0 ]]; then
  if ! command -v sudo >/dev/null 2>&1; then
    echo "install-deps: missing packages (${missing[*]}) and not root, but sudo is not available" >&2
    exit 1
  fi
  if [[ -t 0 ]]; then
    as_root=(sudo)
  else
    as_root=(sudo -n)
  fi
fi

"${as_root[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update -q
"${as_root[@]}" env DEBIAN_FRONTEND=noninteractive \
  apt-get install -y -q --no-install-recommends "${missing[@]}"

echo "install-deps: installed ${#missing[@]} missing package(s): ${missing[*]}"
