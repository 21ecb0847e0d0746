"""Run folders on disk: atomic writes, the one writer of run.json, reuse keys, checked reads.

A run folder holds::

    front.csv            one row per design of the front: decision variables, objectives
                         (f:<name>) and every metric of hlevo.simulate
    evaluations.parquet  the explorer's every evaluated design: generation, X, F, G
    solves.csv           the baseline's every NLP solve; accelerations.npy its designs
    config.yaml          the resolved experiment (problem files inlined)
    run.json             kind, status, the stage's reuse key, versions, wall time, ...
    checkpoint.pkl       while a run is unfinished: the state to --resume from, and its
    checkpoint.*.npz     evaluations, a file per checkpoint (those since the one before)
    diagnosis.md         the explorer's, when no design is feasible: what fails, what to relax
    report.md, picks.csv the design-review report and its picks (hlevo report)
    summary.md           the report's one page (summary.png: the same for a slide)
    *.png, *.svg         figures

Every file is written to a temporary name and renamed, so a file is whole or absent; every
file is checked when read, and a damaged one is a :class:`ConfigError` naming it.

**Reuse.** A finished run is reused (by ``hlevo reproduce`` and ``hlevo sweep``) only when
its key matches: the experiment sections its stage reads (:data:`STAGE_INPUTS`; never
``output``) and the code version of the modules that compute its results
(:func:`code_version`), so that a changed budget of the explorer does not rerun the
baseline, and a changed model reruns both.
"""

from __future__ import annotations

import ast
import copy
import hashlib
import importlib.util
import io
import json
import os
import pickle
import platform
import signal
import time
from contextlib import contextmanager
from functools import cache
from importlib import metadata
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

try:
    import fcntl
except ImportError:  # pragma: no cover - Windows: folders are not locked
    fcntl = None

from ..problem.config import Experiment, as_data
from ..model.spaces import ArcSpace, BlendSpace, SplineSpace
from ..problem.schema import ConfigError

__all__ = ["CHECKPOINT", "LOCK", "RUN_FILES", "STAGE_INPUTS", "STAGE_KINDS",            "check_file", "clear_run_folder", "code_version", "folder_lock", "make_folder",
           "read_csv", "read_json", "read_npy", "read_parquet", "remove_checkpoint",
           "resolved_config", "reuse",
           "sha256_of", "stage_key", "stage_modules", "write_atomic",
           "write_config", "write_frame_csv", "write_frame_parquet", "write_run_info"]

CHECKPOINT = "checkpoint.pkl"

#: The experiment's sections that decide each stage's results (``a.b``: key b of a): the
#: problem, with service sizing (cell temperature, end of life, margins), then its own.
_SERVICE = ("thermal", "ageing", "margins")
_PROBLEM = ("route", "capsule", "cell", "propulsion", "pack", *_SERVICE)
STAGE_INPUTS = {
    "explorer": (*_PROBLEM, "search.population_size", "search.generations", "search.seed",
                 "search.profile", "search.knots", "search.arcs", "search.objectives",
                 "search.edge_packs", "search.edge_knots", "search.edge_iterations",
                 "search.edge_samples", "search.edge_starts"),
    "baseline": (*_PROBLEM, "baseline.weights", "baseline.a_init_m_s2", "baseline.nsnp_init",
                 "baseline.profile", "baseline.max_iter", "search.objectives", "search.knots"),
    "epsilon": (*_PROBLEM, "baseline.a_init_m_s2", "baseline.max_iter", "search.objectives"),
}
#: Each stage's module and the packages it relies on. Its results are computed by that
#: module and every hlevo module it imports, directly or not (:func:`stage_modules`).
_STAGE_CODE = {"explorer": ("runs.explorer", ("pymoo",)),
               "baseline": ("runs.gradient", ("casadi",)),
               "epsilon": ("runs.gradient", ("casadi",))}
#: run.json's ``kind`` of each stage's folder (:data:`hlevo.runs.KINDS` reads them back).
STAGE_KINDS = {"explorer": "nsga2", "baseline": "baseline", "epsilon": "epsilon"}


# ----------------------------------------------------------------------------- writing


