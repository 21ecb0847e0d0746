"""Public forward model: validated wrappers around the Numba kernel.

* :func:`evaluate` - a population of designs -> metrics and violations (one kernel call);
* :func:`simulate` - one design -> :class:`Simulation` with metrics, violations and the
  per-step profile along the whole route.

A design is one acceleration per propelled step [m/s^2] and the pack size (Np, and
optionally Ns; by default Ns comes from the pack voltage target).

The kernel's inputs are its records (:mod:`hlevo.model.kernel`), built here: the
experiment's :class:`~hlevo.model.kernel.Params` once per experiment (:func:`kernel_params`),
the designs, the steps' bounds and the arrays to fill at each call.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..problem.config import Experiment
from ..problem.quantities import CELL_STATE
from ..problem.schema import UserError
from . import day, kernel, life

__all__ = ["DAY_METRICS", "METRICS", "NEVER_ARRIVES_S", "PHASES", "DaySeries", "Evaluation",
           "Simulation", "blend_linearised", "blend_shares", "current_limited_accel",
           "day_metrics", "day_series", "evaluate", "evaluate_arcs", "evaluate_shares",
           "kernel_params", "kernel_threads", "simulate", "single_threaded"]

#: Travel time [s] reported for a capsule that never reaches the end of the route.
NEVER_ARRIVES_S = 1e12

#: Metric names of :func:`evaluate` and :attr:`Simulation.metrics`, in order.
METRICS = ("n_series", "n_parallel", "n_cells", "mass_kg", "bess_mass_kg", "ps_mass_kg",
           "accel_norm", "peak_speed_m_s", "peak_accel_m_s2", "peak_traction_power_W",
           "peak_thrust_N", "peak_cell_current_A", "min_cell_voltage_V", "soc_end_cruise",
           "soc_final", "travel_time_avg_s", "travel_time_s", "energy_Wh_per_pax_km",
           "O1_MW_per_min", "O2_Wh_per_km_pax_min", "peak_cell_temperature_C",
           *(f"eol_{m}" for m in ("peak_cell_current_A", "min_cell_voltage_V",
                                  "soc_end_cruise", "peak_cell_temperature_C")),
           "feasible")
#: Metrics :func:`evaluate` adds with a timetable (docs/model.md, The day), NaN for a
#: design not flown for the day (infeasible on its first trip): the new cell's day (lowest
#: SoC, peak temperature [degC] and current [A], lowest cell voltage [V]), the most
#: minutes a turnaround needs to reach SoC_max, the grid's energy a day [kWh], and the
#: life's end (capacity and resistance factors, the years to the first failed day: inf if
#: the day at the life's end is flown, NaN for a design that fails it, whose year
#: :func:`day_series` finds, 0 with NaN factors for one whose new cell fails its day;
#: 1, 1, inf without ``life``).
DAY_METRICS = ("day_soc_min", "day_t_peak_C", "day_i_peak_A", "day_v_min_V",
               "charge_min_needed", "grid_kWh_per_day", "eol_capacity_fraction",
               "eol_resistance_factor", "years_to_failure")


_ACCEL_TOL_M_S2 = 1e-9  # accelerations this far outside a zone's bounds are rounding


def kernel_params(experiment: Experiment) -> kernel.Params:
    """The kernel's parameters of an experiment, in SI units: computed once for each
    experiment (an experiment does not change), which the edge stage's thousands of lone
    evaluations each ask for."""
    key = id(experiment)
    ref, params = _PARAMS.get(key, (None, None))
    if ref is None or ref() is not experiment:
        params = _kernel_params(experiment)
        _PARAMS[key] = (weakref.ref(experiment, lambda _: _PARAMS.pop(key, None)), params)
    return params


#: kernel_params of each experiment alive, by its id.
_PARAMS: dict[int, tuple[weakref.ref, kernel.Params]] = {}


def _kernel_params(experiment: Experiment) -> kernel.Params:
    route, cell, capsule = experiment.route, experiment.cell, experiment.capsule
    prop = experiment.propulsion
    soc, ocv = np.array(cell.ocv_soc), np.array(cell.ocv_volts)  # (writeable: the kernel's type)
    return kernel.Params(**(dict(
        n_steps=route.n_steps,
        dx_m=route.dx_m,
        v_max_m_s=route.v_max_m_s,
        v_mean_min_m_s=route.length_m / route.t_max_s,
        half_rho_s_cd_kg_m=0.5 * route.tube_air_density_kg_m3 * capsule.frontal_area_m2
        * capsule.drag_coefficient,
        efficiency=experiment.propulsion.efficiency,
        r_cell_ohm=experiment.r_series_ohm,
        i_max_A=cell.i_max_A,
        i_charge_max_A=cell.i_charge_max_A,
        capacity_As=cell.capacity_As,
        soc_start=cell.soc_max,
        soc_min=cell.soc_min,
        ocv_soc=soc,
        ocv_V=ocv,
        ocv_slope=np.diff(ocv) / np.diff(soc),
        time_limit=kernel.TRIP if route.time_limit == "trip" else 0,
        p_traction_max_W=np.inf if prop.max_traction_power_W is None else prop.max_traction_power_W,
        thrust_max_N=np.inf if prop.max_thrust_N is None else prop.max_thrust_N,
        v_cutoff_V=cell.v_cutoff_V,
        v_charge_max_V=cell.v_max_V,
    ) | _service_params(experiment)))


def _service_params(experiment: Experiment) -> dict:
    """The kernel's parameters of the cell temperature, the end-of-life cell and the
    designer's margins (docs/model.md, Sized for service); neutral where the experiment
    sets none of them."""
    cell, thermal, ageing = experiment.cell, experiment.thermal, experiment.ageing
    margins = experiment.margins
    out = {"heat_capacity_J_K": 0.0, "g_th_W_K": 0.0, "t_coolant_C": 0.0, "t_start_C": 0.0,
           "t_max_C": np.inf, "n_scenarios": 1, "eol_r_cell_ohm": experiment.r_series_ohm,
           "eol_capacity_As": cell.capacity_As, **_rc_params(experiment.rc, 1.0)}
    if thermal is not None:
        out |= {"heat_capacity_J_K": cell.mass_kg * cell.specific_heat_J_kgK,
                "g_th_W_K": 0.0 if thermal.r_th_K_W is None else 1.0 / thermal.r_th_K_W,
                "t_coolant_C": thermal.t_coolant_C, "t_start_C": thermal.t_start_C,
                "t_max_C": cell.t_max_C}
    if ageing is not None:
        out |= {"n_scenarios": 2,
                "eol_r_cell_ohm": experiment.r_series_ohm * ageing.resistance_factor,
                "eol_capacity_As": cell.capacity_As * ageing.capacity_fraction,
                **_rc_params(experiment.rc, ageing.resistance_factor)}
    if margins is not None:
        out |= {"i_max_A": experiment.current_limit_A, "soc_min": experiment.soc_limit}
    return out


def _rc_params(rc, eol_factor: float) -> dict:
    """The kernel's RC pairs of a Thevenin cell ``rc`` (None: the paper's cell, no pairs):
    the new cell's resistances, the end-of-life cell's ``eol_factor`` times them, and the
    time constants."""
    r = np.zeros((2, kernel.RC_MAX))
    tau = np.ones(kernel.RC_MAX)
    n = 0 if rc is None else len(rc.r_ohm)
    if n:
        r[0, :n], tau[:n] = rc.r_ohm, rc.tau_s
        r[1, :n] = r[0, :n] * eol_factor
    return {"n_rc": n, "rc_r_ohm": r, "rc_tau_s": tau}


@dataclass(frozen=True)
class Evaluation:
    """Results for a population: each value is an array with one entry per design."""

    metrics: dict[str, np.ndarray]
    violations: dict[str, np.ndarray]

    def frame(self) -> pd.DataFrame:
        """Metrics and violations (prefixed ``violation_``) as one DataFrame."""
        return pd.DataFrame({**self.metrics,
                             **{f"violation_{k}": v for k, v in self.violations.items()}})


@dataclass(frozen=True)
class Simulation:
    """One design's trip: scalar metrics, violation amounts and the per-step profile
    (``profile``: row 0 the capsule at rest at the station, then the end of each step)."""

    metrics: dict
    violations: dict
    profile: pd.DataFrame


def _as_int_array(values, name, n):
    arr = np.broadcast_to(np.asarray(values), (n,))
    if arr.dtype.kind == "f" and np.all(np.isfinite(arr)) and np.all(arr == np.round(arr)):
        arr = arr.astype(np.int64)
    if arr.dtype.kind not in "iu":
        raise UserError(f"{name} must be whole numbers of cells, got {values!r}")
    if np.any(arr < 1):
        raise UserError(f"{name} must be at least 1, got {arr.min()}")
    return np.ascontiguousarray(arr, dtype=np.int64)


def _check_accel(experiment: Experiment, accel: np.ndarray) -> None:
    route = experiment.route
    if accel.ndim != 2 or accel.shape[1] != route.n_propelled:
        raise UserError(f"expected {route.n_propelled} accelerations per design (one per "
                         f"propelled step of {route.name}), got shape {accel.shape}")
    if not np.all(np.isfinite(accel)):
        raise UserError("accelerations must be finite numbers")
    lo, hi = route.accel_bounds_m_s2()
    bad = (accel < lo - _ACCEL_TOL_M_S2) | (accel > hi + _ACCEL_TOL_M_S2)
    if bad.any():
        d, j = np.argwhere(bad)[0]
        zone = next(z for z, s in zip(route.propelled_zones, route.zone_slices())
                    if s.start <= j < s.stop)
        g = route.gravity_m_s2
        raise UserError(f"acceleration {accel[d, j]:.6g} m/s^2 ({accel[d, j] / g:.6g} g) at "
                         f"step {j} is outside zone {zone.name}'s bounds [{lo[j] / g:.6g}, "
                         f"{hi[j] / g:.6g}] g")


def _metrics(experiment: Experiment, raw: np.ndarray, n_series, n_parallel) -> dict:
    """Derived metrics, vectorised over designs, from the kernel's raw results
    (designs, scenarios, RAW): the new cell's, and the end-of-life cell's state."""
    r = {name: raw[:, 0, i] for i, name in enumerate(kernel.RAW)}
    route, capsule = experiment.route, experiment.capsule
    n_cells = n_series * n_parallel
    mass, bess, ps = experiment.masses_kg(n_cells)
    arrived = r["arrived"] > 0
    safe_sum = np.where(arrived, r["sum_speed"], 1.0)
    t_avg = np.where(arrived, route.length_m**2 / (route.dx_m * safe_sum), NEVER_ARRIVES_S)
    e_pkm = ((r["energy_out"] - r["energy_in"]) / 3600.0 / capsule.charging_efficiency
             / (capsule.passengers * route.length_km))
    t_min = t_avg / 60.0
    return {
        "n_series": n_series, "n_parallel": n_parallel, "n_cells": n_cells,
        "mass_kg": mass, "bess_mass_kg": bess, "ps_mass_kg": ps,
        "accel_norm": r["accel_norm"], "peak_speed_m_s": r["peak_speed"],
        "peak_accel_m_s2": r["peak_accel"], "peak_traction_power_W": r["peak_power"],
        "peak_thrust_N": r["peak_thrust"], "peak_cell_current_A": r["peak_current"],
        "min_cell_voltage_V": r["min_voltage"], "soc_end_cruise": r["soc_end_cruise"],
        "soc_final": r["soc_final"], "travel_time_avg_s": t_avg,
        "travel_time_s": np.where(arrived, r["time"], NEVER_ARRIVES_S),
        "energy_Wh_per_pax_km": e_pkm,
        "O1_MW_per_min": r["peak_power"] / 1e6 / t_min,
        "O2_Wh_per_km_pax_min": e_pkm / t_min,
        "peak_cell_temperature_C": r["peak_temperature"],
    } | _eol_metrics(raw)


def _eol_metrics(raw: np.ndarray) -> dict:
    """The end-of-life cell's state (:data:`CELL_STATE`), NaN without that scenario."""
    names = {"peak_cell_current_A": "peak_current", "min_cell_voltage_V": "min_voltage",
             "soc_end_cruise": "soc_end_cruise", "peak_cell_temperature_C": "peak_temperature"}
    if raw.shape[1] < 2:
        return {f"eol_{m}": np.full(raw.shape[0], np.nan) for m in CELL_STATE}
    return {f"eol_{m}": raw[:, 1, kernel.RAW.index(names[m])] for m in CELL_STATE}


