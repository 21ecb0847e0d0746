"""Cell ageing over the years of a repeated day (docs/model.md, Life): NREL's BLAST-Lite
1.1.1 models, transcribed to Numba. Private to hlevo: a timetable's ``life`` section runs it
(:mod:`hlevo.model.day`).

BLAST-Lite's ``simulate_battery_life`` with ``is_conserve_energy_throughput=True`` cuts the
day's SoC series into segments at its rainflow turning points (a new segment once more than
one equivalent full cycle, or a day, has passed), and steps the model's states once a
segment, every day, with the SoC swing rescaled by ``1 / q`` as capacity fades. Here:

* the segments are BLAST-Lite's, from the same rainflow and breakpoint rules
  (:func:`segments`);
* BLAST-Lite rescales each segment's SoC swings by ``1 / q`` from the segment's first value
  and clips it to [0, 1]; its shift of the rest of the day to follow on is taken after the
  segment is written back, so is zero: each segment starts where the new cell's day does;
* each segment's stressors at capacity ``q``: its depth of discharge in closed form (the
  rescaled SoC is affine in ``u = 1 / q - 1`` until it clips), its time; its equivalent full
  cycles and mean SoC of the clipped SoC, and its calendar rate (through the anode
  potential of the rescaled SoC), each computed at U_NODES and interpolated between them;
  the time averages of the rates over the segment (trapezoids) on the day sampled at most
  LIFE_DT_S apart (its reversals kept);
* the states are advanced along their exact trajectories (``y = k x^p`` and the sigmoid)
  with the day's rates, SAMPLES - 1 equal steps of the years, each at its midpoint's
  capacity. BLAST-Lite steps them once a segment by their derivative (explicit Euler):
  for the steep LAM sigmoid that lags its exact trajectory by days at the knee, so the
  sigmoid takes Euler's second-order lag too (:func:`_sigmoid`). tests/test_day.py runs
  BLAST-Lite itself.
"""

from __future__ import annotations

import numpy as np
from numba import njit

#: The models, in the order ``Day.life_model`` numbers them: BLAST-Lite's class names
#: (hlevo.problem.parts.AGEING_MODELS describes them; a test checks both agree).
MODELS = ("Nmc111_Gr_Kokam75Ah_Battery",)
#: Rows of a life's trajectory: the start and SAMPLES - 1 equal steps of the years.
SAMPLES = 241
#: The longest interval [s] between two samples of the day the rates are averaged over.
LIFE_DT_S = 30.0
#: Values of ``u = 1 / q - 1`` at which a segment's calendar rate is computed.
U_NODES = np.array([0.0, 0.125, 0.25, 0.5, 1.0, 2.0, 4.0])
_SECONDS_PER_DAY = 86400.0


def _ua_exact(soc: np.ndarray) -> np.ndarray:
    """Graphite anode potential vs Li [V] at ``soc``, BLAST-Lite's ``_get_Ua`` (Safari and
    Delacourt, J. Electrochem. Soc. 158 (2011) A562; lithiation from Schimpe et al. 2017)."""
    xa = 8.5e-3 + soc * (0.78 - 8.5e-3)
    return (0.6379 + 0.5416 * np.exp(-305.5309 * xa) + 0.044 * np.tanh(-(xa - 0.1958) / 0.1088)
            - 0.1978 * np.tanh((xa - 1.0571) / 0.0854) - 0.6875 * np.tanh((xa + 0.0117) / 0.0529)
            - 0.0175 * np.tanh((xa - 0.5692) / 0.0875))


_UA_N = 20000
_UA_TABLE = _ua_exact(np.linspace(0.0, 1.0, _UA_N + 1))  # error < 1e-6 V, linear between


@njit(cache=True, error_model="numpy")
def _ua(soc):
    """:func:`_ua_exact` from its table, the SoC clipped to [0, 1] as BLAST-Lite clips it."""
    x = min(max(soc, 0.0), 1.0) * _UA_N
    i = min(int(x), _UA_N - 1)
    return _UA_TABLE[i] + (x - i) * (_UA_TABLE[i + 1] - _UA_TABLE[i])


# ----------------------------------------------------------------------------- segments


