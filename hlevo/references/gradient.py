"""The paper's weighted-sum gradient method (problem (14), Algorithm 1) on hlevo's model,
and the epsilon-constraint reference that the same NLP gives with Np fixed.

``min Ns Np - w ||a||_2`` over a relaxed, continuous Np and either one acceleration per
propelled step (``profile: steps``, the paper's formulation) or the explorer's spline
coefficients (``profile: spline``), subject to the constraints of the forward model, by
direct transcription: speed, cell current and SoC of every step are NLP variables and the
model's equations are equality constraints, so every Jacobian and Hessian is sparse.
IPOPT (through CasADi, exact derivatives) solves it from every start of the grid
``a_init x NsNp_init`` for every weight; per weight the best successful solve is kept
(Algorithm 1, line 7), its Np rounded up and the design re-simulated with the Numba kernel.

Written in the linear forms that keep the problem sparse:

* ``v_j^2 = v_{j-1}^2 + 2 a_j dx``;
* ``eta Ns Np (V_oc(SoC_{j-1}) - R I_j) I_j = (m a_j + 1/2 rho S Cd v_j^2) v_j`` with
  ``0 <= I_j <= I_max`` (the bound picks the physical, smaller root);
* ``(SoC_{j-1} - SoC_j) C (v_{j-1} + v_j) = 2 dx I_j`` (no division by the speed);
* ``T_avg <= T_max`` as ``sum_j v_j + c_b v_q >= L^2 / (dx T_max)``: the braking speeds are
  ``v_q sqrt(1 - i / n_b)``, so they add ``c_b v_q`` with a constant ``c_b``; or, with
  ``route.time_limit: trip``, the trip time ``sum_j 2 dx / (v_{j-1} + v_j) + 2 L_b / v_q
  <= T_max`` (uniform braking from ``v_q`` to rest over ``L_b`` takes ``2 L_b / v_q``);
* the propulsion's ratings, where given: ``m a_j + 1/2 rho S Cd v_j^2 <= F_max`` and
  ``(m a_j + 1/2 rho S Cd v_j^2) v_j <= P_max`` on every propelled step;
* the cut-off ``V_oc(SoC_{j-1}) - R I_j >= v_cutoff`` on every propelled step, where SoC_min
  and I_max do not already imply it (:attr:`hlevo.problem.config.Experiment.v_cutoff_implied`);
* ``||a||_2 = sqrt(z)`` with ``z = sum a_j^2`` an extra variable (no dense Hessian block);
* with ``thermal``, the cell temperature of every propelled step, stepped like the kernel's:
  ``(T_j - T_{j-1}) m c_p (v_{j-1} + v_j) = 2 dx (R I_j^2 - g_th (T_{j-1} - T_coolant))``
  with ``T_j <= T_max``; the braking zone's heating bounded in closed form
  (:meth:`WeightedSumNLP._thermal_rows`);
* with ``ageing``, the end-of-life cell's current, SoC (and temperature) per step, on the
  same speeds: its own power balance and SoC recursion (its resistance and capacity) and
  every limit of the cell. (A margin of ``margins`` is in I_max and SoC_min already; the
  regenerative current's caps change only the braking zone's recovered energy, which no
  row uses.)

With Np fixed the weighted sum is ``max ||a||_2`` for any ``w > 0``: the epsilon-constraint
problem of the front at that Np. :func:`hlevo.runs.gradient.run_epsilon` solves it on a
grid of whole Np, each from several starts (constant profiles, the best design of the Np
below, a run's designs), and keeps the best design that the kernel finds feasible.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import pandas as pd
from scipy.linalg import block_diag

from ..model.day import DEAD_Q, DEAD_R
from ..model.forward import day_params, day_series, evaluate, kernel_params, simulate
from ..model.spaces import SplineSpace, hat_basis
from ..problem.config import Experiment, changed
from ..problem.schema import ConfigError
from ..search.dominance import front_indices

__all__ = ["DEPARTURES", "EPSILON_W", "WARM_START", "Departures", "Log", "Solve",
           "WeightedSumNLP", "charged_soc", "check_inputs", "constant_name", "constant_starts",
           "day_solves", "departures", "designs_frame", "epsilon_grid",
           "epsilon_grid_solves", "feasible_best", "run_starts", "smallest_pack",
           "solves_frame", "warm_name", "with_profile", "ws_name"]

_OK = ("Solve_Succeeded", "Solved_To_Acceptable_Level")


@dataclass(frozen=True)
class Solve:
    """One NLP solve: its start, outcome and (if it succeeded) the design it found."""

    w: float
    a_init_m_s2: float
    nsnp_init: float
    status: str
    success: bool
    iterations: int
    objective: float
    seconds: float
    n_parallel_continuous: float
    accel_m_s2: np.ndarray | None  # per propelled step
    coefficients: np.ndarray | None  # spline profile only
    start: str = "constant"  # what the start profile was


#: How a method takes a solve: ``log(name, solve)`` gives the solve called ``name``, from a
#: store of finished solves (:class:`hlevo.runs.gradient.Solves`) or ``solve()`` now.
Log = Callable[[str, Callable[[], Solve]], Solve]


def ws_name(w, a, c) -> str:
    return f"w {w!r} a_init {a!r} nsnp_init {c!r}"


def constant_name(n, a) -> str:
    return f"Np {n} constant {a!r}"


def warm_name(n, label) -> str:
    return f"Np {n} from {label}"


#: Relative margin on the speed, current, SoC, time and temperature limits (SoC: of the
#: usable window SoC_max - SoC_min; temperature: of T_max - T_start). IPOPT meets
#: constraints to about 1e-8, the kernel's feasibility test is exact: without the margin a
#: design on a limit can come back from re-simulation 1e-8 infeasible.
BACKOFF = 1e-6


class _Cell(NamedTuple):
    """One scenario of the cell in the NLP: its states (symbol, lower, upper bound), its
    power balance and SoC recursion (rows, lower, upper), its other rows, its terminal
    voltage per step."""

    states: list
    equations: list
    rows: list
    voltage: object


class WeightedSumNLP:
    """Problem (14) of an experiment, built once and solved for many weights and starts."""

    def __init__(self, experiment: Experiment, profile: str = "steps", max_iter: int = 3000,
                 mu_strategy: str = "adaptive", ipopt: dict | None = None):
        import casadi as ca  # imported here: only the baseline needs it

        self.experiment, self.profile = experiment, profile
        route, pack = experiment.route, experiment.pack
        self._p = p = kernel_params(experiment)
        self._n = n = route.n_propelled
        self.n_series = ns = experiment.n_series
        self.lo, self.hi = route.accel_bounds_m_s2()
        m0 = experiment.capsule.passive_mass_kg
        mass_per_cell = float(experiment.capsule_mass_kg(1) - m0)

        n_par = ca.MX.sym("Np")
        a, controls, control_bounds = self._controls(ca)
        v, z, w = ca.MX.sym("v", n), ca.MX.sym("z"), ca.MX.sym("w")
        # with a timetable the cells' departures and the aged cell are parameters (DEPARTURES);
        # with a life the aged cell's factors are variables, linearised in the profile about
        # a design (its profile and their gradients, parameters: _life_rows)
        self._day = (ca.MX.sym("day", len(DEPARTURES)) if experiment.timetable is not None
                     else None)
        self._lin = (ca.MX.sym("lin", 3 * n) if self._day is not None
                     and experiment.life is not None else None)
        self._factors = None if self._lin is None else (ca.MX.sym("q"), ca.MX.sym("r"))
        params = ca.vertcat(*(s for s in (w, self._day, self._lin) if s is not None))
        v_prev = ca.vertcat(0, v[:-1])
        n_cells = ns * n_par
        thrust = (m0 + n_cells * mass_per_cell) * a + p.half_rho_s_cd_kg_m * v**2
        traction = thrust * v
        new = self._cell_rows(ca, False, v, v_prev, n_cells, traction)
        limits = self._limit_rows(thrust, v, new.voltage)
        # the paper's variables and rows first, in their order; the service's after them
        xs = [(n_par, pack.n_parallel_min, pack.n_parallel_max),
              (controls, *control_bounds), (v, 0.0, (1 - BACKOFF) * p.v_max_m_s),
              *new.states[:2], (z, 0.0, np.inf)]
        gs = [((v**2 - v_prev**2 - 2 * a * route.dx_m) / 1e4, 0.0, 0.0), *new.equations,
              ((z - ca.sumsqr(a)) / 1e3, 0.0, 0.0), (self._time_row(ca, v, v_prev), 0.0, np.inf),
              *((row, 0.0, np.inf) for row in limits)]
        xs, gs = xs + new.states[2:], gs + new.rows
        if self._aged:  # the end-of-life cell, on the same motion
            eol = self._cell_rows(ca, True, v, v_prev, n_cells, traction)
            xs, gs = xs + eol.states, gs + eol.equations + eol.rows
        if self._lin is not None:
            life_xs, life_gs = self._life_rows(ca, a)
            xs, gs = xs + life_xs, gs + life_gs
        x = ca.vertcat(*(sym for sym, _, _ in xs))
        g = ca.vertcat(*(row for row, _, _ in gs))
        self._lbx, self._ubx = (np.concatenate([np.broadcast_to(b[k], (sym.shape[0],))
                                                for sym, *b in xs]) for k in (0, 1))
        self._lbg, self._ubg = (np.concatenate([np.broadcast_to(b[k], (row.shape[0],))
                                                for row, *b in gs]) for k in (0, 1))
        scale = ns * pack.n_parallel_max + w * float(np.linalg.norm(self.hi))
        f = (n_cells - w * ca.sqrt(z)) / scale
        self._solver = ca.nlpsol("weighted_sum", "ipopt", {"x": x, "f": f, "g": g, "p": params}, {
            "ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": 0,
            "ipopt.max_iter": max_iter,
            # adaptive barrier update instead of IPOPT's default monotone one: on the long
            # routes at large w several times faster (1000 km, w = 1e5: 68 s against more
            # than 10 min); on Geneva-Zurich 2x slower per solve but a better optimum at
            # 7 of the 9 weights (benchmarks/bench_baseline.py --mu monotone adaptive)
            "ipopt.mu_strategy": mu_strategy,
            "ipopt.honor_original_bounds": "yes",  # no 1e-8 bound relaxation in the result
            **{f"ipopt.{k}": v for k, v in (ipopt or {}).items()}})
        self._objective = ca.Function("objective", [x, w], [n_cells - w * ca.sqrt(z)])
        self._accel = ca.Function("accel", [x], [a])

    def _controls(self, ca):
        """The NLP's controls: per-step accelerations, or the explorer's spline
        coefficients (``profile: spline``); returns (accelerations, controls, their bounds)."""
        if self.profile == "spline":
            self.space = SplineSpace(self.experiment)
            basis = block_diag(*self.space.bases)
            coef = ca.MX.sym("c", basis.shape[1])
            a = self.lo + (self.hi - self.lo) * ca.mtimes(ca.DM(basis), coef)
            self._n_controls = basis.shape[1]
            return a, coef, (np.zeros(basis.shape[1]), np.ones(basis.shape[1]))
        a = ca.MX.sym("a", self.experiment.route.n_propelled)
        self._n_controls = a.shape[0]
        return a, a, (self.lo, self.hi)

    def _time_row(self, ca, v, v_prev):
        """The time limit as a row >= 0: on ``T_avg`` the mean speed to spare, or with
        ``route.time_limit: trip`` the seconds to spare (braking in closed form)."""
        route, dx = self.experiment.route, self.experiment.route.dx_m
        if route.time_limit == "trip":  # seconds to spare, >= 0
            brake_m = (route.n_steps - self._n) * dx
            return ((1 - BACKOFF) * route.t_max_s - ca.sum1(2 * dx / (v_prev + v))
                    - 2 * brake_m / v[-1]) / 1e2
        c_brake = float(np.sum(route.braking_speed_fractions()))
        return (ca.sum1(v) + c_brake * v[-1]
                - (1 + BACKOFF) * route.length_m**2 / (dx * route.t_max_s)) / 1e4

    @property
    def _aged(self) -> bool:
        """Whether the NLP has an end-of-life cell: the experiment's ``ageing``, or with a
        timetable its ``life``."""
        return self._p.n_scenarios > 1 or (self._day is not None
                                            and self.experiment.life is not None)

    def _life_rows(self, ca, a) -> tuple[list, list]:
        """With a life, the aged cell's capacity and resistance factors as variables, and
        their rows: each equal to its value at the linearisation's design plus its gradient
        times the accelerations' change (the parameters ``lin``: the design's profile, the
        gradients)."""
        n, q, r = self._n, *self._factors
        a0, dq, dr = (self._lin[k * n:(k + 1) * n] for k in range(3))
        xs = [(q, DEAD_Q, 1.0), (r, 1.0, DEAD_R)]
        gs = [(q - self._day[4] - ca.dot(dq, a - a0), 0.0, 0.0),
              ((r - self._day[5] - ca.dot(dr, a - a0)) / 10.0, 0.0, 0.0)]
        return xs, gs

    def _scenario(self, eol: bool) -> tuple:
        """A cell's SoC [-] and temperature [degC] at departure, resistance [ohm] and
        capacity [A s]: the trip's (SoC_max, t_start_C), or with a timetable the day's
        (the parameters of :data:`DEPARTURES`)."""
        p, d = self._p, self._day
        if d is None:
            return (p.soc_start, p.t_start_C, *((p.eol_r_cell_ohm, p.eol_capacity_As) if eol
                                                  else (p.r_cell_ohm, p.capacity_As)))
        if eol:
            q, r = self._factors or (d[4], d[5])
            return d[2], d[3], p.r_cell_ohm * r, p.capacity_As * q
        return d[0], d[1], p.r_cell_ohm, p.capacity_As

    def _cell_rows(self, ca, eol: bool, v, v_prev, n_cells, traction_W) -> _Cell:
        """One scenario of the cell (the new cell, or with ``eol`` the end-of-life cell:
        its resistance and capacity) on the shared motion: its current, SoC and (with
        ``thermal``) temperature per propelled step, with their bounds, equations and the
        other limits. The new cell's cut-off is a row of :meth:`_limit_rows` (the paper's
        order), the end-of-life cell's is here: both unless SoC_min and I_max imply it for
        every cell (:attr:`hlevo.problem.config.Experiment.v_cutoff_implied`)."""
        p, n, dx = self._p, self._n, self.experiment.route.dx_m
        name = "_eol" if eol else ""
        soc_start, t_start, r_cell, capacity_As = self._scenario(eol)
        i, soc = ca.MX.sym(f"I{name}", n), ca.MX.sym(f"soc{name}", n)
        soc_prev = ca.vertcat(soc_start, soc[:-1])
        ocv = float(p.ocv_V[0])  # linear in the table, clamped: numpy.interp exactly
        for k in range(len(p.ocv_soc) - 1):
            x0, x1 = float(p.ocv_soc[k]), float(p.ocv_soc[k + 1])
            ocv = ocv + float(p.ocv_slope[k]) * (ca.fmin(ca.fmax(soc_prev, x0), x1) - x0)
        soc_low = p.soc_min + BACKOFF * (p.soc_start - p.soc_min)
        states = [(i, 0.0, (1 - BACKOFF) * p.i_max_A), (soc, soc_low, p.soc_start)]
        pairs, pair_rows, rc = self._pair_rows(ca, eol, i, v, v_prev)
        if pairs:  # the source behind R0: the OCV less the RC pairs' voltages
            ocv = ocv - sum(ca.vertcat(0, v_k[:-1]) for v_k, _, _ in pairs)
        equations = [
            ((p.efficiency * n_cells * (ocv - r_cell * i) * i - traction_W) / 1e6, 0.0, 0.0),
            (((soc_prev - soc) * capacity_As * (v_prev + v) - 2 * dx * i) / 1e4, 0.0, 0.0)]
        rows = []
        if eol and not self.experiment.v_cutoff_implied:
            cutoff_V = self.experiment.cell.v_cutoff_V
            rows.append((ocv - r_cell * i - (1 + BACKOFF) * cutoff_V, 0.0, np.inf))
        if p.heat_capacity_J_K > 0:
            temp = ca.MX.sym(f"T{name}", n)
            states.append((temp, -np.inf, self._t_high))
            rows += self._thermal_rows(ca, temp, t_start, i, r_cell, v, v_prev, rc)
        return _Cell(states + pairs, equations + pair_rows, rows, ocv - r_cell * i)

    def _pair_rows(self, ca, eol: bool, i, v, v_prev) -> tuple[list, list, tuple | None]:
        """A Thevenin cell's RC pairs (docs/model.md, The Thevenin cell): each pair's voltage
        per propelled step (states, unbounded), its exact update at the step's current
        (rows), and the pairs' heat ``sum v_i^2 / R_i`` at each step's start with the sum
        of their resistances and the bound of their heat in braking (:meth:`_thermal_rows`);
        none, and None, for the paper's cell."""
        p, dx = self._p, self.experiment.route.dx_m
        name = "_eol" if eol else ""
        dt = 2 * dx / ca.fmax(v_prev + v, 1e-3)  # (IPOPT may try a capsule at rest)
        pairs, rows, heat, decay = [], [], None, 0
        for k in range(p.n_rc):
            r_k, tau_k = float(p.rc_r_ohm[1 if eol else 0, k]), float(p.rc_tau_s[k])
            v_k = ca.MX.sym(f"v_rc{k}{name}", self._n)
            before = ca.vertcat(0, v_k[:-1])
            e = ca.exp(-dt / tau_k)
            pairs.append((v_k, -np.inf, np.inf))
            rows.append((v_k - before * e - r_k * i * (1 - e), 0.0, 0.0))
            heat = before**2 / r_k if heat is None else heat + before**2 / r_k
            decay = decay + v_k[-1]**2 * tau_k / r_k
        r_sum = float(np.sum(p.rc_r_ohm[1 if eol else 0, :p.n_rc]))
        return pairs, rows, None if heat is None else (heat, r_sum, decay)

    @property
    def _t_high(self) -> float:
        """The NLP's cell temperature bound: T_max less BACKOFF of T_max - T_start."""
        p = self._p
        return p.t_max_C - BACKOFF * (p.t_max_C - p.t_start_C)

    def _thermal_rows(self, ca, temp, t_start, i, r_cell, v, v_prev, rc=None) -> list:
        """The kernel's heat balance on every propelled step, ``(T_j - T_{j-1}) m c_p
        (v_{j-1} + v_j) = 2 dx (R I_j^2 - g_th (T_{j-1} - T_coolant))`` (no division by the
        speed), and the braking zone's heating bounded in closed form.

        Bounded, not transcribed: the braking zone's exact temperatures would need its
        regenerative current, a min of i_charge_max, the regen power and the charge-voltage
        cap (not smooth), with SoC states for every braking step of every scenario, for a
        change of hundredths of a kelvin (i_charge_max^2 R t_b / m c_p). The bound: each
        braking step's heat is at most ``Q = R i_charge_max^2``; while ``beta = g_th dt /
        m c_p <= 1`` a step's new temperature grows with the old one and with the heat, so
        the braking temperatures stay below those of the recursion at ``Q`` from T_q, which
        run monotonically from T_q towards ``T_coolant + Q / g_th``. If that steady state
        is within the limit, so is every braking temperature (T_q is bounded already);
        otherwise (always when adiabatic) the recursion's rise over the braking time
        ``t_b = 2 L_b / v_q`` is below ``(Q - g_th (T_q - T_coolant)) t_b / m c_p``: the
        row ``(T_high - T_q) v_q >= (Q - g_th (T_q - T_coolant)) 2 L_b / m c_p``. The
        braking steps' largest ``dt`` is the last one's, ``tau / v_q``: ``beta <= 1`` is
        the row ``v_q >= g_th tau / m c_p`` (far from binding on any capsule that moves).
        A Thevenin cell's RC pairs (``rc``: their heat, the sum of their resistances, and
        ``sum v_i,q^2 tau_i / R_i`` of their voltages at the braking's start) add their heat
        to each propelled step's; in braking a pair's voltage relaxes from ``v_i,q`` towards
        ``-R_i I``, ``v_i^2 <= 2 v_i,q^2 e^(-2t/tau_i) + 2 (R_i I_charge_max)^2``, so their
        heat over the braking is below ``sum v_i,q^2 tau_i / R_i`` plus ``2 R_i
        I_charge_max^2`` each in ``Q``; the rise's row is then there whatever the steady
        state.
        With a timetable (the resistance a parameter) the rise's row is there whatever the
        steady state: it bounds the rise in either case."""
        p, route = self._p, self.experiment.route
        dx, c_th, g_th = route.dx_m, p.heat_capacity_J_K, p.g_th_W_K
        t_prev = ca.vertcat(t_start, temp[:-1])
        joule = r_cell * i**2 if rc is None else r_cell * i**2 + rc[0]
        heat = joule - g_th * (t_prev - p.t_coolant_C)
        rows = [(((temp - t_prev) * c_th * (v_prev + v) - 2 * dx * heat) / 1e4, 0.0, 0.0)]
        brake_m = (route.n_steps - self._n) * dx
        q_w = r_cell * p.i_charge_max_A**2
        if rc is not None:
            q_w += 2 * rc[1] * p.i_charge_max_A**2
        if (rc is not None or self._day is not None or g_th == 0
                or p.t_coolant_C + q_w / g_th > self._t_high):
            rise = (q_w - g_th * (temp[-1] - p.t_coolant_C)) * 2 * brake_m / c_th
            if rc is not None:
                rise = rise + rc[2] * v[-1] / c_th
            rows.append((((self._t_high - temp[-1]) * v[-1] - rise) / 1e2, 0.0, np.inf))
        if g_th > 0:
            s = np.concatenate([[1.0], route.braking_speed_fractions()])
            tau = float(np.max(2 * dx / (s[:-1] + s[1:])))
            rows.append(((v[-1] - g_th * tau / c_th) / 1e2, 0.0, np.inf))
        return rows

    def _limit_rows(self, thrust, v, cell_voltage) -> list:
        """The optional limits, each a block of rows >= 0 (none without them: the paper's
        NLP): thrust and traction-power ratings, the cell's cut-off voltage."""
        prop, cell = self.experiment.propulsion, self.experiment.cell
        rows = []
        if prop.max_thrust_N is not None:
            rows.append(((1 - BACKOFF) * prop.max_thrust_N - thrust) / 1e5)
        if prop.max_traction_power_W is not None:
            rows.append(((1 - BACKOFF) * prop.max_traction_power_W - thrust * v) / 1e6)
        if not self.experiment.v_cutoff_implied:
            rows.append(cell_voltage - (1 + BACKOFF) * cell.v_cutoff_V)
        return rows

    def start(self, a_init_m_s2: float, nsnp_init: float, accel=None) -> np.ndarray:
        """Initial point: a constant acceleration (clipped to each zone), or the per-step
        profile ``accel``, with the states of its simulation."""
        n_par = min(max(nsnp_init / self.n_series, self.experiment.pack.n_parallel_min),
                    self.experiment.pack.n_parallel_max)
        if accel is None:
            accel = np.full(self._n, a_init_m_s2)
        accel = np.clip(accel, self.lo, self.hi)
        profile = simulate(self.experiment, accel, max(1, round(n_par))).profile
        prop = profile.iloc[1:self._n + 1]  # the first row is the capsule at rest
        p = self._p

        def padded(values, fill):  # a capsule that stopped has a shorter profile
            return np.concatenate([values, np.full(self._n - len(values), fill)])

        def cell(prefix):  # one scenario's states, within their bounds
            states = [padded(np.clip(prop[f"{prefix}cell_current_A"].to_numpy(), 0,
                                     p.i_max_A), 0.0),
                      padded(np.clip(prop[f"{prefix}soc"].to_numpy(), p.soc_min,
                                     p.soc_start), p.soc_min)]
            if p.heat_capacity_J_K > 0:
                states.append(padded(np.minimum(prop[f"{prefix}cell_temperature_C"]
                                                .to_numpy(), self._t_high), p.t_start_C))
            return states + _pair_states(p, 1 if prefix else 0, states[0], v, dx)

        v, dx = padded(prop.speed_m_s.to_numpy(), 1.0), self.experiment.route.dx_m
        new = cell("")
        if self.profile == "spline":
            frac = (accel - self.lo) / np.where(self.hi > self.lo, self.hi - self.lo, 1.0)
            controls = np.concatenate([np.full(k, np.mean(frac[s]))
                                       for k, s in zip(self.space.knots.values(),
                                           self.experiment.route.zone_slices())])
        else:
            controls = accel
        # in the order of the NLP's variables: the paper's, then the service's
        # (the aged cell of a life: its states start at the new cell's)
        aged = [] if not self._aged else cell("eol_") if p.n_scenarios > 1 else new
        factors = [] if self._lin is None else [np.ones(2)]  # (set by solve)
        return np.concatenate([[n_par], controls, v, *new[:2], [np.sum(accel**2)], *new[2:],
                               *aged, *factors])

    def solve(self, w: float, a_init_m_s2: float, nsnp_init: float, *,
              n_parallel: int | None = None, accel=None, start: str = "constant",
              day: Departures | None = None, radius: float = math.inf) -> Solve:
        """One IPOPT solve; a failure is reported in the result, never raised.

        ``n_parallel`` fixes Np (the epsilon-constraint problem); ``accel`` replaces the
        constant start by a per-step profile, described by ``start``. With a timetable
        ``day`` gives the :class:`Departures` (default: the start's own day at its Np
        rounded up, :func:`departures`), and ``radius`` [m/s^2] bounds each acceleration's
        change from the profile of ``day``'s linearisation.
        """
        t0 = time.perf_counter()
        lbx, ubx = self._lbx.copy(), self._ubx.copy()
        if n_parallel is not None:
            lbx[0] = ubx[0] = n_parallel
            nsnp_init = n_parallel * self.n_series
        x0 = self.start(a_init_m_s2, nsnp_init, accel)
        params = [w]
        if self._day is not None:
            if day is None:
                profile = np.clip(np.asarray(self._accel(x0)).ravel(), self.lo, self.hi)
                day = departures(self.experiment, profile, math.ceil(x0[0] - 1e-9))
            params.append(day.values)
        if self._lin is not None:
            params += [day.accel_m_s2, day.dq, day.dr]
            x0[-2:] = day.values[4:6]  # (the start's factors: those of the linearisation)
            a = slice(1, 1 + self._n)  # (the per-step accelerations: the trust region)
            lbx[a] = np.maximum(lbx[a], day.accel_m_s2 - radius)
            ubx[a] = np.minimum(ubx[a], day.accel_m_s2 + radius)
        params = np.concatenate([np.ravel(v) for v in params])
        try:
            res = self._solver(x0=x0, p=params, lbx=lbx, ubx=ubx, lbg=self._lbg, ubg=self._ubg)
            stats = self._solver.stats()
            status, iterations = stats["return_status"], int(stats["iter_count"])
        except RuntimeError as exc:  # CasADi raises on evaluation errors
            return Solve(w, a_init_m_s2, nsnp_init, f"error: {exc}".splitlines()[0], False, 0,
                         math.nan, time.perf_counter() - t0, math.nan, None, None, start)
        x = np.asarray(res["x"]).ravel()
        accel = np.clip(np.asarray(self._accel(x)).ravel(), self.lo, self.hi)
        coef = x[1:1 + self._n_controls] if self.profile == "spline" else None
        return Solve(w, a_init_m_s2, nsnp_init, status, status in _OK, iterations,
                     float(self._objective(x, w)), time.perf_counter() - t0, float(x[0]),
                     accel, coef, start)



