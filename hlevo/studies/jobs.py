"""Many explorer runs at once, on a Dask cluster: the points of a sweep, the seeds of a study.

:func:`run_tasks` sends each :class:`Task` (an experiment and the run folder it goes to) to
the Dask scheduler at ``scheduler`` (``tcp://host:8786``), or, without one, to a local
cluster of one single-threaded worker process per core that lives as long as the call: one
code path for a laptop and a cluster.

What it promises:

- a finished task is never recomputed: a folder that already holds the finished run of the
  same inputs and code (:func:`hlevo.runs.store.reuse`) is not sent at all, and a worker checks
  again before it starts;
- a finished task is never lost: each one is a complete run folder, written to a temporary
  name and renamed file by file, so stopping the client or losing a worker costs only the
  tasks in progress;
- a worker that dies mid-task (killed, out of memory, its machine gone) has its task
  retried on another worker by the scheduler (up to ``distributed.scheduler.allowed-failures``
  times, 3 by default); the retry continues from the run's last checkpoint
  (``search.checkpoint_every`` generations), which gives the same front as a run that was
  never interrupted; a checkpoint of another run (the sweep, the study or hlevo's model
  changed since it was written) is neither resumed nor deleted: its task fails, saying so
  (:func:`hlevo.runs.explorer.explorer_run`);
- a task that fails (an exception) is reported with its name and reason once all the others
  are done; rerunning the command recomputes only the failed ones.

**Shared filesystem.** Workers write each run folder at its absolute path on the client's
machine, so the client and every worker must see the same filesystem at the same path (the
rule on a cluster with a shared home or project disk, and always true of the local
cluster). The client checks each folder when its task finishes and names the task whose
folder it cannot read.
"""

from __future__ import annotations

import asyncio
import logging
import math
import os
import time
from collections.abc import Callable, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

from ..model.forward import single_threaded
from ..problem.config import Experiment
from ..problem.schema import ConfigError
from ..runs import store
from ..runs.explorer import explorer_run

__all__ = ["SERIAL_BELOW", "JobProgress", "Task", "TasksFailed", "run_baseline", "run_point",
           "run_tasks"]


@dataclass(frozen=True)
class Task:
    """One explorer run: its name (``point_003``, ``seed_02``), experiment and run folder."""

    name: str
    experiment: Experiment
    folder: Path


@dataclass(frozen=True)
class JobProgress:
    """Where a batch of tasks stands: what :func:`run_tasks` reports to ``on_progress``."""

    total: int
    done: int       # finished, the reused ones included
    reused: int     # finished before this call
    running: int
    failed: int
    elapsed_s: float
    unit: str = "point"

    @property
    def eta_s(self) -> float:
        """Seconds left at the rate of the tasks computed so far (nan before the first)."""
        computed = self.done - self.reused
        left = self.total - self.done - self.failed
        return self.elapsed_s / computed * left if computed else math.nan

    def line(self) -> str:
        eta = "   --" if math.isnan(self.eta_s) else _clock(self.eta_s)
        return (f"{self.unit}s {self.done:>3}/{self.total} done  {self.running} running  "
                f"{self.failed} failed  elapsed {_clock(self.elapsed_s)}  ETA {eta}")


def _clock(seconds: float) -> str:
    minutes, s = divmod(int(round(seconds)), 60)
    return f"{minutes // 60}:{minutes % 60:02d}:{s:02d}" if minutes >= 60 else f"{minutes}:{s:02d}"


class TasksFailed(ValueError):
    """Some tasks failed; the others finished and are kept."""


def run_point(experiment: Experiment, folder: str) -> str:
    """Reuse, resume or compute one explorer run into ``folder``, by the rule of
    :func:`hlevo.runs.explorer.explorer_run`: what a worker executes. Returns ``"reused"``,
    ``"resumed"`` or ``"computed"``."""
    from ..review.figures import run_figures  # matplotlib loads with the figures

    single_threaded()  # one single-threaded worker per core
    run, how = explorer_run(experiment, Path(folder))
    if how != "reused":
        run_figures(run)
    return how


def _running(client, keys: set[str]) -> int:
    """How many of ``keys`` the workers execute now: per worker, those it holds, up to its
    threads."""
    try:
        processing, threads = client.processing(), client.nthreads()
    except Exception:  # the scheduler is busy or a worker is being replaced: skip this update
        return 0
    return sum(min(len(keys.intersection(held)), threads.get(worker, 1))
               for worker, held in processing.items())


