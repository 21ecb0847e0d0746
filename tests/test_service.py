"""A cell in service, hand-checked: its temperature on constant-current trips (closed forms
of the lumped heat balance), the charge-voltage limit of regeneration, an end-of-life cell
that has not aged, and the designer's margins."""

import dataclasses
import math

import numpy as np
import pandas as pd
import pytest
from naive import simulate_naive
from test_kernel_vs_naive import assert_close, random_designs
from test_physics import straight_route

import hlevo
from hlevo.model.spaces import constant_per_zone
from hlevo.problem.config import ConfigError, changed
from hlevo.problem.quantities import CELL_STATE

#: The new cell's metrics of its state, beside the end-of-life cell's ``eol_<metric>``.
EOL = {f"eol_{m}": m for m in CELL_STATE}


def on_straight_route(exp, changes=(), **route):
    """``exp`` on :func:`test_physics.straight_route` (10 km propelled, 2 km braking) with
    ``changes`` (dotted keys), validated."""
    base = dataclasses.replace(exp, route=straight_route(**route))
    return changed(base, {"search.knots": {}, "search.arcs": {}, **dict(changes)})


# ----------------------------------------------------------------------------- temperature


def constant_power_accel(power_per_mass_W_kg, n, dx):
    """Per-step accelerations from rest at which the traction power ``m a_j v_j`` without
    drag is the same on every step: ``(v_j^2 - v_{j-1}^2) v_j = 2 dx P / m``, solved for
    ``v_j`` by bisection (the left side grows with ``v_j``)."""
    v, accel = 0.0, []
    for _ in range(n):
        lo, hi = v, v + 1e4
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if (mid * mid - v * v) * mid < 2 * dx * power_per_mass_W_kg:
                lo = mid
            else:
                hi = mid
        accel.append((lo * lo - v * v) / (2 * dx))
        v = math.sqrt(v * v + 2 * accel[-1] * dx)
    return np.array(accel)


T0, T_COOL, M_CP = 25.0, 20.0, 0.128 * 1000.0  # degC, degC, J/K (the Kokam's 128 g)
N_PARALLEL = 20


def constant_current_trip(gz, r_th_K_W, dx_m=100.0):
    """A trip at one cell current: no drag, a flat 3.7 V OCV and the same traction power
    (200 W per kg of capsule) on every propelled step, then braking without regeneration
    (``i_charge_max_A`` 0). Returns the experiment, the design, its Simulation and that
    current."""
    exp = on_straight_route(gz, {
        "route.tube_air_density_kg_m3": 0.0, "cell.ocv_soc_percent": [0.0, 100.0],
        "cell.ocv_V": [3.7, 3.7], "cell.i_charge_max_A": 0.0,
        "cell.specific_heat_J_kgK": 1000.0, "cell.t_max_C": 60.0,
        "thermal": {"t_start_C": T0, "t_coolant_C": T_COOL, "r_th_K_W": r_th_K_W}},
        accel_max_g=2.0, dx_m=dx_m)
    n = exp.route.n_propelled
    accel = constant_power_accel(200.0, n, dx_m)
    sim = hlevo.simulate(exp, accel, N_PARALLEL)
    m, n_cells, R = sim.metrics["mass_kg"], sim.metrics["n_cells"], exp.cell.r_cell_ohm
    p_cell = 200.0 * m / (exp.propulsion.efficiency * n_cells)
    current = (3.7 - math.sqrt(3.7**2 - 4 * R * p_cell)) / (2 * R)
    prop = sim.profile.iloc[1:n + 1]
    np.testing.assert_allclose(prop.cell_current_A, current, rtol=1e-12)  # 74.47 A
    assert np.all(sim.profile.cell_current_A.iloc[n + 1:] == 0.0)  # no regeneration
    return exp, accel, sim, current