def _pair_states(p, scenario: int, current, v, dx: float) -> list[np.ndarray]:
    """A Thevenin cell's RC pairs' voltages [V] on the propelled steps of currents
    ``current`` [A] and speeds ``v`` [m/s] (the NLP's start; none for the paper's cell):
    the kernel's exact update, step by step."""
    dt = 2 * dx / (np.concatenate([[0.0], v[:-1]]) + v)
    out = []
    for k in range(p.n_rc):
        e = np.exp(-dt / p.rc_tau_s[k])
        v_k = np.empty(len(current))
        before = 0.0
        for j, (i, e_j) in enumerate(zip(current, e)):
            before = v_k[j] = before * e_j + p.rc_r_ohm[scenario, k] * i * (1 - e_j)
        out.append(v_k)
    return out


#: The NLP's parameters with a timetable: the new cell's lowest SoC [-] and highest
#: temperature [degC] at a trip's departure over the day, the aged cell's (at the life's
#: end, or the experiment's fixed ``ageing``) and its capacity and resistance factors.
DEPARTURES = ("soc_new", "t_new_C", "soc_aged", "t_aged_C", "q_aged", "r_aged")


@dataclass(frozen=True)
class Departures:
    """A design's day as the NLP takes it (:data:`DEPARTURES`). With a life also the
    gradients of the aged cell's capacity and resistance factors in the design's per-step
    accelerations [1/(m/s^2)] (forward differences of the kernel, :func:`departures`), about
    ``accel_m_s2``, and whether the kernel flies the design (``feasible``) with its
    ||a||_2 [m/s^2]."""

    values: np.ndarray
    accel_m_s2: np.ndarray
    feasible: bool
    accel_norm: float
    dq: np.ndarray | None = None
    dr: np.ndarray | None = None