@njit(cache=True, error_model="numpy")
def _reversals(soc, idx, val):
    """BLAST-Lite's ``rainflow.reversals``: the first point, each point where the SoC turns
    (the last of a flat run), and the last point, into ``idx``/``val``; returns how many."""
    n = soc.shape[0]
    if n < 2:
        return 0
    x_last, x = soc[0], soc[1]
    d_last = x - x_last
    idx[0], val[0] = 0, x_last
    m = 1
    for index in range(1, n - 1):
        x_next = soc[index + 1]
        if x_next == x:
            continue
        d_next = x_next - x
        if d_last * d_next < 0:
            idx[m], val[m] = index, x
            m += 1
        x, d_last = x_next, d_next
    if n > 2:
        idx[m], val[m] = n - 1, soc[n - 1]
        m += 1
    return m


@njit(cache=True, error_model="numpy")
def turning_points(soc):
    """The end index of every cycle of BLAST-Lite's ``rainflow.extract_cycles``, sorted,
    each once: where its life simulation may break the day."""
    n = soc.shape[0]
    idx, val = np.empty(n, np.int64), np.empty(n)
    m = _reversals(soc, idx, val)
    sidx, sval = np.empty(m, np.int64), np.empty(m)
    ends = np.empty(2 * m, np.int64)
    lo, hi, e = 0, 0, 0
    for r in range(m):
        sidx[hi], sval[hi] = idx[r], val[r]
        hi += 1
        while hi - lo >= 3:
            x1, x2, x3 = sval[hi - 3], sval[hi - 2], sval[hi - 1]
            if abs(x3 - x2) < abs(x2 - x1):
                break
            if hi - lo == 3:  # a half cycle from the starting point
                ends[e] = sidx[lo + 1]
                e += 1
                lo += 1
            else:  # a full cycle: drop its peak and valley
                ends[e] = sidx[hi - 2]
                e += 1
                sidx[hi - 3], sval[hi - 3] = sidx[hi - 1], sval[hi - 1]
                hi -= 2
    while hi - lo > 1:  # the rest, half cycles
        ends[e] = sidx[lo + 1]
        e += 1
        lo += 1
    return np.unique(ends[:e])


@njit(cache=True, error_model="numpy")
def segments(t, soc, max_dt_s=86400.0, max_efc=1.0):
    """BLAST-Lite's breakpoints of a day (``_find_breakpoints`` at its defaults, and the
    last point): each segment runs from the point after the previous breakpoint to its own."""
    n = soc.shape[0]
    efc = np.empty(n)
    efc[0] = 0.0
    for i in range(1, n):
        efc[i] = efc[i - 1] + abs(soc[i] - soc[i - 1])
    efc /= 2.0
    out = np.empty(n + 1, np.int64)
    k, last = 0, 0
    for i in turning_points(soc):
        if t[i] - t[last] > max_dt_s:
            for i_time in range(last, i):
                if t[i_time] - t[last] > max_dt_s:
                    out[k] = i_time
                    k += 1
                    last = i_time
            continue
        if efc[i] - efc[last] > max_efc:
            out[k] = i
            k += 1
            last = i
    if k == 0 or out[k - 1] != n - 1:
        out[k] = n - 1
        k += 1
    return out[:k]


# ----------------------------------------------------------------------------- stressors

# A segment's columns (``_stressors``): days, its first SoC, its max and min, the time
# averages of the cycling rate's temperature factor and of T - 55 degC; then per U_NODES
# the log calendar rate, the EFC and the mean SoC.
_DAYS, _S_A, _S_MAX, _S_MIN, _Q3T, _T55 = range(6)
_N_U = U_NODES.shape[0]
_L1 = 6               # the log calendar rate at each of U_NODES
_EFC_U = _L1 + _N_U   # the equivalent full cycles of the rescaled, clipped SoC
_MEAN_U = _EFC_U + _N_U  # and its point mean
_N_SEG = _MEAN_U + _N_U

# Nmc111_Gr_Kokam75Ah_Battery._params_life (BLAST-Lite 1.1.1)
_Q1_0, _Q1_1, _Q1_2, _Q2 = 2.66e7, -17.8, -5.21, 0.357
_Q3_0, _Q3_1, _Q3_2, _Q4 = 3.80e3, -18.4, 1.04, 0.778
_Q5_0, _Q5_1, _P_LAM = 1e4, 153.0, 10.0
_R1, _R2, _R3, _R4, _R5, _R6 = 0.0570, 1.25, 4.87, 0.712, -0.08, 1.09


