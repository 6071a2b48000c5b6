#!/bin/bash
# The team study from its shards (`hrc teams merge`), after the array: queued by
# submit-teams.sh with --dependency=afterok. The same environment as teams-shard.sbatch, plus
# SHARDS (the array's size). The study is pushed to HRC_REMOTE and kept in HRC_MODELS.
#SBATCH --job-name=hrc-teams-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=hrc-teams-merge-%j.out
set -euo pipefail
: "${HRC_REMOTE:?set HRC_REMOTE to the shared store}"
: "${POLICY:?set POLICY to the policies id}"
: "${SVTNN:?set SVTNN to the svtnn id}"
: "${SHARDS:?set SHARDS to the number of shards}"
# shellcheck disable=SC2086 # TEAMS_FLAGS is a list of flags
exec "${HRC:-hrc}" --models "${HRC_MODELS:-models}" teams merge --shards "$SHARDS" \
    --pipeline "${PIPELINE:-pipelines/default.toml}" --policy "$POLICY" --svtnn "$SVTNN" \
    --push ${TEAMS_FLAGS:-}
