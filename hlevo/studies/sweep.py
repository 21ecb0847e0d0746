"""Parameter sweeps: one explorer run per grid point, and the chosen design across the grid.

A sweep file names a base experiment, factors that scale groups of its numbers, the pick to
follow (a design of :func:`hlevo.search.dominance.pick_designs`) and optional search settings::

    name: sensitivity
    base: geneva_zurich.yaml
    factors:
      k1+k2: {keys: [propulsion.k_motor_kg_per_kW, propulsion.k_inverter_kg_per_kW],
              values: [1.0, 1.5, 2.0]}
    pick: O1
    search: {population_size: 200, generations: 200}

A factor may also be a list of problem files (paths relative to the sweep file) that
replace a part of the experiment, to compare, say, cells on one route::

    factors:
      cell: [../problems/cells/kokam_slpb11543140h5.yaml, ../problems/cells/other_cell.yaml]

(the factor's name says which part: ``route``, ``capsule``, ``cell`` or ``propulsion``; its
value in the summary is the file's name without ``.yaml``).

Each grid point is a complete run folder (``point_000`` ...), so an interrupted sweep loses
only the points in progress and a rerun skips the finished ones. Points run on a Dask
cluster, or on a local one of one worker process per core (:mod:`hlevo.studies.jobs`).
"""

from __future__ import annotations

import dataclasses
import itertools
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from ..problem.config import PARTS, Experiment, as_data, changed, load_experiment, load_part
from ..problem.schema import ConfigError, FromDict, load_yaml
from ..review import figures as plots
from ..runs.folder import load_run
from ..runs.store import folder_lock, write_atomic, write_frame_csv
from ..search.dominance import pick_designs
from .jobs import Task, run_tasks

__all__ = ["Factor", "Sweep", "grid", "load_sweep", "run_sweep"]


@dataclass(frozen=True)
class Factor(FromDict):
    """Scale the numbers at ``keys`` (dotted paths into the experiment) by each of ``values``;
    or, with ``files``, replace the part the factor is named after by each problem file."""

    keys: tuple[str, ...] = ()
    values: tuple[float, ...] = ()
    files: tuple[str, ...] = ()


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
    data = load_yaml(path)
    if isinstance(data, dict) and isinstance(data.get("factors"), dict):
        data = {**data, "factors": {name: {"files": value} if isinstance(value, list) else value
                                    for name, value in data["factors"].items()}}
    sweep = Sweep.from_dict(data, str(path))
    base = load_experiment(path.parent / sweep.base)
    for name, factor in sweep.factors.items():
        if factor.files:
            _check_files(path, name, factor, base)
            continue
        if not factor.keys:
            raise ConfigError(path, f"factors.{name}", "give keys and values (numbers to "
                              f"scale), or a list of {', '.join(PARTS)} files")
        if not factor.values or min(factor.values) <= 0:
            raise ConfigError(path, f"factors.{name}.values", "needs positive scale factors")
        for key in factor.keys:
            part, _, attr = key.partition(".")
            obj = getattr(base, part, None)
            if not dataclasses.is_dataclass(obj) or not isinstance(getattr(obj, attr, None), float):
                raise ConfigError(path, f"factors.{name}.keys", f"{key!r} is not a number of the "
                                  "experiment (write part.key, e.g. capsule.mechanics_mass_kg)")
    changed(base, _search_changes(sweep), str(path))
    for _ in grid(sweep, base, path):  # every point validated before any runs
        pass
    return sweep, base


def _search_changes(sweep: Sweep) -> dict:
    return {f"search.{key}": value for key, value in sweep.search.items()}


def _check_files(path: Path, name: str, factor: Factor, base: Experiment) -> None:
    """A factor of problem files: named after a part, each file one of that part."""
    if name not in PARTS:
        raise ConfigError(path, f"factors.{name}", f"a list of problem files replaces a part "
                          f"of the experiment: name the factor {', '.join(PARTS)}")
    if factor.keys or factor.values:
        raise ConfigError(path, f"factors.{name}", "give a list of files, or keys and values, "
                          "not both")
    for i, ref in enumerate(factor.files):
        try:
            part = load_part(name, path.parent / ref)
            dataclasses.replace(base, **{name: part}).check()
        except ConfigError as exc:
            raise ConfigError(path, f"factors.{name}[{i}]", f"{ref}: not a usable {name} file "
                              f"({exc.key + ': ' if exc.key else ''}{exc.reason})") from None


