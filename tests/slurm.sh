#!/usr/bin/env bash
# A study as a real Slurm job array: installs Slurm and MUNGE from Debian's
# packages when missing, starts a single-node cluster (munged, slurmctld,
# slurmd) in a scratch folder, runs a small study as `sbatch --array=0-2`
# (each task a shard, from SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT),
# merges the shards and compares the files with a local sweep's.
#   tests/slurm.sh            (needs root to install and to run the daemons)
# Skips, with the reason, only where Slurm cannot be installed; a cluster
# that does not come up is a failure. Every wait is bounded.
set -euo pipefail
cd "$(dirname "$0")/.."
root="$PWD"

skip() { echo "slurm test: SKIPPED: $*"; exit 0; }
fail() { echo "slurm test: FAILED: $*" >&2; exit 1; }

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

vigil="$("$root/tests/release-bin.sh")"
work="$(mktemp -d /tmp/vigil-slurm.XXXXXX)"
chmod 755 "$work"
pids=()
cleanup() {
  # The daemons run in the foreground as this script's children: TERM them,
  # wait up to 5 s, then KILL what is left.
  for p in "${pids[@]}"; do [ -n "$p" ] && [ "$p" -gt 1 ] && kill "$p" 2>/dev/null || true; done
  for _ in $(seq 1 50); do
    alive=0
    for p in "${pids[@]}"; do [ -n "$p" ] && [ "$p" -gt 1 ] && kill -0 "$p" 2>/dev/null && alive=1; done
    [ "$alive" = 0 ] && break
    sleep 0.1
  done
  for p in "${pids[@]}"; do [ -n "$p" ] && [ "$p" -gt 1 ] && kill -9 "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

# MUNGE: a fresh key and socket of our own.
mkdir -p "$work/munge"
chmod 700 "$work/munge"
dd if=/dev/urandom bs=1 count=1024 of="$work/munge/munge.key" status=none
chmod 400 "$work/munge/munge.key"
munged --foreground --force --key-file="$work/munge/munge.key" --socket="$work/munge/socket" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" --seed-file="$work/munge/seed" >"$work/munge/foreground.log" 2>&1 &
pids+=("$!")
for _ in $(seq 1 50); do [ -S "$work/munge/socket" ] && break; sleep 0.1; done
[ -S "$work/munge/socket" ] || fail "munged did not start: $(tail -3 "$work/munge/munged.log" 2>/dev/null)"

host="$(hostname -s)"
cpus="$(nproc)"
# Two free ports of our own, so a cluster already on this machine is left alone.
read -r ctld_port slurmd_port < <(python3 -c 'import socket
s=[socket.socket() for _ in range(2)]
[x.bind(("127.0.0.1",0)) for x in s]
print(*[x.getsockname()[1] for x in s])')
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
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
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

slurmctld -D -f "$SLURM_CONF" >"$work/log/slurmctld.out" 2>&1 &
pids+=("$!")
sleep 1
slurmd -D -f "$SLURM_CONF" >"$work/log/slurmd.out" 2>&1 &
pids+=("$!")
state=""
deadline=$((SECONDS + 60))
while [ "$SECONDS" -lt "$deadline" ]; do
  state="$(timeout 5 sinfo -h -o %t 2>/dev/null | head -1 || true)"
  [ "$state" = idle ] && break
  sleep 1
done
[ "$state" = idle ] || fail "the node never came up (state '$state'): $(tail -3 "$work/log/slurmd.log" "$work/log/slurmctld.log" 2>/dev/null)"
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
timeout 300 sbatch --wait --time=5 "$work/sweep.sbatch" >/dev/null || {
  cat "$work"/log/task-*.out 2>/dev/null
  fail "the array job failed (or took more than 5 minutes)"
}
ls -d "$work"/cluster/shard-* >/dev/null
"$vigil" sweep merge "$work"/cluster/shard-* --out "$work/merged" --quiet
"$vigil" sweep "$work/study.toml" --out "$work/local" --quiet
for f in runs.csv aggregate.csv study.json plot.svg; do
  cmp -s "$work/merged/$f" "$work/local/$f" || fail "$f of the merged array job differs from the local sweep's"
done
tasks="$(ls -d "$work"/cluster/shard-* | wc -l)"
echo "slurm test: passed: $tasks array tasks merged into the local sweep's files, byte for byte"
