"""A run folder read back: its front, metadata and experiment, and each design re-simulated.

``hlevo.load_run(path)`` reads what ``hlevo run`` (the explorer, kind ``nsga2``) or
``hlevo baseline`` (the weighted sum, kind ``baseline``, or the epsilon-constraint
reference, kind ``epsilon``) wrote, checking every file it reads (:mod:`hlevo.store`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from .config import Experiment, load_experiment
from .model import METRICS, Simulation, simulate
from .profile import design_space
from .quantities import Objective
from .schema import ConfigError
from .store import check_file, read_csv, read_json, read_npy, read_parquet

__all__ = ["Run", "load_run"]


@dataclass(frozen=True, repr=False)
class Run:
    """A run folder: ``front`` (one row per design), ``info`` (run.json) and the
    ``experiment`` it solved."""

    path: Path
    front: pd.DataFrame
    info: dict
    experiment: Experiment

    def __repr__(self) -> str:
        return (f"Run({str(self.path)!r}: {self.info['kind']}, {self.info['status']}, "
                f"{len(self.front)} designs)")

    @property
    def F(self) -> np.ndarray:
        """(designs, objectives): the front's objectives, each to minimise."""
        return self.front[self.experiment.objectives.columns].to_numpy(dtype=float)

    @property
    def evaluations(self) -> pd.DataFrame:
        """Every evaluated design (generation, decision vector, F, G); a baseline run has
        its per-solve log instead (``solves.csv``)."""
        if self.info["kind"] != "nsga2":
            return read_csv(check_file(self.path / "solves.csv", self.info),
                            required=("w", "status"))
        return read_parquet(check_file(self.path / "evaluations.parquet", self.info))

    def accel(self, i: int) -> np.ndarray:
        """Per-step accelerations [m/s^2] of front row ``i``."""
        if self.info["kind"] != "nsga2":  # the gradient methods store per-step designs
            shape = (len(self.front), self.experiment.route.n_propelled)
            return read_npy(check_file(self.path / "accelerations.npy", self.info), shape)[i]
        space = design_space(self.experiment)
        return space.accel(self.front.loc[i, space.names].to_numpy(dtype=float))[0]

    def simulate(self, i: int) -> Simulation:
        """:func:`hlevo.simulate` of front row ``i``."""
        row = self.front.loc[i]
        return simulate(self.experiment, self.accel(i), int(row["n_parallel"]),
                        int(row["n_series"]))


def load_run(path: str | Path) -> Run:
    """Read a run folder written by ``hlevo run`` or ``hlevo baseline`` (either method).

    Raises :class:`ConfigError` naming the file when the folder is not a run folder or one
    of its files is damaged (truncated, edited).
    """
    path = Path(path)
    for name in ("front.csv", "run.json", "config.yaml"):
        if not (path / name).exists():
            raise ConfigError(path, "", f"not a run folder (no {name})")
    info = read_json(path / "run.json")
    experiment = load_experiment(path / "config.yaml")
    try:
        required = [Objective.parse(name).column for name in info["objectives"]] + list(METRICS)
    except (TypeError, ValueError) as exc:
        raise ConfigError(path / "run.json", "objectives", str(exc)) from None
    if info["kind"] == "nsga2":
        required += design_space(experiment).names
    front = read_csv(check_file(path / "front.csv", info), required=required,
                     whole=("n_series", "n_parallel"))
    return Run(path, front, info, experiment)
