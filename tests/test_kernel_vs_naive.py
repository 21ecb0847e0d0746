"""The Numba kernel equals the pure-Python twin on random designs, on all three routes, and
on Geneva-Zurich with the cell temperature, an end-of-life cell and margins; a design in a
population has the bits it has alone."""

import dataclasses

import numpy as np
import pytest
from naive import simulate_naive

import hlevo
from hlevo.model import forward as model
from hlevo.model import kernel
from hlevo.model.forward import NEVER_ARRIVES_S, current_limited_accel
from hlevo.model.spaces import ArcSpace, constant_per_zone
from hlevo.problem.config import changed

RTOL = 1e-9


def random_designs(exp, rng, n):
    """Zone-wise levels with per-step noise, inside bounds; Np spanning tiny to large packs.

    Mixes smooth and jagged profiles so that feasible and infeasible designs (current, power,
    SoC, time and speed violations) all occur.
    """
    lo, hi = exp.route.accel_bounds_m_s2()
    designs = []
    for i in range(n):
        level = rng.uniform(0, 1, len(exp.route.zone_steps)) ** rng.choice([0.5, 1, 3])
        frac = np.repeat(level, exp.route.zone_steps)
        if i % 3 == 0:
            frac = frac + rng.normal(0, 0.2, frac.size)
        accel = lo + np.clip(frac, 0, 1) * (hi - lo)
        n_parallel = int(rng.integers(1, 200))
        designs.append((accel, n_parallel))
    return designs


def assert_close(kernel_value, naive_value, key):
    if np.isnan(naive_value):  # not modelled (no thermal or ageing section): NaN in both
        assert np.isnan(kernel_value), key
        return
    assert np.isfinite(kernel_value), key
    np.testing.assert_allclose(kernel_value, naive_value, rtol=RTOL, atol=1e-12, err_msg=key)


def assert_equals_naive(exp, result, d, accel, n_parallel):
    """Design ``d`` of the kernel's ``result`` against the twin: every metric and violation
    (non-negative), and feasibility; returns the twin's metrics and violations."""
    metrics, violations, _ = simulate_naive(exp, accel, n_parallel)
    for key, value in metrics.items():
        if value is not None:
            assert_close(result.metrics[key][d], value, key)
    for key, value in violations.items():
        assert result.violations[key][d] >= 0
        assert_close(result.violations[key][d], value, f"violation {key}")
    assert result.metrics["feasible"][d] == metrics["feasible"]
    return metrics, violations


@pytest.mark.parametrize("name,n", [("geneva_zurich", 160), ("route_500km", 60),
                                    ("route_1000km", 30)])
def test_batch_kernel_equals_naive(experiments, name, n):
    exp = experiments[name]
    designs = random_designs(exp, np.random.default_rng(42), n)
    accel = np.array([a for a, _ in designs])
    n_parallel = np.array([p for _, p in designs])
    result = hlevo.evaluate(exp, accel, n_parallel)
    feasible = 0
    for d, (a, p) in enumerate(designs):
        metrics, violations = assert_equals_naive(exp, result, d, a, p)
        # the time violation says exactly whether T_avg exceeds T_max
        assert (violations["time"] > 0) == (metrics["travel_time_avg_s"] > exp.route.t_max_s)
        feasible += metrics["feasible"]
    # both kinds are exercised, and every kind of violation occurs somewhere
    assert 0 < feasible < n
    for key in ("current", "power", "soc", "time"):
        assert np.any(result.violations[key] > 0), key


def test_profile_equals_naive_and_batch(gz):
    rng = np.random.default_rng(7)
    for accel, n_parallel in random_designs(gz, rng, 12):
        sim = hlevo.simulate(gz, accel, n_parallel)
        _, _, rows = simulate_naive(gz, accel, n_parallel)
        np.testing.assert_allclose(sim.profile.to_numpy()[1:], np.array(rows), rtol=RTOL, atol=1e-9)
        batch = hlevo.evaluate(gz, accel[None, :], [n_parallel])
        for key, value in sim.metrics.items():  # bitwise, NaN where not modelled
            np.testing.assert_array_equal(batch.metrics[key][0], value, err_msg=key)


def test_speed_violation_when_cruise_exceeds_v_max(gz):
    # full acceleration in every zone reaches ~1400 km/h on 226 km: above v_max = 1200 km/h
    accel = constant_per_zone(gz.route, [0.9, 0.6, 0.001])
    sim = hlevo.simulate(gz, accel, 150)
    metrics, violations, _ = simulate_naive(gz, accel, 150)
    assert sim.violations["speed"] > 0
    assert_close(sim.violations["speed"], violations["speed"], "speed")
    assert_close(sim.metrics["peak_speed_m_s"], metrics["peak_speed_m_s"], "peak speed")


