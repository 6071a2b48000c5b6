#!/usr/bin/env bash
# hrc's policy benches and the PyTorch twin on the same batch, back to back on this machine,
# both on 2 threads; prints each time and the ratio twin / hrc (> 1: hrc is faster).
#
#   make bench-twin            (needs `pip install -r benches/twin/requirements.txt`)
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-target}"
batch="$(mktemp -d)/batch.json"
python3 -c "import torch" 2>/dev/null || {
    echo "error: PyTorch is missing; run: pip install -r benches/twin/requirements.txt" >&2
    exit 1
}
# One profile for the exporter and the benches (plain rustc: clippy-driver turns MIR
# optimizations off), and the dev-dependencies' features, so nothing builds twice.
export RAYON_NUM_THREADS=2
plain() { env -u RUSTC_WORKSPACE_WRAPPER -u CLIPPY_ARGS "$@"; }
plain cargo build --quiet --profile bench --bins --benches
"$target/release/hrc" --quiet debug export-batch --out "$batch"
plain cargo bench --quiet --bench policy -- --noplot \
    'policy_forward_15x15_batch1_(first_decision|prebuilt)|ppo_update' >/dev/null
twin="$(python3 benches/twin/twin.py "$batch" --threads 2 --json)"
python3 - "$target" "$twin" <<'PY'
import json, sys
target, twin = sys.argv[1], json.loads(sys.argv[2])
def median_s(bench):
    path = f"{target}/criterion/{bench}/new/estimates.json"
    return json.load(open(path))["median"]["point_estimate"] / 1e9
rows = [
    ("forward, batch 1, graph prebuilt", median_s("policy_forward_15x15_batch1_prebuilt"),
     twin["forward_batch1_s"]),
    ("forward, batch 1, graph built from the state", median_s("policy_forward_15x15_batch1_first_decision"),
     twin["forward_batch1_s"]),
    ("PPO update, 216 transitions x 4 epochs", median_s("ppo_update_15x15/216_transitions_4_epochs_minibatch_64"),
     twin["update_216_transitions_4_epochs_s"]),
    ("the same, 2 shards", median_s("ppo_update_15x15/216_transitions_4_epochs_minibatch_64_shards_2"),
     twin["update_216_transitions_4_epochs_s"]),
    ("the same, engine = host", median_s("ppo_update_15x15/216_transitions_4_epochs_minibatch_64_host"),
     twin["update_216_transitions_4_epochs_s"]),
]
print(f"twin matches hrc's forward to {twin['max_abs_diff']:.1e} (torch {twin['torch']}, {twin['threads']} threads)")
for what, hrc, py in rows:
    print(f"{what:<46} hrc {hrc*1e3:9.3f} ms   twin {py*1e3:9.3f} ms   twin/hrc {py/hrc:5.2f}")
PY
