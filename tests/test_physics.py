"""Hand-checkable cases: closed forms of the discrete model (docs/model.md)."""

import dataclasses
import math

import numpy as np
import pytest

import hlevo
from hlevo.model.spaces import constant_per_zone
from hlevo.physics import (
    cell_current_A,
    cell_temperature_C,
    max_cell_power_W,
    ocv_V,
    regen_current_limit_A,
    series_cells,
)
from hlevo.problem.parts import Route


def straight_route(accel_max_g=1.0, a_min_g=0.0, t_max_min=1000.0, **kw):
    """10 km of one propelled zone, then 2 km of braking."""
    data = dict(name="test", length_km=12, dx_m=100.0, v_max_km_h=1200.0, t_max_min=t_max_min,
                tube_air_density_kg_m3=0.0594, gravity_m_s2=9.81,
                zones=[{"name": "A", "end_km": 10, "a_min_g": a_min_g, "a_max_g": accel_max_g},
                       {"name": "B", "end_km": 12, "braking": True}])
    data.update(kw)
    return Route.from_dict(data)


def test_paper_pack_has_358_cells_in_series(gz):
    assert gz.n_series == 358
    assert series_cells(1500.0, 4.2) == 358
    assert series_cells(4200.0, 4.2) == 1000  # an exact ratio is not rounded up


def test_mass_model_paper_eq9(gz):
    p_max = max_cell_power_W(4.2, 0.0044, 150.0)
    assert p_max == pytest.approx((4.2 - 0.66) * 150)  # 531 W
    mass, bess, ps = gz.masses_kg(16468)
    assert bess == pytest.approx(16468 * 0.128)
    assert ps == pytest.approx(16468 * 531.0 * 0.166e-3 / 0.95)
    assert mass == pytest.approx(8000 + bess + ps)


def test_constant_acceleration_from_rest_closed_form(gz):
    a = 2.0
    exp = dataclasses.replace(gz, route=straight_route())
    sim = hlevo.simulate(exp, np.full(100, a), 60)
    rest = sim.profile.iloc[0]  # the capsule at the station, before its first step
    assert (rest.position_m, rest.time_s, rest.speed_m_s, rest.cell_current_A) == (0, 0, 0, 0)
    assert rest.soc == exp.cell.soc_max
    prop = sim.profile.iloc[1:101]
    x = prop.position_m.to_numpy()
    np.testing.assert_allclose(prop.speed_m_s, np.sqrt(2 * a * x), rtol=1e-12)
    np.testing.assert_allclose(prop.time_s, np.sqrt(2 * x / a), rtol=1e-12)
    # braking: uniform deceleration from v_q to rest in 2 km takes 2 L_b / v_q
    v_q = np.sqrt(2 * a * 10_000)
    t_brake = sim.profile.time_s.iloc[-1] - prop.time_s.iloc[-1]
    assert t_brake == pytest.approx(2 * 2000 / v_q, rel=1e-9)
    assert sim.profile.speed_m_s.iloc[-1] == 0.0
    assert sim.metrics["travel_time_s"] == pytest.approx(np.sqrt(2 * 10_000 / a) + 2 * 2000 / v_q,
                                                         rel=1e-12)
    # T_avg = L^2 / (dx sum v)
    assert sim.metrics["travel_time_avg_s"] == pytest.approx(
        12_000**2 / (100 * sim.profile.speed_m_s.sum()), rel=1e-12)


def lossless(exp, route):
    """No drag, no motor/inverter or resistive losses, flat OCV, no charge-current limit."""
    cell = dataclasses.replace(exp.cell, r_cell_ohm=0.0, i_charge_max_A=1e9,
                               ocv_soc_percent=(0.0, 100.0), ocv_V=(3.7, 3.7))
    return dataclasses.replace(
        exp, route=dataclasses.replace(route, tube_air_density_kg_m3=0.0), cell=cell,
        propulsion=dataclasses.replace(exp.propulsion, efficiency=1.0),
        capsule=dataclasses.replace(exp.capsule, charging_efficiency=1.0, passengers=1))


