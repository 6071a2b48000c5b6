#!/usr/bin/env python3
"""PyTorch twin of hrc's policy network and PPO update, timed on the batch hrc exports.

    hrc debug export-batch --out batch.json
    python3 benches/twin/twin.py batch.json [--threads 2] [--json]

The network is `src/rl/model.rs` layer for layer (burn's Linear is y = x·W + b with W stored
[in, out]): input projections, 2 rounds of relation-wise 4-head attention (task <- task along
precedence, task <- executor and executor <- task along feasibility) with a self term and ELU,
mean pooling, the pair-scoring actor over the packed feasible pairs and the 2x64 tanh critic.
Before timing, the twin's forward output on the exported state must equal hrc's to 1e-4.

The update is `src/rl/ppo.rs`: 4 epochs over the 216 exported transitions in shuffled
minibatches of 64, clipped surrogate + value loss - entropy bonus, Adam (burn's defaults:
betas 0.9/0.999, eps 1e-5) with each parameter's gradient clipped to norm 0.5 as burn's
GradientClipping::Norm does.
"""

import argparse
import json
import statistics
import sys
import time

import torch
import torch.nn.functional as F

MASKED = -1.0e9


def tensor(v, dtype=torch.float32):
    return torch.tensor(v["data"], dtype=dtype).reshape(v["shape"])


def linear(params, name):
    """An nn.Linear holding hrc's weights (burn stores W as [in, out]; torch as [out, in])."""
    w = tensor(params[name + ".weight"])
    bias = params.get(name + ".bias")
    lin = torch.nn.Linear(w.shape[0], w.shape[1], bias=bias is not None)
    with torch.no_grad():
        lin.weight.copy_(w.T)
        if bias is not None:
            lin.bias.copy_(tensor(bias))
    return lin


