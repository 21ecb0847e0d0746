"""The epsilon-constraint reference: max ||a||_2 with Np fixed, and the monotone front it
relies on."""

import numpy as np
import pytest
from test_baseline import with_baseline
from test_explore import small

import hlevo
from hlevo.cli import main
from hlevo.model.spaces import SplineSpace
from hlevo.references.gradient import EPSILON_W, WeightedSumNLP, epsilon_grid
from hlevo.review.compare import compare_runs
from hlevo.runs.explorer import run_explorer
from hlevo.runs.gradient import run_epsilon


@pytest.mark.parametrize("name", ["geneva_zurich", "route_500km", "route_1000km"])
def test_more_cells_never_make_a_feasible_design_infeasible(experiments, name):
    """The pack enters every constraint through the mass per cell, which falls as Np grows,
    and the kinematics do not depend on Np: a profile feasible at Np is feasible at every
    larger Np, with the same ||a||_2 (docs/model.md). Random designs of the explorer's space."""
    exp = experiments[name]
    space = SplineSpace(exp)
    rng = np.random.default_rng(7)
    X = rng.random((4000, space.n_var)) ** rng.uniform(1, 20, (4000, 1))
    X[:, -1] = rng.integers(exp.pack.n_parallel_min, exp.pack.n_parallel_max + 1, 4000)
    accel, n_par = space.accel(X), space.n_parallel(X)
    base = hlevo.evaluate(exp, accel, n_par)
    ok = base.metrics["feasible"]
    assert 50 < ok.sum() < len(ok)  # both kinds are there to test
    for extra in (1, 2, 5, 17, exp.pack.n_parallel_max):
        more = np.minimum(n_par[ok] + extra, exp.pack.n_parallel_max)
        moved = hlevo.evaluate(exp, accel[ok], more)
        assert moved.metrics["feasible"].all()
        np.testing.assert_array_equal(moved.metrics["accel_norm"], base.metrics["accel_norm"][ok])
        for key in ("peak_cell_current_A", "peak_traction_power_W"):  # per cell: never more
            per_cell = moved.metrics[key] / (more if key == "peak_traction_power_W" else 1)
            before = base.metrics[key][ok] / (n_par[ok] if key == "peak_traction_power_W" else 1)
            assert np.all(per_cell <= before * (1 + 1e-12))


def test_epsilon_grid_runs_from_the_smallest_pack_to_the_bound():
    assert epsilon_grid(17, 120) == [17, 18, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120]
    assert epsilon_grid(25, 200)[:4] == [25, 26, 28, 30]
    assert epsilon_grid(5, 6) == [5, 6]


def test_with_np_fixed_the_nlp_maximises_the_norm_at_that_pack(gz):
    nlp = WeightedSumNLP(gz)
    s = nlp.solve(EPSILON_W, 0.6, 0.0, n_parallel=17)
    assert s.success and s.n_parallel_continuous == 17
    sim = hlevo.simulate(gz, s.accel_m_s2, 17)
    assert sim.metrics["feasible"]  # the SoC, speed, current and time limits hold with margin
    # the weighted sum at w = 100 (relaxed Np 16.6, rounded up) reaches 19.0 at Np 17
    assert sim.metrics["accel_norm"] > 19.0


@pytest.fixture(scope="module")
def reference(gz, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("epsilon")
    explorer = run_explorer(small(gz, population=40, generations=15), tmp / "nsga2")
    exp = with_baseline(gz, a_init_m_s2=(0.6,))
    run = run_epsilon(exp, tmp / "eps", n_parallel=[40, 38], start_from=explorer.path)
    return explorer, run, tmp


def test_reference_front_is_feasible_monotone_and_reproducible(reference):
    explorer, run, _ = reference
    front = run.front
    assert run.info["kind"] == "epsilon" and run.info["status"] == "complete"
    assert front.n_parallel.tolist() == [38, 40] and front.feasible.all()
    assert front.accel_norm[1] >= front.accel_norm[0]  # 40 starts from 38's best
    for i in range(len(front)):  # every row re-simulates to its stored values
        sim = run.simulate(i)
        assert sim.metrics["accel_norm"] == front.accel_norm[i]
        assert sim.metrics["feasible"]
    # never worse than the run it started from, at the same or fewer cells
    for _, row in front.iterrows():
        fit = explorer.front[explorer.front.n_parallel <= row.n_parallel]
        assert row.accel_norm >= fit.accel_norm.max()
    solves = run.evaluations
    assert {"constant 0.6", "Np 38's best"} <= set(solves.start)
    assert any(s.startswith(str(explorer.path)) for s in solves.start)


def test_reference_compares_with_other_fronts(reference):
    explorer, run, tmp = reference
    table = compare_runs([explorer.path, run.path], tmp / "cmp")
    assert table.kind.tolist() == ["nsga2", "epsilon"]
    assert (tmp / "cmp" / "compare.png").exists()


def test_cli_epsilon_options_are_checked(capsys):
    from conftest import EXPERIMENTS

    gz = str(EXPERIMENTS["geneva_zurich"])
    for argv, expected in (
        (["--method", "epsilon", "--np", "17,500"],
         "--np: Np 500 is outside the pack's bounds [1, 120]"),
        (["--np", "17"], "--np: only for --method epsilon"),
        (["--method", "epsilon", "--np", "17", "--profile", "spline"], "--profile: the epsilon"),
    ):
        assert main(["baseline", gz, "--out", "/nonexistent/x", *argv]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and expected in err, err
