"""Load a policy exported by `hrc export policy ID --out DIR` and run it with numpy.

    import hrc_policy
    policy = hrc_policy.load("DIR")                   # model.safetensors + policy.json
    log_probs, values = policy.forward(graph)         # graph: a dict of numpy arrays

The network is hrc's `src/rl/net/model.rs`, layer for layer: input projections, `layers`
rounds of relation-wise multi-head attention (task <- task along precedence, task <- executor
and executor <- task along feasibility) with a self term and ELU, mean pooling, the
pair-scoring actor over the packed feasible pairs and the tanh critic. A linear layer's weight
is stored [in, out]: y = x W + b. `graph_from_json` reads a state as `hrc debug export-batch`
writes it; on those states the log-probabilities equal hrc's to 1e-5 (python/tests).
"""

import json
import os

import numpy as np
from safetensors.numpy import load_file

__all__ = ["Policy", "load", "graph_from_json", "MASKED"]

#: The logit of an infeasible (task, executor) pair.
MASKED = -1.0e9


def _leaky_relu(x, slope=0.2):
    return np.where(x > 0, x, slope * x)


def _elu(x):
    return np.where(x > 0, x, np.expm1(np.minimum(x, 0)))


def _softmax(x, axis):
    z = x - x.max(axis=axis, keepdims=True)
    e = np.exp(z)
    return e / e.sum(axis=axis, keepdims=True)


def _log_softmax(x, axis):
    z = x - x.max(axis=axis, keepdims=True)
    return z - np.log(np.exp(z).sum(axis=axis, keepdims=True))


class Policy:
    """A policy's weights (by module path) and network sizes."""

    def __init__(self, params, spec):
        self.params = params
        self.spec = spec
        net = spec["net"]
        self.heads = net["heads"]
        self.layers = net["layers"]
        self.hidden = net["hidden"]
        missing = [t["name"] for t in spec["tensors"] if t["name"] not in params]
        if missing:
            raise ValueError(f"model.safetensors lacks {missing[:3]} (not this policy.json's export)")

    def _lin(self, name, x):
        y = x @ self.params[name + ".weight"]
        bias = self.params.get(name + ".bias")
        return y if bias is None else y + bias

    def _relation(self, name, dst, src, adj):
        b, n, d = dst.shape
        k = src.shape[1]
        h = self.heads
        values = self._lin(name + ".value", src).reshape(b, k, h, d // h).transpose(0, 2, 1, 3)
        s_dst = self._lin(name + ".score_dst", dst).transpose(0, 2, 1)[:, :, :, None]
        s_src = self._lin(name + ".score_src", src).transpose(0, 2, 1)[:, :, None, :]
        scores = _leaky_relu(s_dst + s_src) + adj["bias"]
        alpha = _softmax(scores, 3) * adj["keep"]
        out = (alpha @ values).transpose(0, 2, 1, 3).reshape(b, n, d)
        return self._lin(name + ".fuse", out)

    def _relation_sparse(self, name, dst, src, nb):
        b, n, d = dst.shape
        s = src.shape[1]
        h, k = self.heads, nb["k"]
        flat = src.reshape(b * s, d)
        values = self._lin(name + ".value", flat)[nb["index"]].reshape(b, n, k, h, d // h)
        s_src = self._lin(name + ".score_src", flat)[nb["index"]].reshape(b, n, k, h)
        s_dst = self._lin(name + ".score_dst", dst).reshape(b, n, 1, h)
        scores = _leaky_relu(s_dst + s_src) + nb["bias"]
        alpha = _softmax(scores, 2) * nb["keep"]
        out = (alpha[..., None] * values).sum(2).reshape(b, n, d)
        return self._lin(name + ".fuse", out)

    def forward(self, g):
        """Log-probabilities over every (task, executor) pair, [states, tasks x executors],
        and the critic's values, [states], of the states in graph `g`."""
        t = self._lin("task_in", g["task"])
        e = self._lin("exec_in", g["exec"])
        for i in range(self.layers):
            name = f"layers.{i}"
            prec = g["prec"]
            if "dense" in prec:
                p = self._relation(name + ".precedence", t, t, prec["dense"])
            else:
                p = self._relation_sparse(name + ".precedence", t, t, prec)
            t2 = self._lin(name + ".task_self", t) + p + self._relation(
                name + ".task_from_exec", t, e, g["cap"]
            )
            e2 = self._lin(name + ".exec_self", e) + self._relation(
                name + ".exec_from_task", e, t, g["cap_t"]
            )
            t, e = _elu(t2), _elu(e2)
        glob = np.concatenate([t.mean(1, keepdims=True), e.mean(1, keepdims=True)], 2)
        b, n, _ = g["task"].shape
        m = g["exec"].shape[1]
        h = self.hidden
        hid = (
            self._lin("actor_task", t).reshape(b * n, h)[g["pair_task"]]
            + self._lin("actor_exec", e).reshape(b * m, h)[g["pair_exec"]]
            + self._lin("actor_global", glob).reshape(b, h)[g["pair_state"]]
            + self._lin("actor_pair", g["pair"])
        )
        hid = np.tanh(self._lin("actor_hidden", np.tanh(hid)))
        scores = self._lin("actor_out", hid).reshape(-1)
        logits = np.zeros(b * n * m, dtype=scores.dtype)
        np.add.at(logits, g["pair_index"], scores)
        logits = np.where(g["mask"].reshape(b, n * m), logits.reshape(b, n * m), MASKED)
        v = np.tanh(self._lin("critic_hidden", np.tanh(self._lin("critic_in", glob))))
        return _log_softmax(logits, 1), self._lin("critic_out", v).reshape(b)


def load(directory):
    """The policy exported to `directory` (model.safetensors and policy.json)."""
    with open(os.path.join(directory, "policy.json"), encoding="utf-8") as f:
        spec = json.load(f)
    if spec.get("format") != 1:
        raise ValueError(f"{directory}/policy.json: format {spec.get('format')}, expected 1")
    params = load_file(os.path.join(directory, "model.safetensors"))
    return Policy(params, spec)


def _tensor(v, dtype=np.float32):
    return np.asarray(v["data"], dtype=dtype).reshape(v["shape"])


def graph_from_json(j):
    """A state graph as `hrc debug export-batch` writes it (`forward.graph`), as numpy arrays."""
    adj = lambda a: {"bias": _tensor(a["bias"]), "keep": _tensor(a["keep"])}
    if "dense" in j["prec"]:
        prec = {"dense": adj(j["prec"]["dense"])}
    else:
        p = j["prec"]["sparse"]
        prec = {
            "index": _tensor(p["index"], np.int64),
            "bias": _tensor(p["bias"]),
            "keep": _tensor(p["keep"]),
            "k": p["k"],
        }
    return {
        "task": _tensor(j["task"]),
        "exec": _tensor(j["exec"]),
        "pair": _tensor(j["pair"]),
        "pair_index": _tensor(j["pair_index"], np.int64),
        "pair_task": _tensor(j["pair_task"], np.int64),
        "pair_exec": _tensor(j["pair_exec"], np.int64),
        "pair_state": _tensor(j["pair_state"], np.int64),
        "prec": prec,
        "cap": adj(j["cap"]),
        "cap_t": adj(j["cap_t"]),
        "mask": _tensor(j["mask"]) > 0.5,
    }