def _prepare(experiment: Experiment, accel_m_s2, n_parallel, n_series):
    """Validated, contiguous kernel inputs: accel, Ns, Np, n_cells and capsule mass."""
    accel = np.ascontiguousarray(np.atleast_2d(np.asarray(accel_m_s2, dtype=float)))
    _check_accel(experiment, accel)
    return (accel, *_pack(experiment, accel.shape[0], n_parallel, n_series))


def _pack(experiment: Experiment, n: int, n_parallel, n_series):
    """Ns, Np (validated whole numbers), n_cells and capsule mass of ``n`` designs."""
    n_parallel = _as_int_array(n_parallel, "n_parallel", n)
    ns = experiment.n_series if n_series is None else n_series
    n_series = _as_int_array(ns, "n_series", n)
    n_cells = n_series * n_parallel
    return n_series, n_parallel, n_cells.astype(float), experiment.capsule_mass_kg(n_cells)


def _finish(experiment, raw, viol, n_series, n_parallel) -> Evaluation:
    """Metrics and violations: each violation the larger of the cell's scenarios."""
    metrics = _metrics(experiment, raw, n_series, n_parallel)
    worst = viol[:, 0] if viol.shape[1] == 1 else viol.max(axis=1)
    metrics["feasible"] = np.all(worst == 0.0, axis=1)
    violations = {name: worst[:, i] for i, name in enumerate(kernel.VIOLATIONS)}
    violations["capacity"] = np.zeros(len(worst))  # (the life's: :func:`_with_day`)
    return Evaluation(metrics, violations)


