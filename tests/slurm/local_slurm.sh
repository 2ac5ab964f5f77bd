#!/usr/bin/env bash
# A single-node Slurm for the tests, every file of it in one folder:
#   local_slurm.sh start DIR [WATCH_PID]   munged, slurmctld and slurmd; DIR/env to source
#   local_slurm.sh stop DIR                stops them by their pid files
# With WATCH_PID, a watchdog stops the cluster once that process is gone (a test killed by
# its timeout leaves no daemons behind). Needs root, Debian's slurm-wlm and munge.
set -euo pipefail

cmd=${1:?usage: local_slurm.sh start|stop DIR [WATCH_PID]}
dir=$(realpath -m "${2:?usage: local_slurm.sh start|stop DIR [WATCH_PID]}")

stop() {
  # the jobs first, while the controller can still end them
  if [ -f "$dir/slurm.conf" ] && [ -f "$dir/run/slurmctld.pid" ]; then
    SLURM_CONF="$dir/slurm.conf" timeout 10 scancel --user="$(id -un)" 2>/dev/null || true
  fi
  # slurmd first, then the controller, then munge; each by its pid file
  for name in slurmd slurmctld munged; do
    local pidfile="$dir/run/$name.pid"
    [ -f "$pidfile" ] || continue
    local pid
    pid=$(cat "$pidfile" 2>/dev/null || true)
    if [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null; then
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
    fi
    rm -f "$pidfile"
  done
  # job steps that outlived slurmd: theirs is this cluster's slurm.conf
  local proc
  for proc in /proc/[0-9]*; do
    [ "$(cat "$proc/comm" 2>/dev/null)" = slurmstepd ] || continue
    if tr '\0' '\n' <"$proc/environ" 2>/dev/null | grep -qx "SLURM_CONF=$dir/slurm.conf"; then
      kill -9 "${proc#/proc/}" 2>/dev/null || true
    fi
  done
  # the watchdog, if any
  if [ -f "$dir/run/watchdog.pid" ]; then
    kill "$(cat "$dir/run/watchdog.pid")" 2>/dev/null || true
    rm -f "$dir/run/watchdog.pid"
  fi
}

# a TCP port nothing listens on, drawn from 20000-59999
free_port() {
  local port
  while :; do
    port=$((20000 + (RANDOM * 32768 + RANDOM) % 40000))
    (echo >"/dev/tcp/127.0.0.1/$port") 2>/dev/null || { echo "$port"; return; }
  done
}

if [ "$cmd" = stop ]; then
  stop
  exit 0
fi
[ "$cmd" = start ] || { echo "local_slurm.sh: unknown command '$cmd'" >&2; exit 2; }
for tool in munged slurmctld slurmd sbatch; do
  command -v "$tool" >/dev/null || { echo "local_slurm.sh: $tool is not installed (tools/install_deps.sh brings it)" >&2; exit 1; }
done

if [ -f "$dir/run/slurmctld.pid" ] && kill -0 "$(cat "$dir/run/slurmctld.pid")" 2>/dev/null; then
  echo "local_slurm.sh: a cluster already runs in $dir (stop it first)" >&2
  exit 1
fi
mkdir -p "$dir"/{munge,run,log,state,spool}
chmod 700 "$dir/munge"
host=$(hostname -s)
cpus=$(nproc)

# munge: its own key, socket, pid, log and seed files
dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$dir/munge/munge.key"
munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
  --pid-file="$dir/run/munged.pid" --log-file="$dir/log/munged.log" \
  --seed-file="$dir/munge/munged.seed"

ctld_port=$(free_port)
slurmd_port=$(free_port)
while [ "$slurmd_port" = "$ctld_port" ]; do slurmd_port=$(free_port); done
cat >"$dir/slurm.conf" <<CONF
ClusterName=mechsearch-test
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
ReturnToService=2
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldTimeout=30
SlurmdTimeout=30
MinJobAge=600
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

export SLURM_CONF="$dir/slurm.conf"
echo "export SLURM_CONF=$dir/slurm.conf" >"$dir/env"
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"

# the node is up when sinfo says it is idle
for _ in $(seq 100); do
  state=$(sinfo -h -N -o '%T' 2>/dev/null | head -1 || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
if [ "$state" != idle ]; then
  echo "local_slurm.sh: the node did not come up (state '$state'); logs in $dir/log" >&2
  stop
  exit 1
fi

if [ -n "${3:-}" ]; then
  # the watchdog: stop the cluster once the watched process is gone
  setsid bash -c "while kill -0 $3 2>/dev/null; do sleep 1; done; '$0' stop '$dir'" \
    </dev/null >/dev/null 2>&1 &
  echo $! >"$dir/run/watchdog.pid"
fi
echo "local_slurm.sh: up on $host ($cpus CPUs), SLURM_CONF=$SLURM_CONF"
