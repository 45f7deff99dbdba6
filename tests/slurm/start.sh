#!/usr/bin/env bash
# Starts a single-node Slurm cluster on this machine: munge, slurmctld and
# slurmd on localhost, with one node of 32 CPUs (oversubscribed, see
# below). Needs root and Debian's slurm-wlm and munge (installed by .ci/run). Idempotent:
# a cluster that already answers is left as it is. Prints why it cannot
# start, and exits non-zero, when it cannot.
set -euo pipefail

if sinfo --noheader >/dev/null 2>&1 && [ "$(sinfo --noheader -o %T | head -n1)" = "idle" ]; then
  exit 0
fi
for tool in munged slurmctld slurmd sbatch; do
  command -v "$tool" >/dev/null || { echo "slurm: $tool not found: install slurm-wlm and munge (.ci/run does)"; exit 1; }
done
[ "$(id -u)" = 0 ] || { echo "slurm: starting the daemons needs root"; exit 1; }

node="$(hostname -s)"
# The node claims 16 shards' worth of CPUs (the README's array: 16 tasks of
# --cpus-per-task=2) whatever the machine has, so the whole array starts at
# once instead of one task at a time; config_overrides lets slurmd accept
# more CPUs than it finds. The shards are small; the time saved is Slurm's
# per-task scheduling, not computation.
cpus=32
memory_mb="$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 512 ))"
mkdir -p /etc/slurm /var/lib/slurm/slurmd /var/lib/slurm/slurmctld /var/log/slurm /run/munge /var/lib/munge /var/log/munge
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=itersteer
SlurmctldHost=${node}(127.0.0.1)
SlurmUser=root
SlurmdParameters=config_overrides
SlurmdUser=root
AuthType=auth/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmdSpoolDir=/var/lib/slurm/slurmd
StateSaveLocation=/var/lib/slurm/slurmctld
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
NodeName=${node} NodeAddr=127.0.0.1 CPUs=${cpus} RealMemory=${memory_mb} State=UNKNOWN
PartitionName=local Nodes=${node} Default=YES MaxTime=INFINITE State=UP
CONF

if [ ! -s /etc/munge/munge.key ]; then
  mkdir -p /etc/munge
  dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
fi
chown -R munge:munge /etc/munge /run/munge /var/lib/munge /var/log/munge 2>/dev/null || true
chmod 0400 /etc/munge/munge.key
pgrep -x munged >/dev/null || su -s /bin/sh munge -c munged 2>/dev/null || munged --force
pgrep -x slurmctld >/dev/null || slurmctld
pgrep -x slurmd >/dev/null || slurmd

for _ in $(seq 1 60); do
  state="$(sinfo --noheader -o %T 2>/dev/null | head -n1 || true)"
  if [ "$state" = "idle" ]; then
    exit 0
  fi
  sleep 0.5
done
echo "slurm: the node did not come up idle within 30 s (state: ${state:-none})"
tail -n 5 /var/log/slurm/slurmctld.log /var/log/slurm/slurmd.log 2>/dev/null || true
exit 1
