#!/usr/bin/env bash
# A single-node Slurm cluster on localhost inside a temporary folder, for tests.
#   slurm_cluster.sh start DIR   -> starts munged, slurmctld, slurmd; waits until the node is idle;
#                                   prints SLURM_CONF=DIR/slurm.conf
#   slurm_cluster.sh stop DIR    -> stops the daemons by PID
# Needs Debian's slurm-wlm and munge (scripts/setup installs them) and root (SlurmUser=root).
set -euo pipefail
command="$1"
dir="$(mkdir -p "$2" && cd "$2" && pwd)"

stop() {
  # Our own PID records (the daemons' pid files vanish when they exit).
  local pids=()
  for name in slurmd slurmctld munged; do
    [[ -f "$dir/run-$name.pid" ]] && pids+=("$(cat "$dir/run-$name.pid")")
  done
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  rm -f "$dir"/run-*.pid
}

if [[ "$command" == stop ]]; then
  stop
  exit 0
fi
[[ "$command" == start ]] || { echo "usage: $0 start|stop DIR" >&2; exit 2; }
for tool in munged mungekey slurmctld slurmd sbatch sinfo; do
  command -v "$tool" >/dev/null || { echo "missing $tool (apt-get install slurm-wlm munge)" >&2; exit 3; }
done

mkdir -p "$dir/munge" "$dir/state" "$dir/spool" "$dir/log"
chmod 755 "$dir/munge"
[[ -f "$dir/munge.key" ]] || mungekey -c -k "$dir/munge.key" >/dev/null 2>&1
chmod 600 "$dir/munge.key"
munged --key-file "$dir/munge.key" --socket "$dir/munge/munge.socket" \
  --pid-file "$dir/munged.pid" --log-file "$dir/log/munged.log" --seed-file "$dir/munge.seed" \
  --force
cp "$dir/munged.pid" "$dir/run-munged.pid"

# Free ports for the controller and the node daemon.
port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])' 2>/dev/null || echo $((20000 + RANDOM % 20000)); }
ctld_port="$(port)"
node_port="$(port)"
node_line="$(slurmd -C | head -1 | sed -E 's/^NodeName=[^ ]+/NodeName=localhost/')"
cat > "$dir/slurm.conf" <<CONF
ClusterName=eta-test
SlurmctldHost=localhost
SlurmctldPort=$ctld_port
SlurmdPort=$node_port
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
ReturnToService=2
MailProg=/bin/true
SchedulerParameters=bf_interval=1,sched_min_interval=0
$node_line State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$dir/slurm.conf"
slurmctld -D -f "$SLURM_CONF" > "$dir/log/slurmctld.out" 2>&1 &
echo $! > "$dir/run-slurmctld.pid"
slurmd -D -N localhost -f "$SLURM_CONF" > "$dir/log/slurmd.out" 2>&1 &
echo $! > "$dir/run-slurmd.pid"
for _ in $(seq 100); do
  if sinfo -h -N -o '%t' 2>/dev/null | grep -q '^idle'; then
    echo "SLURM_CONF=$SLURM_CONF"
    exit 0
  fi
  sleep 0.2
done
echo "slurm did not come up; logs in $dir/log" >&2
stop
exit 4
