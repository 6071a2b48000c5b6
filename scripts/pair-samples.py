#!/usr/bin/env python3
"""Pairs one method's realized makespans across two `hrc compare --shard 0/1 --out FILE` files
of the same cases, seed and realizations (a setting changed between the two runs), or two
methods within one file: the mean change over the reference's mean and a two-sided paired
test (normal approximation: n is cases x realizations, thousands), then per case.

    scripts/pair-samples.py A.json "robust 10s" B.json "robust 10s"
"""
import json, math, sys
def load(path):
    return json.load(open(path))["results"]["samples"]
def get(samples, method):
    return {(s["team"], s["case"]): s for s in samples if s["method"] == method}
def pair(a, b):
    ks = sorted(set(a) & set(b))
    d = []; base = []; per = []
    for k in ks:
        x, y = a[k]["makespans"], b[k]["makespans"]
        dd = [u - v for u, v in zip(x, y)]
        d += dd; base += y
        per.append((k[1], sum(dd) / len(dd) / (sum(y) / len(y))))
    n = len(d); m = sum(d) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in d) / (n - 1))
    z = m / (sd / math.sqrt(n)) if sd > 0 else 0.0
    p = math.erfc(abs(z) / math.sqrt(2))
    return m / (sum(base) / len(base)), p, per
fa, ma, fb, mb = sys.argv[1:5]
c, p, per = pair(get(load(fa), ma), get(load(fb), mb))
print(f"{ma} ({fa}) vs {mb} ({fb}): {100*c:+.3f}%  p {p:.3g}")
print("  per case:", " ".join(f"{k}:{100*v:+.2f}%" for k, v in per))