def evaluate(experiment: Experiment, accel_m_s2, n_parallel, n_series=None,
             screen: bool = True) -> Evaluation:
    """Evaluate a population of designs with one parallel kernel call.

    Parameters
    ----------
    experiment : the loaded experiment (route, capsule, cell, propulsion, pack).
    accel_m_s2 : (designs, propelled steps) accelerations [m/s^2], inside each zone's bounds.
    n_parallel : (designs,) cells in parallel, whole numbers >= 1.
    n_series : (designs,) cells in series; default ``experiment.n_series``.
    screen : False: with a timetable, every design is flown for the day, not only those
        feasible on their first trip.
    """
    accel, *pack = _prepare(experiment, accel_m_s2, n_parallel, n_series)
    return _batch(experiment, accel, *pack, accel, kernel.ACCEL, screen)


def evaluate_shares(experiment: Experiment, share, n_parallel, n_series=None,
                    blend: bool = False, screen: bool = True) -> Evaluation:
    """The designs of current shares (:func:`current_limited_accel`) decoded and evaluated
    in one kernel pass: the same :class:`Evaluation` as ``evaluate`` of their
    accelerations gives. ``screen`` False: with a timetable, every design is flown for
    the day, not only those feasible on their first trip (a gradient method's margins)."""
    return _decode(experiment, share, n_parallel, n_series, blend, keep=False, screen=screen)[1]


