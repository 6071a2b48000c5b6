#!/bin/bash
# One variant of an `hrc sweep` per array task: line $SLURM_ARRAY_TASK_ID + 1 of its job list.
# Usage (from the repository root):
#   hrc sweep pipelines/default.toml --seeds 1..9 --push --out sweeps/seeds
#   JOBS=sweeps/seeds/jobs.txt sbatch --array=0-$(( $(wc -l < sweeps/seeds/jobs.txt) - 1 )) deploy/slurm/sweep.sbatch
# With HRC_REMOTE set (or [store] remote in the pipeline) each run pulls what is already made
# and pushes what it makes.
#SBATCH --job-name=hrc-sweep
#SBATCH --cpus-per-task=2
#SBATCH --output=hrc-sweep-%A_%a.out
set -euo pipefail
: "${JOBS:?set JOBS to the sweep's jobs.txt}"
line=$(sed -n "$((SLURM_ARRAY_TASK_ID + 1))p" "$JOBS")
[ -n "$line" ] || { echo "no line $((SLURM_ARRAY_TASK_ID + 1)) in $JOBS" >&2; exit 1; }
read -ra words <<< "$line"
[ "${words[0]}" = hrc ] || { echo "$JOBS: not an hrc job line: $line" >&2; exit 1; }
models=${HRC_MODELS:-${TMPDIR:-/tmp}/hrc-models-${SLURM_ARRAY_JOB_ID}-${SLURM_ARRAY_TASK_ID}}
exec "${HRC:-hrc}" --models "$models" "${words[@]:1}"
