"""The paper's weighted-sum method on hlevo's model (hlevo.references.gradient)."""

import dataclasses

import numpy as np
import pytest
from conftest import short_route

import hlevo
from hlevo.cli import main
from hlevo.model.spaces import SplineSpace
from hlevo.references.gradient import WeightedSumNLP
from hlevo.review.figures import run_figures
from hlevo.runs.gradient import run_baseline


def with_baseline(exp, **kw):
    return dataclasses.replace(exp, baseline=dataclasses.replace(exp.baseline, **kw))


@pytest.fixture(scope="module")
def nlp(gz):
    return WeightedSumNLP(gz)


def test_solution_is_consistent_with_the_kernel(gz, nlp):
    solve = nlp.solve(100.0, 0.6, 2000.0)
    assert solve.success and solve.iterations > 0
    n_par = int(np.ceil(solve.n_parallel_continuous - 1e-6))
    sim = hlevo.simulate(gz, solve.accel_m_s2, n_par)
    assert sim.metrics["feasible"]  # more cells than the relaxed optimum: still feasible
    norm = np.linalg.norm(solve.accel_m_s2)
    assert solve.objective == pytest.approx(358 * solve.n_parallel_continuous - 100 * norm,
                                            rel=1e-6)
    # at w = 100 the relaxed optimum is a small pack pinned by the time limit (T_avg = T_max)
    assert sim.metrics["travel_time_avg_s"] == pytest.approx(gz.route.t_max_s, rel=1e-4)


def test_failed_solves_are_logged_not_fatal(gz, tmp_path):
    exp = with_baseline(gz, weights=(100.0,), a_init_m_s2=(0.6,), nsnp_init=(2000.0,), max_iter=2)
    run = run_baseline(exp, tmp_path / "run")
    solves = (tmp_path / "run" / "solves.csv").read_text()
    assert "Maximum_Iterations_Exceeded" in solves
    assert run.info["n_success"] == 0 and len(run.front) == 0
    assert run.info["status"] == "complete"


def test_baseline_run_folder(gz, tmp_path):
    exp = with_baseline(gz, weights=(10.0, 1e5), a_init_m_s2=(0.6,), nsnp_init=(2000.0,))
    run = run_baseline(exp, tmp_path / "run")
    front = run.front
    assert list(front.w) == [10.0, 1e5]
    assert {"n_parallel_continuous", "n_parallel", "f:n_cells", "f:-accel_norm", "status",
            "iterations", "seconds", "nondominated"} <= set(front.columns)
    assert np.all(front.n_parallel >= front.n_parallel_continuous - 1e-6)
    for i in range(len(front)):
        sim = run.simulate(i)
        assert sim.metrics["n_parallel"] == front.n_parallel[i]
        assert sim.metrics["accel_norm"] == front.accel_norm[i]
        assert sim.metrics["feasible"] == front.feasible[i]
    assert front.n_parallel[1] > front.n_parallel[0]  # a larger w buys a larger pack
    assert run.info["kind"] == "baseline" and run.info["n_solves"] == 2
    run_figures(run)  # a run folder's figures are the review's, drawn from it
    assert (tmp_path / "run" / "pareto.png").exists()
    # a baseline folder exports its designs like the explorer's: by pick or by row
    smallest = int(run.picks.loc["smallest", "front_row"])
    # (NaN where a quantity is not modelled, e.g. the cell temperature: equal to NaN here)
    np.testing.assert_equal(run.design("smallest").metrics, run.simulate(smallest).metrics)
    assert main(["export", str(tmp_path / "run"), "--design", "1"]) == 0
    assert (tmp_path / "run" / "profile_1.csv").read_text().count("\n") == 1 + len(
        run.simulate(1).profile)


def test_spline_profile_stays_in_the_explorers_family(gz, tmp_path):
    nlp = WeightedSumNLP(gz, profile="spline")
    solve = nlp.solve(100.0, 0.6, 2000.0)
    assert solve.success
    space = SplineSpace(gz)
    X = np.append(solve.coefficients, 1.0)[None]
    np.testing.assert_allclose(space.accel(X)[0], solve.accel_m_s2, rtol=1e-9, atol=1e-12)


@pytest.fixture(scope="module")
def short_ws(gz):
    """The weighted sum on a 30 km route with two weights and one start: two solves of
    about a second."""
    return with_baseline(dataclasses.replace(gz, route=short_route()), weights=(1.0, 100.0),
                         a_init_m_s2=(0.6,), nsnp_init=(2000.0,))


def test_a_stopped_baseline_resumes_with_its_finished_solves(short_ws, tmp_path):
    """Ctrl-C stops after the solve in progress, which is kept, and the run says
    interrupted; the rerun solves only what is missing and gives the uninterrupted front."""
    import signal

    whole = run_baseline(short_ws, tmp_path / "whole")
    assert whole.info["status"] == "complete" and whole.info["n_reused"] == 0

    def ctrl_c(k, total, solve):
        if k == 1:
            signal.raise_signal(signal.SIGINT)  # the handler asks to stop; the loop goes on

    stopped = run_baseline(short_ws, tmp_path / "run", on_solve=ctrl_c)
    assert stopped.info["status"] == "interrupted" and stopped.info["n_solves"] == 1
    again = run_baseline(short_ws, tmp_path / "run")
    assert again.info["status"] == "complete" and again.info["n_reused"] == 1
    assert again.info["n_solves"] == 2 and again.info["without_design"] == []
    columns = ["w", "n_parallel", "accel_norm", "objective"]
    assert again.front[columns].equals(whole.front[columns])
    np.testing.assert_array_equal(again.accel(1), whole.accel(1))


def test_the_epsilon_reference_on_a_local_cluster_is_the_serial_one(gz, tmp_path):
    """The independent solves on two worker processes, the chain of warm starts after
    them: the same front and designs as the serial run, and a rerun solves nothing."""
    from hlevo.runs.gradient import run_epsilon
    from hlevo.studies.jobs import run_baseline as run_on_cluster

    exp = dataclasses.replace(gz, route=short_route())
    serial = run_epsilon(exp, tmp_path / "serial", n_parallel=[20, 30])
    said = []
    parallel = run_on_cluster(exp, tmp_path / "cluster", method="epsilon", n_parallel=[20, 30],
                              jobs=2, say=said.append)
    assert said == ["4 independent solves (0 stored) on a local cluster of 2 workers"]
    assert parallel.info["n_reused"] == 4 and parallel.info["n_solves"] == serial.info["n_solves"]
    columns = ["n_parallel", "accel_norm", "start"]
    assert parallel.front[columns].equals(serial.front[columns])
    np.testing.assert_array_equal(parallel.accel(1), serial.accel(1))
    again = run_on_cluster(exp, tmp_path / "cluster", method="epsilon", n_parallel=[20, 30],
                           say=said.append)
    assert said[-1] == "serially: every independent solve is stored"
    assert again.info["n_reused"] == again.info["n_solves"]
