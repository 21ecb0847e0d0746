"""Numba model of a day of service (docs/model.md, The day). Private to hlevo: use
hlevo.model.forward (``evaluate`` with an experiment's ``timetable``) and
hlevo.model.service (one design's day series).

The capsule flies its design's trip ``trips`` times, the accelerations unchanged, each
trip from the state the previous one and the turnaround after it left: the power each step
asks of the cells is the trip's (the speed profile is the design's), and the cells' current,
SoC and temperature follow from that trip's own start. Between two trips the station
charges CC-CV on the equivalent circuit, in explicit steps of ``station_dt_s``; after the
last trip the night: a charge to the overnight SoC, the rest, and the top-up that ends as
trip 1 leaves at SoC_max and ``t_start_C``.

Each design's day fills a row of DAY; a design's day series (SERIES columns, one row per
step, from midnight) is written where a buffer is given. With ``life`` the series also
drives the design's ageing (:mod:`hlevo.model.life`), and the day is flown again with the
aged cell.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit

from ..physics import (
    cell_current_A,
    cell_temperature_C,
    drag_force_N,
    ocv_V,
    regen_current_limit_A,
    step_speed_m_s,
    step_time_s,
    thrust_N,
)
from . import life as _life
from .kernel import Params, side_by_side

#: One row per design and cell (new; aged): the lowest SoC while propelled [-], the peak
#: cell temperature [degC], the peak discharge current [A], the lowest terminal voltage while
#: propelled [V], the most negative cell-current radicand [V^2] as a positive amount, the
#: most seconds a turnaround needs to end its charge (inf: not within a day), the
#: charger's grid energy [J] (and the station cooling's), the SoC the night leaves missing
#: at the next first departure [-], the trip time [s], the day's end-of-life capacity and
#: resistance factors and the years to the first failure (1, 1, inf without ``life``; NaN
#: where not searched: ``Day.failure_year``).
DAY = ("soc_min", "t_peak_C", "i_peak_A", "v_min_V", "radicand", "charge_needed_s",
       "grid_J", "night_short_soc", "trip_time_s", "q_eol", "r_eol", "years_to_failure")
_SOC_MIN, _T_PEAK, _I_PEAK, _V_MIN, _RAD, _CHARGE, _GRID, _SHORT, _TRIP, _Q, _R, _YEARS = \
    range(len(DAY))
#: A day series' columns; phase 0 trip, 1 station (a turnaround), 2 night; trip 0 outside.
SERIES = ("time_s", "trip", "phase", "speed_m_s", "soc", "cell_current_A", "cell_voltage_V",
          "cell_temperature_C")
TRIP_PHASE, STATION_PHASE, NIGHT_PHASE = 0, 1, 2
_DAY_S = 86400.0


class Day(NamedTuple):
    """The timetable in the kernel's units (SI, temperatures in degC)."""

    trips: int
    turnaround_s: float
    station_dt_s: float
    first_departure_s: float
    charger_W: float             # the charger's power that reaches the cells, eta_c P [W]
    charger_efficiency: float    # eta_c
    soc_night: float             # the SoC the capsule rests at overnight
    t_charge_max_C: float        # no charge above it
    i_cutoff_A: float            # the CV phase ends where its current would fall to it
    g_station_W_K: float         # 1 / R_th at the station (0: adiabatic)
    cooling_cop: float           # 0: the station cooling's power is not counted
    life_years: float            # 0: no life
    life_model: int              # index in hlevo.model.life.MODELS
    q_min: float                 # with a life: the least capacity factor a cell flies with
    failure_year: bool           # with a life: search the year of a failing design's first
    #                              failed day (else NaN: a population's designs need not)
    replay: bool                 # replay a trip and turnaround that repeat (exact)


class _Cell(NamedTuple):
    """One cell of a design (new or aged): its resistance [ohm], 1 / capacity [1/As] (the
    trip kernel's arithmetic multiplies by it), its capacity [As], the pack's cells and the
    SoC at which a station charge ends (:func:`full_soc`)."""

    r: float
    inv_cap: float
    cap_As: float
    n_cells: float
    soc_full: float


