"""Numba forward model of one capsule trip (docs/model.md). Private to hlevo: use hlevo.model.

Two entry points on the same step loop :func:`simulate_block`, and a third for its
derivatives:

* batch mode, :func:`batch`: a population (one row of per-step accelerations each) ->
  raw results and constraint violations, blocks of BLOCK designs on :func:`threads`
  threads side by side (:func:`side_by_side`); the rows may be decoded on the way from
  current shares: per step the largest acceleration whose cell current stays at a given
  share of I_max (and within the cut-off voltage and the propulsion's ratings), from the
  state the step starts in; or a share of the way from the lower bound to it (the edge
  stage's profiles); or the shares that give a design back; the shares given per step, or
  as arcs (first step, step after the last, share);
* profile mode, :func:`simulate_block` on one design with a trace array -> per-step arrays;
* tangent mode, :func:`blend_tangents`: one design of BLEND shares, its raw results and
  their derivatives by its genes, by forward mode (the edge stage's gradients).

Their inputs come as a few typed records (NamedTuples, which Numba takes as arguments): the
experiment's :class:`Params`, the designs (:class:`Designs`, or one :class:`Blend`), the
steps' :class:`Bounds`, and the arrays to fill (:class:`Results`, :class:`Tangents`).

Nothing here returns NaN or inf: a capsule that stops, or a power demand beyond what the
cell can deliver, gives finite values and a positive violation amount.
"""

from __future__ import annotations

import functools
import math
import os
from concurrent.futures import ThreadPoolExecutor
from typing import NamedTuple

import numpy as np
from numba import config, njit

from ..physics import (
    cell_current_A,
    cell_temperature_C,
    drag_force_N,
    ocv_V,
    rc_voltage_V,
    regen_current_limit_A,
    step_speed_m_s,
    step_time_s,
    thrust_N,
)

#: Raw per-design results written by the kernel (SI units, energies in J, temperature in
#: degC: NaN where the cell temperature is not modelled).
RAW = ("accel_norm", "peak_speed", "peak_accel", "peak_power", "peak_current",
       "soc_end_cruise", "soc_final", "sum_speed", "time", "energy_out", "energy_in",
       "arrived", "steps_done", "peak_thrust", "min_voltage", "peak_temperature")
#: Constraint violations, each a non-negative amount: speed [m/s] above v_max, current [A]
#: above I_max, power [V^2]: the most negative radicand V_oc^2 - 4 R p_cell of the cell
#: current equation (docs/model.md), SoC [-] below SoC_min, time [m/s] of mean speed
#: missing to meet T_max by T_avg, trip_time [m/s] of trip mean speed L / T missing to meet
#: it by the trip time T (all of it when the capsule never arrives; only the one that
#: ``time_limit`` names is checked, the other is 0), traction_power [W] above the
#: propulsion's rating, thrust [N] above its rating (0 without one), voltage [V] of cell
#: terminal voltage below the cut-off, temperature [K] of cell temperature above T_max.
VIOLATIONS = ("speed", "current", "power", "soc", "time", "trip_time", "traction_power",
              "thrust", "voltage", "temperature")
#: Per-step columns of profile mode; each step's values are at its end.
TRACE = ("position_m", "time_s", "speed_m_s", "accel_m_s2", "traction_power_W",
         "cell_current_A", "cell_voltage_V", "soc", "cell_temperature_C", "cell_heat_W")
_N_TRACE = len(TRACE)


class Params(NamedTuple):
    """Everything the kernel needs besides the design, in SI units (temperatures in degC)."""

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
    time_limit: int              # what T_max bounds: 0 T_avg (the paper's), 1 the trip time
    p_traction_max_W: float      # rating on (m a + F_drag) v; inf without one
    thrust_max_N: float          # rating on m a + F_drag; inf without one
    v_cutoff_V: float            # lowest allowed cell terminal voltage V_oc - R I, propelled
    v_charge_max_V: float        # highest cell terminal voltage V_oc + R I_charge in braking
    heat_capacity_J_K: float     # m_cell c_p; 0: the cell temperature is not modelled
    g_th_W_K: float              # 1 / R_th, cell to coolant; 0: adiabatic
    t_coolant_C: float
    t_start_C: float
    t_max_C: float               # highest allowed cell temperature
    n_scenarios: int             # 1: the new cell; 2: and the end-of-life cell
    eol_r_cell_ohm: float        # the end-of-life cell's resistance and capacity
    eol_capacity_As: float
    n_rc: int                    # RC pairs of the Thevenin cell (0: the paper's cell)
    rc_r_ohm: np.ndarray         # (2, RC_MAX) each scenario's pairs' resistances [ohm]
    rc_tau_s: np.ndarray         # (RC_MAX,) their time constants [s] (1 where unused)


#: Most RC pairs the kernel carries (hlevo.problem.parts.RC_PAIRS_MAX).
RC_MAX = 2


class Designs(NamedTuple):
    """The designs of :func:`batch` and :func:`simulate_block`, one row each."""

    accel: np.ndarray    # (designs, propelled steps) [m/s^2]: given (ACCEL, FRACTIONS), or
    #                      receives the decoded ones; (designs, 0) where they are not wanted
    n_cells: np.ndarray  # (designs,) cells of the pack, Ns Np, as floats
    mass_kg: np.ndarray  # (designs,) capsule mass [kg]
    share: np.ndarray    # by mode: (designs, propelled steps) current shares [-] (SHARE,
    #                      BLEND; FRACTIONS receives them), (designs, 3 x arcs) arcs (ARCS)


class Bounds(NamedTuple):
    """The propelled steps' bounds on the acceleration, and what decoding keeps."""

    a_lo: np.ndarray     # (propelled steps,) each step's zone's lowest acceleration [m/s^2]
    a_hi: np.ndarray     # (propelled steps,) and its highest [m/s^2]
    v_cutoff_V: float    # cell terminal voltage a decoded step keeps above [V]; -inf: none


class Results(NamedTuple):
    """What :func:`simulate_block` fills, (designs, scenarios, columns) each."""

    raw: np.ndarray      # RAW
    viol: np.ndarray     # VIOLATIONS
    trace: np.ndarray    # (designs, scenarios, TRACE, n_steps); last axis 0: no trace


class Blend(NamedTuple):
    """One design of BLEND shares (:func:`blend_tangents`)."""

    u: np.ndarray        # (genes,) the genes, in [0, 1]
    down: np.ndarray     # (genes,) booleans: the genes differentiated from below at a tie
    left: np.ndarray     # (propelled steps,) int64: the gene on each step's left
    right: np.ndarray    # (propelled steps,) int64: and on its right
    weight: np.ndarray   # (propelled steps,) the right gene's weight [-]
    n_cells: float       # cells of the pack, Ns Np
    mass_kg: float       # capsule mass [kg]


class Tangents(NamedTuple):
    """:func:`blend_tangents`'s scratch arrays for ``genes`` genes, zeroed by the caller."""

    dres: np.ndarray     # (scenarios, RAW, genes) the results' derivatives (peaks: largest)
    dlow: np.ndarray     # (scenarios, RAW, genes) the peaks' smallest at a tie
    tan: np.ndarray      # (10, genes) of speed, acceleration, braking acceleration, end
    #                      speed, duration, cell power, thrust, traction power, current,
    #                      terminal voltage
    cell_tan: np.ndarray  # (2, scenarios, genes) of each cell's SoC and temperature
    cells: np.ndarray    # (11, scenarios) each cell's SoC, temperature, and OCV [V] and its
    #                      slope [V] at the step's start (rows 0-3; the rest unused)
    seg: np.ndarray      # (scenarios,) int64: each cell's OCV table segment


# Column indices, fixed at compile time.
_A2, _PEAK_V, _PEAK_A, _PEAK_P, _PEAK_I, _SOC_CRUISE, _SOC_FINAL, _SUM_V, _TIME, _E_OUT, \
    _E_IN, _ARRIVED, _STEPS, _PEAK_F, _MIN_V, _PEAK_T = range(len(RAW))
_SPEED, _CURRENT, _POWER, _SOC, _T_AVG, _T_TRIP, _P_RATED, _F_RATED, _V_CUT, _TEMP = \
    range(len(VIOLATIONS))
#: The results of the capsule's motion, the same in every scenario of the cell.
_KINEMATIC = (_A2, _PEAK_V, _PEAK_A, _PEAK_P, _SUM_V, _TIME, _E_OUT, _ARRIVED, _STEPS, _PEAK_F)
#: Params.time_limit of a limit on the trip time.
TRIP = 1
#: Designs simulated side by side by one thread, one SIMD lane each: the step's arithmetic
#: runs in loops over them, free of branches, which compile to vector instructions (four
#: designs an instruction with AVX2). On three late Geneva-Zurich generations, 16 took
#: 0.97-1.05 times the time a design of 32 and 8 took 1.08-1.19 times (one thread).
BLOCK = 32
#: Propelled steps of the designs' accelerations or shares copied at a time, transposed,
#: so that a step's values for the block's designs lie side by side.
_TILE = 64
#: Modes of :func:`batch`: what ``share`` means (:func:`simulate_block`; ACCEL: nothing, the
#: accelerations are given).
SHARE, BLEND, FRACTIONS, ACCEL, ARCS = 0, 1, 2, 3, 4

# simulate_block's state: rows of BLOCK designs, laid end to end in a flat array, each row
# named by its offset (``kin[_K_V + b]``: design b's speed). Offsets fixed at compile time
# let the compiler see that a loop's stores overlap none of its loads; otherwise it checks
# at every loop's start, hundreds of cycles, or gives up on SIMD.
# The motion's (``kin``): speed, moving (1/0), acceleration, duration, traction and
# regenerative power of the step; the kinematic results so far; the design's mass, cells
# and 1 / (eta Ns Np); the decoding's last root (-1: none).
_K_V, _K_GO, _K_ACC, _K_DT, _K_PTR, _K_PREG, _K_A2, _K_PEAK_V, _K_PEAK_A, _K_PEAK_P, \
    _K_PEAK_F, _K_E_OUT, _K_TIME, _K_SUM_V, _K_STEPS, _K_MASS, _K_CELLS, _K_IEC, _K_W = \
    range(0, 19 * BLOCK, BLOCK)
