"""Designs per second of the batch kernel vs NumPy vectorised over the population, and of
the kernel decoding the explorer's current-limited arcs into accelerations as it simulates.

    python benchmarks/bench_kernel.py [--sizes 1,100,10000]

Geneva-Zurich (2,260 steps). Random in-bounds designs, feasible and not. Both
implementations are first checked to agree; compilation is excluded (warm-up call).
"""

import argparse
import os
import sys
import time
from pathlib import Path

import numba
import numpy as np

import hlevo
from hlevo.model import kernel
from hlevo.model.forward import kernel_params
from hlevo.model.spaces import ArcSpace

sys.path.insert(0, str(Path(__file__).parent))
from numpy_model import simulate_population  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def designs(exp, n, rng):
    lo, hi = exp.route.accel_bounds_m_s2()
    level = np.repeat(rng.uniform(0, 0.5, (n, len(exp.route.zone_steps))), exp.route.zone_steps, 1)
    accel = lo + level * (hi - lo)
    n_cells = 358.0 * rng.integers(10, 120, n)
    return np.ascontiguousarray(accel), n_cells, exp.capsule_mass_kg(n_cells)


def best_time(fn, min_seconds=1.0, max_repeats=50):
    """Best of repeated calls, repeated for at least ``min_seconds`` (noisy machine)."""
    times, start = [], time.perf_counter()
    while len(times) < max_repeats and (not times or time.perf_counter() - start < min_seconds):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--sizes", default="1,100,10000")
    args = parser.parse_args()
    exp = hlevo.load_experiment(ROOT / "experiments" / "geneva_zurich.yaml")
    params = kernel_params(exp)
    bounds = kernel.Bounds(*exp.route.accel_bounds_m_s2(), 0.0)
    rng = np.random.default_rng(0)

    def run_kernel(accel, n_cells, mass):
        raw = np.empty((len(accel), 1, len(kernel.RAW)))
        viol = np.empty((len(accel), 1, len(kernel.VIOLATIONS)))
        kernel.batch(params, kernel.Designs(accel, n_cells, mass, accel), bounds, kernel.ACCEL,
                     raw, viol)
        # the NumPy model has no cell temperature (unmodelled here: NaN)
        return raw[:, 0, :-1], viol[:, 0, :-1]

    accel, n_cells, mass = designs(exp, 64, rng)
    raw_k, viol_k = run_kernel(accel, n_cells, mass)  # compiles (or loads the cache)
    raw_n, viol_n = simulate_population(accel, n_cells, mass, params)
    np.testing.assert_allclose(raw_k, raw_n, rtol=1e-9)
    np.testing.assert_allclose(viol_k, viol_n, rtol=1e-9, atol=1e-12)

    print(f"Geneva-Zurich, {params.n_steps} steps; numba {numba.__version__}, "
          f"{kernel.threads()} threads, {os.cpu_count()} cores")
    print(f"{'population':>10} {'numba designs/s':>16} {'numpy designs/s':>16} {'ratio':>7}")
    for size in [int(s) for s in args.sizes.split(",")]:
        data = designs(exp, size, rng)
        t_k = best_time(lambda data=data: run_kernel(*data))
        t_n = best_time(lambda data=data: simulate_population(*data, params), max_repeats=3)
        print(f"{size:>10} {size / t_k:>16,.0f} {size / t_n:>16,.0f} {t_n / t_k:>6.0f}x")

    space = ArcSpace(exp)  # the explorer's default design space: decoded on the way
    print(f"{'population':>10} {'arcs decoded and simulated/s':>29}")
    for size in [int(s) for s in args.sizes.split(",")]:
        X = rng.random((size, space.n_var))
        X[:, -1] = rng.integers(10, 121, size)
        t_a = best_time(lambda X=X: space.evaluate(X))
        print(f"{size:>10} {size / t_a:>29,.0f}")


if __name__ == "__main__":
    main()