def evaluate_arcs(experiment: Experiment, arcs, n_parallel, n_series=None) -> Evaluation:
    """The designs of current-limited arcs decoded and evaluated in one kernel pass: the
    same :class:`Evaluation` as :func:`evaluate_shares` of their shares gives.

    Parameters
    ----------
    arcs : (designs, 3 x arcs): per arc its first propelled step and the step after its last
        (whole numbers from 0 to the route's propelled steps; none where the second is not
        above the first), then its share of I_max in [0, 1]. Where arcs overlap, the larger
        share; off every arc, 0 (:meth:`hlevo.model.spaces.ArcSpace.arc_steps`).
    n_parallel, n_series : pack size of each design (as for :func:`evaluate`).
    """
    arcs = np.ascontiguousarray(np.atleast_2d(np.asarray(arcs, dtype=float)))
    n_prop = experiment.route.n_propelled
    if arcs.ndim != 2 or arcs.shape[1] % 3:
        raise UserError(f"expected arcs of three numbers each (first step, the step after "
                         f"the last, share), got shape {arcs.shape}")
    steps, share = np.hstack([arcs[:, 0::3], arcs[:, 1::3]]), arcs[:, 2::3]
    if not np.all((steps >= 0) & (steps <= n_prop) & (steps == np.round(steps))):
        raise UserError(f"an arc's steps must be whole numbers from 0 to {n_prop} (the "
                         f"propelled steps of {experiment.route.name})")
    _check_unit(share)
    return _batch(experiment, np.empty((len(arcs), 0)),
                  *_pack(experiment, len(arcs), n_parallel, n_series), arcs, kernel.ARCS)


def _decode(experiment, share, n_parallel, n_series, blend, keep, screen=True
            ) -> tuple[np.ndarray, Evaluation]:
    """The accelerations (with ``keep``; else an empty array: a population's would be a
    large array written and freed every generation) and the evaluation of current shares."""
    share = _check_shares(experiment, share)
    accel = np.empty((len(share), share.shape[1] if keep else 0))
    result = _batch(experiment, accel, *_pack(experiment, len(share), n_parallel, n_series),
                    share, kernel.BLEND if blend else kernel.SHARE, screen)
    return accel, result


def _batch(experiment, accel, n_series, n_parallel, n_cells, mass, share, mode, screen=True
           ) -> Evaluation:
    """:func:`hlevo.model.kernel.batch` of validated inputs, decoding ``share`` by ``mode``;
    with a timetable, then the day of each design feasible on its trip, or with ``screen``
    False of each (:func:`_with_day`)."""
    params, table = kernel_params(experiment), day_params(experiment)
    if table is not None and accel.shape[1] == 0:  # the day flies the decoded accelerations
        accel = np.empty((len(n_cells), experiment.route.n_propelled))
    raw = np.empty((len(n_cells), params.n_scenarios, len(kernel.RAW)))
    viol = np.empty((len(n_cells), params.n_scenarios, len(kernel.VIOLATIONS)))
    kernel.batch(params, kernel.Designs(accel, n_cells, mass, share),
                 _bounds(experiment, _decode_v_cutoff(experiment, params)), mode, raw, viol)
    result = _finish(experiment, raw, viol, n_series, n_parallel)
    if table is None:
        return result
    fly = result.metrics["feasible"] if screen else np.ones(len(n_cells), dtype=bool)
    return _with_day(experiment, params, table, accel, n_cells, mass, result, fly)


def day_params(experiment: Experiment) -> day.Day | None:
    """The day's parameters of an experiment's timetable and life (None: no timetable)."""
    table, thermal = experiment.timetable, experiment.thermal
    if table is None:
        return None
    r_station = thermal.station_r_th_K_W
    return day.Day(
        trips=table.trips_per_day, turnaround_s=table.turnaround_s,
        station_dt_s=table.station_dt_s, first_departure_s=table.first_departure_h * 3600.0,
        charger_W=table.charger_efficiency * table.charger_power_W,
        charger_efficiency=table.charger_efficiency, soc_night=experiment.soc_overnight,
        t_charge_max_C=experiment.t_charge_max_C,
        i_cutoff_A=table.cv_cutoff_C * experiment.cell.capacity_As / 3600.0,
        g_station_W_K=0.0 if r_station is None else 1.0 / r_station,
        cooling_cop=table.cooling_cop or 0.0,
        life_years=0.0 if experiment.life is None else experiment.life.years,
        life_model=life.MODELS.index(experiment.life_model) if experiment.life else 0,
        q_min=(experiment.life.min_capacity_fraction or 0.0) if experiment.life else 0.0,
        failure_year=False, replay=True)