@pytest.mark.parametrize("dx_m", [100.0, 10.0])
def test_energy_balance_without_drag_or_losses(gz, dx_m):
    a, n_parallel = 1.0, 30
    exp = lossless(gz, straight_route(dx_m=dx_m))
    n = round(10_000 / dx_m)
    sim = hlevo.simulate(exp, np.full(n, a), n_parallel)
    m = sim.metrics["mass_kg"]
    kinetic = 0.5 * m * 2 * a * 10_000
    # battery energy out: power at end-of-step speed, sum_j m a v_j dt_j (closed form)
    j = np.arange(1, n + 1)
    e_out = m * a * dx_m * np.sum(2 * np.sqrt(j) / (np.sqrt(j - 1) + np.sqrt(j)))
    e_in = kinetic  # regeneration: sum_j m |a_b| vbar_j dt_j = m |a_b| L_b telescopes exactly
    e_net = sim.metrics["energy_Wh_per_pax_km"] * 3600 * 12.0
    assert e_net == pytest.approx(e_out - e_in, rel=1e-9)
    # power at the end-of-step speed overestimates the energy by about ln(n) / 2n:
    # 2.1 % with 100 m steps over 10 km, 0.27 % with 10 m steps
    assert 0 < e_out / kinetic - 1 < np.log(n) / n
    # charge balance at a flat 3.7 V
    n_cells = sim.metrics["n_cells"]
    capacity_J = n_cells * 3.7 * exp.cell.capacity_As
    assert sim.metrics["soc_end_cruise"] == pytest.approx(1 - e_out / capacity_J, rel=1e-12)
    assert sim.metrics["soc_final"] == pytest.approx(1 - (e_out - e_in) / capacity_J, rel=1e-12)


def test_regenerative_current_is_limited_to_one_c(gz):
    accel = constant_per_zone(gz.route, [0.3, 0.1, 0.0005])
    sim = hlevo.simulate(gz, accel, 50)
    braking = sim.profile.iloc[gz.route.n_propelled:]
    assert braking.cell_current_A.min() == pytest.approx(-5.0)  # charging at i_charge_max_A (5 A)
    assert np.all(braking.cell_current_A >= -5.0)
    assert np.all(np.diff(braking.soc) >= 0)
    assert sim.metrics["soc_final"] > sim.metrics["soc_end_cruise"]


def test_cell_current_solves_the_power_equation():
    for voc, r, p in [(4.2, 0.0044, 500.0), (3.5, 0.01, 10.0), (3.7, 0.0044, 0.0)]:
        i, radicand = cell_current_A(voc, r, p)
        assert radicand >= 0
        assert (voc - r * i) * i == pytest.approx(p, abs=1e-9)
    i, radicand = cell_current_A(3.7, 0.0044, 1000.0)  # beyond V^2 / 4R = 778 W
    assert radicand < 0 and i == pytest.approx(3.7 / (2 * 0.0044))


def test_ocv_equals_numpy_interp(gz):
    soc, v = gz.cell.ocv_soc, np.asarray(gz.cell.ocv_V)
    slope = np.diff(v) / np.diff(soc)
    x = np.concatenate([np.linspace(-0.2, 1.2, 3001), soc])
    k = len(soc) - 2
    for xi in x:  # walk from the previous segment, both directions
        value, k = ocv_V(xi, soc, v, slope, k)
        assert abs(value - np.interp(xi, soc, v)) <= 1e-12


# the Kokam cell at 100 A: 44 W of Joule heat into 128 J/K (c_p 1000 J/(kg K))
I_CELL, R_CELL, HEAT_CAPACITY, T_START, T_COOLANT = 100.0, 0.0044, 128.0, 25.0, 20.0


def heat(n, t, r_th_K_W):
    """The cell temperature after ``n`` equal steps of ``t / n`` at ``I_CELL``."""
    temp, dt = T_START, t / n
    g_th = 0.0 if r_th_K_W is None else 1.0 / r_th_K_W
    for _ in range(n):
        temp = cell_temperature_C(temp, I_CELL, R_CELL, dt, g_th, T_COOLANT, HEAT_CAPACITY)
    return temp