def charged_soc(experiment: Experiment, resistance_factor: float) -> float:
    """The SoC a turnaround's charge ends at with the cell's resistance times
    ``resistance_factor`` (:func:`hlevo.model.day.full_soc`: the CV current at the cut-off)."""
    p, d = kernel_params(experiment), day_params(experiment)
    target = p.v_charge_max_V - p.r_cell_ohm * resistance_factor * d.i_cutoff_A
    return float(min(np.interp(target, p.ocv_V, p.ocv_soc), p.soc_start))


#: The forward-difference step [m/s^2] of :func:`departures`' gradients, and the knots
#: per propelled zone of the smooth directions they are taken along.
DIFFERENCE_STEP, DIFFERENCE_KNOTS = 1e-3, 24


def directions(experiment: Experiment) -> np.ndarray:
    """(steps, directions): the smooth directions of the profile that :func:`departures`
    differentiates the life along, per propelled zone the hats of DIFFERENCE_KNOTS knots
    (:func:`hlevo.model.spaces.hat_basis`; a zone of fewer steps, one per step)."""
    zones = experiment.route.zone_slices()
    return block_diag(*(hat_basis(DIFFERENCE_KNOTS, z.stop - z.start) for z in zones))


def difference_steps(experiment: Experiment, accel_m_s2: np.ndarray, basis: np.ndarray
                     ) -> np.ndarray:
    """The signed step [m/s^2] along each direction (column of ``basis``) that keeps the
    profile within its zones' bounds: DIFFERENCE_STEP up, else down, else the larger of
    the two rooms (a hat over steps at both bounds of its zone)."""
    lo, hi = experiment.route.accel_bounds_m_s2()
    def room(gap):  # the largest step along each direction within ``gap`` of a bound
        return np.divide(gap[:, None], basis, out=np.full(basis.shape, np.inf),
                         where=basis > 0).min(axis=0)

    up, down = room(hi - accel_m_s2), room(accel_m_s2 - lo)
    return np.where(up >= DIFFERENCE_STEP, DIFFERENCE_STEP,
                    np.where(down >= DIFFERENCE_STEP, -DIFFERENCE_STEP,
                             np.where(up >= down, up, -down)))