def in_service(exp, r_th_K_W):
    """``exp`` with the cell temperature (adiabatic for ``r_th_K_W`` None), an end-of-life
    cell (80 % capacity, 1.5 x resistance) and margins (90 % of I_max, 5 % SoC reserve).
    The cells start at 30 degC above a 20 degC coolant and may reach 35 degC: a limit that
    binds on designs that meet every other one."""
    return changed(exp, {"thermal": {"t_start_C": 30.0, "t_coolant_C": 20.0,
                                     "r_th_K_W": r_th_K_W},
                         "ageing": {"capacity_fraction": 0.8, "resistance_factor": 1.5},
                         "margins": {"i_max_fraction": 0.9, "soc_reserve_percent": 5.0},
                         "cell.specific_heat_J_kgK": 1100.0, "cell.t_max_C": 35.0})


def near_the_current_margin(exp, n_parallel=(40, 150)):
    """Designs whose end-of-life cell draws 95 % of I_max through zones M1 and M2 (current-
    limited arcs of the experiment without margins), at a_min in the cruise: above the
    90 % margin, within I_max itself."""
    share = np.zeros((len(n_parallel), exp.route.n_propelled))
    share[:, :exp.route.zone_slices()[1].stop] = 0.95
    accel = current_limited_accel(dataclasses.replace(exp, margins=None), share, n_parallel)
    return list(zip(accel, n_parallel))


SERVICE = pytest.mark.parametrize("r_th_K_W", [None, 3.0], ids=["adiabatic", "cooled"])


@SERVICE
def test_batch_kernel_equals_naive_in_service(gz, r_th_K_W):
    exp = in_service(gz, r_th_K_W)
    new_only = dataclasses.replace(exp, ageing=None)
    designs = random_designs(exp, np.random.default_rng(42), 160) + near_the_current_margin(exp)
    accel = np.array([a for a, _ in designs])
    n_parallel = np.array([p for _, p in designs])
    result = hlevo.evaluate(exp, accel, n_parallel)
    new = hlevo.evaluate(new_only, accel, n_parallel)
    for d, (a, p) in enumerate(designs):
        assert_equals_naive(exp, result, d, a, p)
        # the new cell alone: the twin's, and the same kernel results as beside the aged one
        metrics_new, violations_new, _ = simulate_naive(new_only, a, p)
        for key, value in violations_new.items():
            assert_close(new.violations[key][d], value, f"new cell's violation {key}")
        assert new.metrics["feasible"][d] == metrics_new["feasible"]
    for key, value in new.metrics.items():
        if not key.startswith("eol_") and key != "feasible":
            np.testing.assert_array_equal(result.metrics[key], value, err_msg=key)
    assert np.all(np.isnan(new.metrics["eol_peak_cell_temperature_C"]))
    # the aged cell draws more current, sags lower, holds less charge and runs hotter,
    # wherever both cells can deliver the power (beyond it the current is V_oc / 2R)
    delivered = ((result.metrics["travel_time_s"] < NEVER_ARRIVES_S)
                 & (result.violations["power"] == 0))
    assert delivered.sum() >= 20
    m = {k: v[delivered] for k, v in result.metrics.items()}
    assert np.all(m["eol_peak_cell_current_A"] >= m["peak_cell_current_A"])
    assert np.all(m["eol_min_cell_voltage_V"] <= m["min_cell_voltage_V"])
    assert np.all(m["eol_soc_end_cruise"] <= m["soc_end_cruise"])
    assert np.all(m["eol_peak_cell_temperature_C"] >= m["peak_cell_temperature_C"])
    # every violation is the larger of the two cells': never below the new cell's
    for key, value in new.violations.items():
        assert np.all(result.violations[key] >= value), key
    # both kinds of design, every kind of violation, the temperature among them; the
    # temperature alone fails some designs, and the end-of-life cell alone fails others
    feasible = result.metrics["feasible"]
    assert 0 < feasible.sum() < len(designs)
    for key in ("current", "power", "soc", "time", "temperature"):
        assert np.any(result.violations[key] > 0), key
    others = np.array([v for k, v in result.violations.items() if k != "temperature"])
    assert np.any((result.violations["temperature"] > 0) & np.all(others == 0, axis=0))
    assert np.any(new.metrics["feasible"] & ~feasible)
    # the margins bind: violations of designs within I_max and SoC_min themselves
    worst_i = np.maximum(result.metrics["peak_cell_current_A"],
                         result.metrics["eol_peak_cell_current_A"])
    assert np.any((result.violations["current"] > 0) & (worst_i <= exp.cell.i_max_A))
    worst_soc = np.minimum(result.metrics["soc_end_cruise"], result.metrics["eol_soc_end_cruise"])
    assert np.any((result.violations["soc"] > 0) & (worst_soc >= exp.cell.soc_min))


