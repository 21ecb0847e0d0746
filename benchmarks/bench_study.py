"""Seed studies and sweeps on Dask: what the seeds agree on, and what the scheduler costs.

    python benchmarks/bench_study.py seeds [--routes geneva_zurich] [--seeds 1-8]
    python benchmarks/bench_study.py sweep [--points 9] [--population 60] [--generations 40]

``seeds``: ``hlevo study`` of each route (default budget) into ``runs/{route}_study`` (finished
seeds are reused): hypervolume spread, the median and worst attainment surfaces against the
best (hypervolume and the largest gap in ``||a||_2``), and the Np range where they differ.

``sweep``: the same small sweep (a 1-D grid of the passive mass on Geneva-Zurich) three ways,
each into a fresh folder, alternated ``--repeat`` times (the best time of each is kept): the
process pool hlevo used before Dask (``ProcessPoolExecutor``, spawn), ``hlevo sweep``
without a scheduler (it starts a local cluster of 2 workers), and ``hlevo sweep
--scheduler`` on an already running LocalCluster of 2 workers; then the scheduler's own
cost per task (no-op tasks on that cluster).
"""

import argparse
import logging
import multiprocessing as mp
import shutil
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

import hlevo
from hlevo.studies.jobs import run_point
from hlevo.studies.study import run_study
from hlevo.studies.sweep import grid, load_sweep, run_sweep

ROOT = Path(__file__).resolve().parents[1]


def _seeds(text):
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def seeds(args):
    for name in args.routes.split(","):
        exp = hlevo.load_experiment(ROOT / "experiments" / f"{name}.yaml")
        t0 = time.perf_counter()
        study = run_study(exp, _seeds(args.seeds), ROOT / "runs" / f"{name}_study")
        wall = time.perf_counter() - t0
        box = study.experiment.objectives
        table = pd.read_csv(study.path / "seeds.csv")
        hv = table.hypervolume
        surf = {n: box.hypervolume(study.surface(n)) for n in ("best", "median", "worst",
                                                               "vorobev")}
        gap = pd.read_csv(study.path / "attainment_gap.csv")
        full = gap[gap.worst_accel_norm.notna()]
        partial = gap[gap.worst_accel_norm.isna()]
        top = full.nlargest(5, "gap_percent")
        print(f"{name}: seeds {args.seeds}, {wall:.0f} s (finished seeds reused)")
        print(f"  hypervolume per seed {hv.min():.4f}..{hv.max():.4f}, mean {hv.mean():.4f}, "
              f"std {hv.std(ddof=1):.5f}, spread {100 * (hv.max() - hv.min()) / hv.max():.2f} %")
        print("  attainment surfaces' hypervolume: " + ", ".join(
            f"{n} {v:.4f}" for n, v in surf.items()))
        print(f"  median / best {100 * surf['median'] / surf['best']:.3f} %, worst / best "
              f"{100 * surf['worst'] / surf['best']:.3f} %")
        print(f"  smallest Np per seed {table.smallest_np.min()}..{table.smallest_np.max()}"
              + (f"; Np {partial.n_parallel.min()}..{partial.n_parallel.max()} reached by "
                 "some seeds only" if len(partial) else ""))
        print(f"  ||a||_2 gap best - worst where every seed reaches: median "
              f"{full.gap_percent.median():.3f} %, largest {top.gap_percent.iloc[0]:.3f} % "
              f"({top.gap.iloc[0]:.3f} m/s^2) at Np {top.n_parallel.iloc[0]}; five largest at "
              f"Np {', '.join(map(str, top.n_parallel))}")
        for lo in range(1, int(full.n_parallel.max()) + 1, 30):  # bands of 30 Np to the end
            hi = lo + 29
            band = full[(full.n_parallel >= lo) & (full.n_parallel <= hi)]
            if len(band):
                print(f"    Np {lo:>3}-{hi:<3}  gap median {band.gap_percent.median():.3f} %  "
                      f"max {band.gap_percent.max():.3f} %")


