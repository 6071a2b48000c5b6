#!/bin/bash
# One shard of the team study per array task: `hrc teams --shard $SLURM_ARRAY_TASK_ID/N`,
# pushed to the shared remote store. Submit with submit-teams.sh, which also queues the merge.
#
# Environment (sbatch --export or the submitting shell):
#   HRC_REMOTE   the shared store: file:///shared/path, s3://bucket/prefix, gs://…, az://…
#   POLICY       the policies id the study plans with (pushed to HRC_REMOTE beforehand)
#   SVTNN        the svtnn id timing the workers
#   PIPELINE     the pipeline file (default pipelines/default.toml)
#   TEAMS_FLAGS  more `hrc teams` flags, the same for every shard and the merge (e.g. --sizes 10)
#   HRC          the hrc binary (default: hrc on PATH)
#SBATCH --job-name=hrc-teams
#SBATCH --array=0-3
#SBATCH --cpus-per-task=2
#SBATCH --output=hrc-teams-%A_%a.out
set -euo pipefail
: "${HRC_REMOTE:?set HRC_REMOTE to the shared store}"
: "${POLICY:?set POLICY to the policies id}"
: "${SVTNN:?set SVTNN to the svtnn id}"
shards=${SHARDS:-${SLURM_ARRAY_TASK_COUNT:?not in a Slurm array}}
# A store of this task's own (HRC_SHARD_MODELS, default in TMPDIR): what it needs comes
# from the remote, what it makes goes there.
models=${HRC_SHARD_MODELS:-${TMPDIR:-/tmp}/hrc-models-${SLURM_ARRAY_JOB_ID}-${SLURM_ARRAY_TASK_ID}}
# shellcheck disable=SC2086 # TEAMS_FLAGS is a list of flags
exec "${HRC:-hrc}" --quiet --models "$models" teams \
    --pipeline "${PIPELINE:-pipelines/default.toml}" --policy "$POLICY" --svtnn "$SVTNN" \
    --shard "${SLURM_ARRAY_TASK_ID}/${shards}" --push ${TEAMS_FLAGS:-}
