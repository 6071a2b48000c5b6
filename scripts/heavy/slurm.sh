#!/bin/bash
# A single-node Slurm cluster on this machine (slurmctld and slurmd on localhost, munge for
# authentication), a 4-shard team study submitted as a job array with deploy/slurm/, its merge
# as a dependent job, and the merged study compared with the one-machine study: the same id
# and the same payload bytes. Needs root (it installs slurm-wlm and munge and starts them).
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$PWD
hrc=$root/${CARGO_TARGET_DIR:-target}/debug/hrc
[ -x "$hrc" ] || { echo "build hrc first (cargo build)" >&2; exit 1; }
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi
work=$(mktemp -d /var/tmp/hrc-slurm.XXXXXX)
chmod 755 "$work"
mkdir -p "$work/state" "$work/spool" "$work/out"

# munge: a key and the daemon.
if [ ! -s /etc/munge/munge.key ]; then
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
fi
chown munge:munge /etc/munge/munge.key && chmod 400 /etc/munge/munge.key
mkdir -p /run/munge && chown munge:munge /run/munge
pgrep -x munged >/dev/null || runuser -u munge -- /usr/sbin/munged
munge -n | unmunge >/dev/null

# slurm.conf for one node, everything on localhost.
cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print int($2/1024)}' /proc/meminfo) - 2048 ))
mkdir -p /etc/slurm
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=hrc-heavy
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ReturnToService=2
MpiDefault=none
NodeName=localhost CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
cleanup() {
    scancel --user=root >/dev/null 2>&1 || true
    [ -f "$work/slurmd.pid" ] && kill "$(cat "$work/slurmd.pid")" 2>/dev/null || true
    [ -f "$work/slurmctld.pid" ] && kill "$(cat "$work/slurmctld.pid")" 2>/dev/null || true
}
trap cleanup EXIT
slurmctld -i
slurmd -N localhost
for _ in $(seq 60); do
    sinfo -h -o %t 2>/dev/null | grep -qE '^idle' && break
    sleep 1
done
sinfo

# The study: the committed policy and svtnn pushed to a file:// remote, 4 shards, a merge.
remote=file://$work/remote
export HRC_REMOTE=$remote HRC=$hrc
export POLICY=$(cat models/policies/latest) SVTNN=$(cat models/svtnn/latest)
export TEAMS_FLAGS="--sizes 5 --realizations 200 --ga-budget 5000"
export HRC_MODELS=$work/merged PIPELINE=pipelines/default.toml
"$hrc" --quiet artifacts push "$POLICY"
cd "$work/out"
jobs=$(cd "$root" && SHARDS=4 deploy/slurm/submit-teams.sh --chdir="$root" --output="$work/out/%x-%A_%a.out")
echo "$jobs"
merge=${jobs##*merge: }
started=$(date +%s)
while squeue -h -j "$merge" 2>/dev/null | grep -q .; do
    [ $(( $(date +%s) - started )) -lt 1800 ] || { echo "the study did not finish in 30 min" >&2; exit 1; }
    sleep 5
done
cd "$root"
state=$(sacct -n -X -j "$merge" -o State 2>/dev/null | head -1 | tr -d ' ' || true)
cat "$work"/out/*.out
merged=$(cat "$work/merged/teams/latest")
[ -n "$merged" ] || { echo "the merge job wrote no study (state $state)" >&2; exit 1; }

# The one-machine study, on a copy of the committed store with no remote.
cp -r models "$work/one"
env -u HRC_REMOTE "$hrc" --quiet --models "$work/one" teams --pipeline "$PIPELINE" \
    --policy "$POLICY" --svtnn "$SVTNN" $TEAMS_FLAGS >/dev/null
one=$(cat "$work/one/teams/latest")
echo "merged study teams/$merged, one-machine study teams/$one"
[ "$merged" = "$one" ] || { echo "the ids differ" >&2; exit 1; }
diff -r -x manifest.json "$work/merged/teams/$merged" "$work/one/teams/$one"
echo "slurm: the 4-shard study is the one-machine study byte for byte"
rm -rf "$work"
