#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for trying the study's job array (docs/study.md)
# and for its test (tests/study/slurm_test.sh). Everything lives in one directory: the munge
# key and socket, slurm.conf, the controller's state, the node's spool, logs and pid files.
#
#   scripts/slurm-local.sh start    # then: source "$SLURM_LOCAL_DIR/env.sh"; sinfo; sbatch ...
#   scripts/slurm-local.sh status
#   scripts/slurm-local.sh stop     # cancels every job, stops the daemons, removes the directory
#
# SLURM_LOCAL_DIR picks the directory (default: /tmp/drcmpc-slurm-$UID). The node takes this
# machine's CPUs and memory (`slurmd -C`); controller and node talk over 127.0.0.1 on two free
# ports. munged runs with its own key, socket, log and pid file (not /etc/munge, /run/munge), so
# a system munge or Slurm on the machine is not touched. The daemons run as the calling user
# (SlurmUser and SlurmdUser = that user), so jobs run as that user; tested as root (as CI runs).
# No cgroup plugin (proctrack/linuxproc, task/none): it runs in containers and sandboxes too.
# Needs the packages of scripts/packages.txt's [slurm] group.
set -euo pipefail

dir="${SLURM_LOCAL_DIR:-/tmp/drcmpc-slurm-$(id -u)}"
conf="${dir}/etc/slurm.conf"
munge_socket="${dir}/run/munge.socket"
# How long start waits for the node to come up, and stop for jobs and daemons to end [s].
ready_timeout="${SLURM_LOCAL_TIMEOUT:-60}"

die() {
  echo "slurm-local: $*" >&2
  exit 1
}

# A TCP port on 127.0.0.1 that nothing listens on (and not one of the arguments).
free_port() {
  local port tries
  for ((tries = 0; tries < 200; tries++)); do
    port=$((20000 + RANDOM % 40000))
    [[ " $* " == *" ${port} "* ]] && continue
    # A refused connection means the port is free.
    if ! (exec 3<>"/dev/tcp/127.0.0.1/${port}") 2>/dev/null; then
      echo "${port}"
      return 0
    fi
  done
  die "found no free TCP port on 127.0.0.1"
}

pid_alive() {
  local file="$1"
  [[ -s "${file}" ]] && kill -0 "$(cat "${file}" 2>/dev/null)" 2>/dev/null
}

# Every process this cluster started: munged, slurmctld, slurmd (by their pid files).
daemons_alive() {
  pid_alive "${dir}/run/munged.pid" || pid_alive "${dir}/run/slurmctld.pid" ||
    pid_alive "${dir}/run/slurmd.pid"
}

# slurmstepd processes of this cluster's jobs: their command lines name nothing of ours, but
# each keeps a socket in the node's spool directory, named <node>_<jobid>.<step>.
steps_alive() {
  compgen -G "${dir}/spool/localhost_*" >/dev/null
}

