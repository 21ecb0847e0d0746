"""Run folders on disk: atomic writes, the one writer of run.json, reuse keys, checked reads.

A run folder holds::

    front.csv            one row per design of the front: decision variables, objectives
                         (f:<name>) and every metric of hlevo.simulate
    evaluations.parquet  the explorer's every evaluated design: generation, X, F, G
    solves.csv           the baseline's every NLP solve; accelerations.npy its designs
    config.yaml          the resolved experiment (problem files inlined)
    run.json             kind, status, the stage's reuse key, versions, wall time, ...
    checkpoint.json      while a run is unfinished: the state to --resume from, as data (JSON
    checkpoint.*.npz     and arrays, no pickle): its values, and the files of its arrays: its
                         evaluations, a file per checkpoint (those since the one before), and
                         the population's (checkpoint.state.*.npz)
    diagnosis.md         the explorer's, when no design is feasible: what fails, what to relax
    report.md, picks.csv the design-review report and its picks (hlevo report)
    summary.md           the report's one page (summary.png: the same for a slide)
    *.png, *.svg         figures

Every file is written to a temporary name and renamed, so a file is whole or absent; every
file is checked when read, and a damaged one is a :class:`ConfigError` naming it.

**Reuse.** A finished run is reused (by ``hlevo reproduce`` and ``hlevo sweep``) only when
its key matches: the experiment sections its stage reads (:data:`STAGES`; never
``output``) and the code version of the modules that compute its results
(:func:`code_version`), so that a changed budget of the explorer does not rerun the
baseline, and a changed model reruns both.
"""

from __future__ import annotations

import ast
import hashlib
import importlib.util
import io
import json
import os
import platform
import time
from contextlib import contextmanager
from dataclasses import dataclass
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

from ..model.spaces import ArcSpace, BlendSpace, SplineSpace
from ..problem.config import PROBLEM_SECTIONS, Experiment, as_data
from ..problem.schema import ConfigError

__all__ = ["CHECKPOINT", "LOCK", "PICKLED_CHECKPOINT", "RUN_FILES", "STAGES",
           "Stage", "check_file", "clear_run_folder", "code_version", "folder_lock",
           "make_folder", "npz_bytes", "read_csv", "read_json", "read_npy", "read_parquet",
           "refuse_pickled_checkpoint", "remove_checkpoint", "resolved_config", "reuse",
           "sha256_of", "stage_key", "stage_modules", "write_atomic", "write_config",
           "write_frame_csv", "write_frame_parquet", "write_run_info"]

#: The checkpoint of an interrupted run: JSON, naming its arrays (:func:`save_checkpoint`).
CHECKPOINT = "checkpoint.json"
#: The checkpoint of an hlevo before checkpoints were data: a pickle, never opened here
#: (:func:`refuse_pickled_checkpoint`).
PICKLED_CHECKPOINT = "checkpoint.pkl"


@dataclass(frozen=True)
class Stage:
    """A method whose results a run folder holds: run.json's ``kind`` of its folder
    (:data:`hlevo.runs.folder.KINDS` reads it back), the experiment's sections that decide
    its results (``a.b``: key b of a), and the module that computes them, with every hlevo
    module that module imports (:func:`stage_modules`), and the packages it relies on."""

    kind: str
    inputs: tuple[str, ...]
    module: str
    packages: tuple[str, ...]


#: The problem's sections (:data:`hlevo.problem.config.PROBLEM_SECTIONS`: service sizing, the
#: timetable's day and its life, the cell model included): every stage's results depend on them.
_PROBLEM = PROBLEM_SECTIONS
#: Every stage by its name in a reuse key: the one place each is described.
STAGES = {
    "explorer": Stage("nsga2", (
        *_PROBLEM, "search.population_size", "search.generations", "search.seed",
        "search.profile", "search.knots", "search.arcs", "search.objectives", "search.edge_packs",
        "search.edge_knots", "search.edge_iterations", "search.edge_samples",
        "search.edge_starts"), "runs.explorer", ("pymoo",)),
    "baseline": Stage("baseline", (
        *_PROBLEM, "baseline.weights", "baseline.a_init_m_s2", "baseline.nsnp_init",
        "baseline.profile", "baseline.max_iter", "search.objectives", "search.knots"),
        "runs.gradient", ("casadi",)),
    "epsilon": Stage("epsilon", (
        *_PROBLEM, "baseline.a_init_m_s2", "baseline.max_iter", "search.objectives"),
        "runs.gradient", ("casadi",)),
}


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


def npz_bytes(arrays: dict) -> bytes:
    """``arrays`` as the bytes of an ``.npz`` file (to write with :func:`write_atomic`)."""
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


