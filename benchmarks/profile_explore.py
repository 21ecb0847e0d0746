"""Where the explorer's search loop spends its time: the two Numba kernels against the rest.

    python benchmarks/profile_explore.py [--generations 60]

The default Geneva-Zurich experiment with fewer generations, under cProfile, after a short
warm-up run (compilation excluded). Prints the search loop's wall time (run.json's
``wall_time_s``) and the time spent in the arcs' decoding kernel and in the batch kernel.
"""

import argparse
import cProfile
import dataclasses
import pstats
import tempfile
from pathlib import Path

import hlevo
from hlevo.explore import run_explorer

ROOT = Path(__file__).resolve().parents[1]


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=60)
    args = parser.parse_args()
    exp = hlevo.load_experiment(ROOT / "experiments" / "geneva_zurich.yaml")

    def budget(n):
        return dataclasses.replace(exp, search=dataclasses.replace(exp.search, generations=n))

    run_explorer(budget(2), tempfile.mkdtemp())  # compile or load the cache
    profiler = cProfile.Profile()
    profiler.enable()
    run = run_explorer(budget(args.generations), tempfile.mkdtemp())
    profiler.disable()
    stats = pstats.Stats(profiler).stats
    kernel = {name: sum(v[3] for (file, _, fn), v in stats.items()
                        if file.endswith("kernel.py") and fn == name)
              for name in ("current_limited", "batch")}
    loop = run.info["wall_time_s"]
    print(f"Geneva-Zurich, population {exp.search.population_size}, {args.generations} "
          f"generations: search loop {loop:.2f} s (under cProfile)")
    for name, seconds in kernel.items():
        print(f"  kernel.{name:<16} {seconds:6.2f} s  {100 * seconds / loop:5.1f} %")
    print(f"  both kernels            {sum(kernel.values()):6.2f} s  "
          f"{100 * sum(kernel.values()) / loop:5.1f} %")


if __name__ == "__main__":
    main()
