"""The life kernel (hlevo.model.life) against straightforward references written here from
BLAST-Lite 1.1.1's code: its rainflow turning points and breakpoints, each segment's
stressors point by point (the clipped SoC stepped at every capacity node, the rates'
trapezoids on the sampled day), and the states stepped with BLAST-Lite's rate expressions;
and the day series' rotation to midnight that feeds it (hlevo.model.day.midnight).
tests/test_day.py runs BLAST-Lite itself."""

from collections import deque

import numpy as np
import pytest

from hlevo.model import day, life

# ----------------------------------------------------------------------------- days


def _trips(t, top, dod, trips=12, regen=0.0, period=60.0):
    """``trips`` 20-minute linear discharges of ``dod`` from ``top``, each recharged in 30
    and held at ``top`` (flat); ``regen`` the depth of a sawtooth of regenerative charge
    every ``period`` s during the discharges (many reversals)."""
    soc = np.full_like(t, top)
    for k in range(trips):
        t0 = 6 * 3600 + k * 3000
        drop = (t >= t0) & (t < t0 + 1200)
        soc[drop] = top - dod * (t[drop] - t0) / 1200 + regen * ((t[drop] - t0) % period
                                                                  ) / period
        back = (t >= t0 + 1200) & (t < t0 + 3000)
        soc[back] = np.minimum(top, top - dod + 2 * dod * (t[back] - t0 - 1200) / 1800)
    return soc


def _days():
    """Days (t [s], SoC, T [degC]) that exercise the kernel: shallow and deep cycles, ones
    whose rescaled SoC clips at the top and at the bottom from several nodes on, a
    regenerative sawtooth, irregular steps with flats, a start above 1, three days at one
    shallow cycle each (breaks by time), and the shortest series."""
    t = np.arange(0, 86400 + 5.0, 10.0)
    days = {f"dod{d}": (t, _trips(t, 0.9, d)) for d in (0.1, 0.35)}
    days["deep"] = (t, _trips(t, 0.97, 0.6, trips=8))
    fine = np.arange(0, 86400 + 0.5, 1.0)
    days["regen"] = (fine, _trips(fine, 0.95, 0.3, regen=0.004, period=10.0))
    rng = np.random.default_rng(7)
    steps = rng.choice([0.5, 2.0, 5.0, 31.0, 45.0], 6000)
    walk = np.round(np.cumsum(rng.normal(0, 2e-3, 6000)) * 500) / 500  # (repeats: flats)
    days["walk"] = (np.cumsum(steps), np.clip(0.6 + walk, 0.02, 0.99))
    days["above_one"] = (t, _trips(t, 1.02, 0.3))
    slow = np.arange(0, 3 * 86400 + 5.0, 60.0)
    days["three_days"] = (slow, 0.8 + 0.05 * np.sin(2 * np.pi * slow / 86400))
    for n in (1, 2, 3, 4):
        days[f"n{n}"] = (np.arange(n) * 20.0, np.array([0.9, 0.5, 0.7, 0.2])[:n])
    return {k: (t, soc, 25 + 5 * (1 - soc) + 2 * np.sin(t / 5000)) for k, (t, soc) in
            days.items()}


DAYS = _days()

# ----------------------------------------------------------------------------- references


def _reversals(series):
    """rainflow.reversals (BLAST-Lite's blast/utils/rainflow.py)."""
    series = iter(series)
    x_last, x = next(series, None), next(series, None)
    if x_last is None or x is None:
        return
    d_last = x - x_last
    yield 0, x_last
    index = None
    for index, x_next in enumerate(series, start=1):
        if x_next == x:
            continue
        d_next = x_next - x
        if d_last * d_next < 0:
            yield index, x
        x = x_next
        d_last = d_next
    if index is not None:
        yield index + 1, x_next


