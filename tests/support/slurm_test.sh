#!/usr/bin/env bash
# A campaign through a real single-node Slurm (issue 23, docs/campaigns.md "On a cluster"): munged,
# slurmctld and slurmd (Debian's slurm-wlm, munge) started here as root with a generated slurm.conf
# and munge key in a temporary directory, their own ports and socket (nothing of /etc is used or
# touched); `rotorlab campaign --slurm` submits its runs as a job array of 3 tasks, which run with
# this build's binary, and gathers runs.csv and summary.json byte-identical to the same campaign
# run locally. Everything started is stopped at the end.
# Usage: slurm_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$(cd "$2" && pwd)
rotorlab=$build/bin/rotorlab
work=$(mktemp -d /tmp/rotorlab-slurm.XXXXXX)
source "$src/tests/support/fail.sh"
for tool in munged slurmctld slurmd sbatch sinfo; do
  command -v "$tool" > /dev/null || fail "$tool is not installed (scripts/install-deps.sh installs slurm-wlm and munge)"
done
[ "$(id -u)" -eq 0 ] || fail "a single-node Slurm with SlurmUser=root needs root"

cleanup() {
  for pid_file in "$work/slurmd.pid" "$work/slurmctld.pid" "$work/munge/munged.pid"; do
    [ -s "$pid_file" ] && kill "$(cat "$pid_file")" 2> /dev/null || true
  done
  sleep 1
  for pid_file in "$work/slurmd.pid" "$work/slurmctld.pid" "$work/munge/munged.pid"; do
    [ -s "$pid_file" ] && kill -9 "$(cat "$pid_file")" 2> /dev/null || true
  done
  rm -rf "$work"
}
trap cleanup EXIT

mkdir -p "$work/munge" "$work/state" "$work/spool" "$work/log"
chmod 700 "$work/munge"
head -c 1024 /dev/urandom > "$work/munge/munge.key"
chmod 400 "$work/munge/munge.key"
munged --key-file="$work/munge/munge.key" --socket="$work/munge/munge.socket" --pid-file="$work/munge/munged.pid" \
  --log-file="$work/munge/munged.log" --seed-file="$work/munge/munged.seed" -f || fail "munged did not start"

# Two free TCP ports for slurmctld and slurmd.
read -r ctld_port slurmd_port < <(python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')
node=$(hostname)
cat > "$work/slurm.conf" << EOF
ClusterName=rotorlab-test
SlurmctldHost=$node
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/munge.socket
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
ReturnToService=2
MpiDefault=none
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
NodeName=$node CPUs=$(nproc) State=UNKNOWN
PartitionName=rotorlab Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$work/slurm.conf
slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start"
for _ in $(seq 60); do
  [ "$(sinfo -h -o %t 2> /dev/null)" = idle ] && break
  sleep 0.5
done
[ "$(sinfo -h -o %t)" = idle ] || { tail -20 "$work/log/slurmctld.log" "$work/log/slurmd.log"; fail "the node did not become idle"; }
echo "Slurm up: node $node, controller port $ctld_port, $(sinfo --version)"

sed -e "s|^scenario = .*|scenario = \"$src/experiments/campaigns/lqg_step.toml\"|" -e "s/^runs = .*/runs = 6/" \
  "$src/experiments/campaigns/lqg_robust.toml" > "$work/spec.toml"
"$rotorlab" campaign "$work/spec.toml" --out "$work/slurm-run" --slurm --workers 3 --no-plots 2> "$work/slurm-run.err" \
  || { cat "$work/slurm-run.err"; tail -20 "$work/log/slurmctld.log"; fail "the campaign through Slurm"; }
for k in 0 1 2; do
  [ -e "$work/slurm-run/slurm/task-$k.out" ] || fail "no output file of array task $k: the runs did not go through the job array"
done
grep -q "#SBATCH --array=0-2" "$work/slurm-run/slurm/campaign.sbatch" || fail "the job script is not an array of 3"
"$rotorlab" campaign "$work/spec.toml" --out "$work/local-run" --workers 2 --no-plots -q || fail "the same campaign locally"
cmp "$work/slurm-run/runs.csv" "$work/local-run/runs.csv" || fail "runs.csv differs between Slurm and local"
cmp "$work/slurm-run/summary.json" "$work/local-run/summary.json" || fail "summary.json differs between Slurm and local"
echo "PASS: 6 runs as a Slurm job array of 3 tasks; runs.csv and summary.json identical to the local campaign"
