#!/usr/bin/env bash
# The container test (ctest: container.podman; docker/README.md): build docker/Dockerfile's
# runtime image with podman, run it, and check /v1/health and one plan from the host, the image's
# own health check, and a graceful stop (exit status 0).
#   - The base image is made locally (no registry is reachable): debootstrap --variant=minbase
#     bookworm, imported as docker.io/library/debian:bookworm, once per machine.
#   - Build and run share the host's network namespace (--network host): never podman's default
#     bridge network, which rewrites the host's iptables. The service listens on 127.0.0.1 only,
#     on a free port, with a DDS domain of its own.
#   - Everything the test starts (container, volumes, temporary files) is removed on exit; the
#     image is kept so that a second run reuses its layers (DRCMPC_CONTAINER_KEEP_IMAGE=0 removes it).
#   - `--prepare` does only the base image and the build, and exits: scripts/test.sh starts it in
#     the background before the host build, so that its downloads and layer commits overlap the
#     compile; the test itself then waits for it (a lock) and finds every layer cached.
#   - `--binaries DIR`: the image's programs are the ones in DIR (drcmpc, drcmpc-service,
#     drcmpc-client, compiled on this Debian 12 host from the same sources) instead of a second
#     compile inside the image (docker/Dockerfile's runtime-prebuilt). The test command does so:
#     its --prepare builds the runtime packages' layers (`runtime-base`) beside the host build,
#     and the test adds the host's programs once they exist.
#   - `--oracle-check BIN`: the plan from the host must also pass the independent oracle
#     (tests/oracle/, docs/testing.md): BIN (drcmpc-oracle-check) recomputes it from the model the
#     service serves (GET /v1/models/default), the request and the mounted planner configuration.
#     The test command passes it.
# Needs root (rootful podman) and podman, runc, debootstrap, curl, python3 (scripts/packages.txt).
set -euo pipefail

