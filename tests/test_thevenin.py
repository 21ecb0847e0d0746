"""The Thevenin cell (docs/model.md, The Thevenin cell): R0 and RC pairs in the kernel equal
the pure-Python twin, the pairs' exact update, the cut-off on the terminal voltage, no pairs
the paper's cell bit for bit, and the input errors."""

import numpy as np
import pytest
from naive import simulate_naive
from test_kernel_vs_naive import assert_equals_naive, in_service, random_designs

import hlevo
from hlevo.model import forward as model
from hlevo.model.spaces import BlendSpace
from hlevo.physics import rc_voltage_V
from hlevo.problem.config import changed
from hlevo.problem.schema import ConfigError
from hlevo.references.gradient import EPSILON_W, WeightedSumNLP

#: Made-up pairs for the kernel's arithmetic (no cell's): a fast and a slow one, large
#: enough that their voltage and heat decide designs.
PAIRS = {"r0_ohm": 0.0006, "r_ohm": [0.0004, 0.0006], "tau_s": [20.0, 300.0],
         "source": "made up for the tests"}


def thevenin(exp, **rc):
    """``exp`` with its cell given RC pairs (:data:`PAIRS`, or ``rc``), flown by it."""
    return changed(exp, {"cell.rc": {**PAIRS, **rc}, "cell_model": "thevenin"})


def on_r0(exp):
    """``exp`` with the paper's cell of R0 alone: the same cell without its pairs."""
    return changed(exp, {"cell_model": "resistance", "cell.r_cell_ohm": PAIRS["r0_ohm"]})


def test_rc_pair_update_is_the_exact_step_response():
    # a current step from rest: v(t) = R I (1 - exp(-t / tau)), stepped in any pieces
    r, tau, i = 0.02, 100.0, 5.0
    v = 0.0
    for dt in (0.3, 7.0, 12.7, 80.0):
        v = rc_voltage_V(v, i, r, tau, dt)
    assert v == pytest.approx(r * i * (1 - np.exp(-100.0 / tau)), rel=1e-14)
    assert rc_voltage_V(0.07, 0.0, r, tau, tau) == pytest.approx(0.07 / np.e, rel=1e-14)


@pytest.mark.parametrize("service", [False, True], ids=["new cell", "in service"])
def test_batch_kernel_equals_naive_with_rc_pairs(gz, service):
    exp = thevenin(in_service(gz, 3.0) if service else gz)
    designs = random_designs(exp, np.random.default_rng(11), 80)
    accel = np.array([a for a, _ in designs])
    n_parallel = np.array([p for _, p in designs])
    result = hlevo.evaluate(exp, accel, n_parallel)
    for d, (a, p) in enumerate(designs):
        assert_equals_naive(exp, result, d, a, p)
    # the pairs matter: the same designs on R0 alone draw less and sag less
    plain = hlevo.evaluate(on_r0(exp), accel, n_parallel)
    arrived = result.metrics["travel_time_s"] < model.NEVER_ARRIVES_S
    assert arrived.sum() > 20
    assert np.all(result.metrics["min_cell_voltage_V"][arrived]
                  < plain.metrics["min_cell_voltage_V"][arrived])
    # where both cells deliver the power (beyond it the current is V_oc / 2 R0)
    delivered = arrived & (result.violations["power"] == 0) & (plain.violations["power"] == 0)
    assert delivered.sum() > 20
    i_rc, i_plain = (r.metrics["peak_cell_current_A"][delivered] for r in (result, plain))
    assert np.all(i_rc >= i_plain) and np.any(i_rc > 1.001 * i_plain)
    assert 0 < result.metrics["feasible"].sum() < len(designs)


def test_profile_with_rc_pairs_equals_naive(gz):
    exp = thevenin(in_service(gz, 3.0))
    for accel, n_parallel in random_designs(exp, np.random.default_rng(5), 6):
        sim = hlevo.simulate(exp, accel, n_parallel)
        _, _, rows = simulate_naive(exp, accel, n_parallel)
        np.testing.assert_allclose(sim.profile.to_numpy()[1:], np.array(rows), rtol=1e-9,
                                   atol=1e-9)
        # the heat is I^2 R0 and the pairs': above I^2 R0 wherever the pairs hold a voltage
        p = sim.profile.iloc[2:]
        joule = p.cell_current_A**2 * PAIRS["r0_ohm"]
        assert np.all(p.cell_heat_W >= joule - 1e-12) and np.any(p.cell_heat_W > joule * 1.01)


def test_cutoff_binds_on_the_terminal_voltage_with_the_pairs(gz):
    # a cut-off that the SoC and current limits do not imply: decoding keeps the terminal
    # voltage with the pairs' voltage at it; a profile decoded on R0 alone crosses it
    exp = thevenin(changed(gz, {"cell.v_cutoff_V": 3.45}), r_ohm=[0.003, 0.004])
    plain = on_r0(exp)
    assert not exp.v_cutoff_implied and not plain.v_cutoff_implied
    share = np.zeros((1, exp.route.n_propelled))
    share[0, exp.route.zone_slices()[0]] = 1.0  # full current through the first zone
    decoded = model.current_limited_accel(exp, share, [60])
    result = hlevo.evaluate(exp, decoded, [60])
    assert result.violations["voltage"][0] == 0.0
    assert result.metrics["min_cell_voltage_V"][0] >= 3.45
    loose = changed(exp, {"cell.v_cutoff_V": gz.cell.v_cutoff_V})  # the cut-off shaped it
    free = hlevo.evaluate(loose, model.current_limited_accel(loose, share, [60]), [60])
    assert free.metrics["min_cell_voltage_V"][0] < 3.45
    assert free.metrics["accel_norm"][0] > result.metrics["accel_norm"][0]
    decoded_r0 = model.current_limited_accel(plain, share, [60])
    assert hlevo.evaluate(plain, decoded_r0, [60]).violations["voltage"][0] == 0.0
    crossed = hlevo.evaluate(exp, decoded_r0, [60])
    assert crossed.violations["voltage"][0] > 0.01
    assert crossed.violations["voltage"][0] == pytest.approx(
        3.45 - crossed.metrics["min_cell_voltage_V"][0], rel=1e-12)