def departures(experiment: Experiment, accel_m_s2, n_parallel: int,
               gradients: bool = True) -> Departures:
    """The :class:`Departures` of a design's day: the new cell's lowest SoC and highest
    temperature at a departure, from its day series; the aged cell's at the life's end
    (or the fixed ``ageing``), departing at the end of its charge and the new cell's
    temperature. (A new cell that fails its day is not aged: the aged cell is the new.)
    With a life and ``gradients``, the aged factors' gradients: forward differences of
    DIFFERENCE_STEP along each of the smooth :func:`directions` ``B`` (within the zones'
    bounds, :func:`difference_steps`), one kernel call, as the per-step gradient ``B (B^T B)^-1
    g_B`` of the directional derivatives ``g_B``: a direction's predicted change is that
    of its projection on the directions. (Per-step differences are no gradient of the
    life: its throughput counts |dSoC|, which has no derivative where the SoC is flat,
    and a sum of single steps' changes missed the resistance's change along the whole
    profile by a factor of 40 and its sign.)"""
    accel = np.asarray(accel_m_s2, float)
    n = max(int(n_parallel), 1)
    d = day_series(experiment, accel, n)
    series = d.series
    trips = series[series["trip"] > 0]
    first = trips.groupby("trip").head(1).index
    before = series.loc[np.maximum(first - 1, 0)]
    soc_new, t_new = float(before["soc"].min()), float(before["cell_temperature_C"].max())
    q, r = d.aged["q_eol"], d.aged["r_eol"]
    if not (np.isfinite(q) and np.isfinite(r)):
        q, r = 1.0, 1.0
    values = np.array([soc_new, t_new, charged_soc(experiment, r), t_new, q, r])
    if not (gradients and experiment.life is not None):
        m = evaluate(experiment, accel[None], n).metrics
        return Departures(values, accel, bool(m["feasible"][0]), float(m["accel_norm"][0]))
    basis = directions(experiment)
    h = difference_steps(experiment, accel, basis)
    m = evaluate(experiment, np.vstack([accel, accel + (basis * h).T]), n).metrics
    to_steps = basis @ np.linalg.inv(basis.T @ basis)
    dq, dr = (to_steps @ np.nan_to_num(np.divide(m[k][1:] - m[k][0], h, out=np.zeros(len(h)),
                                                 where=h != 0))
              for k in ("eol_capacity_fraction", "eol_resistance_factor"))
    return Departures(values, accel, bool(m["feasible"][0]), float(m["accel_norm"][0]), dq, dr)


