"""The NSGA-II explorer (hlevo.search.explorer): pymoo problem, determinism, resume, run folders."""

import dataclasses
import json
import signal

import numpy as np
import pandas as pd
import pytest
from conftest import constant_profiles, small

import hlevo
from hlevo.cli import main
from hlevo.problem.quantities import constraint_matrix
from hlevo.runs import explorer as explorer_runs
from hlevo.runs import store
from hlevo.runs.folder import load_run
from hlevo.search import explorer as explore
from hlevo.search.dominance import front_indices


def test_population_is_evaluated_in_one_kernel_call(gz, monkeypatch):
    calls, gradients = [], []
    problem = explore.CapsuleProblem
    original, gradient = problem.evaluate_designs, problem.edge_gradient

    def counted(self, X, space=None, **kw):  # each a kernel call (the space's evaluate)
        calls.append(len(X))
        return original(self, X, space, **kw)

    def counted_gradient(self, x, k):  # each one pass of the tangent kernel
        gradients.append(len(x))
        return gradient(self, x, k)

    monkeypatch.setattr(explore.CapsuleProblem, "evaluate_designs", counted)
    monkeypatch.setattr(explore.CapsuleProblem, "edge_gradient", counted_gradient)
    monkeypatch.setattr(explore, "kernel_threads", lambda: 1)  # every solve here, counted
    algorithm = explore.make_algorithm(small(gz))
    state = explore.State(algorithm, {})
    assert explore.explore(state)
    assert calls[:8] == [24] * 8  # NSGA-II's generations
    # the edge stage: per pack its sampled designs a population at a time, then its
    # solves: a design at a time, and a gradient in one pass
    samples, rows = small(gz).search.edge_samples, small(gz).search.population_size
    batches = [min(rows, samples - i) for i in range(0, samples, rows)]  # 24, ..., 24, 4
    assert len(calls) > 8 and set(calls[8:]) == {1, *batches}
    assert calls.count(batches[-1]) == len(state.edge)  # (4: not 1)
    assert calls.count(1) == len(state.edge_evaluations.X) == state.n_eval - 8 * 24
    assert len(gradients) > 0 and set(gradients) == {state.algorithm.problem.edge_space.n_var}
    gen, X, F, G = state.arrays()
    assert np.all(X[:, -1] == np.round(X[:, -1]))  # whole Np throughout
    assert np.all((X[:, -1] >= 1) & (X[:, -1] <= gz.pack.n_parallel_max))


def test_same_seed_same_front(gz, tmp_path):
    a = explorer_runs.run_explorer(small(gz), tmp_path / "a").front
    b = explorer_runs.run_explorer(small(gz), tmp_path / "b").front
    pd.testing.assert_frame_equal(a, b)
    c = explorer_runs.run_explorer(small(gz, seed=4), tmp_path / "c").front
    assert not c.equals(a)


def test_interrupted_run_resumes_to_the_uninterrupted_front(gz, tmp_path):
    exp = small(gz, generations=10, checkpoint_every=3)
    reference = explorer_runs.run_explorer(exp, tmp_path / "ref").front

    def ctrl_c_at_generation_5(progress):
        if progress.generation == 5:
            signal.raise_signal(signal.SIGINT)

    stopped = explorer_runs.run_explorer(exp, tmp_path / "run", on_progress=ctrl_c_at_generation_5)
    assert stopped.info["status"] == "interrupted"
    assert stopped.info["generations_done"] == 5
    assert (tmp_path / "run" / "checkpoint.json").exists()
    assert len(stopped.front) > 0  # the front so far is written
    with pytest.raises(hlevo.ConfigError, match="interrupted run"):
        explorer_runs.run_explorer(exp, tmp_path / "run")  # would overwrite it
    with pytest.raises(hlevo.ConfigError, match="differs"):
        explorer_runs.run_explorer(small(gz, generations=11), tmp_path / "run", resume=True)
    resumed = explorer_runs.run_explorer(exp, tmp_path / "run", resume=True)
    assert resumed.info["status"] == "complete"
    assert not (tmp_path / "run" / "checkpoint.json").exists()
    pd.testing.assert_frame_equal(resumed.front, reference)
    assert resumed.info["n_eval"] == load_run(tmp_path / "ref").info["n_eval"]
    with pytest.raises(hlevo.ConfigError, match="complete: nothing to resume"):
        explorer_runs.run_explorer(exp, tmp_path / "run", resume=True)


