"""The optional limits: which time T_max bounds, the propulsion's ratings and the cell's
cut-off voltage (docs/model.md#constraints), in the kernel, the arcs, the twin and the NLP."""

import dataclasses

import numpy as np
import pytest
from conftest import short_route
from naive import simulate_naive
from test_kernel_vs_naive import assert_equals_naive, random_designs

import hlevo
from hlevo.model.spaces import ArcSpace, constant_per_zone
from hlevo.problem.quantities import CONSTRAINTS, constraint_matrix
from hlevo.references.gradient import BACKOFF, EPSILON_W, WeightedSumNLP
from hlevo.runs.explorer import run_explorer
from hlevo.runs.gradient import run_epsilon
from hlevo.search.explorer import CapsuleProblem

NEW = ("trip_time", "traction_power", "thrust", "voltage")


def variant(exp, route=None, propulsion=None, cell=None):
    """``exp`` with some fields of its route, propulsion or cell replaced."""
    parts = {}
    for name, changes in (("route", route), ("propulsion", propulsion), ("cell", cell)):
        if changes:
            parts[name] = dataclasses.replace(getattr(exp, name), **changes)
    return dataclasses.replace(exp, **parts)


@pytest.fixture(scope="module")
def limited(gz):
    """Every new limit at once, each binding on some designs: the trip time, 4 MW, 40 kN and
    a cut-off that SoC_min and I_max do not imply (SoC_min 20 %, 3.55 V)."""
    exp = variant(gz, route={"time_limit": "trip"},
                  propulsion={"max_traction_power_MW": 4.0, "max_thrust_kN": 40.0},
                  cell={"soc_min_percent": 20.0, "v_cutoff_V": 3.55})
    assert not exp.cell.v_cutoff_implied
    return exp


def design(exp, levels=(0.2, 0.05, 0.001)):
    return constant_per_zone(exp.route, levels)


def test_kernel_equals_naive_with_every_limit_active(limited):
    designs = random_designs(limited, np.random.default_rng(3), 120)
    accel = np.array([a for a, _ in designs])
    result = hlevo.evaluate(limited, accel, [p for _, p in designs])
    for d, (a, p) in enumerate(designs):
        metrics, violations = assert_equals_naive(limited, result, d, a, p)
        # exactly: the trip-time violation says whether the trip takes longer than T_max
        assert (violations["trip_time"] > 0) == (metrics["travel_time_s"] > limited.route.t_max_s)
    assert 0 < result.metrics["feasible"].sum() < len(designs)
    for key in NEW:
        assert np.any(result.violations[key] > 0), key
    assert not np.any(result.violations["time"])  # the trip time is bounded, not T_avg
    G = constraint_matrix(limited, result.violations)
    assert np.all(np.isfinite(G)) and np.all(G >= 0)
    np.testing.assert_array_equal(G.any(axis=1), ~result.metrics["feasible"])


def test_profile_equals_naive_with_every_limit_active(limited):
    for accel, n_parallel in random_designs(limited, np.random.default_rng(11), 6):
        sim = hlevo.simulate(limited, accel, n_parallel)
        metrics, violations, rows = simulate_naive(limited, accel, n_parallel)
        steps = sim.profile.iloc[1:]  # after the row at rest
        np.testing.assert_allclose(steps.to_numpy(), np.array(rows), rtol=1e-9, atol=1e-9)
        n_prop = limited.route.n_propelled
        assert sim.metrics["min_cell_voltage_V"] == pytest.approx(
            min(steps.cell_voltage_V[:n_prop].min(), limited.cell.ocv_at(1.0)), rel=1e-12)


@pytest.mark.parametrize("changes,key,amount", [
    # the design: 0.2 g, 0.05 g, 0.001 g at Np 20: T_avg 19.46 min, trip 21.08 min, peak
    # traction power 2.682 MW, peak thrust 19.1 kN, lowest cell voltage 3.478 V
    ({"route": {"time_limit": "trip"}}, "trip_time", lambda m, e: e.route.length_m
     / e.route.t_max_s - e.route.length_m / m["travel_time_s"]),
    ({"propulsion": {"max_traction_power_MW": 2.5}}, "traction_power",
     lambda m, e: m["peak_traction_power_W"] - 2.5e6),
    ({"propulsion": {"max_thrust_kN": 15.0}}, "thrust", lambda m, e: m["peak_thrust_N"] - 15e3),
    ({"cell": {"soc_min_percent": 20.0, "v_cutoff_V": 3.55}}, "voltage",
     lambda m, e: 3.55 - m["min_cell_voltage_V"]),
])
def test_each_limit_can_fail_a_design_that_meets_every_other(gz, changes, key, amount):
    sim = hlevo.simulate(gz, design(gz), 20)
    assert sim.metrics["feasible"]
    exp = variant(gz, **changes)
    sim = hlevo.simulate(exp, design(exp), 20)
    assert not sim.metrics["feasible"]
    assert [k for k, v in sim.violations.items() if v > 0] == [key]
    assert sim.violations[key] == pytest.approx(amount(sim.metrics, exp), rel=1e-12)
    assert CONSTRAINTS[key].active(exp) and not CONSTRAINTS[key].active(gz)
    G = constraint_matrix(exp, {k: np.array([v]) for k, v in sim.violations.items()})
    assert G[0, list(CONSTRAINTS).index(key)] > 0


