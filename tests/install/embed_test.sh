#!/usr/bin/env bash
# install.embed_example: `cmake --install` into a temporary prefix, then examples/embed/ is
# configured against that prefix only (find_package(drcmpc)), built, and run on the fixture model.
# Checks: the prefix holds the package configuration and only the core/ and io/ headers; the
# example plans the Scenario I snapshot (solved, with a finite DRCMPC risk bound at every step,
# and the plan passes the independent oracle, drcmpc-oracle-check, with the library's default
# planner configuration the example plans with); the package's
# drcmpc_VERSION is the version the programs print; a missing model file is a clear error.
# Usage: embed_test.sh BUILD_DIR SOURCE_DIR DRCMPC_BIN ORACLE_CHECK_BIN [DRCMPC_SERVICE_BIN]
# (DRCMPC_EMBED_COMPILER_LAUNCHER: a compiler launcher for the example, e.g. ccache)
set -euo pipefail
build_dir=$1 source_dir=$2 drcmpc_bin=$3 oracle_check=$4 service_bin=${5:-}
launcher=${DRCMPC_EMBED_COMPILER_LAUNCHER:-}

fail() {
  echo "install.embed_example: FAILED: $*" >&2
  exit 1
}
work="$(mktemp -d /tmp/drcmpc-embed-test.XXXXXX)"
trap 'rm -rf "${work}"' EXIT
prefix="${work}/prefix"

cmake --install "${build_dir}" --prefix "${prefix}" >"${work}/install.log" || {
  cat "${work}/install.log" >&2
  fail "cmake --install"
}
[[ -f "${prefix}/lib/cmake/drcmpc/drcmpcConfig.cmake" ]] || fail "no drcmpcConfig.cmake installed"
[[ -f "${prefix}/include/drcmpc/core/planner/planner.h" ]] || fail "no core headers installed"
[[ -f "${prefix}/include/drcmpc/io/plan_json.h" ]] || fail "no io headers installed"
extra="$(ls "${prefix}/include/drcmpc" | grep -vxE 'core|io' || true)"
[[ -z "${extra}" ]] || fail "headers other than core/ and io/ installed: ${extra}"

# The example sees the prefix, never this source or build tree.
launcher_args=()
[[ -n "${launcher}" ]] && launcher_args=(-DCMAKE_CXX_COMPILER_LAUNCHER="${launcher}")
cmake -S "${source_dir}/examples/embed" -B "${work}/build" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="${prefix}" "${launcher_args[@]}" >"${work}/configure.log" 2>&1 || {
  cat "${work}/configure.log" >&2
  fail "configuring examples/embed against the prefix"
}
cmake --build "${work}/build" -j2 >"${work}/build.log" 2>&1 || {
  tail -n 40 "${work}/build.log" >&2
  fail "building examples/embed"
}

"${drcmpc_bin}" fixture-model --out "${work}/model.json" >/dev/null
"${work}/build/embed_plan" "${work}/model.json" "${work}/request.json" >"${work}/out.txt" ||
  fail "embed_plan exited $?"

version_line="$(head -n 1 "${work}/out.txt")"
cli_version="$("${drcmpc_bin}" --version)"
[[ "${version_line}" == "${cli_version}" ]] ||
  fail "package version '${version_line}' is not the CLI's '${cli_version}'"
if [[ -n "${service_bin}" ]]; then
  service_version="$("${service_bin}" --version)"
  [[ "${service_version#drcmpc-service }" == "${cli_version#drcmpc }" ]] ||
    fail "drcmpc-service --version '${service_version}' differs from '${cli_version}'"
fi

tail -n +2 "${work}/out.txt" | python3 -c '
import json, sys
r = json.load(sys.stdin)
assert r["status"] in ("solved", "solved_soft"), r["status"]
assert r["planner"] == "drcmpc", r["planner"]
n = len(r["states"])
assert n > 1 and len(r["controls"]) == n - 1, (n, len(r["controls"]))
assert r["risk"], r["risk"]
# A solved DR plan bounds every step (a null is a vacuous bound, allowed only when softened).
finite = all(b is not None and b <= 1e-6 for row in r["risk"] for b in row)
assert finite or (r["status"] == "solved_soft" and all(b is None or b <= 1e-6 for row in r["risk"] for b in row)), r["risk"]
print("install.embed_example: %s in %d iterations, %d states" % (r["status"], r["iterations"], n))
' || fail "the example's plan: $(head -c 400 "${work}/out.txt")"

# The independent oracle on the same plan: the example plans with the library's defaults, which
# an empty planner configuration gives.
tail -n +2 "${work}/out.txt" >"${work}/response.json"
echo '{}' >"${work}/defaults.json"
"${oracle_check}" --model "${work}/model.json" --request "${work}/request.json" \
  --response "${work}/response.json" --config "${work}/defaults.json" >"${work}/oracle.txt" ||
  fail "the example's plan fails the oracle: $(cat "${work}/oracle.txt")"
cat "${work}/oracle.txt"
status="$(python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))["status"])' "${work}/response.json")"
if [[ ${status} == solved ]]; then
  grep -q "embed-scenario-1: ok" "${work}/oracle.txt" || fail "the oracle did not check the solved plan: $(cat "${work}/oracle.txt")"
fi

set +e
"${work}/build/embed_plan" "${work}/no-such-model.json" >/dev/null 2>"${work}/err.txt"
code=$?
set -e
[[ ${code} == 2 ]] || fail "a missing model file: exit ${code} (want 2)"
grep -q "no-such-model.json" "${work}/err.txt" || fail "the error does not name the file: $(cat "${work}/err.txt")"
echo "install.embed_example: PASSED (${version_line})"
