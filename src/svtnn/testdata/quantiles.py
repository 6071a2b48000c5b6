"""Generate quantiles.json: numpy's default (type 7, "linear") quantiles on fixed data.

Run from this folder: python3 quantiles.py > quantiles.json
The data come from numpy's PCG64 generator with fixed seeds, so the output is reproducible.
"""
import json

import numpy as np

PROBS = [0.0, 0.01, 0.05, 0.1, 0.25, 1 / 3, 0.5, 0.6180339887, 0.75, 0.9, 0.95, 0.99, 1.0]


def case(name, data):
    data = [float(v) for v in data]
    expected = [float(np.quantile(np.array(data), p)) for p in PROBS]
    return {"name": name, "data": data, "probs": PROBS, "expected": expected}


def main():
    rng = np.random.default_rng(20261213)
    cases = [
        case("gamma_n1000", rng.gamma(shape=3.0, scale=10.0, size=1000)),
        case("lognormal_n37", rng.lognormal(mean=3.0, sigma=0.5, size=37)),
        case("uniform_n2", rng.uniform(10.0, 20.0, size=2)),
        case("single", [42.5]),
        case("ties_n20", rng.integers(1, 5, size=20)),
        case("normal_n101", rng.normal(60.0, 12.0, size=101)),
    ]
    print(json.dumps(cases, indent=1))


if __name__ == "__main__":
    main()