@dataclass(frozen=True)
class DaySeries:
    """One design's day (:func:`day_series`): its DAY values (``metrics``: the new cell's;
    ``aged``: at the life's end or its first failure), the 24-hour series from midnight
    (``series``: SERIES columns, ``phase`` one of trip, station, overnight) and the life
    (``life``: years, capacity_fraction, resistance_factor; empty without one)."""

    metrics: dict
    aged: dict
    series: pd.DataFrame
    life: pd.DataFrame


#: The names of the day series' phases (hlevo.model.day's phase numbers).
PHASES = ("trip", "station", "overnight")


def day_series(experiment: Experiment, accel_m_s2, n_parallel: int,
               n_series: int | None = None) -> DaySeries:
    """One design's day of its experiment's timetable (docs/model.md, The day)."""
    params, table = kernel_params(experiment), day_params(experiment)
    if table is None:
        raise UserError(f"{experiment.name} has no timetable: add a timetable section for a day")
    accel, _, _, n_cells, mass = _prepare(experiment, accel_m_s2, n_parallel, n_series)
    out, aged = np.full(len(day.DAY), np.nan), np.full(len(day.DAY), np.nan)
    buffer, trajectory = np.empty((day.series_rows(params, table), 8)), np.empty((life.SAMPLES, 3))
    table = table._replace(failure_year=True)  # (one design: worth the search)
    rows = day.one(params, table, accel[0], mass[0], n_cells[0], out, aged, buffer, trajectory)
    series = pd.DataFrame(buffer[:rows], columns=day.SERIES)
    series["trip"] = series["trip"].astype(int)
    series["phase"] = np.array(PHASES)[series["phase"].astype(int)]
    trajectory = trajectory[np.isfinite(trajectory[:, 0])]
    return DaySeries(dict(zip(day.DAY, out.tolist())), dict(zip(day.DAY, aged.tolist())), series,
                     pd.DataFrame(trajectory, columns=["years", "capacity_fraction",
                                                       "resistance_factor"]))


def _day_rows(params, table, accel, n_cells, mass, fly) -> tuple[np.ndarray, ...]:
    """:func:`hlevo.model.day.batch`: the new and the aged cell's DAY rows of each design
    (NaN where ``fly`` is False)."""
    out = np.full((len(n_cells), len(day.DAY)), np.nan)
    aged = np.full_like(out, np.nan)
    day.batch(params, table, accel, mass, n_cells, fly.astype(np.uint8), out, aged,
              day.series_rows(params, table))
    return out, aged


def _with_day(experiment, params, table, accel, n_cells, mass, result, fly) -> Evaluation:
    """The trip's evaluation with the day's of the designs ``fly`` (trip 1 as a screen: a
    design that fails its first trip, which starts from the best state, fails its day, and
    need not be flown; the others' day metrics are NaN): each violation
    the larger of the trip's, the day's and the aged cell's day's, the SoC's including the
    SoC the night leaves missing, and the capacity the life's end has below
    ``life.min_capacity_fraction``; DAY_METRICS, and with a life the eol_ cell state."""
    out, aged = _day_rows(params, table, accel, n_cells, mass, fly)
    d = {name: np.fmax(out[:, i], aged[:, i]) for i, name in enumerate(day.DAY)}
    low = {name: np.fmin(out[:, i], aged[:, i]) for i, name in enumerate(day.DAY)}
    amounts = {"current": d["i_peak_A"] - params.i_max_A, "power": d["radicand"],
               "soc": np.fmax(params.soc_min - low["soc_min"], d["night_short_soc"]),
               "voltage": params.v_cutoff_V - low["v_min_V"],
               "temperature": d["t_peak_C"] - params.t_max_C,
               "capacity": table.q_min - aged[:, day.DAY.index("q_eol")]}
    violations = dict(result.violations)
    for name, amount in amounts.items():
        violations[name] = np.where(fly, np.fmax(violations[name], np.maximum(amount, 0.0)),
                                    violations[name])
    metrics = dict(result.metrics)
    metrics["feasible"] = np.all([v == 0.0 for v in violations.values()], axis=0)
    named = day_metrics(dict(zip(day.DAY, out.T)), dict(zip(day.DAY, aged.T)))
    if experiment.life is None and experiment.ageing is None:  # (no aged cell's day)
        named = {k: v for k, v in named.items() if k in DAY_METRICS}
    return Evaluation(metrics | named, violations)


