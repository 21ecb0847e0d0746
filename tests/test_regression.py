"""Regression tier: hlevo's own reproduced figures, pinned so that a change that moves them
is noticed.

The forward model and the gradient method are deterministic: their numbers are pinned to
rounding (the gradient method's for the IPOPT and MUMPS that the casadi wheel ships). The
explorer's depend on the seed: they are pinned by bands that hold the spread
measured over seeds 1-4 with the default budget (quoted with each band), so that a change
of seed passes and a change of the model or of the search that moves the front does not.
If a deliberate model change moves these numbers, update them together with the README's
reproduction tables.
"""

import numpy as np
import pytest
from conftest import EXPERIMENTS, constant_profiles

import hlevo
from hlevo.cli import main
from hlevo.model.spaces import constant_per_zone
from hlevo.references.gradient import WeightedSumNLP
from hlevo.search.dominance import pick_designs, weighted_sum_picks

pytestmark = pytest.mark.regression

#: One fixed design per route (constant accelerations per zone in g, Np) and its metrics.
FIXED = {
    "geneva_zurich": ((0.2, 0.05, 0.001), 20, {
        "mass_kg": 9580.822484210526, "accel_norm": 15.593889106955032,
        "peak_speed_m_s": 209.17122172994723, "peak_traction_power_W": 2681975.6045425334,
        "peak_cell_current_A": 113.35322274474716, "soc_end_cruise": 0.20969283302385575,
        "soc_final": 0.261167534252752, "travel_time_avg_s": 1167.4571574705938,
        "travel_time_s": 1264.5689578236288, "energy_Wh_per_pax_km": 19.51893669116948}),
    "route_500km": ((0.2, 0.05, 0.001), 30, {
        "mass_kg": 10371.23372631579, "accel_norm": 15.602341631756053,
        "peak_speed_m_s": 221.64945296570826, "peak_traction_power_W": 2899196.5067704236,
        "peak_cell_current_A": 76.82626635832438, "soc_end_cruise": 0.08158291987995722,
        "soc_final": 0.1299584601923674, "travel_time_avg_s": 2428.243443680226,
        "travel_time_s": 2525.794156176401, "energy_Wh_per_pax_km": 15.738956936593341}),
    "route_1000km": ((0.2, 0.05, 0.0005), 50, {
        "mass_kg": 11952.056210526316, "accel_norm": 15.595694136478258,
        "peak_speed_m_s": 222.66508482471434, "peak_traction_power_W": 3333638.311226204,
        "peak_cell_current_A": 50.82489379155457, "soc_end_cruise": 0.06943027795896384,
        "soc_final": 0.11685208855678542, "travel_time_avg_s": 4782.2334247522485,
        "travel_time_s": 4882.6649664831375, "energy_Wh_per_pax_km": 13.427863544396336}),
}


@pytest.mark.parametrize("name", FIXED)
def test_fixed_design_metrics(experiments, name):
    accel_g, n_parallel, expected = FIXED[name]
    exp = experiments[name]
    sim = hlevo.simulate(exp, constant_per_zone(exp.route, accel_g), n_parallel)
    for key, value in expected.items():
        assert sim.metrics[key] == pytest.approx(value, rel=1e-9), key


def smallest_constant_profile_pack(exp):
    """Smallest Np that flies some constant-per-zone profile of the 12 x 8 x 3 grid.

    With the accelerations fixed the kinematics do not depend on Np, and a larger pack only
    lowers the load per cell: feasibility is monotone in Np, so a bisection per profile finds
    each profile's smallest pack."""
    A = constant_profiles(exp)
    hi = np.full(len(A), exp.pack.n_parallel_max)
    A = A[hlevo.evaluate(exp, A, hi).metrics["feasible"]]  # profiles that some pack flies
    lo, hi = np.zeros(len(A), int), hi[:len(A)]  # lo infeasible (or 0), hi feasible
    while np.any(hi - lo > 1):
        mid = (lo + hi) // 2
        ok = hlevo.evaluate(exp, A, np.maximum(mid, 1)).metrics["feasible"]
        hi, lo = np.where(ok, mid, hi), np.where(ok, lo, mid)
    return int(hi.min())


#: Smallest pack (Np) that flies a constant-per-zone profile, per route.
SMALLEST = {"geneva_zurich": 17, "route_500km": 27, "route_1000km": 43}


@pytest.mark.parametrize("name", SMALLEST)
def test_smallest_pack_with_constant_accelerations(experiments, name):
    assert smallest_constant_profile_pack(experiments[name]) == SMALLEST[name]


def test_weighted_sum_designs_of_geneva_zurich(gz):
    """The gradient method's w = 100 design (a small pack at the time limit) and its w = 1e4
    design (the relaxed Np at its bound), from one start each."""
    nlp = WeightedSumNLP(gz)
    small = nlp.solve(100.0, 0.6, 2000.0)
    assert small.success
    assert small.n_parallel_continuous == pytest.approx(16.6334, rel=1e-4)
    assert small.objective == pytest.approx(4055.09, rel=1e-4)
    sim = hlevo.simulate(gz, small.accel_m_s2, 17)
    assert sim.metrics["feasible"]
    assert sim.metrics["accel_norm"] == pytest.approx(18.997, rel=1e-3)
    assert sim.metrics["energy_Wh_per_pax_km"] == pytest.approx(17.880, rel=1e-3)
    large = nlp.solve(1e4, 0.2, 8000.0)
    assert large.success
    assert large.n_parallel_continuous == pytest.approx(gz.pack.n_parallel_max, rel=1e-6)


