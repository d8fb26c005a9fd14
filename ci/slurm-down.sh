#!/usr/bin/env bash
# Stop the single-node SLURM that ci/slurm-up.sh started with the same state directory and
# remove its state and its slurm.conf. munged is stopped only if slurm-up started it.
set -uo pipefail

D="${1:-${SLURM_STATE_DIR:-/tmp/dualspin-slurm}}"
CONF=/etc/slurm/slurm.conf
MARK="# written by dualspin ci/slurm-up.sh; state in"

stop_pidfile() {
    local pidfile="$1" pid
    [ -f "$pidfile" ] || return 0
    pid="$(cat "$pidfile")"
    if kill "$pid" 2>/dev/null; then
        for _ in $(seq 50); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.1
        done
        kill -9 "$pid" 2>/dev/null || true
    fi
    rm -f "$pidfile"
}

if [ -f "$CONF" ] && grep -qF "$MARK $D" "$CONF"; then
    scancel --user=root 2>/dev/null || true
fi
stop_pidfile "$D/slurmd.pid"
stop_pidfile "$D/slurmctld.pid"
if [ -f "$D/munged.started" ]; then
    stop_pidfile /run/munge/munged.pid
fi
if [ -f "$CONF" ] && grep -qF "$MARK $D" "$CONF"; then
    rm -f "$CONF"
fi
rm -rf "$D"
echo "slurm-down: stopped (state in $D removed)"
