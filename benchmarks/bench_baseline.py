"""Seconds per weighted-sum solve on a route (default Geneva-Zurich), beside the paper's
35-37 s per solve.

    python benchmarks/bench_baseline.py [--profile steps|spline] [--mu adaptive|monotone ...]
        [--experiment experiments/geneva_zurich.yaml]

Builds the NLP once (timed apart), then solves the experiment's start grid for each of the
paper's nine weights and prints the seconds, iterations and best objective per weight, for
each of IPOPT's barrier-parameter strategies named (hlevo uses adaptive).
"""

import argparse
import time
from pathlib import Path

import numpy as np

import hlevo
from hlevo.references.gradient import WeightedSumNLP

ROOT = Path(__file__).resolve().parents[1]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--profile", default="steps", choices=("steps", "spline"))
    parser.add_argument("--mu", nargs="+", default=["adaptive"], choices=("adaptive", "monotone"))
    parser.add_argument("--experiment", default=str(ROOT / "experiments" / "geneva_zurich.yaml"))
    args = parser.parse_args()
    exp = hlevo.load_experiment(args.experiment)
    cfg = exp.baseline
    best = {}
    for mu in args.mu:
        t0 = time.perf_counter()
        nlp = WeightedSumNLP(exp, args.profile, mu_strategy=mu)
        build = time.perf_counter() - t0
        solves = [nlp.solve(w, a, c) for w in cfg.weights for a in cfg.a_init_m_s2
                  for c in cfg.nsnp_init]
        sec = np.array([s.seconds for s in solves])
        it = np.array([s.iterations for s in solves])
        ok = sum(s.success for s in solves)
        print(f"{exp.route.name}, profile {args.profile}, mu_strategy {mu}: "
              f"{exp.route.n_propelled} propelled steps; NLP built in {build:.2f} s")
        print(f"  {len(solves)} solves ({ok} succeeded): {sec.mean():.2f} s per solve (median "
              f"{np.median(sec):.2f}, max {sec.max():.2f}), {it.mean():.0f} IPOPT iterations on "
              "average")
        best[mu] = {w: min(s.objective for s in solves if s.w == w and s.success)
                    for w in cfg.weights}
    print("best objective Ns Np - w ||a||_2 per weight:")
    print("         w  " + "  ".join(f"{mu:>14}" for mu in best))
    for w in cfg.weights:
        print(f"  {w:8.0e}  " + "  ".join(f"{best[mu][w]:14.6g}" for mu in best))
    print("paper: 35-37 s per solve (3.5 GHz Core i7 laptop)")


if __name__ == "__main__":
    main()