#: Hypervolume of the default run's front (population 300 x 400 generations): a band 1 %
#: beyond the range measured over seeds 1-4 (quoted).
HYPERVOLUME = {
    "geneva_zurich": (0.3129, 0.3194),  # seeds 1-4: 0.3161 - 0.3162
    "route_500km": (0.3571, 0.3650),    # seeds 1-4: 0.3607 - 0.3614
    "route_1000km": (0.3466, 0.3544),   # seeds 1-4: 0.3501 - 0.3509
}
#: The epsilon-constraint references: the best ||a||_2 [m/s^2] at each Np (``hlevo baseline
#: experiments/NAME.yaml --method epsilon --start-from runs/NAME``, quoted in docs/results.md).
#: The default runs reach 99.7 % of them or more at every Np where they have a design; pinned
#: at 99 %. (NSGA-II alone stopped one and two Np above the references' smallest packs, 25 on
#: 500 km and 40 on 1000 km; the edge stage reaches them: SMALL_END.)
EPSILON = {
    "geneva_zurich": {17: 19.63, 18: 20.77, 20: 22.69, 30: 30.63, 40: 36.76, 50: 41.85,
                      60: 46.01, 70: 47.73, 80: 49.20, 90: 50.41, 100: 51.44, 110: 52.29,
                      120: 53.10},
    "route_500km": {26: 21.56, 28: 23.18, 30: 24.72, 40: 30.92, 50: 36.00, 60: 40.21,
                    70: 43.85, 80: 47.03, 90: 49.87, 100: 51.44, 120: 53.08, 140: 54.35,
                    160: 55.31, 180: 56.12, 200: 56.75},
    "route_1000km": {43: 23.75, 50: 27.32, 60: 31.98, 80: 38.96, 100: 44.37, 120: 48.83,
                     140: 52.63, 160: 55.30, 180: 56.11, 200: 56.74, 220: 57.27, 240: 57.74,
                     250: 57.95},
}


#: The small-pack end, where O1 and O2 choose: the smallest feasible Np that any method finds,
#: and per Np there the best ||a||_2 of the epsilon-constraint reference started from the
#: best of seeds 1-8 (``hlevo baseline ... --method epsilon --np N,N+1 --start-from``;
#: docs/results.md#the-small-pack-end-the-edge-stage) with the share of it that every one of
#: seeds 1-8 reaching that Np flies there (measured, quoted), rounded down. The default
#: run's smallest Np must be one of them, with that share.
SMALL_END = {
    "geneva_zurich": {17: (19.72, 0.999)},  # seeds 1-8: Np 17, 99.997-100.001 %
    "route_500km": {25: (20.78, 0.995)},    # seeds 1-8: Np 25, 99.54-100.00 % (seed 4 lowest)
    "route_1000km": {40: (15.13, 0.999)},   # seeds 1-8: Np 40, 100.02 %
}


@pytest.mark.slow
@pytest.mark.parametrize("name", HYPERVOLUME)
def test_main_job_front(name, tmp_path):
    """``hlevo run experiments/NAME.yaml`` with its default budget and seed: the front spans
    the packs from near the smallest that constant profiles fly to near the bound.
    Measured over seeds 1-4: smallest Np 17 / 25-26 / 41-42, largest 119-120 / 197-200 /
    249-250 (bounds 120 / 200 / 250)."""
    assert main(["run", str(EXPERIMENTS[name]), "--out", str(tmp_path), "--quiet",
                 "--no-report"]) == 0
    run = hlevo.load_run(tmp_path)
    exp, front = run.experiment, run.front
    lo, hi = HYPERVOLUME[name]
    assert lo <= exp.objectives.hypervolume(front[exp.objectives.columns].to_numpy()) <= hi
    assert front.n_parallel.min() <= 1.25 * SMALLEST[name]
    assert front.n_parallel.max() >= 0.8 * exp.pack.n_parallel_max
    for i in range(0, len(front), 9):
        assert run.simulate(i).metrics["feasible"]
    for n, best in EPSILON.get(name, {}).items():  # at the reference at every Np
        assert front.accel_norm[front.n_parallel <= n].max() >= 0.99 * best, n
    n = int(front.n_parallel.min())  # the small end: the edge stage's
    assert n in SMALL_END[name]
    reference, share = SMALL_END[name][n]
    assert front.accel_norm[front.n_parallel == n].max() >= share * reference
    # the paper's dominant design: O1's pick and the w = 100 pick are small packs flying
    # close to the time limit (seeds 1-4: T_avg >= 0.97 T_max)
    o1 = front.loc[{p.name: p.row for p in pick_designs(front)}["O1"]]
    w100 = weighted_sum_picks(front, [100.0]).iloc[0]
    for design in (o1, w100):
        assert design.n_parallel <= 1.5 * SMALLEST[name]
        assert design.travel_time_avg_s >= 0.95 * exp.route.t_max_s