write_config() {
  local user cpus sockets cores threads memory ctld_port slurmd_port
  user="$(id -un)"
  # The node's hardware as slurmd sees it: "NodeName=... CPUs=2 ... RealMemory=24105".
  local hw
  hw="$(slurmd -C | head -n 1)" || die "slurmd -C failed (is Slurm installed? scripts/install-deps.sh slurm)"
  cpus="$(sed -n 's/.* CPUs=\([0-9]*\).*/\1/p' <<<"${hw}")"
  sockets="$(sed -n 's/.* SocketsPerBoard=\([0-9]*\).*/\1/p' <<<"${hw}")"
  cores="$(sed -n 's/.* CoresPerSocket=\([0-9]*\).*/\1/p' <<<"${hw}")"
  threads="$(sed -n 's/.* ThreadsPerCore=\([0-9]*\).*/\1/p' <<<"${hw}")"
  memory="$(sed -n 's/.* RealMemory=\([0-9]*\).*/\1/p' <<<"${hw}")"
  [[ -n "${cpus}" && -n "${sockets}" && -n "${cores}" && -n "${threads}" && -n "${memory}" ]] ||
    die "cannot read CPUs and memory from 'slurmd -C': ${hw}"
  ctld_port="$(free_port)"
  slurmd_port="$(free_port "${ctld_port}")"

  cat >"${conf}" <<EOF
# Written by scripts/slurm-local.sh: a one-node cluster on 127.0.0.1 (this machine: ${hw}).
ClusterName=drcmpc-local
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=${ctld_port}
SlurmdPort=${slurmd_port}
SlurmUser=${user}
SlurmdUser=${user}
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=${munge_socket}
StateSaveLocation=${dir}/state
SlurmdSpoolDir=${dir}/spool
SlurmctldPidFile=${dir}/run/slurmctld.pid
SlurmdPidFile=${dir}/run/slurmd.pid
SlurmctldLogFile=${dir}/log/slurmctld.log
SlurmdLogFile=${dir}/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# No cgroups: processes are tracked by parentage, tasks are not bound.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
# Listen on 127.0.0.1 only, not on every interface (the default).
CommunicationParameters=NoCtldInAddrAny,NoInAddrAny
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
# A node that went down (e.g. a slow machine missed a ping) comes back by itself.
ReturnToService=2
SlurmdTimeout=120
SlurmctldTimeout=120
# A cancelled task gets SIGTERM, then SIGKILL 5 s later; finished jobs stay visible 10 min.
KillWait=5
MinJobAge=600
MailProg=/bin/true
NodeName=localhost NodeAddr=127.0.0.1 CPUs=${cpus} SocketsPerBoard=${sockets} CoresPerSocket=${cores} ThreadsPerCore=${threads} RealMemory=${memory} State=UNKNOWN
PartitionName=local Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
  cat >"${dir}/env.sh" <<EOF
# Source this file to use the cluster of scripts/slurm-local.sh with sbatch, squeue, scontrol.
export SLURM_CONF='${conf}'
EOF
}

start_cluster() {
  if daemons_alive; then
    die "a cluster already runs in ${dir} (scripts/slurm-local.sh stop first)"
  fi
  for tool in munged mungekey slurmctld slurmd scontrol sinfo; do
    command -v "${tool}" >/dev/null 2>&1 ||
      die "${tool} not found: install Slurm and munge with scripts/install-deps.sh slurm"
  done
  rm -rf "${dir}"
  mkdir -p "${dir}"/{etc,munge,state,spool,log,run}
  # munged refuses a socket that not everyone can reach: every directory above it must be
  # searchable by all (a mktemp -d directory is not).
  local up="${dir}"
  while up="$(dirname "${up}")" && [[ "${up}" != / ]]; do
    [[ "$(stat -c '%A' "${up}")" == *x ]] || [[ "$(stat -c '%A' "${up}")" == *t ]] ||
      die "munged needs ${up} searchable by everyone (chmod o+x ${up}), or another SLURM_LOCAL_DIR"
  done
  # munged wants its key private and its socket's directories searchable by everyone.
  chmod 755 "${dir}" "${dir}/run"
  chmod 700 "${dir}/munge"
  write_config
  export SLURM_CONF="${conf}"

  # munge: a fresh key, readable by this user only (munged refuses anything looser).
  mungekey --create --keyfile="${dir}/munge/munge.key" >/dev/null
  chmod 600 "${dir}/munge/munge.key"
  munged --socket="${munge_socket}" --key-file="${dir}/munge/munge.key" \
    --log-file="${dir}/log/munged.log" --pid-file="${dir}/run/munged.pid" \
    --seed-file="${dir}/munge/munged.seed" ||
    die "munged did not start (${dir}/log/munged.log: $(tail -n 3 "${dir}/log/munged.log" 2>/dev/null))"

  slurmctld -f "${conf}" ||
    die "slurmctld did not start ($(tail -n 5 "${dir}/log/slurmctld.log" 2>/dev/null))"
  slurmd -f "${conf}" -N localhost ||
    die "slurmd did not start ($(tail -n 5 "${dir}/log/slurmd.log" 2>/dev/null))"

  # Ready when the node is idle (it registers with the controller some seconds after starting).
  local waited=0 state=""
  while ((waited < ready_timeout * 2)); do
    state="$(sinfo -h -n localhost -o '%T' 2>/dev/null || true)"
    [[ "${state}" == "idle" ]] && break
    sleep 0.5
    ((waited += 1))
  done
  if [[ "${state}" != "idle" ]]; then
    echo "slurm-local: the node is '${state:-unknown}' after ${ready_timeout} s, not idle" >&2
    tail -n 20 "${dir}/log/slurmctld.log" "${dir}/log/slurmd.log" >&2 2>/dev/null || true
    stop_cluster
    exit 1
  fi
  echo "slurm-local: cluster up in ${dir} (node localhost: $(sinfo -h -n localhost -o '%c CPUs, %m MB'))"
  echo "slurm-local: source ${dir}/env.sh (export SLURM_CONF=${conf}) to use sbatch, squeue, scontrol"
}