@SERVICE
def test_profile_equals_naive_and_batch_in_service(gz, r_th_K_W):
    exp = in_service(gz, r_th_K_W)
    rng = np.random.default_rng(7)
    for accel, n_parallel in random_designs(exp, rng, 12):
        sim = hlevo.simulate(exp, accel, n_parallel)
        _, _, rows = simulate_naive(exp, accel, n_parallel)
        assert list(sim.profile)[-6:] == ["cell_temperature_C", "cell_heat_W",
                                          "eol_cell_current_A", "eol_cell_voltage_V", "eol_soc",
                                          "eol_cell_temperature_C"]
        np.testing.assert_allclose(sim.profile.to_numpy()[1:], np.array(rows), rtol=RTOL, atol=1e-9)
        rest = sim.profile.iloc[0]  # at rest at the station: both cells full, at t_start
        assert rest.cell_temperature_C == rest.eol_cell_temperature_C == 30.0
        assert rest.soc == rest.eol_soc == exp.cell.soc_max
        assert rest.eol_cell_current_A == 0.0
        assert rest.eol_cell_voltage_V == rest.cell_voltage_V == exp.cell.ocv_at(exp.cell.soc_max)
        # the peak temperatures are the profile's, from the start
        assert sim.metrics["peak_cell_temperature_C"] == sim.profile.cell_temperature_C.max()
        assert sim.metrics["eol_peak_cell_temperature_C"] == \
            sim.profile.eol_cell_temperature_C.max()
        batch = hlevo.evaluate(exp, accel[None, :], [n_parallel])
        for key, value in sim.metrics.items():
            np.testing.assert_array_equal(batch.metrics[key][0], value, err_msg=key)


@pytest.mark.parametrize("r_th_K_W", [None, 3.0], ids=["new cell", "in service"])
def test_designs_side_by_side_are_each_simulated_as_alone(gz, r_th_K_W):
    """The batch kernel simulates a block of designs side by side, one SIMD lane each: a
    population of two blocks, the second one partial, gives every design the bits it has
    alone, and the same population simulated block by block on one thread (a
    single-threaded process) gives the same. Among them designs that
    never move (the first zone's lower bound 0 and no
    current), arcs at the limit of tiny packs whose SoC leaves the OCV table, and designs
    of every share; decoded as arcs (their shares given per step, or as the arcs' steps), as
    the edge family and as kept accelerations."""
    route = gz.route
    zones = (dataclasses.replace(route.zones[0], a_min_g=0.0), *route.zones[1:])
    exp = dataclasses.replace(gz, route=dataclasses.replace(route, zones=zones))
    exp = in_service(exp, r_th_K_W) if r_th_K_W else exp
    rng = np.random.default_rng(5)
    n = 37
    share = np.clip(rng.uniform(-0.5, 1.0, (n, route.n_propelled)), 0.0, None)
    share[:3] = 0.0  # never move
    share[3:6] = 1.0  # at the current limit all the way
    n_parallel = rng.integers(1, 150, n)
    n_parallel[3:6] = 1
    lo, hi = exp.route.accel_bounds_m_s2()
    accel = lo + rng.uniform(0, 1, (n, route.n_propelled)) * (hi - lo)

    def each(evaluate, *rows):
        together = evaluate(*rows)
        threads = kernel.threads()
        model.single_threaded()  # the population block by block on this thread
        try:
            here = evaluate(*rows)
        finally:
            kernel.set_threads(threads)
        for kind in ("metrics", "violations"):
            for key, value in getattr(here, kind).items():
                np.testing.assert_array_equal(getattr(together, kind)[key], value,
                                              err_msg=f"one thread: {key}")
        for d in range(n):
            alone = evaluate(*(r[d:d + 1] for r in rows))
            for kind in ("metrics", "violations"):
                for key, value in getattr(alone, kind).items():
                    np.testing.assert_array_equal(getattr(together, kind)[key][d:d + 1],
                                                  value, err_msg=f"design {d}: {key}")
        return together

    arcs = each(lambda s, p: model.evaluate_shares(exp, s, p), share, n_parallel)
    each(lambda s, p: model.evaluate_shares(exp, s, p, blend=True), share, n_parallel)
    genes = rng.random((n, ArcSpace(exp).n_var))  # the shares as arcs' steps
    each(lambda a, p: model.evaluate_arcs(exp, a, p), ArcSpace(exp).arc_steps(genes),
         n_parallel)
    each(lambda a, p: hlevo.evaluate(exp, a, p), accel, n_parallel)
    kept = current_limited_accel(exp, share, n_parallel)
    for d in range(n):
        np.testing.assert_array_equal(kept[d:d + 1],
                                      current_limited_accel(exp, share[d:d + 1],
                                                            n_parallel[d:d + 1]))
    arrives = arcs.metrics["travel_time_s"] < NEVER_ARRIVES_S
    assert not arrives[:3].any() and arrives[3:6].all() and 0 < arrives[6:].sum() < n - 6
    assert np.all(arcs.metrics["soc_final"][3:6] < exp.cell.ocv_soc[0])
