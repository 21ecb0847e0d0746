"""Parameter sweeps: one explorer run per grid point, and the chosen design across the grid.

A sweep file names a base experiment, factors that scale groups of its numbers, the pick to
follow (a design of :func:`hlevo.dominance.pick_designs`) and optional search settings::

    name: sensitivity
    base: geneva_zurich.yaml
    factors:
      k1+k2: {keys: [propulsion.k_motor_kg_per_kW, propulsion.k_inverter_kg_per_kW],
              values: [1.0, 1.5, 2.0]}
    pick: O1
    search: {population_size: 200, generations: 200}

Each grid point is a complete run folder (``point_000`` ...), so an interrupted sweep loses
only the points in progress and a rerun skips the finished ones. Points run in parallel,
one process per core.
"""

from __future__ import annotations

import dataclasses
import itertools
import multiprocessing as mp
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numba
import pandas as pd

from . import plots
from .config import Experiment, load_experiment, scaled
from .dominance import pick_designs
from .explore import run_explorer
from .runs import load_run
from .schema import ConfigError, FromDict, load_yaml
from .store import make_folder, reuse, write_atomic, write_frame_csv

__all__ = ["Factor", "Sweep", "load_sweep", "run_sweep"]


@dataclass(frozen=True)
class Factor(FromDict):
    """Scale the numbers at ``keys`` (dotted paths into the experiment) by each of ``values``."""

    keys: tuple[str, ...]
    values: tuple[float, ...]


@dataclass(frozen=True)
class Sweep(FromDict):
    """A grid of factors over a base experiment."""

    name: str
    base: str
    factors: dict[str, Factor]
    pick: str = "O1"
    search: dict[str, float] = field(default_factory=dict)
    output: str = "runs/{name}"


def load_sweep(path: str | Path) -> tuple[Sweep, Experiment]:
    """Read and check a sweep file and its base experiment."""
    path = Path(path)
    sweep = Sweep.from_dict(load_yaml(path), str(path))
    base = load_experiment(path.parent / sweep.base)
    for name, factor in sweep.factors.items():
        if not factor.values or min(factor.values) <= 0:
            raise ConfigError(path, f"factors.{name}.values", "needs positive scale factors")
        for key in factor.keys:
            part, _, attr = key.partition(".")
            obj = getattr(base, part, None)
            if not dataclasses.is_dataclass(obj) or not isinstance(getattr(obj, attr, None), float):
                raise ConfigError(path, f"factors.{name}.keys", f"{key!r} is not a number of the "
                                  "experiment (write part.key, e.g. capsule.mechanics_mass_kg)")
    try:
        dataclasses.replace(base.search, **sweep.search)
    except TypeError:
        allowed = ", ".join(f.name for f in dataclasses.fields(base.search))
        raise ConfigError(path, "search", f"unknown search setting; allowed: {allowed}") from None
    return sweep, base


def grid(sweep: Sweep, base: Experiment) -> list[tuple[dict, Experiment]]:
    """Every grid point: its factor values and the scaled experiment."""
    search = dataclasses.replace(base.search, **{k: type(getattr(base.search, k))(v)
                                                 for k, v in sweep.search.items()})
    points = []
    names = list(sweep.factors)
    for i, combo in enumerate(itertools.product(*(f.values for f in sweep.factors.values()))):
        exp = dataclasses.replace(base, search=search, name=f"{sweep.name}_{i:03d}")
        for name, value in zip(names, combo):
            for key in sweep.factors[name].keys:
                exp = scaled(exp, key, value)
        points.append((dict(zip(names, combo)), exp))
    return points


def _run_point(args):
    exp, folder = args
    numba.set_num_threads(1)  # one process per core
    if not reuse(folder, exp, "explorer")[0]:
        run_explorer(exp, folder)
    return str(folder)


def run_sweep(path: str | Path, out: str | Path | None = None, jobs: int | None = None,
              on_point=None) -> pd.DataFrame:
    """Run every grid point (finished ones are kept), then tabulate the chosen design."""
    sweep, base = load_sweep(path)
    folder = make_folder(Path(out) if out else Path(sweep.output.format(name=sweep.name)))
    points = grid(sweep, base)
    tasks = [(exp, folder / f"point_{i:03d}") for i, (_, exp) in enumerate(points)]
    jobs = jobs or os.cpu_count() or 1
    # spawn, not fork: a forked child of a process whose Numba threads already run crashes
    with ProcessPoolExecutor(max_workers=jobs, mp_context=mp.get_context("spawn")) as pool:
        for k, done in enumerate(pool.map(_run_point, tasks), 1):
            if on_point is not None:
                on_point(k, len(tasks), done)
    rows = []
    for (values, _), (_, point) in zip(points, tasks):
        run = load_run(point)
        picks = {p.name: p for p in pick_designs(run.front)}
        if sweep.pick not in picks:
            raise ConfigError(path, "pick", f"{sweep.pick!r} is not a pick; allowed: "
                              f"{', '.join(picks)}")
        row = run.simulate(picks[sweep.pick].row).metrics
        rows.append({**values, "run": point.name, "pick": sweep.pick, **row})
    table = pd.DataFrame(rows)
    write_frame_csv(folder / "summary.csv", table)
    write_atomic(folder / "summary.md", table.to_markdown(index=False, floatfmt=".4g") + "\n")
    names = list(sweep.factors)
    for metric, name in (("n_cells", "sweep_cells"), ("travel_time_avg_s", "sweep_travel_time")):
        plots.save(plots.sweep_figure(base, table, names, metric, sweep.pick), folder, name)
    return table
