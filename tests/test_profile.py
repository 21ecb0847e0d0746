"""The explorer's design spaces (hlevo.model.spaces), both families: B-splines per zone (a
partition of unity, mapped inside the zone bounds) and current-limited arcs (on an arc the
cells deliver the requested share of I_max, or the zone's a_max; off it the capsule is at
a_min); and the edge stage's family of shares of the way to the largest acceleration."""

import dataclasses

import numpy as np
import pytest
from conftest import ROOT, short_route

import hlevo
from hlevo.model import forward as model
from hlevo.model.forward import current_limited_accel
from hlevo.model.spaces import (
    ArcSpace,
    BlendSpace,
    SplineSpace,
    bspline_basis,
    constant_per_zone,
    design_space,
    hat_basis,
)


@pytest.mark.parametrize("n_knots", [1, 2, 3, 4, 7])
def test_bspline_basis_is_a_partition_of_unity(n_knots):
    basis = bspline_basis(n_knots, 210)
    assert basis.shape == (210, n_knots)
    assert np.all(basis >= 0)
    np.testing.assert_allclose(basis.sum(axis=1), 1.0, rtol=1e-14)


def test_design_vector_maps_inside_the_zone_bounds(gz):
    space = SplineSpace(gz)
    assert space.names == ["M1_c0", "M1_c1", "M1_c2", "M1_c3", "M2_c0", "M2_c1", "M2_c2",
                           "M2_c3", "M3_c0", "M3_c1", "n_parallel"]
    rng = np.random.default_rng(0)
    xl, xu = space.bounds
    X = xl + rng.random((500, space.n_var)) * (xu - xl)
    X[:, -1] = np.round(X[:, -1])
    X[:5, :-1] = [[0], [1], [0.5], [1e-300], [1 - 1e-16]]  # extremes
    accel = space.accel(X)
    lo, hi = gz.route.accel_bounds_m_s2()
    assert accel.shape == (500, gz.route.n_propelled)
    assert np.all(accel >= lo) and np.all(accel <= hi)
    np.testing.assert_allclose(accel[0], lo, rtol=1e-15)  # basis sums to 1 within an ulp
    np.testing.assert_allclose(accel[1], hi, rtol=1e-15)
    # equal coefficients in a zone give a constant acceleration there
    np.testing.assert_allclose(accel[2], constant_per_zone(gz.route, [0.475, 0.325, 0.0005]),
                               rtol=1e-12)
    # a design decodes bitwise the same alone or in a batch (objectives reproduce exactly)
    for i in (0, 7, 499):
        np.testing.assert_array_equal(space.accel(X[i])[0], accel[i])
    np.testing.assert_array_equal(space.accel(np.asfortranarray(X[:9])), accel[:9])
    with pytest.raises(ValueError, match="whole number"):
        space.n_parallel(X[:1] + np.append(np.zeros(space.n_var - 1), 0.5))


def test_arcs_are_the_default_family_and_their_genes_are_named(gz):
    space = design_space(gz)
    assert isinstance(space, ArcSpace)
    assert space.names[:3] == ["M1_arc0_start", "M1_arc0_length", "M1_arc0_current"]
    assert space.n_var == 3 * 3 + 1 and space.names[-1] == "n_parallel"


def test_shares_place_each_arc_in_its_zone(gz):
    space = ArcSpace(gz)
    # M1 (50 steps): from 10 % for half the rest; M2 (210 steps): length 0; M3: all at 0.5
    x = np.array([0.1, 0.5, 1.0, 0.3, 0.0, 0.8, 0.0, 1.0, 0.5, 20])
    share = space.shares(x)[0]
    m1, m2, m3 = gz.route.zone_slices()
    assert np.flatnonzero(share[m1]).tolist() == list(range(5, 28))  # steps 5 .. 5 + ceil(22.5)
    assert share[m1][5] == 1.0
    assert not share[m2].any()  # length 0: no step
    assert np.all(share[m3] == 0.5)


