"""The main job in one call: ``hlevo.run(experiment)``, what ``hlevo run`` does."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from .problem.config import Experiment, load_experiment
from .runs.folder import Run

__all__ = ["run"]


def run(experiment: Experiment | str | Path, out: str | Path | None = None, *,
        resume: bool = False, force: bool = False, report: bool = True, weights=None,
        on_progress: Callable | None = None) -> Run:
    """Search an experiment's Pareto front with NSGA-II and write its design-review report.

    Parameters
    ----------
    experiment : an :class:`~hlevo.problem.config.Experiment`, or the path of an experiment file.
    out : run folder (default: the experiment's ``output``).
    resume : continue the interrupted run in ``out`` from its checkpoint (it must be this
      experiment's); without it, a folder holding an interrupted run is an error, and a
      finished run there is replaced (:func:`hlevo.runs.explorer.explorer_run`, whose default also
      reuses and resumes, is what ``hlevo reproduce`` and the Dask jobs call).
    force : replace the run in ``out`` (interrupted or finished): its files are removed first.
    report : write ``report.md``, ``summary.md``, ``picks.csv``, ``report.html`` and their
      figures when the run is complete and found a feasible design; a run with ``--set``
      overrides is compared with its base run where the experiment's own output folder
      holds one (:func:`hlevo.review.report.default_base`).
    weights : preference per objective for the report's pseudo-weights pick (default: equal).
    on_progress : called with a :class:`hlevo.search.explorer.Progress` after every generation.

    Returns the run folder read back; after Ctrl-C its ``info["status"]`` is
    ``"interrupted"`` and ``run(..., resume=True)`` continues it. A run without a feasible
    design is returned too (its evaluations are kept), with an empty ``front`` and a
    ``diagnosis`` (:class:`hlevo.runs.folder.Diagnosis`: the violated constraints, by how much at
    the least-violating design, what to relax); ``diagnosis`` is None otherwise.
    """
    from .review.figures import run_figures  # matplotlib loads with the figures
    from .review.report import write_report
    from .runs.explorer import explorer_run  # pymoo loads with the search only

    if not isinstance(experiment, Experiment):
        experiment = load_experiment(experiment)
    # hlevo run's flags decide, not what the folder holds: without --resume, compute
    result, _ = explorer_run(experiment, out, resume=resume, force=force, on_progress=on_progress)
    if report and result.info["status"] == "complete" and len(result.front):
        write_report(result.path, weights)  # every figure, the Pareto front's picks marked
    else:
        run_figures(result)
    return result
