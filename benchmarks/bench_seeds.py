"""How much the explorer's front moves with the seed: the default run of each route, seeds 1-4.

    python benchmarks/bench_seeds.py [--seeds 1,2,3,4] [--routes geneva_zurich,...]

Per route and seed: hypervolume (in the experiment's fixed box), the smallest pack, the O1
pick's Np and O1, and the wall time; then per route the spread. Finished runs in
``runs/seeds/`` are reused (same stage key), so a rerun only prints.
"""

import argparse
import dataclasses
import time
from pathlib import Path

import numpy as np

import hlevo
from hlevo.runs import store
from hlevo.runs.explorer import run_explorer
from hlevo.search.dominance import pick_designs

ROOT = Path(__file__).resolve().parents[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="1,2,3,4")
    parser.add_argument("--routes", default="geneva_zurich,route_500km,route_1000km")
    args = parser.parse_args()
    seeds = [int(s) for s in args.seeds.split(",")]
    print(f"{'route':<16}{'seed':>5}{'hypervolume':>13}{'smallest Np':>13}{'O1 pick Np':>12}"
          f"{'O1 [MW/min]':>13}{'wall [s]':>10}")
    summary = []
    for name in args.routes.split(","):
        base = hlevo.load_experiment(ROOT / "experiments" / f"{name}.yaml")
        rows = []
        for seed in seeds:
            exp = dataclasses.replace(base, search=dataclasses.replace(base.search, seed=seed))
            folder = ROOT / "runs" / "seeds" / f"{name}_seed{seed}"
            t0 = time.perf_counter()
            run = (hlevo.load_run(folder) if store.reuse(folder, exp, "explorer")[0]
                   else run_explorer(exp, folder))
            wall = time.perf_counter() - t0
            o1 = run.front.loc[{p.name: p.row for p in pick_designs(run.front)}["O1"]]
            rows.append((exp.objectives.hypervolume(run.F), int(run.front.n_parallel.min()),
                         int(o1.n_parallel), float(o1.O1_MW_per_min)))
            print(f"{name:<16}{seed:>5}{rows[-1][0]:>13.4f}{rows[-1][1]:>13}{rows[-1][2]:>12}"
                  f"{rows[-1][3]:>13.3f}{wall:>10.1f}", flush=True)
        hv, small, _, o1 = (np.array(c) for c in zip(*rows))
        summary.append(f"{name:<16} hypervolume {hv.min():.4f}-{hv.max():.4f} "
                       f"({100 * (hv.max() - hv.min()) / hv.max():.1f} % spread), smallest Np "
                       f"{small.min()}-{small.max()}, "
                       f"O1 of the O1 pick {o1.min():.3f}-{o1.max():.3f}")
    print("\n".join(["", f"spread over seeds {args.seeds}:"] + summary))


if __name__ == "__main__":
    main()
