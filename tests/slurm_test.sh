#!/usr/bin/env bash
# tools/slurm/ on a real Slurm: brings up a one-node cluster on this machine (munged, slurmctld,
# slurmd; Debian's packages, installed when missing), submits a 3-chunk array of a short
# sequence plus the gather job, waits for them, and checks that the gathered frames equal one
# `mcnr run`'s pixel for pixel. Stops the daemons it started. Run as root (CI is), from .ci/run.
#   tests/slurm_test.sh [MCNR [SAME_PIXELS]]   (default build/mcnr, build/mcnr_same_pixels)
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(pwd)
mcnr=$(realpath "${1:-build/mcnr}")
same_pixels=$(realpath "${2:-build/mcnr_same_pixels}")

bash tools/install_missing.sh slurmctld slurmd slurm-client munge
[[ $(id -u) -eq 0 ]] || { echo "slurm_test: must run as root (the daemons' SlurmUser)" >&2; exit 1; }

tmp=$(mktemp -d /tmp/mcnr_slurm.XXXXXX)
chmod 755 "$tmp"
started=()  # pids of the daemons this script started
cleanup() {
    for p in "${started[@]}"; do kill "$p" 2>/dev/null || true; done
    for p in "${started[@]}"; do
        for _ in $(seq 50); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
        kill -9 "$p" 2>/dev/null || true
    done
    rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL slurm: $*" >&2; for l in "$tmp"/*.log "$tmp"/out/logs/*.log; do [[ -f $l ]] && { echo "--- $l"; tail -20 "$l"; }; done >&2; exit 1; }

# munge: the key comes with the package; start the daemon unless one is running.
if ! pgrep -x munged >/dev/null; then
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /run/munge /var/log/munge /var/lib/munge
    runuser -u munge -- /usr/sbin/munged
    for _ in $(seq 50); do [[ -s /run/munge/munged.pid ]] && break; sleep 0.1; done
    started+=("$(cat /run/munge/munged.pid)")
fi

host=$(hostname -s)
cpus=$(nproc)
export SLURM_CONF=$tmp/slurm.conf
mkdir -p "$tmp/state" "$tmp/spool"
cat >"$SLURM_CONF" <<CONF
ClusterName=mcnr-test
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MinJobAge=600
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
/usr/sbin/slurmctld -D -i -f "$SLURM_CONF" >"$tmp/slurmctld.out" 2>&1 &
started+=("$!")
/usr/sbin/slurmd -D -f "$SLURM_CONF" >"$tmp/slurmd.out" 2>&1 &
started+=("$!")
for _ in $(seq 300); do
    [[ $(sinfo -h -n "$host" -o %T 2>/dev/null) == idle ]] && break
    sleep 0.2
done
[[ $(sinfo -h -n "$host" -o %T 2>/dev/null) == idle ]] || fail "the node did not come up: $(sinfo 2>&1 | tail -2)"

# A short sequence: paper-gray at 40x30, 9 frames, window 3; chunks 0-2, 3-5, 6-8.
source tests/shell_helpers.sh
small_scene "$src" 9
jobs=$(bash tools/slurm/submit.sh -f 0-8 -c 3 -o "$tmp/out" -m "$mcnr" "$scene" --window 3 --spp 2 --threads 1) \
    || fail "submit.sh"
echo "slurm_test: $jobs"
gather=${jobs##*gather: job }
# Meanwhile, the same sequence in one run, for comparison.
"$mcnr" run "$scene" --frames 0-8 --window 3 --spp 2 -o "$tmp/one" --quiet || fail "the one run"
deadline=$((SECONDS + 150))
state=""
while ((SECONDS < deadline)); do
    state=$(scontrol show job "$gather" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2)
    [[ $state == COMPLETED || $state == FAILED || $state == CANCELLED || $state == TIMEOUT ]] && break
    sleep 1
done
[[ $state == COMPLETED ]] || fail "the gather job is ${state:-gone} (after $((SECONDS)) s)"
ls -d "$tmp"/out/chunks/*/ | grep -q "0-2/" || fail "no chunk 0-2"
[[ $(ls -d "$tmp"/out/chunks/*/ | wc -l) -eq 3 ]] || fail "expected 3 chunks, found $(ls "$tmp/out/chunks")"
"$same_pixels" "$tmp/one" "$tmp/out" 0 8 >"$tmp/same.txt" 2>&1 || fail "the gathered frames differ from one run's: $(cat "$tmp/same.txt")"
cmp -s <(cut -d, -f1-7,9- "$tmp/one/metrics.csv") <(cut -d, -f1-7,9- "$tmp/out/metrics.csv") \
    || fail "metrics.csv differs: $(diff "$tmp/one/metrics.csv" "$tmp/out/metrics.csv")"
[[ -f $tmp/out/report.html ]] || fail "no report.html"
echo "ok slurm: 3 chunks + gather on $host in ${SECONDS} s; $(cat "$tmp/same.txt"), metrics.csv equal"
