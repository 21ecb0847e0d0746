"""The explorer's run folder: NSGA-II and the edge stage (:mod:`hlevo.search.explorer`)
run into a folder, checkpointed on the way, resumed after Ctrl-C or a kill, reused when
finished (:func:`explorer_run`, the one way every command gets an explorer run).

The folder is data: ``front.csv``, ``evaluations.parquet``, ``run.json`` (and
``diagnosis.md`` when no design is feasible); its figures are drawn from it by
:func:`hlevo.review.figures.run_figures`.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from ..problem.config import Experiment
from ..problem.schema import ConfigError
from ..search.explorer import (
    Progress,
    State,
    evaluations_frame,
    explore,
    front_frame,
    make_algorithm,
)
from ..search.forks import stop_on_sigint
from . import store
from .folder import Run, diagnose, load_run

__all__ = ["explorer_run", "run_explorer", "write_results"]


def write_results(folder: Path, state: State, complete: bool) -> None:
    """Write the run folder (front, evaluations, run.json; diagnosis.md when no design is
    feasible) for ``state``."""
    experiment = state.algorithm.problem.experiment
    evals = evaluations_frame(state)
    front = front_frame(state, evals)
    s = experiment.search
    diagnosis = diagnose(experiment, evals) if len(front) == 0 and len(evals) else None
    files = ("front.csv", "evaluations.parquet")
    store.write_frame_csv(folder / "front.csv", front)
    store.write_frame_parquet(folder / "evaluations.parquet", evals)
    if diagnosis is not None:  # no front to plot: what fails and what to relax instead
        store.write_atomic(folder / "diagnosis.md", f"# No feasible design: "
                           f"{experiment.name}\n\n" + diagnosis.text())
        files += ("diagnosis.md",)
        for stale in folder.glob("*.*"):  # an earlier run's figures and report here
            if stale.suffix in (".png", ".svg") or stale.name in (
                    "report.md", "report.html", "picks.csv", "summary.md"):
                stale.unlink()
    else:
        (folder / "diagnosis.md").unlink(missing_ok=True)
    store.write_run_info(
        folder, experiment, "explorer", "complete" if complete else "interrupted",
        files=files, seed=s.seed,
        population_size=s.population_size, generations=s.generations,
        generations_done=len(state.history), wall_time_s=round(state.elapsed_s, 3),
        n_eval=state.n_eval, n_front=len(front), edge=state.edge,
        diagnosis=None if diagnosis is None else diagnosis.as_dict(), history=state.history)


def run_explorer(experiment: Experiment, out: str | Path | None = None, *, resume: bool = False,
                 force: bool = False, on_progress: Callable[[Progress], None] | None = None) -> Run:
    """Run NSGA-II on ``experiment`` into a run folder; Ctrl-C stops cleanly, resumable.

    ``out`` defaults to the experiment's ``output``. With ``resume`` the interrupted run in
    ``out`` continues from its checkpoint; with ``force`` the run in ``out`` (interrupted or
    not) is replaced: its files are removed first (:func:`hlevo.runs.store.clear_run_folder`), as
    those of a finished run are without it. Without either, a folder holding an interrupted
    run is an error, and so is, without ``force``, one holding ``checkpoint.pkl``, the
    checkpoint of an older hlevo: a pickle, never opened
    (:func:`hlevo.runs.store.refuse_pickled_checkpoint`). Returns the run folder read back;
    when no design is feasible its ``diagnosis`` says why (also in ``diagnosis.md`` and
    run.json).
    This is ``hlevo run``; :func:`explorer_run` also reuses a finished run or resumes without
    being told to.
    """
    folder = Path(out) if out is not None else experiment.output_dir
    if resume and force:
        raise ConfigError(folder, "--force", "replaces the run, --resume continues it: "
                          "give one of them")
    with store.folder_lock(folder):  # one writer per folder
        if not force:  # an older hlevo's pickle: never read, only --force removes it
            store.refuse_pickled_checkpoint(folder)
        if resume:
            state = store.load_checkpoint(folder, experiment, State.from_data)
            return _search(experiment, folder, state, on_progress)
        if store.reuse(folder, experiment, "explorer")[0]:  # finished: a checkpoint is left over
            store.remove_checkpoint(folder)
        if (folder / store.CHECKPOINT).exists() and not force:
            raise ConfigError(folder, "--out", "holds an interrupted run: continue it with "
                              "--resume, replace it with --force, or choose another folder")
        if force or (folder / "run.json").exists():  # one run per folder: no stale files
            store.clear_run_folder(folder)
        state = State(make_algorithm(experiment), store.stage_key(experiment, "explorer"))
        return _search(experiment, folder, state, on_progress)


def _search(experiment: Experiment, folder: Path, state: State,
            on_progress: Callable[[Progress], None] | None) -> Run:
    """Go on with the search ``state`` (new or from a checkpoint of ``experiment``) in
    ``folder`` until done or Ctrl-C: checkpoints on the way, the run folder at the end
    (:func:`write_results`). A Ctrl-C while
    the run folder is written waits for it (a second one interrupts at once); after a
    complete run's, it is raised then (KeyboardInterrupt), before any report."""
    state.algorithm.problem.experiment = experiment  # same key: same content, new source
    store.write_config(folder, experiment)

    def report(state, progress):
        if on_progress is not None:
            on_progress(progress)

    complete = explore(state, report, checkpoint=lambda s: store.save_checkpoint(folder, s),
                       on_edge=on_progress)
    with stop_on_sigint() as stop:  # the run folder is written whole: Ctrl-C waits
        if not complete:
            store.save_checkpoint(folder, state)
        write_results(folder, state, complete)
        if complete:
            store.remove_checkpoint(folder)
    if stop.requested and complete:  # (an interrupted run returns, to say how to go on)
        raise KeyboardInterrupt(f"the run in {folder} is complete; hlevo report {folder} "
                                "writes its report")
    return load_run(folder)