#: The capacity and resistance factors :func:`cell_of` stops at: a dead cell's.
DEAD_Q, DEAD_R = 1e-3, 1e3


@njit(cache=True, error_model="numpy")
def full_soc(p, q, r):
    """The SoC at which a station charge ends [-]: SoC_max, or below it the SoC at which
    the CV current ``(v_max - V_oc) / R`` falls to ``i_cutoff_A`` (``V_oc = v_max - R
    i_cutoff``, the OCV table inverted)."""
    target = p.v_charge_max_V - r * q.i_cutoff_A
    soc, v, last = p.ocv_soc, p.ocv_V, p.ocv_soc.shape[0] - 1
    if target >= v[last]:
        return p.soc_start
    if target <= v[0]:
        return min(soc[0], p.soc_start)
    k = 0
    while v[k + 1] <= target:
        k += 1
    return min(soc[k] + (target - v[k]) / p.ocv_slope[k], p.soc_start)


@njit(cache=True, error_model="numpy")
def cell_of(p, q, n_cells, capacity_factor, resistance_factor):
    """The :class:`_Cell` of a design's pack at a capacity and resistance factor, taken
    at least DEAD_Q and at most DEAD_R: a life extrapolated past them (q to 0 or below, r
    to infinity) is of a dead cell, which fails any day, and its day's numbers stay
    finite (a gradient method's margins)."""
    r = p.r_cell_ohm * min(resistance_factor, DEAD_R)
    cap = p.capacity_As * max(capacity_factor, DEAD_Q)
    return _Cell(r, 1.0 / cap, cap, n_cells, full_soc(p, q, r))


@njit(cache=True, error_model="numpy")
def trip_steps(p: Params, accel, mass, n_cells, dt, power, speed):
    """The trip of accelerations ``accel`` (propelled steps): each step's duration ``dt``
    [s], the power it asks ``power`` (propelled: of a cell, ``(m a + F_drag) v / (eta Ns
    Np)`` [W]; braking: the pack's regenerative power ``eta (-m a - F_drag) (v_prev + v) /
    2`` [W]) and end speed ``speed`` [m/s], by the trip kernel's arithmetic (the same bits).
    Returns the trip time [s], or -1 if the capsule stops."""
    n_prop, n_steps, dx, c = accel.shape[0], p.n_steps, p.dx_m, p.half_rho_s_cd_kg_m
    iec, v, time = 1.0 / (p.efficiency * n_cells), 0.0, 0.0
    for j in range(min(n_prop, n_steps)):
        vp, a = v, accel[j]
        v = step_speed_m_s(vp, a, dx)
        if (v < 0.0) | (vp + v <= 0.0):
            return -1.0
        dt[j] = step_time_s(vp, v, dx)
        power[j] = thrust_N(mass, a, v, c) * v * iec
        speed[j], time = v, time + dt[j]
    a = -v * v / (2.0 * (n_steps - n_prop) * dx)
    for j in range(n_prop, n_steps):
        vp = v
        v = 0.0 if j == n_steps - 1 else max(step_speed_m_s(vp, a, dx), 0.0)
        if (v < 0.0) | (vp + v <= 0.0):
            return -1.0
        dt[j] = step_time_s(vp, v, dx)
        power[j] = p.efficiency * max(0.0, -mass * a - drag_force_N(v, c)) * 0.5 * (vp + v)
        speed[j], time = v, time + dt[j]
    return time


@njit(cache=True, error_model="numpy")
def _put(series, k, t, trip, phase, speed, soc, i, v, temp):
    """Row ``k`` of a day series, if there is one (a buffer of no rows: none): its SERIES
    columns, or in a buffer of three columns the life's (time, SoC, temperature)."""
    if k < series.shape[0]:
        row = series[k]
        if series.shape[1] == 3:
            row[0], row[1], row[2] = t, soc, temp
            return
        row[0], row[1], row[2], row[3] = t, trip, phase, speed
        row[4], row[5], row[6], row[7] = soc, i, v, temp


