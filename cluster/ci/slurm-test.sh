#!/usr/bin/env bash
# A real single-node Slurm on this machine, and GNU parallel, each running the scaled replication
# cluster/ci/replication.ron in shards; both must give what one process gives: the same
# contests.csv, bracket, report figures and state hashes.
#
#   cluster/ci/slurm-test.sh [BINARY]      (default: target/release/stickyfeet; needs root)
#
# Installs slurm-wlm, munge and parallel with apt-get when missing, makes a munge key if there is
# none, writes a slurm.conf for this host (its name, CPUs and memory; no accounting) in a
# temporary folder (SLURM_CONF points there, so no system file is changed), starts munged (as the
# munge user), slurmctld and slurmd, waits for sinfo to show the node idle, submits
# cluster/slurm/submit.sh and waits for its jobs, then stops the daemons it started (trap).
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
bin=$(realpath "${1:-$repo/target/release/stickyfeet}")
file=$repo/cluster/ci/replication.ron
shards=${SHARDS:-3}
[ -x "$bin" ] || { echo "no binary at $bin: build it first (cargo build --release --locked)" >&2; exit 1; }
[ "$(id -u)" = 0 ] || { echo "needs root (it installs packages and starts slurmd)" >&2; exit 1; }

echo "== packages: slurm-wlm, munge, parallel"
missing=()
command -v slurmctld >/dev/null 2>&1 || missing+=(slurm-wlm)
command -v munged >/dev/null 2>&1 || missing+=(munge)
command -v parallel >/dev/null 2>&1 || missing+=(parallel)
if [ ${#missing[@]} -gt 0 ]; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
slurmctld -V

work=$(mktemp -d /tmp/stickyfeet-slurm.XXXXXX)
chmod 755 "$work"
started=()
stop() {
    local rc=$?
    echo "== stopping the daemons this script started"
    for pidfile in "${started[@]}"; do
        if [ -s "$pidfile" ]; then
            kill "$(cat "$pidfile")" 2>/dev/null || true
        fi
    done
    sleep 1
    if [ $rc -ne 0 ]; then
        echo "-- failed ($rc); the daemons' logs:" >&2
        tail -n 30 "$work"/*.log >&2 2>/dev/null || true
    fi
    rm -rf "$work"
    exit $rc
}
trap stop EXIT

echo "== munge"
if [ ! -s /etc/munge/munge.key ]; then
    mkdir -p /etc/munge
    dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key status=none
fi
chown munge:munge /etc/munge/munge.key
chmod 400 /etc/munge/munge.key
mkdir -p /run/munge /var/log/munge /var/lib/munge
chown munge:munge /run/munge /var/log/munge /var/lib/munge
if ! munge -n </dev/null >/dev/null 2>&1; then
    runuser -u munge -- /usr/sbin/munged --pid-file=/run/munge/munged.pid
    started+=(/run/munge/munged.pid)
    for _ in $(seq 50); do munge -n </dev/null >/dev/null 2>&1 && break; sleep 0.1; done
fi
munge -n </dev/null | unmunge >/dev/null

echo "== slurm.conf for $(hostname -s): $(nproc) CPUs"
host=$(hostname -s)
memory=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 3 / 4))
mkdir -p "$work/state" "$work/spool"
export SLURM_CONF=$work/slurm.conf
cat >"$SLURM_CONF" <<CONF
ClusterName=stickyfeet-ci
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
MinJobAge=3600
NodeName=$host CPUs=$(nproc) RealMemory=$memory State=UNKNOWN
PartitionName=ci Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
cat "$SLURM_CONF"

echo "== slurmctld, slurmd"
slurmctld -i
started+=("$work/slurmctld.pid")
slurmd
started+=("$work/slurmd.pid")
for _ in $(seq 120); do
    state=$(sinfo -h -o %t 2>/dev/null || true)
    [ "$state" = idle ] && break
    sleep 0.5
done
sinfo
[ "$state" = idle ] || { echo "the node is not idle: $state" >&2; exit 1; }

export STICKYFEET=$bin
one=$work/one slurm=$work/slurm par=$work/parallel

echo "== one process"
t0=$(date +%s.%N)
"$bin" replicate "$file" --out "$one" --quiet
t1=$(date +%s.%N)

echo "== Slurm: cluster/slurm/submit.sh, $shards tasks per array"
ids=$("$repo/cluster/slurm/submit.sh" "$file" "$slurm" "$shards")
echo "$ids"
read -r _ runs _ contests _ tournament _ finish <<<"$ids"
squeue
# Preempt the first runs task once it is running: it is requeued, starts again and finishes its
# share (the units it finished are kept).
for _ in $(seq 300); do
    first=$(squeue -h -r -j "$runs" -t RUNNING -o %i 2>/dev/null | head -n 1)
    [ -n "$first" ] && break
    sleep 0.2
done
if [ -n "$first" ]; then
    sleep 1
    echo "-- requeueing $first as a preemption would"
    scontrol requeue "$first"
    # A requeued job waits about two minutes before it is eligible again; here, no longer.
    for _ in $(seq 100); do
        [ "$(squeue -h -j "$first" -o %t)" = PD ] &&
            scontrol update JobId="$first" StartTime=now 2>/dev/null && break
        sleep 0.2
    done
    squeue -r
fi
while [ -n "$(squeue -h -j "$runs,$contests,$tournament,$finish" 2>/dev/null)" ]; do
    sleep 2
done
t2=$(date +%s.%N)
echo "-- the jobs' states"
for j in "$runs" "$contests" "$tournament" "$finish"; do
    scontrol -o show job "$j" | awk '{ for (i = 1; i <= NF; i++)
        if ($i ~ /^(JobId|ArrayTaskId|JobName|JobState|ExitCode|RunTime|Restarts)=/) printf "%s ", $i
        print "" }'
done
bad=$(for j in "$runs" "$contests" "$tournament" "$finish"; do scontrol -o show job "$j"; done |
    grep -o 'JobState=[^ ]*' | grep -vc 'JobState=COMPLETED' || true)
echo "-- the jobs' outputs"
for f in "$slurm"/slurm/*.out; do
    echo "--- $(basename "$f")"
    cat "$f"
done
[ "$bad" = 0 ] || { echo "$bad job(s) did not complete" >&2; exit 1; }
if [ -n "${first:-}" ]; then
    scontrol -o show job "$first" | grep -q 'Restarts=[1-9]' ||
        { echo "$first was requeued but did not restart" >&2; exit 1; }
fi

echo "== GNU parallel: cluster/parallel/replicate.sh, $shards shards"
t3=$(date +%s.%N)
"$repo/cluster/parallel/replicate.sh" "$file" "$par" "$shards"
t4=$(date +%s.%N)

echo "== the same results"
same() { # DIR: compares DIR's outputs with the one process's
    local dir=$1
    for f in report/contests.csv report/bracket.md report/figure5.svg tournament/bracket.json; do
        cmp "$one/$f" "$dir/$f" || { echo "$dir/$f differs from one process's" >&2; return 1; }
    done
    # report.json: all but the wall time and the bytes on disk.
    diff <(grep -v '"wall_seconds"' "$one/report/report.json" | sed '/"disk"/,/}/d') \
        <(grep -v '"wall_seconds"' "$dir/report/report.json" | sed '/"disk"/,/}/d')
    # The state hash of every run, contest and encounter.
    hashes() { (cd "$1" && grep -r --include=summary.json '"state_hash"' . | sort); }
    diff <(hashes "$one") <(hashes "$dir")
    echo "$dir: the same as one process ($(hashes "$dir" | wc -l) state hashes)"
}
same "$slurm"
same "$par"
echo "-- contests.csv"
cat "$one/report/contests.csv"
"$bin" replicate "$slurm" --status
seconds() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }
echo "wall: one process $(seconds "$t0" "$t1") s; Slurm $(seconds "$t1" "$t2") s;" \
    "GNU parallel $(seconds "$t3" "$t4") s ($shards shards, $(nproc) CPUs)"