def test_without_a_limit_nothing_changes(gz):
    """A rating too high to bind, or none, gives the very same results and arcs as the model
    without ratings; an implied cut-off is left out of G and of the arcs."""
    space = ArcSpace(gz)
    rng = np.random.default_rng(5)
    X = rng.random((400, space.n_var))
    X[:, -1] = rng.integers(1, 121, len(X))
    high = variant(gz, propulsion={"max_traction_power_MW": 500.0, "max_thrust_kN": 1e4})
    assert gz.propulsion.max_traction_power_MW is None and gz.cell.v_cutoff_implied
    accel = space.accel(X)
    np.testing.assert_array_equal(ArcSpace(high).accel(X), accel)  # bitwise
    base, rated = (hlevo.evaluate(e, accel, space.n_parallel(X)) for e in (gz, high))
    for key in base.metrics:
        np.testing.assert_array_equal(rated.metrics[key], base.metrics[key], err_msg=key)
    for key in base.violations:
        np.testing.assert_array_equal(rated.violations[key], base.violations[key], err_msg=key)
    for key in ("trip_time", "traction_power", "thrust"):
        assert not np.any(base.violations[key])
    # an implied cut-off is still reported (on designs that break SoC_min or I_max) ...
    broken = base.violations["voltage"] > 0
    assert broken.any() and not np.any(base.metrics["feasible"][broken])
    assert np.all((base.violations["current"] > 0) | (base.violations["soc"] > 0)
                  | (base.violations["power"] > 0) | ~broken)
    # ... but G has only the paper's five constraints
    G = constraint_matrix(gz, base.violations)
    paper = [list(CONSTRAINTS).index(k) for k in ("speed", "current", "power", "soc", "time")]
    assert not np.any(np.delete(G, paper, axis=1))


@pytest.mark.parametrize("changes,key", [
    ({"max_traction_power_MW": 6.25}, "traction_power"),
    ({"max_thrust_kN": 30.0}, "thrust"),
])
def test_arcs_stay_within_the_rating(gz, changes, key):
    """The arcs' decoding holds an arc at the rating: no design of the arcs breaks it, and
    the arcs at full current share of large packs run at it."""
    exp = variant(gz, propulsion=changes)
    space = ArcSpace(exp)
    rng = np.random.default_rng(9)
    X = rng.random((300, space.n_var))
    X[:, -1] = rng.integers(1, 121, len(X))
    result = CapsuleProblem(exp).evaluate_designs(X)
    assert not np.any(result.violations[key])
    unrated = hlevo.evaluate(exp, ArcSpace(gz).accel(X), space.n_parallel(X))
    assert np.any(unrated.violations[key] > 0)  # decoded without the rating they break it
    limit = 6.25e6 if key == "traction_power" else 30e3
    metric = "peak_traction_power_W" if key == "traction_power" else "peak_thrust_N"
    X[:, 2] = 1.0  # M1's arc at the full current share
    X[:, -1] = 120
    peak = CapsuleProblem(exp).evaluate_designs(X).metrics[metric]
    assert np.all(peak <= limit) and np.any(peak > limit * (1 - 1e-6))


def test_arcs_stay_above_a_cutoff_that_binds(gz):
    exp = variant(gz, cell={"soc_min_percent": 20.0, "v_cutoff_V": 3.55})
    space = ArcSpace(exp)
    X = np.random.default_rng(4).random((300, space.n_var))
    X[:, -1] = 60
    X[:, [0, 3, 6]] = 0.0  # arcs from each zone's start ...
    X[:, [1, 4, 7]] = 1.0  # ... to its end, at random shares: always above a_min
    accel = space.accel(X)
    result = hlevo.evaluate(exp, accel, space.n_parallel(X))
    assert not np.any(result.violations["voltage"])
    assert np.any(hlevo.evaluate(exp, ArcSpace(gz).accel(X), 60).violations["voltage"] > 0)