#: With a life: the most solves of :func:`day_solves` after its first, the first radius
#: [m/s^2] of its trust region (the largest change of one acceleration), the radius below
#: which it stops, and the longest a solve may take [s] (IPOPT's ``max_cpu_time``: an NLP
#: with no feasible point can take many minutes to say so).
DAY_STEPS, DAY_RADIUS, DAY_RADIUS_MIN, DAY_CPU_S = 12, 0.05, 1e-3, 120.0


def day_solves(experiment: Experiment, nlp: WeightedSumNLP, log: Log, name: str, n: int,
               accel_m_s2, label: str, first: Callable[[Departures], Solve]) -> list[Solve]:
    """The epsilon solves at Np ``n`` from the profile ``accel_m_s2``: ``first()`` the
    first solve; without a timetable that is all. With one, ``first(departures)``, on the
    start's own day (:func:`departures`); without a life that is all. With one, the aged
    cell's capacity and resistance factors are steep functions of the profile (the
    design's own day, ten years of it): the NLP
    takes them linearised about a design, and a trust region keeps each solve near the
    best design the kernel flies (the start or the first solve's; none: the first solve
    is all), each acceleration within a radius of its value. A solve that the kernel
    flies with a larger ||a||_2 becomes that design (linearised anew, the radius
    doubled); any other halves the radius. It stops after :data:`DAY_STEPS` solves after
    the first or below :data:`DAY_RADIUS_MIN`. (From a design the kernel does not fly,
    a solve linearised about it, without a trust region, ran into IPOPT's time limit.)"""
    if experiment.timetable is None:
        return [log(name, first)]
    start = departures(experiment, accel_m_s2, n)
    s = log(name, lambda: first(start))
    solves = [s]
    if experiment.life is None:
        return solves
    best, radius = (start if start.feasible else None), DAY_RADIUS
    for step in range(1, DAY_STEPS + 1):
        found = departures(experiment, s.accel_m_s2, n) if s.success else None
        if found is not None and found.feasible and (best is None
                                                     or found.accel_norm > best.accel_norm):
            best, radius = found, (radius if step == 1 else 2.0 * radius)
        elif step > 1:
            radius *= 0.5
        if best is None or radius < DAY_RADIUS_MIN:
            break
        s = log(f"{name} step {step}", lambda best=best, radius=radius, step=step: nlp.solve(
            EPSILON_W, 0.0, 0.0, n_parallel=n, accel=best.accel_m_s2, day=best, radius=radius,
            start=f"{label}, step {step} (radius {radius:.3g})"))
        solves.append(s)
    return solves