@contextmanager
def _client(scheduler: str | None, jobs: int | None, connect_s: float = 30.0):
    """A Dask client of the scheduler at ``scheduler``, or of a local cluster of ``jobs``
    single-threaded worker processes (default: one per core) that lives as long as the
    block; a scheduler that does not answer within ``connect_s`` is a ConfigError."""
    from distributed import Client, LocalCluster  # Dask loads with the work only

    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=jobs or os.cpu_count() or 1, threads_per_worker=1,
                               processes=True, dashboard_address=":0",  # any free port
                               silence_logs=logging.ERROR)
    try:
        client = Client(cluster if cluster is not None else scheduler, timeout=connect_s)
    except (OSError, TimeoutError, asyncio.TimeoutError) as exc:
        if cluster is not None:
            cluster.close()
        raise ConfigError(scheduler, "--scheduler", f"no Dask scheduler answers there within "
                          f"{connect_s:g} s ({exc.__class__.__name__}); start one with "
                          "`dask scheduler` and give the address it prints") from None
    try:
        yield client
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def run_tasks(tasks: Sequence[Task], scheduler: str | None = None, jobs: int | None = None,
              on_progress: Callable[[JobProgress], None] | None = None, unit: str = "point",
              poll_s: float = 1.0, connect_s: float = 30.0) -> dict[str, str]:
    """Run every task not finished yet, on the Dask cluster at ``scheduler`` or on a local
    one of ``jobs`` worker processes (default: one per core).

    ``on_progress`` gets a :class:`JobProgress` when a task starts or ends, and every
    ``poll_s`` seconds; a scheduler that does not answer within ``connect_s`` seconds is a
    :class:`ConfigError`. Returns each task's outcome (``reused``, ``computed``, ``resumed``);
    raises :class:`TasksFailed` naming the failed tasks after all the others finished.
    """
    from distributed import wait  # Dask loads with the work only

    start = time.perf_counter()
    outcome = {t.name: "reused" for t in tasks
               if store.reuse(t.folder, t.experiment, "explorer")[0]}
    todo = [t for t in tasks if t.name not in outcome]
    failed: dict[str, str] = {}

    def report(running=0):
        if on_progress is not None:
            on_progress(JobProgress(len(tasks), len(outcome), len(tasks) - len(todo), running,
                                    len(failed), time.perf_counter() - start, unit))

    report()
    if not todo:
        return outcome
    for task in todo:
        store.make_folder(task.folder)
    with _client(scheduler, jobs, connect_s) as client:
        futures = {client.submit(run_point, t.experiment, str(t.folder.resolve()), pure=False,
                                 key=f"hlevo-{t.name}-{os.getpid()}-{time.time_ns()}"): t
                   for t in todo}
        pending = set(futures)
        while pending:
            try:
                done, pending = wait(pending, timeout=poll_s, return_when="FIRST_COMPLETED")
            except (TimeoutError, asyncio.TimeoutError):  # none finished yet: report anyway
                done = set()
            for future in done:
                task = futures[future]
                if future.status == "finished":
                    if store.reuse(task.folder, task.experiment, "explorer")[0]:
                        outcome[task.name] = future.result()
                    else:
                        failed[task.name] = (f"finished on a worker, but {task.folder} holds no "
                                             "finished run here: workers must share the "
                                             "client's filesystem")
                else:
                    exc = future.exception()
                    failed[task.name] = f"{exc.__class__.__name__}: {exc}"
            report(_running(client, {f.key for f in pending}) if on_progress else 0)
    report()
    if failed:
        names = "; ".join(f"{name}: {why}" for name, why in sorted(failed.items()))
        raise TasksFailed(f"{len(failed)} of {len(tasks)} {unit}s failed ({names}); the "
                          f"{len(outcome)} finished ones are kept: rerun to retry the others")
    return outcome


#: Independent solves below which a gradient-method run stays serial: starting a local
#: cluster and building the NLP on each worker costs seconds that so few solves do not repay.
SERIAL_BELOW = 8


def run_baseline(experiment: Experiment, out=None, *, method: str = "weighted-sum",
                 n_parallel=None, start_from=None, profile: str | None = None,
                 scheduler: str | None = None, jobs: int | None = None, on_solve=None,
                 say: Callable[[str], None] | None = None):
    """A gradient-method run (:func:`hlevo.runs.gradient.run_baseline`, or ``method="epsilon"``
    :func:`hlevo.runs.gradient.run_epsilon`) with its solves that depend on no other
    (:func:`hlevo.runs.gradient.solve_plan`) run first on Dask workers, each stored as it ends:
    on the cluster at ``scheduler``, or a local one of ``jobs`` workers (default one per
    core). The run then takes them from its store and solves only the chained ones (the
    epsilon reference's warm starts from the Np below), so its front is the serial run's.
    Without ``scheduler`` and ``jobs``, fewer than :data:`SERIAL_BELOW` such solves run
    serially. A worker lost mid-solve costs that solve only: the scheduler runs it again.
    ``say`` gets one line saying which and why. Returns the run read back."""
    from ..references.gradient import check_inputs, with_profile
    from ..review.figures import run_figures
    from ..runs import gradient as baseline

    how = baseline.METHODS[method]
    check_inputs(experiment, n_parallel, epsilon=method == "epsilon")
    experiment = with_profile(experiment, profile)
    folder = Path(out) if out is not None else how.folder(experiment)
    say = say or (lambda line: None)
    with store.folder_lock(folder):
        key, specs = baseline.solve_plan(experiment, folder, method, n_parallel, start_from)
        stored = baseline.stored_solves(folder, key)
        todo = [(name, spec) for name, spec in specs if name not in stored]
        if todo and (scheduler or jobs or len(todo) >= SERIAL_BELOW):
            where = f"the cluster at {scheduler}" if scheduler else (
                f"a local cluster of {jobs or os.cpu_count() or 1} workers")
            say(f"{len(todo)} independent solves ({len(stored)} stored) on {where}")
            from distributed import as_completed  # Dask loads with the work only

            with _client(scheduler, jobs) as client:
                futures = client.map(baseline.solve_spec, [experiment] * len(todo),
                                     [str(folder.resolve())] * len(todo), [key] * len(todo),
                                     *zip(*todo), pure=False)
                for future in as_completed(futures):
                    if future.status != "finished":  # the run itself solves it again
                        say(f"a solve failed on its worker ({future.exception()})")
        else:
            say(f"serially: {len(todo)} independent solve{'s' * (len(todo) > 1)} to go, fewer "
                f"than {SERIAL_BELOW}"
                if todo else "serially: every independent solve is stored")
    run = how.run(experiment, folder, n_parallel, start_from, on_solve)
    run_figures(run)
    return run

