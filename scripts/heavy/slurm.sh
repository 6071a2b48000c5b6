#!/bin/bash
# A single-node Slurm cluster on this machine (slurmctld and slurmd on localhost, munge for
# authentication), a 4-shard team study submitted as a job array with deploy/slurm/, its merge
# as a dependent job, and the merged study compared with the one-machine study: the same id
# and the same payload bytes. Needs root (it installs slurm-wlm and munge and starts them).
set -euo pipefail
# Installed first, outside the network namespace below: inside it no package host resolves.
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >/dev/null
    apt-get install -y -qq slurm-wlm munge >/dev/null
fi
# The cluster runs in a network namespace of its own with only the loopback interface:
# slurmctld 22.05 listens on every address, and here every address is on `lo`. A link-local
# address on `lo` besides 127.0.0.1 only lets getaddrinfo's AI_ADDRCONFIG (which ignores
# loopback addresses) find IPv4 configured; nothing is sent to it.
if [ -z "${HRC_SLURM_NETNS:-}" ]; then
    exec unshare --net env HRC_SLURM_NETNS=1 bash -c \
        'ip link set lo up && ip addr add 169.254.77.1/32 dev lo && exec "$0" "$@"' "$0" "$@"
fi
cd "$(dirname "$0")/../.."
root=$PWD
target=${CARGO_TARGET_DIR:-target}
[[ $target = /* ]] || target=$root/$target
hrc=$target/debug/hrc
[ -x "$hrc" ] || { echo "build hrc first (cargo build)" >&2; exit 1; }
command -v slurmctld >/dev/null && command -v munged >/dev/null ||
    { echo "slurm-wlm and munge are not installed" >&2; exit 1; }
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

# A slurm.conf of its own for one node, on the namespace's 127.0.0.1 (SLURM_CONF points every Slurm
# command and daemon at it; /etc/slurm is left alone).
listening() { ss -ltnH | awk '{print $4}' | grep -qE ':(6817|6818)$'; }
if listening; then
    echo "ports 6817/6818 are taken (a Slurm is running here): this test starts its own cluster" >&2
    exit 1
fi
cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print int($2/1024)}' /proc/meminfo) - 2048 ))
export SLURM_CONF=$work/slurm.conf
cat > "$SLURM_CONF" <<CONF
ClusterName=hrc-heavy
SlurmctldHost=localhost(127.0.0.1)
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
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
# The daemons' pids, from their pid files (empty before they started).
daemons() { cat "$work/slurmctld.pid" "$work/slurmd.pid" 2>/dev/null || true; }
cleanup() {
    local rc=$? pids
    pids=$(daemons)
    scancel --user=root >/dev/null 2>&1 || true
    # Stops slurmctld and every slurmd of this cluster, then waits until each has exited: they
    # write their state folder until the end, so removing it earlier races them.
    scontrol shutdown >/dev/null 2>&1 || true
    for _ in $(seq 60); do
        alive=0
        for pid in $pids; do kill -0 "$pid" 2>/dev/null && alive=1; done
        [ "$alive" = 0 ] && break
        sleep 0.5
    done
    for pid in $pids; do kill -9 "$pid" 2>/dev/null || true; done
    for pid in $pids; do
        while kill -0 "$pid" 2>/dev/null; do sleep 0.2; done
    done
    rm -rf "$work" || { echo "could not remove $work" >&2; rc=1; }
    exit "$rc"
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
# Each shard's own store goes under TMPDIR (teams-shard.sbatch), removed with the rest.
export TMPDIR=$work/tmp
mkdir -p "$TMPDIR"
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