def test_ctrl_c_while_the_run_folder_is_written_waits_for_it(gz, tmp_path, monkeypatch):
    """A finished search is never lost to a Ctrl-C in the second its folder takes to
    write: the folder is written whole, then the interrupt is raised (before a report)."""
    exp = small(gz, generations=6)
    reference = explorer_runs.run_explorer(exp, tmp_path / "ref")
    write = store.write_frame_parquet

    def ctrl_c_then_write(path, frame):
        signal.raise_signal(signal.SIGINT)
        write(path, frame)

    monkeypatch.setattr(store, "write_frame_parquet", ctrl_c_then_write)
    with pytest.raises(KeyboardInterrupt, match="complete; hlevo report .*run writes"):
        explorer_runs.run_explorer(exp, tmp_path / "run")
    done = load_run(tmp_path / "run")
    assert done.info["status"] == "complete"
    assert not (tmp_path / "run" / "checkpoint.json").exists()
    pd.testing.assert_frame_equal(done.front, reference.front)
    from hlevo.review.report import write_report  # what the message says to do

    write_report(tmp_path / "run")  # draws the run's own figure too, which hlevo run did not
    assert (tmp_path / "run" / "hypervolume.png").stat().st_size > 0


def test_a_figure_that_fails_loses_none_of_the_run_folder(gz, tmp_path, monkeypatch):
    """Where the figures are drawn here (a daemon, such as a Dask worker), as where they
    are forked: the tables and run.json are written before a figure's error is raised."""
    from hlevo.review import figures as plots

    def broken(history):
        raise ValueError("no such column")

    monkeypatch.setattr(plots, "hypervolume_figure", broken)
    for fork in (True, False):
        monkeypatch.setattr(plots, "can_fork", lambda fork=fork: fork)
        out = tmp_path / f"fork_{fork}"
        with pytest.raises(RuntimeError, match="drawing the figure hypervolume failed"):
            hlevo.run(small(gz, population=24, generations=4), out, report=False)
        assert load_run(out).info["status"] == "complete"
        assert (out / "front.csv").exists() and (out / "evaluations.parquet").exists()


def test_run_folder_and_front_rows_resimulate(gz, tmp_path):
    run = hlevo.run(small(gz, population=40, generations=15), tmp_path / "run", report=False)
    for name in ("front.csv", "evaluations.parquet", "config.yaml", "run.json", "pareto.png",
                 "pareto.svg", "hypervolume.png", "hypervolume.svg"):
        assert (tmp_path / "run" / name).stat().st_size > 0, name
    info = json.loads((tmp_path / "run" / "run.json").read_text())
    assert info["n_eval"] == len(run.evaluations)
    assert (run.evaluations.stage == "nsga2").sum() == 40 * 15  # and the edge stage's
    assert [h["generation"] for h in info["history"]] == list(range(1, 16))
    assert set(info["versions"]) >= {"numpy", "numba", "pymoo"}
    front = run.front
    assert len(front) > 3 and front["n_parallel"].dtype == np.int64
    assert front["feasible"].all()
    for i in range(len(front)):
        sim = run.simulate(i)
        assert sim.metrics["feasible"]
        assert sim.metrics["n_cells"] == front.loc[i, "n_cells"] == front.loc[i, "f:n_cells"]
        assert sim.metrics["accel_norm"] == pytest.approx(-front.loc[i, "f:-accel_norm"], rel=1e-12)
        assert sim.metrics["travel_time_avg_s"] == pytest.approx(front.loc[i, "travel_time_avg_s"],
                                                                 rel=1e-12)
    # non-dominated: more cells always buys a larger ||a||_2
    assert np.all(np.diff(front["n_cells"]) > 0) and np.all(np.diff(front["accel_norm"]) > 0)