def make_folder(folder: Path, option: str = "--out") -> Path:
    """Create a run folder (and its parents); a file in the way is a user error (of ``option``)."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise ConfigError(folder, option, "is a file, not a folder")
    folder.mkdir(parents=True, exist_ok=True)
    return folder


#: What a run writes into its folder (figures aside): :func:`clear_run_folder` removes these.
RUN_FILES = ("front.csv", "evaluations.parquet", "solves.csv", "accelerations.npy", "config.yaml",
             "run.json", CHECKPOINT, PICKLED_CHECKPOINT, "diagnosis.md", "report.md",
             "summary.md", "report.html", "picks.csv")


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
    only in a folder that holds a run (``run.json`` or a checkpoint, an older hlevo's
    pickle included, which is removed unread); other files stay."""
    folder = Path(folder)
    if not folder.is_dir():
        return
    if not any((folder / name).exists() for name in ("run.json", CHECKPOINT, PICKLED_CHECKPOINT)):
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
    info = {"kind": STAGES[stage].kind, "status": status, "experiment": str(experiment.source),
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
    todo, seen = [STAGES[stage].module], set()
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
    for name in STAGES[stage].packages:
        try:
            parts.append(f"{name} {metadata.version(name)}")
        except metadata.PackageNotFoundError:  # pragma: no cover
            parts.append(f"{name} missing")
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:12]


def _section(config: dict, dotted: str):
    """The value at a dotted key; KeyError where the experiment has no such section (one
    cell, or a cells list: ``cell`` and ``cells`` are never both there)."""
    value = config
    for part in dotted.split("."):
        value = value[part]
    return value


def stage_key(experiment: Experiment, stage: str, extra: dict | None = None) -> dict:
    """``{"stage", "inputs", "code"}``: the SHA-256 of the experiment's sections that
    ``stage`` reads (and of ``extra`` inputs) and the code version that computes it."""
    config = resolved_config(experiment)
    present = [k for k in STAGES[stage].inputs if k.split(".")[0] in config]
    inputs = {k: _section(config, k) for k in present} | (extra or {})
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


#: The search state's per-evaluation lists (its archive), written a part at a time.
ARCHIVE = ("generations", "X", "F", "G")
#: What :data:`CHECKPOINT` says it is: a checkpoint of another layout is not read.
CHECKPOINT_FORMAT = "hlevo checkpoint 1"


def save_checkpoint(folder: Path, state) -> None:
    """The search state to resume from, as data (no pickle), at a cost that does not grow
    with the run:

    1. the evaluations since the last checkpoint (``state``'s :data:`ARCHIVE` lists) to a
       file of their own, ``checkpoint.<first row>.npz`` (a name that no file of the
       checkpoint before has);
    2. the rest of the state's arrays (``state.to_data()``: the population, the edge
       stage's designs) to ``checkpoint.state.<SHA-256>.npz``;
    3. :data:`CHECKPOINT`, JSON: the state's values (the random generator's state, the
       generations done, history, ...) and the name and SHA-256 of each of those files.

    Each file is written atomically and the JSON last, then the files it no longer names
    are removed: a kill at any moment leaves the previous checkpoint whole."""
    folder = Path(folder)
    parts = list(state.stored)  # (file, list entries of the archive it holds, SHA-256)
    done = sum(n for _, n, _ in parts)
    if len(state.X) > done:
        name = f"checkpoint.{sum(len(x) for x in state.X[:done]):09d}.npz"
        data = npz_bytes({k: np.concatenate(getattr(state, k)[done:]) for k in ARCHIVE})
        write_atomic(folder / name, data)
        parts.append((name, len(state.X) - done, hashlib.sha256(data).hexdigest()))
    values, arrays = state.to_data()
    data = npz_bytes(arrays)
    digest = hashlib.sha256(data).hexdigest()
    name = f"checkpoint.state.{digest[:16]}.npz"
    write_atomic(folder / name, data)
    write_atomic(folder / CHECKPOINT, json.dumps(
        {"format": CHECKPOINT_FORMAT, "state": values,
         "arrays": {"file": name, "sha256": digest},
         "archive": [{"file": file, "sha256": sha} for file, _, sha in parts]}) + "\n")
    state.stored = parts
    _remove_archive(folder, keep={name} | {file for file, _, _ in parts})


def remove_checkpoint(folder: Path) -> None:
    """Remove a checkpoint: its JSON first, then its arrays. (Never the pickle of an older
    hlevo: :func:`refuse_pickled_checkpoint`.)"""
    (Path(folder) / CHECKPOINT).unlink(missing_ok=True)
    _remove_archive(Path(folder))