def with_profile(experiment: Experiment, profile: str | None) -> Experiment:
    """``experiment`` with ``baseline.profile`` set to ``profile`` (None: as it is)."""
    if profile is None or profile == experiment.baseline.profile:
        return experiment
    return changed(experiment, {"baseline.profile": profile}, "--profile")


def designs_frame(experiment: Experiment, frame: pd.DataFrame, accel: np.ndarray,
                   n_parallel: np.ndarray) -> pd.DataFrame:
    """``frame`` (one row per design) with the designs' objectives, every metric of a fresh
    kernel simulation and whether each is non-dominated among the feasible ones."""
    frame = frame.reset_index(drop=True)
    if not len(frame):
        return frame
    result = evaluate(experiment, accel, n_parallel)
    F = experiment.objectives.F(result.metrics)
    for k, column in enumerate(experiment.objectives.columns):
        frame[column] = F[:, k]
    metrics = result.frame().drop(columns=["n_parallel"])
    frame["n_parallel"] = n_parallel
    frame = pd.concat([frame, metrics], axis=1)
    G = np.where(result.metrics["feasible"][:, None], 0.0, 1.0)
    frame["nondominated"] = np.isin(np.arange(len(frame)), front_indices(F, G))
    return frame


#: The weight of the epsilon-constraint solves: with Np fixed any w > 0 gives max ||a||_2;
#: this one makes the scaled objective about -||a||_2 / ||a_max||_2, in [-1, 0].
EPSILON_W = 1e6
#: IPOPT's options for a solve that starts from a good design (the Np below, a run's): the
#: start is kept close to its bounds and the barrier starts small, so that the iterates
#: improve on its structure instead of leaving it (from the interior, IPOPT ends below the
#: explorer's bang-bang designs at every Np of Geneva-Zurich; from here, above them).
WARM_START = {"warm_start_init_point": "yes", "warm_start_bound_push": 1e-9,
              "warm_start_mult_bound_push": 1e-9, "bound_push": 1e-9, "mu_init": 1e-6}