_N_K = 19 * BLOCK
# Each scenario of the cell's (``cel``): SoC, its lowest while propelled, temperature, the
# per-scenario results, the SoC at the braking zone, the OCV at the step's start, the
# step's current and terminal voltage, and the OCV table's segment the SoC is in:
# V_oc = v0 + slope (SoC - x0) for lo <= SoC < hi; the Thevenin cell's RC pairs: their
# voltages' sum and their heat [W] at the step's start (0 without pairs), the heat they
# gave the step just done, and each pair's voltage.
_C_SOC, _C_LOW, _C_TEMP, _C_MIN_V, _C_PEAK_I, _C_E_IN, _C_PEAK_T, _C_POWER, _C_CRUISE, \
    _C_VOC, _C_CUR, _C_VT, _C_X0, _C_V0, _C_SLOPE, _C_LO, _C_HI, _C_VRC, _C_QRC, _C_QSTEP, \
    _C_V1 = range(0, 21 * BLOCK, BLOCK)
_N_C = (21 + RC_MAX - 1) * BLOCK
# The decoding's (:func:`_decode_lanes`): the caps, what the step takes (0: the lower bound,
# no decoding; 1: the upper bound; 2: the lower bound, no power; 3: the power's root), the
# cubic's coefficients, the root and whether its iterations go on, the root's acceleration
# and whether it keeps the caps, the FRACTIONS mode's share.
_D_P_MAX, _D_F_CAP, _D_CASE, _D_K, _D_C1, _D_C0, _D_Q, _D_W, _D_ON, _D_TOP, _D_OK, \
    _D_SHARE = range(0, 12 * BLOCK, BLOCK)
_N_D = 12 * BLOCK


@njit(cache=True, error_model="numpy")
def _segment(cel, b, ocv_soc, ocv_v, ocv_slope):
    """Put design ``b``'s OCV table segment, of a scenario's cells ``cel``, where its SoC
    is, and its OCV: :func:`hlevo.physics.ocv_V`'s value, bit for bit (clamped outside the
    table: a segment of slope 0)."""
    x, last = cel[_C_SOC + b], ocv_soc.shape[0] - 1
    if x < ocv_soc[0]:
        x0, v0, slope, lo, hi = ocv_soc[0], ocv_v[0], 0.0, -np.inf, ocv_soc[0]
    elif x >= ocv_soc[last]:
        x0, v0, slope, lo, hi = ocv_soc[last], ocv_v[last], 0.0, ocv_soc[last], np.inf
    else:  # ocv_soc[k] <= x < ocv_soc[k + 1]
        k = np.searchsorted(ocv_soc, x, side="right") - 1
        x0, v0, slope, lo, hi = ocv_soc[k], ocv_v[k], ocv_slope[k], ocv_soc[k], ocv_soc[k + 1]
    cel[_C_X0 + b], cel[_C_V0 + b], cel[_C_SLOPE + b] = x0, v0, slope
    cel[_C_LO + b], cel[_C_HI + b] = lo, hi
    cel[_C_VOC + b] = v0 + slope * (x - x0)


@njit(cache=True, error_model="numpy")
def _look_up(cel, n, ocv_soc, ocv_v, ocv_slope):
    """The OCV table's segment, and the OCV, of the designs of a scenario's cells ``cel``
    whose SoC has left the segment it was in (:func:`_discharge`, :func:`_charge`)."""
    for b in range(n):
        x = cel[_C_SOC + b]
        if x < cel[_C_LO + b] or x >= cel[_C_HI + b]:
            _segment(cel, b, ocv_soc, ocv_v, ocv_slope)


@njit(cache=True, error_model="numpy", inline="always")
def _next_ocv(cel, b):
    """Design ``b``'s OCV at its SoC from the OCV table segment it was in (the next step
    starts from it); 1 where the SoC has left the segment (:func:`_look_up`), else 0."""
    x = cel[_C_SOC + b]
    cel[_C_VOC + b] = cel[_C_V0 + b] + cel[_C_SLOPE + b] * (x - cel[_C_X0 + b])
    return (x < cel[_C_LO + b]) | (x >= cel[_C_HI + b])


@njit(cache=True, error_model="numpy", inline="always")
def _moves(kin, b, j, vp, v):
    """Whether design ``b`` moves through step ``j`` from ``vp`` to ``v`` (not if it stops
    within the step, or never moves, or stopped before); its flag, and the step's number
    where it stops."""
    was = kin[_K_GO + b] != 0.0
    go = was & (not ((v < 0.0) | (vp + v <= 0.0)))
    kin[_K_STEPS + b] = j if was & (not go) else kin[_K_STEPS + b]
    kin[_K_GO + b] = 1.0 if go else 0.0
    return go


@njit(cache=True, error_model="numpy", inline="always")
def _propel(kin, n, j, dx, half_rho_s_cd, inv_eta):
    """A propelled step of every design at its acceleration: speed, duration, thrust and
    traction power, the kinematic results. A design that stops within the step, or never
    moves, keeps its state and the step's number; every later step leaves it as it is."""
    for b in range(n):
        vp, a, m = kin[_K_V + b], kin[_K_ACC + b], kin[_K_MASS + b]
        v = step_speed_m_s(vp, a, dx)
        go = _moves(kin, b, j, vp, v)
        dt = step_time_s(vp, v, dx)
        f_tr = thrust_N(m, a, v, half_rho_s_cd)
        p_tr = f_tr * v  # traction_power_W
        kin[_K_PEAK_F + b] = max(kin[_K_PEAK_F + b], f_tr) if go else kin[_K_PEAK_F + b]
        kin[_K_E_OUT + b] = kin[_K_E_OUT + b] + p_tr * inv_eta * dt if go else kin[_K_E_OUT + b]
        kin[_K_A2 + b] = kin[_K_A2 + b] + a * a if go else kin[_K_A2 + b]
        kin[_K_PEAK_A + b] = max(kin[_K_PEAK_A + b], a) if go else kin[_K_PEAK_A + b]
        kin[_K_PEAK_V + b] = max(kin[_K_PEAK_V + b], v) if go else kin[_K_PEAK_V + b]
        kin[_K_PEAK_P + b] = max(kin[_K_PEAK_P + b], p_tr) if go else kin[_K_PEAK_P + b]
        kin[_K_TIME + b] = kin[_K_TIME + b] + dt if go else kin[_K_TIME + b]
        kin[_K_SUM_V + b] = kin[_K_SUM_V + b] + v if go else kin[_K_SUM_V + b]
        kin[_K_V + b] = v if go else vp
        kin[_K_DT + b], kin[_K_PTR + b] = dt, p_tr


@njit(cache=True, error_model="numpy", inline="always")
def _brake(kin, n, j, last, dx, half_rho_s_cd, eta):
    """A braking step of every design (:func:`_propel`): its regenerative power."""
    for b in range(n):
        vp, a, m = kin[_K_V + b], kin[_K_ACC + b], kin[_K_MASS + b]
        # at rest at the end by construction: sqrt of the last radicand is rounding
        # noise; below zero before that only from rounding too
        v = 0.0 if last else max(step_speed_m_s(vp, a, dx), 0.0)
        go = _moves(kin, b, j, vp, v)
        dt = step_time_s(vp, v, dx)
        f_drag = drag_force_N(v, half_rho_s_cd)
        kin[_K_PREG + b] = eta * max(0.0, -m * a - f_drag) * 0.5 * (vp + v)
        kin[_K_TIME + b] = kin[_K_TIME + b] + dt if go else kin[_K_TIME + b]
        kin[_K_SUM_V + b] = kin[_K_SUM_V + b] + v if go else kin[_K_SUM_V + b]
        kin[_K_V + b] = v if go else vp
        kin[_K_DT + b], kin[_K_PTR + b] = dt, (m * a + f_drag) * v


@njit(cache=True, error_model="numpy", inline="always")
def _discharge(kin, cel, n, r, inv_cap):
    """A scenario's cells ``cel`` in a propelled step: current, terminal voltage, SoC,
    and the OCV the next step starts from (:func:`_next_ocv`). Returns how many designs'
    SoC left its OCV table segment."""
    left = 0
    for b in range(n):
        go = kin[_K_GO + b] != 0.0
        voc, dt = cel[_C_VOC + b] - cel[_C_VRC + b], kin[_K_DT + b]  # behind the RC pairs
        i, radicand = cell_current_A(voc, r, kin[_K_PTR + b] * kin[_K_IEC + b])
        cel[_C_POWER + b] = (max(cel[_C_POWER + b], -radicand) if go & (radicand < 0.0)
                               else cel[_C_POWER + b])
        cel[_C_MIN_V + b] = min(cel[_C_MIN_V + b], voc - r * i) if go \
            else cel[_C_MIN_V + b]
        cel[_C_PEAK_I + b] = max(cel[_C_PEAK_I + b], i) if go else cel[_C_PEAK_I + b]
        soc = cel[_C_SOC + b] - i * dt * inv_cap
        cel[_C_SOC + b] = soc if go else cel[_C_SOC + b]
        cel[_C_LOW + b] = min(cel[_C_LOW + b], soc) if go else cel[_C_LOW + b]
        cel[_C_CUR + b], cel[_C_VT + b] = i, voc - r * i
        left += _next_ocv(cel, b)
    return left


@njit(cache=True, error_model="numpy", inline="always")
def _charge(kin, cel, n, r, inv_cap, i_charge_max, v_charge_max):
    """A scenario's cells ``cel`` in a braking step: regenerative charging, up to
    ``i_charge_max`` and the current that keeps the terminal voltage at ``v_charge_max``
    (:func:`_discharge`)."""
    left = 0
    for b in range(n):
        go = kin[_K_GO + b] != 0.0
        voc, dt, cells = cel[_C_VOC + b] - cel[_C_VRC + b], kin[_K_DT + b], kin[_K_CELLS + b]
        i = -min(min(i_charge_max, kin[_K_PREG + b] / (cells * voc)),
                 regen_current_limit_A(voc, r, v_charge_max))
        cel[_C_E_IN + b] = cel[_C_E_IN + b] - cells * (voc - r * i) * i * dt if go \
            else cel[_C_E_IN + b]
        soc = cel[_C_SOC + b] - i * dt * inv_cap
        cel[_C_SOC + b] = soc if go else cel[_C_SOC + b]
        cel[_C_CUR + b], cel[_C_VT + b] = i, voc - r * i
        left += _next_ocv(cel, b)
    return left