def _remove_archive(folder: Path, keep=frozenset()) -> None:
    for path in folder.glob("checkpoint.*.npz"):
        if path.name not in keep:
            path.unlink(missing_ok=True)


def refuse_pickled_checkpoint(folder: Path) -> None:
    """A one-line :class:`ConfigError` when ``folder`` holds :data:`PICKLED_CHECKPOINT`,
    the checkpoint of an hlevo from before checkpoints were data: a pickle runs whatever
    code it holds when it is read, so it is never opened (nor removed but by ``--force``,
    which replaces the run)."""
    path = Path(folder) / PICKLED_CHECKPOINT
    if path.exists() or path.is_symlink():
        raise ConfigError(path, "", "the checkpoint of an older hlevo version, a pickle, which "
                          "this version does not read (it could run any code): remove it, or "
                          "replace the run with --force")


def _checkpoint_arrays(folder: Path, entry) -> dict[str, np.ndarray]:
    """The arrays of a file the checkpoint names (``{"file", "sha256"}``): a file of the
    folder of that very content, read without pickles."""
    name = entry["file"] if isinstance(entry, dict) else None
    if not (isinstance(name, str) and name.startswith("checkpoint.") and name.endswith(".npz")
            and Path(name).name == name):
        raise ConfigError(folder / CHECKPOINT, "", f"names {name!r}, not a file of the "
                          "checkpoint: the checkpoint is damaged or was edited; start a new run")
    path = folder / name
    try:
        raw = path.read_bytes()
        if hashlib.sha256(raw).hexdigest() != entry.get("sha256"):
            raise ValueError("not the file the checkpoint wrote")
        with np.load(io.BytesIO(raw), allow_pickle=False) as data:
            return {k: data[k] for k in data.files}
    except Exception as exc:
        raise ConfigError(path, "", f"cannot be read ({exc.__class__.__name__}): the "
                          "checkpoint's arrays are damaged or missing; start a new run") from None


def load_checkpoint(folder: Path, experiment: Experiment, restore):
    """The state of an interrupted run in ``folder``, checked against ``experiment``:
    ``restore(experiment, values, arrays)`` (:meth:`hlevo.search.explorer.State.from_data`)
    of the values and arrays :func:`save_checkpoint` wrote, the archive's parts appended.

    Only JSON and arrays are read (``allow_pickle=False``): nothing in the folder runs. A
    :data:`PICKLED_CHECKPOINT` there is never opened: a :class:`ConfigError`
    (:func:`refuse_pickled_checkpoint`)."""
    folder = Path(folder)
    refuse_pickled_checkpoint(folder)
    path = folder / CHECKPOINT
    if not path.exists():
        done = (folder / "run.json").exists()
        raise ConfigError(folder, "--resume", "the run there is complete: nothing to resume"
                          if done else f"no interrupted run to resume (no {CHECKPOINT})")
    try:
        checkpoint = json.loads(path.read_text(encoding="utf-8"))
        if checkpoint["format"] != CHECKPOINT_FORMAT:
            raise ValueError(f"format {checkpoint['format']!r}")
        values, archive = checkpoint["state"], list(checkpoint["archive"])
        key = values["key"]
    except Exception as exc:  # any damage: truncated, edited, another layout, ...
        raise ConfigError(path, "", f"cannot be read ({exc.__class__.__name__}): the checkpoint "
                          "is damaged or from another hlevo version; start a new run") from None
    if key != stage_key(experiment, "explorer"):
        raise ConfigError(experiment.source, "--resume", f"the experiment or hlevo's model "
                          f"differs from the one the run in {folder} started with; resume it "
                          "unchanged, or start a new run without --resume")
    arrays = _checkpoint_arrays(folder, checkpoint["arrays"])
    try:
        state = restore(experiment, values, arrays)
    except Exception as exc:  # (KeyError, TypeError, ValueError: values that do not fit)
        raise ConfigError(path, "", f"cannot be read ({exc.__class__.__name__}: {exc}): the "
                          "checkpoint is damaged or from another hlevo version; start a new "
                          "run") from None
    stored = []
    for entry in archive:
        data = _checkpoint_arrays(folder, entry)
        if (set(data) != set(ARCHIVE) or data["generations"].ndim != 1
                or any(len(data[k]) != len(data["generations"]) for k in ARCHIVE)):
            raise ConfigError(folder / entry["file"], "", "holds other arrays than a "
                              "checkpoint's evaluations: it is damaged; start a new run")
        for k in ARCHIVE:
            getattr(state, k).append(data[k])
        stored.append((entry["file"], 1, entry["sha256"]))
    state.stored = stored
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
