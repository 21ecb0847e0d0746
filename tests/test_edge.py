"""The edge stage: the smallest packs solved at fixed Np after NSGA-II (hlevo.search.edge)."""

import multiprocessing
import os
import signal
import time

import numpy as np
import pandas as pd
import pytest
from conftest import EXPERIMENTS
from test_explore import small

import hlevo
from hlevo.model.forward import single_threaded
from hlevo.model.spaces import BlendSpace
from hlevo.runs import explorer as explorer_runs
from hlevo.runs.folder import ExplorerRun
from hlevo.search import explorer as explore
from hlevo.search.edge import Evaluations, ahead, polish, search_edge


@pytest.fixture(scope="module")
def short_run(gz):
    """A short NSGA-II run (no edge stage): its problem and its evaluations."""
    state = explore.State(explore.make_algorithm(small(gz, population=30, generations=10,
                                                       edge_packs=0)), {})
    assert explore.explore(state)  # NSGA-II only
    _, X, F, G = state.arrays()
    return state.algorithm.problem, Evaluations(X, F, G)


def edge_stage(gz, short_run, evaluator=None, sample=None, **kwargs):
    """The edge stage of its three smallest packs and those below, at most 30 iterations,
    two sampled starts a pack."""
    problem, archive = short_run
    return search_edge(evaluator or problem.edge_evaluations, problem.edge_gradient,
                       problem.into_edge_space, archive, 1, gz.pack.n_parallel_min,
                       gz.pack.n_parallel_max, 3, 30, sample=sample or problem.sample_at,
                       sampled=2, **kwargs)


@pytest.fixture(scope="module")
def solves(gz, short_run):
    return edge_stage(gz, short_run)


def test_edge_stage_reaches_smaller_packs_and_reports_what_it_evaluated(gz, short_run, solves):
    """A short NSGA-II run stops short of the smallest pack; the edge stage solves its three
    smallest packs, from the largest down, then goes below until a pack has no feasible
    design; what it reports is what the kernel gives for its designs."""
    problem, archive = short_run
    n0 = int(archive.X[archive.feasible, -1].min())
    front = [s.n_parallel for s in solves if s.phase == "front"]
    assert front == [n0 + 2, n0 + 1, n0]
    below = [s for s in solves if s.phase == "below"]
    assert [s.n_parallel for s in below] == list(range(n0 - 1, n0 - 1 - len(below), -1))
    assert below[-1].best is None and all(s.best is not None for s in below[:-1])
    assert len(below) >= 2  # this budget leaves NSGA-II a few Np short of the edge
    for s in solves:
        e = s.evaluations
        assert np.all(e.X[:, -1] == s.n_parallel) and s.starts >= 1
        again = problem.edge_evaluations(e.X)  # what it reports is what it evaluated
        np.testing.assert_array_equal(again.F, e.F)
        np.testing.assert_array_equal(again.G, e.G)
        if s.best is not None:
            assert s.best == e.F[e.feasible, 1].min()


def test_starts_solved_in_forked_processes_are_the_solves_here(gz, short_run, solves,
                                                              tmp_path):
    """A pack's starts solved side by side in two forked single-threaded processes (and
    the sampled designs of the pack below drawn there meanwhile, in two parts) give the
    stage's solves one after the other in this process, bit for bit, and they did run in
    other processes."""
    problem = short_run[0]
    log = tmp_path / "where"

    def logged(what, f):  # (run where it is called: the children log themselves)
        def called(*args):
            with open(log, "a") as out:
                out.write(f"{what} {os.getpid()}\n")
            return f(*args)
        return called

    forked = edge_stage(gz, short_run, logged("solve", problem.edge_evaluations),
                        sample=logged("sample", problem.sample_at), processes=2,
                        initializer=single_threaded)
    assert [s.as_dict() | {"seconds": 0} for s in forked] == [
        s.as_dict() | {"seconds": 0} for s in solves]
    for a, b in zip(forked, solves):
        for field in ("X", "F", "G"):
            np.testing.assert_array_equal(getattr(a.evaluations, field),
                                          getattr(b.evaluations, field))
    where = pd.DataFrame([line.split() for line in log.read_text().splitlines()],
                         columns=["what", "pid"])
    children = where[where.pid != str(os.getpid())]
    assert children.pid.nunique() == 2
    # in the children, in two parts: the sampled designs of every pack but the first, and
    # of the one below the last (drawn ahead, not used)
    assert (children.what == "sample").sum() == 2 * len(solves)


def _ahead_writes(path):
    """edge.ahead with a task that writes where it ran: its pid, Ctrl-C's disposition."""
    def task():
        path.write_text(f"{os.getpid()} {signal.getsignal(signal.SIGINT)}")

    ahead(task, lambda: path.with_suffix(".init").touch())()


def test_ahead_runs_its_task_in_a_forked_process_set_up_as_the_stages(tmp_path):
    """What edge.ahead starts (the run's first gradient, while NSGA-II goes on) runs in
    another process, which ignores Ctrl-C and ran the initializer first; the function it
    returns waits for it. In a daemon process (which may have no children) nothing runs."""
    ran = tmp_path / "ran.txt"
    _ahead_writes(ran)
    pid, sigint = ran.read_text().split(maxsplit=1)
    assert int(pid) != os.getpid() and sigint == str(signal.SIG_IGN)
    assert ran.with_suffix(".init").exists()
    in_daemon = tmp_path / "in_daemon.txt"
    daemon = multiprocessing.get_context("fork").Process(target=_ahead_writes,
                                                         args=(in_daemon,), daemon=True)
    daemon.start()
    daemon.join()
    assert daemon.exitcode == 0 and not in_daemon.exists()