@njit(cache=True, error_model="numpy", inline="always")
def _heat(kin, cel, n, r, g_th, t_coolant, heat_capacity):
    """A scenario's cells' temperature (``cel``) at the end of the step: the heat of R and
    of the RC pairs at the step's start."""
    for b in range(n):
        go = kin[_K_GO + b] != 0.0
        t = cell_temperature_C(cel[_C_TEMP + b], cel[_C_CUR + b], r, kin[_K_DT + b], g_th,
                               t_coolant, heat_capacity, cel[_C_QRC + b])
        cel[_C_TEMP + b] = t if go else cel[_C_TEMP + b]
        cel[_C_PEAK_T + b] = max(cel[_C_PEAK_T + b], t) if go else cel[_C_PEAK_T + b]


@njit(cache=True, error_model="numpy", inline="always")
def _relax(kin, cel, n, rc_r, rc_tau, n_rc):
    """A scenario's cells' RC pairs (``cel``) at the end of the step, at the step's current
    (:func:`hlevo.physics.rc_voltage_V`, exact for a current held over the step): each
    pair's voltage, their sum and their heat ``sum v_i^2 / R_i`` for the next step; the
    heat they gave this one."""
    for b in range(n):
        go = kin[_K_GO + b] != 0.0
        cel[_C_QSTEP + b] = cel[_C_QRC + b] if go else 0.0
        cel[_C_VRC + b], cel[_C_QRC + b] = 0.0, 0.0
    for k in range(n_rc):  # pair by pair, each a SIMD loop over the designs
        r, tau, row = rc_r[k], rc_tau[k], _C_V1 + k * BLOCK
        for b in range(n):
            go = kin[_K_GO + b] != 0.0
            v = rc_voltage_V(cel[row + b], cel[_C_CUR + b], r, tau, kin[_K_DT + b])
            v = v if go else cel[row + b]
            cel[row + b] = v
            cel[_C_VRC + b] += v
            cel[_C_QRC + b] += v * v / r


@njit(cache=True, error_model="numpy")
def simulate_block(p, d, bounds, mode, out):
    """Simulate the designs ``d`` (:class:`Designs`, at most BLOCK rows) side by side, step
    by step, for each scenario ``s`` of the cell (0: new; 1: end of life, when
    ``p.n_scenarios`` is 2; ``p`` the :class:`Params`): the motion is the same in both, the
    cells' current, SoC and temperature are each scenario's.

    Fills ``out`` (:class:`Results`): ``raw[b, s]`` (see RAW), ``viol[b, s]`` (see
    VIOLATIONS) and, if its last axis is not empty, ``trace[b, s]`` (TRACE x n_steps,
    end-of-step values).

    With ``mode`` ACCEL the accelerations ``d.accel`` are given. Otherwise each propelled
    step's is decoded first, from the state the step starts in (the worst cell's, the last
    scenario: its current is the larger), and written to ``d.accel[b, j]`` (``a_lo`` from
    where a capsule stops) unless ``d.accel`` has no columns, so that one pass decodes and
    simulates. With ``top`` the largest acceleration in ``[a_lo[j], a_hi[j]]`` (``bounds``,
    :class:`Bounds`) whose cell current is within a share of I_max and the current that
    keeps the terminal voltage at ``bounds.v_cutoff_V``, and whose traction power and thrust
    are within the propulsion's ratings (:func:`_largest_accel`), by ``mode``:

    * SHARE: ``top`` at ``d.share[b, j] * I_max`` where the share is positive, elsewhere
      ``a_lo[j]`` (current-limited arcs);
    * BLEND: ``a_lo + share (top - a_lo)``, ``top`` at I_max: the share of the way from
      the lower bound to the largest acceleration the limits allow;
    * FRACTIONS: ``d.accel`` holds a design on entry; it is clipped to ``[a_lo, top]`` and
      ``d.share`` receives its BLEND shares, so that BLEND gives it back;
    * ARCS: SHARE of the shares that ``d.share[b]`` holds as arcs, three numbers each: the
      first propelled step, the step after the last (whole numbers) and the share; where
      arcs overlap, the larger share (the shares are never written out: a population's
      would be a large array written and read every generation).

    The propelled steps (:func:`_propelled_steps`), then the braking zone's
    (:func:`_braking_steps`), each step as SIMD loops over the block's designs
    (:func:`_decode_lanes`, :func:`_propel` or :func:`_brake`, :func:`_discharge` or
    :func:`_charge` with the next step's OCV, :func:`_heat`); a few designs' table lookups
    (:func:`_look_up`) and the trace (:func:`_record`) go design by design.
    """
    n, n_scen = out.raw.shape[0], p.n_scenarios
    kin, cells, dec = np.zeros(_N_K), np.zeros((n_scen, _N_C)), np.zeros(_N_D)
    _start(p, d, kin, cells, n)
    _propelled_steps(p, d, bounds, mode, out, kin, cells, dec, n)
    _braking_steps(p, bounds, out, kin, cells, n)
    _results(p, kin, cells, out.raw, out.viol, n, bounds.a_lo.shape[0])


@njit(cache=True, error_model="numpy", inline="always")
def _start(p, d, kin, cells, n):
    """The state ``kin`` and ``cells`` (:func:`simulate_block`) of the ``n`` designs ``d`` at
    rest at the station: moving, the SoC at ``p.soc_start`` and its OCV, the cell
    temperature at ``p.t_start_C`` (its peak NaN where it is not modelled)."""
    thermal = p.heat_capacity_J_K > 0.0
    for b in range(n):
        kin[_K_MASS + b], kin[_K_CELLS + b] = d.mass_kg[b], d.n_cells[b]
        kin[_K_IEC + b] = 1.0 / (p.efficiency * d.n_cells[b])  # pack traction -> cell power
        kin[_K_GO + b], kin[_K_STEPS + b], kin[_K_W + b] = 1.0, p.n_steps, -1.0
        for s in range(p.n_scenarios):
            cel = cells[s]
            cel[_C_SOC + b], cel[_C_LOW + b], cel[_C_TEMP + b] = p.soc_start, p.soc_start, \
                p.t_start_C
            cel[_C_PEAK_T + b] = p.t_start_C if thermal else np.nan
            _segment(cel, b, p.ocv_soc, p.ocv_V, p.ocv_slope)
            cel[_C_MIN_V + b] = cel[_C_VOC + b]  # at rest


# _propelled_steps and _braking_steps take the records once a block, and their steps call
# helpers of a few arrays: each array an inlined helper takes costs its reference count's
# increment and decrement, atomic, at every call (tens of ns a step, 3x the time of a
# design of one block).


@njit(cache=True, error_model="numpy", inline="always")
def _propelled_steps(p, d, bounds, mode, out, kin, cells, dec, n):
    """The propelled steps of :func:`simulate_block` (its arguments, and its state ``kin``,
    ``cells`` and the decoding's ``dec`` of the ``n`` designs): each step's accelerations,
    given or decoded by ``mode`` (written to ``d.accel`` unless it has no columns, and in
    FRACTIONS the shares to ``d.share``), the motion and each scenario's cells."""
    accel, share, a_lo, a_hi, trace = d.accel, d.share, bounds.a_lo, bounds.a_hi, out.trace
    ocv_soc, ocv_v, ocv_slope = p.ocv_soc, p.ocv_V, p.ocv_slope
    n_prop, n_scen, dx, c = a_lo.shape[0], p.n_scenarios, p.dx_m, p.half_rho_s_cd_kg_m
    record, thermal, inv_eta = trace.shape[3] > 0, p.heat_capacity_J_K > 0.0, 1.0 / p.efficiency
    r_worst = p.eol_r_cell_ohm if n_scen > 1 else p.r_cell_ohm
    decode = mode != ACCEL
    keep = accel.shape[1] > 0  # the decoded accelerations are wanted
    arcs = mode == ARCS
    mode = SHARE if arcs else mode
    given = accel if mode == ACCEL or mode == FRACTIONS else share  # read a tile at a time
    tile = np.zeros((_TILE, BLOCK))
    worst = cells[n_scen - 1]
    resistance = np.array((p.r_cell_ohm, p.eol_r_cell_ohm))  # each scenario's cell
    inv_capacity = 1.0 / np.array((p.capacity_As, p.eol_capacity_As))
    for j in range(min(n_prop, p.n_steps)):
        t = j % _TILE
        if t == 0:  # the next tile of the designs' accelerations or shares
            _load_tile(tile, given, n, j, n_prop, arcs)
        lo, hi = a_lo[j], a_hi[j]
        if decode:
            wanted = 0  # designs with a positive share (the rest: lo)
            for b in range(n):
                kin[_K_ACC + b] = lo
                wanted += tile[t, b] > 0.0
            if hi > lo and (wanted or mode == FRACTIONS):
                _decode_lanes(kin, worst, dec, tile, t, n, lo, hi, mode, r_worst, dx, c,
                              p.i_max_A, p.p_traction_max_W, p.thrust_max_N, bounds.v_cutoff_V)
            if keep or mode == FRACTIONS:  # design by design: accel[b], share[b]
                for b in range(n):
                    if keep:
                        accel[b, j] = kin[_K_ACC + b]
                    if mode == FRACTIONS:
                        share[b, j] = dec[_D_SHARE + b] if hi > lo and \
                            dec[_D_CASE + b] != 0.0 else 0.0
        else:
            for b in range(n):
                kin[_K_ACC + b] = tile[t, b]
        if j == 0:
            for b in range(n):
                kin[_K_PEAK_A + b] = kin[_K_ACC + b]
        _propel(kin, n, j, dx, c, inv_eta)
        for s in range(n_scen):  # the cells, scenario by scenario
            cel, r = cells[s], resistance[s]
            if _discharge(kin, cel, n, r, inv_capacity[s]):
                _look_up(cel, n, ocv_soc, ocv_v, ocv_slope)
            if thermal:
                _heat(kin, cel, n, r, p.g_th_W_K, p.t_coolant_C, p.heat_capacity_J_K)
            if p.n_rc:
                _relax(kin, cel, n, p.rc_r_ohm[s], p.rc_tau_s, p.n_rc)
        if record:
            _record(trace, kin, cells, n, j, dx, thermal, resistance)