# Waits until the condition command fails, for at most ready_timeout seconds; 0 if it did.
wait_while() {
  local waited=0
  while "$@"; do
    ((waited >= ready_timeout * 2)) && return 1
    sleep 0.5
    ((waited += 1))
  done
  return 0
}

kill_pidfile() {
  local file="$1" signal="$2"
  if pid_alive "${file}"; then kill "-${signal}" "$(cat "${file}")" 2>/dev/null || true; fi
}

jobs_left() {
  [[ -n "$(squeue -h -o '%i' 2>/dev/null)" ]]
}

stop_cluster() {
  if [[ ! -d "${dir}" ]]; then
    echo "slurm-local: no cluster in ${dir}"
    return 0
  fi
  export SLURM_CONF="${conf}"
  # Jobs first: slurmstepd (which runs a job) outlives slurmd, so cancel and wait for them.
  if pid_alive "${dir}/run/slurmctld.pid"; then
    local ids=()
    mapfile -t ids < <(squeue -h -o '%i' 2>/dev/null)
    if [[ ${#ids[@]} -gt 0 ]]; then scancel "${ids[@]}" 2>/dev/null || true; fi
    wait_while jobs_left || echo "slurm-local: jobs still listed after ${ready_timeout} s" >&2
  fi
  wait_while steps_alive || echo "slurm-local: job steps still alive after ${ready_timeout} s" >&2
  for daemon in slurmd slurmctld munged; do
    kill_pidfile "${dir}/run/${daemon}.pid" TERM
  done
  if ! wait_while daemons_alive; then
    for daemon in slurmd slurmctld munged; do
      kill_pidfile "${dir}/run/${daemon}.pid" KILL
    done
    sleep 1
  fi
  if daemons_alive; then
    die "daemons of ${dir} still run; see ${dir}/run/*.pid"
  fi
  rm -rf "${dir}"
  echo "slurm-local: stopped; ${dir} removed"
}

status_cluster() {
  if ! daemons_alive; then
    echo "slurm-local: not running (${dir})"
    return 3
  fi
  export SLURM_CONF="${conf}"
  for daemon in munged slurmctld slurmd; do
    if pid_alive "${dir}/run/${daemon}.pid"; then
      echo "${daemon}: running (pid $(cat "${dir}/run/${daemon}.pid"))"
    else
      echo "${daemon}: not running"
    fi
  done
  sinfo
  squeue
}

case "${1:-}" in
  start) start_cluster ;;
  stop) stop_cluster ;;
  status) status_cluster ;;
  *)
    echo "usage: scripts/slurm-local.sh start|stop|status   (SLURM_LOCAL_DIR=${dir})" >&2
    exit 2
    ;;
esac
