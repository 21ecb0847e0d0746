"""A seed study's folder read back (``hlevo study``, :mod:`hlevo.studies.study`): its
seeds' runs and attainment surfaces (:func:`load_study`), and its median surface as a
front that ``hlevo compare`` reads like a run's (:func:`median_run`)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from ..problem.config import Experiment
from ..problem.schema import ConfigError
from .folder import MedianSurface, Run, load_run
from .store import check_file, read_csv, read_json

__all__ = ["Study", "load_study", "median_run"]


@dataclass(frozen=True, repr=False)
class Study:
    """A study folder: ``info`` (study.json), the seeds' runs, and the attainment surfaces
    (``attainment``: one row per point, ``surface`` best/median/worst/vorobev)."""

    path: Path
    info: dict
    runs: dict[int, Run]
    attainment: pd.DataFrame

    def __repr__(self) -> str:
        return f"Study({str(self.path)!r}: seeds {self.info['seeds']})"

    @property
    def experiment(self) -> Experiment:
        """The experiment of the first seed's run (the seeds differ in ``search.seed`` only)."""
        return next(iter(self.runs.values())).experiment

    def surface(self, name: str) -> np.ndarray:
        """(points, objectives): the minimised objectives of attainment surface ``name``."""
        rows = self.attainment[self.attainment["surface"] == name]
        return rows[self.experiment.objectives.columns].to_numpy(dtype=float)


def load_study(path: str | Path) -> Study:
    """Read a study folder written by ``hlevo study`` (every file checked)."""
    path = Path(path)
    if not (path / "study.json").exists():
        raise ConfigError(path, "", "not a study folder (no study.json)")
    info = read_json(path / "study.json", required=("kind", "seeds", "runs", "objectives"))
    runs = {int(seed): load_run(path / name) for seed, name in info["runs"].items()}
    attainment = read_csv(check_file(path / "attainment.csv", info),
                          required=("surface", "percent"))
    return Study(path, info, runs, attainment)


def median_run(path: str | Path) -> Run:
    """A study's median attainment surface as a front that :mod:`hlevo.review.compare` reads like a
    run's (kind ``study``: its objectives and metrics, no designs behind its points)."""
    study = load_study(path)
    rows = study.attainment[study.attainment["surface"] == "median"].reset_index(drop=True)
    if "n_cells" in rows:  # the pack size of each point, as a run's front has it
        rows["n_parallel"] = np.rint(rows["n_cells"] / study.experiment.n_series).astype(int)
    runs = study.runs.values()
    info = {"kind": MedianSurface.kind, "status": "complete",
            "objectives": study.info["objectives"],
            "seeds": study.info["seeds"],
            "wall_time_s": sum(r.info.get("wall_time_s") or 0 for r in runs),
            "n_eval": sum(r.info.get("n_eval") or 0 for r in runs)}
    return MedianSurface(study.path, rows, info, study.experiment)