def test_adiabatic_temperature_is_the_joule_heat_over_the_heat_capacity(gz):
    exp, accel, sim, current = constant_current_trip(gz, None)
    n, R = exp.route.n_propelled, exp.cell.r_cell_ohm
    profile = sim.profile
    assert profile.cell_temperature_C.iloc[0] == T0  # at rest
    # T = T0 + I^2 R t / (m c_p) after every propelled step: the heat of a constant current
    t = profile.time_s.iloc[1:n + 1]
    np.testing.assert_allclose(profile.cell_temperature_C.iloc[1:n + 1],
                               T0 + current**2 * R * t / M_CP, rtol=1e-12)
    t_q = profile.time_s.iloc[n]  # 85.96 s of propulsion
    t_end = T0 + current**2 * R * t_q / M_CP  # 41.39 degC
    assert t_end == pytest.approx(41.39, abs=0.01)
    # no current in braking: no heat, and no loss without a coolant
    np.testing.assert_allclose(profile.cell_temperature_C.iloc[n:], t_end, rtol=1e-12)
    assert sim.metrics["peak_cell_temperature_C"] == pytest.approx(t_end, rel=1e-12)
    assert sim.violations["temperature"] == 0.0
    # a limit below the peak is violated by the difference
    hot = changed(exp, {"cell.t_max_C": 40.0})
    violated = hlevo.simulate(hot, accel, N_PARALLEL)
    assert violated.violations["temperature"] == pytest.approx(t_end - 40.0, rel=1e-12)
    assert not violated.metrics["feasible"]


def euler_factor(dt, tau):
    """``prod_k (1 - dt_k / tau)``: explicit Euler's decay of ``T - T_inf`` at constant I."""
    return float(np.prod(1 - np.asarray(dt) / tau))


def euler_error_bounds(dt, tau):
    """Bounds on ``exp(-t / tau) - prod (1 - dt_k / tau)``, ``t = sum dt_k``, as multiples
    of ``exp(-t / tau)``, for steps ``dt_k <= tau / 2``. With ``x = dt / tau``:
    ``-x - x^2 <= ln(1 - x) <= -x - x^2 / 2``, so the product is ``exp(-t / tau)`` times
    ``exp(-s)`` with ``sum x^2 / 2 <= s <= sum x^2``: the relative gap lies in
    ``[y / 2 - y^2 / 8, y]`` for ``y = sum x_k^2 <= (max dt / tau) (t / tau)``, first order
    in the step."""
    x = np.asarray(dt) / tau
    assert x.max() <= 0.5
    y = float(np.sum(x * x))
    return y / 2 - y * y / 8, y