def _cycle_ends(series):
    """The end index of each cycle of rainflow.extract_cycles, as BLAST-Lite takes them
    (sorted, each once)."""
    points, ends = deque(), []
    for point in _reversals(series):
        points.append(point)
        while len(points) >= 3:
            x1, x2, x3 = points[-3][1], points[-2][1], points[-1][1]
            if abs(x3 - x2) < abs(x2 - x1):
                break
            if len(points) == 3:
                ends.append(points[1][0])
                points.popleft()
            else:
                ends.append(points[-2][0])
                last = points.pop()
                points.pop()
                points.pop()
                points.append(last)
    while len(points) > 1:
        ends.append(points[1][0])
        points.popleft()
    return np.unique(np.array(ends, dtype=np.int64))


def _breakpoints(t, soc, max_time_diff_s=86400, max_efc_diff=1):
    """BLAST-Lite's ``_find_breakpoints`` and the last point."""
    efc = np.cumsum(np.abs(np.ediff1d(soc, to_begin=0))) / 2
    out, last = [], 0
    for i in _cycle_ends(soc):
        if t[i] - t[last] > max_time_diff_s:
            for i_time in range(last, i):
                if t[i_time] - t[last] > max_time_diff_s:
                    out.append(i_time)
                    last = i_time
            continue
        if efc[i] - efc[last] > max_efc_diff:
            out.append(i)
            last = i
    if not out or out[-1] != len(t) - 1:
        out.append(len(t) - 1)
    return np.array(out)


def _ua(x):
    """The anode potential [V] on the kernel's table, linear between its points."""
    return np.interp(np.clip(x, 0, 1), np.linspace(0, 1, life._UA_N + 1), life._UA_TABLE)


def _stressors(t, soc, temp):
    """Each segment's stressors (life._stressors' columns) point by point."""
    ends = _breakpoints(t, soc)
    starts = np.concatenate([[0], ends[:-1] + 1])
    seg = np.zeros((len(ends), life._N_SEG))
    for row, a, b in zip(seg, starts, ends):
        c, x = soc[a], soc[a:b + 1]
        row[[life._DAYS, life._S_A, life._S_MAX, life._S_MIN]] = (t[b] - t[a]) / 86400, c, \
            x.max(), x.min()
        keep, last = [a], t[a]  # the samples: at most LIFE_DT_S apart
        for i in range(a + 1, b):
            if t[i + 1] - last > life.LIFE_DT_S:
                keep.append(i)
                last = t[i]
        keep = np.unique(keep + [b])
        tn = (temp[keep] + 273.15) / 308.15
        span = t[b] - t[a]

        def mean(y, keep=keep, span=span):  # (the trapezoids)
            return np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t[keep])) / span

        if span > 0:
            row[life._Q3T] = mean(life._Q3_0 * np.exp(life._Q3_1 / tn))
            row[life._T55] = mean(temp[keep] - 55.0)
        for m, u in enumerate(life.U_NODES):
            xm = np.clip(c + (x - c) * (1 + u), 0, 1)
            xm[0] = min(max(c, 0.0), 1.0)
            row[life._EFC_U + m] = np.abs(np.diff(xm)).sum() / 2 / (1 + u)
            row[life._MEAN_U + m] = xm.mean()
            if span > 0:
                ua = _ua(c + (soc[keep] - c) * (1 + u))
                row[life._L1 + m] = np.log(mean(life._Q1_0 * np.exp(life._Q1_1 / tn) *
                                                np.exp(life._Q1_2 * (ua / 0.123) / tn)))
    seg[:, life._Q3T_Q] = seg[:, life._Q3T] ** (1 / life._Q4)
    seg[:, life._Q3T_R] = (life._R3 * seg[:, life._Q3T]) ** (1 / life._R4)
    return seg


