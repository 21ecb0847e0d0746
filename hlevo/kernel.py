"""Numba forward model of one capsule trip (DESIGN.md section 2). Private: use hlevo.model.

Two entry points on the same step loop :func:`_simulate_one`:

* batch mode, :func:`_batch`: a population (one row of per-step accelerations each) ->
  raw results and constraint violations, parallel over designs;
* profile mode, :func:`_simulate_one` with a trace array: one design -> per-step arrays.

Nothing here returns NaN or inf: a capsule that stops, or a power demand beyond what the
cell can deliver, gives finite values and a positive violation amount.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit, prange

from .physics import cell_current_A, drag_force_N, ocv_V, step_speed_m_s, step_time_s, traction_power_W

#: Raw per-design results written by the kernel (SI units, energies in J).
RAW = ("accel_norm", "peak_speed", "peak_accel", "peak_power", "peak_current",
       "soc_end_cruise", "soc_final", "sum_speed", "time", "energy_out", "energy_in",
       "arrived", "steps_done")
#: Constraint violations, each a non-negative amount: speed [m/s] above v_max, current [A]
#: above I_max, power [W] demanded beyond the pack's maximum, SoC [-] below SoC_min, time
#: [m/s] of mean speed missing to meet T_max (all of it when the capsule never arrives).
VIOLATIONS = ("speed", "current", "power", "soc", "time")
#: Per-step columns of profile mode; each step's values are at its end.
TRACE = ("position_m", "time_s", "speed_m_s", "accel_m_s2", "traction_power_W",
         "cell_current_A", "cell_voltage_V", "soc")
_N_TRACE = len(TRACE)


class Params(NamedTuple):
    """Everything the kernel needs besides the design, in SI units."""

    n_steps: int                 # N = L / dx, braking included
    dx_m: float
    v_max_m_s: float
    v_mean_min_m_s: float        # L / T_max: T_avg <= T_max  <=>  mean(v_j) >= L / T_max
    half_rho_s_cd_kg_m: float    # 1/2 rho S Cd
    efficiency: float            # eta, motor + inverter
    r_cell_ohm: float
    i_max_A: float
    i_charge_max_A: float
    capacity_As: float
    soc_start: float             # SoC_max
    soc_min: float
    ocv_soc: np.ndarray          # OCV table breakpoints [-]
    ocv_V: np.ndarray            # OCV table values [V]
    ocv_slope: np.ndarray        # V per unit SoC on each segment


@njit(cache=True)
def _simulate_one(accel, n_cells, mass_kg, n_steps, dx, v_max, v_mean_min, half_rho_s_cd, eta,
                  r_cell, i_max, i_charge_max, capacity_As, soc_start, soc_min, ocv_soc, ocv_v,
                  ocv_slope, raw, viol, trace):
    """Simulate one trip; fill ``raw`` (len(RAW)), ``viol`` (len(VIOLATIONS)) and, if it has
    columns, ``trace`` (len(TRACE) x n_steps)."""
    record = trace.shape[1] > 0
    n_prop = accel.shape[0]
    v_prev = 0.0
    soc = soc_start
    k = ocv_soc.shape[0] - 2
    t = sum_v = e_out = e_in = a2 = 0.0
    peak_v = peak_p = peak_i = 0.0
    peak_a = accel[0]
    soc_low = soc_start
    p_over = 0.0
    arrived = True
    j = 0
    # Propelled zones: the design's acceleration on each step.
    while j < n_prop:
        a = accel[j]
        v = step_speed_m_s(v_prev, a, dx)
        if v < 0.0 or v_prev + v <= 0.0:  # stops within the step, or never moves
            arrived = False
            break
        dt = step_time_s(v_prev, v, dx)
        p_tr = traction_power_W(mass_kg, a, v, half_rho_s_cd)
        voc, k = ocv_V(soc, ocv_soc, ocv_v, ocv_slope, k)
        i, radicand = cell_current_A(voc, r_cell, p_tr / (eta * n_cells))
        if radicand < 0.0:
            p_over = max(p_over, -radicand * n_cells / (4.0 * r_cell))
        soc -= i * dt / capacity_As
        t += dt
        sum_v += v
        e_out += p_tr / eta * dt
        a2 += a * a
        peak_a = max(peak_a, a)
        peak_v = max(peak_v, v)
        peak_p = max(peak_p, p_tr)
        peak_i = max(peak_i, i)
        soc_low = min(soc_low, soc)
        if record:
            trace[0, j] = (j + 1) * dx
            trace[1, j] = t
            trace[2, j] = v
            trace[3, j] = a
            trace[4, j] = p_tr
            trace[5, j] = i
            trace[6, j] = voc - r_cell * i
            trace[7, j] = soc
        v_prev = v
        j += 1
    soc_end_cruise = soc
    # Braking zone: uniform deceleration to rest, regenerative charging up to i_charge_max.
    if arrived:
        a_b = -v_prev * v_prev / (2.0 * (n_steps - n_prop) * dx)
        while j < n_steps:
            # at rest at the end by construction: sqrt of the last radicand is rounding noise
            v = max(step_speed_m_s(v_prev, a_b, dx), 0.0) if j < n_steps - 1 else 0.0
            if v_prev + v <= 0.0:
                arrived = False
                break
            dt = step_time_s(v_prev, v, dx)
            f_drag = drag_force_N(v, half_rho_s_cd)
            voc, k = ocv_V(soc, ocv_soc, ocv_v, ocv_slope, k)
            p_regen = eta * max(0.0, -mass_kg * a_b - f_drag) * 0.5 * (v_prev + v)
            i_ch = min(i_charge_max, p_regen / (n_cells * voc))
            soc += i_ch * dt / capacity_As
            e_in += n_cells * (voc + r_cell * i_ch) * i_ch * dt
            t += dt
            sum_v += v
            if record:
                trace[0, j] = (j + 1) * dx
                trace[1, j] = t
                trace[2, j] = v
                trace[3, j] = a_b
                trace[4, j] = (mass_kg * a_b + f_drag) * v
                trace[5, j] = -i_ch
                trace[6, j] = voc + r_cell * i_ch
                trace[7, j] = soc
            v_prev = v
            j += 1
    raw[0] = np.sqrt(a2)
    raw[1] = peak_v
    raw[2] = peak_a
    raw[3] = peak_p
    raw[4] = peak_i
    raw[5] = soc_end_cruise
    raw[6] = soc
    raw[7] = sum_v
    raw[8] = t
    raw[9] = e_out
    raw[10] = e_in
    raw[11] = 1.0 if arrived else 0.0
    raw[12] = j
    viol[0] = max(0.0, peak_v - v_max)
    viol[1] = max(0.0, peak_i - i_max)
    viol[2] = p_over
    viol[3] = max(0.0, soc_min - soc_low)
    viol[4] = max(0.0, v_mean_min - sum_v / n_steps) if arrived else v_mean_min


@njit(cache=True, parallel=True)
def _batch(accel, n_cells, mass_kg, n_steps, dx, v_max, v_mean_min, half_rho_s_cd, eta, r_cell,
           i_max, i_charge_max, capacity_As, soc_start, soc_min, ocv_soc, ocv_v, ocv_slope,
           raw, viol):
    """Simulate every row of ``accel`` (designs x propelled steps) in parallel."""
    no_trace = np.empty((_N_TRACE, 0))
    for p in prange(accel.shape[0]):
        _simulate_one(accel[p], n_cells[p], mass_kg[p], n_steps, dx, v_max, v_mean_min,
                      half_rho_s_cd, eta, r_cell, i_max, i_charge_max, capacity_As, soc_start,
                      soc_min, ocv_soc, ocv_v, ocv_slope, raw[p], viol[p], no_trace)
