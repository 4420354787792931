#!/usr/bin/env bash
# End-to-end test of `discsim doe slurm` against real Slurm daemons on this machine (as root, as in
# CI on a fresh Debian 12): installs slurm-wlm and munge if missing, starts a private munged,
# slurmctld and slurmd for localhost from a temporary directory (own key, socket, ports, state),
# plans a tiny 3-run campaign (0.2 s of spinning each, short settling), submits the job array and
# its collect step, waits (with a timeout), checks the collected results, submits the array again
# to check that finished runs are not repeated, and stops the daemons on exit (trap).
#
#   bash scripts/slurm-local-test.sh [path/to/discsim]     (default build/discsim)
set -euo pipefail
cd "$(dirname "$0")/.."
DISCSIM=$(readlink -f "${1:-build/discsim}")
TIMEOUT=${SLURM_TEST_TIMEOUT:-300}  # seconds for the daemons and for the jobs
fail() { echo "slurm-local-test: FAILED: $*" >&2; exit 1; }
say() { echo "slurm-local-test: $*"; }
[ -x "$DISCSIM" ] || fail "discsim executable $DISCSIM not found (build first)"
[ "$(id -u)" = 0 ] || fail "run as root (it installs packages and starts Slurm daemons)"

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  say "installing slurm-wlm and munge"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
fi

