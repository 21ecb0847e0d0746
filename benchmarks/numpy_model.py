"""The forward model in NumPy, vectorised over the population (a loop over steps only).

The reference the Numba kernel is benchmarked against; bench_kernel.py checks that both
agree before timing them. Same equations as hlevo.kernel (docs/model.md).
"""

import numpy as np

from hlevo.model import kernel


def simulate_population(accel, n_cells, mass, p: kernel.Params):
    """Return (raw, violations) arrays shaped like hlevo.model.kernel.batch's outputs."""
    n, n_prop = accel.shape
    v_prev = np.zeros(n)
    soc = np.full(n, p.soc_start)
    t = np.zeros(n)
    sum_v = np.zeros(n)
    e_out = np.zeros(n)
    e_in = np.zeros(n)
    peak_v = np.zeros(n)
    peak_p = np.zeros(n)
    peak_i = np.zeros(n)
    p_over = np.zeros(n)
    peak_f = np.zeros(n)
    min_v = np.full(n, np.interp(p.soc_start, p.ocv_soc, p.ocv_V))
    soc_low = soc.copy()
    for j in range(n_prop):
        a = accel[:, j]
        v = np.sqrt(v_prev**2 + 2 * a * p.dx_m)
        dt = 2 * p.dx_m / (v_prev + v)
        f_tr = mass * a + p.half_rho_s_cd_kg_m * v**2
        p_tr = f_tr * v
        voc = np.interp(soc, p.ocv_soc, p.ocv_V)
        rad = voc**2 - 4 * p.r_cell_ohm * p_tr / (p.efficiency * n_cells)
        ok = rad >= 0
        i = np.where(ok, (voc - np.sqrt(np.where(ok, rad, 0))) / (2 * p.r_cell_ohm),
                     voc / (2 * p.r_cell_ohm))
        p_over = np.maximum(p_over, np.where(ok, 0, -rad))
        soc = soc - i * dt / p.capacity_As
        t += dt
        sum_v += v
        e_out += p_tr / p.efficiency * dt
        peak_v = np.maximum(peak_v, v)
        peak_p = np.maximum(peak_p, p_tr)
        peak_i = np.maximum(peak_i, i)
        soc_low = np.minimum(soc_low, soc)
        peak_f = np.maximum(peak_f, f_tr)
        min_v = np.minimum(min_v, voc - p.r_cell_ohm * i)
        v_prev = v
    soc_end_cruise = soc.copy()
    n_brake = p.n_steps - n_prop
    a_b = -v_prev**2 / (2 * n_brake * p.dx_m)
    for j in range(n_brake):
        v = np.sqrt(np.maximum(v_prev**2 + 2 * a_b * p.dx_m, 0)) if j < n_brake - 1 else 0 * v_prev
        dt = 2 * p.dx_m / (v_prev + v)
        f_drag = p.half_rho_s_cd_kg_m * v**2
        voc = np.interp(soc, p.ocv_soc, p.ocv_V)
        i_ch = np.minimum(p.i_charge_max_A, p.efficiency * np.maximum(0, -mass * a_b - f_drag)
                          * 0.5 * (v_prev + v) / (n_cells * voc))
        soc = soc + i_ch * dt / p.capacity_As
        e_in += n_cells * (voc + p.r_cell_ohm * i_ch) * i_ch * dt
        t += dt
        sum_v += v
        v_prev = v
    raw = np.column_stack([np.sqrt((accel**2).sum(1)), peak_v, accel.max(1), peak_p, peak_i,
                           soc_end_cruise, soc, sum_v, t, e_out, e_in, np.ones(n),
                           np.full(n, p.n_steps), peak_f, min_v])
    trip = p.time_limit == kernel.TRIP
    zero = np.zeros(n)
    viol = np.column_stack([np.maximum(0, peak_v - p.v_max_m_s), np.maximum(0, peak_i - p.i_max_A),
                            p_over, np.maximum(0, p.soc_min - soc_low),
                            zero if trip else np.maximum(0, p.v_mean_min_m_s - sum_v / p.n_steps),
                            np.maximum(0, p.v_mean_min_m_s - p.n_steps * p.dx_m / t) if trip
                            else zero,
                            np.maximum(0, peak_p - p.p_traction_max_W),
                            np.maximum(0, peak_f - p.thrust_max_N),
                            np.maximum(0, p.v_cutoff_V - min_v)])
    return raw, viol
