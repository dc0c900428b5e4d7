#!/usr/bin/env bash
# A study as a real Slurm job array: installs Slurm and MUNGE from Debian's
# packages when missing, starts a single-node cluster (munged, slurmctld,
# slurmd) in a scratch folder, runs a small study as `sbatch --array=0-2`
# (each task a shard, from SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT),
# merges the shards and compares the files with a local sweep's.
#   tests/slurm.sh            (needs root to install and to run the daemons)
# Skips, with the reason, only where Slurm cannot be installed or started.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"

skip() { echo "slurm test: SKIPPED: $*"; exit 0; }

if ! command -v sbatch >/dev/null || ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  if [ "$(id -u)" != 0 ] || ! command -v apt-get >/dev/null; then
    skip "Slurm is not installed and this user cannot install Debian's slurm-wlm and munge"
  fi
  echo "slurm test: installing slurm-wlm and munge from Debian's packages"
  export DEBIAN_FRONTEND=noninteractive
  (apt-get update -qq && apt-get install -y -qq slurm-wlm munge >/dev/null) \
    || skip "apt-get could not install slurm-wlm and munge"
fi
[ "$(id -u)" = 0 ] || skip "the single-node cluster's daemons run as root here"

cargo build --release -q
vigil="$root/target/release/vigil"
work="$(mktemp -d /tmp/vigil-slurm.XXXXXX)"
chmod 755 "$work"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

# MUNGE: a fresh key and socket of our own.
mkdir -p "$work/munge"
chmod 700 "$work/munge"
dd if=/dev/urandom bs=1 count=1024 of="$work/munge/munge.key" status=none
chmod 400 "$work/munge/munge.key"
munged --force --key-file="$work/munge/munge.key" --socket="$work/munge/socket" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" --seed-file="$work/munge/seed" \
  || skip "munged would not start"
pids+=("$(cat "$work/munge/munged.pid")")

host="$(hostname -s)"
cpus="$(nproc)"
mkdir -p "$work/state" "$work/spool" "$work/log"
cat > "$work/slurm.conf" <<CONF
ClusterName=vigil-test
SlurmctldHost=$host
AuthType=auth/munge
AuthInfo=socket=$work/munge/socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$work/slurm.conf"

slurmctld -f "$SLURM_CONF" || skip "slurmctld would not start: $(tail -3 "$work/log/slurmctld.log" 2>/dev/null)"
sleep 1
pids+=("$(cat "$work/slurmctld.pid" 2>/dev/null || echo 0)")
slurmd -f "$SLURM_CONF" || skip "slurmd would not start: $(tail -3 "$work/log/slurmd.log" 2>/dev/null)"
sleep 1
pids+=("$(cat "$work/slurmd.pid" 2>/dev/null || echo 0)")
for _ in $(seq 1 60); do
  state="$(sinfo -h -o %t 2>/dev/null | head -1 || true)"
  [ "$state" = idle ] && break
  sleep 1
done
[ "$state" = idle ] || skip "the node never came up (state '$state'): $(tail -3 "$work/log/slurmd.log")"
echo "slurm test: single-node cluster up ($host, $cpus CPUs)"

# A small study: 3 agent counts × 3 seeds of the naive ring, 15 s.
cat > "$work/study.toml" <<TOML
base = "$root/worlds/ring-naive.toml"
seeds = 3
[[axis]]
key = "world.duration"
values = [15.0]
[[axis]]
key = "world.settle_time"
values = [5.0]
[[axis]]
key = "formation.agents"
values = [3, 4, 6]
[[figure]]
x = "formation.agents"
y = "coverage_settled"
TOML

# The array job: the README's script, three tasks.
cat > "$work/sweep.sbatch" <<SBATCH
#!/bin/bash
#SBATCH --job-name=vigil-sweep
#SBATCH --array=0-2
#SBATCH --cpus-per-task=1
#SBATCH --output=$work/log/task-%a.out
"$vigil" sweep "$work/study.toml" --out "$work/cluster" --jobs 1 --quiet
SBATCH
sbatch --wait "$work/sweep.sbatch" >/dev/null || {
  cat "$work"/log/task-*.out 2>/dev/null
  echo "slurm test: FAILED: the array job failed" >&2
  exit 1
}
ls -d "$work"/cluster/shard-* >/dev/null
"$vigil" sweep merge "$work"/cluster/shard-* --out "$work/merged" --quiet
"$vigil" sweep "$work/study.toml" --out "$work/local" --quiet
for f in runs.csv aggregate.csv study.json plot.svg; do
  if ! cmp -s "$work/merged/$f" "$work/local/$f"; then
    echo "slurm test: FAILED: $f of the merged array job differs from the local sweep's" >&2
    exit 1
  fi
done
tasks="$(ls -d "$work"/cluster/shard-* | wc -l)"
echo "slurm test: passed: $tasks array tasks merged into the local sweep's files, byte for byte"