@njit(cache=True, error_model="numpy")
def _coarse(t, seg_a, seg_b):
    """Indices of the day's samples the rates are averaged on: every segment's ends and
    points at most LIFE_DT_S apart."""
    n = t.shape[0]
    keep = np.zeros(n, np.bool_)
    for s in range(seg_a.shape[0]):
        keep[seg_a[s]] = True
        keep[seg_b[s]] = True
        last = t[seg_a[s]]
        for i in range(seg_a[s] + 1, seg_b[s]):
            if t[i + 1] - last > LIFE_DT_S:
                keep[i] = True
                last = t[i]
    return np.nonzero(keep)[0]


@njit(cache=True, error_model="numpy")
def _stressors(t, soc, temp_C):
    """The day's segments (rows of _N_SEG columns) at the new cell (``q = 1``)."""
    ends = segments(t, soc)
    n_seg = ends.shape[0]
    seg = np.zeros((n_seg, _N_SEG))
    seg_a, seg_b = np.empty(n_seg, np.int64), ends
    prior = 0
    for s in range(n_seg):
        seg_a[s] = prior
        prior = ends[s] + 1
    for s in range(n_seg):
        a, b = seg_a[s], seg_b[s]
        row = seg[s]
        row[_DAYS], row[_S_A] = (t[b] - t[a]) / _SECONDS_PER_DAY, soc[a]
        row[_S_MAX], row[_S_MIN] = soc[a:b + 1].max(), soc[a:b + 1].min()
        _clipped(soc, a, b, row)
    _averages(t, soc, temp_C, seg, seg_a, seg_b)
    return seg


@njit(cache=True, error_model="numpy")
def _averages(t, soc, temp_C, seg, seg_a, seg_b):
    """Each segment's time averages (trapezoids on :func:`_coarse` samples): the cycling
    rate's temperature factor, T - 55 degC, and the log calendar rate at each U_NODES
    (the rescaled SoC's anode potential)."""
    keep = _coarse(t, seg_a, seg_b)
    n_u = U_NODES.shape[0]
    s, acc = 0, np.zeros(2 + n_u)
    prev_t, prev = 0.0, np.zeros(2 + n_u)
    here = np.zeros(2 + n_u)
    for i in keep:
        while i > seg_b[s]:
            s += 1
        row = seg[s]
        tk = temp_C[i] + 273.15
        tn = tk / (273.15 + 35.0)
        here[0] = _Q3_0 * np.exp(_Q3_1 / tn)
        here[1] = temp_C[i] - 55.0
        base = _Q1_0 * np.exp(_Q1_1 / tn)
        for m in range(n_u):
            x = row[_S_A] + (soc[i] - row[_S_A]) * (1.0 + U_NODES[m])
            here[2 + m] = base * np.exp(_Q1_2 * (_ua(x) / 0.123) / tn)
        if i == seg_a[s]:
            acc[:] = 0.0
        else:
            acc += 0.5 * (here + prev) * (t[i] - prev_t)
        if i == seg_b[s]:
            span = t[seg_b[s]] - t[seg_a[s]]
            if span > 0.0:
                row[_Q3T], row[_T55] = acc[0] / span, acc[1] / span
                for m in range(n_u):
                    row[_L1 + m] = np.log(acc[2 + m] / span)
        prev_t, prev[:] = t[i], here


