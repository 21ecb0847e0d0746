"""What the Thevenin cell costs: a population's evaluation and one edge-stage gradient, on
``geneva_zurich_dfn.yaml`` (the LG M50T, two RC pairs) and on the same experiment with the
paper's one-resistance cell (``cell_model: resistance``), in one process.

    python benchmarks/bench_thevenin.py

Prints the best of 5 repeats of: pymoo's F and G of a population of 300 random arc designs
(one kernel call), and the edge stage's linearisation of one design (forward-mode tangents
for the paper's cell; for the Thevenin cell, two designs a gene in one kernel pass).
"""

import sys
from pathlib import Path

import numpy as np

import hlevo
from hlevo.model.spaces import ArcSpace, BlendSpace
from hlevo.problem.config import changed

sys.path.insert(0, str(Path(__file__).parent))
from bench_gradient import best  # noqa: E402  (the best time of repeats, after a warm call)


def main() -> None:
    rc = hlevo.load_experiment("experiments/geneva_zurich_dfn.yaml")
    plain = changed(rc, {"cell_model": "resistance"})
    rng = np.random.default_rng(1)
    rows = {}
    for name, exp in (("one resistance", plain), ("Thevenin, 2 pairs", rc)):
        arcs = ArcSpace(exp)
        lo, hi = arcs.bounds
        X = lo + rng.uniform(size=(300, len(lo))) * (hi - lo)
        X[:, -1] = np.round(X[:, -1])
        t_pop = best(lambda arcs=arcs, X=X: arcs.evaluate(X), 5)
        blend = BlendSpace(exp)
        x = np.append(np.full(blend.n_var - 1, 0.5), 140.0)
        t_lin = best(lambda blend=blend, x=x: blend.linearised(x, 1e-6), 5)
        rows[name] = (t_pop, t_lin, blend.n_var - 1)
    for name, (t_pop, t_lin, genes) in rows.items():
        print(f"{name:<18}  population of 300: {1e3 * t_pop:7.1f} ms   edge gradient "
              f"({genes} genes): {1e3 * t_lin:7.1f} ms")
    (p0, l0, _), (p1, l1, _) = rows.values()
    print(f"Thevenin / one resistance: population {p1 / p0:.2f}x, edge gradient {l1 / l0:.2f}x")


if __name__ == "__main__":
    main()