@pytest.mark.parametrize("n", [1, 7, 120])
def test_adiabatic_cell_temperature_is_joule_heat_over_heat_capacity(n):
    # T = T0 + I^2 R t / (m c_p), however the time is cut: 44 W for 120 s is 41.25 K
    assert heat(n, 120.0, None) == pytest.approx(T_START + 100.0**2 * 0.0044 * 120.0 / 128.0,
                                                 rel=1e-14)
    assert heat(n, 120.0, None) == pytest.approx(66.25, rel=1e-14)
    # a charging current (negative) heats the same
    assert cell_temperature_C(T_START, -I_CELL, R_CELL, 1.0, 0.0, T_COOLANT, HEAT_CAPACITY) == \
        cell_temperature_C(T_START, I_CELL, R_CELL, 1.0, 0.0, T_COOLANT, HEAT_CAPACITY)


@pytest.mark.parametrize("r_th_K_W", [0.5, 2.0])
def test_cooled_cell_temperature_converges_to_the_exponential(r_th_K_W):
    """m c_p dT/dt = I^2 R - (T - T_cool) / R_th has T = T_inf + (T0 - T_inf) exp(-t / tau),
    T_inf = T_cool + I^2 R R_th, tau = m c_p R_th. Explicit Euler in n steps of dt gives
    exactly T_inf + (T0 - T_inf) (1 - x)^n, x = dt / tau; for x <= 1/2,
    -x - x^2 <= ln(1 - x) <= -x - x^2 / 2, so (1 - x)^n = exp(-t / tau) exp(-s) with
    n x^2 / 2 <= s <= n x^2 = (t / tau) (dt / tau): the gap to the exponential, relative
    to (T_inf - T0) exp(-t / tau), lies in [y / 2 - y^2 / 8, y] for y = n x^2, first order
    in dt."""
    t = 120.0
    tau = HEAT_CAPACITY * r_th_K_W
    t_inf = T_COOLANT + I_CELL**2 * R_CELL * r_th_K_W  # 42 degC, 108 degC
    exact = t_inf + (T_START - t_inf) * math.exp(-t / tau)
    scale = (t_inf - T_START) * math.exp(-t / tau)
    gaps = []
    for n in (10, 100, 1000):
        x = t / n / tau
        assert x <= 0.5
        temp = heat(n, t, r_th_K_W)
        assert temp == pytest.approx(t_inf + (T_START - t_inf) * (1 - x) ** n, rel=1e-12)
        y = n * x * x
        gap = temp - exact  # Euler heats at the step's start, the coolest point: ahead
        assert (y / 2 - y * y / 8) * scale <= gap <= y * scale
        gaps.append(gap)
    # ten times smaller steps, ten times closer (about: y / 2 to first order)
    np.testing.assert_allclose(np.array(gaps[:-1]) / gaps[1:], 10.0, rtol=0.1)
    assert gaps[-1] < 0.01  # 1000 steps of 0.12 s: within 0.01 K
    # a cell at the coolant temperature without current stays there; one at T_inf too
    assert cell_temperature_C(T_COOLANT, 0.0, R_CELL, 5.0, 1 / r_th_K_W, T_COOLANT,
                              HEAT_CAPACITY) == T_COOLANT
    assert cell_temperature_C(t_inf, I_CELL, R_CELL, 5.0, 1 / r_th_K_W, T_COOLANT,
                              HEAT_CAPACITY) == pytest.approx(t_inf, rel=1e-15)


def test_regen_current_limit_keeps_the_charge_voltage():
    # (V_max - V_oc) / R: 4.2 V over 4.19 V through 4.4 mOhm is 2.27 A, and V_oc + R I = V_max
    i = regen_current_limit_A(4.19, 0.0044, 4.2)
    assert i == pytest.approx(0.01 / 0.0044, rel=1e-12)
    assert 4.19 + 0.0044 * i == pytest.approx(4.2, rel=1e-15)
    assert regen_current_limit_A(4.2, 0.0044, 4.2) == 0.0  # a full cell takes no charge
    assert regen_current_limit_A(4.25, 0.0044, 4.2) == 0.0  # never a discharge