def explorer_run(experiment: Experiment, folder: str | Path | None = None, *,
                 resume: bool | None = None, force: bool = False,
                 on_progress: Callable[[Progress], None] | None = None,
                 say: Callable[[str], None] | None = None) -> tuple[Run, str]:
    """The explorer run of ``experiment`` in ``folder`` (default: its ``output``), reused,
    resumed or computed, and which of the three: ``"reused"``, ``"resumed"``, ``"computed"``.

    By default (``resume=None``, no ``force``: ``hlevo reproduce``, sweeps and studies) what
    the folder holds decides:

    - the finished run of the same inputs and code (:func:`hlevo.runs.store.reuse`): reused,
      nothing is computed;
    - the checkpoint of an interrupted run of the same inputs and code: resumed from it, to
      the front an uninterrupted run gives;
    - a checkpoint of another run (other inputs, such as another experiment or budget, or
      another model version), or one that cannot be read: a :class:`ConfigError` naming the
      folder and what to do. Such a checkpoint is never resumed and never deleted: it is the
      unfinished work of a run that is not this one, which only its own experiment can
      continue (``hlevo run --resume``) and only an explicit ``--force`` replaces;
    - ``checkpoint.pkl``, the checkpoint of an older hlevo (a pickle): never opened, never
      deleted, a :class:`ConfigError` (:func:`hlevo.runs.store.refuse_pickled_checkpoint`);
    - otherwise computed, replacing the files of a finished run of other inputs there.

    The flags of ``hlevo run`` decide instead (:func:`run_explorer`): ``resume=True``
    continues the checkpoint, ``force`` replaces whatever the folder holds, and
    ``resume=False`` computes, never reusing a finished run and refusing a checkpoint.
    ``on_progress`` gets each generation's :class:`Progress` and each edge solve's
    :class:`EdgeProgress`; ``say`` (by the folder's rule only) one sentence before any work:
    what the folder holds and what is done.
    """
    folder = Path(folder) if folder is not None else experiment.output_dir
    if resume is not None or force:
        run = run_explorer(experiment, folder, resume=bool(resume), force=force,
                           on_progress=on_progress)
        return run, "resumed" if resume else "computed"
    say = say or (lambda line: None)
    store.refuse_pickled_checkpoint(folder)  # never read, never deleted but by --force
    done, why = store.reuse(folder, experiment, "explorer")
    if done:
        say(why)
        # a run killed after writing run.json, before removing its checkpoint, left this
        store.remove_checkpoint(folder)
        return load_run(folder), "reused"
    if not (folder / store.CHECKPOINT).exists():
        say(why)
        return run_explorer(experiment, folder, on_progress=on_progress), "computed"
    try:
        state = store.load_checkpoint(folder, experiment, State.from_data)
    except ConfigError as exc:
        raise ConfigError(folder, "", f"holds the {store.CHECKPOINT} of an interrupted run "
                          "that is not this one (other inputs or another hlevo model, or a "
                          "damaged file): it is neither resumed nor deleted; continue it with "
                          f"the experiment it started with (hlevo run EXPERIMENT --out {folder} "
                          "--resume), replace it (--force instead of --resume), or remove "
                          "its files (checkpoint.*)") from exc
    say(f"continuing the interrupted run in {folder}")
    return _search(experiment, folder, state, on_progress), "resumed"
