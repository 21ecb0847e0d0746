"""The kernel never returns NaN or inf: impossible states become finite violation amounts."""

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_physics import straight_route

import hlevo
from hlevo.model import kernel
from hlevo.model.forward import NEVER_ARRIVES_S, kernel_params
from hlevo.problem.config import changed
from hlevo.problem.quantities import CELL_STATE

FINITE = dict(allow_nan=False, allow_infinity=False)


@settings(max_examples=200, deadline=None)
@given(accel=st.lists(st.floats(-50, 50, **FINITE), min_size=1, max_size=40),
       n_cells=st.floats(1, 1e7, **FINITE), mass=st.floats(1, 1e7, **FINITE),
       r_cell=st.floats(1e-6, 1.0, **FINITE), rho=st.floats(0, 2, **FINITE),
       n_brake=st.integers(1, 20))
def test_kernel_is_finite_under_extreme_inputs(gz, accel, n_cells, mass, r_cell, rho, n_brake):
    # the cell temperature modelled and an end-of-life cell beside the new one, so that
    # every column is computed (without a thermal model the temperature is NaN: unmodelled)
    params = kernel_params(gz)._replace(n_steps=len(accel) + n_brake, r_cell_ohm=r_cell,
                                        half_rho_s_cd_kg_m=0.3 * rho, heat_capacity_J_K=140.8,
                                        g_th_W_K=0.5, t_coolant_C=25.0, t_start_C=25.0,
                                        t_max_C=60.0, n_scenarios=2,
                                        eol_r_cell_ohm=1.5 * r_cell,
                                        eol_capacity_As=0.8 * gz.cell.capacity_As)
    raw = np.empty((1, 2, len(kernel.RAW)))
    viol = np.empty((1, 2, len(kernel.VIOLATIONS)))
    design = np.array([accel])
    kernel.batch(params, kernel.Designs(design, np.array([n_cells]), np.array([mass]), design),
                 kernel.Bounds(np.zeros(len(accel)), np.zeros(len(accel)), 0.0), kernel.ACCEL,
                 raw, viol)
    assert np.all(np.isfinite(raw)) and np.all(np.isfinite(viol))
    assert np.all(viol >= 0)
    if raw[0, 0, kernel.RAW.index("arrived")] == 0:  # a capsule that stops misses T_max
        assert viol[0, 0, kernel.VIOLATIONS.index("time")] == params.v_mean_min_m_s


@pytest.fixture(scope="module")
def service(gz):
    """The paper's model with the cell temperature and an end-of-life cell: every metric
    is modelled."""
    return changed(gz, {"thermal": {"t_start_C": 25.0, "t_coolant_C": 25.0, "r_th_K_W": 2.0},
                        "ageing": {"capacity_fraction": 0.8, "resistance_factor": 1.5},
                        "cell.specific_heat_J_kgK": 1040.0, "cell.t_max_C": 60.0})


@settings(max_examples=60, deadline=None)
@given(level=st.lists(st.floats(0, 1, **FINITE), min_size=3, max_size=3),
       n_parallel=st.integers(1, 100_000))
def test_any_in_bounds_design_gives_finite_metrics(service, level, n_parallel):
    lo, hi = service.route.accel_bounds_m_s2()
    frac = np.repeat(level, service.route.zone_steps)
    sim = hlevo.simulate(service, lo + frac * (hi - lo), n_parallel)
    values = [v for v in sim.metrics.values()] + list(sim.violations.values())
    assert np.all(np.isfinite(np.array(values, dtype=float)))
    assert np.all(np.isfinite(sim.profile.to_numpy()))
    assert sim.metrics["feasible"] == all(v == 0 for v in sim.violations.values())


def test_only_what_is_not_modelled_is_nan(gz):
    """Without a thermal model or an end-of-life cell, their metrics and the temperature
    column are NaN (not modelled), and nothing else is."""
    lo, hi = gz.route.accel_bounds_m_s2()
    sim = hlevo.simulate(gz, lo + 0.3 * (hi - lo), 60)
    nan = {k for k, v in sim.metrics.items() if np.isnan(float(v))}
    assert nan == {"peak_cell_temperature_C"} | {f"eol_{m}" for m in CELL_STATE}
    assert [c for c in sim.profile if sim.profile[c].isna().any()] == ["cell_temperature_C"]
    assert all(np.isfinite(v) for v in sim.violations.values())


def test_capsule_that_never_moves_is_infeasible_not_nan(gz):
    exp = dataclasses.replace(gz, route=straight_route(a_min_g=0.0))
    sim = hlevo.simulate(exp, np.zeros(100), 10)
    assert not sim.metrics["feasible"]
    assert sim.violations["time"] > 0
    assert sim.metrics["travel_time_avg_s"] == NEVER_ARRIVES_S
    assert len(sim.profile) == 1  # it stays at rest at the station
    assert sim.profile.iloc[0][["position_m", "time_s", "speed_m_s"]].tolist() == [0, 0, 0]


def test_public_functions_reject_bad_designs(gz):
    accel = np.full(gz.route.n_propelled, 0.05 * 9.81)
    accel[260:] = 0.0
    with pytest.raises(ValueError, match="expected 2060 accelerations"):
        hlevo.simulate(gz, accel[:-1], 10)
    with pytest.raises(ValueError, match="outside zone M1's bounds"):
        hlevo.simulate(gz, np.where(np.arange(2060) == 3, 9.0, accel), 10)
    with pytest.raises(ValueError, match="finite"):
        hlevo.simulate(gz, np.where(np.arange(2060) == 3, np.nan, accel), 10)
    with pytest.raises(ValueError, match="whole numbers"):
        hlevo.simulate(gz, accel, 10.5)
    with pytest.raises(ValueError, match="at least 1"):
        hlevo.evaluate(gz, accel[None, :], [0])


def test_metrics_are_the_documented_ones(gz):
    from hlevo.model.forward import METRICS
    lo, _ = gz.route.accel_bounds_m_s2()
    sim = hlevo.simulate(gz, lo, 10)
    assert tuple(sim.metrics) == METRICS
