"""The edge stage's gradients by forward mode (hlevo.kernel.blend_tangents,
hlevo.model.blend_linearised) against the kernel they differentiate."""

import numpy as np
import pytest
from conftest import ROOT

import hlevo
from hlevo import model
from hlevo.edge import STEP
from hlevo.explore import CapsuleProblem, ProfileSampling
from hlevo.schema import UserError

#: The default problem; with the cell's heating and end-of-life cell; with the propulsion's
#: ratings (the power's cap binds where the rating is below the cell's).
CASES = ("geneva_zurich", "geneva_zurich_service", "geneva_zurich_rated")
#: Results that are sums over the steps or states at a step (no maximum over the steps).
SMOOTH = ("accel_norm", "soc_end_cruise", "soc_final", "travel_time_avg_s", "travel_time_s",
          "energy_Wh_per_pax_km")


@pytest.fixture(scope="module", params=CASES)
def case(request):
    """An experiment, its problem and edge-family designs at a middle pack: one that
    arrives within every limit and one that breaks some."""
    exp = hlevo.load_experiment(ROOT / "experiments" / f"{request.param}.yaml")
    problem = CapsuleProblem(exp)
    n = (exp.pack.n_parallel_min + exp.pack.n_parallel_max) // 2
    U = problem.into_edge_space(ProfileSampling.at_pack(problem, 200, n, 1), n)
    ok = problem.edge_evaluations(U).feasible
    assert ok.any() and not ok.all()
    return exp, problem, U[[np.argmax(ok), np.argmin(ok)]]


def _linearised(problem, x, step, down=None):
    return problem.edge_space.linearised(x, step, down)


def test_its_values_are_the_kernels_bit_for_bit(case):
    exp, problem, designs = case
    for x in designs:
        moved = _linearised(problem, x, 0.0)  # every row: the results themselves
        direct = problem.evaluate_designs(x[None], problem.edge_space).metrics
        for name, value in direct.items():
            if name != "feasible":
                np.testing.assert_array_equal(moved[name], np.repeat(value, len(moved[name])),
                                              err_msg=name)


def test_its_derivatives_are_central_differences_of_the_kernel(case):
    """With every gene inside its bounds (the designs' genes moved into [0.1, 0.9]), the
    sums' and end states' derivatives agree with central differences (step 1e-5) of the
    kernel to 1e-7 of the largest: the differences' own error at this step (rounding and
    third derivatives) is below 1e-8."""
    exp, problem, designs = case
    space, h = problem.edge_space, 1e-5
    for x in designs:
        x = np.append(0.1 + 0.8 * x[:-1], x[-1])
        m = _linearised(problem, x, 1e-6)
        n = len(x) - 1
        plus, minus = np.tile(x, (n, 1)), np.tile(x, (n, 1))
        plus[np.arange(n), np.arange(n)] += h
        minus[np.arange(n), np.arange(n)] -= h
        up, down = (problem.evaluate_designs(P, space).metrics for P in (plus, minus))
        names = [k for k in (*SMOOTH, "eol_soc_end_cruise") if np.all(np.isfinite(m[k]))]
        for name in names:
            tangent = (m[name][:n] - m[name][n:]) / 2e-6
            central = (up[name] - down[name]) / (2 * h)
            scale = np.abs(tangent).max()
            assert scale > 0, name
            np.testing.assert_allclose(tangent, central, rtol=0, atol=1e-7 * scale,
                                       err_msg=name)


def test_the_edge_gradient_is_the_forward_difference_it_replaces(case):
    """Through the objective and every margin, against the edge stage's forward differences
    (step STEP, down where a gene is within STEP of 1): agreement to the differences'
    truncation error, 1e-5 of each derivative's largest (measured: 4e-6 at most)."""
    exp, problem, designs = case
    k = exp.objectives.at_fixed_pack
    for x in designs:
        dF, dM = problem.edge_gradient(x, k)
        u = x[:-1]
        step = np.where(u + STEP <= 1.0, STEP, -STEP)
        e = problem.edge_evaluations(x + np.pad(np.diag(step), ((0, 0), (0, 1))))
        base = problem.edge_evaluations(x[None])
        fd_F = (e.F[:, k] - base.F[0, k]) / step
        fd_M = (e.M - base.M[0]) / step[:, None]
        np.testing.assert_allclose(dF, fd_F, rtol=0, atol=1e-5 * np.abs(fd_F).max())
        for j in range(dM.shape[1]):
            scale = np.abs(fd_M[:, j]).max()
            if scale > 1e-6:  # (a margin that no gene moves: differences of rounding)
                np.testing.assert_allclose(dM[:, j], fd_M[:, j], rtol=0, atol=1e-5 * scale,
                                           err_msg=f"margin {j}")
            else:
                assert np.abs(dM[:, j]).max() < 1e-6, f"margin {j}"


def test_a_peak_tied_by_several_steps_is_differentiated_as_differences_see_it(gz):
    """Where the decoded current is at its limit on several steps (every share 1), the
    peak current's derivative by a gene from below is the smallest of the tied steps':
    about 0, as a difference stepping down sees it (the other steps keep the peak); from
    above, the largest of theirs."""
    problem = CapsuleProblem(gz)
    x = np.append(np.ones(problem.edge_space.n_var - 1), 60.0)
    n = len(x) - 1
    below = _linearised(problem, x, 1e-6, np.ones(n, bool))["peak_cell_current_A"]
    above = _linearised(problem, x, 1e-6, np.zeros(n, bool))["peak_cell_current_A"]
    d_below, d_above = [(d[:n] - d[n:]) / 2e-6 for d in (below, above)]
    assert np.abs(d_below).max() < 1e-6 * np.abs(d_above).max()
    assert (d_above >= d_below).all() and d_above.max() > 1.0  # [A] per unit gene
    # a difference stepping down: the same
    step = -1e-6
    P = x + np.pad(np.diag(np.full(n, step)), ((0, 0), (0, 1)))
    peaks = problem.evaluate_designs(np.vstack([x, P]), problem.edge_space).metrics[
        "peak_cell_current_A"]
    fd = (peaks[1:] - peaks[0]) / step
    np.testing.assert_allclose(d_below, fd, rtol=0, atol=1e-6 * np.abs(d_above).max())


def test_bad_knots_are_a_user_error(gz):
    space = CapsuleProblem(gz).edge_space
    left, right, w = space._interpolation
    u = np.full(space.n_var - 1, 0.5)
    with pytest.raises(UserError, match="knots must give each"):
        model.blend_linearised(gz, u, (left[:-1], right[:-1], w[:-1]), 60, 1e-6)
    with pytest.raises(UserError, match="knots must give each"):
        model.blend_linearised(gz, u, (left, right + len(u), w), 60, 1e-6)
    with pytest.raises(UserError, match="finite"):
        model.blend_linearised(gz, np.full_like(u, np.nan), (left, right, w), 60, 1e-6)
