"""The exported policy computes hrc's action log-probabilities (heavy tier, `make test-heavy`).

hrc exports a trained policy (`hrc export policy`) and the states and outputs of its benchmark
batch (`hrc debug export-batch --policy`): the first decision's state and the 216 states of a
PPO update, whose log-probabilities hrc's own forward pass gives. HRC_BIN names the binary,
HRC_MODELS the store (default: the repository's models/).
"""

import json
import os
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
import hrc_policy  # noqa: E402

ROOT = os.path.join(os.path.dirname(__file__), "..", "..")


def hrc(*args):
    binary = os.environ.get("HRC_BIN", os.path.join(ROOT, "target", "debug", "hrc"))
    models = os.environ.get("HRC_MODELS", os.path.join(ROOT, "models"))
    subprocess.run([binary, "--quiet", "--models", models, *args], check=True, capture_output=True)


def test_the_exported_policy_gives_hrcs_log_probabilities(tmp_path):
    hrc("export", "policy", "latest", "--out", str(tmp_path / "policy"))
    hrc("debug", "export-batch", "--policy", "latest", "--out", str(tmp_path / "batch.json"))
    policy = hrc_policy.load(str(tmp_path / "policy"))
    with open(tmp_path / "batch.json", encoding="utf-8") as f:
        batch = json.load(f)
    forward = batch["forward"]
    log_probs, values = policy.forward(hrc_policy.graph_from_json(forward["graph"]))
    want = np.asarray(forward["log_probs"]["data"], dtype=np.float64).reshape(log_probs.shape)
    feasible = want > -1e8
    assert feasible.sum() >= 5
    assert np.abs(log_probs[feasible] - want[feasible]).max() <= 1e-5
    assert np.array_equal(log_probs <= -1e8, ~feasible)
    want_v = np.asarray(forward["values"]["data"]).reshape(values.shape)
    assert np.abs(values - want_v).max() <= 1e-5
    # The 216 states of the PPO update: the log-probability of each action taken, as hrc's
    # rollout recorded it.
    update = batch["update"]
    log_probs, _ = policy.forward(hrc_policy.graph_from_json(update["graph"]))
    actions = np.asarray(update["actions"])
    taken = log_probs[np.arange(len(actions)), actions]
    assert len(actions) == 216
    assert np.abs(taken - np.asarray(update["old_log_probs"])).max() <= 1e-5
    # The same weights as hrc's own export of them beside the batch.
    for name, v in batch["params"].items():
        got = policy.params[name]
        assert list(got.shape) == v["shape"], name
        assert np.array_equal(got.reshape(-1), np.asarray(v["data"], dtype=np.float32)), name


def test_a_mismatched_export_is_refused(tmp_path):
    hrc("export", "policy", "latest", "--out", str(tmp_path / "policy"))
    spec_path = tmp_path / "policy" / "policy.json"
    spec = json.loads(spec_path.read_text())
    spec["tensors"].append({"name": "no.such.weight", "shape": [1]})
    spec_path.write_text(json.dumps(spec))
    try:
        hrc_policy.load(str(tmp_path / "policy"))
    except ValueError as e:
        assert "no.such.weight" in str(e)
    else:
        raise AssertionError("a spec naming a tensor the weights lack was accepted")