@njit(cache=True, error_model="numpy", inline="always")
def _braking_steps(p, bounds, out, kin, cells, n):
    """The braking zone's steps of :func:`simulate_block` (:func:`_propelled_steps`): the
    SoC at its start, uniform deceleration from v_q to rest, regenerative charging."""
    ocv_soc, ocv_v, ocv_slope, trace = p.ocv_soc, p.ocv_V, p.ocv_slope, out.trace
    n_prop, n_steps, n_scen, dx = bounds.a_lo.shape[0], p.n_steps, p.n_scenarios, p.dx_m
    record, thermal = trace.shape[3] > 0, p.heat_capacity_J_K > 0.0
    new, worst = cells[0], cells[n_scen - 1]
    resistance = np.array((p.r_cell_ohm, p.eol_r_cell_ohm))  # each scenario's cell
    inv_capacity = 1.0 / np.array((p.capacity_As, p.eol_capacity_As))
    for j in range(n_prop, n_steps):
        if j == n_prop:  # braking zone: uniform deceleration from v_q to rest
            for b in range(n):
                new[_C_CRUISE + b], worst[_C_CRUISE + b] = new[_C_SOC + b], worst[_C_SOC + b]
                kin[_K_ACC + b] = -kin[_K_V + b] * kin[_K_V + b] / (2.0 * (n_steps - n_prop) * dx)
        _brake(kin, n, j, j == n_steps - 1, dx, p.half_rho_s_cd_kg_m, p.efficiency)
        for s in range(n_scen):  # the cells, scenario by scenario
            cel, r = cells[s], resistance[s]
            if _charge(kin, cel, n, r, inv_capacity[s], p.i_charge_max_A, p.v_charge_max_V):
                _look_up(cel, n, ocv_soc, ocv_v, ocv_slope)
            if thermal:
                _heat(kin, cel, n, r, p.g_th_W_K, p.t_coolant_C, p.heat_capacity_J_K)
            if p.n_rc:
                _relax(kin, cel, n, p.rc_r_ohm[s], p.rc_tau_s, p.n_rc)
        if record:
            _record(trace, kin, cells, n, j, dx, thermal, resistance)


@njit(cache=True, error_model="numpy", inline="always")
def _load_tile(tile, given, n, j, n_prop, arcs):
    """The ``n`` designs' values ``given`` (accelerations or shares, or with ``arcs`` their
    arcs: :func:`_arcs_tile`) of the propelled steps from ``j`` on into ``tile``, step by
    design."""
    for b in range(n):
        if arcs:
            _arcs_tile(tile, b, given[b], j)
        else:
            for k in range(min(_TILE, n_prop - j)):
                tile[k, b] = given[b, j + k]


@njit(cache=True, error_model="numpy", inline="always")
def _record(trace, kin, cells, n, j, dx, thermal, resistance):
    """Step ``j``'s end-of-step values (TRACE) of the designs still moving into ``trace``
    (designs, scenarios, TRACE, steps), design by design; the temperature NaN unless
    ``thermal``; the step's heat from each scenario's ``resistance`` and its RC pairs'."""
    for b in range(n):
        if kin[_K_GO + b] != 0.0:
            for s in range(cells.shape[0]):
                cel = cells[s]
                trace[b, s, 0, j] = (j + 1) * dx
                trace[b, s, 1, j] = kin[_K_TIME + b]
                trace[b, s, 2, j] = kin[_K_V + b]
                trace[b, s, 3, j] = kin[_K_ACC + b]
                trace[b, s, 4, j] = kin[_K_PTR + b]
                trace[b, s, 5, j] = cel[_C_CUR + b]
                trace[b, s, 6, j] = cel[_C_VT + b]
                trace[b, s, 7, j] = cel[_C_SOC + b]
                trace[b, s, 8, j] = cel[_C_TEMP + b] if thermal else np.nan
                i = cel[_C_CUR + b]
                trace[b, s, 9, j] = i * i * resistance[s] + cel[_C_QSTEP + b]


@njit(cache=True, error_model="numpy", inline="always")
def _results(p, kin, cells, raw, viol, n, n_prop):
    """The ``n`` designs' raw results ``raw`` (designs, scenarios, RAW) and violations
    ``viol`` (designs, scenarios, VIOLATIONS) from the state at the trip's end (``kin``,
    ``cells``; ``n_prop`` propelled steps)."""
    thermal = p.heat_capacity_J_K > 0.0
    for b in range(n):  # (loops: a slice assignment compiles its error messages, seconds)
        arrived = kin[_K_GO + b] != 0.0
        for s in range(p.n_scenarios):
            cel, out = cells[s], raw[b, s]
            out[_A2], out[_PEAK_V], out[_PEAK_A] = \
                np.sqrt(kin[_K_A2 + b]), kin[_K_PEAK_V + b], kin[_K_PEAK_A + b]
            out[_PEAK_P], out[_PEAK_F], out[_E_OUT] = \
                kin[_K_PEAK_P + b], kin[_K_PEAK_F + b], kin[_K_E_OUT + b]
            out[_SUM_V], out[_TIME] = kin[_K_SUM_V + b], kin[_K_TIME + b]
            out[_ARRIVED], out[_STEPS] = 1.0 if arrived else 0.0, kin[_K_STEPS + b]
            out[_PEAK_I], out[_MIN_V] = cel[_C_PEAK_I + b], cel[_C_MIN_V + b]
            out[_PEAK_T], out[_E_IN] = cel[_C_PEAK_T + b], cel[_C_E_IN + b]
            out[_SOC_FINAL] = cel[_C_SOC + b]
            # stopped before braking: the SoC where it stopped
            out[_SOC_CRUISE] = cel[(_C_SOC if out[_STEPS] <= n_prop else _C_CRUISE) + b]
            for k in range(viol.shape[2]):
                viol[b, s, k] = 0.0
            viol[b, s, _POWER] = cel[_C_POWER + b]
            viol[b, s, _SPEED] = max(0.0, out[_PEAK_V] - p.v_max_m_s)
            viol[b, s, _CURRENT] = max(0.0, out[_PEAK_I] - p.i_max_A)
            viol[b, s, _SOC] = max(0.0, p.soc_min - cel[_C_LOW + b])
            if p.time_limit == TRIP:
                viol[b, s, _T_TRIP] = (max(0.0, p.v_mean_min_m_s - p.n_steps * p.dx_m
                                           / out[_TIME]) if arrived else p.v_mean_min_m_s)
            else:
                viol[b, s, _T_AVG] = (max(0.0, p.v_mean_min_m_s - out[_SUM_V] / p.n_steps)
                                      if arrived else p.v_mean_min_m_s)
            viol[b, s, _P_RATED] = max(0.0, out[_PEAK_P] - p.p_traction_max_W)
            viol[b, s, _F_RATED] = max(0.0, out[_PEAK_F] - p.thrust_max_N)
            viol[b, s, _V_CUT] = max(0.0, p.v_cutoff_V - out[_MIN_V])
            if thermal:
                viol[b, s, _TEMP] = max(0.0, out[_PEAK_T] - p.t_max_C)


@njit(cache=True, error_model="numpy")
def _arcs_tile(tile, b, arcs, j):
    """Design ``b``'s shares of the tile from step ``j`` on, from its ``arcs`` (ARCS mode of
    :func:`simulate_block`): 0 off every arc, the larger share where arcs overlap."""
    for k in range(_TILE):
        tile[k, b] = 0.0
    for q in range(0, arcs.shape[0], 3):
        for k in range(max(int(arcs[q]), j), min(int(arcs[q + 1]), j + _TILE)):
            tile[k - j, b] = max(tile[k - j, b], arcs[q + 2])


@njit(cache=True, error_model="numpy", inline="always")
def _decode_lanes(kin, worst, dec, tile, t, n, lo, hi, mode, r_worst, dx, half_rho_s_cd,
                  i_max, p_tr_max, f_max, v_cutoff):
    """The accelerations of propelled step ``t`` of a tile (``hi > lo``) by ``mode``
    (:func:`simulate_block`) of every moving design with a positive share ``tile[t, b]``
    (in FRACTIONS every moving design; the rest keep ``lo``) side by side, into ``kin``:
    :func:`_largest_accel`'s steps as SIMD loops, the same bits. The caps and the upper
    bound's fit of every design; Newton's iterations on the designs whose power's root is
    wanted, until the last one converges; its fit. Design by design only the first guesses
    (a cube root) and the rare root that rounding put over a cap."""
    roots = 0
    for b in range(n):
        given, v, m = tile[t, b], kin[_K_V + b], kin[_K_MASS + b]
        p_max, f_cap = _caps(given if mode == SHARE else 1.0, worst[_C_VOC + b] - worst[_C_VRC + b],
                             kin[_K_IEC + b], r_worst, i_max, p_tr_max, f_max, v_cutoff)
        wanted = (kin[_K_GO + b] != 0.0) & ((mode == FRACTIONS) | (given > 0.0))
        case = 0.0 if not wanted else (
            1.0 if _fits(hi, v, m, dx, half_rho_s_cd, p_max, f_cap) else
            2.0 if p_max <= 0.0 else 3.0)
        k, c1, c0, q = _cubic(v, m, dx, half_rho_s_cd, p_max)
        dec[_D_P_MAX + b], dec[_D_F_CAP + b], dec[_D_CASE + b] = p_max, f_cap, case
        dec[_D_K + b], dec[_D_C1 + b], dec[_D_C0 + b], dec[_D_Q + b] = k, c1, c0, q
        dec[_D_W + b], dec[_D_ON + b] = kin[_K_W + b], 1.0 if case == 3.0 else 0.0
        roots += case == 3.0
    if roots:
        for b in range(n):
            if dec[_D_CASE + b] == 3.0:
                dec[_D_W + b] = _first_guess(dec[_D_W + b], kin[_K_V + b], dec[_D_K + b],
                                             dec[_D_Q + b], dec[_D_P_MAX + b])
        for _ in range(60):
            going = 0
            for b in range(n):
                w, on = dec[_D_W + b], dec[_D_ON + b] != 0.0
                step = _newton(w, kin[_K_V + b], dec[_D_K + b], dec[_D_C1 + b], dec[_D_C0 + b])
                x = w - step
                on = on & (not (abs(step) <= 1e-15 * abs(x)))
                dec[_D_W + b] = x if dec[_D_ON + b] != 0.0 else w
                dec[_D_ON + b] = 1.0 if on else 0.0
                going += on
            if not going:
                break
        for b in range(n):
            v, m, f_cap = kin[_K_V + b], kin[_K_MASS + b], dec[_D_F_CAP + b]
            a = _root_accel(dec[_D_W + b], v, m, dx, half_rho_s_cd, f_cap, lo, hi)
            dec[_D_TOP + b] = a
            dec[_D_OK + b] = 1.0 if (a > lo) & _fits(a, v, m, dx, half_rho_s_cd,
                                                     dec[_D_P_MAX + b], f_cap) else 0.0
        for b in range(n):  # rounding put it over: down to the first that passes
            if dec[_D_CASE + b] == 3.0 and dec[_D_OK + b] == 0.0:
                dec[_D_TOP + b] = _back_off(dec[_D_TOP + b], lo, kin[_K_V + b],
                                            kin[_K_MASS + b], dx, half_rho_s_cd,
                                            dec[_D_P_MAX + b], dec[_D_F_CAP + b])
    for b in range(n):
        case = dec[_D_CASE + b]
        top = hi if case == 1.0 else lo if case == 2.0 else dec[_D_TOP + b]
        a, dec[_D_SHARE + b] = _decoded(mode, tile[t, b], lo, top)
        kin[_K_ACC + b] = a if case != 0.0 else kin[_K_ACC + b]
        kin[_K_W + b] = dec[_D_W + b] if case == 3.0 else kin[_K_W + b]