@njit(cache=True, error_model="numpy")
def _clipped(soc, a, b, row):
    """A segment's equivalent full cycles (BLAST-Lite's ``delta_efc``: the rescaled
    throughput times ``q``) and point mean of its SoC rescaled at each of U_NODES and
    clipped to [0, 1] (equal to the new cell's EFC and affine in ``u`` until it clips).
    At a node where the segment's rescaled SoC stays within [0, 1] (its extremes
    ``row[_S_MIN]``, ``row[_S_MAX]`` do) both are the unclipped ones in closed form, from
    one pass over the points: to rounding, not bit for bit, the stepped sums."""
    c, n = soc[a], b - a + 1
    path, total = 0.0, soc[a]
    for i in range(a + 1, b + 1):
        path += abs(soc[i] - soc[i - 1])
        total += soc[i]
    for m in range(_N_U):
        f = 1.0 + U_NODES[m]
        if (0.0 <= c <= 1.0) and c + (row[_S_MIN] - c) * f >= 0.0 and \
                c + (row[_S_MAX] - c) * f <= 1.0:
            row[_EFC_U + m] = path / 2.0
            row[_MEAN_U + m] = c + (total / n - c) * f
            continue
        prev = min(max(c, 0.0), 1.0)
        total_m, throughput = prev, 0.0
        for i in range(a + 1, b + 1):
            x = min(max(c + (soc[i] - c) * f, 0.0), 1.0)
            throughput += abs(x - prev)
            total_m += x
            prev = x
        row[_EFC_U + m] = throughput / 2.0 / f
        row[_MEAN_U + m] = total_m / n


@njit(cache=True, error_model="numpy")
def _calendar(row, u, col=_L1):
    """A segment's value of columns ``col`` (one per U_NODES; the log calendar rate by
    default) at ``u``: quadratic through the three nearest nodes (u held at the last node
    beyond it)."""
    n = U_NODES.shape[0]
    u = min(max(u, 0.0), U_NODES[n - 1])
    k = 1
    while k < n - 2 and u > U_NODES[k]:
        k += 1
    x0, x1, x2 = U_NODES[k - 1], U_NODES[k], U_NODES[k + 1]
    y0, y1, y2 = row[col + k - 1], row[col + k], row[col + k + 1]
    return (y0 * (u - x1) * (u - x2) / ((x0 - x1) * (x0 - x2))
            + y1 * (u - x0) * (u - x2) / ((x1 - x0) * (x1 - x2))
            + y2 * (u - x0) * (u - x1) / ((x2 - x0) * (x2 - x1)))


# ----------------------------------------------------------------------------- the model


@njit(cache=True, error_model="numpy")
def _day_rates(seg, q, rates):
    """The day's effective rate of each state at capacity ``q`` into ``rates``: per power
    state ``(sum_s k_s^(1/p) dx_s / sum_s dx_s)^p``, for the sigmoid ``sum_s k_s dx_s /
    sum_s dx_s`` (the states' derivatives summed over the day's segments), the day's time
    [days] and equivalent full cycles, and for the sigmoid ``sum_s (k_s dx_s)^2 / sum_s
    dx_s`` (:func:`_sigmoid`)."""
    u = 1.0 / q - 1.0
    acc = np.zeros(6)
    days, efc = 0.0, 0.0
    for s in range(seg.shape[0]):
        row = seg[s]
        if row[_DAYS] <= 0.0:
            continue  # (a one-point segment changes no state)
        c = row[_S_A]  # (each segment starts where the new cell's day does: module doc)
        hi = min(c + (row[_S_MAX] - c) * (1.0 + u), 1.0)
        lo = max(c + (row[_S_MIN] - c) * (1.0 + u), 0.0)
        dod, mean, n_efc = hi - lo, _calendar(row, u, _MEAN_U), _calendar(row, u, _EFC_U)
        q1 = np.exp(_calendar(row, u))
        q3 = np.exp(_Q3_2 * np.exp(dod * dod)) * row[_Q3T]
        q5 = _Q5_0 + _Q5_1 * dod * (mean / 0.6) * row[_T55]
        acc[0] += q1 ** (1.0 / _Q2) * row[_DAYS]
        acc[1] += (_R1 * q1) ** (1.0 / _R2) * row[_DAYS]
        acc[2] += q3 ** (1.0 / _Q4) * n_efc
        acc[3] += (_R3 * q3) ** (1.0 / _R4) * n_efc
        acc[4] += n_efc / q5
        acc[5] += (n_efc / q5) ** 2
        days += row[_DAYS]
        efc += n_efc
    for k, p in enumerate((_Q2, _R2, _Q4, _R4)):
        dx = days if k < 2 else efc
        rates[k] = (acc[k] / dx) ** p if dx > 0.0 else 0.0
    rates[4] = acc[4] / efc if efc > 0.0 else 0.0
    rates[5], rates[6] = days, efc
    rates[7] = acc[5] / efc if efc > 0.0 else 0.0