@njit(cache=True, error_model="numpy")
def _fly(p, cell, state, out, dt, power, speed, n_prop, trip, series, k, t0):
    """One trip from ``state`` (SoC, temperature, OCV table segment, [clock s]): the trip
    kernel's cell steps (discharge while propelled, regenerative charge while braking,
    heat). Updates ``state``, the day's peaks in ``out`` and the series from row ``k``;
    returns the next row."""
    soc, temp, seg = state[0], state[1], int(state[2])
    r, inv_cap, cells = cell.r, cell.inv_cap, cell.n_cells
    voc, seg = ocv_V(soc, p.ocv_soc, p.ocv_V, p.ocv_slope, seg)
    t = t0
    for j in range(dt.shape[0]):
        if j < n_prop:
            i, radicand = cell_current_A(voc, r, power[j])
            out[_RAD] = max(out[_RAD], -radicand)
            out[_V_MIN] = min(out[_V_MIN], voc - r * i)
            out[_I_PEAK] = max(out[_I_PEAK], i)
        else:
            i = -min(min(p.i_charge_max_A, power[j] / (cells * voc)),
                     regen_current_limit_A(voc, r, p.v_charge_max_V))
        v_t = voc - r * i
        soc = soc - i * dt[j] * inv_cap
        if j < n_prop:
            out[_SOC_MIN] = min(out[_SOC_MIN], soc)
        temp = cell_temperature_C(temp, i, r, dt[j], p.g_th_W_K, p.t_coolant_C,
                                  p.heat_capacity_J_K)
        out[_T_PEAK] = max(out[_T_PEAK], temp)
        t += dt[j]
        _put(series, k, t, trip, TRIP_PHASE, speed[j], soc, i, v_t, temp)
        k += 1
        voc, seg = ocv_V(soc, p.ocv_soc, p.ocv_V, p.ocv_slope, seg)
    state[0], state[1], state[2], state[3] = soc, temp, seg, t
    return k


@njit(cache=True, error_model="numpy")
def _charge_current(p, q, cell, voc, soc, temp, dt, soc_stop):
    """The station's CC-CV current [A] of a step of ``dt`` from ``soc`` at ``voc``: the
    charger's power share ``I_P`` (``n_cells I (V_oc + R I) = eta_c P``), at most
    ``i_charge_max_A``, at most the current that holds the terminal voltage at v_max (CV),
    none above ``t_charge_max_C``, and not past ``soc_stop`` (at most the cell's
    ``soc_full``: the caller's). -1: the charge has ended (``soc_stop`` reached)."""
    if soc >= soc_stop:
        return -1.0
    if temp > q.t_charge_max_C:
        return 0.0
    r, p_cell = cell.r, q.charger_W / cell.n_cells
    i_p = 2.0 * p_cell / (voc + math.sqrt(voc * voc + 4.0 * r * p_cell))
    i = min(min(p.i_charge_max_A, i_p), regen_current_limit_A(voc, r, p.v_charge_max_V))
    return max(0.0, min(i, (soc_stop - soc) * cell.cap_As / dt))