@njit(cache=True, error_model="numpy", inline="always")
def _decoded(mode, given, lo, top):
    """The acceleration of a step of largest acceleration ``top`` by ``mode``
    (:func:`simulate_block`) from ``given``, and in FRACTIONS its share (else 0)."""
    if mode == SHARE:
        return top, 0.0
    if mode == BLEND:
        return lo + min(given, 1.0) * (top - lo), 0.0
    a = min(max(given, lo), top)  # FRACTIONS: the given design, within [lo, top]
    return a, (a - lo) / (top - lo) if top > lo else 0.0


@njit(cache=True, nogil=True, error_model="numpy")
def _blocks(first, last, p, d, bounds, mode, raw, viol):
    """:func:`batch`'s blocks ``first`` to ``last`` (excluded), one after the other on the
    calling thread, which releases the GIL."""
    no_trace = np.empty((BLOCK, p.n_scenarios, _N_TRACE, 0))
    n = raw.shape[0]
    for blk in range(first, last):
        lo, hi = blk * BLOCK, min(n, (blk + 1) * BLOCK)
        simulate_block(p, Designs(d.accel[lo:hi], d.n_cells[lo:hi], d.mass_kg[lo:hi],
                                  d.share[lo:hi]),
                       bounds, mode, Results(raw[lo:hi], viol[lo:hi], no_trace))