def write_atomic(path: Path, data: bytes | str) -> None:
    """Write ``data`` to ``path`` through a temporary file and a rename: the file is whole
    or as it was. A write the system refuses (a full disk, no permission) is a one-line
    :class:`ConfigError` naming the file, and leaves no temporary file."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        with open(tmp, "wb") as fh:
            fh.write(data.encode() if isinstance(data, str) else data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise ConfigError(path, "", f"cannot be written ({exc.strerror or exc}); the files "
                          "written before it are intact") from None


def write_frame_csv(path: Path, frame: pd.DataFrame) -> None:
    """CSV with every float to 17 significant digits: designs and metrics round-trip exactly."""
    write_atomic(path, frame.to_csv(index=False, float_format="%.17g"))


def write_frame_parquet(path: Path, frame: pd.DataFrame) -> None:
    buf = io.BytesIO()
    frame.to_parquet(buf, index=False)
    write_atomic(path, buf.getvalue())


def write_npy(path: Path, array: np.ndarray) -> None:
    buf = io.BytesIO()
    np.save(buf, array)
    write_atomic(path, buf.getvalue())


def make_folder(folder: Path, option: str = "--out") -> Path:
    """Create a run folder (and its parents); a file in the way is a user error (of ``option``)."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise ConfigError(folder, option, "is a file, not a folder")
    folder.mkdir(parents=True, exist_ok=True)
    return folder


#: What a run writes into its folder (figures aside): :func:`clear_run_folder` removes these.
RUN_FILES = ("front.csv", "evaluations.parquet", "solves.csv", "accelerations.npy", "config.yaml",
             "run.json", CHECKPOINT, "diagnosis.md", "report.md", "summary.md", "report.html",
             "picks.csv")


#: The lock file of a folder being written (:func:`folder_lock`).
LOCK = ".hlevo.lock"
#: The lock files this process holds (:func:`folder_lock`).
_held: set = set()


def _drop_held() -> None:
    """In a forked child: close its copies of the held lock files (the lock stays the
    parent's), so that a run's processes never hold its folder after it ended; a killed
    run's children end a moment after it, and the next run would find it held."""
    for fh in _held:
        fh.close()
    _held.clear()


os.register_at_fork(after_in_child=_drop_held)


@contextmanager
def folder_lock(folder: Path):
    """Hold ``folder`` for one writer while the block runs: an OS lock (``flock``) on its
    lock file, which names the process, host and start. A second writer is refused in one
    line naming the holder; the OS releases the lock when its process ends in any way, a
    SIGKILL included, so a killed run never blocks the next (the processes it forked do not
    hold it: :func:`_drop_held`). (Where ``fcntl`` is missing, Windows, folders are not
    locked.)"""
    folder = make_folder(folder)
    path = folder / LOCK
    try:
        fh = open(path, "a+b", buffering=0)  # unbuffered: closing it never writes
    except OSError as exc:
        raise ConfigError(path, "", f"cannot be written ({exc.strerror or exc})") from None
    try:
        if fcntl is not None:
            try:
                fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                fh.seek(0)
                holder = fh.read().decode(errors="replace").strip() or "another process"
                raise ConfigError(folder, "", f"is being written by {holder}: wait for it to "
                                  "finish, or stop it, or choose another folder") from None
        try:  # who holds it, for a second writer's message: a courtesy, the lock holds anyway
            fh.seek(0)
            fh.truncate()
            fh.write(f"process {os.getpid()} on {platform.node()} since "
                     f"{time.strftime('%Y-%m-%d %H:%M:%S')}\n".encode())
        except OSError:
            pass
        _held.add(fh)
        yield folder
    finally:
        _held.discard(fh)
        fh.close()  # releases the lock


def clear_run_folder(folder: Path, option: str = "--force") -> None:
    """Remove the files a run wrote into ``folder`` (:data:`RUN_FILES`, figures, exports):
    only in a folder that holds a run (``run.json`` or a checkpoint); other files stay."""
    folder = Path(folder)
    if not folder.is_dir():
        return
    if not ((folder / "run.json").exists() or (folder / CHECKPOINT).exists()):
        if any(p.name != LOCK for p in folder.iterdir()):
            raise ConfigError(folder, option, "is not a run folder (no run.json or "
                              f"{CHECKPOINT}): not clearing it; choose another folder")
        return
    for path in folder.iterdir():
        if path.is_file() and (path.name in RUN_FILES or path.suffix in (".png", ".svg")
                               or path.name.startswith(("profile_", "checkpoint."))):
            path.unlink()


def resolved_config(experiment: Experiment) -> dict:
    """The experiment as plain data, problem files inlined: loadable by load_experiment.
    The profile families' sizes per zone (``search.knots``, ``arcs``, ``edge_knots``) are
    written as this version resolves them, defaults included, so that a run folder's
    designs still decode when a default changes."""
    data = as_data(experiment)
    data["search"].update(knots=SplineSpace(experiment).knots, arcs=ArcSpace(experiment).arcs,
                          edge_knots=BlendSpace(experiment).knots)
    return data