def _sweep_file(folder, args):
    data = yaml.safe_load((ROOT / "experiments" / "sensitivity.yaml").read_text())
    data["base"] = str(ROOT / "experiments" / "geneva_zurich.yaml")
    data["factors"] = {"m0": {"keys": data["factors"]["m0"]["keys"],
                              "values": [float(v) for v in np.linspace(1, 1.25, args.points)]}}
    data["search"] = {"population_size": args.population, "generations": args.generations}
    path = Path(folder) / "sweep.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def _pool_point(task):  # the process pool's task, as hlevo ran sweep points before Dask
    exp, folder = task
    return run_point(exp, folder)


def sweep(args):
    from distributed import Client, LocalCluster

    tmp = Path(tempfile.mkdtemp(prefix="bench_study_"))
    path = _sweep_file(tmp, args)
    sw, base = load_sweep(path)
    points = grid(sw, base, path)
    print(f"sweep of {len(points)} points (Geneva-Zurich, population {args.population}, "
          f"{args.generations} generations), 2 workers each way, best of {args.repeat}")
    walls = {}

    def timed(label, fn):
        t0 = time.perf_counter()
        out = fn()
        walls[label] = min(walls.get(label, np.inf), time.perf_counter() - t0)
        return out

    def pool_sweep(k):
        with ProcessPoolExecutor(max_workers=2, mp_context=mp.get_context("spawn")) as pool:
            list(pool.map(_pool_point, [(exp, str(tmp / f"pool{k}" / f"point_{i:03d}"))
                                        for i, (_, exp) in enumerate(points)]))

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                      silence_logs=logging.ERROR) as cluster:
        with Client(cluster) as client:  # warm the workers' imports as a running cluster has
            client.gather(client.map(lambda _: __import__("hlevo.explore"), range(2)))
        for k in range(args.repeat):  # alternate the three, keep each one's best time
            timed("process pool (before Dask)", lambda k=k: pool_sweep(k))
            local = timed("hlevo sweep (its own LocalCluster)",
                          lambda k=k: run_sweep(path, tmp / f"local{k}", jobs=2))
            remote = timed("hlevo sweep --scheduler (running cluster)",
                           lambda k=k: run_sweep(path, tmp / f"remote{k}",
                                                 scheduler=cluster.scheduler_address))
        pd.testing.assert_frame_equal(local, remote)
        with Client(cluster) as client:
            n = 500
            t0 = time.perf_counter()
            client.gather(client.map(lambda i: i, range(n), pure=False))
            per_task = (time.perf_counter() - t0) / n
    for label, wall in walls.items():
        print(f"  {label:<42} {wall:7.1f} s  {wall / len(points):6.2f} s per point")
    base_wall = walls["process pool (before Dask)"]
    for label in list(walls)[1:]:
        print(f"  {label}: {walls[label] - base_wall:+.1f} s against the pool "
              f"({(walls[label] - base_wall) / len(points):+.2f} s per point)")
    print(f"  scheduler round trip of a no-op task on the running cluster: "
          f"{1000 * per_task:.1f} ms")
    same = all((tmp / "pool0" / f"point_{i:03d}" / "front.csv").read_bytes()
               == (tmp / "local0" / f"point_{i:03d}" / "front.csv").read_bytes()
               for i in range(len(points)))
    print("  the three give the same fronts, bit for bit" if same and local.equals(remote)
          else "  FRONTS DIFFER")
    shutil.rmtree(tmp)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="what", required=True)
    s = sub.add_parser("seeds")
    s.add_argument("--routes", default="geneva_zurich")
    s.add_argument("--seeds", default="1-8")
    w = sub.add_parser("sweep")
    w.add_argument("--points", type=int, default=9)
    w.add_argument("--population", type=int, default=60)
    w.add_argument("--generations", type=int, default=40)
    w.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args()
    seeds(args) if args.what == "seeds" else sweep(args)


if __name__ == "__main__":
    main()