def day_metrics(new: dict, aged: dict) -> dict:
    """The front's names of a day's values: DAY_METRICS and the aged cell's ``eol_`` state,
    from the new and the aged cell's DAY values (numbers or arrays, keyed by DAY)."""
    return {"day_soc_min": new["soc_min"], "day_t_peak_C": new["t_peak_C"],
            "day_i_peak_A": new["i_peak_A"], "day_v_min_V": new["v_min_V"],
            "charge_min_needed": new["charge_needed_s"] / 60,
            "grid_kWh_per_day": new["grid_J"] / 3.6e6,
            "eol_capacity_fraction": aged["q_eol"], "eol_resistance_factor": aged["r_eol"],
            "years_to_failure": aged["years_to_failure"],
            "eol_peak_cell_current_A": aged["i_peak_A"], "eol_min_cell_voltage_V": aged["v_min_V"],
            "eol_soc_end_cruise": aged["soc_min"], "eol_peak_cell_temperature_C": aged["t_peak_C"]}


def _bounds(experiment: Experiment, v_cutoff_V: float) -> kernel.Bounds:
    """The kernel's :class:`hlevo.model.kernel.Bounds`: the route's propelled steps' bounds on
    the acceleration [m/s^2], and the cut-off voltage [V] that decoding keeps."""
    return kernel.Bounds(*experiment.route.accel_bounds_m_s2(), v_cutoff_V)


def kernel_threads() -> int:
    """The threads this process's kernels run on (``NUMBA_NUM_THREADS`` at most)."""
    return kernel.threads()


def single_threaded() -> None:
    """Run this process's kernels on the calling thread alone: for a worker process, one
    of several sharing the cores. The designs and gradients are the same bits."""
    kernel.set_threads(1)


def blend_linearised(experiment: Experiment, genes, knots, n_parallel, step: float,
                     down=None, n_series=None) -> dict[str, np.ndarray]:
    """One design of BLEND shares (:func:`evaluate_shares`), its metrics linearised in its
    genes by forward mode (:func:`hlevo.model.kernel.blend_tangents`): one kernel pass, not
    one a gene.

    Parameters
    ----------
    genes : (genes,) the design's genes, clipped to [0, 1].
    knots : ``(left, right, weight)``, one entry per propelled step: step j's share is
        ``genes[left[j]] (1 - weight[j]) + genes[right[j]] weight[j]``, clipped to [0, 1]
        (:class:`hlevo.model.spaces.BlendSpace`).
    n_parallel, n_series : the pack size.
    step : the genes' step of the difference below.
    down : (genes,) booleans, the genes differentiated from below (default: those at 1):
        where a result is the largest (or smallest) of several steps that tie with it (as
        where the decoded current is at its limit), its derivative by a gene is the
        largest of theirs (the smallest for the minimum cell voltage) from above, as a
        forward difference sees it, and the other one from below.

    Returns the metrics (as :func:`evaluate` gives them, but ``feasible``) of 2 x genes
    designs: in row ``g`` the kernel's raw results moved by ``+step`` times their
    derivative by gene ``g``, in row ``genes + g`` by ``-step``. The difference of the two
    halves over ``2 step`` is every metric's derivative by every gene: exact in the
    kernel, a central difference in the metrics' own algebra (ratios and sums of the
    results: error O(step^2), and rounding O(1e-16 / step)).
    """
    u = np.clip(np.asarray(genes, dtype=float), 0.0, 1.0)
    left, right, weight = (np.ascontiguousarray(k, dtype=t)
                           for k, t in zip(knots, (np.int64, np.int64, float)))
    n_prop = experiment.route.n_propelled
    if u.ndim != 1 or not np.all(np.isfinite(u)):
        raise UserError(f"genes must be one finite vector, got shape {u.shape}")
    if any(len(k) != n_prop for k in (left, right, weight)) or len(u) == 0 or (
            min(left.min(), right.min()) < 0 or max(left.max(), right.max()) >= len(u)):
        raise UserError(f"knots must give each of {experiment.route.name}'s {n_prop} "
                         f"propelled steps two of the {len(u)} genes")
    n_series, n_parallel, n_cells, mass = _pack(experiment, 1, n_parallel, n_series)
    down = u >= 1.0 if down is None else np.asarray(down, dtype=bool)
    if down.shape != u.shape:
        raise UserError(f"down must give each of the {len(u)} genes a flag, got shape "
                         f"{down.shape}")
    if kernel_params(experiment).n_rc:
        moved = _blend_differences(experiment, u, down, (left, right, weight), step,
                                   n_cells[0], mass[0])
    else:
        raw, draw = _blend_tangents(experiment, u, np.ascontiguousarray(down),
                                    (left, right, weight), n_cells[0], mass[0])
        moved = np.concatenate([raw + step * draw, raw - step * draw])
    n = len(moved)
    return _metrics(experiment, moved, np.repeat(n_series, n), np.repeat(n_parallel, n))