@njit(cache=True, error_model="numpy")
def _station(p, q, cell, state, out, duration, soc_stop, phase, series, k, count):
    """``duration`` [s] at the station in steps of ``q.station_dt_s`` (the last shorter):
    CC-CV charging up to ``soc_stop`` (:func:`_charge_current`), heat and cooling, the
    charger's grid energy in ``out`` (``count``: and the steps' cooling). Updates ``state``
    (and its clock); returns the next series row and the seconds until the charge ended
    (-1: it did not)."""
    soc, temp, seg, t = state[0], state[1], int(state[2]), state[3]
    r, soc_stop = cell.r, min(soc_stop, cell.soc_full)
    n = int(math.ceil(duration / q.station_dt_s - 1e-9))
    reached = -1.0
    for s in range(n):
        dt = _station_dt(q, duration, s)
        voc, seg = ocv_V(soc, p.ocv_soc, p.ocv_V, p.ocv_slope, seg)
        i = _charge_current(p, q, cell, voc, soc, temp, dt, soc_stop)
        if i < 0.0 and reached < 0.0:  # ended at the step's start
            reached = s * q.station_dt_s
        i = max(i, 0.0)
        full = i > 0.0 and i == (soc_stop - soc) * cell.cap_As / dt
        soc = soc_stop if full else soc + i * dt * cell.inv_cap
        cooling = q.g_station_W_K * (temp - p.t_coolant_C)
        temp = cell_temperature_C(temp, -i, r, dt, q.g_station_W_K, p.t_coolant_C,
                                  p.heat_capacity_J_K)
        out[_T_PEAK] = max(out[_T_PEAK], temp)
        if count:
            out[_GRID] += cell.n_cells * i * (voc + r * i) * dt / q.charger_efficiency
            if q.cooling_cop > 0.0:
                out[_GRID] += cell.n_cells * max(cooling, 0.0) * dt / q.cooling_cop
        t += dt
        if reached < 0.0 and soc >= soc_stop:  # reached in this step
            reached = (s + 1) * q.station_dt_s if dt == q.station_dt_s else duration
        _put(series, k, t, 0.0, phase, 0.0, soc, -i, voc + r * i, temp)
        k += 1
    state[0], state[1], state[2], state[3] = soc, temp, seg, t
    return k, reached


@njit(cache=True, error_model="numpy")
def _station_dt(q, duration, s):
    """Step ``s`` of a station stay of ``duration`` [s] (the last shorter)."""
    return min(q.station_dt_s, duration - s * q.station_dt_s)


@njit(cache=True, error_model="numpy")
def _charge_time(p, q, cell, state, out, soc_stop):
    """Seconds a station charge from ``state`` needs to end (``soc_stop``, at most the
    cell's ``soc_full``; a copy of the state stepped on; inf if not within a day)."""
    trial, scratch = state.copy(), out.copy()
    steps = int(_DAY_S / q.station_dt_s)
    for s in range(steps):
        if _ended(p, q, cell, trial, soc_stop):
            return s * q.station_dt_s
        _station(p, q, cell, trial, scratch, q.station_dt_s, soc_stop, NIGHT_PHASE,
                 np.empty((0, 8)), 0, False)
    return np.inf


@njit(cache=True, error_model="numpy")
def _ended(p, q, cell, state, soc_stop):
    """Whether a station charge to ``soc_stop`` from ``state`` has ended."""
    return state[0] >= min(soc_stop, cell.soc_full)