def batch(p: Params, d: Designs, bounds: Bounds, mode: int, raw, viol) -> None:
    """Simulate every design ``d`` (row of ``raw`` and ``viol``: designs, scenarios,
    columns), BLOCK designs a block, the blocks in :func:`threads` contiguous ranges side by
    side; ``d.accel`` is (designs, propelled steps). ``p``, ``bounds`` and ``mode`` are
    :func:`simulate_block`'s, without a trace: with ``mode`` SHARE, BLEND or ARCS the
    accelerations are decoded from ``d.share`` on the way, into ``d.accel`` unless it has no
    columns; with FRACTIONS ``d.accel`` is clipped and ``d.share`` receives its shares."""
    side_by_side(lambda blocks: _blocks(blocks.start, blocks.stop, p, d, bounds, mode, raw,
                                        viol), -(-len(d.n_cells) // BLOCK))

_threads = config.NUMBA_NUM_THREADS  # this process's kernel threads (set_threads)


def threads() -> int:
    """The threads this process's kernels run on: ``NUMBA_NUM_THREADS`` (by default the
    cores), unless :func:`set_threads` said fewer."""
    return _threads


def set_threads(n: int) -> None:
    """Run this process's kernels on ``n`` threads (1: on the calling thread alone), at
    most ``NUMBA_NUM_THREADS``."""
    global _threads
    _threads = max(1, min(int(n), config.NUMBA_NUM_THREADS))


@functools.cache
def _pool() -> ThreadPoolExecutor:
    """The threads beside the calling one (:func:`side_by_side`)."""
    return ThreadPoolExecutor(max(1, config.NUMBA_NUM_THREADS - 1))


os.register_at_fork(after_in_child=_pool.cache_clear)  # a forked process has no pool threads


def side_by_side(task, n: int) -> None:
    """``task(r)`` for ``range(n)`` cut into at most :func:`threads` contiguous ranges ``r``
    of sizes that differ by one at most, each on a thread of its own: the first on the
    calling thread, the others on the pool's. ``task`` calls a kernel that releases the GIL."""
    edges = np.linspace(0, n, min(n, threads()) + 1).astype(int)
    ranges = [range(a, b) for a, b in zip(edges[:-1], edges[1:])]
    others = [_pool().submit(task, r) for r in ranges[1:]]
    try:
        if ranges:
            task(ranges[0])
    finally:  # every range ended before the arrays are used again, or the error raised
        for done in others:
            done.result()


#: Share of the requested current that a current-limited step aims at, and of the
#: propulsion's ratings: a decoded step stays this far below each limit, so that the
#: design stays feasible however its accelerations are simulated again (alone, with a
#: trace, or with the other cell's state).
CURRENT_MARGIN = 1.0 - 1e-9


@njit(cache=True, error_model="numpy")
def _demand(a, v_prev, mass, dx, half_rho_s_cd):
    """Thrust [N] and traction power [W] of acceleration ``a`` from ``v_prev`` (both grow
    with ``a``), computed as in :func:`simulate_block`."""
    v = step_speed_m_s(v_prev, a, dx)
    f = thrust_N(mass, a, v, half_rho_s_cd)
    return f, f * v


@njit(cache=True, error_model="numpy")
def _caps(share, voc, inv_eta_cells, r_cell, i_max, p_tr_max, f_max, v_cutoff):
    """The traction power [W] and thrust [N] a decoded step may take: the power at
    ``share * I_max`` or the cut-off's current from OCV ``voc``, within the ratings, each
    CURRENT_MARGIN below its limit."""
    cur = min(min(share, 1.0) * i_max, (voc - v_cutoff) / r_cell) * CURRENT_MARGIN
    return (min((voc - r_cell * cur) * cur / inv_eta_cells, p_tr_max * CURRENT_MARGIN),
            f_max * CURRENT_MARGIN)


@njit(cache=True, error_model="numpy")
def _fits(a, v, mass, dx, half_rho_s_cd, p_max, f_cap):
    """Whether acceleration ``a`` from speed ``v`` keeps the caps (:func:`_caps`)."""
    f, p = _demand(a, v, mass, dx, half_rho_s_cd)
    return (p <= p_max) & (f <= f_cap)


@njit(cache=True, error_model="numpy")
def _cubic(v, mass, dx, half_rho_s_cd, p_max):
    """``k`` and the coefficients ``c1``, ``c0`` of the traction power's cubic in the step's
    speed gain ``w`` less ``p_max`` (:func:`_largest_accel`), and ``q``."""
    k = 0.5 * mass / dx + half_rho_s_cd
    q = 0.5 * mass * v * v / dx
    return k, 3.0 * k * v * v - q, half_rho_s_cd * v * v * v - p_max, q


@njit(cache=True, error_model="numpy")
def _first_guess(w, v, k, q, p_max):
    """Newton's start on the power's cubic (:func:`_cubic`): the step before's root ``w``
    where there is one (the capsule moving), else ``sqrt(q / k) + (p_max / k)^(1/3) - v``."""
    return w if v > 0.0 and w >= 0.0 else math.sqrt(q / k) + math.pow(p_max / k, 1 / 3) - v


@njit(cache=True, error_model="numpy")
def _newton(w, v, k, c1, c0):
    """Newton's step on the power's cubic at ``w``."""
    return (((k * w + 3.0 * k * v) * w + c1) * w + c0) / ((3.0 * k * w + 6.0 * k * v) * w + c1)


@njit(cache=True, error_model="numpy")
def _root_accel(w, v, mass, dx, half_rho_s_cd, f_cap, lo, hi):
    """The acceleration of the power's root ``w``, within the thrust's cap and the bounds."""
    a_p = w * (2.0 * v + w) / (2.0 * dx)
    a_f = (f_cap - half_rho_s_cd * v * v) / (mass + 2.0 * half_rho_s_cd * dx)
    return min(max(min(a_p, a_f), lo), hi)


@njit(cache=True, error_model="numpy")
def _back_off(a, lo, v, mass, dx, half_rho_s_cd, p_max, f_cap):
    """``a`` moved down by growing steps to the first that keeps the caps (rounding had
    put it over), at least ``lo``."""
    back = 1e-15 * (abs(a) + abs(lo))
    while a > lo:
        if _fits(a, v, mass, dx, half_rho_s_cd, p_max, f_cap):
            return a
        a = max(lo, a - back)
        back *= 2.0
    return lo


@njit(cache=True, error_model="numpy")
def _largest_accel(lo, hi, share, v, voc, mass, dx, half_rho_s_cd, inv_eta_cells, r_cell,
                   i_max, p_tr_max, f_max, v_cutoff, guess):
    """The largest acceleration in ``[lo, hi]`` whose cell current from speed ``v`` and OCV
    ``voc`` is at most ``share * I_max`` and the cut-off's current, and whose traction power
    and thrust keep the propulsion's ratings; ``lo`` when even ``lo`` breaks one. Returns
    it and the power's root ``w`` below (``guess`` where it was not needed), the next
    step's ``guess`` (negative: none).

    In the step's speed gain ``w = u - v``, ``u = sqrt(v^2 + 2 a dx)`` its end speed, the
    thrust is ``c v^2 + a (m + 2 c dx)`` (``c = 1/2 rho S Cd``), which gives the thrust's cap
    in closed form, and the traction power is the cubic
    ``k w^3 + 3 k v w^2 + (3 k v^2 - q) w + c v^3`` with ``k = m / (2 dx) + c`` and
    ``q = m v^2 / (2 dx)``: increasing and convex for ``u > 0``, and with no cancellation
    of the large terms ``m v^2 / dx`` (in ``u`` they cancel, and ``a`` from ``u^2 - v^2``
    loses eight digits at cruise speed). The power's cap is its root, by Newton's method
    from ``guess`` (the step before's root: a few iterations) or from
    ``sqrt(q / k) + cbrt(p / k)`` above it; from below the root its first iterate lands
    above, from there it converges monotonically. The result is checked as
    :func:`simulate_block` computes it and moved down by a few ulps where rounding put it
    over."""
    p_max, f_cap = _caps(share, voc, inv_eta_cells, r_cell, i_max, p_tr_max, f_max, v_cutoff)
    if _fits(hi, v, mass, dx, half_rho_s_cd, p_max, f_cap):
        return hi, guess
    if p_max <= 0.0:  # no current at all: lo (a zone's a_min >= 0 draws power too)
        return lo, guess
    k, c1, c0, q = _cubic(v, mass, dx, half_rho_s_cd, p_max)
    # c1 > 0 for v > 0: the cubic rises from w = 0 on
    w = _first_guess(guess, v, k, q, p_max)
    for _ in range(60):
        step = _newton(w, v, k, c1, c0)
        w -= step
        if abs(step) <= 1e-15 * abs(w):
            break
    a = _root_accel(w, v, mass, dx, half_rho_s_cd, f_cap, lo, hi)
    return _back_off(a, lo, v, mass, dx, half_rho_s_cd, p_max, f_cap), w


# Forward-mode derivatives of the BLEND pass: the edge stage's gradients.
#
# The edge stage's gradient method needs every result of a design of the edge family
# (hlevo.model.spaces.BlendSpace) differentiated by each of its genes. Forward differences
# simulate the design once per gene; blend_tangents simulates it once and carries, next to
# each state of the step loop (speed, each cell's SoC and temperature), its derivative by
# every gene: a vector over the genes, updated by the chain rule of the step's equations
# (docs/model.md), several genes per instruction. Its values are simulate_block's in BLEND
# mode, the same operations on the same numbers: the same bits (tests/test_tangent.py).
#
# At a kink (a step's limit changing from the traction power to the thrust or the zone's
# bound, the OCV table's next segment, regeneration's limits) the derivatives are those of
# the side the design is on. The root w of the power's cubic is
# differentiated implicitly: dw = (dp_max - dP/dv dv) / P'(w). A peak that several steps
# tie for (the current held at its limit) has, as a forward difference sees it, the largest
# of their derivatives, and a difference stepping down the smallest.

_N_RAW = len(RAW)
#: Relative distance within which a step's value ties with the peak so far: the decoded
#: steps that hold a limit hold it to rounding (the current at I_max) or to
#: 1 - CURRENT_MARGIN of the step's headroom (the terminal voltage at the cut-off: 1e-10 of
#: it from step to step), far below what a forward difference's step of 1e-6 moves.
TIE = 1e-8
#: The results that are maxima over the steps (``min_voltage``, the one minimum, apart).
_MAXIMA = (_PEAK_V, _PEAK_A, _PEAK_P, _PEAK_F, _PEAK_I, _PEAK_T)


@njit(cache=True, error_model="numpy")
def _versus(x, peak):
    """2: ``x`` is a new maximum; 1: it ties with ``peak`` (:data:`TIE`); 0: below."""
    if x > peak + TIE * abs(peak):
        return 2.0
    return 1.0 if x >= peak - TIE * abs(peak) else 0.0


@njit(cache=True, error_model="numpy")
def _merge(flag, d, high, low):
    """A peak's derivatives ``high`` and ``low`` (genes,), the largest and the smallest of
    the steps that tie for it, after a step of derivatives ``d`` that is a new peak
    (``flag`` 2), ties with it (1) or neither (0)."""
    if flag == 2.0:
        for g in range(d.shape[0]):
            high[g] = low[g] = d[g]
    elif flag == 1.0:
        for g in range(d.shape[0]):
            high[g], low[g] = max(high[g], d[g]), min(low[g], d[g])


@njit(cache=True, error_model="numpy")
def _top_slopes(lo, hi, top, w, v, voc, mass, dx, half_rho_s_cd, inv_eta_cells, r_cell, i_max,
                p_tr_max, f_max, v_cutoff):
    """``(d top / d v, d top / d voc)`` of :func:`_largest_accel`'s ``top``
    (share 1) and its power's root ``w``: zero where ``top`` is a zone's bound; the thrust
    cap's slope where that binds; else the power cap's, ``w`` differentiated implicitly."""
    if top >= hi or top <= lo:
        return 0.0, 0.0
    c = half_rho_s_cd
    a_p = w * (2.0 * v + w) / (2.0 * dx)
    a_f = (f_max * CURRENT_MARGIN - c * v * v) / (mass + 2.0 * c * dx)
    if a_f < a_p:
        return -2.0 * c * v / (mass + 2.0 * c * dx), 0.0
    by_cutoff = (voc - v_cutoff) / r_cell < i_max
    cur = ((voc - v_cutoff) / r_cell if by_cutoff else i_max) * CURRENT_MARGIN
    dcur = CURRENT_MARGIN / r_cell if by_cutoff else 0.0
    p_cell = (voc - r_cell * cur) * cur / inv_eta_cells
    dp_max = 0.0
    if p_cell <= p_tr_max * CURRENT_MARGIN:
        dp_max = ((1.0 - r_cell * dcur) * cur + (voc - r_cell * cur) * dcur) / inv_eta_cells
    k = 0.5 * mass / dx + c
    q = 0.5 * mass * v * v / dx
    dp_dw = (3.0 * k * w + 6.0 * k * v) * w + 3.0 * k * v * v - q
    dp_dv = (3.0 * k * w + 6.0 * k * v - mass * v / dx) * w + 3.0 * c * v * v
    if dp_dw <= 0.0:
        return 0.0, 0.0
    da_dw = (v + w) / dx
    return da_dw * (-dp_dv / dp_dw) + w / dx, da_dw * dp_max / dp_dw


@njit(cache=True, error_model="numpy")
def _copy(src, dst):
    """``dst[:] = src`` as a loop (a slice assignment compiles its shape checks' error
    messages: seconds of compilation)."""
    for g in range(src.shape[0]):
        dst[g] = src[g]


@njit(cache=True, nogil=True, error_model="numpy")
def blend_tangents(p, blend, bounds, g0, raw, draw, scratch):
    """One design of BLEND shares ``blend`` (:class:`Blend`: step j's share
    ``u[left[j]] (1 - weight[j]) + u[right[j]] weight[j]`` of its genes ``u``, clipped to
    [0, 1]; ``down``: the genes differentiated from below, at a tie for a peak): fills
    ``raw`` (scenarios, RAW) with its raw results, as :func:`simulate_block` computes them,
    and ``draw`` (genes, scenarios, RAW) with their derivatives by the genes ``g0, g0 + 1,
    ...``, one row each (``p`` and ``bounds`` as :func:`batch` takes them; the limits are
    not checked here). ``raw`` and the scratch arrays come in zeroed, from the caller
    (allocating or filling an array here compiles its error messages: seconds of
    compilation): ``scratch`` (:class:`Tangents`).

    By concern, each helper called once, the steps' loops within: the state at the station
    (:func:`_tangent_start`), the propelled steps (:func:`_propelled_tangents`), the braking
    zone's (:func:`_braking_tangents`), the results (:func:`_tangent_results`). Helpers of
    arrays that each step called took 5 times as long (each array an inlined helper takes
    costs two atomic reference counts a call; :func:`_propelled_steps`): within the steps
    only helpers of scalars (:func:`_blend_accel`, :func:`_step_slopes`, :func:`_peak`,
    :func:`_discharge_slopes`, :func:`_charge_slopes`, :func:`_heating`), loops over the
    genes free of reference counts (:func:`_motion_tangent`, :func:`_cell_tangent`) and the
    peaks' :func:`_merge`, as before the split."""
    _tangent_start(p, raw, scratch)
    vp, moving = _propelled_tangents(p, blend, bounds, g0, raw, scratch)
    n_prop = bounds.a_lo.shape[0]
    if moving and n_prop < p.n_steps:
        moving = _braking_tangents(p, blend.n_cells, blend.mass_kg, n_prop, raw, scratch, vp)
    _tangent_results(p.n_scenarios, blend.down, g0, n_prop, moving, raw, draw, scratch)


@njit(cache=True, error_model="numpy", inline="always")
def _tangent_start(p, raw, scratch):
    """:func:`blend_tangents`'s design at rest at the station: each cell's SoC at
    ``p.soc_start`` (``scratch.cells[0]``), in the OCV table's last segment, its temperature
    at ``p.t_start_C`` [degC] (``cells[1]``); in ``raw`` the OCV at rest [V] as the lowest
    terminal voltage so far, the start temperature as the peak (NaN where it is not
    modelled), and all ``p.n_steps`` steps done (until the capsule stops)."""
    soc, temp, seg, last = scratch.cells[0], scratch.cells[1], scratch.seg, p.ocv_soc.shape[0] - 1
    v_rest = ocv_V(p.soc_start, p.ocv_soc, p.ocv_V, p.ocv_slope, last - 1)[0]
    for s in range(p.n_scenarios):
        soc[s], temp[s], seg[s] = p.soc_start, p.t_start_C, last - 1
        raw[s, _MIN_V] = v_rest
        raw[s, _PEAK_T] = p.t_start_C if p.heat_capacity_J_K > 0.0 else np.nan
    raw[0, _STEPS] = p.n_steps


@njit(cache=True, error_model="numpy", inline="always")
def _propelled_tangents(p, blend, bounds, g0, raw, scratch):
    """:func:`blend_tangents`'s propelled steps from rest: each step's BLEND acceleration
    (:func:`_blend_accel`), the motion and each cell's current, SoC and temperature, their
    derivatives by the genes carried alongside (``scratch``, :class:`Tangents`), into ``raw``
    and ``scratch.dres`` the sums and peaks so far (``dlow``: the smallest of a tie). Returns
    the end speed [m/s] and whether the capsule still moves (else ``raw[0, _STEPS]``)."""
    u, _, left, right, wts, n_cells, mass = blend
    dres, dlow, tan, cell_tan, cells, seg = scratch
    dx, c, n_scen, ocv_soc, ocv_slope = p.dx_m, p.half_rho_s_cd_kg_m, p.n_scenarios, \
        p.ocv_soc, p.ocv_slope
    n_g, worst, last, thermal = dres.shape[2], n_scen - 1, ocv_soc.shape[0] - 1, \
        p.heat_capacity_J_K > 0.0
    inv_eta, inv_eta_cells = 1.0 / p.efficiency, 1.0 / (p.efficiency * n_cells)
    rs, inv_caps = (p.r_cell_ohm, p.eol_r_cell_ohm), (1.0 / p.capacity_As, 1.0 / p.eol_capacity_As)
    heat_p = (p.g_th_W_K, p.t_coolant_C, p.heat_capacity_J_K)
    soc, temp, vocs, slopes, dsoc, dtemp = cells[0], cells[1], cells[2], cells[3], \
        cell_tan[0], cell_tan[1]
    dv, da, dvn, df, dp, di, dvt = tan[0], tan[1], tan[3], tan[6], tan[7], tan[8], tan[9]
    vp, w_top = 0.0, -1.0
    for j in range(min(bounds.a_lo.shape[0], p.n_steps)):
        for s in range(n_scen):  # each cell's OCV at the step's start, and its slope
            vocs[s], seg[s] = ocv_V(soc[s], ocv_soc, p.ocv_V, ocv_slope, seg[s])
            slopes[s] = ocv_slope[seg[s]] if ocv_soc[0] < soc[s] < ocv_soc[last] else 0.0
        share = min(max(u[left[j]] * (1.0 - wts[j]) + u[right[j]] * wts[j], 0.0), 1.0)
        a, w_top, t_v, t_voc, span = _blend_accel(
            bounds.a_lo[j], bounds.a_hi[j], share, vp, vocs[worst], mass, dx, c, inv_eta_cells,
            rs[worst], p.i_max_A, p.p_traction_max_W, p.thrust_max_N, bounds.v_cutoff_V, w_top)
        cv, cs = share * t_v, share * t_voc * slopes[worst]
        for g in range(n_g):
            da[g] = cv * dv[g] + cs * dsoc[worst, g]
        if 0 <= left[j] - g0 < n_g:
            da[left[j] - g0] += (1.0 - wts[j]) * span
        if 0 <= right[j] - g0 < n_g:
            da[right[j] - g0] += wts[j] * span
        if j == 0:
            raw[0, _PEAK_A] = a
            _copy(da, dres[0, _PEAK_A])
            _copy(da, dlow[0, _PEAK_A])
        v = step_speed_m_s(vp, a, dx)
        if v < 0.0 or vp + v <= 0.0:  # stops within the step, or never moves
            raw[0, _STEPS] = j
            return vp, False
        dt, cvp, cva, cdt = _step_slopes(vp, v, dx)
        f_tr = thrust_N(mass, a, v, c)
        p_tr = f_tr * v  # the traction power
        new_f, raw[0, _PEAK_F] = _peak(f_tr, raw[0, _PEAK_F])
        new_a, raw[0, _PEAK_A] = _peak(a, raw[0, _PEAK_A])
        new_v, raw[0, _PEAK_V] = _peak(v, raw[0, _PEAK_V])
        new_p, raw[0, _PEAK_P] = _peak(p_tr, raw[0, _PEAK_P])
        raw[0, _E_OUT] += p_tr * inv_eta * dt
        raw[0, _A2] += a * a
        raw[0, _TIME] += dt
        raw[0, _SUM_V] += v
        _motion_tangent(tan, dres, cvp, cva, cdt, mass, c, a, v, f_tr, p_tr, dt, inv_eta,
                        inv_eta_cells)
        _merge(new_f, df, dres[0, _PEAK_F], dlow[0, _PEAK_F])
        _merge(new_a, da, dres[0, _PEAK_A], dlow[0, _PEAK_A])
        _merge(new_v, dvn, dres[0, _PEAK_V], dlow[0, _PEAK_V])
        _merge(new_p, dp, dres[0, _PEAK_P], dlow[0, _PEAK_P])
        for s in range(n_scen):  # each cell's current, SoC and temperature, and theirs
            r, voc, sl, inv_cap = rs[s], vocs[s], slopes[s], inv_caps[s]
            i, cvo, cp = _discharge_slopes(voc, r, p_tr * inv_eta_cells)
            new_vmin, new_i = _versus(r * i - voc, -raw[s, _MIN_V]), _versus(i, raw[s, _PEAK_I])
            raw[s, _MIN_V], raw[s, _PEAK_I] = min(raw[s, _MIN_V], voc - r * i), \
                max(raw[s, _PEAK_I], i)
            soc[s] -= i * dt * inv_cap
            temp[s], heat, keep_t, heat_i = _heating(thermal, temp[s], i, r, dt, heat_p)
            _cell_tangent(tan, cell_tan, s, sl, cvo, cp, r, i, dt, inv_cap, thermal, keep_t,
                          heat, heat_i)
            _merge(new_vmin, dvt, dres[s, _MIN_V], dlow[s, _MIN_V])
            _merge(new_i, di, dres[s, _PEAK_I], dlow[s, _PEAK_I])
            if thermal:
                new_t, raw[s, _PEAK_T] = _peak(temp[s], raw[s, _PEAK_T])
                _merge(new_t, dtemp[s], dres[s, _PEAK_T], dlow[s, _PEAK_T])
        _copy(dvn, dv)
        vp = v
    return vp, True


@njit(cache=True, error_model="numpy", inline="always")
def _braking_tangents(p, n_cells, mass, n_prop, raw, scratch, vp):
    """:func:`blend_tangents`'s braking zone (``n_prop`` on) from end speed ``vp`` [m/s]
    (:func:`_propelled_tangents`; ``n_cells`` and ``mass`` [kg] the design's): the SoC at
    its start, uniform deceleration to rest, regenerative charging, and their derivatives by
    the genes. Returns whether the capsule still moves at its end (else ``raw[0, _STEPS]``)."""
    dres, dlow, tan, cell_tan, cells, seg = scratch
    n_steps, dx, c, eta, n_scen = p.n_steps, p.dx_m, p.half_rho_s_cd_kg_m, p.efficiency, \
        p.n_scenarios
    ocv_soc, ocv_slope, last = p.ocv_soc, p.ocv_slope, p.ocv_soc.shape[0] - 1
    n_g, thermal = dres.shape[2], p.heat_capacity_J_K > 0.0
    rs, inv_caps = (p.r_cell_ohm, p.eol_r_cell_ohm), (1.0 / p.capacity_As, 1.0 / p.eol_capacity_As)
    heat_p = (p.g_th_W_K, p.t_coolant_C, p.heat_capacity_J_K)
    soc, temp, vocs, slopes, dsoc, dtemp = cells[0], cells[1], cells[2], cells[3], \
        cell_tan[0], cell_tan[1]
    dv, dab, dvn, ddt, dpc, di, dvt = tan[0], tan[2], tan[3], tan[4], tan[5], tan[8], tan[9]
    for s in range(n_scen):
        raw[s, _SOC_CRUISE] = soc[s]
        _copy(dsoc[s], dres[s, _SOC_CRUISE])
    a = -vp * vp / (2.0 * (n_steps - n_prop) * dx)  # uniform deceleration from v_q to rest
    for g in range(n_g):
        dab[g] = (-vp / ((n_steps - n_prop) * dx)) * dv[g]
    for j in range(n_prop, n_steps):
        for s in range(n_scen):  # each cell's OCV at the step's start, and its slope
            vocs[s], seg[s] = ocv_V(soc[s], ocv_soc, p.ocv_V, ocv_slope, seg[s])
            slopes[s] = ocv_slope[seg[s]] if ocv_soc[0] < soc[s] < ocv_soc[last] else 0.0
        v = max(step_speed_m_s(vp, a, dx), 0.0) if j < n_steps - 1 else 0.0
        if v < 0.0 or vp + v <= 0.0:  # stops within the step, or never moves
            raw[0, _STEPS] = j
            return False
        dt, cvp, cva, cdt = _step_slopes(vp, v, dx)
        regen = -mass * a - drag_force_N(v, c)
        p_regen = eta * max(0.0, regen) * 0.5 * (vp + v)
        k_a = k_v = k_vp = 0.0  # d p_regen = k_a d a + k_v d v + k_vp d vp
        if regen > 0.0:
            k_a, k_v = -eta * mass * 0.5 * (vp + v), eta * (-c * v * (vp + v) + 0.5 * regen)
            k_vp = 0.5 * eta * regen
        for g in range(n_g):
            dvn[g] = cvp * dv[g] + cva * dab[g]
            ddt[g] = cdt * (dv[g] + dvn[g])
            dpc[g] = k_a * dab[g] + k_v * dvn[g] + k_vp * dv[g]
            dres[0, _TIME, g] += ddt[g]
            dres[0, _SUM_V, g] += dvn[g]
        raw[0, _TIME] += dt
        raw[0, _SUM_V] += v
        for s in range(n_scen):  # each cell's charging current, SoC and temperature
            r, voc, sl, inv_cap = rs[s], vocs[s], slopes[s], inv_caps[s]
            i, cvo, cp = _charge_slopes(voc, r, p_regen, n_cells, p.i_charge_max_A,
                                        p.v_charge_max_V)
            raw[s, _E_IN] -= n_cells * (voc - r * i) * i * dt
            soc[s] -= i * dt * inv_cap
            temp[s], heat, keep_t, heat_i = _heating(thermal, temp[s], i, r, dt, heat_p)
            _cell_tangent(tan, cell_tan, s, sl, cvo, cp, r, i, dt, inv_cap, thermal, keep_t,
                          heat, heat_i)
            for g in range(n_g):  # the energy regenerated's, from the current's and voltage's
                dres[s, _E_IN, g] -= n_cells * (dvt[g] * i * dt
                                                + (voc - r * i) * (di[g] * dt + i * ddt[g]))
            if thermal:
                new_t, raw[s, _PEAK_T] = _peak(temp[s], raw[s, _PEAK_T])
                _merge(new_t, dtemp[s], dres[s, _PEAK_T], dlow[s, _PEAK_T])
        _copy(dvn, dv)
        vp = v
    return True


@njit(cache=True, error_model="numpy", inline="always")
def _tangent_results(n_scen, down, g0, n_prop, moving, raw, draw, scratch):
    """:func:`blend_tangents`'s results at the trip's end (``n_scen`` scenarios, ``n_prop``
    propelled steps; ``moving``: the capsule arrived), as the kernel finishes them, into
    ``raw``, and their derivatives into ``draw`` (genes, scenarios, RAW): at a tie, a peak's
    as a forward difference sees it, the largest of the tied steps' (the smallest for the
    minimum), or the other one for the genes ``down`` (a difference that steps down, as at
    a gene's upper bound); the kinematic results the same in every scenario."""
    dres, dlow, soc, dsoc = scratch.dres, scratch.dlow, scratch.cells[0], scratch.cell_tan[0]
    n_g = draw.shape[0]
    for s in range(n_scen):
        for g in range(n_g):
            for k in _MAXIMA:
                if down[g0 + g]:
                    dres[s, k, g] = dlow[s, k, g]
            if not down[g0 + g]:
                dres[s, _MIN_V, g] = dlow[s, _MIN_V, g]
    a2 = math.sqrt(raw[0, _A2])
    if a2 > 0.0:
        for g in range(n_g):
            dres[0, _A2, g] /= 2.0 * a2
    raw[0, _A2] = a2
    raw[0, _ARRIVED] = 1.0 if moving else 0.0
    for s in range(n_scen):
        for k in _KINEMATIC:
            raw[s, k] = raw[0, k]
            _copy(dres[0, k], dres[s, k])
        if raw[s, _STEPS] <= n_prop:  # stopped before braking
            raw[s, _SOC_CRUISE] = soc[s]
            _copy(dsoc[s], dres[s, _SOC_CRUISE])
        raw[s, _SOC_FINAL] = soc[s]
        _copy(dsoc[s], dres[s, _SOC_FINAL])
        for k in range(_N_RAW):
            for g in range(n_g):
                draw[g, s, k] = dres[s, k, g]


@njit(cache=True, error_model="numpy", inline="always")
def _blend_accel(lo, hi, share, v, voc, mass, dx, half_rho_s_cd, inv_eta_cells, r_cell, i_max,
                 p_tr_max, f_max, v_cutoff, guess):
    """A propelled step's BLEND acceleration ``lo + share (top - lo)`` [m/s^2] from speed
    ``v`` and the worst cell's OCV ``voc`` (``top``: :func:`_largest_accel` at share 1, also
    where the share is 0, without moving ``guess`` there); the next step's guess; ``top``'s
    slopes by ``v`` and ``voc`` (:func:`_top_slopes`) and ``top - lo``, the acceleration's
    derivative by the share (0 where ``hi <= lo``: the acceleration ``lo``)."""
    a, t_v, t_voc, span = lo, 0.0, 0.0, 0.0
    if hi > lo:
        top, w = _largest_accel(lo, hi, 1.0, v, voc, mass, dx, half_rho_s_cd, inv_eta_cells,
                                r_cell, i_max, p_tr_max, f_max, v_cutoff, guess)
        if share > 0.0:
            guess = w
            a = lo + min(share, 1.0) * (top - lo)
        t_v, t_voc = _top_slopes(lo, hi, top, w, v, voc, mass, dx, half_rho_s_cd, inv_eta_cells,
                                 r_cell, i_max, p_tr_max, f_max, v_cutoff)
        span = top - lo
    return a, guess, t_v, t_voc, span


@njit(cache=True, error_model="numpy", inline="always")
def _step_slopes(vp, v, dx):
    """A step's duration ``dt = 2 dx / (vp + v)`` [s] from speed ``vp`` to ``v`` [m/s], the
    slopes of ``v = sqrt(vp^2 + 2 a dx)`` by ``vp`` [-] and by ``a`` [s] (0 at rest), and
    of ``dt`` by ``vp + v`` [s^2/m]."""
    dt = step_time_s(vp, v, dx)
    cvp, cva = (vp / v, dx / v) if v > 0.0 else (0.0, 0.0)
    return dt, cvp, cva, -dt / (vp + v)


@njit(cache=True, error_model="numpy", inline="always")
def _peak(x, peak):
    """``x`` versus the peak so far (:func:`_versus`), and the new peak."""
    return _versus(x, peak), max(peak, x)


@njit(cache=True, error_model="numpy", inline="always")
def _discharge_slopes(voc, r, p_cell):
    """A cell's current [A] at terminal power ``p_cell`` [W] from OCV ``voc`` [V] behind ``r``
    [ohm] (:func:`hlevo.physics.cell_current_A`), and its derivatives by ``voc`` [A/V] and
    by ``p_cell`` [A/W] (a negative radicand: the current ``voc / 2r``'s)."""
    i, radicand = cell_current_A(voc, r, p_cell)
    if radicand < 0.0:
        return i, 0.5 / r, 0.0
    if radicand > 0.0:  # i = 2 p / (voc + S), S = sqrt(voc^2 - 4 r p)
        root = math.sqrt(radicand)
        den = voc + root
        return (i, -2.0 * p_cell * (1.0 + voc / root) / (den * den),
                (2.0 * den + 4.0 * r * p_cell / root) / (den * den))
    return i, 0.0, 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _charge_slopes(voc, r, p_regen, n_cells, i_charge_max, v_charge_max):
    """A cell's regenerative current [A, negative] from the pack's regenerative power
    ``p_regen`` [W] at OCV ``voc`` [V], up to ``i_charge_max`` and the current that keeps
    the terminal voltage at ``v_charge_max``, and its derivatives by ``voc`` [A/V] and by
    ``p_regen`` [A/W]."""
    p_cap = p_regen / (n_cells * voc)
    lim = regen_current_limit_A(voc, r, v_charge_max)
    i = -min(min(i_charge_max, p_cap), lim)
    if p_cap <= i_charge_max and p_cap <= lim:
        return i, p_cap / voc, -1.0 / (n_cells * voc)
    if lim < i_charge_max and 0.0 < lim < p_cap:
        return i, 1.0 / r, 0.0
    return i, 0.0, 0.0


@njit(cache=True, error_model="numpy", inline="always")
def _heating(thermal, temp, i, r, dt, heat_p):
    """A cell's temperature [degC] after a step of ``dt`` [s] at current ``i`` [A] from
    ``temp`` (:func:`hlevo.physics.cell_temperature_C`; ``heat_p``: G_th [W/K], the coolant's
    temperature [degC], the heat capacity [J/K]), its rate [K/s] at the step's start, and the
    new temperature's slopes by ``temp`` [-] and by ``i`` [K/A]; unless ``thermal``, ``temp``
    and zeros."""
    if not thermal:
        return temp, 0.0, 0.0, 0.0
    g_th, t_coolant, heat_capacity = heat_p
    heat = (i * i * r - g_th * (temp - t_coolant)) / heat_capacity
    return (cell_temperature_C(temp, i, r, dt, g_th, t_coolant, heat_capacity), heat,
            1.0 - dt * g_th / heat_capacity, 2.0 * dt * i * r / heat_capacity)


# Helpers of the steps of blend_tangents's zones: each a loop over the genes, of arrays that
# the zone's helper holds, with nothing in it that counts references (no slices, no calls),
# so that the compiler drops the counts of the arrays it takes (:func:`_propelled_steps`).


@njit(cache=True, error_model="numpy", inline="always")
def _motion_tangent(tan, dres, cvp, cva, cdt, mass, c, a, v, f_tr, p_tr, dt, inv_eta,
                    inv_eta_cells):
    """A propelled step's derivatives by the genes (``tan``, :class:`Tangents`) of its end
    speed, duration, thrust, traction power and cell power from those of its start speed
    and acceleration (slopes of :func:`_step_slopes`; ``c`` 1/2 rho S Cd [kg/m]), and
    into ``dres`` those of the sums over the steps (time, speed, energy out, a^2)."""
    for g in range(tan.shape[1]):
        tan[3, g] = cvp * tan[0, g] + cva * tan[1, g]
        tan[4, g] = cdt * (tan[0, g] + tan[3, g])
        tan[6, g] = mass * tan[1, g] + 2.0 * c * v * tan[3, g]
        tan[7, g] = tan[6, g] * v + f_tr * tan[3, g]
        tan[5, g] = tan[7, g] * inv_eta_cells
        dres[0, _TIME, g] += tan[4, g]
        dres[0, _SUM_V, g] += tan[3, g]
        dres[0, _E_OUT, g] += inv_eta * (tan[7, g] * dt + p_tr * tan[4, g])
        dres[0, _A2, g] += 2.0 * a * tan[1, g]


@njit(cache=True, error_model="numpy", inline="always")
def _cell_tangent(tan, cell_tan, s, sl, cvo, cp, r, i, dt, inv_cap, thermal, keep_t, heat,
                  heat_i):
    """A step's derivatives by the genes of cell ``s``'s current (``tan[8]``) and terminal
    voltage (``tan[9]``) from its OCV's (slope ``sl`` [V], ``cell_tan[0]`` the SoC's) and
    the step's cell or regenerative power's (``tan[5]``; slopes ``cvo``, ``cp`` of
    :func:`_discharge_slopes` or :func:`_charge_slopes`), and of its SoC and temperature
    (slopes of :func:`_heating`) at the step's end, from the step's duration's (``tan[4]``)."""
    for g in range(tan.shape[1]):
        dvo = sl * cell_tan[0, s, g]
        tan[8, g] = cvo * dvo + cp * tan[5, g]
        tan[9, g] = dvo - r * tan[8, g]  # the terminal voltage's
        cell_tan[0, s, g] -= (tan[8, g] * dt + i * tan[4, g]) * inv_cap
        if thermal:
            cell_tan[1, s, g] = keep_t * cell_tan[1, s, g] + tan[4, g] * heat + heat_i * tan[8, g]
