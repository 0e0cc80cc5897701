#!/usr/bin/env bash
# A single-node Slurm in a scratch folder, for the tests that submit jobs: no systemd, no files
# outside the folder, every daemon stopped by the PID it wrote.
#   slurm.sh start D   starts munged, slurmctld and slurmd under D; returns once the node is idle
#   slurm.sh stop D    cancels every job, then stops the daemons by their PIDs
#   slurm.sh env D     prints the variables a Slurm client needs (SLURM_CONF=...)
# Needs Debian's slurmctld, slurmd, slurm-client and munge (scripts/quickstart.sh installs them).
set -euo pipefail

action=${1:-}
dir=${2:-}
if [[ -z $action || -z $dir ]]; then
  echo "usage: $0 start|stop|env DIR" >&2
  exit 2
fi
dir=$(realpath -m "$dir")
conf=$dir/slurm.conf
export SLURM_CONF=$conf

# Waits up to $1 seconds for the command after it to succeed.
wait_until() {
  local seconds=$1
  shift
  local deadline=$((SECONDS + seconds))
  until "$@" >/dev/null 2>&1; do
    if ((SECONDS >= deadline)); then return 1; fi
    sleep 0.2
  done
}

node_idle() { [[ $(sinfo -h -n localhost -o %T 2>/dev/null) == idle ]]; }
controller_up() { scontrol ping 2>/dev/null | grep -q UP; }
no_jobs() { [[ -z $(squeue -h 2>/dev/null) ]]; }

# Stops the daemon whose pid file is $1 if it is running and is $2; waits for it to end.
stop_daemon() {
  local pid_file=$1 name=$2 pid
  [[ -f $pid_file ]] || return 0
  pid=$(cat "$pid_file")
  if [[ -n $pid && -r /proc/$pid/comm && $(cat "/proc/$pid/comm") == "$name" ]]; then
    kill -TERM "$pid"
    wait_until 20 bash -c "! [[ -r /proc/$pid/comm && \$(cat /proc/$pid/comm) == $name ]]" || kill -KILL "$pid"
  fi
  rm -f "$pid_file"
}

fail() {
  echo "slurm.sh: $1; logs in $dir/log" >&2
  for log in "$dir"/log/*.log; do
    [[ -f $log ]] && { echo "--- $log" >&2; tail -n 20 "$log" >&2; }
  done
  exit 1
}

case $action in
  env)
    echo "SLURM_CONF=$conf"
    ;;
  start)
    for tool in munged mungekey slurmctld slurmd sbatch; do
      command -v "$tool" >/dev/null || fail "$tool is missing: install slurmctld slurmd slurm-client munge"
    done
    # munged refuses a socket in a folder that others cannot traverse.
    mkdir -p "$dir"
    chmod 755 "$dir"
    mkdir -p "$dir/state" "$dir/spool" "$dir/log" "$dir/munge"
    chmod 700 "$dir/munge"
    [[ -f $dir/munge/munge.key ]] || mungekey --create --keyfile="$dir/munge/munge.key"
    chmod 400 "$dir/munge/munge.key"
    munged --key-file="$dir/munge/munge.key" --socket="$dir/munge.socket" --pid-file="$dir/munged.pid" \
      --log-file="$dir/log/munged.log" --seed-file="$dir/munge/munge.seed"
    wait_until 10 bash -c "munge -n -S '$dir/munge.socket' | unmunge -S '$dir/munge.socket'" ||
      fail "munged did not answer"

    # The node as slurmd sees this machine: CPUs, boards, sockets, cores, threads, memory.
    node=$(slurmd -C | head -n 1 | sed -e 's/^NodeName=[^ ]* //' -e 's/ UpTime=.*//')
    cat >"$conf" <<CONF
ClusterName=ci
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge.socket,cred_expire=10
SlurmctldPort=6817
SlurmdPort=6818
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SwitchType=switch/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0,sched_interval=2,bf_interval=1
DependencyParameters=kill_invalid_depend
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
ReturnToService=2
SlurmdTimeout=300
InactiveLimit=0
KillWait=5
MinJobAge=300
NodeName=localhost NodeAddr=127.0.0.1 $node State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
    slurmctld -f "$conf"
    wait_until 30 controller_up || fail "slurmctld did not come up"
    slurmd -f "$conf" -N localhost
    wait_until 30 node_idle || fail "the node did not become idle"
    echo "slurm.sh: Slurm is up in $dir (SLURM_CONF=$conf)"
    ;;
  stop)
    # Jobs outlive slurmd: cancel them first, so that none is left running.
    if [[ -f $conf ]] && controller_up; then
      scancel --full --user=root 2>/dev/null || true
      wait_until 30 no_jobs || echo "slurm.sh: jobs still listed after 30 s; stopping anyway" >&2
    fi
    stop_daemon "$dir/slurmd.pid" slurmd
    stop_daemon "$dir/slurmctld.pid" slurmctld
    stop_daemon "$dir/munged.pid" munged
    echo "slurm.sh: Slurm in $dir stopped"
    ;;
  *)
    echo "usage: $0 start|stop|env DIR" >&2
    exit 2
    ;;
esac
