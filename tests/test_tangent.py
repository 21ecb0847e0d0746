"""The edge stage's gradients by forward mode (hlevo.model.kernel.blend_tangents,
hlevo.model.forward.blend_linearised) against the kernel they differentiate."""

import dataclasses

import numpy as np
import pytest
from conftest import ROOT

import hlevo
from hlevo.model import forward as model
from hlevo.problem.schema import UserError
from hlevo.search.explorer import STEP, CapsuleProblem, ProfileSampling


def _variant(name: str, **parts):
    """A shipped experiment with some of its parts replaced: ``part={field: value}``."""
    exp = hlevo.load_experiment(ROOT / "experiments" / f"{name}.yaml")
    return dataclasses.replace(exp, **{k: dataclasses.replace(getattr(exp, k), **v)
                                       for k, v in parts.items()})


#: Each branch of the derivatives somewhere: the default problem; the cell's heating with
#: cooling and the end-of-life cell; the propulsion's power rating below the cell's; a thrust
#: rating; a cut-off voltage that limits the decoded current; a charging current and
#: capacity at which regeneration reaches the charge-voltage limit.
CASES = {
    "default": lambda: _variant("geneva_zurich"),
    "service, cooled": lambda: _variant("geneva_zurich_service", thermal={"r_th_K_W": 2.0}),
    "power rating": lambda: _variant("geneva_zurich_rated"),
    "thrust rating": lambda: _variant("geneva_zurich", propulsion={"max_thrust_kN": 60.0}),
    "cut-off": lambda: _variant("geneva_zurich", cell={"v_cutoff_V": 3.3}),
    "charge voltage": lambda: _variant("geneva_zurich", cell={"i_charge_max_A": 400.0,
                                                              "capacity_Ah": 100.0}),
}
#: Results that are sums over the steps or states at a step (no maximum over the steps).
SMOOTH = ("accel_norm", "soc_end_cruise", "soc_final", "travel_time_avg_s", "travel_time_s",
          "energy_Wh_per_pax_km")


@pytest.fixture(scope="module", params=list(CASES))
def case(request):
    """An experiment, its problem and edge-family designs at a middle pack: one that
    arrives within every limit and one that breaks some."""
    exp = CASES[request.param]()
    problem = CapsuleProblem(exp)
    n = (exp.pack.n_parallel_min + exp.pack.n_parallel_max) // 2
    U = problem.into_edge_space(ProfileSampling.at_pack(problem, 200, n, 1), n)
    ok = problem.edge_evaluations(U).feasible
    assert ok.any() and not ok.all()
    return exp, problem, U[[np.argmax(ok), np.argmin(ok)]]


def _linearised(problem, x, step, down=None):
    return problem.edge_space.linearised(x, step, down)


def test_its_values_are_the_kernels_bit_for_bit(case):
    """Every metric of the sampled designs, of all genes 0 and all 1, and of a pack of 2
    (whose cells cannot deliver even the zones' lower bounds)."""
    exp, problem, designs = case
    n = problem.edge_space.n_var - 1
    extra = [np.append(np.full(n, g), designs[0, -1]) for g in (0.0, 1.0)]
    for x in [*designs, *extra, np.append(designs[0, :-1], 2.0)]:
        moved = _linearised(problem, x, 0.0)  # every row: the results themselves
        direct = problem.evaluate_designs(x[None], problem.edge_space).metrics
        for name, value in direct.items():
            if name != "feasible":
                np.testing.assert_array_equal(moved[name], np.repeat(value, len(moved[name])),
                                              err_msg=name)


def test_a_design_that_never_moves_has_the_kernels_values(gz):
    """A first zone whose lower bound is 0 and genes 0: the capsule never leaves."""
    route = gz.route
    zones = (dataclasses.replace(route.zones[0], a_min_g=0.0), *route.zones[1:])
    exp = dataclasses.replace(gz, route=dataclasses.replace(route, zones=zones))
    problem = CapsuleProblem(exp)
    x = np.append(np.zeros(problem.edge_space.n_var - 1), 60.0)
    direct = problem.evaluate_designs(x[None], problem.edge_space).metrics
    assert direct["travel_time_s"][0] == model.NEVER_ARRIVES_S
    moved = _linearised(problem, x, 0.0)
    for name, value in direct.items():
        if name != "feasible":
            np.testing.assert_array_equal(moved[name], np.repeat(value, len(moved[name])),
                                          err_msg=name)
    dF, dM = problem.edge_gradient(x, 1)
    assert np.all(np.isfinite(dF)) and np.all(np.isfinite(dM))


def test_its_derivatives_are_central_differences_of_the_kernel(case):
    """With every gene inside its bounds (the designs' genes moved into [0.1, 0.9])."""
    exp, problem, designs = case
    for x in designs:
        _check_against_differences(problem, np.append(0.1 + 0.8 * x[:-1], x[-1]))


