"""Wall time of the default Geneva-Zurich run, and its hypervolume against 10x the budget.

    python benchmarks/bench_explore.py [--factor 10]

1. ``hlevo run experiments/geneva_zurich.yaml`` as a user runs it (a new process: imports,
   Numba compilation or cache loading, NSGA-II, the edge stage, run folder, report and
   figures), with a cold and then a warm Numba cache: the difference is the compilation;
2. the same experiment with ``factor`` times the generations (same population and seed;
   ``--factor 0``: not run);
3. the hypervolume of both fronts in the same normalised objective box, and their ratio.
"""

import argparse
import dataclasses
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import hlevo
from hlevo.runs.explorer import run_explorer

ROOT = Path(__file__).resolve().parents[1]
EXPERIMENT = ROOT / "experiments" / "geneva_zurich.yaml"


def timed_cli_run(out: Path, cache_dir: Path) -> float:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache_dir)}
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "hlevo.cli", "run", str(EXPERIMENT), "--out", str(out),
                    "--quiet"], check=True, env=env, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def front_hv(exp, run):
    return exp.objectives.hypervolume(run.F)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--factor", type=int, default=10)
    args = parser.parse_args()
    exp = hlevo.load_experiment(EXPERIMENT)
    s = exp.search
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        cold = timed_cli_run(tmp / "cold", tmp / "numba-cache")
        warm = timed_cli_run(tmp / "warm", tmp / "numba-cache")
        default = hlevo.load_run(tmp / "warm")
        hv = front_hv(exp, default)
        if args.factor:
            big = dataclasses.replace(exp, search=dataclasses.replace(
                s, generations=args.factor * s.generations))
            t0 = time.perf_counter()
            large = run_explorer(big, tmp / "large")
            t_large = time.perf_counter() - t0
            hv_large = front_hv(exp, large)
    print(f"Geneva-Zurich, population {s.population_size}, seed {s.seed}, {os.cpu_count()} cores")
    print(f"{'run':<34}{'evaluations':>12}{'wall [s]':>10}{'front':>7}{'hypervolume':>13}")
    print(f"{'default, cold Numba cache':<34}{default.info['n_eval']:>12,}{cold:>10.1f}")
    print(f"{'default, warm Numba cache':<34}{default.info['n_eval']:>12,}{warm:>10.1f}"
          f"{len(default.front):>7}{hv:>13.4f}")
    print(f"compilation (cold - warm): {cold - warm:.1f} s; the warm run's search loop "
          f"{default.info['wall_time_s']:.1f} s, start-up, run folder and figures "
          f"{warm - default.info['wall_time_s']:.1f} s")
    if args.factor:
        print(f"{f'{args.factor}x generations (in process)':<34}{large.info['n_eval']:>12,}"
              f"{t_large:>10.1f}{len(large.front):>7}{hv_large:>13.4f}")
        print(f"hypervolume of the default run: {100 * hv / hv_large:.2f} % of the "
              f"{args.factor}x run ({100 * (1 - hv / hv_large):.2f} % below)")


if __name__ == "__main__":
    main()