@njit(cache=True, error_model="numpy")
def fly_day(p, q, cell, out, dt, power, speed, n_prop, series):
    """One design's day (:mod:`hlevo.model.day`) with ``cell`` (a :class:`_Cell`), its trip
    given by :func:`trip_steps`: fills ``out`` (DAY) and, if it has rows, ``series`` in the
    order flown (from the first departure); returns its rows.

    Trip 2 and the turnaround after it are recorded (``pair``); a later trip that starts
    at their start's SoC (bit for bit: a turnaround that ended its charge at ``soc_full``)
    asks the same currents, so is replayed from the record, its temperature through the
    record's affine map from its own start (:func:`_replay`)."""
    out[_SOC_MIN], out[_T_PEAK], out[_I_PEAK], out[_V_MIN] = np.inf, -np.inf, 0.0, np.inf
    out[_RAD], out[_CHARGE], out[_GRID], out[_SHORT] = 0.0, 0.0, 0.0, 0.0
    state = np.array((p.soc_start, p.t_start_C, 0.0, q.first_departure_s))
    n_station = int(math.ceil(q.turnaround_s / q.station_dt_s - 1e-9))
    pair = np.empty((dt.shape[0] + n_station if q.replay else 0, 8))
    coef = np.empty((3, pair.shape[0]))
    start = np.empty(4)  # the recorded pair's start state
    k = 0  # (the departure's state is the night's last row)
    for trip in range(1, q.trips + 1):
        turn = trip < q.trips
        if trip > 2 and q.replay and state[0] == start[0] and state[2] == start[2]:
            m = _replay(p, q, cell, state, out, dt, pair, coef, turn, float(trip), series, k)
            if m >= 0:
                k = m
                continue
        record = trip == 2 and q.replay
        if record:
            start[:] = state
        log = pair if record else series
        m = _fly(p, cell, state, out, dt, power, speed, n_prop, float(trip), log,
                 0 if record else k, state[3])
        if turn:
            m, reached = _station(p, q, cell, state, out, q.turnaround_s, p.soc_start,
                                  STATION_PHASE, log, m, True)
            if reached < 0.0:
                reached = q.turnaround_s + _charge_time(p, q, cell, state, out, p.soc_start)
                start[0] = np.nan  # (the charge did not end: no later trip repeats it)
            out[_CHARGE] = max(out[_CHARGE], reached)
        if not record:
            k = m
            continue
        if m == pair.shape[0]:  # (a pair with a turnaround: later trips may replay it)
            _affine(p, q, cell, dt, pair, coef)
        for row in pair[:m]:  # the recorded pair's rows into the series
            _put(series, k, row[0], row[1], row[2], row[3], row[4], row[5], row[6], row[7])
            k += 1
    return _night(p, q, cell, state, out, series, k)


@njit(cache=True, error_model="numpy")
def _affine(p, q, cell, dt, pair, coef):
    """The recorded pair's temperature as an affine function of its start, ``T_j = a_j T_0
    + b_j`` (each step ``T <- T (1 - dt g / C) + dt (I^2 R + g T_coolant) / C``), and each
    step's end clock from the start: ``coef`` rows a, b, clock."""
    n_trip, c, tc, r = dt.shape[0], p.heat_capacity_J_K, p.t_coolant_C, cell.r
    a, b, clock = 1.0, 0.0, 0.0
    for j in range(pair.shape[0]):
        station = j >= n_trip
        step = _station_dt(q, q.turnaround_s, j - n_trip) if station else dt[j]
        g = q.g_station_W_K if station else p.g_th_W_K
        alpha = 1.0 - step * g / c
        a, b = a * alpha, b * alpha + step * (pair[j, 5] * pair[j, 5] * r + g * tc) / c
        clock += step
        coef[0, j], coef[1, j], coef[2, j] = a, b, clock


@njit(cache=True, error_model="numpy")
def _replay(p, q, cell, state, out, dt, pair, coef, turn, trip, series, k):
    """Trip ``trip`` (and with ``turn`` its turnaround) replayed from the recorded ``pair``
    (its rows as a series'; ``coef`` its :func:`_affine`): the recorded currents, SoC and
    voltages, the temperature from ``state``'s through the affine map (to rounding, the
    stepped one), the turnaround's grid energy. -1, and nothing changed, where the charge
    limit would decide a step otherwise than in the record; else the next series row."""
    n_trip = dt.shape[0]
    n = pair.shape[0] if turn else n_trip
    t0, t_start = state[1], state[3]
    soc_stop, limit = min(p.soc_start, cell.soc_full), q.t_charge_max_C
    for j in range(n_trip, n):  # the charge limit's decisions, before anything is written
        before = coef[0, j - 1] * t0 + coef[1, j - 1]
        if pair[j - 1, 4] < soc_stop and (before > limit) != (pair[j - 1, 7] > limit):
            return -1
    peak = out[_T_PEAK]
    for j in range(n):
        peak = max(peak, coef[0, j] * t0 + coef[1, j])
    out[_T_PEAK] = peak
    for j in range(n_trip, n):  # the turnaround's grid energy
        step = _station_dt(q, q.turnaround_s, j - n_trip)
        out[_GRID] += cell.n_cells * -pair[j, 5] * pair[j, 6] * step / q.charger_efficiency
        if q.cooling_cop > 0.0:
            before = (coef[0, j - 1] * t0 + coef[1, j - 1]) if j > 0 else t0
            cooling = q.g_station_W_K * (before - p.t_coolant_C)
            out[_GRID] += cell.n_cells * max(cooling, 0.0) * step / q.cooling_cop
    if series.shape[0] > 0:
        for j in range(n):
            _put(series, k + j, t_start + coef[2, j], pair[j, 1] if j >= n_trip else trip,
                 pair[j, 2], pair[j, 3], pair[j, 4], pair[j, 5], pair[j, 6],
                 coef[0, j] * t0 + coef[1, j])
    state[0], state[1] = pair[n - 1, 4], coef[0, n - 1] * t0 + coef[1, n - 1]
    state[3] = t_start + coef[2, n - 1]
    state[2] = ocv_V(state[0], p.ocv_soc, p.ocv_V, p.ocv_slope, int(state[2]))[1]
    return k + n


