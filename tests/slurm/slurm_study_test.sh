#!/usr/bin/env bash
# examples/slurm/study.sbatch on a single-node Slurm cluster that this test starts and stops
# (munged, slurmctld and slurmd in a scratch folder, on their own socket and ports, with
# proctrack/linuxproc and task/none): the study cut into three shards, run as an array job and
# merged by the dependent job it submits, writes the files one `anpc study` run writes, file by
# file (study.csv without its wall-clock columns), and a merge missing a shard fails loudly.
#   tests/slurm/slurm_study_test.sh ANPC_BINARY
# Needs root (the daemons) and slurm-wlm and munge (scripts/install-deps.sh); exits 77 (skipped)
# without root.
set -euo pipefail
anpc=$(realpath "$1")
source_dir=$(cd "$(dirname "$0")/../.." && pwd)
if [ "$(id -u)" -ne 0 ]; then
  echo "skipped: starting slurmctld and slurmd needs root"
  exit 77
fi
for tool in munged slurmctld slurmd sbatch sinfo; do
  command -v "$tool" >/dev/null || {
    echo "FAIL: $tool is missing (scripts/install-deps.sh installs slurm-wlm and munge)"
    exit 1
  }
done

t=$(mktemp -d /tmp/anpc-slurm-XXXXXX)
stop() {
  for pid_file in "$t/slurmd.pid" "$t/slurmctld.pid" "$t/munged.pid"; do
    [ -f "$pid_file" ] && kill "$(cat "$pid_file")" 2>/dev/null || true
  done
  sleep 1
  rm -rf "$t"
}
trap stop EXIT
fail() {
  echo "FAIL: $*"
  for log in "$t"/slurmctld.log "$t"/slurmd.log "$t"/out/slurm/*.log; do
    [ -f "$log" ] && { echo "--- $log"; tail -20 "$log"; }
  done
  exit 1
}

mkdir -p "$t/state" "$t/spool"
dd if=/dev/urandom of="$t/munge.key" bs=1024 count=1 2>/dev/null
chmod 400 "$t/munge.key"
munged --force --key-file="$t/munge.key" --socket="$t/munge.sock" --pid-file="$t/munged.pid" \
  --log-file="$t/munged.log" --seed-file="$t/munge.seed" || fail "munged did not start"
host=$(hostname -s)
port=$((20000 + RANDOM % 20000))
cat >"$t/slurm.conf" <<CONF
ClusterName=anpctest
SlurmctldHost=$host
AuthType=auth/munge
AuthInfo=socket=$t/munge.sock
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$t/state
SlurmdSpoolDir=$t/spool
SlurmctldPidFile=$t/slurmctld.pid
SlurmdPidFile=$t/slurmd.pid
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmctldLogFile=$t/slurmctld.log
SlurmdLogFile=$t/slurmd.log
ReturnToService=2
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$t/slurm.conf
slurmctld -i || fail "slurmctld did not start"
slurmd || fail "slurmd did not start"
for _ in $(seq 1 30); do
  sinfo -h -o %t 2>/dev/null | grep -q idle && break
  sleep 1
done
sinfo -h -o %t | grep -q idle || fail "the node did not come up"

cat >"$t/suite.yaml" <<'SUITE'
base: lemniscate
scenario: {duration_s: 12}
seeds: 1-3
controllers:
  - {name: fast, like: anpc-nominal, controller: {feedforward: model-inverse}}
  - kanayama
variations:
  - name: clean
  - name: delayed
    scenario: {duration_s: 12, sensor: {delay_samples: 1}}
SUITE

cd "$t"
ANPC="$anpc" ANPC_SUITE="$t/suite.yaml" ANPC_OUT="$t/out" \
  sbatch --parsable --wait --array=0-2 "$source_dir/examples/slurm/study.sbatch" >"$t/submit.log" 2>&1 ||
  fail "the array job failed: $(cat "$t/submit.log")"
# The merge job the array submitted: wait until the queue is empty.
for _ in $(seq 1 120); do
  [ -z "$(squeue -h 2>/dev/null)" ] && break
  sleep 1
done
[ -z "$(squeue -h)" ] || fail "the merge job did not end"
for k in 0 1 2; do
  [ -f "$t/out/shard-$k/study.csv" ] || fail "shard $k wrote no study.csv"
done
[ -f "$t/out/run.json" ] || fail "the merge wrote nothing: $(cat "$t/out/merge.log")"
grep -q '"command": "merge"' "$t/out/run.json" || fail "run.json is not the merge's"

"$anpc" study --suite "$t/suite.yaml" --out "$t/serial" >/dev/null 2>&1 || fail "the serial study failed"
# The last three columns are the wall-clock ones (docs/metrics.md).
without_timing() { sed 's/,[^,]*,[^,]*,[^,]*$//' "$1"; }
[ "$(without_timing "$t/out/study.csv")" = "$(without_timing "$t/serial/study.csv")" ] ||
  fail "study.csv on Slurm differs from the serial run's"
for file in summary.csv summary.md $(cd "$t/serial" && ls scenarios/*); do
  cmp -s "$t/out/$file" "$t/serial/$file" || fail "$file differs from the serial run's"
done
for file in report.html figures/study_position_rms.svg figures/study_median_heat_map.png; do
  [ -s "$t/out/$file" ] || fail "no $file"
done
rows=$(($(wc -l <"$t/out/study.csv") - 1))
[ "$rows" -eq 12 ] || fail "expected 12 runs in study.csv, got $rows"

# A shard lost before the merge: the merge job fails and says which shards it has.
rm -rf "$t/out/shard-1"
set +e
"$anpc" merge --out "$t/again" "$t/out/shard-0" "$t/out/shard-2" 2>"$t/merge.err"
status=$?
set -e
[ $status -eq 2 ] || fail "a merge missing a shard exited $status"
grep -q -- "merge: 2 of 3 shards given; missing: 1" "$t/merge.err" ||
  fail "merge message: $(cat "$t/merge.err")"
echo "ok: 3 shards on Slurm merged into the serial study's files ($rows runs)"
