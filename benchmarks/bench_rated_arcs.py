"""What the arcs' decoding gains by keeping each arc within the propulsion's rating.

    python benchmarks/bench_rated_arcs.py [--experiment experiments/geneva_zurich_rated.yaml]

Runs the explorer twice on a rated experiment (same seed and budget): as shipped, where an
arc at current share 1 is the largest acceleration the cell current *and the rating* allow,
and with the rating left out of the decoding (the simulation still enforces it, so a capped
design must be found through lower current shares). Prints each front's extent and
hypervolume, and the best ||a||_2 of each at a few pack sizes.
"""

import argparse
import dataclasses
import tempfile
from pathlib import Path

import hlevo
from hlevo.model.forward import current_limited_accel, evaluate
from hlevo.model.spaces import ArcSpace
from hlevo.runs.explorer import run_explorer

ROOT = Path(__file__).resolve().parents[1]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--experiment",
                        default=str(ROOT / "experiments" / "geneva_zurich_rated.yaml"))
    args = parser.parse_args()
    exp = hlevo.load_experiment(args.experiment)
    unrated = dataclasses.replace(exp, propulsion=dataclasses.replace(
        exp.propulsion, max_traction_power_MW=None, max_thrust_kN=None))
    shipped = ArcSpace.evaluate

    def unrated_decoding(space, X):  # the arcs decoded without the rating, then simulated
        n_parallel = space.n_parallel(X)
        return evaluate(space.experiment, current_limited_accel(unrated, space.shares(X),
                                                                 n_parallel), n_parallel)

    fronts = {}
    with tempfile.TemporaryDirectory() as tmp:
        for label, patched in (("rating in the decoding", False),
                               ("rating left out of the decoding", True)):
            if patched:
                ArcSpace.evaluate = unrated_decoding
            try:
                run = run_explorer(exp, Path(tmp) / label.replace(" ", "_"))
            finally:
                ArcSpace.evaluate = shipped
            f = run.front
            fronts[label] = f
            print(f"{label:<32} {len(f):>3} designs, Np {f.n_parallel.min()}..{f.n_parallel.max()} "
                  f"({f.n_cells.min():,}..{f.n_cells.max():,} cells), ||a||_2 "
                  f"{f.accel_norm.min():.2f}..{f.accel_norm.max():.2f} m/s^2, peak traction "
                  f"power up to {f.peak_traction_power_W.max() / 1e6:.3f} MW, hypervolume "
                  f"{exp.objectives.hypervolume(run.F):.4f}")
    print(f"{'Np':>4}" + "".join(f"{label:>34}" for label in fronts))
    for n in (17, 30, 36, 40, 47, 50, 56):
        row = [f.accel_norm[f.n_parallel == n] for f in fronts.values()]
        print(f"{n:>4}" + "".join(f"{r.iloc[0]:>34.3f}" if len(r) else f"{'-':>34}" for r in row))


if __name__ == "__main__":
    main()