def test_trip_time_limit_is_checked_when_the_route_is_read(gz):
    t_avg, trip = gz.route.fastest_avg_time_s(), gz.route.fastest_trip_time_s()
    assert t_avg < trip  # T >= T_avg
    between = dataclasses.replace(gz.route, t_max_min=(t_avg + trip) / 120)
    data = {f.name: getattr(between, f.name) for f in dataclasses.fields(between)}
    data["zones"] = [{k: v for k, v in dataclasses.asdict(z).items() if v is not None}
                     for z in between.zones]
    hlevo.problem.parts.Route.from_dict(data)  # reachable on T_avg
    with pytest.raises(hlevo.ConfigError, match=r"unreachable .*\(fastest trip time = 12.62 min\)"):
        hlevo.problem.parts.Route.from_dict({**data, "time_limit": "trip"})
    assert gz.route.t_max_label == "T_max 20 min on T_avg"


@pytest.fixture(scope="module")
def short(gz):
    """Geneva-Zurich's problem on the 30 km route (:func:`conftest.short_route`), Np up to
    120."""
    return dataclasses.replace(gz, route=short_route())


def test_nlp_honours_the_trip_time(short):
    """At w = 100 the relaxed optimum is pinned by the time limit: on T_avg its trip takes
    longer than T_max; on the trip time its trip takes T_max, with more cells."""
    runs = {}
    for limit in ("t_avg", "trip"):
        exp = variant(short, route={"time_limit": limit})
        s = WeightedSumNLP(exp).solve(100.0, 0.6, 2000.0)
        assert s.success, s.status
        n = int(np.ceil(s.n_parallel_continuous - 1e-6))
        runs[limit] = s, hlevo.simulate(exp, s.accel_m_s2, n).metrics
        assert runs[limit][1]["feasible"]
    t_max = short.route.t_max_s
    assert runs["t_avg"][1]["travel_time_avg_s"] == pytest.approx(t_max, rel=1e-4)
    assert runs["t_avg"][1]["travel_time_s"] > 1.05 * t_max
    assert runs["trip"][1]["travel_time_s"] == pytest.approx(t_max, rel=1e-4)
    assert runs["trip"][0].n_parallel_continuous > runs["t_avg"][0].n_parallel_continuous


@pytest.mark.parametrize("changes,metric,limit", [
    ({"propulsion": {"max_traction_power_MW": 3.0}}, "peak_traction_power_W", 3e6),
    ({"propulsion": {"max_thrust_kN": 60.0}}, "peak_thrust_N", 60e3),
    ({"cell": {"soc_min_percent": 20.0, "v_cutoff_V": 3.55}}, "min_cell_voltage_V", 3.55),
])
def test_nlp_honours_the_ratings_and_the_cutoff(short, changes, metric, limit):
    """With Np fixed, the epsilon-constraint NLP's optimum meets the limit in the kernel and
    lies on it, where the optimum without it breaks it."""
    n = 30
    free = WeightedSumNLP(short).solve(EPSILON_W, 0.6, 0.0, n_parallel=n)
    base = hlevo.simulate(short, free.accel_m_s2, n).metrics
    assert free.success and base["feasible"]
    assert (base[metric] - limit) * (1 if metric.startswith("peak") else -1) > 0  # binds
    exp = variant(short, **changes)
    s = WeightedSumNLP(exp).solve(EPSILON_W, 0.6, 0.0, n_parallel=n)
    assert s.success, s.status
    sim = hlevo.simulate(exp, s.accel_m_s2, n)
    assert sim.metrics["feasible"], sim.violations
    assert sim.metrics[metric] == pytest.approx(limit, rel=1e-4)
    assert sim.metrics["accel_norm"] < base["accel_norm"]


