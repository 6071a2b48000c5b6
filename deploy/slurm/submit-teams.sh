#!/bin/bash
# Queues a team study as SHARDS array tasks and its merge as a job that runs once all of them
# succeeded. Usage (from the repository root, with HRC_REMOTE, POLICY and SVTNN set):
#   SHARDS=4 deploy/slurm/submit-teams.sh [extra sbatch flags]
# Prints the two job ids.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
shards=${SHARDS:-4}
export SHARDS=$shards
array=$(sbatch --parsable --export=ALL --array=0-$((shards - 1)) "$@" "$here/teams-shard.sbatch")
merge=$(sbatch --parsable --export=ALL --dependency=afterok:"${array%%;*}" "$@" "$here/teams-merge.sbatch")
echo "shards: $array  merge: $merge"