def test_on_an_arc_the_current_is_the_requested_share_or_the_acceleration_its_bound(gz):
    n_prop = gz.route.n_propelled
    share = np.zeros((3, n_prop))
    share[0, 1:40] = 1.0
    share[1, 0:50] = 0.4
    share[2, 60:200] = 0.7
    n_par = np.array([17, 30, 60])
    accel = current_limited_accel(gz, share, n_par)
    lo, hi = gz.route.accel_bounds_m_s2()
    assert np.all(accel >= lo) and np.all(accel <= hi)
    np.testing.assert_array_equal(accel[share == 0], np.broadcast_to(lo, share.shape)[share == 0])
    for b in range(3):
        sim = hlevo.simulate(gz, accel[b], int(n_par[b]))
        current = sim.profile.cell_current_A.to_numpy()[1:n_prop + 1]  # row 0: at rest
        on = share[b] > 0
        limit = share[b] * gz.cell.i_max_A
        assert np.all(current[on] <= limit[on])  # held by construction
        at_bound = np.isclose(accel[b], hi, rtol=0, atol=1e-12)
        np.testing.assert_allclose(current[on & ~at_bound], limit[on & ~at_bound], rtol=1e-6)
        assert sim.metrics["peak_cell_current_A"] <= gz.cell.i_max_A


def test_a_design_decodes_alike_alone_and_in_a_population(gz):
    space = ArcSpace(gz)
    rng = np.random.default_rng(3)
    X = rng.random((64, space.n_var))
    X[:, -1] = rng.integers(10, 121, 64)
    A = space.accel(X)
    for i in (0, 17, 63):
        np.testing.assert_array_equal(space.accel(X[i])[0], A[i])


@pytest.mark.parametrize("share, message", [
    (np.full((1, 5), 0.5), "expected 2060 current shares"),
    (np.full((1, 2060), 1.5), r"must lie in \[0, 1\]"),
    (np.full((1, 2060), np.nan), r"must lie in \[0, 1\]"),
    (np.r_[np.full(2059, 0.5), np.nan][None], r"must lie in \[0, 1\]"),
    (np.r_[np.full(2059, 0.5), -np.inf][None], r"must lie in \[0, 1\]"),
])
def test_current_limited_accel_checks_its_inputs(gz, share, message):
    with pytest.raises(ValueError, match=message):
        current_limited_accel(gz, share, [17])


def test_arc_shares_equal_their_definition_with_overlapping_arcs(gz):
    """The arcs' shares equal their definition written with NumPy masks: an arc
    covers the steps [floor(start n), first + ceil(length (n - first))) of its zone, genes
    clipped to [0, 1], the larger share where arcs overlap, 0 off every arc."""
    exp = hlevo.problem.config.changed(gz, {"search.arcs": {"M1": 3, "M2": 0, "M3": 2}})
    space = ArcSpace(exp)
    X = np.random.default_rng(1).random((400, space.n_var)) * 1.2 - 0.1  # some outside [0, 1]
    X[:40, :-1] = np.random.default_rng(2).choice([0.0, 0.5, 1.0], (40, space.n_var - 1))
    want, col = np.zeros((len(X), exp.route.n_propelled)), 0
    for n_arcs, steps in zip(space.arcs.values(), exp.route.zone_slices()):
        n, j = steps.stop - steps.start, np.arange(steps.stop - steps.start)
        for _ in range(n_arcs):
            start, length, current = (np.clip(X[:, col + k], 0.0, 1.0) for k in range(3))
            first = np.floor(start * n)
            last = first + np.ceil(length * (n - first))
            on = (j >= first[:, None]) & (j < last[:, None])
            want[:, steps] = np.maximum(want[:, steps], np.where(on, current[:, None], 0.0))
            col += 3
    np.testing.assert_array_equal(space.shares(X), want)


def test_arcs_evaluate_as_their_shares_bit_for_bit(gz):
    """The explorer's evaluations, the kernel filling each design's shares from its arcs'
    steps, give what the shares written out give: overlapping arcs, genes outside [0, 1],
    arcs of no step and arcs to the zone's end, a population of several kernel blocks."""
    exp = hlevo.problem.config.changed(gz, {"search.arcs": {"M1": 3, "M2": 0, "M3": 2}})
    space = ArcSpace(exp)
    rng = np.random.default_rng(4)
    X = rng.random((150, space.n_var)) * 1.2 - 0.1
    X[:40, :-1] = rng.choice([0.0, 0.5, 1.0], (40, space.n_var - 1))
    X[:, -1] = rng.integers(10, 121, len(X))
    arcs, shares = space.evaluate(X), model.evaluate_shares(exp, space.shares(X),
                                                              space.n_parallel(X))
    assert 0 < arcs.metrics["feasible"].sum() < len(X)
    for name, value in arcs.metrics.items():
        np.testing.assert_array_equal(value, shares.metrics[name], err_msg=name)
    for name, value in arcs.violations.items():
        np.testing.assert_array_equal(value, shares.violations[name], err_msg=name)