@pytest.mark.parametrize("r_th_K_W", [0.5, 2.0])
def test_cooled_temperature_is_euler_of_the_exponential_approach(gz, r_th_K_W):
    errors = []
    for dx_m in (100.0, 10.0):
        exp, _, sim, current = constant_current_trip(gz, r_th_K_W, dx_m)
        n, R = exp.route.n_propelled, exp.cell.r_cell_ohm
        tau = M_CP * r_th_K_W  # 64 s, 256 s
        t_inf = T_COOL + current**2 * R * r_th_K_W  # above the start: the cell warms
        temp = sim.profile.cell_temperature_C.to_numpy()
        dt = np.diff(sim.profile.time_s.to_numpy())
        # the discrete recursion, exactly: T_j - T_inf = (T_{j-1} - T_inf) (1 - dt_j / tau)
        for j in (1, n // 2, n):
            assert temp[j] == pytest.approx(t_inf + (T0 - t_inf) * euler_factor(dt[:j], tau),
                                            rel=1e-11)
        # in braking no current: the same decay towards the coolant
        t_q = temp[n]
        for j in (n + 1, len(temp) - 1):
            assert temp[j] == pytest.approx(
                T_COOL + (t_q - T_COOL) * euler_factor(dt[n:j], tau), rel=1e-11)
        assert sim.metrics["peak_cell_temperature_C"] == temp.max() == t_q
        # ... and the closed form within the bound of the Euler steps
        t = sim.profile.time_s.iloc[n]
        decay = math.exp(-t / tau)
        exact = t_inf + (T0 - t_inf) * decay
        lo, hi = euler_error_bounds(dt[:n], tau)
        gap = t_q - exact  # Euler runs ahead: it heats at the step's (cooler) start
        assert lo * (t_inf - T0) * decay <= gap <= hi * (t_inf - T0) * decay
        errors.append(gap)
        # at arrival: the exact solution cooling from the exact T_q, within the gap carried
        # over from propulsion plus the braking steps' own
        decay_b = math.exp(-dt[n:].sum() / tau)
        exact_end = T_COOL + (exact - T_COOL) * decay_b
        bound = hi * (t_inf - T0) * decay + euler_error_bounds(dt[n:], tau)[1] * (
            exact - T_COOL) * decay_b
        assert abs(temp[-1] - exact_end) <= bound
    # ten times smaller steps: about ten times closer (first order)
    assert 5 < errors[0] / errors[1] < 20


# ----------------------------------------------------------------------------- charge voltage

CAP_DESIGN = dict(a=0.25, n_parallel=60)  # arrives at braking with 97.4 % SoC


def charge_capped(gz, v_max_V=4.2):
    exp = on_straight_route(gz, {"cell.v_max_V": v_max_V})
    accel = np.full(exp.route.n_propelled, CAP_DESIGN["a"])
    return exp, accel, hlevo.simulate(exp, accel, CAP_DESIGN["n_parallel"])


def braking_limits(exp, sim):
    """Per braking step the three charge currents of docs/model.md: I_charge_max, the
    regenerated power's and the charge-voltage limit's, from the step's starting SoC."""
    cell, n = exp.cell, exp.route.n_propelled
    profile = sim.profile
    prev, step = profile.iloc[n:-1], profile.iloc[n + 1:]
    v_oc = cell.ocv_at(prev.soc.to_numpy())
    v, v_prev = step.speed_m_s.to_numpy(), prev.speed_m_s.to_numpy()
    drag = 0.5 * exp.route.tube_air_density_kg_m3 * exp.capsule.frontal_area_m2 \
        * exp.capsule.drag_coefficient * v**2
    m, n_cells = sim.metrics["mass_kg"], sim.metrics["n_cells"]
    regen = exp.propulsion.efficiency * np.maximum(
        0.0, m * np.abs(step.accel_m_s2.to_numpy()) - drag) * 0.5 * (v_prev + v) / (n_cells * v_oc)
    cap = np.maximum(0.0, (cell.v_max_V - v_oc) / cell.r_cell_ohm)
    return v_oc, np.stack([np.full_like(cap, cell.i_charge_max_A), regen, cap])


def energy_in_J(exp, sim, v_oc):
    """E_in = sum n_cells (V_oc + R I_ch) I_ch dt over the braking steps."""
    n, profile = exp.route.n_propelled, sim.profile
    i_ch = -profile.cell_current_A.iloc[n + 1:].to_numpy()
    dt = np.diff(profile.time_s.to_numpy())[n:]
    return float(np.sum(sim.metrics["n_cells"] * (v_oc + exp.cell.r_cell_ohm * i_ch) * i_ch * dt))


def energy_out_J(exp, sim):
    """E_out = sum P_tr dt / eta over the propelled steps."""
    n, profile = exp.route.n_propelled, sim.profile
    dt = np.diff(profile.time_s.to_numpy())[:n]
    return float(np.sum(profile.traction_power_W.iloc[1:n + 1].to_numpy() * dt)
                 / exp.propulsion.efficiency)


def net_energy_J(exp, sim):
    """The energy metric back in J: E_out - E_in."""
    cap = exp.capsule
    return (sim.metrics["energy_Wh_per_pax_km"] * 3600 * cap.charging_efficiency
            * cap.passengers * exp.route.length_km)


def test_charge_voltage_caps_regeneration(gz):
    exp, accel, sim = charge_capped(gz)
    n, cell = exp.route.n_propelled, exp.cell
    v_oc, limits = braking_limits(exp, sim)
    i_ch = -sim.profile.cell_current_A.iloc[n + 1:].to_numpy()
    np.testing.assert_allclose(i_ch, limits.min(axis=0), rtol=1e-12, atol=1e-12)
    # each of the three binds on some steps: 10 at 5 A, 8 at the charge voltage, 2 (the
    # slowest) at the regenerated power
    assert np.bincount(limits.argmin(axis=0), minlength=3).tolist() == [10, 2, 8]
    capped = limits.argmin(axis=0) == 2
    terminal = sim.profile.cell_voltage_V.iloc[n + 1:].to_numpy()
    np.testing.assert_allclose(terminal, v_oc + cell.r_cell_ohm * i_ch, rtol=1e-14)
    np.testing.assert_allclose(terminal[capped], cell.v_max_V, rtol=1e-14)
    assert np.all(terminal <= cell.v_max_V * (1 + 1e-15))
    # the SoC gains I_ch dt / C, and the energy metric is E_out - E_in of these currents
    dt = np.diff(sim.profile.time_s.to_numpy())[n:]
    np.testing.assert_allclose(np.diff(sim.profile.soc.iloc[n:]), i_ch * dt / cell.capacity_As,
                               rtol=1e-9)
    e_in = energy_in_J(exp, sim, v_oc)
    assert net_energy_J(exp, sim) == pytest.approx(energy_out_J(exp, sim) - e_in, rel=1e-9)
    # the twin agrees where the cap binds
    metrics, violations, rows = simulate_naive(exp, accel, CAP_DESIGN["n_parallel"])
    np.testing.assert_allclose(sim.profile.to_numpy()[1:], np.array(rows), rtol=1e-9, atol=1e-9)
    for key, value in metrics.items():
        if value is not None:
            assert_close(sim.metrics[key], value, key)

    # without the cap (a charge voltage no OCV comes near), the current of before:
    # min(I_charge_max, regenerated power), more charge back, the same trip otherwise
    free_exp, _, free = charge_capped(gz, v_max_V=10.0)
    v_oc_free, limits_free = braking_limits(free_exp, free)
    assert np.all(limits_free[2] > limits_free[:2].min(axis=0))
    np.testing.assert_allclose(-free.profile.cell_current_A.iloc[n + 1:],
                               limits_free[:2].min(axis=0), rtol=1e-12, atol=1e-12)
    assert energy_in_J(free_exp, free, v_oc_free) > e_in
    assert free.metrics["soc_final"] > sim.metrics["soc_final"]
    assert net_energy_J(free_exp, free) == pytest.approx(
        energy_out_J(free_exp, free) - energy_in_J(free_exp, free, v_oc_free), rel=1e-9)
    propelled = slice(0, n + 1)
    np.testing.assert_array_equal(free.profile.iloc[propelled].to_numpy(),
                                  sim.profile.iloc[propelled].to_numpy())
    for key in ("peak_cell_current_A", "soc_end_cruise", "travel_time_s", "mass_kg"):
        assert free.metrics[key] == sim.metrics[key], key


def test_charge_voltage_changes_nothing_where_it_does_not_bind(gz):
    """On Geneva-Zurich the cells arrive at braking far below full charge: 4.2 V is never
    reached, and the results are bitwise those without a charge-voltage limit."""
    designs = random_designs(gz, np.random.default_rng(3), 40)
    accel, n_parallel = np.array([a for a, _ in designs]), [p for _, p in designs]
    high = changed(gz, {"cell.v_max_V": 10.0})
    base, free = hlevo.evaluate(gz, accel, n_parallel), hlevo.evaluate(high, accel, n_parallel)
    for key in base.metrics:
        np.testing.assert_array_equal(free.metrics[key], base.metrics[key], err_msg=key)
    for key in base.violations:
        np.testing.assert_array_equal(free.violations[key], base.violations[key], err_msg=key)
    for accel_j, p in designs[:4]:
        a, b = hlevo.simulate(gz, accel_j, p), hlevo.simulate(high, accel_j, p)
        np.testing.assert_array_equal(a.profile.to_numpy(), b.profile.to_numpy())
        assert a.profile.cell_voltage_V.iloc[gz.route.n_propelled + 1:].max() < 4.15  # braking
    # the limit cannot sit below the full cell's OCV
    with pytest.raises(ConfigError, match="exceeds v_max_V"):
        changed(gz, {"cell.v_max_V": 4.1})


# ----------------------------------------------------------------------------- end of life


def test_an_unaged_end_of_life_cell_is_the_new_cell(gz):
    """Capacity fraction 1 and resistance factor 1: the end-of-life metrics and profile
    columns are the new cell's, bitwise, and every result is that of no ageing at all."""
    thermal = changed(gz, {"thermal": {"t_start_C": 25.0, "t_coolant_C": 20.0, "r_th_K_W": 2.0},
                           "cell.specific_heat_J_kgK": 1000.0, "cell.t_max_C": 45.0})
    unaged = changed(thermal, {"ageing": {"capacity_fraction": 1.0, "resistance_factor": 1.0}})
    designs = random_designs(gz, np.random.default_rng(5), 40)
    accel, n_parallel = np.array([a for a, _ in designs]), [p for _, p in designs]
    result, alone = hlevo.evaluate(unaged, accel, n_parallel), hlevo.evaluate(thermal, accel,
                                                                               n_parallel)
    for eol, new in EOL.items():
        np.testing.assert_array_equal(result.metrics[eol], result.metrics[new], err_msg=eol)
        assert np.all(np.isfinite(result.metrics[eol])), eol
        assert np.all(np.isnan(alone.metrics[eol])), eol
    for key, value in alone.metrics.items():
        if key not in EOL:
            np.testing.assert_array_equal(result.metrics[key], value, err_msg=key)
    for key, value in alone.violations.items():
        np.testing.assert_array_equal(result.violations[key], value, err_msg=key)
    assert 0 < result.metrics["feasible"].sum() < len(designs)
    assert np.any(result.violations["temperature"] > 0)
    for accel_j, p in designs[:3]:
        sim = hlevo.simulate(unaged, accel_j, p)
        for column in ("cell_current_A", "cell_voltage_V", "soc", "cell_temperature_C"):
            np.testing.assert_array_equal(sim.profile[f"eol_{column}"], sim.profile[column])
        pd.testing.assert_frame_equal(
            sim.profile.drop(columns=[c for c in sim.profile if c.startswith("eol_")]),
            hlevo.simulate(thermal, accel_j, p).profile, check_exact=True)


# ----------------------------------------------------------------------------- margins


@pytest.mark.parametrize("levels,n_parallel,binding", [
    ((0.3, 0.1, 0.0005), 35, ["current"]),  # 137.5 A, SoC 17.3 % at braking
    ((0.2, 0.1, 0.0005), 28, ["soc"]),      # 84.3 A, SoC 14.5 %
    ((0.3, 0.1, 0.0005), 40, []),           # 121.3 A, SoC 27.1 %
])
def test_margins_tighten_the_current_and_soc_limits(gz, levels, n_parallel, binding):
    design = constant_per_zone(gz.route, levels)
    exp = changed(gz, {"margins": {"i_max_fraction": 0.9, "soc_reserve_percent": 5.0}})
    assert (exp.current_limit_A, exp.soc_limit) == (135.0, 0.15)
    base, tight = hlevo.simulate(gz, design, n_parallel), hlevo.simulate(exp, design, n_parallel)
    assert base.metrics["feasible"]  # within the cell's own limits
    m = base.metrics
    np.testing.assert_equal(tight.metrics | {"feasible": True}, m)  # the same trip
    assert tight.violations["current"] == max(0.0, m["peak_cell_current_A"] - 135.0)
    assert tight.violations["soc"] == pytest.approx(max(0.0, 0.15 - m["soc_end_cruise"]),
                                                    abs=1e-15)
    assert [k for k, v in tight.violations.items() if v > 0] == binding
    assert tight.metrics["feasible"] == (not binding)
    # neutral margins change nothing, bitwise
    neutral = changed(gz, {"margins": {"i_max_fraction": 1.0, "soc_reserve_percent": 0.0}})
    same = hlevo.simulate(neutral, design, n_parallel)
    np.testing.assert_equal((same.metrics, same.violations), (m, base.violations))
    np.testing.assert_array_equal(same.profile.to_numpy(), base.profile.to_numpy())