class Relation(torch.nn.Module):
    """One relation's multi-head attention (model.rs `Relation`)."""

    def __init__(self, params, name, heads):
        super().__init__()
        self.heads = heads
        self.value = linear(params, name + ".value")
        self.score_src = linear(params, name + ".score_src")
        self.score_dst = linear(params, name + ".score_dst")
        self.fuse = linear(params, name + ".fuse")

    def forward(self, dst, src, adj):
        b, n, d = dst.shape
        k = src.shape[1]
        h = self.heads
        values = self.value(src).reshape(b, k, h, d // h).transpose(1, 2)
        s_dst = self.score_dst(dst).transpose(1, 2).unsqueeze(3)
        s_src = self.score_src(src).transpose(1, 2).unsqueeze(2)
        scores = F.leaky_relu(s_dst + s_src, 0.2) + adj["bias"]
        alpha = torch.softmax(scores, dim=3) * adj["keep"]
        return self.fuse((alpha @ values).transpose(1, 2).reshape(b, n, d))

    def sparse(self, dst, src, nb):
        """Attention over each node's listed neighbours (model.rs `forward_sparse`)."""
        b, n, d = dst.shape
        s = src.shape[1]
        h, k = self.heads, nb["k"]
        flat = src.reshape(b * s, d)
        values = self.value(flat)[nb["index"]].reshape(b, n, k, h, d // h)
        s_src = self.score_src(flat)[nb["index"]].reshape(b, n, k, h)
        s_dst = self.score_dst(dst).reshape(b, n, 1, h)
        scores = F.leaky_relu(s_dst + s_src, 0.2) + nb["bias"]
        alpha = torch.softmax(scores, dim=2) * nb["keep"]
        return self.fuse((alpha.unsqueeze(4) * values).sum(2).reshape(b, n, d))


class Layer(torch.nn.Module):
    """One attention round over the three relations (model.rs `GatLayer`)."""

    def __init__(self, params, name, heads):
        super().__init__()
        self.task_self = linear(params, name + ".task_self")
        self.exec_self = linear(params, name + ".exec_self")
        self.precedence = Relation(params, name + ".precedence", heads)
        self.task_from_exec = Relation(params, name + ".task_from_exec", heads)
        self.exec_from_task = Relation(params, name + ".exec_from_task", heads)

    def forward(self, t, e, g):
        t2 = (
            self.task_self(t)
            + (
                self.precedence(t, t, g["prec"]["dense"])
                if "dense" in g["prec"]
                else self.precedence.sparse(t, t, g["prec"])
            )
            + self.task_from_exec(t, e, g["cap"])
        )
        e2 = self.exec_self(e) + self.exec_from_task(e, t, g["cap_t"])
        return F.elu(t2), F.elu(e2)


class Twin(torch.nn.Module):
    """The policy (model.rs `Policy`), with hrc's weights."""

    def __init__(self, net, params):
        super().__init__()
        names = [
            "task_in", "exec_in", "actor_task", "actor_exec", "actor_global", "actor_pair",
            "actor_hidden", "actor_out", "critic_in", "critic_hidden", "critic_out",
        ]
        for name in names:
            setattr(self, name, linear(params, name))
        self.layers = torch.nn.ModuleList(
            [Layer(params, f"layers.{i}", net["heads"]) for i in range(net["layers"])]
        )
        self.hidden = net["hidden"]

    def forward(self, g):
        t = self.task_in(g["task"])
        e = self.exec_in(g["exec"])
        for layer in self.layers:
            t, e = layer(t, e, g)
        glob = torch.cat([t.mean(1, keepdim=True), e.mean(1, keepdim=True)], 2)
        b, n, _ = g["task"].shape
        m = g["exec"].shape[1]
        h = self.hidden
        hid = (
            self.actor_task(t).reshape(b * n, h)[g["pair_task"]]
            + self.actor_exec(e).reshape(b * m, h)[g["pair_exec"]]
            + self.actor_global(glob).reshape(b, h)[g["pair_state"]]
            + self.actor_pair(g["pair"])
        )
        hid = torch.tanh(self.actor_hidden(torch.tanh(hid)))
        scores = self.actor_out(hid).reshape(-1)
        logits = torch.zeros(b * n * m).index_add(0, g["pair_index"], scores).reshape(b, n * m)
        logits = logits.masked_fill(~g["mask"], MASKED)
        v = torch.tanh(self.critic_hidden(torch.tanh(self.critic_in(glob))))
        return torch.log_softmax(logits, 1), self.critic_out(v).reshape(b)


def graph(j):
    adj = lambda a: {"bias": tensor(a["bias"]), "keep": tensor(a["keep"])}
    if "dense" in j["prec"]:
        prec = {"dense": adj(j["prec"]["dense"])}
    else:
        p = j["prec"]["sparse"]
        prec = {
            "sparse": True,
            "index": tensor(p["index"], torch.long),
            "bias": tensor(p["bias"]),
            "keep": tensor(p["keep"]),
            "k": p["k"],
        }
    return {
        "task": tensor(j["task"]),
        "exec": tensor(j["exec"]),
        "pair": tensor(j["pair"]),
        "pair_index": tensor(j["pair_index"], torch.long),
        "pair_task": tensor(j["pair_task"], torch.long),
        "pair_exec": tensor(j["pair_exec"], torch.long),
        "pair_state": tensor(j["pair_state"], torch.long),
        "prec": prec,
        "cap": adj(j["cap"]),
        "cap_t": adj(j["cap_t"]),
        "mask": tensor(j["mask"]).bool(),
    }


def minibatch(g, states, n, m):
    """The sub-graph of `states` (one problem: structure tensors broadcast, pairs re-indexed)."""
    keep = torch.isin(g["pair_state"], states)
    remap = torch.full((g["task"].shape[0],), -1, dtype=torch.long)
    remap[states] = torch.arange(len(states))
    ps = remap[g["pair_state"][keep]]
    local_task = g["pair_task"][keep] % n
    local_exec = g["pair_exec"][keep] % m
    local_pair = g["pair_index"][keep] % (n * m)
    # Precedence slots of the chosen states, their source rows moved to the states' new places
    # (a dense adjacency of one problem broadcasts as it is).
    prec = dict(g["prec"])
    if "sparse" in prec:
        k = prec["k"]
        slots = prec["index"].reshape(-1, n * k)[states]
        prec["index"] = (remap[slots // n] * n + slots % n).reshape(-1)
    out = dict(g)
    out.update(
        prec=prec,
        task=g["task"][states],
        exec=g["exec"][states],
        mask=g["mask"][states],
        pair=g["pair"][keep],
        pair_state=ps,
        pair_task=ps * n + local_task,
        pair_exec=ps * m + local_exec,
        pair_index=ps * n * m + local_pair,
    )
    return out


def update(model, opt, g, u, n, m, gen):
    cfg = u["ppo"]
    actions = torch.tensor(u["actions"], dtype=torch.long)
    old = torch.tensor(u["old_log_probs"])
    adv_all = torch.tensor(u["advantages"])
    ret_all = torch.tensor(u["returns"])
    total = len(actions)
    for _ in range(cfg["epochs"]):
        order = torch.randperm(total, generator=gen)
        for start in range(0, total, cfg["minibatch"]):
            idx = order[start : start + cfg["minibatch"]]
            mb = minibatch(g, idx, n, m)
            adv = adv_all[idx]
            adv = (adv - adv.mean()) / (adv.std(unbiased=False) + 1e-8)
            lp, values = model(mb)
            new = lp.gather(1, actions[idx].unsqueeze(1)).reshape(-1)
            log_ratio = new - old[idx]
            ratio = log_ratio.exp()
            surr = torch.min(ratio * adv, ratio.clamp(1 - cfg["clip"], 1 + cfg["clip"]) * adv)
            policy_loss = -surr.mean()
            value_loss = (values - ret_all[idx]).pow(2).mean()
            entropy = -(lp.exp() * lp).sum(1).mean()
            loss = policy_loss + cfg["value_coef"] * value_loss - cfg["entropy_coef"] * entropy
            opt.zero_grad()
            loss.backward()
            for p in model.parameters():
                torch.nn.utils.clip_grad_norm_([p], cfg["max_grad_norm"])
            opt.step()


def timed(f, repeat, warmup=3):
    for _ in range(warmup):
        f()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("batch", help="the JSON of `hrc debug export-batch`")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json", action="store_true", help="print the timings as JSON")
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    doc = json.load(open(args.batch))
    n, m = doc["subtasks"], doc["executors"]
    model = Twin(doc["net"], doc["params"])
    used = sum(p.numel() for p in model.parameters())
    exported = sum(len(v["data"]) for v in doc["params"].values())
    if used != exported:
        sys.exit(f"the twin uses {used} parameters of the {exported} hrc exported")

    fwd = doc["forward"]
    g1 = graph(fwd["graph"])
    with torch.no_grad():
        lp, v = model(g1)
    want_lp, want_v = tensor(fwd["log_probs"]), tensor(fwd["values"])
    feasible = g1["mask"]
    err = max(
        (lp[feasible] - want_lp[feasible]).abs().max().item(),
        (v - want_v).abs().max().item(),
    )
    if err > 1e-4:
        sys.exit(f"the twin's forward pass differs from hrc's by {err:.2e} (> 1e-4): not timing it")

    def forward():
        with torch.inference_mode():
            model(g1)

    forward_s = timed(forward, repeat=200)
    u = doc["update"]
    gu = graph(u["graph"])
    opt = torch.optim.Adam(model.parameters(), lr=u["ppo"]["lr"], betas=(0.9, 0.999), eps=1e-5)
    gen = torch.Generator().manual_seed(0)
    update_s = timed(lambda: update(model, opt, gu, u, n, m, gen), repeat=10, warmup=1)
    out = {
        "max_abs_diff": err,
        "threads": args.threads,
        "forward_batch1_s": forward_s,
        "update_216_transitions_4_epochs_s": update_s,
        "torch": torch.__version__,
    }
    if args.json:
        print(json.dumps(out))
    else:
        print(f"twin matches hrc's forward to {err:.1e}")
        print(f"forward, batch 1: {forward_s * 1e3:.3f} ms (median of 200)")
        print(f"PPO update, 216 transitions x 4 epochs: {update_s * 1e3:.1f} ms (median of 10)")


if __name__ == "__main__":
    main()
