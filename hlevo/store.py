"""Run folders: what a finished (or interrupted) run leaves on disk, and reading it back.

A run folder holds::

    front.csv            one row per non-dominated feasible design: decision variables,
                         objectives (f:<name>) and every metric of hlevo.simulate
    evaluations.parquet  every evaluated design: generation, decision vector, F, G
    config.yaml          the resolved experiment (problem files inlined)
    run.json             status, seed, versions, config hash, wall time, evaluations, and
                         the hypervolume per generation
    checkpoint.pkl       while a run is unfinished: the state to --resume from
    *.png, *.svg         figures

Every file is written to a temporary name and renamed: a file is whole or absent.
"""

from __future__ import annotations

import dataclasses
import hashlib
import io
import json
import os
import pickle
import platform
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from .config import ConfigError, Experiment, load_experiment
from .model import simulate
from .profile import DesignSpace

__all__ = ["Run", "config_hash", "is_complete", "load_run", "resolved_config", "write_atomic"]

CHECKPOINT = "checkpoint.pkl"


def write_atomic(path: Path, data: bytes | str) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    with open(tmp, "wb") as fh:
        fh.write(data.encode() if isinstance(data, str) else data)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def _plain(value):
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    return value


def resolved_config(experiment: Experiment) -> dict:
    """The experiment as plain data, problem files inlined: loadable by load_experiment."""
    data = dataclasses.asdict(experiment)
    data.pop("source")
    return _plain(data)


def config_hash(experiment: Experiment) -> str:
    """SHA-256 of the resolved experiment (sorted JSON)."""
    text = json.dumps(resolved_config(experiment), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def versions() -> dict:
    out = {"python": platform.python_version()}
    for name in ("hlevo", "numpy", "numba", "pymoo", "scipy", "pandas"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:  # pragma: no cover - running from a source tree
            out[name] = "unknown"
    return out


def write_frame_csv(path: Path, frame: pd.DataFrame) -> None:
    """CSV with every float to 17 significant digits: designs and metrics round-trip exactly."""
    write_atomic(path, frame.to_csv(index=False, float_format="%.17g"))


def write_frame_parquet(path: Path, frame: pd.DataFrame) -> None:
    buf = io.BytesIO()
    frame.to_parquet(buf, index=False)
    write_atomic(path, buf.getvalue())


def write_json(path: Path, data: dict) -> None:
    write_atomic(path, json.dumps(data, indent=2) + "\n")


def write_config(folder: Path, experiment: Experiment) -> None:
    write_atomic(folder / "config.yaml", yaml.safe_dump(resolved_config(experiment), sort_keys=False))


def make_folder(folder: Path, option: str = "--out") -> Path:
    """Create a run folder (and its parents); a file in the way is a user error (of ``option``)."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise ConfigError(folder, option, "is a file, not a folder")
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def save_checkpoint(folder: Path, state) -> None:
    write_atomic(Path(folder) / CHECKPOINT, state.dumps())


def load_checkpoint(folder: Path, experiment: Experiment):
    """The state of an interrupted run in ``folder``, checked against ``experiment``."""
    path = Path(folder) / CHECKPOINT
    if not path.exists():
        done = (Path(folder) / "run.json").exists()
        raise ConfigError(path.parent, "--resume", "the run there is complete: nothing to resume"
                          if done else "no interrupted run to resume (no checkpoint.pkl)")
    with open(path, "rb") as fh:
        state = pickle.load(fh)
    if state.config_hash != config_hash(experiment):
        raise ConfigError(experiment.source, "--resume", f"the experiment differs from the one "
                          f"the run in {folder} started with; resume it unchanged, or start "
                          "a new run without --resume")
    return state


@dataclass
class Run:
    """A run folder read back: the front, its metadata and the experiment it solved."""

    path: Path
    front: pd.DataFrame
    info: dict
    experiment: Experiment

    @property
    def evaluations(self) -> pd.DataFrame:
        """Every evaluated design (generation, decision vector, F, G); a baseline run has
        its per-solve log instead (``solves.csv``)."""
        path = self.path / "evaluations.parquet"
        if not path.exists():
            return pd.read_csv(self.path / "solves.csv")
        return pd.read_parquet(path)

    def accel(self, i: int) -> np.ndarray:
        """Per-step accelerations [m/s^2] of front row ``i``."""
        stored = self.path / "accelerations.npy"  # the baseline's per-step designs
        if stored.exists():
            return np.load(stored)[i]
        space = DesignSpace(self.experiment)
        return space.accel(self.front.loc[i, space.names].to_numpy(dtype=float))[0]

    def simulate(self, i: int):
        """:func:`hlevo.simulate` of front row ``i``."""
        row = self.front.loc[i]
        return simulate(self.experiment, self.accel(i), int(row["n_parallel"]),
                        int(row["n_series"]))


def is_complete(path: str | Path, experiment: Experiment, **info) -> bool:
    """Whether ``path`` holds a finished run of ``experiment`` (same config hash) whose
    run.json also has the given ``info`` values (e.g. ``kind="baseline"``)."""
    try:
        found = load_run(path).info
    except ConfigError:
        return False
    return (found.get("status") == "complete"
            and found.get("config_hash") == config_hash(experiment)
            and all(found.get(k) == v for k, v in info.items()))


def load_run(path: str | Path) -> Run:
    """Read a run folder written by ``hlevo run``."""
    path = Path(path)
    for name in ("front.csv", "run.json", "config.yaml"):
        if not (path / name).exists():
            raise ConfigError(path, "", f"not a run folder (no {name})")
    info = json.loads((path / "run.json").read_text())
    return Run(path, pd.read_csv(path / "front.csv"), info, load_experiment(path / "config.yaml"))