@pytest.mark.parametrize("arcs, message", [
    (np.zeros((1, 4)), "three numbers each"),
    (np.array([[0.0, 2061.0, 0.5]]), "whole numbers from 0 to 2060"),
    (np.array([[-1.0, 10.0, 0.5]]), "whole numbers from 0 to 2060"),
    (np.array([[0.5, 10.0, 0.5]]), "whole numbers from 0 to 2060"),
    (np.array([[np.nan, 10.0, 0.5]]), "whole numbers from 0 to 2060"),
    (np.array([[0.0, 10.0, 1.5]]), r"must lie in \[0, 1\]"),
    (np.array([[0.0, 10.0, np.nan]]), r"must lie in \[0, 1\]"),
])
def test_evaluate_arcs_checks_its_inputs(gz, arcs, message):
    with pytest.raises(ValueError, match=message):
        model.evaluate_arcs(gz, arcs, [17])


def test_arc_genes_must_be_finite(gz):
    x = np.array([0.1, np.nan, 1.0, 0.3, 0.0, 0.8, 0.0, 1.0, 0.5, 20])
    with pytest.raises(ValueError, match="design vectors must be finite numbers"):
        ArcSpace(gz).evaluate(x)


# ------------------------------------------------------------ the edge stage's family


@pytest.mark.parametrize("n_knots, n_steps", [(1, 7), (2, 7), (4, 50), (8, 210), (50, 50),
                                              (60, 30)])
def test_hat_basis_interpolates_between_neighbouring_knots(n_knots, n_steps):
    basis = hat_basis(n_knots, n_steps)
    assert basis.shape == (n_steps, min(n_knots, n_steps))
    np.testing.assert_allclose(basis.sum(axis=1), 1.0)
    assert np.all(basis >= 0) and np.all((basis > 0).sum(axis=1) <= 2)
    if n_knots >= n_steps:
        np.testing.assert_array_equal(basis, np.eye(n_steps))
    elif n_knots > 1:  # first and last knot at the zone's first and last step
        assert basis[0, 0] == 1.0 and basis[-1, -1] == 1.0


def test_blend_genes_span_the_lower_bound_to_the_largest_acceleration(gz):
    space = BlendSpace(gz)
    assert space.knots == {"M1": 50, "M2": 16, "M3": 16}
    assert space.names[:2] == ["M1_b0", "M1_b1"] and space.names[-1] == "n_parallel"
    lo, _ = gz.route.accel_bounds_m_s2()
    zeros = np.append(np.zeros(space.n_var - 1), 20)
    np.testing.assert_array_equal(space.accel(zeros)[0], lo)
    full = np.append(np.ones(space.n_var - 1), 20)  # the arcs' full current, everywhere
    arcs = current_limited_accel(gz, np.ones((1, gz.route.n_propelled)), [20])
    np.testing.assert_allclose(space.accel(full), arcs, rtol=1e-13)
    rng = np.random.default_rng(5)
    X = np.hstack([rng.random((32, space.n_var - 1)), rng.integers(10, 60, (32, 1))])
    A = space.accel(X)  # alike alone and in a population, inside the bounds
    for i in (0, 31):
        np.testing.assert_array_equal(space.accel(X[i])[0], A[i])
    shares = np.hstack([X[:, g] @ b.T for g, b in zip(space.zone_genes, space.bases)])
    np.testing.assert_allclose(space.shares(X), shares, rtol=0, atol=1e-15)


