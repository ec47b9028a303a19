#!/usr/bin/env bash
# The Slurm path, for real: starts a single-node Slurm on this machine
# (munged, slurmctld and slurmd on localhost, 2 CPUs, no cgroups, all state in
# a temporary folder), submits the job array that `recoil sweep --emit-slurm`
# writes for a tiny sweep (2 jobs, 3 epochs), waits for it, and checks that
# `recoil report` on its result equals the report of the same sweep run
# locally. Stops every daemon it started, whatever happens.
#   tools/slurm-test.sh RECOIL_BINARY [SOURCE_DIR]
# Needs root (slurmd starts jobs as their user) and Debian's slurm-wlm and
# munge, which tools/bootstrap.sh installs.
set -euo pipefail
recoil=$(realpath "$1")
source_dir=$(realpath "${2:-$(dirname "$0")/..}")
for tool in munged munge slurmctld slurmd sbatch squeue sinfo scontrol; do
  command -v "$tool" > /dev/null || { echo "slurm-test: no $tool: run tools/bootstrap.sh (slurm-wlm, munge)"; exit 1; }
done
[ "$(id -u)" -eq 0 ] || { echo "slurm-test: needs root (slurmd runs each job as its user)"; exit 1; }

dir=$(mktemp -d /tmp/recoil-slurm.XXXXXX)
chmod 755 "$dir"
pids=()
stop_daemons() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 1 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
  done
}
show_logs() { for f in "$dir"/*.log "$dir"/slurm/tiny/slurm-*.out; do [ -e "$f" ] && { echo "== $f"; tail -20 "$f"; }; done; }
trap 'status=$?; stop_daemons; [ $status -eq 0 ] || show_logs; rm -rf "$dir"' EXIT

free_port() {  # a port nothing listens on, from $1 up
  local p=$1
  while (exec 3<> "/dev/tcp/127.0.0.1/$p") 2> /dev/null; do p=$((p + 1)); done
  echo "$p"
}
host=$(hostname -s)
ctld_port=$(free_port $((20000 + $$ % 20000)))
slurmd_port=$(free_port $((ctld_port + 1)))

# munge: a key of our own, its socket in our folder.
mkdir -m 700 "$dir/munge"
head -c 1024 /dev/urandom > "$dir/munge/munge.key"
chmod 400 "$dir/munge/munge.key"
socket=$dir/munge/munge.socket
munged --foreground --force --socket="$socket" --key-file="$dir/munge/munge.key" --pid-file="$dir/munge/munged.pid" \
  --seed-file="$dir/munge/munged.seed" > "$dir/munged.log" 2>&1 &
pids+=($!)
for _ in $(seq 1 50); do [ -S "$socket" ] && break; sleep 0.1; done
munge -S "$socket" -n | unmunge -S "$socket" > /dev/null || { echo "slurm-test: munge does not work"; exit 1; }

mkdir -p "$dir/state" "$dir/spool"
export SLURM_CONF=$dir/slurm.conf
cat > "$SLURM_CONF" <<CONF
ClusterName=recoiltest
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
KillWait=10
NodeName=$host NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -D -i > "$dir/slurmctld.out.log" 2>&1 &
pids+=($!)
slurmd -D -N "$host" > "$dir/slurmd.out.log" 2>&1 &
pids+=($!)
for _ in $(seq 1 300); do [ "$(sinfo -h -o %t 2> /dev/null)" = idle ] && break; sleep 0.2; done
[ "$(sinfo -h -o %t)" = idle ] || { echo "slurm-test: the node did not come up: $(sinfo 2>&1)"; exit 1; }
echo "slurm-test: single-node Slurm up ($host, ports $ctld_port/$slurmd_port)"

# The tiny sweep: 2 seeds of a 3-epoch training, evaluated on 2 episodes.
cat > "$dir/tiny.toml" <<TOML
[sweep]
name = "tiny"
train_scenario = "$source_dir/scenarios/train_it_policy.toml"
eval_scenario = "$source_dir/scenarios/hover_one_shot.toml"
episodes = 2
parallel = 2
threads_per_job = 1
train_overrides = ["scenario.envs=16", "timing.episode_steps=200", "shot.fire_time_min_s=0.5",
                   "shot.fire_time_max_s=1.0", "train.hidden_sizes=[16, 16]", "train.minibatch_size=256",
                   "train.horizon_steps=64", "train.epochs=3", "train.threads=1"]
[[sweep.axis]]
key = "seed"
values = [1, 2]
TOML
mkdir -p "$dir/slurm" "$dir/local"
"$recoil" sweep "$dir/tiny.toml" --out "$dir/slurm/tiny" --emit-slurm
start=$(date +%s)
timeout 600 sbatch --wait --quiet "$dir/slurm/tiny/sweep.sbatch" || { echo "slurm-test: the array failed"; exit 1; }
echo "slurm-test: the array ran in $(( $(date +%s) - start )) s"
test -e "$dir/slurm/tiny/seed1/DONE" && test -e "$dir/slurm/tiny/seed2/DONE"

"$recoil" sweep "$dir/tiny.toml" --out "$dir/local/tiny" > /dev/null 2>&1
"$recoil" report "$dir/slurm/tiny" --require-complete > "$dir/slurm.txt"
"$recoil" report "$dir/local/tiny" --require-complete > "$dir/local.txt"
cmp "$dir/slurm/tiny/summary.csv" "$dir/local/tiny/summary.csv"
# The reports differ only in the folder they name.
diff <(grep -v '^`recoil report' "$dir/slurm/tiny/report.md") <(grep -v '^`recoil report' "$dir/local/tiny/report.md")
grep -q '2 of 2 jobs' "$dir/slurm/tiny/report.md"
cat "$dir/slurm/tiny/summary.csv"
echo "slurm-test: the array's report equals the local run's: ok"