def constant_profile_front_hv(exp):
    """Brute force over constant-per-zone profiles and every Np: a front to beat."""
    A = constant_profiles(exp)
    n_par = np.arange(1, exp.pack.n_parallel_max + 1)
    ev = hlevo.evaluate(exp, np.repeat(A, len(n_par), 0), np.tile(n_par, len(A)))
    F = exp.objectives.F(ev.metrics)
    G = constraint_matrix(exp, ev.violations)
    return exp.objectives.hypervolume(F[front_indices(F, G)])


@pytest.mark.slow
def test_front_beats_brute_force_over_constant_profiles(gz, tmp_path):
    exp = small(gz, population=100, generations=60, seed=1)
    run = explorer_runs.run_explorer(exp, tmp_path / "run")
    hv = exp.objectives.hypervolume(run.F)
    assert hv > 1.02 * constant_profile_front_hv(exp)


def test_cli_run_and_its_errors(gz, tmp_path, capsys):
    path = tmp_path / "exp.yaml"
    text = (gz.source.read_text().replace("population_size: 300", "population_size: 16")
            .replace("generations: 400",
                     "generations: 4\n  edge_iterations: 2\n  edge_samples: 100")
            .replace("../problems", str(gz.source.parents[1] / "problems")))
    path.write_text(text)
    out = tmp_path / "run"
    assert main(["run", str(path), "--out", str(out), "--quiet"]) == 0
    stdout = capsys.readouterr().out
    assert "Pareto-optimal feasible designs" in stdout and str(out) in stdout
    assert main(["run", str(path), "--out", str(out), "--resume"]) == 2
    assert "nothing to resume" in capsys.readouterr().err


@pytest.mark.parametrize("objectives", [("n_cells", "travel_time_avg_s"),
                                        ("n_cells", "-accel_norm", "energy_Wh_per_pax_km")])
def test_other_objectives_from_the_metric_names(gz, tmp_path, objectives):
    run = explorer_runs.run_explorer(small(gz, objectives=objectives), tmp_path / "run")
    assert [c for c in run.front if c.startswith("f:")] == [f"f:{o}" for o in objectives]
    assert len(run.front) > 0 and run.front.feasible.all()
    F = run.front.filter(like="f:").to_numpy()
    for i in range(len(F)):  # no row is weakly dominated by another (pairwise, by hand)
        others = np.delete(F, i, axis=0)
        assert not np.any(np.all(others <= F[i], axis=1) & np.any(others < F[i], axis=1))
    assert 0 < run.info["history"][-1]["hypervolume"] <= 1


def test_explorer_run_never_resumes_or_deletes_another_runs_checkpoint(gz, tmp_path):
    """The one way to get an explorer run (reproduce, sweeps, studies): a checkpoint of other
    inputs is refused and left as it was; this run's own is resumed to the uninterrupted
    front; a finished run is reused."""
    exp = small(gz, generations=6, checkpoint_every=2)
    folder = tmp_path / "run"

    def ctrl_c_at_generation_3(progress):
        if progress.generation == 3:
            signal.raise_signal(signal.SIGINT)

    stopped, outcome = explorer_runs.explorer_run(exp, folder, on_progress=ctrl_c_at_generation_3)
    assert outcome == "computed" and stopped.info["status"] == "interrupted"
    files = {p.name: p.read_bytes() for p in folder.iterdir()}
    said = []
    for other in (small(gz, generations=7, checkpoint_every=2),  # another budget
                  small(gz, generations=6, seed=4, checkpoint_every=2),  # another seed
                  dataclasses.replace(exp, pack=dataclasses.replace(exp.pack,
                                                                    n_parallel_max=60))):
        with pytest.raises(hlevo.ConfigError, match="checkpoint.json of an interrupted run that "
                           "is not this one .*: it is neither resumed nor deleted"):
            explorer_runs.explorer_run(other, folder, say=said.append)
    assert said == [] and {p.name: p.read_bytes() for p in folder.iterdir()} == files
    damaged = tmp_path / "damaged"
    damaged.mkdir()
    (damaged / "checkpoint.json").write_bytes(b'{"format": "hlevo check')
    with pytest.raises(hlevo.ConfigError, match="neither resumed nor deleted"):
        explorer_runs.explorer_run(exp, damaged)
    assert (damaged / "checkpoint.json").read_bytes() == b'{"format": "hlevo check'

    resumed, outcome = explorer_runs.explorer_run(exp, folder, say=said.append)
    assert outcome == "resumed" and resumed.info["status"] == "complete"
    assert said == [f"continuing the interrupted run in {folder}"]
    assert not (folder / "checkpoint.json").exists()
    reference = explorer_runs.run_explorer(exp, tmp_path / "ref").front
    pd.testing.assert_frame_equal(resumed.front, reference, check_exact=True)
    stamp = (folder / "run.json").stat().st_mtime_ns
    again, outcome = explorer_runs.explorer_run(exp, folder, say=said.append)
    assert outcome == "reused" and (folder / "run.json").stat().st_mtime_ns == stamp
    assert said[-1] == f"reusing the finished run in {folder}"
    pd.testing.assert_frame_equal(again.front, resumed.front)
    # hlevo run's flags decide over what the folder holds: --force replaces the damaged file
    replaced, outcome = explorer_runs.explorer_run(small(gz, generations=2), damaged, force=True)
    assert outcome == "computed" and replaced.info["status"] == "complete"
    assert not (damaged / "checkpoint.json").exists()