def write_config(folder: Path, experiment: Experiment) -> None:
    """``config.yaml``: the resolved experiment; a comment on top names its source and the
    ``--set`` overrides (already in the values below it)."""
    head = f"# resolved from {experiment.source}\n" if experiment.source else ""
    head += "".join(f"# --set {key}={json.dumps(value)}\n" for key, value in experiment.overrides)
    write_atomic(Path(folder) / "config.yaml",
                 head + yaml.safe_dump(resolved_config(experiment), sort_keys=False))


def versions() -> dict:
    out = {"python": platform.python_version()}
    for name in ("hlevo", "numpy", "numba", "pymoo", "scipy", "pandas", "casadi"):
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:  # pragma: no cover - running from a source tree
            out[name] = "unknown"
    return out


def sha256_of(path: Path) -> str:
    """SHA-256 of a file's bytes (hex): what run.json records of each result file."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def write_run_info(folder: Path, experiment: Experiment, stage: str, status: str,
                   files: tuple[str, ...], key_extra: dict | None = None, **fields) -> dict:
    """Write ``run.json``, the one place that does: the run's kind and status, the
    experiment file, the stage's reuse key (with ``key_extra``, inputs given besides the
    experiment), package versions, the SHA-256 of each of the result ``files`` already
    written (checked on read), then ``fields``."""
    folder = Path(folder)
    info = {"kind": STAGE_KINDS[stage], "status": status, "experiment": str(experiment.source),
            "overrides": {k: v for k, v in experiment.overrides},
            "objectives": list(experiment.search.objectives),
            "key": stage_key(experiment, stage, key_extra), "versions": versions(),
            "files": {name: sha256_of(folder / name) for name in files}, **fields}
    write_atomic(folder / "run.json", json.dumps(info, indent=2) + "\n")
    return info


def check_file(path: Path, info: dict) -> Path:
    """``path`` if it is the very file its run wrote (its SHA-256 in run.json)."""
    path = Path(path)
    if not path.exists():
        raise ConfigError(path, "", "missing from its run folder")
    expected = info.get("files", {}).get(path.name)
    if expected is not None and sha256_of(path) != expected:
        raise _damaged(path, "differs from the file its run wrote (SHA-256 in run.json)")
    return path


# ----------------------------------------------------------------------------- reuse keys


def _statements(nodes):
    """Every statement in ``nodes`` and in their blocks (bodies, branches, handlers, cases)
    at any depth: where imports and docstrings can be, without walking the expressions."""
    for node in nodes:
        if isinstance(node, ast.stmt):
            yield node
        for block in ("body", "orelse", "finalbody", "handlers", "cases"):
            yield from _statements(getattr(node, block, ()))


def _strip_docstring(node: ast.AST) -> None:
    body = node.body
    if (body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant)
            and isinstance(body[0].value.value, str)):
        node.body = body[1:] or [ast.Pass()]


def _imported(module: str, node: ast.ImportFrom) -> list[str]:
    """The hlevo modules (dotted, under ``hlevo``) that ``node`` in ``module`` imports:
    ``from .x import y`` and ``from ..pkg.x import y`` name module ``x``; ``from . import x``
    and ``from ..pkg import x`` name module ``x`` of the package (no package of hlevo
    exports anything else)."""
    if node.level == 0:
        return []
    parts = module.split(".")
    target = ".".join(parts[:len(parts) - node.level] + (node.module or "").split(".")).strip(".")
    spec = importlib.util.find_spec(f"hlevo.{target}") if target else None
    if node.module and (spec is None or spec.submodule_search_locations is None):
        return [target]
    return [f"{target}.{a.name}".lstrip(".") for a in node.names]


@cache
def _parsed(module: str) -> tuple[frozenset[str], str]:
    """A module's code, parsed once: the hlevo modules it imports anywhere in it
    (:func:`_imported`), and the SHA-256 of its syntax tree without docstrings, so that
    comments, docstrings and layout do not count, and every change of what it computes
    does."""
    tree = ast.parse(_source(module))
    found = set()
    for node in list(_statements([tree])):
        if isinstance(node, ast.ImportFrom):
            found.update(_imported(module, node))
        elif isinstance(node, (ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            _strip_docstring(node)
    _strip_docstring(tree)
    return frozenset(found), hashlib.sha256(ast.dump(tree).encode()).hexdigest()


def _source(module: str) -> str:
    return Path(importlib.util.find_spec(f"hlevo.{module}").origin).read_text(encoding="utf-8")


@cache
def stage_modules(stage: str) -> tuple[str, ...]:
    """The hlevo modules whose code computes ``stage``'s results: its module and every one
    it imports, directly or not, read from the sources (so none can be left out)."""
    todo, seen = [_STAGE_CODE[stage][0]], set()
    while todo:
        module = todo.pop()
        if module not in seen:
            seen.add(module)
            todo.extend(_parsed(module)[0])
    return tuple(sorted(seen))


@cache
def code_version(stage: str) -> str:
    """A short hash of the code that computes ``stage``'s results (:func:`stage_modules`
    and the version of the package it relies on): it changes whenever those results could."""
    parts = [_parsed(m)[1] for m in stage_modules(stage)]
    for name in _STAGE_CODE[stage][1]:
        try:
            parts.append(f"{name} {metadata.version(name)}")
        except metadata.PackageNotFoundError:  # pragma: no cover
            parts.append(f"{name} missing")
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:12]


def _section(config: dict, dotted: str):
    value = config
    for part in dotted.split("."):
        value = value[part]
    return value


def stage_key(experiment: Experiment, stage: str, extra: dict | None = None) -> dict:
    """``{"stage", "inputs", "code"}``: the SHA-256 of the experiment's sections that
    ``stage`` reads (and of ``extra`` inputs) and the code version that computes it."""
    config = resolved_config(experiment)
    inputs = {k: _section(config, k) for k in STAGE_INPUTS[stage]} | (extra or {})
    digest = hashlib.sha256(json.dumps(inputs, sort_keys=True).encode()).hexdigest()
    return {"stage": stage, "inputs": digest, "code": code_version(stage)}


def reuse(folder: Path, experiment: Experiment, stage: str, extra: dict | None = None
          ) -> tuple[bool, str]:
    """Whether ``folder`` holds a finished ``stage`` run of ``experiment`` (and ``extra``
    inputs) by this code, and a sentence that says so, or why it is recomputed."""
    path = Path(folder) / "run.json"
    if not path.exists():
        return False, f"no finished run in {folder}: computing"
    try:
        info = read_json(path)
    except ConfigError as exc:
        return False, f"{exc}: recomputing"
    want, found = stage_key(experiment, stage, extra), info.get("key") or {}
    if info.get("status") != "complete":
        return False, f"the run in {folder} did not finish: recomputing"
    if found.get("stage") != stage or found.get("inputs") != want["inputs"]:
        return False, (f"the run in {folder} solved other inputs (the experiment's "
                       f"{stage} settings changed): recomputing")
    if found.get("code") != want["code"]:
        return False, (f"the run in {folder} was computed by another model version "
                       f"({found.get('code', 'unknown')}, now {want['code']}): recomputing")
    return True, f"reusing the finished run in {folder}"


# ----------------------------------------------------------------------------- checkpoints


#: The search state's per-generation lists of evaluations, written apart from the pickle.
ARCHIVE = ("generations", "X", "F", "G")


def save_checkpoint(folder: Path, state) -> None:
    """The search state to resume from, at a cost that does not grow with the run: the
    evaluations since the last checkpoint (``state``'s :data:`ARCHIVE` lists) to a file of
    their own, ``checkpoint.<first>.npz``, then the state without its evaluations, naming
    those files, pickled to ``checkpoint.pkl``. Each file is written atomically and the
    pickle last: a kill at any moment leaves the previous checkpoint whole."""
    folder = Path(folder)
    parts = list(state.stored)  # (file, list entries of the archive it holds)
    done = sum(n for _, n in parts)
    if len(state.X) > done:
        name = f"checkpoint.{done:06d}.npz"
        buf = io.BytesIO()
        np.savez(buf, **{k: np.concatenate(getattr(state, k)[done:]) for k in ARCHIVE})
        write_atomic(folder / name, buf.getvalue())
        parts.append((name, len(state.X) - done))
    light = copy.copy(state)
    light.stored = parts
    for k in ARCHIVE:
        setattr(light, k, [])
    write_atomic(folder / CHECKPOINT, pickle.dumps(light, protocol=pickle.HIGHEST_PROTOCOL))
    state.stored = parts
    _remove_archive(folder, keep={name for name, _ in parts})


def remove_checkpoint(folder: Path) -> None:
    """Remove a checkpoint: its pickle first, then its files of evaluations."""
    (Path(folder) / CHECKPOINT).unlink(missing_ok=True)
    _remove_archive(Path(folder))


def _remove_archive(folder: Path, keep=frozenset()) -> None:
    for path in folder.glob("checkpoint.*.npz"):
        if path.name not in keep:
            path.unlink(missing_ok=True)


def load_checkpoint(folder: Path, experiment: Experiment):
    """The state of an interrupted run in ``folder``, checked against ``experiment``, its
    evaluations read back from the files the pickle names.

    A checkpoint is a pickle: loading it runs code, so only resume your own runs."""
    path = Path(folder) / CHECKPOINT
    if not path.exists():
        done = (Path(folder) / "run.json").exists()
        raise ConfigError(path.parent, "--resume", "the run there is complete: nothing to resume"
                          if done else "no interrupted run to resume (no checkpoint.pkl)")
    try:
        with open(path, "rb") as fh:
            state = pickle.load(fh)
        key, stored = state.key, list(state.stored)
    except Exception as exc:  # any damage: truncated, another version's classes, ...
        raise ConfigError(path, "", f"cannot be read ({exc.__class__.__name__}): the checkpoint "
                          "is damaged or from another hlevo version; start a new run") from None
    if key != stage_key(experiment, "explorer"):
        raise ConfigError(experiment.source, "--resume", f"the experiment or hlevo's model "
                          f"differs from the one the run in {folder} started with; resume it "
                          "unchanged, or start a new run without --resume")
    for name, _ in stored:
        try:
            with np.load(Path(folder) / name, allow_pickle=False) as data:
                for k in ARCHIVE:
                    getattr(state, k).append(data[k])
        except Exception as exc:
            raise ConfigError(Path(folder) / name, "", f"cannot be read ({exc.__class__.__name__}"
                              "): the checkpoint's evaluations are damaged or missing; start "
                              "a new run") from None
    state.stored = [(name, 1) for name, _ in stored]
    return state


# ----------------------------------------------------------------------------- checked reads


def _damaged(path: Path, reason: str) -> ConfigError:
    return ConfigError(path, "", f"{reason}: the file is damaged or was edited; rerun the run "
                       "that wrote it")


def read_json(path: Path, required=("kind", "status", "objectives")) -> dict:
    """A run's ``run.json``, with its ``required`` keys."""
    try:
        info = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise _damaged(path, f"not valid JSON ({exc})") from None
    missing = [k for k in required if not isinstance(info, dict) or k not in info]
    if missing:
        raise _damaged(path, f"missing {', '.join(missing)}")
    return info


def read_csv(path: Path, required=(), whole=()) -> pd.DataFrame:
    """A CSV table whose ``required`` columns are all there and complete, and whose
    ``whole`` columns hold whole numbers."""
    try:
        frame = pd.read_csv(path)
    except pd.errors.EmptyDataError:
        raise _damaged(path, "empty") from None
    except (OSError, UnicodeDecodeError, pd.errors.ParserError) as exc:
        raise _damaged(path, f"not a readable table ({str(exc).splitlines()[0]})") from None
    if frame.empty:  # a run that found no design writes the header only
        return frame
    missing = [c for c in required if c not in frame]
    if missing:
        raise _damaged(path, f"no column {', '.join(missing)}")
    for column in required:
        empty = frame[column].isna().to_numpy()
        if empty.any():
            raise _damaged(path, f"row {int(np.argmax(empty)) + 1} has no value in column "
                           f"{column!r}")
    for column in whole:
        values = pd.to_numeric(frame[column], errors="coerce")
        if values.isna().any() or (values != values.round()).any():
            raise _damaged(path, f"column {column!r} must hold whole numbers")
        frame[column] = values.astype(np.int64)
    return frame


def read_parquet(path: Path) -> pd.DataFrame:
    try:
        return pd.read_parquet(path)
    except Exception as exc:  # pyarrow raises several types for a damaged file
        raise _damaged(path, f"not a readable Parquet file ({exc.__class__.__name__})") from None


def read_npy(path: Path, shape: tuple[int, ...]) -> np.ndarray:
    """A NumPy array of the given shape and finite values (no pickles)."""
    try:
        array = np.load(path, allow_pickle=False)
    except (OSError, ValueError, EOFError) as exc:
        raise _damaged(path, f"not a readable array ({exc})") from None
    if array.shape != shape or not np.all(np.isfinite(array)):
        raise _damaged(path, f"expected {shape} finite values, found shape {array.shape}")
    return array