def test_a_pack_too_small_for_the_zones_bounds_has_the_kernels_derivatives(gz):
    """Np 2: the cells cannot deliver even the lower bounds' power (the current of maximum
    power on those steps)."""
    problem = CapsuleProblem(gz)
    x = np.append(np.full(problem.edge_space.n_var - 1, 0.5), 2.0)
    assert problem.evaluate_designs(x[None], problem.edge_space).violations["power"][0] > 0
    _check_against_differences(problem, x)


def _check_against_differences(problem, x):
    """The sums' and end states' derivatives at ``x`` agree to 1e-7 of the largest with
    central differences of the kernel of step 1e-4 or 1e-5, whichever is closer: each has
    its own error below that (truncation at the larger step, from the first step's speed
    from rest; rounding and the regeneration's small kinks at the smaller). Where the
    one-sided differences (step 1e-4) disagree by more than 1e-3 of it, a kink within the
    step (a limit that takes over), with the one on the design's side to 1e-4 (its
    truncation)."""
    space = problem.edge_space
    m = _linearised(problem, x, 1e-6)
    n = len(x) - 1
    here = problem.evaluate_designs(x[None], space).metrics
    moved = {}
    for h in (1e-4, 1e-5):
        plus, minus = np.tile(x, (n, 1)), np.tile(x, (n, 1))
        plus[np.arange(n), np.arange(n)] += h
        minus[np.arange(n), np.arange(n)] -= h
        moved[h] = [problem.evaluate_designs(P, space).metrics for P in (plus, minus)]
    names = [k for k in (*SMOOTH, "eol_soc_end_cruise") if np.all(np.isfinite(m[k]))]
    for name in names:
        tangent = (m[name][:n] - m[name][n:]) / 2e-6
        scale = np.abs(tangent).max()
        assert scale > 0, name
        (up, down), (up5, down5) = moved[1e-4], moved[1e-5]
        forward, backward = (up[name] - here[name]) / 1e-4, (here[name] - down[name]) / 1e-4
        central = np.stack([(up[name] - down[name]) / 2e-4, (up5[name] - down5[name]) / 2e-5])
        closer = central[np.argmin(np.abs(central - tangent), axis=0), np.arange(n)]
        smooth = np.abs(forward - backward) <= 1e-3 * scale  # (a kink: a jump)
        assert smooth.mean() > 0.9, name  # kinks are the exception
        np.testing.assert_allclose(tangent[smooth], closer[smooth], rtol=0,
                                   atol=1e-7 * scale, err_msg=name)
        side = np.minimum(np.abs(tangent - forward), np.abs(tangent - backward))
        assert np.all(side[~smooth] <= 1e-4 * scale), name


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


@pytest.mark.parametrize("name, n_parallel, metric, sign", [
    ("default", 60, "peak_cell_current_A", 1.0),  # the current held at I_max
    ("cut-off", 100, "min_cell_voltage_V", -1.0),  # the voltage held at the cut-off
])
def test_a_peak_tied_by_several_steps_is_differentiated_as_differences_see_it(
        name, n_parallel, metric, sign):
    """Every share 1: the decoded steps hold a limit, many of them tied for the peak (the
    largest current, the lowest voltage). Its derivative by a gene from below is about 0,
    as a difference stepping down sees it (the other steps keep the peak); from above, the
    largest of the tied steps' (the smallest for the minimum)."""
    problem = CapsuleProblem(CASES[name]())
    n = problem.edge_space.n_var - 1
    x = np.append(np.ones(n), float(n_parallel))
    below = _linearised(problem, x, 1e-6, np.ones(n, bool))[metric]
    above = _linearised(problem, x, 1e-6, np.zeros(n, bool))[metric]
    d_below, d_above = [(d[:n] - d[n:]) / 2e-6 for d in (below, above)]
    scale = np.abs(d_above).max()
    assert np.abs(d_below).max() < 1e-6 * scale
    assert (sign * (d_above - d_below) >= 0).all() and scale > 0.1  # [A] or [V] a unit gene
    step = -1e-6  # a difference stepping down: the same
    P = x + np.pad(np.diag(np.full(n, step)), ((0, 0), (0, 1)))
    peaks = problem.evaluate_designs(np.vstack([x, P]), problem.edge_space).metrics[metric]
    np.testing.assert_allclose(d_below, (peaks[1:] - peaks[0]) / step, rtol=0,
                               atol=1e-4 * scale)


def test_bad_knots_are_a_user_error(gz):
    space = CapsuleProblem(gz).edge_space
    left, right, w = space._interpolation
    u = np.full(space.n_var - 1, 0.5)
    with pytest.raises(UserError, match="knots must give each"):
        model.blend_linearised(gz, u, (left[:-1], right[:-1], w[:-1]), 60, 1e-6)
    with pytest.raises(UserError, match="knots must give each"):
        model.blend_linearised(gz, u, (left, right + len(u), w), 60, 1e-6)
    with pytest.raises(UserError, match="down must give each"):
        model.blend_linearised(gz, u, (left, right, w), 60, 1e-6, np.ones(3, bool))
    with pytest.raises(UserError, match="finite"):
        model.blend_linearised(gz, np.full_like(u, np.nan), (left, right, w), 60, 1e-6)