def _calendar(row, u, col):
    """A segment's column ``col`` per U_NODES at ``u``: quadratic through three nodes."""
    nodes = life.U_NODES
    u = min(max(u, 0.0), nodes[-1])
    k = 1
    while k < len(nodes) - 2 and u > nodes[k]:
        k += 1
    x, y = nodes[k - 1:k + 2], row[col + k - 1:col + k + 2]
    return sum(y[j] * np.prod([(u - x[i]) / (x[j] - x[i]) for i in range(3) if i != j])
               for j in range(3))


def _day_rates(seg, q):
    """The states' rates at capacity ``q`` as BLAST-Lite writes the model: each power
    state's ``k`` of ``y = k x^p``, the sigmoid's ``k`` and ``k2``, the day's days and EFC."""
    u = 1.0 / q - 1.0
    acc, days, efc = np.zeros(6), 0.0, 0.0
    for row in seg:
        if row[life._DAYS] <= 0:
            continue
        c = row[life._S_A]
        dod = (min(c + (row[life._S_MAX] - c) * (1 + u), 1.0)
               - max(c + (row[life._S_MIN] - c) * (1 + u), 0.0))
        mean = _calendar(row, u, life._MEAN_U)
        n_efc = _calendar(row, u, life._EFC_U)
        q1 = np.exp(_calendar(row, u, life._L1))
        q3 = np.exp(life._Q3_2 * np.exp(dod ** 2)) * row[life._Q3T]
        q5 = life._Q5_0 + life._Q5_1 * dod * (mean / 0.6) * row[life._T55]
        acc += [q1 ** (1 / life._Q2) * row[life._DAYS],
                (life._R1 * q1) ** (1 / life._R2) * row[life._DAYS],
                q3 ** (1 / life._Q4) * n_efc, (life._R3 * q3) ** (1 / life._R4) * n_efc,
                n_efc / q5, (n_efc / q5) ** 2]
        days, efc = days + row[life._DAYS], efc + n_efc
    powers = [(acc[k] / dx) ** p if dx > 0 else 0.0 for k, (p, dx) in
              enumerate(((life._Q2, days), (life._R2, days), (life._Q4, efc), (life._R4, efc)))]
    return (*powers, acc[4] / efc if efc > 0 else 0.0, acc[5] / efc if efc > 0 else 0.0,
            days, efc)


def _advance(states, q, seg, n_days):
    """The states after ``n_days`` days at the rates at ``q``: on ``y = k x^p``, and on the
    sigmoid with Euler's second-order lag (life._sigmoid)."""
    *k, k_lam, k2, days, efc = _day_rates(seg, q)
    out = list(states)
    for j, (p, dx) in enumerate(((life._Q2, days), (life._R2, days), (life._Q4, efc),
                                 (life._R4, efc))):
        if k[j] > 0 and dx > 0:
            out[j] = k[j] * ((states[j] / k[j]) ** (1 / p) + dx * n_days) ** p
    y, p, dx = states[4], life._P_LAM, efc * n_days
    if k_lam > 0 and dx > 0 and y < 1 - 1e-12:
        w = np.log(-(2 / (y - 1)) - 1) ** (1 / p)
        curvature = (p - 1) / w - p * w ** (p - 1) * np.tanh(0.5 * w ** p)
        w += dx * (k_lam - 0.5 * k2 * curvature)
        out[4] = 2 * (0.5 - 1 / (1 + np.exp(w ** p)))
    return out


def _outputs(states):
    q_lam = 1.01 - states[4]
    return (min(1 - states[0] - states[2], q_lam),
            max(1 + states[1] + states[3], life._R5 + life._R6 / q_lam))


def _trajectory(seg, years):
    """life.simulate's trajectory from the stressors ``seg``: midpoint steps."""
    states = [0.0, 0.0, 0.0, 0.0, 1e-8]
    n_days = 365 * years / _day_rates(seg, 1.0)[-2] / (life.SAMPLES - 1)
    rows = [(0.0, 1.0, 1.0)]
    for m in range(1, life.SAMPLES):
        mid = _advance(states, _outputs(states)[0], seg, 0.5 * n_days)
        states = _advance(states, max(_outputs(mid)[0], 1e-3), seg, n_days)
        rows.append((years * m / (life.SAMPLES - 1), *_outputs(states)))
    return np.array(rows)