def _blend_differences(experiment, u, down, knots, step, n_cells, mass) -> np.ndarray:
    """:func:`blend_linearised`'s rows for a Thevenin cell, whose RC pairs the forward mode
    does not carry: the raw results of the designs themselves, ``u + step e_g`` in row ``g``
    and ``u - step e_g`` in row ``genes + g`` (central differences, one kernel pass), a
    gene at a bound or ``down`` moved by ``2 step`` on one side and not on the other."""
    n_g = len(u)
    up, dn = np.minimum(u + step, 1.0), np.maximum(u - step, 0.0)
    one_sided = down | (u + step > 1.0)
    up, dn = np.where(one_sided, u, up), np.where(one_sided, u - 2 * step, dn)
    low = ~one_sided & (u - step < 0.0)
    up, dn = np.where(low, u + 2 * step, up), np.where(low, u, dn)
    genes = np.repeat(u[None, :], 2 * n_g, axis=0)
    genes[np.arange(n_g), np.arange(n_g)] = up
    genes[n_g + np.arange(n_g), np.arange(n_g)] = dn
    left, right, weight = knots
    share = np.clip(genes[:, left] * (1.0 - weight) + genes[:, right] * weight, 0.0, 1.0)
    params = kernel_params(experiment)
    raw = np.empty((2 * n_g, params.n_scenarios, len(kernel.RAW)))
    viol = np.empty((2 * n_g, params.n_scenarios, len(kernel.VIOLATIONS)))
    kernel.batch(params, kernel.Designs(np.empty((2 * n_g, 0)), np.full(2 * n_g, n_cells),
                                        np.full(2 * n_g, mass), np.ascontiguousarray(share)),
                 _bounds(experiment, _decode_v_cutoff(experiment, params)), kernel.BLEND,
                 raw, viol)
    return raw


def _blend_tangents(experiment, u, down, knots, n_cells, mass
                    ) -> tuple[np.ndarray, np.ndarray]:
    """The raw results (scenarios, RAW) of one design of BLEND shares of validated genes
    ``u`` and ``knots`` (contiguous, of the kernel's types), and their derivatives (genes,
    scenarios, RAW): the genes in a chunk a thread, each chunk one simulation
    (:func:`hlevo.model.kernel.blend_tangents`)."""
    params = kernel_params(experiment)
    n_scen, n_raw = params.n_scenarios, len(kernel.RAW)
    raw = np.zeros((n_scen, n_raw))
    draw = np.empty((len(u), n_scen, n_raw))
    blend = kernel.Blend(u, down, *knots, n_cells, mass)
    bounds = _bounds(experiment, _decode_v_cutoff(experiment, params))

    def chunk(genes: range):
        n = len(genes)
        out = raw if genes.start == 0 else np.zeros_like(raw)
        scratch = kernel.Tangents(
            np.zeros((n_scen, n_raw, n)), np.zeros((n_scen, n_raw, n)), np.zeros((10, n)),
            np.zeros((2, n_scen, n)), np.zeros((11, n_scen)), np.zeros(n_scen, np.int64))
        kernel.blend_tangents(params, blend, bounds, genes.start, out,
                              draw[genes.start:genes.stop], scratch)

    kernel.side_by_side(chunk, len(u))
    return raw, draw


def _decode_v_cutoff(experiment: Experiment, params: kernel.Params) -> float:
    """The cut-off voltage that decoding current shares keeps: an implied cut-off is no
    limit of its own, and leaving it out keeps the arcs of designs that already break
    SoC_min as they were."""
    return -np.inf if experiment.v_cutoff_implied else params.v_cutoff_V


def simulate(experiment: Experiment, accel_m_s2, n_parallel: int, n_series: int | None = None
             ) -> Simulation:
    """Simulate one design along the whole route, braking included.

    Parameters
    ----------
    experiment : the loaded experiment.
    accel_m_s2 : one acceleration [m/s^2] per propelled step (all steps before braking).
    n_parallel, n_series : pack size; ``n_series`` defaults to ``experiment.n_series``.

    Returns
    -------
    Simulation with ``metrics`` (see :data:`METRICS`), ``violations`` (see
    :data:`hlevo.model.kernel.VIOLATIONS` and the life's ``capacity``; all zero when feasible)
    and ``profile``: a first row at rest (position 0, time 0, speed 0, SoC_max), then one
    row per step (end-of-step values; truncated where a capsule stops).
    """
    if np.ndim(accel_m_s2) != 1:
        raise UserError(f"accel_m_s2 must be one design's 1-D array, got shape "
                         f"{np.shape(accel_m_s2)}")
    # metrics from the batch kernel, so that simulate and evaluate agree to the last bit
    # (two compiled specialisations of the step loop may round differently)
    result = evaluate(experiment, np.asarray(accel_m_s2, dtype=float)[None, :], [n_parallel],
                      None if n_series is None else [n_series])
    metrics = {k: v[0].item() for k, v in result.metrics.items()}
    violations = {k: v[0].item() for k, v in result.violations.items()}
    accel, _, _, n_cells, mass = _prepare(experiment, accel_m_s2, n_parallel, n_series)
    params = kernel_params(experiment)
    raw = np.empty((1, params.n_scenarios, len(kernel.RAW)))
    viol = np.empty((1, params.n_scenarios, len(kernel.VIOLATIONS)))
    trace = np.zeros((1, params.n_scenarios, len(kernel.TRACE), params.n_steps))
    kernel.simulate_block(params, kernel.Designs(accel, n_cells, mass, accel),
                          _bounds(experiment, 0.0), kernel.ACCEL,
                          kernel.Results(raw, viol, trace))
    steps = int(raw[0, 0, kernel.RAW.index("steps_done")])
    rest = _at_rest(experiment)
    profile = pd.DataFrame(np.vstack([rest, trace[0, 0, :, :steps].T]),
                           columns=list(kernel.TRACE))
    if params.n_scenarios > 1:  # the end-of-life cell's state beside the new cell's
        eol = pd.DataFrame(np.vstack([rest, trace[0, 1, :, :steps].T]),
                           columns=list(kernel.TRACE))
        for col in _CELL_TRACE:
            profile[f"eol_{col}"] = eol[col].to_numpy()
    return Simulation(metrics, violations, profile)


