#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for the farm example and its test
# (docs/farm.md). Needs root and Debian's slurm-wlm and munge packages.
#
#   tools/slurm_local.sh up DIR     # start munged, slurmctld and slurmd; print SLURM_CONF
#   tools/slurm_local.sh down DIR   # stop the daemons `up DIR` started
#
# Everything lives under DIR: the configuration, a fresh munge key, sockets, state, spool,
# logs and pid files. Nothing under /etc is read or changed, and the ports are free ones
# from 16817 up, so a cluster already on this machine is left alone. Point Slurm's
# commands at the cluster with `export SLURM_CONF=DIR/slurm.conf`.
set -euo pipefail

usage() {
    echo "usage: $0 up DIR | down DIR" >&2
    exit 2
}
[ $# -eq 2 ] || usage
cmd=$1
dir=$2

# Whether the process in pid file $1 is one started for this DIR: its command line names
# DIR, so a pid the system has since given to another process is never signalled.
ours() {
    local pid
    pid=$(cat "$1" 2>/dev/null) || return 1
    [ -n "$pid" ] && [ -r "/proc/$pid/cmdline" ] && tr '\0' ' ' <"/proc/$pid/cmdline" | grep -qF -- "$dir"
}

down() {
    local name pidfile pid
    for name in slurmd slurmctld munged; do
        pidfile=$dir/run/$name.pid
        if ours "$pidfile"; then
            pid=$(cat "$pidfile")
            kill "$pid" 2>/dev/null || true
            for _ in $(seq 50); do
                kill -0 "$pid" 2>/dev/null || break
                sleep 0.2
            done
            if kill -0 "$pid" 2>/dev/null; then
                echo "$name (pid $pid) did not stop; killing it" >&2
                kill -9 "$pid" 2>/dev/null || true
            fi
        fi
        rm -f "$pidfile"
    done
}

need() {
    if ! command -v "$1" >/dev/null; then
        echo "$0: error: \`$1\` is not installed. On Debian or Ubuntu, as root:" >&2
        echo "    apt-get install -y slurm-wlm munge" >&2
        exit 1
    fi
}

port_free() {
    ! ss -Htln "sport = :$1" 2>/dev/null | grep -q .
}

up() {
    need munged
    need mungekey
    need slurmctld
    need slurmd
    need sinfo
    if [ "$(id -u)" -ne 0 ]; then
        echo "$0: error: slurmd starts jobs as their users, so it runs as root; run this as root" >&2
        exit 1
    fi
    mkdir -p "$dir"
    dir=$(realpath "$dir")
    # munged wants its socket's folders open to all and its key private.
    chmod 755 "$dir"
    local up=$dir
    while up=$(dirname "$up") && [ "$up" != / ]; do
        if [ "$(( $(stat -c '%a' "$up") % 2 ))" -eq 0 ]; then
            echo "$0: error: munged needs every folder above its socket open to all, and \`$up\` is not (chmod o+x it, or use another DIR)" >&2
            exit 1
        fi
    done
    mkdir -p "$dir/run" "$dir/key" "$dir/state" "$dir/spool" "$dir/log"
    chmod 755 "$dir/run"
    chmod 700 "$dir/key"
    [ -f "$dir/key/munge.key" ] || mungekey --create --keyfile="$dir/key/munge.key"
    local port=16817
    while ! port_free "$port" || ! port_free $((port + 1)); do
        port=$((port + 2))
        [ "$port" -lt 17817 ] || { echo "$0: error: no free port pair in 16817-17816" >&2; exit 1; }
    done
    local host cpus
    host=$(hostname -s)
    cpus=$(nproc)
    cat >"$dir/slurm.conf" <<CONF
# A one-node cluster written by tools/slurm_local.sh.
ClusterName=streak-local
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$dir/run/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
# No cgroups, accounting or MPI: a container has none to offer, and the example needs none.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
    trap 'echo "$0: the daemons did not come up; their logs are in $dir/log" >&2; down' ERR
    munged --socket="$dir/run/munge.socket" --key-file="$dir/key/munge.key" \
        --pid-file="$dir/run/munged.pid" --log-file="$dir/log/munged.log" \
        --seed-file="$dir/key/munged.seed"
    slurmctld -f "$dir/slurm.conf"
    slurmd -f "$dir/slurm.conf"
    export SLURM_CONF=$dir/slurm.conf
    local state=""
    for _ in $(seq 60); do
        state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
        [ "$state" = idle ] && break
        sleep 0.5
    done
    if [ "$state" != idle ]; then
        echo "$0: error: the node is \`${state:-unreachable}\` after 30 s, not idle" >&2
        tail -n 5 "$dir/log/slurmctld.log" "$dir/log/slurmd.log" >&2 || true
        down
        exit 1
    fi
    trap - ERR
    echo "export SLURM_CONF=$dir/slurm.conf"
}

case $cmd in
up) up ;;
down)
    dir=$(realpath "$dir")
    down
    ;;
*) usage ;;
esac