def test_blend_genes_of_a_design_give_it_back_where_every_zone_has_a_knot_per_step(gz):
    """NSGA-II's arcs designs, taken into the edge family with a knot per step, decode to
    themselves; with fewer knots, to a design nearby."""
    route = short_route()
    exp = dataclasses.replace(gz, route=route, search=dataclasses.replace(
        gz.search, edge_knots={z.name: n for z, n in zip(route.propelled_zones,
                                                          route.zone_steps)}))
    arcs, blend = ArcSpace(exp), BlendSpace(exp)
    rng = np.random.default_rng(7)
    X = np.hstack([rng.random((16, arcs.n_var - 1)), rng.integers(10, 60, (16, 1))])
    A = arcs.accel(X)
    genes = blend.genes_of(A, X[:, -1])
    assert genes.shape == (16, blend.n_var) and np.all((genes[:, :-1] >= 0) & (genes[:, :-1] <= 1))
    np.testing.assert_array_equal(genes[:, -1], X[:, -1])
    np.testing.assert_allclose(blend.accel(genes), A, rtol=1e-10, atol=1e-12)


def test_the_largest_acceleration_is_the_last_that_keeps_every_cap():
    """The step's speed gain in closed form (the thrust's cap; Newton on the power's
    cubic, from a cold start and from a guess either side of the root): the acceleration
    keeps the current's power, the traction rating and the thrust rating, and 1e-12 more
    (relative to the bounds) breaks one, unless it is the upper bound; from random states,
    with and without ratings. The returned root starts the next step's solve: from it the
    same state gives the same acceleration, to rounding."""
    from hlevo.model import kernel

    rng = np.random.default_rng(11)
    for _ in range(2000):
        v, voc, mass = rng.uniform(0, 300), rng.uniform(3.3, 4.2), rng.uniform(5e3, 2e4)
        dx, drag, inv_eta_cells = rng.uniform(5, 200), rng.uniform(0.05, 2), 1 / (0.9 * 6000)
        lo, hi = rng.uniform(-0.5, 0.5), rng.uniform(0.5, 6)
        p_rated, f_rated = rng.choice([np.inf, rng.uniform(1e6, 6e6)], 2)
        share = rng.uniform(0.05, 1)
        cur = min(share * 150.0, (voc - 3.0) / 0.004) * kernel.CURRENT_MARGIN
        p_max = min((voc - 0.004 * cur) * cur / inv_eta_cells, p_rated * kernel.CURRENT_MARGIN)
        f_max = f_rated * kernel.CURRENT_MARGIN

        def keeps(x, v=v, mass=mass, dx=dx, drag=drag, p_max=p_max, f_max=f_max):
            f, p = kernel._demand(x, v, mass, dx, drag)
            return p <= p_max and f <= f_max

        state = (lo, hi, share, v, voc, mass, dx, drag, inv_eta_cells, 0.004, 150.0, p_rated,
                 f_rated, 3.0)

        def largest(guess, state=state):
            return kernel._largest_accel(*state, guess)

        cold, w = largest(-1.0)
        for guess in (-1.0, 0.0, 0.5 * max(w, 0.0), 2.0 * max(w, 0.0), rng.uniform(0, 50)):
            a, _ = largest(guess)
            assert lo <= a <= hi
            if a > lo or keeps(lo):
                assert keeps(a)
            if a < hi:
                assert not keeps(a + 1e-12 * (hi - lo))
        if w >= 0.0:
            assert largest(w)[0] == pytest.approx(cold, rel=1e-14, abs=1e-15)


@pytest.mark.parametrize("experiment", ["geneva_zurich", "geneva_zurich_service"])
@pytest.mark.parametrize("family", [ArcSpace, BlendSpace])
def test_one_pass_gives_the_evaluation_of_the_decoded_accelerations(experiment, family):
    """A space's evaluation decodes and simulates in one kernel pass without keeping the
    accelerations; it is bitwise :func:`hlevo.evaluate` of the accelerations that decoding
    gives (:meth:`accel`), for the new cell and with the end-of-life cell beside it (the
    decoded one, whose open-circuit voltage the step reuses)."""
    exp = hlevo.load_experiment(ROOT / "experiments" / f"{experiment}.yaml")
    space = family(exp)
    rng = np.random.default_rng(5)
    X = np.hstack([rng.random((40, space.n_var - 1)), rng.integers(12, 60, (40, 1))])
    one_pass = space.evaluate(X)
    given = hlevo.evaluate(exp, space.accel(X), space.n_parallel(X))
    for part in ("metrics", "violations"):
        ours, theirs = getattr(one_pass, part), getattr(given, part)
        assert ours.keys() == theirs.keys()
        for key in ours:
            np.testing.assert_array_equal(ours[key], theirs[key], err_msg=key)
