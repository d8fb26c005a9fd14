#!/usr/bin/env bash
# Bring up a single-node SLURM (Debian's slurm-wlm and munge) on this host, as root, without
# systemd. All state lives under one directory: the first argument, else $SLURM_STATE_DIR,
# else /tmp/dualspin-slurm. Idempotent: packages already installed and a cluster already up
# are left alone. ci/slurm-down.sh with the same directory stops it and removes the state.
set -euo pipefail

D="${1:-${SLURM_STATE_DIR:-/tmp/dualspin-slurm}}"
CONF=/etc/slurm/slurm.conf
MARK="# written by dualspin ci/slurm-up.sh; state in"
WAIT_S="${SLURM_UP_WAIT_S:-60}"

die() { echo "slurm-up: $*" >&2; exit 1; }

[ "$(id -u)" -eq 0 ] || die "must run as root (slurmctld, slurmd and munged are started here)"

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq slurm-wlm munge >/dev/null
fi

host="$(hostname)"
getent hosts "$host" >/dev/null || die "hostname $host does not resolve (add it to /etc/hosts)"

if [ -f "$CONF" ] && ! grep -qF "$MARK" "$CONF"; then
    die "$CONF exists and was not written by this script; not overwriting it"
fi

if [ -f "$CONF" ] && sinfo -h >/dev/null 2>&1; then
    grep -qF "$MARK $D" "$CONF" || die "a cluster is up with other state ($(head -1 "$CONF")); stop it first"
    echo "slurm-up: already up (state in $D)"
    exit 0
fi

mkdir -p "$D"/{state,spool,log}

# munge: the key comes from the package's postinst; start munged unless one already answers.
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge
    runuser -u munge -- /usr/sbin/munged
    touch "$D/munged.started"
    for _ in $(seq 50); do
        munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break
        sleep 0.1
    done
    munge -n | unmunge >/dev/null || die "munged does not answer"
fi

cpus="$(nproc)"
mem_mb="$(free -m | awk '/^Mem:/ {print int($2 * 0.9)}')"
cat >"$CONF" <<CONF
$MARK $D
ClusterName=local
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool
SlurmctldPidFile=$D/slurmctld.pid
SlurmdPidFile=$D/slurmd.pid
SlurmctldLogFile=$D/log/slurmctld.log
SlurmdLogFile=$D/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=1000
ReturnToService=2
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$D/log/jobcomp.txt
MinJobAge=300
NodeName=$host CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF

# Both daemonise and write their pid files under $D.
slurmctld -f "$CONF"
slurmd -f "$CONF"

for _ in $(seq "$((WAIT_S * 2))"); do
    if sinfo -h -o '%T' 2>/dev/null | grep -qx idle; then
        echo "slurm-up: node $host idle, $cpus CPUs, ${mem_mb} MB (state in $D)"
        exit 0
    fi
    sleep 0.5
done
tail -n 20 "$D/log/slurmctld.log" "$D/log/slurmd.log" >&2 || true
die "node $host not idle after ${WAIT_S} s"