WORK=$(mktemp -d /tmp/discsim-slurm-test.XXXXXX)
chmod 755 "$WORK"
export SLURM_CONF="$WORK/slurm.conf"
cleanup() {
  local code=$?
  set +e
  if [ -f "$WORK/slurmctld.pid" ]; then scancel --quiet --name=discsim-campaign >/dev/null 2>&1; fi
  for d in slurmd slurmctld munged; do
    if [ -f "$WORK/$d.pid" ]; then
      pid=$(cat "$WORK/$d.pid")
      kill "$pid" 2>/dev/null
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null
    fi
  done
  if [ $code -ne 0 ]; then
    for log in slurmctld.log slurmd.log munged.log; do
      [ -f "$WORK/$log" ] && { echo "--- $log (last 30 lines)"; tail -n 30 "$WORK/$log"; }
    done
    for log in "$WORK"/campaign/slurm/logs/*.out; do
      [ -f "$log" ] && { echo "--- $log"; tail -n 30 "$log"; }
    done
    echo "slurm-local-test: kept $WORK for inspection"
  else
    rm -rf "$WORK"
  fi
  exit $code
}
trap cleanup EXIT

# A free TCP port pair for slurmctld and slurmd.
port_free() { ! (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
CTLD_PORT=
for p in $(seq 16817 2 16917); do
  if port_free "$p" && port_free $((p + 1)); then CTLD_PORT=$p; break; fi
done
[ -n "$CTLD_PORT" ] || fail "no free port pair in 16817-16918"
SLURMD_PORT=$((CTLD_PORT + 1))

# munge: own key and socket (the system's munged, if any, is left alone).
mkdir -p "$WORK/munge"
chmod 700 "$WORK/munge"
dd if=/dev/urandom of="$WORK/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$WORK/munge/munge.key"
mkdir -p "$WORK/munge-socket"
chmod 755 "$WORK/munge-socket"
SOCKET="$WORK/munge-socket/munge.socket"
munged --force --key-file="$WORK/munge/munge.key" --socket="$SOCKET" \
  --pid-file="$WORK/munged.pid" --log-file="$WORK/munged.log" --seed-file="$WORK/munge/seed" ||
  fail "munged did not start"
for _ in $(seq 50); do [ -S "$SOCKET" ] && break; sleep 0.1; done
[ -S "$SOCKET" ] || fail "munged socket $SOCKET did not appear"

# slurm.conf for this host only: the node line is what slurmd detects (slurmd -C).
HOST=$(hostname -s)
NODE=$(slurmd -C | head -n 1)
mkdir -p "$WORK/state" "$WORK/spool"
cat >"$SLURM_CONF" <<CONF
ClusterName=discsimtest
SlurmctldHost=$HOST(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$SOCKET
CredType=cred/munge
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/slurmctld.log
SlurmdLogFile=$WORK/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
SchedulerType=sched/builtin
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
MinJobAge=600
$NODE NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=debug Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF

slurmctld -f "$SLURM_CONF" -i || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start"
say "daemons started (slurmctld :$CTLD_PORT, slurmd :$SLURMD_PORT, munge $SOCKET)"
deadline=$((SECONDS + TIMEOUT))
until sinfo -h -N -o '%T' 2>/dev/null | grep -Eq '^(idle|mixed|allocated)'; do
  [ $SECONDS -lt $deadline ] || fail "node did not become idle: $(sinfo -N 2>&1 | tail -n 2)"
  sleep 1
done
say "node $HOST is $(sinfo -h -N -o '%T')"

# The campaign: 3 tiny runs (86-172 beads, settling capped at 0.1 s, 0.2 s of spinning).
C="$WORK/campaign"
"$DISCSIM" doe plan --design factorial --factor FD=run.fill_degree_percent:0.1,0.15,0.2 \
  --time 0.2 --window 0.1 --set run.settle_max_s=0.1 --set output.snapshot_interval_s=0 \
  --out "$C" >/dev/null || fail "doe plan"
"$DISCSIM" doe slurm "$C" --time-per-run 00:10:00 --mem 500M --partition debug >/dev/null ||
  fail "doe slurm"
sed -i 's/^#SBATCH --job-name=.*/#SBATCH --job-name=discsim-campaign/' "$C/slurm/run-array.sbatch" "$C/slurm/collect.sbatch"

wait_for_jobs() {  # job ids...
  local ids
  ids=$(IFS=,; echo "$*")
  until [ -z "$(squeue -h -j "$ids" -o '%i' 2>/dev/null)" ]; do
    [ $SECONDS -lt $deadline ] || fail "jobs $ids still queued after ${TIMEOUT}s: $(squeue 2>&1)"
    sleep 1
  done
}

bash "$C/slurm/submit.sh" || fail "submit.sh"
ARRAY=$(cat "$C/slurm/array-job-id")
COLLECT=$(cat "$C/slurm/collect-job-id")
say "submitted array $ARRAY and collect $COLLECT; waiting"
wait_for_jobs "$ARRAY" "$COLLECT"

# Checks: every run finished through its own array task, collect wrote the results.
for i in 1 2 3; do
  [ -f "$C/runs/run-0$i/summary.json" ] || fail "run-0$i has no summary.json"
  grep -q "task $i of job $ARRAY" "$C/slurm/logs/run-$i.out" || fail "no log of array task $i"
done
[ -f "$C/results.csv" ] || fail "collect step wrote no results.csv"
rows=$(grep -c ',done,' "$C/results.csv" || true)
[ "$rows" = 3 ] || fail "results.csv has $rows finished runs, expected 3: $(cat "$C/results.csv")"
grep -q "3/3 runs done" "$C/slurm/logs/collect.out" || fail "collect log: $(cat "$C/slurm/logs/collect.out")"
for i in 1 2 3; do
  beads=$(grep -o '"beads": [0-9]*' "$C/runs/run-0$i/summary.json" | grep -o '[0-9]*$')
  case $i in 1) want=86 ;; 2) want=129 ;; 3) want=172 ;; esac
  [ "$beads" = "$want" ] || fail "run-0$i has $beads beads, expected $want"
done
say "3 runs done through Slurm, results collected"

# Submitting again repeats nothing: each task finds its run finished.
stamp_before=$(stat -c %Y.%N "$C"/runs/run-0*/summary.json | md5sum)
bash "$C/slurm/submit.sh" >/dev/null || fail "second submit.sh"
ARRAY2=$(cat "$C/slurm/array-job-id")
wait_for_jobs "$ARRAY2" "$(cat "$C/slurm/collect-job-id")"
for i in 1 2 3; do
  grep -q "1 already done, 0 to run" "$C/slurm/logs/run-$i.out" || fail "task $i of the resubmission did not skip its finished run"
done
[ "$stamp_before" = "$(stat -c %Y.%N "$C"/runs/run-0*/summary.json | md5sum)" ] || fail "a finished run was rewritten"
say "resubmission skipped the 3 finished runs"
say "PASSED"