prepare_only=0
binaries=""
oracle_check=""
usage() {
  echo "usage: scripts/container-test.sh [--prepare] [--binaries DIR] [--oracle-check BIN]" >&2
  exit 2
}
while [[ $# -gt 0 ]]; do
  case "$1" in
    --prepare) prepare_only=1 ;;
    --binaries)
      [[ $# -ge 2 ]] || usage
      binaries="$(realpath -m "$2")"
      shift
      ;;
    --oracle-check)
      [[ $# -ge 2 ]] || usage
      oracle_check="$(realpath -m "$2")"
      shift
      ;;
    *) usage ;;
  esac
  shift
done

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "${repo_root}"

base_image=docker.io/library/debian:bookworm
# DRCMPC_CONTAINER_IMAGE: another tag, for a run beside another checkout's.
image="${DRCMPC_CONTAINER_IMAGE:-localhost/drcmpc:test}"
name="drcmpc-container-test-$$"
podman_opts=(--runtime runc --ulimit nofile=1024:1024 --ulimit nproc=4096:4096)

fail() {
  echo "container-test: FAILED: $*" >&2
  exit 1
}
step() { echo "container-test: $* ($(date -u +%H:%M:%S))"; }

for tool in podman runc debootstrap curl python3; do
  command -v "${tool}" >/dev/null 2>&1 ||
    fail "'${tool}' not found (scripts/install-deps.sh installs the [container] group)"
done
[[ "$(id -u)" -eq 0 ]] || fail "needs root (rootful podman, debootstrap)"

work="$(mktemp -d /tmp/drcmpc-container-test.XXXXXX)"
cleanup() {
  podman rm -f -t 5 "${name}" >/dev/null 2>&1 || true
  podman volume rm -f "${name}-models" "${name}-logs" >/dev/null 2>&1 || true
  if [[ "${DRCMPC_CONTAINER_KEEP_IMAGE:-1}" == 0 && "${prepare_only}" == 0 ]]; then
    podman rmi -f "${image}" "${image}-base" >/dev/null 2>&1 || true
  fi
  rm -rf "${work}"
}
trap cleanup EXIT

# One build at a time: a test started while a --prepare build runs waits for it here.
exec 9>/tmp/drcmpc-container-build.lock
flock 9

# 1. The base image, made locally once.
if ! podman image exists "${base_image}"; then
  step "making ${base_image} with debootstrap"
  debootstrap --variant=minbase bookworm "${work}/rootfs" http://deb.debian.org/debian \
    >"${work}/debootstrap.log" 2>&1 || {
    tail -n 20 "${work}/debootstrap.log" >&2
    fail "debootstrap"
  }
  tar -C "${work}/rootfs" -c . | podman import - "${base_image}" >/dev/null
  rm -rf "${work}/rootfs"
fi

# 2. The image (build stage, then the runtime stage).
step "podman build ${image}"
build_start=${SECONDS}
# npm inside the build reaches the registry over HTTPS: where the host trusts an extra CA (an
# intercepting proxy: NODE_EXTRA_CA_CERTS, or the system bundle), the build trusts it too.
host_ca="${NODE_EXTRA_CA_CERTS:-/etc/ssl/certs/ca-certificates.crt}"
ca_opts=()
if [[ -r "${host_ca}" ]]; then
  ca_opts=(-v "$(readlink -f "${host_ca}"):/run/drcmpc-host-ca.crt:ro" --build-arg HOST_CA=/run/drcmpc-host-ca.crt)
fi
target_opts=(--target runtime -t "${image}")
if [[ -n "${binaries}" && "${prepare_only}" == 1 ]]; then
  # The programs do not exist yet: only the runtime packages' layers, for the test to reuse.
  target_opts=(--target runtime-base -t "${image}-base")
elif [[ -n "${binaries}" ]]; then
  for program in drcmpc drcmpc-service drcmpc-client; do
    [[ -x "${binaries}/${program}" ]] || fail "--binaries: no program ${binaries}/${program}"
  done
  # The build stage would fetch the plotting library with npm; the prebuilt one takes the host's.
  [[ -f dashboard/vendor/plotly-cartesian.min.js ]] ||
    fail "--binaries: dashboard/vendor/plotly-cartesian.min.js missing (scripts/dashboard-deps.sh makes it)"
  target_opts=(--target runtime-prebuilt -t "${image}" --build-context "prebuilt-bin=${binaries}")
fi
podman build "${podman_opts[@]}" "${ca_opts[@]}" --network host --format docker "${target_opts[@]}" \
  -f docker/Dockerfile . >"${work}/build.log" 2>&1 || {
  tail -n 40 "${work}/build.log" >&2
  fail "podman build (last lines above)"
}
flock -u 9
if [[ "${prepare_only}" == 1 ]]; then
  step "prepared ${target_opts[*]} in $((SECONDS - build_start)) s"
  exit 0
fi
size_mb=$(($(podman image inspect --format '{{.Size}}' "${image}") / 1000000))
step "built in $((SECONDS - build_start)) s; image ${size_mb} MB"

# 3. Run it with a configuration of our own: a free port and a DDS domain nobody else uses.
port="$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
# The DDS tests run beside this one on domains 100..199, each holding a lock file while it uses
# its domain (tests/service/service_process.cpp): take a domain the same way, so that no test's
# service answers another's clients. flock's lock lasts as long as this shell holds the file
# open, and ends with it (even when the shell is killed).
domain=""
for k in $(seq 0 99); do
  candidate=$((100 + ($$ + k) % 100))
  exec {domain_lock}>"/tmp/drcmpc-test-dds-domain-${candidate}.lock"
  if flock -n "${domain_lock}"; then
    domain="${candidate}"
    break
  fi
  exec {domain_lock}>&-
done
[[ -n "${domain}" ]] || fail "no free DDS domain in 100..199 (every lock file is held)"
# The plan below must be solved: the image's planner configuration with no solve deadline (its
# 0.5 s is wall-clock, and this test runs beside the rest of the suite), mounted beside it.
python3 - "${port}" "${domain}" docker/service.json "${work}/service.json" config/planner.json \
  "${work}/planner.json" <<'PY'
import json, sys
port, domain, src, dst, planner_src, planner_dst = int(sys.argv[1]), int(sys.argv[2]), *sys.argv[3:7]
c = json.load(open(src))
c["http"]["port"] = port
c["dds"]["domain"] = domain
c["planner_config"] = "planner-test.json"
json.dump(c, open(dst, "w"), indent=1)
p = json.load(open(planner_src))
p["solver"]["max_cpu_time"] = 3600.0  # the largest the service accepts
json.dump(p, open(planner_dst, "w"), indent=1)
PY
chmod 644 "${work}/service.json" "${work}/planner.json"
step "podman run (127.0.0.1:${port}, DDS domain ${domain})"
# The container does not keep the domain lock: this script holds it until it ends.
podman run -d --name "${name}" "${podman_opts[@]}" --network host \
  -e DRCMPC_HTTP_PORT="${port}" \
  -v "${work}/service.json:/etc/drcmpc/service.json:ro" \
  -v "${work}/planner.json:/etc/drcmpc/planner-test.json:ro" \
  -v "${name}-models:/var/lib/drcmpc/models" -v "${name}-logs:/var/lib/drcmpc/logs" \
  "${image}" >/dev/null {domain_lock}>&-
url="http://127.0.0.1:${port}"

# 4. Health from the host (the service publishes the fixture model as 'default' at first start).
health=""
for _ in $(seq 1 120); do
  if health="$(curl -fsS --max-time 2 "${url}/v1/health" 2>/dev/null)"; then break; fi
  [[ "$(podman inspect --format '{{.State.Running}}' "${name}")" == true ]] || {
    podman logs "${name}" >&2 || true
    fail "the container exited before answering /v1/health"
  }
  sleep 0.5
done
[[ -n "${health}" ]] || {
  podman logs "${name}" >&2 || true
  fail "no answer from ${url}/v1/health within 60 s"
}
python3 -c 'import json, sys; h = json.loads(sys.argv[1]); assert h.get("status") == "ok", h' \
  "${health}" || fail "/v1/health: ${health}"
step "health: ${health}"

# 5. One plan from the host: Scenario I with DRCMPC, asking for the support report (the oracle
# needs the reachable cells). Solved (no solve deadline), with a finite DR bound at every step.
python3 -c '
import json, sys
r = json.load(open(sys.argv[1])); r["report_support"] = True
json.dump(r, open(sys.argv[2], "w"))
' config/requests/scenario1.json "${work}/request.json"
plan="$(curl -fsS --max-time 30 -H 'Content-Type: application/json' \
  --data-binary @"${work}/request.json" "${url}/v1/plan")" || fail "POST /v1/plan"
printf '%s\n' "${plan}" >"${work}/response.json"
python3 - "${plan}" <<'PY' || fail "POST /v1/plan answered: ${plan:0:400}"
import json, sys
r = json.loads(sys.argv[1])
assert r["status"] == "solved", r["status"]
n = len(r["states"])
assert n > 1 and len(r["controls"]) == n - 1, (n, len(r["controls"]))
assert r["obstacles"] and r["obstacles"][0]["predictor"] == "ckme", r["obstacles"]
assert r["risk"] and all(b is not None and b <= 1e-6 for row in r["risk"] for b in row), r["risk"]
print("container-test: plan status %s, %d states, model %s" % (r["status"], n, r["model"]))
PY
if [[ -n "${oracle_check}" ]]; then
  [[ -x "${oracle_check}" ]] || fail "--oracle-check: no program ${oracle_check}"
  curl -fsS --max-time 30 "${url}/v1/models/default" >"${work}/model.json" ||
    fail "GET /v1/models/default"
  "${oracle_check}" --model "${work}/model.json" --request "${work}/request.json" \
    --response "${work}/response.json" --config "${work}/planner.json" >"${work}/oracle.txt" ||
    fail "the plan fails the oracle: $(cat "${work}/oracle.txt")"
  grep -q "scenario-1-snapshot: ok" "${work}/oracle.txt" ||
    fail "the oracle did not check the plan: $(cat "${work}/oracle.txt")"
  echo "container-test: oracle: $(cat "${work}/oracle.txt")"
fi

# 6. The image's own health check, then a graceful stop: SIGTERM, exit status 0.
podman healthcheck run "${name}" >/dev/null || fail "the image's HEALTHCHECK reports unhealthy"
podman stop -t 30 "${name}" >/dev/null
code="$(podman inspect --format '{{.State.ExitCode}}' "${name}")"
[[ "${code}" == 0 ]] || {
  podman logs "${name}" >&2 || true
  fail "exit status ${code} after SIGTERM (want 0)"
}
podman logs "${name}" 2>&1 | tail -n 3
step "PASSED (health, plan${oracle_check:+ and its oracle check}, health check, graceful stop)"