@njit(cache=True, error_model="numpy")
def _night(p, q, cell, state, out, series, k):
    """From the last arrival to the next first departure: the charge to the overnight
    SoC (if below it), the rest, and the top-up to SoC_max that ends at the departure;
    ``out``'s night_short_soc the SoC still missing at the departure."""
    end = q.first_departure_s + _DAY_S
    night_soc = max(state[0], q.soc_night)
    evening = min(_charge_time(p, q, cell, state, out, night_soc), max(end - state[3], 0.0))
    if evening > 0.0:
        k, _ = _station(p, q, cell, state, out, evening, night_soc, NIGHT_PHASE, series, k,
                        True)
    top_up = _charge_time(p, q, cell, state, out, p.soc_start)
    rest = end - state[3] - top_up
    if rest > 0.0:
        k = _rest(p, q, cell, state, out, rest, series, k)
    if top_up > 0.0 and end > state[3]:
        k, _ = _station(p, q, cell, state, out, min(top_up, end - state[3]), p.soc_start,
                        NIGHT_PHASE, series, k, True)
    out[_SHORT] = 0.0 if _ended(p, q, cell, state, p.soc_start) else p.soc_start - state[0]
    return k


@njit(cache=True, error_model="numpy")
def _rest(p, q, cell, state, out, duration, series, k):
    """``duration`` [s] at the station without charge (:func:`_station` at the state's
    SoC): without a series to write or a cooling's power to count, in closed form, the
    cooling's steps ``T <- T - dt g (T - T_coolant) / (m c_p)`` composed."""
    if series.shape[0] > 0 or q.cooling_cop > 0.0:
        return _station(p, q, cell, state, out, duration, state[0], NIGHT_PHASE, series, k,
                        True)[0]
    n = int(math.ceil(duration / q.station_dt_s - 1e-9))
    last = duration - (n - 1) * q.station_dt_s
    rate = q.g_station_W_K / p.heat_capacity_J_K
    decay = (1.0 - q.station_dt_s * rate) ** (n - 1) * (1.0 - last * rate)
    state[1] = p.t_coolant_C + (state[1] - p.t_coolant_C) * decay
    out[_T_PEAK] = max(out[_T_PEAK], state[1])  # (monotone: the ends bound it)
    state[3] += duration
    return k


