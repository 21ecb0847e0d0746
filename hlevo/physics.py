"""The paper's physics as small functions with units (Tudor & Paolone, section II).

Each function is compiled with Numba so that the forward-model kernel (:mod:`hlevo.model.kernel`)
inlines the very same code; they are plain callables on scalars from Python too. Numba's
on-disk cache of the kernel does not notice a change made here: after editing this module,
delete ``hlevo/__pycache__/*.nbi`` and ``*.nbc`` (a fresh clone has none).
Equation numbers refer to the paper; the discrete forms are those of docs/model.md.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = [
    "capsule_mass_kg",
    "cell_current_A",
    "cell_power_share",
    "cell_temperature_C",
    "drag_force_N",
    "max_cell_power_W",
    "rc_voltage_V",
    "ocv_V",
    "open_circuit_energy_Wh",
    "regen_current_limit_A",
    "series_cells",
    "step_speed_m_s",
    "step_time_s",
    "thrust_N",
    "traction_power_W",
]


def series_cells(v_pack_target_V: float, v_ocv_max_V: float) -> int:
    """Cells in series, ``Ns = ceil(V_pack_target / V_oc(SoC_max))`` [-].

    Parameters
    ----------
    v_pack_target_V : pack open-circuit voltage at SoC_max [V] (paper: 1.5 kV, IEC 60850).
    v_ocv_max_V : cell open-circuit voltage at SoC_max [V].
    """
    return math.ceil(round(v_pack_target_V / v_ocv_max_V, 9))


def max_cell_power_W(v_ocv_max_V: float, r_cell_ohm: float, i_max_A: float) -> float:
    """``P_maxCell = (V_oc(SoC_max) - R_cell I_max) I_max`` [W], paper (3) at I_max."""
    return (v_ocv_max_V - r_cell_ohm * i_max_A) * i_max_A


def open_circuit_energy_Wh(capacity_Ah, soc_table, v_table, soc_lo=0.0, soc_hi=1.0):
    """Open-circuit energy of one cell between two states of charge [Wh].

    ``E = Q * integral of V_oc(s) ds from soc_lo to soc_hi``, with the OCV table linear
    between its points (exact trapezoids); ``capacity_Ah`` [Ah], SoC [-].
    """
    inner = [s for s in soc_table if soc_lo < s < soc_hi]
    s = np.array([soc_lo, *inner, soc_hi], dtype=float)
    v = np.interp(s, soc_table, v_table)
    return capacity_Ah * float(np.sum(0.5 * (v[1:] + v[:-1]) * np.diff(s)))


def cell_power_share(v_cell_V, i_cell_A, r_cell_ohm):
    """Cell power ``V I`` as a share of the cell's maximum ``V_oc^2 / (4 R)`` [-].

    ``V_oc = V + R I`` is the open-circuit voltage behind ``R``; 1 is the power at which the
    current equation's radicand reaches 0 (:func:`cell_current_A`). Works on arrays.
    """
    v_oc = v_cell_V + r_cell_ohm * i_cell_A
    return 4.0 * r_cell_ohm * v_cell_V * i_cell_A / (v_oc * v_oc)


def capsule_mass_kg(n_cells, passive_mass_kg, cell_mass_kg, p_max_cell_W, k_kg_per_W, efficiency):
    """Total capsule mass [kg], paper (9).

    ``m = m0 + n_cells m_cell + n_cells P_maxCell (k1 + k2) / eta``: the propulsion system
    (motor + inverter, ``k`` [kg/W]) is sized for the pack's maximum power.
    Works on scalars and NumPy arrays of ``n_cells``.
    """
    return passive_mass_kg + n_cells * (cell_mass_kg + p_max_cell_W * k_kg_per_W / efficiency)


@njit(cache=True, error_model="numpy")
def step_speed_m_s(v_prev_m_s, accel_m_s2, dx_m):
    """Speed at the end of a uniformly accelerated step ``sqrt(v^2 + 2 a dx)`` [m/s].

    Returns -1.0 when the radicand is negative (the capsule stops within the step).
    """
    radicand = v_prev_m_s * v_prev_m_s + 2.0 * accel_m_s2 * dx_m
    root = math.sqrt(max(radicand, 0.0))  # (no branch: a loop of these is SIMD)
    return root if radicand >= 0.0 else -1.0


@njit(cache=True, error_model="numpy")
def step_time_s(v_prev_m_s, v_m_s, dx_m):
    """Duration of a uniformly accelerated step ``2 dx / (v_prev + v)`` [s] (no 1/a)."""
    return 2.0 * dx_m / (v_prev_m_s + v_m_s)


@njit(cache=True, error_model="numpy")
def drag_force_N(v_m_s, half_rho_s_cd_kg_m):
    """Aerodynamic drag ``1/2 S Cd rho v^2`` [N], paper (10); pass ``1/2 S Cd rho`` [kg/m]."""
    return half_rho_s_cd_kg_m * v_m_s * v_m_s


@njit(cache=True, error_model="numpy")
def thrust_N(mass_kg, accel_m_s2, v_m_s, half_rho_s_cd_kg_m):
    """Propulsion force ``m a + F_drag`` [N] accelerating the capsule at ``a`` at speed ``v``."""
    return mass_kg * accel_m_s2 + drag_force_N(v_m_s, half_rho_s_cd_kg_m)


@njit(cache=True, error_model="numpy")
def traction_power_W(mass_kg, accel_m_s2, v_m_s, half_rho_s_cd_kg_m):
    """Traction power ``(m a + F_drag) v`` [W], paper (13): the thrust times the speed."""
    return thrust_N(mass_kg, accel_m_s2, v_m_s, half_rho_s_cd_kg_m) * v_m_s


@njit(cache=True, error_model="numpy")
def cell_current_A(v_ocv_V, r_cell_ohm, p_cell_W):
    """Cell current [A] delivering terminal power ``p_cell`` from an OCV source behind R.

    Solves ``p = (V_oc - R I) I`` for its smaller root, written as
    ``I = 2 p / (V_oc + sqrt(V_oc^2 - 4 R p))`` (no cancellation at small power).
    Returns ``(I, radicand)``; a negative radicand [V^2] means ``p`` exceeds the cell's
    maximum power ``V_oc^2 / (4 R)``, and then ``I = V_oc / (2 R)`` (the current of maximum
    power) is returned so the simulation can go on with finite values.
    """
    radicand = v_ocv_V * v_ocv_V - 4.0 * r_cell_ohm * p_cell_W
    i = 2.0 * p_cell_W / (v_ocv_V + math.sqrt(max(radicand, 0.0)))  # (no branch: SIMD)
    return (i if radicand >= 0.0 else v_ocv_V / (2.0 * r_cell_ohm)), radicand


@njit(cache=True, error_model="numpy")
def ocv_V(soc, soc_table, v_table, slope_table, k):
    """Open-circuit voltage [V] at ``soc`` [-], linear in the table and clamped outside.

    Same value as ``numpy.interp(soc, soc_table, v_table)``. ``k`` is a segment index to
    start from (SoC moves little per step, so the walk is short); returns ``(V_oc, k)``.
    """
    last = soc_table.shape[0] - 1
    if soc <= soc_table[0]:
        return v_table[0], 0
    if soc >= soc_table[last]:
        return v_table[last], last - 1
    while soc < soc_table[k]:
        k -= 1
    while soc >= soc_table[k + 1]:
        k += 1
    return v_table[k] + slope_table[k] * (soc - soc_table[k]), k


@njit(cache=True, error_model="numpy")
def rc_voltage_V(v_prev_V, i_cell_A, r_ohm, tau_s, dt_s):
    """An RC pair's voltage [V] after a step of ``dt`` [s] at current ``I`` [A] (discharge
    positive) from ``v_prev``: ``dv/dt = (R I - v) / tau`` solved exactly for a current held
    over the step, ``v = v_prev e + R I (1 - e)``, ``e = exp(-dt / tau)``."""
    e = math.exp(-dt_s / tau_s)
    return v_prev_V * e + r_ohm * i_cell_A * (1.0 - e)


@njit(cache=True, error_model="numpy")
def regen_current_limit_A(v_ocv_V, r_cell_ohm, v_charge_max_V):
    """Largest charging current [A] that keeps the cell's terminal voltage
    ``V_oc + R I`` at or below its charge-voltage limit ``v_charge_max`` [V]."""
    if r_cell_ohm <= 0.0:  # no resistance: the terminal voltage is the OCV, at most v_max
        return np.inf
    return max(0.0, (v_charge_max_V - v_ocv_V) / r_cell_ohm)


@njit(cache=True, error_model="numpy")
def cell_temperature_C(t_prev_C, i_cell_A, r_cell_ohm, dt_s, g_th_W_K, t_coolant_C,
                       heat_capacity_J_K, rc_heat_W=0.0):
    """Cell temperature [degC] at the end of a step of ``dt`` [s] at current ``I`` [A]:
    the lumped heat balance ``m c_p dT/dt = I^2 R + Q_RC - (T - T_coolant) / R_th`` stepped
    like the SoC (explicit Euler from the step's start), ``g_th = 1 / R_th`` [W/K] (0:
    adiabatic), ``heat_capacity = m_cell c_p`` [J/K], ``rc_heat = sum v_i^2 / R_i`` [W] the
    Thevenin cell's RC pairs' heat at the step's start (0: the paper's cell)."""
    heat_W = i_cell_A * i_cell_A * r_cell_ohm + rc_heat_W - g_th_W_K * (t_prev_C - t_coolant_C)
    return t_prev_C + dt_s * heat_W / heat_capacity_J_K