def _factor_values(sweep: Sweep, path: Path) -> list[list]:
    """Each factor's values: scale factors, or (label, problem part) of each file."""
    return [[(Path(ref).stem, load_part(name, path.parent / ref)) for ref in f.files]
            if f.files else list(f.values) for name, f in sweep.factors.items()]


def grid(sweep: Sweep, base: Experiment, path: str | Path = ".") -> list[tuple[dict, Experiment]]:
    """Every grid point: its factor values (scale factors, or file names) and the experiment.

    ``path``: the sweep file, against which the factors' problem files are found. Every
    point is validated (:func:`hlevo.problem.config.changed`): a factor value that takes a number
    out of its range is a ConfigError naming the factor."""
    base = changed(base, _search_changes(sweep), str(path))
    points = []
    names = list(sweep.factors)
    for i, combo in enumerate(itertools.product(*_factor_values(sweep, Path(path)))):
        exp = changed(base, {"name": f"{sweep.name}_{i:03d}"})
        values = {}
        for name, value in zip(names, combo):
            if isinstance(value, tuple):  # a problem file: (its name, the part)
                values[name], changes = value[0], {name: as_data(value[1])}
            else:
                values[name] = value
                changes = {key: _number_at(base, key) * value for key in sweep.factors[name].keys}
            try:
                exp = changed(exp, changes, str(path))
            except ConfigError as exc:
                raise ConfigError(path, f"factors.{name}", f"value {values[name]}: {exc.key}: "
                                  f"{exc.reason}") from None
        points.append((values, exp))
    return points


def _number_at(experiment: Experiment, key: str) -> float:
    part, attr = key.split(".", 1)
    return getattr(getattr(experiment, part), attr)


def run_sweep(path: str | Path, out: str | Path | None = None, jobs: int | None = None,
              on_progress=None, scheduler: str | None = None) -> pd.DataFrame:
    """Run every grid point (finished ones are kept), then tabulate the chosen design.

    ``scheduler``: a Dask scheduler address; without it a local cluster of ``jobs`` worker
    processes (:func:`hlevo.studies.jobs.run_tasks`, which gives ``on_progress`` its progress)."""
    sweep, base = load_sweep(path)
    with folder_lock(Path(out) if out else Path(sweep.output.format(name=sweep.name))) as folder:
        return _run_points(sweep, base, path, folder, jobs, on_progress, scheduler)


def _run_points(sweep: Sweep, base: Experiment, path, folder: Path, jobs, on_progress,
                scheduler) -> pd.DataFrame:
    """The points of :func:`run_sweep` into ``folder``, then its summary and figures."""
    points = grid(sweep, base, path)
    tasks = [Task(f"point_{i:03d}", exp, folder / f"point_{i:03d}")
             for i, (_, exp) in enumerate(points)]
    run_tasks(tasks, scheduler, jobs, on_progress, unit="point")
    rows = []
    for (values, _), task in zip(points, tasks):
        run = load_run(task.folder)
        picks = {p.name: p for p in pick_designs(run.front)}
        if sweep.pick not in picks:
            raise ConfigError(path, "pick", f"{sweep.pick!r} is not a pick; allowed: "
                              f"{', '.join(picks)}")
        row = run.simulate(picks[sweep.pick].row).metrics
        rows.append({**values, "run": task.folder.name, "pick": sweep.pick, **row})
    table = pd.DataFrame(rows)
    write_frame_csv(folder / "summary.csv", table)
    write_atomic(folder / "summary.md", table.to_markdown(index=False, floatfmt=".4g") + "\n")
    names = list(sweep.factors)
    for metric, name in (("n_cells", "sweep_cells"), ("travel_time_avg_s", "sweep_travel_time")):
        plots.save(plots.sweep_figure(base, table, names, metric, sweep.pick), folder, name)
    return table
