"""Seed studies against the epsilon-constraint references over the whole front.

    python benchmarks/bench_grid.py runs/geneva_zurich_study [runs/route_500km_study ...]
    python benchmarks/bench_grid.py --reference runs/NAME_epsilon runs/NAME_study

For each study folder, against the epsilon-constraint reference at each Np of its grid (the
best ``||a||_2`` of ``hlevo baseline --method epsilon`` there: the run folder
``--reference``, or else the pinned values of the three routes, tests/test_regression.py's
``EPSILON``, quoted in docs/results.md), per seed: the least share of the reference that the
front reaches at any grid Np (the best ``||a||_2`` at or below that Np, as the regression
tier checks it) and where, and the hypervolume; then per grid Np the reference and the range
of the seeds' shares of it.
"""

import argparse
import sys
from pathlib import Path

import pandas as pd

from hlevo.runs.folder import load_run
from hlevo.runs.study import load_study

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from test_regression import EPSILON  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("studies", nargs="+")
    parser.add_argument("--reference", help="an epsilon-constraint run folder")
    args = parser.parse_args()
    for folder in args.studies:
        study = load_study(folder)
        name = study.experiment.name
        if args.reference:
            ref = load_run(args.reference).front
            reference = ref.groupby("n_parallel").accel_norm.max().to_dict()
        else:
            reference = EPSILON[name]
        rows, by_np = [], []
        for seed, run in study.runs.items():
            front = run.front
            shares = {n: front.accel_norm[front.n_parallel <= n].max() / best
                      for n, best in reference.items()}
            by_np.append(shares)
            worst = min(shares, key=shares.get)
            rows.append((seed, 100 * shares[worst], worst,
                         study.experiment.objectives.hypervolume(
                             front[study.experiment.objectives.columns].to_numpy())))
        table = pd.DataFrame(rows, columns=["seed", "least_share_pct", "at_np", "hypervolume"])
        print(f"{name}: seeds {table.seed.min()}..{table.seed.max()}")
        print(table.to_string(index=False, float_format=lambda x: f"{x:.4f}"))
        print(f"  least share of the reference at a grid Np: {table.least_share_pct.min():.2f} %"
              f"; hypervolume {table.hypervolume.min():.4f}..{table.hypervolume.max():.4f}")
        shares = 100 * pd.DataFrame(by_np)
        print(pd.DataFrame({"reference": pd.Series(reference), "share_min_pct": shares.min(),
                            "share_max_pct": shares.max()}).rename_axis("Np").to_string(
                                float_format=lambda x: f"{x:.2f}"))


if __name__ == "__main__":
    main()