@njit(cache=True, error_model="numpy")
def _power(y, k, p, dx):
    """A state on ``y = k x^p`` moved on by ``dx``."""
    if k <= 0.0 or dx <= 0.0:
        return y
    return k * ((y / k) ** (1.0 / p) + dx) ** p


@njit(cache=True, error_model="numpy")
def _sigmoid(y, k, k2, p, dx):
    """A state on ``y = f(w) = 2 (1/2 - 1 / (1 + exp(w^p)))``, ``w = k x`` (y_inf 1), moved
    on by ``dx`` as BLAST-Lite's explicit Euler steps move it: each step of ``h = k_s
    dx_s`` (a segment's) advances ``w`` by ``h - h^2 f''(w) / (2 f'(w))`` to second order;
    ``k2`` the steps' ``sum h^2 / sum dx_s``. The exact trajectory's increment ``k dx``
    alone runs ahead of BLAST-Lite's by days at the sigmoid's knee, where they matter."""
    if k <= 0.0 or dx <= 0.0 or y >= 1.0 - 1e-12:  # (saturated: the state stays)
        return y
    w = np.log(-(2.0 / (y - 1.0)) - 1.0) ** (1.0 / p)
    z = w ** p
    curvature = (p - 1.0) / w - p * w ** (p - 1.0) * np.tanh(0.5 * z)  # f'' / f'
    w += dx * (k - 0.5 * k2 * curvature)
    return 2.0 * (0.5 - 1.0 / (1.0 + np.exp(w ** p)))


@njit(cache=True, error_model="numpy")
def _advance(states, rates, n_days, out):
    """The states after ``n_days`` days at ``rates`` (:func:`_day_rates`) into ``out``."""
    days, efc = rates[5] * n_days, rates[6] * n_days
    out[0] = _power(states[0], rates[0], _Q2, days)   # qLoss_LLI_t
    out[1] = _power(states[1], rates[1], _R2, days)   # rGain_LLI_t
    out[2] = _power(states[2], rates[2], _Q4, efc)    # qLoss_LLI_EFC
    out[3] = _power(states[3], rates[3], _R4, efc)    # rGain_LLI_EFC
    out[4] = _sigmoid(states[4], rates[4], rates[7], _P_LAM, efc)  # qLoss_LAM


@njit(cache=True, error_model="numpy")
def _outputs(states):
    """Relative capacity ``q`` and resistance ``r`` of the states (``update_outputs``)."""
    q_lam = 1.01 - states[4]
    q = min(1.0 - states[0] - states[2], q_lam)
    r = max(1.0 + states[1] + states[3], _R5 + _R6 / q_lam)
    return q, r


@njit(cache=True, error_model="numpy")
def simulate(model, t, soc, temp_C, years, trajectory):
    """The life of a cell that flies the day ``(t [s], soc [-], temp_C [degC])`` (one
    sample each, from midnight) every day for ``years``: ``trajectory`` rows (years,
    capacity factor q, resistance factor r) at the start and after each of SAMPLES - 1
    equal steps; returns its rows. ``model``: an index of MODELS."""
    seg = _stressors(t, soc, temp_C)
    states = np.array((0.0, 0.0, 0.0, 0.0, 1e-8))
    mid, rates = np.empty(5), np.empty(8)
    trajectory[0, 0], trajectory[0, 1], trajectory[0, 2] = 0.0, 1.0, 1.0
    _day_rates(seg, 1.0, rates)
    if rates[5] <= 0.0:
        return 1
    n_days = 365.0 * years / rates[5] / (SAMPLES - 1)  # BLAST-Lite's days: a day lasts rates[5]
    for m in range(1, SAMPLES):
        q, _ = _outputs(states)
        _day_rates(seg, q, rates)
        _advance(states, rates, 0.5 * n_days, mid)
        q, _ = _outputs(mid)
        _day_rates(seg, max(q, 1e-3), rates)
        _advance(states, rates, n_days, mid)
        states[:] = mid
        q, r = _outputs(states)
        trajectory[m, 0], trajectory[m, 1], trajectory[m, 2] = years * m / (SAMPLES - 1), q, r
    return SAMPLES
