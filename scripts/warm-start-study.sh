#!/usr/bin/env bash
# Warm start against training from scratch after a refit (docs/experiments/field-loop.md).
#
# The field loop's situation: a site has annotated half of its sessions, trained a policy, then
# annotates the rest. Old data = sessions 01-08 of every worker in annotations/campaign.csv,
# new data = the whole campaign. Three runs of the same [train] settings:
#   old      trained from scratch on the fit of the old data,
#   scratch  trained from scratch on the fit of the new data,
#   warm     trained on the fit of the new data, starting from `old` (warm_start = true).
# It prints each run's validation curve (greedy makespan / best rule on the run's own
# validation set, drawn from the new fit for `scratch` and `warm`) and the first iteration at
# which `warm` reaches the best score `scratch` reaches in all its iterations.
#
# Usage: scripts/warm-start-study.sh [ITERATIONS] (default 300); HRC=path/to/hrc overrides
# the binary (default: the dev build `make test` makes). Runs in a temporary folder.
set -euo pipefail
iterations="${1:-300}"
root="$(cd "$(dirname "$0")/.." && pwd)"
hrc="${HRC:-${CARGO_TARGET_DIR:-$root/target}/debug/hrc}"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
mkdir annotations
cp "$root/annotations/workers.csv" annotations/
cp "$root/annotations/campaign.csv" annotations/new.csv
awk -F, 'NR == 1 || $1 ~ /-0[1-8]\.mp4$/' annotations/new.csv > annotations/old.csv

pipeline() { # NAME DATA WARM
  cat > "$1.toml" <<EOF
[pipeline]
name = "$1"
seed = 2026
[ingest]
paths = ["annotations/$2.csv"]
workers_file = "annotations/workers.csv"
[train]
iterations = $iterations
validate_every = 10
checkpoint_every = 50
validation = 32
seed = 2026
warm_start = $3
EOF
}
pipeline old old true
pipeline scratch new false
pipeline warm new true

train() { # NAME
  "$hrc" --quiet ingest --pipeline "$1.toml" > /dev/null
  "$hrc" --quiet fit --pipeline "$1.toml" > /dev/null
  local started=$SECONDS
  "$hrc" --quiet --json train --pipeline "$1.toml" > "$1.json"
  echo "$1: $((SECONDS - started)) s of training" >&2
}
train old
train scratch
train warm

python3 - "$iterations" <<'EOF'
import json, sys
def curve(name):
    data = json.load(open(f"{name}.json"))["data"]
    rows = json.load(open(data["dir"] + "/validation.json"))
    return data, [(r["iteration"], r["validation"]["ratio_to_best_rule"]) for r in rows]
runs = {n: curve(n) for n in ["old", "scratch", "warm"]}
print("iteration  " + "  ".join(f"{n:>8}" for n in runs))
its = sorted({i for _, c in runs.values() for i, _ in c})
for i in its:
    cells = []
    for _, c in runs.values():
        v = dict(c).get(i)
        cells.append(f"{v:8.4f}" if v is not None else " " * 8)
    print(f"{i:9d}  " + "  ".join(cells))
warm_data, warm = runs["warm"]
_, scratch = runs["scratch"]
best_it, best = min(scratch, key=lambda r: (r[1], r[0]))
reach = next((i for i, v in warm if v <= best), None)
print(f"parent of warm: {warm_data.get('warm_start')}")
print(f"scratch's best: {best:.4f} at iteration {best_it} of {sys.argv[1]}")
print(f"warm reaches it at iteration: {reach}")
EOF