def test_explorer_honours_the_trip_time(gz, tmp_path):
    """On the trip time, the explorer's front meets T <= T_max, and the limit mattered: some
    designs it evaluated met T_avg <= T_max but not the trip time."""
    from test_explore import small

    exp = small(variant(gz, route={"time_limit": "trip"}), population=40, generations=10)
    run = run_explorer(exp, tmp_path / "trip")
    assert len(run.front) and run.front["feasible"].all()
    assert np.all(run.front["travel_time_s"] <= exp.route.t_max_s)
    ev = run.evaluations
    ev = ev[ev["stage"] == "nsga2"]  # the arcs' designs (the edge stage's have no arc genes)
    space = ArcSpace(exp)
    X = ev[space.names].to_numpy()
    metrics = hlevo.evaluate(exp, space.accel(X), space.n_parallel(X)).metrics
    late = ((metrics["travel_time_avg_s"] <= exp.route.t_max_s)
            & (metrics["travel_time_s"] > exp.route.t_max_s))
    assert late.any() and np.all(ev["g:trip_time"].to_numpy()[late] > 0)
    assert not np.any(ev["g:time"])


#: The cell temperature (adiabatic) and the end-of-life cell (80 % capacity, 1.5 R) at once.
SERVICE = {"thermal": {"t_start_C": 25, "t_coolant_C": 25, "r_th_K_W": None},
           "ageing": {"capacity_fraction": 0.8, "resistance_factor": 1.5},
           "cell.specific_heat_J_kgK": 1040, "cell.t_max_C": 60}


def in_service(exp, **changes):
    return hlevo.problem.config.changed(exp, SERVICE | changes)


THERMAL_ONLY = {k: v for k, v in SERVICE.items() if k != "ageing"}


def test_nlp_without_service_sections_is_the_papers(short):
    """Without thermal and ageing the NLP has the paper's variables (Np, a, v, I, SoC, z)
    and rows; the cell temperature adds one variable and one row per step (and the braking
    zone's), the end-of-life cell three (I, SoC, T) and as many rows."""
    n = short.route.n_propelled
    paper = WeightedSumNLP(short)
    assert (paper._lbx.size, paper._lbg.size) == (4 * n + 2, 3 * n + 2)
    thermal = WeightedSumNLP(hlevo.problem.config.changed(short, THERMAL_ONLY))
    assert (thermal._lbx.size, thermal._lbg.size) == (5 * n + 2, 4 * n + 3)
    ageing = WeightedSumNLP(hlevo.problem.config.changed(short, {"ageing": SERVICE["ageing"]}))
    # and the cut-off of both cells: implied for the new cell, not at 1.5 R
    assert ageing.experiment.cell.v_cutoff_implied and not ageing.experiment.v_cutoff_implied
    assert (ageing._lbx.size, ageing._lbg.size) == (6 * n + 2, 7 * n + 2)
    both = WeightedSumNLP(in_service(short))
    assert (both._lbx.size, both._lbg.size) == (8 * n + 2, 9 * n + 4)


@pytest.mark.parametrize("sections", ["thermal", "ageing", "both"])
def test_nlp_design_in_service_is_feasible(short, sections):
    """The weighted sum with the cell temperature, the end-of-life cell or both on: the
    design re-simulated by the kernel meets every limit for every cell, and needs more
    cells than the paper's model."""
    changes = {"thermal": THERMAL_ONLY, "ageing": {"ageing": SERVICE["ageing"]},
               "both": SERVICE}[sections]
    exp = hlevo.problem.config.changed(short, changes)
    s = WeightedSumNLP(exp).solve(100.0, 0.6, 2000.0)
    assert s.success, s.status
    n = int(np.ceil(s.n_parallel_continuous - 1e-6))
    sim = hlevo.simulate(exp, s.accel_m_s2, n)
    assert sim.metrics["feasible"], sim.violations
    m = sim.metrics
    if exp.thermal is not None:
        assert 25 < m["peak_cell_temperature_C"] <= 60
    if exp.ageing is not None:
        assert m["eol_peak_cell_current_A"] > m["peak_cell_current_A"]  # the aged cell: weaker
        assert m["eol_soc_end_cruise"] >= exp.cell.soc_min
    plain = WeightedSumNLP(short).solve(100.0, 0.6, 2000.0)
    assert s.n_parallel_continuous > plain.n_parallel_continuous