@njit(cache=True, error_model="numpy")
def _design(p, q, accel, mass, n_cells, fly, out, aged, series, scratch, trajectory):
    """Design ``accel``'s day(s): ``out`` the new cell's DAY row, ``aged`` the aged cell's
    (with ``life``: the life's end, or where it fails first; with the trip's fixed
    end-of-life cell, that cell's; else the new cell's); ``series`` the new cell's day
    series from midnight. ``fly`` 0: not flown (NaN). A new cell that fails its day is
    not aged (the life model is not defined on such a day, at SoC below 0 or 160 degC, say):
    ``aged`` is its day, with its capacity and resistance NaN and 0 years to failure."""
    n_prop, n = accel.shape[0], p.n_steps
    dt, power, speed = scratch[0, :n], scratch[1, :n], scratch[2, :n]
    trip = trip_steps(p, accel, mass, n_cells, dt, power, speed) if fly else -1.0
    if trip < 0.0:
        out[:], aged[:] = np.nan, np.nan
        return 0
    new = cell_of(p, q, n_cells, 1.0, 1.0)
    rows = fly_day(p, q, new, out, dt, power, speed, n_prop, series)
    out[_TRIP], out[_Q], out[_R], out[_YEARS] = trip, 1.0, 1.0, np.inf
    aged[:] = out
    if q.life_years > 0.0 and rows <= series.shape[0]:
        midnight(series, rows, q.first_departure_s)
        if _fails(p, q, out):  # fails on its first day: no life to age
            aged[_Q], aged[_R], aged[_YEARS] = np.nan, np.nan, 0.0
            return rows
        soc, temp = (1, 2) if series.shape[1] == 3 else (4, 7)
        samples = _life.simulate(q.life_model, series[:rows, 0], series[:rows, soc],
                                 series[:rows, temp], q.life_years, trajectory)
        _aged_day(p, q, n_cells, aged, dt, power, speed, n_prop, trajectory, samples)
    elif p.n_scenarios > 1:  # the experiment's fixed end-of-life cell (``ageing``)
        qf, rf = p.eol_capacity_As / p.capacity_As, p.eol_r_cell_ohm / p.r_cell_ohm
        fly_day(p, q, cell_of(p, q, n_cells, qf, rf), aged, dt, power, speed, n_prop,
                np.empty((0, 8)))
        aged[_TRIP], aged[_Q], aged[_R], aged[_YEARS] = trip, qf, rf, np.inf
    return rows


@njit(cache=True, error_model="numpy")
def _day_at(p, q, n_cells, aged, dt, power, speed, n_prop, trajectory, s):
    """The day flown with the cell of life sample ``s`` (``aged``): whether it fails."""
    qf, rf = trajectory[s, 1], trajectory[s, 2]
    cell = cell_of(p, q, n_cells, qf, rf)
    fly_day(p, q, cell, aged, dt, power, speed, n_prop, np.empty((0, 8)))
    aged[_Q], aged[_R] = qf, rf
    return _fails(p, q, aged)


@njit(cache=True, error_model="numpy")
def _aged_day(p, q, n_cells, aged, dt, power, speed, n_prop, trajectory, samples):
    """The day flown with the cell at the life's end (``trajectory`` rows: years,
    capacity and resistance factors), and, if it fails, the first sample where it does
    (failure taken as monotone in age: bisection); ``aged`` the life's end's day."""
    last = samples - 1
    args = (p, q, n_cells, aged, dt, power, speed, n_prop, trajectory)
    if not _day_at(*args, last):
        aged[_YEARS] = np.inf
        return
    if not q.failure_year:
        aged[_YEARS] = np.nan
        return
    end = aged.copy()  # the life's end's day, which the bisection overwrites
    lo, hi = -1, last  # sample lo passes (-1: the new cell), sample hi fails
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if _day_at(*args, mid):
            hi = mid
        else:
            lo = mid
    aged[:] = end
    aged[_YEARS] = trajectory[hi, 0]


@njit(cache=True, error_model="numpy")
def _fails(p, q, row):
    """Whether a day (a DAY row) breaks a limit of the cell, or its cell has less than
    ``q.q_min`` of its capacity left."""
    return (row[_SOC_MIN] < p.soc_min) | (row[_I_PEAK] > p.i_max_A) | \
        (row[_T_PEAK] > p.t_max_C) | (row[_V_MIN] < p.v_cutoff_V) | (row[_RAD] > 0.0) | \
        (row[_SHORT] > 0.0) | (row[_Q] < q.q_min)


