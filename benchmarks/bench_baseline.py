"""Seconds per weighted-sum solve on Geneva-Zurich, beside the paper's 35-37 s per solve.

    python benchmarks/bench_baseline.py [--profile steps|spline]

Builds the NLP once (timed apart), then solves the experiment's start grid for each of the
paper's nine weights and prints the seconds and iterations per solve.
"""

import argparse
import time
from pathlib import Path

import numpy as np

import hlevo
from hlevo.baseline import WeightedSumNLP

ROOT = Path(__file__).resolve().parents[1]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--profile", default="steps", choices=("steps", "spline"))
    args = parser.parse_args()
    exp = hlevo.load_experiment(ROOT / "experiments" / "geneva_zurich.yaml")
    t0 = time.perf_counter()
    nlp = WeightedSumNLP(exp, args.profile)
    build = time.perf_counter() - t0
    cfg = exp.baseline
    solves = [nlp.solve(w, a, c) for w in cfg.weights for a in cfg.a_init_m_s2
              for c in cfg.nsnp_init]
    sec = np.array([s.seconds for s in solves])
    it = np.array([s.iterations for s in solves])
    ok = sum(s.success for s in solves)
    print(f"Geneva-Zurich, profile {args.profile}: {nlp._n} propelled steps; NLP built in "
          f"{build:.2f} s")
    print(f"{len(solves)} solves ({ok} succeeded): {sec.mean():.2f} s per solve (median "
          f"{np.median(sec):.2f}, max {sec.max():.2f}), {it.mean():.0f} IPOPT iterations on average")
    print("paper: 35-37 s per solve (3.5 GHz Core i7 laptop)")


if __name__ == "__main__":
    main()