@pytest.mark.parametrize("r_th_K_W", [None, 1000.0, 2.0])
def test_nlp_honours_the_cell_temperature(short, r_th_K_W):
    """With Np fixed, the optimum without a temperature limit (T_max 150 degC) heats the
    end-of-life cell past 60 degC; with T_max 60 degC the NLP's optimum re-simulated meets
    it, on the limit. Adiabatic (the braking zone's regen heats the cell: its peak is at the
    end of the trip), nearly adiabatic (the braking zone's cooling cannot hold it) and
    cooled (the braking zone's steady state is far below the limit)."""
    n, limit = 30, 60.0
    thermal = {"t_start_C": 25, "t_coolant_C": 25, "r_th_K_W": r_th_K_W}
    hot = in_service(short, thermal=thermal, **{"cell.t_max_C": 150})
    free = WeightedSumNLP(hot).solve(EPSILON_W, 0.6, 0.0, n_parallel=n)
    assert free.success
    base = hlevo.simulate(hot, free.accel_m_s2, n).metrics
    assert base["feasible"] and base["eol_peak_cell_temperature_C"] > limit  # it binds
    exp = in_service(short, thermal=thermal)
    s = WeightedSumNLP(exp).solve(EPSILON_W, 0.6, 0.0, n_parallel=n)
    assert s.success, s.status
    sim = hlevo.simulate(exp, s.accel_m_s2, n)
    assert sim.metrics["feasible"], sim.violations
    peak = sim.metrics["eol_peak_cell_temperature_C"]
    assert limit - 2 * BACKOFF * (limit - 25) < peak <= limit  # active, within the margin
    assert sim.metrics["accel_norm"] < base["accel_norm"]
    temperature = sim.profile.eol_cell_temperature_C.to_numpy()
    if r_th_K_W is None:  # adiabatic: the regen current heats the cell to the end
        assert temperature.argmax() == len(temperature) - 1
        assert temperature[short.route.n_propelled] < peak - 1e-3


def test_nlp_honours_the_end_of_life_cutoff(short):
    """A cut-off (2.9 V at SoC_min 20 %) that SoC_min and I_max imply for the new cell but
    not at the end-of-life cell's resistance: the optimum without it goes below it, the
    NLP's optimum with it (no thermal section) stays on it."""
    n, ageing = 16, {"ageing": SERVICE["ageing"]}
    free = hlevo.problem.config.changed(short, ageing | {"cell.soc_min_percent": 20.0})
    exp = hlevo.problem.config.changed(free, {"cell.v_cutoff_V": 2.9})
    assert exp.cell.v_cutoff_implied and not exp.v_cutoff_implied and exp.thermal is None
    sims = {}
    for key, e in (("free", free), ("cut", exp)):
        s = WeightedSumNLP(e).solve(EPSILON_W, 0.6, 0.0, n_parallel=n)
        assert s.success, s.status
        sims[key] = hlevo.simulate(e, s.accel_m_s2, n)
    assert sims["free"].metrics["eol_min_cell_voltage_V"] < 2.9
    assert sims["cut"].metrics["feasible"], sims["cut"].violations
    assert sims["cut"].metrics["eol_min_cell_voltage_V"] == pytest.approx(2.9, rel=1e-4)
    assert sims["cut"].metrics["min_cell_voltage_V"] > 2.9 + 0.1
    assert sims["cut"].metrics["accel_norm"] < sims["free"].metrics["accel_norm"]


def test_epsilon_reference_in_service(short, tmp_path):
    """The epsilon-constraint run (Np fixed, warm starts from the Np below) with the cell
    temperature and the end-of-life cell: every design it keeps is feasible in the kernel."""
    from test_baseline import with_baseline

    exp = with_baseline(in_service(short), a_init_m_s2=(0.6,))
    run = run_epsilon(exp, tmp_path / "eps", n_parallel=[20, 30])
    assert run.front.n_parallel.tolist() == [20, 30] and run.front.feasible.all()
    assert run.front.accel_norm[1] > run.front.accel_norm[0]
    assert "Np 20's best" in set(run.evaluations.start)
    assert run.front.eol_peak_cell_temperature_C.max() <= 60


def test_nlp_keeps_the_designers_margins(short):
    """The margins enter the NLP through the kernel's I_max and SoC_min: with 90 % of I_max
    the optimum at Np 30 (on I_max without it) stays on 0.9 I_max, for both cells."""
    exp = in_service(short, margins={"i_max_fraction": 0.9, "soc_reserve_percent": 5.0},
                     **{"cell.t_max_C": 150})
    s = WeightedSumNLP(exp).solve(EPSILON_W, 0.6, 0.0, n_parallel=30)
    assert s.success, s.status
    sim = hlevo.simulate(exp, s.accel_m_s2, 30)
    assert sim.metrics["feasible"], sim.violations
    limit = 0.9 * exp.cell.i_max_A
    assert sim.metrics["eol_peak_cell_current_A"] == pytest.approx(limit, rel=1e-5)
    assert sim.metrics["peak_cell_current_A"] <= limit
    assert sim.metrics["eol_soc_end_cruise"] >= exp.soc_limit