def epsilon_grid(smallest: int, largest: int) -> list[int]:
    """The default Np grid: the smallest feasible pack, the next two steps of 1 and 2,
    then every multiple of 10 and the largest."""
    grid = {smallest, smallest + 1, smallest + 3, largest}
    grid |= set(range(10 * (smallest // 10 + 1), largest, 10))
    return sorted(n for n in grid if smallest <= n <= largest)


def feasible_best(experiment: Experiment, candidates: list[tuple[str, np.ndarray]],
                   n_parallel: int) -> tuple[str, np.ndarray] | None:
    """The candidate profile with the largest ||a||_2 that the kernel finds feasible at
    ``n_parallel`` (one kernel call), or None."""
    if not candidates:
        return None
    result = evaluate(experiment, np.array([a for _, a in candidates]), n_parallel)
    ok = np.flatnonzero(result.metrics["feasible"])
    if not ok.size:
        return None
    return candidates[ok[np.argmax(result.metrics["accel_norm"][ok])]]


def constant_starts(experiment: Experiment, nlp: WeightedSumNLP, n: int, log: Log,
                     solved: dict, warm: WeightedSumNLP | None = None
                     ) -> list[tuple[str, np.ndarray]]:
    """The epsilon-constraint solves at ``n`` from the constant starts (once per Np:
    kept in ``solved``), as (label, profile) candidates; with a timetable each start's
    :func:`day_solves` (the later ones by ``warm``)."""
    if n not in solved:
        solved[n] = []
        for a in experiment.baseline.a_init_m_s2:
            def first(day=None, a=a):
                return nlp.solve(EPSILON_W, a, 0.0, n_parallel=n, start=f"constant {a:g}",
                                 day=day)
            found = day_solves(experiment, warm or nlp, log, constant_name(n, a), n,
                               np.clip(np.full(len(nlp.lo), a), nlp.lo, nlp.hi),
                               f"constant {a:g}", first)
            solved[n] += [(f"IPOPT from {s.start}", s.accel_m_s2) for s in found if s.success]
    return solved[n]


def smallest_pack(experiment: Experiment, nlp: WeightedSumNLP, log: Log,
                   solved: dict, warm: WeightedSumNLP | None = None) -> int | None:
    """The smallest Np with a feasible profile that the method finds: the relaxed
    minimum-cells solves (w = 1) give a lower bound, and whole Np from it upwards are
    solved until one is feasible. None if none is, up to ``n_parallel_max``. (Below the
    bound IPOPT would have to prove an NLP infeasible, which can take it longer than all
    the other solves together.) With a timetable, :func:`day_smallest` instead."""
    if experiment.timetable is not None:
        return day_smallest(experiment, nlp, log, solved, warm)
    pack = experiment.pack
    relaxed = []
    for a in experiment.baseline.a_init_m_s2:
        s = log(f"min cells {a!r}", lambda a=a: nlp.solve(
            1.0, a, pack.n_parallel_max * nlp.n_series, start="min cells"))
        if s.success:
            relaxed.append(s.n_parallel_continuous)
    guess = math.ceil(min(relaxed) - 1e-6) if relaxed else pack.n_parallel_min
    guess = min(max(guess, pack.n_parallel_min), pack.n_parallel_max)

    def feasible(n):
        if not pack.n_parallel_min <= n <= pack.n_parallel_max:
            return False
        found = constant_starts(experiment, nlp, n, log, solved)
        return feasible_best(experiment, found, n) is not None

    return next((n for n in range(guess, pack.n_parallel_max + 1) if feasible(n)), None)


#: Packs below the smallest feasible one :func:`day_smallest` tries as well.
SCAN_BELOW = 2


def day_smallest(experiment: Experiment, nlp: WeightedSumNLP, log: Log, solved: dict,
                 warm: WeightedSumNLP | None = None) -> int | None:
    """With a timetable, the smallest Np with a feasible profile the method finds: the
    pack's bounds bisected, then the :data:`SCAN_BELOW` packs below the smallest so found,
    and below any of them that is feasible. A pack is feasible where a constant start's
    solves (:func:`constant_starts`) or those from the best design of the nearest
    feasible pack above it (:func:`day_solves`) find a design the kernel flies for the
    day and its life. The relaxed minimum-cells bound of the trip is far below a day's
    (no turnaround, no ageing), and a scan up from it would take a solve a pack; the
    bisection takes feasibility as monotone in Np to bracket it, which the scan below
    checks, though it proves nothing. None if ``n_parallel_max`` is infeasible."""
    pack, best = experiment.pack, {}  # best: the best feasible profile per Np solved

    def feasible(n):
        if n not in best:
            candidates = list(constant_starts(experiment, nlp, n, log, solved, warm))
            above = [m for m in best if m > n and best[m] is not None]
            if above:
                m = min(above)
                label = f"Np {m}'s best"
                candidates += [(f"IPOPT from {s.start}", s.accel_m_s2) for s in day_solves(
                    experiment, warm or nlp, log, warm_name(n, label), n, best[m], label,
                    lambda day, n=n, m=m, label=label: (warm or nlp).solve(
                        EPSILON_W, 0.0, 0.0, n_parallel=n, accel=best[m], start=label,
                        day=day, radius=DAY_RADIUS)) if s.success]
            found = feasible_best(experiment, candidates, n)
            best[n] = None if found is None else found[1]
        return best[n] is not None

    lo, hi = pack.n_parallel_min - 1, pack.n_parallel_max
    if not feasible(hi):
        return None
    while hi - lo > 1:
        mid = (lo + hi) // 2
        lo, hi = (lo, mid) if feasible(mid) else (mid, hi)
    n = hi
    while True:
        below = range(n - 1, max(n - 1 - SCAN_BELOW, pack.n_parallel_min - 1), -1)
        m = next((m for m in below if feasible(m)), None)
        if m is None:
            return n
        n = m


def run_starts(run: Any, n_parallel: int, cell: str) -> list[tuple[str, np.ndarray]]:
    """The design of ``run`` (a run folder read back, :class:`hlevo.runs.folder.Run`, or
    None) of the cell named ``cell`` (a run with the cell as a gene has others) with the
    most cells in parallel up to ``n_parallel``: feasible
    at ``n_parallel`` too, since more cells relax every constraint of the paper's model
    (docs/model.md; a propulsion rating is the exception, and only a start then). With a
    timetable, below the run's smallest pack, that pack's design: a start that breaks a
    limit at ``n_parallel``, from which the reference seeks a smaller pack."""
    if run is None:
        return []
    feasible = run.front[run.front["feasible"].astype(bool)]
    if "cell_name" in feasible:
        feasible = feasible[feasible["cell_name"] == cell]
    fit = feasible[feasible["n_parallel"] <= n_parallel]
    if not len(fit) and run.experiment.timetable is not None:
        fit = feasible[feasible["n_parallel"] == feasible["n_parallel"].min()]
    if not len(fit):
        return []
    i = fit["n_parallel"].idxmax()
    return [(f"{run.path} row {i} (Np {int(fit.loc[i, 'n_parallel'])})", run.accel(i))]


def epsilon_grid_solves(experiment: Experiment, log: Log, n_parallel, reference):
    """The solves of :func:`hlevo.runs.gradient.run_epsilon`, Np by Np, until done or
    stopped: the grid, the best feasible design's row and profile per Np, and whether the
    grid was completed."""
    pack = experiment.pack
    limit = {} if experiment.life is None else {"max_cpu_time": DAY_CPU_S}
    nlp = WeightedSumNLP(experiment, "steps", experiment.baseline.max_iter, ipopt=limit)
    warm_nlp = WeightedSumNLP(experiment, "steps", experiment.baseline.max_iter,
                              ipopt=WARM_START | limit)
    rows, designs, grid, solved = [], [], [], {}
    try:
        if n_parallel is None:
            smallest = smallest_pack(experiment, nlp, log, solved, warm_nlp)
            grid = [] if smallest is None else epsilon_grid(smallest, pack.n_parallel_max)
        else:
            grid = sorted(set(int(n) for n in n_parallel))
        previous = []
        for n in grid:
            # feasible at n unless a rating binds
            warm = previous + run_starts(reference, n, experiment.cell.name)
            candidates = list(warm) + constant_starts(experiment, nlp, n, log, solved,
                                                      warm_nlp)
            for label, accel in warm:
                def first(day=None, n=n, label=label, accel=accel):
                    return warm_nlp.solve(EPSILON_W, 0.0, 0.0, n_parallel=n, accel=accel,
                                          start=label, day=day, radius=DAY_RADIUS)
                found = day_solves(experiment, warm_nlp, log, warm_name(n, label), n, accel,
                                   label, first)
                candidates += [(f"IPOPT from {s.start}", s.accel_m_s2)
                               for s in found if s.success]
            best = feasible_best(experiment, candidates, n)
            if best is not None:
                rows.append({"start": best[0], "n_parallel_continuous": float(n)})
                designs.append(best[1])
                previous = [(f"Np {n}'s best", best[1])]
    except KeyboardInterrupt:
        return grid, rows, designs, False
    return grid, rows, designs, True


def solves_frame(solves: list[Solve]) -> pd.DataFrame:
    """The per-solve log: weight, start, status, iterations, objective, seconds, Np."""
    columns = ["w", "a_init_m_s2", "nsnp_init", "start", "status", "success", "iterations",
               "objective", "seconds", "n_parallel_continuous"]
    return pd.DataFrame([{k: getattr(s, k) for k in columns} for s in solves], columns=columns)


def check_inputs(experiment: Experiment, n_parallel=None, epsilon: bool = False) -> None:
    """A ConfigError unless the references can solve ``experiment`` on the epsilon grid
    ``n_parallel`` (inside the pack's bounds, ``--np``): with a timetable only the
    ``epsilon`` reference (the weighted sum solves one trip)."""
    if experiment.timetable is not None and not epsilon:
        raise ConfigError(experiment.source, "timetable", "the weighted-sum reference solves "
                          "one trip and takes no timetable: run it without one (--set "
                          "timetable=null --set life=null), or run the epsilon reference "
                          "(--method epsilon)")
    pack = experiment.pack
    outside = [n for n in (n_parallel or ()) if not pack.n_parallel_min <= n <= pack.n_parallel_max]
    if outside:
        raise ConfigError(experiment.source, "--np", f"Np {outside[0]} is outside the pack's "
                          f"bounds [{pack.n_parallel_min}, {pack.n_parallel_max}]")
