#!/usr/bin/env bash
# A real single-node Slurm cluster on 127.0.0.1 runs the reduced campaign as a 4-task job
# array with scripts/campaign.sbatch, then the dependent merge job; the merged tables must be
# byte-identical to the same campaign run in one process. Also: a killed shard is visible
# (exit code, log) and re-running only that shard and the merge gives the same bytes.
#
# Usage: .ci/slurm-test.sh GENERATOR_BINARY "REDUCED CAMPAIGN ARGS"
# Installs slurm and munge from Debian if needed; stops everything it started, even on failure.
set -euo pipefail
GEN=$(realpath "${1:?generator binary}")
ARGS=${2:?campaign arguments}
repo=$(cd "$(dirname "$0")/.." && pwd)

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  apt-get update -qq
  apt-get -o DPkg::Lock::Timeout=600 install -y -qq --no-install-recommends slurmctld slurmd slurm-client munge >/dev/null
fi

D=$(mktemp -d /tmp/slurm-ci.XXXXXX)
pids=()
cleanup() {
  set +e
  [ -n "${SLURM_CONF:-}" ] && scancel --quiet --user=root 2>/dev/null
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  [ -f /run/munge/munged.pid ] && kill "$(cat /run/munge/munged.pid)" 2>/dev/null
  for _ in $(seq 1 50); do
    alive=0
    for p in "${pids[@]}"; do
      st=$(ps -o stat= -p "$p" 2>/dev/null | tr -d ' ')
      [ -n "$st" ] && [ "${st#Z}" = "$st" ] && alive=1
    done
    [ $alive = 0 ] && break
    sleep 0.1
  done
  rm -rf "$D"
}
trap cleanup EXIT

chmod 755 "$D"   # slurmctld runs as user slurm and must reach its state folder
mkdir -p "$D"/{state,spool,log,run,work}
chown slurm:slurm "$D"/state "$D"/log "$D"/run
install -d -o munge -g munge -m 0755 /run/munge
runuser -u munge -- /usr/sbin/munged
munge -n | unmunge >/dev/null

mem=$(slurmd -C | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p')
mem=$((mem * 95 / 100))
cpus=$(nproc)
cat > "$D/slurm.conf" <<CONF
ClusterName=ci
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=6817
SlurmdPort=6818
CommunicationParameters=NoCtldInAddrAny,NoInAddrAny
AuthType=auth/munge
CredType=cred/munge
SlurmUser=slurm
SlurmdUser=root
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool
SlurmctldPidFile=$D/run/slurmctld.pidfile
SlurmdPidFile=$D/spool/slurmd.pidfile
SlurmctldLogFile=$D/log/slurmctld.log
SlurmdLogFile=$D/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MailProg=/bin/true
NodeName=localhost NodeAddr=127.0.0.1 NodeHostname=localhost CPUs=$cpus SocketsPerBoard=1 CoresPerSocket=$cpus ThreadsPerCore=1 RealMemory=$mem State=UNKNOWN
PartitionName=ci Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$D/slurm.conf"
slurmctld -D -f "$SLURM_CONF" >"$D/log/slurmctld.out" 2>&1 & pids+=($!)
slurmd -D -N localhost -f "$SLURM_CONF" >"$D/log/slurmd.out" 2>&1 & pids+=($!)
up=0
for _ in $(seq 1 100); do
  if timeout 5 sinfo -h -o %T 2>/dev/null | grep -q idle; then up=1; break; fi
  sleep 0.1
done
if [ $up = 0 ]; then
  echo "slurm did not come up; logs:" >&2
  tail -n 20 "$D"/log/*.log >&2 || true
  exit 1
fi
timeout 5 sinfo

# wait for every task of job $1; print "task exitcode" lines
wait_job() {
  local jid=$1 deadline=$((SECONDS + 900))
  while [ $SECONDS -lt $deadline ]; do
    local out
    out=$(scontrol -o show job "$jid" 2>/dev/null || true)
    if [ -n "$out" ] && ! grep -Eq 'JobState=(PENDING|RUNNING|CONFIGURING|COMPLETING)' <<<"$out"; then
      grep -o 'ArrayTaskId=[0-9]* .*ExitCode=[0-9:]*' <<<"$out" | sed 's/ArrayTaskId=\([0-9]*\).*ExitCode=\([0-9:]*\)/\1 \2/' || true
      grep -o 'JobState=[A-Z]*' <<<"$out" | sort | uniq -c
      return 0
    fi
    sleep 0.5
  done
  echo "timed out waiting for job $jid" >&2
  return 1
}

cd "$D/work"
export GENERATOR="$GEN" CAMPAIGN_OUT="$D/work/out" CAMPAIGN_ARGS="$ARGS" MERGE_OUT="$D/work/out/merged"
echo "--- single process"
# shellcheck disable=SC2086
"$GEN" campaign run $ARGS --no-progress --out "$D/work/single" >/dev/null

echo "--- 4-task array + dependent merge"
array=$(sbatch --parsable --array=0-3 "$repo/scripts/campaign.sbatch")
merge=$(sbatch --parsable --dependency=afterok:"$array" "$repo/scripts/merge.sbatch")
wait_job "$array"
wait_job "$merge"
cmp_tables() {
  local a=$1 b=$2 bad=0
  for f in tables/derailment_fragility.drft tables/derailment_fragility.json tables/derailment_fragility.csv \
           tables/manifest.json fragility.csv pairs.csv ida.csv cv.csv cloud.csv rule.txt; do
    if ! cmp -s "$a/$f" "$b/$f"; then echo "DIFFERENT: $f" >&2; bad=1; fi
  done
  return $bad
}
cmp_tables "$D/work/single" "$D/work/out/merged"
echo "slurm array merge == single process: identical bytes"

echo "--- a failing shard is visible; re-running it alone and the merge gives the same bytes"
rm -rf "$D/work/out"
export CAMPAIGN_ARGS="$ARGS --fail-after-pairs 1"
array=$(sbatch --parsable --array=0-3 "$repo/scripts/campaign.sbatch")
status=$(wait_job "$array")
echo "$status"
grep -Eq 'FAILED' <<<"$status" || { echo "expected failed shards" >&2; exit 1; }
ls "$D/work"/derail-shard-"$array"_*.log >/dev/null
export CAMPAIGN_ARGS="$ARGS"
array2=$(sbatch --parsable --array=0-3 "$repo/scripts/campaign.sbatch")
merge2=$(sbatch --parsable --dependency=afterok:"$array2" "$repo/scripts/merge.sbatch")
wait_job "$array2"
wait_job "$merge2"
cmp_tables "$D/work/single" "$D/work/out/merged"
echo "resumed shards + merge == single process: identical bytes"