# ----------------------------------------------------------------------------- tests


@pytest.mark.parametrize("name", DAYS)
def test_the_turning_points_and_segments_are_blast_lite_s(name):
    """Bit for bit: the rainflow turning points and the breakpoints (its running EFC)."""
    t, soc, _ = DAYS[name]
    assert np.array_equal(life.turning_points(soc), _cycle_ends(soc))
    assert np.array_equal(life.segments(t, soc), _breakpoints(t, soc))


def test_the_days_exercise_the_kernel_s_cases():
    """The days above break by time, reverse many times, and clip at the top and at the
    bottom from some node on (so the references test what the fast paths skip)."""
    assert len(life.segments(*DAYS["three_days"][:2])) >= 3
    assert len(life.turning_points(DAYS["regen"][1])) > 1000
    for name, col in (("regen", life._S_MAX), ("regen", life._S_MIN), ("deep", life._S_MIN)):
        seg = life._stressors(*DAYS[name])
        c, edge = seg[:, life._S_A], seg[:, col]
        clips = [np.any((c + (edge - c) * (1 + u) - 0.5) ** 2 > 0.25) for u in life.U_NODES]
        assert not clips[0] and any(clips), (name, col)


@pytest.mark.parametrize("name", DAYS)
def test_the_stressors_are_the_pointwise_ones(name):
    """Each segment's stressors, against the clipped SoC stepped point by point at every
    node and the rates' trapezoids on the sampled day: to 1e-12 (rounding)."""
    t, soc, temp = DAYS[name]
    seg, ref = life._stressors(t, soc, temp), _stressors(t, soc, temp)
    assert seg.shape == ref.shape
    assert np.allclose(seg, ref, rtol=1e-12, atol=1e-15), np.abs(seg - ref).max(axis=0)


@pytest.mark.parametrize("name", ["dod0.1", "dod0.35", "deep", "regen", "walk", "three_days"])
def test_the_trajectory_is_blast_lite_s_rates_stepped(name):
    """life.simulate against its states stepped with BLAST-Lite's expressions of the rates
    (the power states' ``k``, the sigmoid's w), on the kernel's stressors: to 1e-12."""
    t, soc, temp = DAYS[name]
    trajectory = np.empty((life.SAMPLES, 3))
    assert life.simulate(0, t, soc, temp, 10.0, trajectory) == life.SAMPLES
    ref = _trajectory(life._stressors(t, soc, temp), 10.0)
    assert ref[-1, 1] < 0.98  # (it ages)
    assert np.allclose(trajectory, ref, rtol=1e-12, atol=0)


@pytest.mark.parametrize("width", [3, 8])
def test_midnight_rotates_the_day_series(width):
    """The rows after 24:00 to the front, their clock less a day; the rest unchanged."""
    rng = np.random.default_rng(width)
    rows = 5000
    clock = 6 * 3600 + np.cumsum(rng.uniform(0.5, 20.0, rows))
    clock *= (86400 + 4 * 3600) / clock[-1] * (1 + 1e-9)
    series = np.column_stack([clock, rng.random((rows, width - 1))])
    buffer = np.vstack([series, np.full((7, width), -1.0)])
    cut = int(np.argmax(clock > 86400))
    day.midnight(buffer, rows, 6 * 3600.0)
    expected = np.vstack([series[cut:], series[:cut]])
    expected[:rows - cut, 0] -= 86400
    assert np.array_equal(buffer[:rows], expected) and np.all(buffer[rows:] == -1.0)
    before = series[:cut].copy()
    day.midnight(before, cut, 6 * 3600.0)  # (nothing after midnight)
    assert np.array_equal(before, series[:cut])
    day.midnight(np.empty((0, width)), rows, 6 * 3600.0)  # (no buffer: a day not written)