def test_ahead_ends_its_process_once_stopped():
    """A stop (Ctrl-C before the edge stage) does not wait for the task: its process ends."""
    before = set(multiprocessing.active_children())
    t0 = time.perf_counter()
    ahead(lambda: time.sleep(60))(lambda: True)
    assert time.perf_counter() - t0 < 10
    assert set(multiprocessing.active_children()) <= before


def test_polish_finds_a_feasible_design_from_an_infeasible_start_and_improves_it(short_run):
    """Full acceleration wherever the limits allow breaks the SoC limit of a pack that
    NSGA-II flies; the solve first restores feasibility, then flies more ||a||_2 than
    the first feasible design it found."""
    problem, archive = short_run
    x0 = np.append(np.ones(problem.edge_space.n_var - 1),
                   archive.X[archive.feasible, -1].min() + 1)
    assert not problem.edge_evaluations(x0[None]).feasible[0]
    e, nit = polish(problem.edge_evaluations, problem.edge_gradient, x0, 1, 20)
    assert nit > 0 and e.feasible.any()
    first = np.flatnonzero(e.feasible)[0]
    assert e.F[e.feasible, 1].min() < e.F[first, 1]  # minimised: -accel_norm
    # feasible (G <= 0) exactly where every margin the solve keeps is >= 0
    margins = problem.edge_evaluations(e.X).M
    np.testing.assert_array_equal(e.feasible, margins.min(axis=1) >= 0.0)


def test_edge_designs_join_the_front_and_resimulate(gz, tmp_path, monkeypatch):
    run = explorer_runs.run_explorer(small(gz, population=30, generations=10), tmp_path / "run")
    edge = run.info["edge"]
    assert edge and {e["phase"] for e in edge} <= {"front", "below"}
    ev = run.evaluations
    assert set(ev.stage) == {"nsga2", "edge"}
    assert ev.generation[ev.stage == "edge"].min() == 10 + 1  # after NSGA-II's last, 10
    assert ev.generation[ev.stage == "nsga2"].max() == 10
    assert run.info["n_eval"] == len(ev) == 30 * 10 + sum(e["n_eval"] for e in edge)
    smallest = run.front.n_parallel.min()
    best = max(e["best"] is not None and -e["best"] for e in edge if e["n_parallel"] == smallest)
    row = run.front.index[run.front.n_parallel == smallest][0]
    assert run.front.loc[row, "accel_norm"] == pytest.approx(best, rel=1e-12)
    sim = run.simulate(row)
    assert sim.metrics["feasible"]
    assert sim.metrics["accel_norm"] == run.front.loc[row, "accel_norm"]
    # config.yaml holds the family's knots as resolved: the folder decodes alike when the
    # default changes; designs that lack genes of the family are said to be of another one
    knots = BlendSpace(run.experiment).knots
    monkeypatch.setattr(BlendSpace, "OTHER", BlendSpace.OTHER + 4)
    again = hlevo.load_run(run.path)
    assert BlendSpace(again.experiment).knots == knots
    assert again.simulate(row).metrics["accel_norm"] == sim.metrics["accel_norm"]
    with pytest.raises(hlevo.ConfigError, match="M2_b3: .*another edge profile family"):
        ExplorerRun.check_front(run.front.drop(columns="M2_b3"), run.path, run.experiment)


def test_no_edge_stage_with_edge_packs_zero(gz, tmp_path):
    run = explorer_runs.run_explorer(small(gz, edge_packs=0), tmp_path / "run")
    assert run.info["edge"] == [] and set(run.evaluations.stage) == {"nsga2"}


def test_ctrl_c_in_the_edge_stage_resumes_to_the_same_front(gz, tmp_path):
    exp = small(gz, generations=6)
    reference = explorer_runs.run_explorer(exp, tmp_path / "ref")

    def ctrl_c_at_the_first_edge_solve(progress):
        if isinstance(progress, explore.EdgeProgress):
            signal.raise_signal(signal.SIGINT)

    stopped = explorer_runs.run_explorer(exp, tmp_path / "run",
                                   on_progress=ctrl_c_at_the_first_edge_solve)
    assert stopped.info["status"] == "interrupted" and stopped.info["generations_done"] == 6
    assert stopped.info["edge"] is None and set(stopped.evaluations.stage) == {"nsga2"}
    resumed = explorer_runs.run_explorer(exp, tmp_path / "run", resume=True)
    assert resumed.info["status"] == "complete"
    pd.testing.assert_frame_equal(resumed.front, reference.front)
    assert resumed.info["edge"] == [dict(e, seconds=r["seconds"]) for e, r in
                                    zip(reference.info["edge"], resumed.info["edge"])]


def test_edge_settings_are_validated():
    with pytest.raises(hlevo.ConfigError, match="edge_packs: -1 is outside"):
        hlevo.load_experiment(EXPERIMENTS["geneva_zurich"], {"search.edge_packs": -1})
    with pytest.raises(hlevo.ConfigError, match="edge_knots.M9: not a propelled zone"):
        hlevo.load_experiment(EXPERIMENTS["geneva_zurich"], {"search.edge_knots": {"M9": 3}})
    with pytest.raises(hlevo.ConfigError, match="edge_knots.M2: needs at least 1 knot"):
        hlevo.load_experiment(EXPERIMENTS["geneva_zurich"], {"search.edge_knots": {"M2": 0}})
