#!/usr/bin/env bash
# scripts/slurm-study.sh on a single-node Slurm cluster that this test starts and stops (munged,
# slurmctld and slurmd in a scratch folder, on their own socket and ports, with
# proctrack/linuxproc and task/none): the study cut into three shards, run as an array job and
# merged by a dependent job, writes the files one `anpc study` run writes (study.csv without its
# wall-clock column, the summaries), and a merge missing a shard fails loudly.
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

bash "$source_dir/scripts/slurm-study.sh" 3 "$t/out" --wait --anpc "$anpc" -- \
  --suite "$t/suite.yaml" >"$t/submit.log" 2>&1 || { cat "$t/submit.log"; fail "the study on Slurm failed"; }
grep -q "the merge ended with exit code 0" "$t/submit.log" || fail "no merge: $(cat "$t/submit.log")"
for k in 1 2 3; do
  [ -f "$t/out/shard-$k/study.csv" ] || fail "shard $k wrote no study.csv"
done

"$anpc" study --suite "$t/suite.yaml" --out "$t/serial" >/dev/null 2>&1 || fail "the serial study failed"
without_timing() { sed 's/,[^,]*$//' "$1"; }
[ "$(without_timing "$t/out/study.csv")" = "$(without_timing "$t/serial/study.csv")" ] ||
  fail "study.csv on Slurm differs from the serial run's"
cmp -s "$t/out/summary.csv" "$t/serial/summary.csv" || fail "summary.csv differs"
cmp -s "$t/out/summary.md" "$t/serial/summary.md" || fail "summary.md differs"
[ -f "$t/out/report.html" ] || fail "no report.html"
rows=$(($(wc -l <"$t/out/study.csv") - 1))
[ "$rows" -eq 12 ] || fail "expected 12 runs in study.csv, got $rows"

# A shard lost before the merge: the merge job fails and says which shards it has.
rm -rf "$t/out/shard-2"
set +e
"$anpc" study --suite "$t/suite.yaml" --merge "$t/out/shard-1,$t/out/shard-3" --out "$t/again" \
  2>"$t/merge.err"
status=$?
set -e
[ $status -eq 2 ] || fail "a merge missing a shard exited $status"
grep -q -- "--merge: 2 of 3 shards given" "$t/merge.err" || fail "merge message: $(cat "$t/merge.err")"
echo "ok: 3 shards on Slurm merged into the serial study's files ($rows runs)"