#: The profile's columns of the cell's state (``eol_<column>`` for the end-of-life cell).
_CELL_TRACE = ("cell_current_A", "cell_voltage_V", "soc", "cell_temperature_C")


def _at_rest(experiment: Experiment) -> np.ndarray:
    """The profile's first row: the capsule at rest at the station before its first step
    (position, time, speed, acceleration, power and current 0; SoC_max at its OCV)."""
    cell = experiment.cell
    rest = dict.fromkeys(kernel.TRACE, 0.0)
    rest.update(soc=cell.soc_max, cell_voltage_V=float(cell.ocv_at(cell.soc_max)),
                cell_temperature_C=np.nan if experiment.thermal is None
                else experiment.thermal.t_start_C)
    return np.array([list(rest.values())])


def current_limited_accel(experiment: Experiment, share, n_parallel, n_series=None,
                          blend: bool = False) -> np.ndarray:
    """Per-step accelerations [m/s^2] that hold the cell current at a share of I_max.

    Parameters
    ----------
    experiment : the loaded experiment.
    share : (designs, propelled steps) in [0, 1]: where positive, the step's acceleration is
      the largest within its zone's bounds whose cell current, from the state the step
      starts in, is at most ``share * I_max`` (a current-limited arc) and that meets the
      propulsion's ratings (``max_traction_power_MW``, ``max_thrust_kN``) and the cell's
      cut-off voltage (where that is not implied by SoC_min and I_max,
      :attr:`hlevo.problem.config.Experiment.v_cutoff_implied`); where 0, the zone's lower bound.
      The state is the worst cell's (the end-of-life one, when there is one): its current
      is the larger at every step, so the arcs hold their share of I_max for both cells.
    n_parallel, n_series : pack size of each design (as for :func:`evaluate`).
    blend : instead, each step's acceleration is ``share`` of the way from the zone's lower
      bound to the largest the same limits allow at I_max (the edge stage's profiles,
      :class:`hlevo.model.spaces.BlendSpace`): continuous in the shares, 0 the lower bound.

    The result is an ordinary design: :func:`evaluate` and :func:`simulate` take it as is.
    Decoding is a pass of the simulation itself (:func:`evaluate_shares`).
    """
    return _decode(experiment, share, n_parallel, n_series, blend, keep=True)[0]


def _check_shares(experiment: Experiment, share) -> np.ndarray:
    share = np.ascontiguousarray(np.atleast_2d(np.asarray(share, dtype=float)))
    route = experiment.route
    if share.ndim != 2 or share.shape[1] != route.n_propelled:
        raise UserError(f"expected {route.n_propelled} current shares per design (one per "
                         f"propelled step of {route.name}), got shape {share.shape}")
    _check_unit(share)
    return share


def _check_unit(share: np.ndarray) -> None:
    if not (share.min(initial=0) >= 0 and share.max(initial=0) <= 1):  # (NaN: False)
        raise UserError("current shares must lie in [0, 1]")


def blend_shares(experiment: Experiment, accel_m_s2, n_parallel, n_series=None) -> np.ndarray:
    """The shares (designs, propelled steps) in [0, 1] that give each design back through
    ``current_limited_accel(..., blend=True)``: each step's acceleration as a share of the
    way from the zone's lower bound to the largest the limits allow, at the state the
    design reaches. Accelerations above that largest are taken at it (share 1)."""
    accel = np.array(np.atleast_2d(np.asarray(accel_m_s2, dtype=float)))
    _check_accel(experiment, accel)
    share = np.zeros_like(accel)
    _batch(experiment, accel, *_pack(experiment, len(accel), n_parallel, n_series), share,
           kernel.FRACTIONS)
    return np.clip(share, 0.0, 1.0)