def test_force_replaces_an_interrupted_run(gz, tmp_path, capsys):
    exp = small(gz, generations=6, checkpoint_every=2)

    def ctrl_c_at_generation_3(progress):
        if progress.generation == 3:
            signal.raise_signal(signal.SIGINT)

    stopped = explorer_runs.run_explorer(exp, tmp_path / "run", on_progress=ctrl_c_at_generation_3)
    assert stopped.info["status"] == "interrupted"
    (tmp_path / "run" / "notes.txt").write_text("mine")
    with pytest.raises(hlevo.ConfigError, match="continue it with --resume, replace it with "
                       "--force, or choose another folder"):
        explorer_runs.run_explorer(exp, tmp_path / "run")
    with pytest.raises(hlevo.ConfigError, match="give one of them"):
        explorer_runs.run_explorer(exp, tmp_path / "run", resume=True, force=True)
    replaced = explorer_runs.run_explorer(small(gz, generations=5, seed=4), tmp_path / "run",
                                          force=True)
    assert replaced.info["status"] == "complete" and replaced.info["seed"] == 4
    assert not (tmp_path / "run" / "checkpoint.json").exists()
    assert (tmp_path / "run" / "notes.txt").read_text() == "mine"  # only a run's files go
    (tmp_path / "run" / "report.md").write_text("the report of the run before")
    # a finished run: replaced
    explorer_runs.run_explorer(small(gz, generations=2), tmp_path / "run")
    assert (not (tmp_path / "run" / "report.md").exists()
            and (tmp_path / "run" / "notes.txt").exists())
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "thesis.tex").write_text("not a run")
    assert main(["run", str(gz.source), "--out", str(tmp_path / "other"), "--force",
                 "--quiet"]) == 2
    assert "is not a run folder (no run.json or checkpoint.json): not clearing it" in (
        capsys.readouterr().err)


@pytest.mark.parametrize("report", [True, False])
def test_the_pareto_figure_is_drawn_once(gz, tmp_path, monkeypatch, report):
    """``hlevo.run`` draws it once: with the report's picks marked, or without a report as
    the explorer's own."""
    log = tmp_path / "drawn.txt"  # (the report draws in child processes: a file sees it)
    from hlevo.review import figures as plots

    original = plots.pareto_figure

    def counted(*args, **kwargs):
        with log.open("a") as f:
            f.write(f"{kwargs.get('picks') is not None}\n")
        return original(*args, **kwargs)

    monkeypatch.setattr(plots, "pareto_figure", counted)
    hlevo.run(small(gz, population=16, generations=3), tmp_path / "run", report=report)
    assert log.read_text().split() == [str(report)]
    assert (tmp_path / "run" / "pareto.png").stat().st_size > 0