def test_no_pairs_is_the_paper_cell_bit_for_bit(gz):
    exp = changed(gz, {"cell.rc": {"r0_ohm": gz.cell.r_cell_ohm, "source": "the file's R"},
                       "cell_model": "thevenin"})
    designs = random_designs(gz, np.random.default_rng(3), 40)
    accel = np.array([a for a, _ in designs])
    n_parallel = np.array([p for _, p in designs])
    a, b = hlevo.evaluate(gz, accel, n_parallel), hlevo.evaluate(exp, accel, n_parallel)
    for key, value in a.metrics.items():
        np.testing.assert_array_equal(b.metrics[key], value, err_msg=key)
    for key, value in a.violations.items():
        np.testing.assert_array_equal(b.violations[key], value, err_msg=key)


def test_edge_differences_of_a_thevenin_cell_match_the_tangents(gz):
    # the edge stage's rows for a Thevenin cell are the designs' own central differences:
    # on the paper's cell they give the tangents' derivatives
    space = BlendSpace(changed(gz, {"search.edge_knots": {"M1": 6, "M2": 4, "M3": 3}}))
    x = np.append(np.random.default_rng(2).uniform(0.2, 0.8, sum(space.genes_per_zone)), 60)
    step = 1e-6
    rows = space.linearised(x, step)
    left, right, weight = space._interpolation
    raw = model._blend_differences(gz, x[:-1], x[:-1] >= 1.0, (left, right, weight), step,
                                   float(gz.n_series * 60), float(gz.capsule_mass_kg(
                                       gz.n_series * 60)))
    n = len(raw)
    diff = model._metrics(gz, raw, np.repeat(gz.n_series, n), np.repeat(60, n))
    g = len(x) - 1
    for key in ("accel_norm", "peak_cell_current_A", "soc_end_cruise", "travel_time_avg_s"):
        tangent = (rows[key][:g] - rows[key][g:]) / (2 * step)
        central = (diff[key][:g] - diff[key][g:]) / (2 * step)
        np.testing.assert_allclose(central, tangent, rtol=1e-3,
                                   atol=1e-6 * np.abs(tangent).max(), err_msg=key)


@pytest.mark.parametrize("rc, key", [
    ({"r_ohm": [0.01], "tau_s": []}, "cell.rc.r_ohm"),
    ({"r_ohm": [10.0], "tau_s": [30.0]}, "cell.rc.r_ohm[0]"),
    ({"source": " "}, "cell.rc.source"),
    ({"r0_ohm": 15.0}, "cell.rc.r0_ohm"),
])
def test_bad_rc_pairs_name_the_key(gz, rc, key):
    with pytest.raises(ConfigError) as err:
        thevenin(gz, **rc)
    assert err.value.key == key


def test_the_nlp_with_rc_pairs_flies_in_the_kernel(gz):
    # the epsilon problem at a fixed pack (500 m steps: seconds) on a cell with pairs that
    # matter, adiabatic heat and a cut-off that the limits do not imply: IPOPT's profile,
    # simulated by the kernel, meets every limit and is held by the cut-off, which the
    # pairs' voltage reaches (R0 alone stays far above it)
    exp = thevenin(changed(gz, {"route.dx_m": 500, "cell.v_cutoff_V": 3.45,
                                "thermal": {"t_start_C": 25.0, "t_coolant_C": 25.0},
                                "cell.specific_heat_J_kgK": 1100.0, "cell.t_max_C": 60.0}),
                   r_ohm=[0.002, 0.003])
    assert not exp.v_cutoff_implied
    s = WeightedSumNLP(exp).solve(EPSILON_W, 0.3, 0.0, n_parallel=80)
    assert s.success
    sim = hlevo.simulate(exp, s.accel_m_s2, 80)
    assert sim.metrics["feasible"], sim.violations
    assert sim.metrics["min_cell_voltage_V"] == pytest.approx(3.45, abs=5e-3)
    alone = hlevo.simulate(on_r0(exp), s.accel_m_s2, 80)
    assert alone.metrics["min_cell_voltage_V"] > 3.6
    assert sim.metrics["peak_cell_temperature_C"] > alone.metrics["peak_cell_temperature_C"] + 5


def test_a_timetable_does_not_take_rc_pairs_yet_and_says_so():
    timetable = hlevo.load_experiment("experiments/geneva_zurich_timetable.yaml")
    with pytest.raises(ConfigError, match="set cell_model: resistance") as err:
        thevenin(timetable)
    assert err.value.key == "timetable"
    # an rc block the experiment does not fly changes nothing (the file's cell, rc or not)
    plain = changed(timetable, {"cell.rc": PAIRS})
    assert plain.rc is None and plain.r_series_ohm == timetable.cell.r_cell_ohm


def test_cell_model_names_what_it_needs(gz):
    with pytest.raises(ConfigError, match="has no rc block") as err:
        changed(gz, {"cell_model": "thevenin"})
    assert err.value.key == "cell_model"
    with pytest.raises(ConfigError, match="allowed: resistance") as err:
        changed(gz, {"cell_model": "rc"})
