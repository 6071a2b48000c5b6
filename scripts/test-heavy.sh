#!/bin/bash
# The heavy tier (`make test-heavy`): what needs real servers and engines, all on this machine.
#   0. the GPU backend (`--features wgpu`) type-checked and linted, so the device path cannot
#      rot unseen (no GPU needed; 8 min on an empty target folder);
#   1. the Kubernetes manifests in deploy/k8s checked against the API schemas (kubernetes-validate);
#   2. the remote store against a real S3 server (moto's server mode on 127.0.0.1), through the
#      binary: push, pull, verify, kill -9 in a push, a flipped byte, no credential printed;
#      and push/pull throughput of the committed store;
#   3. python/hrc_policy on a policy `hrc export policy` wrote: the same action
#      log-probabilities as hrc on exported states (`hrc debug export-batch --policy`), to 1e-5;
#      a schedule's Microsoft Project XML read back by MPXJ (Java): tasks, resources,
#      assignments, links and times against the schedule JSON; `hrc serve` driven by a
#      Python client (standard library), through kill -9 and a restart;
#   4. a single-node Slurm cluster (slurm-wlm, munge) running a 4-shard team study as a job
#      array against a file:// remote, merged by a dependent job, compared byte for byte with
#      the one-machine study.
# Installs what it needs (Debian packages, a Python venv); needs root for apt and Slurm.
set -euo pipefail
cd "$(dirname "$0")/.."
export CARGO_TARGET_DIR=${CARGO_TARGET_DIR:-target}
venv=${HRC_HEAVY_VENV:-/var/tmp/hrc-heavy-venv}
export DEBIAN_FRONTEND=noninteractive
# Debian packages, with the package lists fetched once when something is missing (a fresh
# machine has none).
apt_updated=
install() {
    [ -n "$apt_updated" ] || { apt-get update -qq >/dev/null; apt_updated=1; }
    apt-get install -y -qq --no-install-recommends "$@" >/dev/null
}
command -v java >/dev/null || install default-jre-headless
if ! "$venv/bin/python" -c 'import moto, kubernetes_validate, numpy, safetensors, pytest, mpxj, jpype' 2>/dev/null; then
    python3 -m venv --help >/dev/null 2>&1 && python3 -c 'import ensurepip' 2>/dev/null || install python3-venv
    python3 -m venv "$venv"
    "$venv/bin/pip" install -q -r scripts/heavy/requirements.txt
fi
cargo build --all-targets

echo "== 0. the wgpu backend, type-checked and linted"
cargo check --features wgpu --lib --bins

echo "== 1. Kubernetes manifests"
"$venv/bin/kubernetes-validate" --strict deploy/k8s/*.yaml

echo "== 2. remote store against moto's S3 server"
HRC_MOTO_SERVER="$venv/bin/moto_server" cargo nextest run --run-ignored only -E 'test(heavy_s3)'
HRC_MOTO_SERVER="$venv/bin/moto_server" scripts/heavy/s3-throughput.sh

echo "== 3. the exported policy in Python (hrc's log-probabilities to 1e-5); MSPDI read by MPXJ; hrc serve from Python"
target=$CARGO_TARGET_DIR; [[ $target = /* ]] || target=$PWD/$target
HRC_BIN=$target/debug/hrc "$venv/bin/python" -m pytest -q python/tests

echo "== 4. a 4-shard team study on a local Slurm cluster"
scripts/heavy/slurm.sh

echo "heavy tier: all passed"