@njit(cache=True, error_model="numpy")
def midnight(series, rows, first_departure_s):
    """A day series flown from the first departure, rotated in place to run from midnight:
    the night's rows after 24:00 moved to the front, their clock less a day (through a
    buffer; the day's rows moved on over themselves). Its clock never goes back (every
    step lasts a time), so the first row after 24:00 is found by bisection. Only the rows
    the buffer holds (``rows`` counts the day's steps: a shorter buffer holds the first)."""
    rows = min(rows, series.shape[0])
    cut = np.searchsorted(series[:rows, 0], _DAY_S, side="right")
    if cut == rows:
        return
    n_tail, width = rows - cut, series.shape[1]
    tail = np.empty((n_tail, width))
    for k in range(n_tail):
        for j in range(width):
            tail[k, j] = series[cut + k, j]
        tail[k, 0] -= _DAY_S
    _move_on(series, cut, n_tail)
    for k in range(n_tail):
        for j in range(width):
            series[k, j] = tail[k, j]


@njit(cache=True, error_model="numpy")
def _move_on(series, rows, by):
    """The first ``rows`` rows of ``series`` moved ``by`` rows on, in place (from the
    last); a life's three columns unrolled."""
    if series.shape[1] == 3:
        for back in range(rows):
            k = rows - 1 - back
            series[k + by, 0], series[k + by, 1] = series[k, 0], series[k, 1]
            series[k + by, 2] = series[k, 2]
        return
    for back in range(rows):
        k = rows - 1 - back
        for j in range(series.shape[1]):
            series[k + by, j] = series[k, j]


@njit(cache=True, nogil=True, error_model="numpy")
def _designs(first, last, p, q, accel, mass, n_cells, fly, out, aged, points):
    """Designs ``first`` to ``last`` of :func:`batch`, with buffers of their own."""
    scratch = np.empty((3, p.n_steps))
    series = np.empty((points if q.life_years > 0.0 else 0, 3))  # (the life's columns)
    trajectory = np.empty((_life.SAMPLES, 3))
    for b in range(first, last):
        _design(p, q, accel[b], mass[b], n_cells[b], fly[b], out[b], aged[b], series, scratch,
                trajectory)


def batch(p: Params, q: Day, accel, mass, n_cells, fly, out, aged, points: int) -> None:
    """The day of every design ``b`` with ``fly[b]``: rows of ``out`` and ``aged`` (DAY),
    the designs in :func:`hlevo.model.kernel.threads` ranges side by side; ``points`` rows
    of a day series (:func:`series_rows`) for the life."""
    side_by_side(lambda r: _designs(r.start, r.stop, p, q, accel, mass, n_cells, fly, out,
                                    aged, points), len(n_cells))


def series_rows(p: Params, q: Day) -> int:
    """An upper bound of a day series' rows: the trips' steps, the turnarounds' and the
    night's (at most a day of station steps, and its phases' shorter last steps)."""
    station = int(math.ceil(q.turnaround_s / q.station_dt_s)) + 1
    return q.trips * p.n_steps + (q.trips - 1) * station + int(_DAY_S / q.station_dt_s) + 8


@njit(cache=True, error_model="numpy")
def one(p, q, accel, mass, n_cells, out, aged, series, trajectory):
    """One design's day (:func:`batch`'s rows ``out`` and ``aged``) with its day series
    from midnight in ``series`` and, with ``life``, its life in ``trajectory`` (rows:
    years, capacity and resistance factors); returns the series' rows."""
    scratch = np.empty((3, p.n_steps))
    trajectory[:] = np.nan
    rows = _design(p, q, accel, mass, n_cells, 1, out, aged, series, scratch, trajectory)
    if q.life_years <= 0.0:
        midnight(series, rows, q.first_departure_s)
    return rows
