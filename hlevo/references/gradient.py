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

from ..model.forward import evaluate, kernel_params, simulate
from ..model.spaces import SplineSpace
from ..problem.config import Experiment, changed
from ..problem.schema import ConfigError
from ..search.dominance import front_indices

__all__ = ["EPSILON_W", "WARM_START", "Log", "Solve", "WeightedSumNLP", "check_inputs",
           "constant_name", "constant_starts", "designs_frame", "epsilon_grid",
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
        if p.n_scenarios > 1:  # the end-of-life cell, on the same motion
            eol = self._cell_rows(ca, True, v, v_prev, n_cells, traction)
            xs, gs = xs + eol.states, gs + eol.equations + eol.rows
        x = ca.vertcat(*(sym for sym, _, _ in xs))
        g = ca.vertcat(*(row for row, _, _ in gs))
        self._lbx, self._ubx = (np.concatenate([np.broadcast_to(b[k], (sym.shape[0],))
                                                for sym, *b in xs]) for k in (0, 1))
        self._lbg, self._ubg = (np.concatenate([np.broadcast_to(b[k], (row.shape[0],))
                                                for row, *b in gs]) for k in (0, 1))
        scale = ns * pack.n_parallel_max + w * float(np.linalg.norm(self.hi))
        f = (n_cells - w * ca.sqrt(z)) / scale
        self._solver = ca.nlpsol("weighted_sum", "ipopt", {"x": x, "f": f, "g": g, "p": w}, {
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

    def _cell_rows(self, ca, eol: bool, v, v_prev, n_cells, traction_W) -> _Cell:
        """One scenario of the cell (the new cell, or with ``eol`` the end-of-life cell:
        its resistance and capacity) on the shared motion: its current, SoC and (with
        ``thermal``) temperature per propelled step, with their bounds, equations and the
        other limits. The new cell's cut-off is a row of :meth:`_limit_rows` (the paper's
        order), the end-of-life cell's is here: both unless SoC_min and I_max imply it for
        every cell (:attr:`hlevo.problem.config.Experiment.v_cutoff_implied`)."""
        p, n, dx = self._p, self._n, self.experiment.route.dx_m
        name, r_cell, capacity_As = (("_eol", p.eol_r_cell_ohm, p.eol_capacity_As) if eol
                                     else ("", p.r_cell_ohm, p.capacity_As))
        i, soc = ca.MX.sym(f"I{name}", n), ca.MX.sym(f"soc{name}", n)
        soc_prev = ca.vertcat(p.soc_start, soc[:-1])
        ocv = float(p.ocv_V[0])  # linear in the table, clamped: numpy.interp exactly
        for k in range(len(p.ocv_soc) - 1):
            x0, x1 = float(p.ocv_soc[k]), float(p.ocv_soc[k + 1])
            ocv = ocv + float(p.ocv_slope[k]) * (ca.fmin(ca.fmax(soc_prev, x0), x1) - x0)
        soc_low = p.soc_min + BACKOFF * (p.soc_start - p.soc_min)
        states = [(i, 0.0, (1 - BACKOFF) * p.i_max_A), (soc, soc_low, p.soc_start)]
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
            rows += self._thermal_rows(ca, temp, i, r_cell, v, v_prev)
        return _Cell(states, equations, rows, ocv - r_cell * i)

    @property
    def _t_high(self) -> float:
        """The NLP's cell temperature bound: T_max less BACKOFF of T_max - T_start."""
        p = self._p
        return p.t_max_C - BACKOFF * (p.t_max_C - p.t_start_C)

    def _thermal_rows(self, ca, temp, i, r_cell, v, v_prev) -> list:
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
        the row ``v_q >= g_th tau / m c_p`` (far from binding on any capsule that moves)."""
        p, route = self._p, self.experiment.route
        dx, c_th, g_th = route.dx_m, p.heat_capacity_J_K, p.g_th_W_K
        t_prev = ca.vertcat(p.t_start_C, temp[:-1])
        heat = r_cell * i**2 - g_th * (t_prev - p.t_coolant_C)
        rows = [(((temp - t_prev) * c_th * (v_prev + v) - 2 * dx * heat) / 1e4, 0.0, 0.0)]
        brake_m = (route.n_steps - self._n) * dx
        q_w = r_cell * p.i_charge_max_A**2
        if g_th == 0 or p.t_coolant_C + q_w / g_th > self._t_high:
            rise = (q_w - g_th * (temp[-1] - p.t_coolant_C)) * 2 * brake_m / c_th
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
            return states

        v = padded(prop.speed_m_s.to_numpy(), 1.0)
        new = cell("")
        if self.profile == "spline":
            frac = (accel - self.lo) / np.where(self.hi > self.lo, self.hi - self.lo, 1.0)
            controls = np.concatenate([np.full(k, np.mean(frac[s]))
                                       for k, s in zip(self.space.knots.values(),
                                           self.experiment.route.zone_slices())])
        else:
            controls = accel
        # in the order of the NLP's variables: the paper's, then the service's
        return np.concatenate([[n_par], controls, v, *new[:2], [np.sum(accel**2)], *new[2:],
                               *(cell("eol_") if p.n_scenarios > 1 else [])])

    def solve(self, w: float, a_init_m_s2: float, nsnp_init: float, *,
              n_parallel: int | None = None, accel=None, start: str = "constant") -> Solve:
        """One IPOPT solve; a failure is reported in the result, never raised.

        ``n_parallel`` fixes Np (the epsilon-constraint problem); ``accel`` replaces the
        constant start by a per-step profile, described by ``start``.
        """
        t0 = time.perf_counter()
        lbx, ubx = self._lbx.copy(), self._ubx.copy()
        if n_parallel is not None:
            lbx[0] = ubx[0] = n_parallel
            nsnp_init = n_parallel * self.n_series
        try:
            res = self._solver(x0=self.start(a_init_m_s2, nsnp_init, accel), p=w, lbx=lbx,
                               ubx=ubx, lbg=self._lbg, ubg=self._ubg)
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
                     solved: dict) -> list[tuple[str, np.ndarray]]:
    """The epsilon-constraint solves at ``n`` from the constant starts (once per Np:
    kept in ``solved``), as (label, profile) candidates."""
    if n not in solved:
        solved[n] = []
        for a in experiment.baseline.a_init_m_s2:
            s = log(constant_name(n, a), lambda a=a: nlp.solve(
                EPSILON_W, a, 0.0, n_parallel=n, start=f"constant {a:g}"))
            if s.success:
                solved[n].append((f"IPOPT from {s.start}", s.accel_m_s2))
    return solved[n]


def smallest_pack(experiment: Experiment, nlp: WeightedSumNLP, log: Log,
                   solved: dict) -> int | None:
    """The smallest Np with a feasible profile that the method finds: the relaxed
    minimum-cells solves (w = 1) give a lower bound, and whole Np from it upwards are
    solved until one is feasible. None if none is, up to ``n_parallel_max``. (Below the
    bound IPOPT would have to prove an NLP infeasible, which can take it longer than all
    the other solves together.)"""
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


def run_starts(run: Any, n_parallel: int) -> list[tuple[str, np.ndarray]]:
    """The design of ``run`` (a run folder read back, :class:`hlevo.runs.folder.Run`, or
    None) with the most cells in parallel up to ``n_parallel``: feasible
    at ``n_parallel`` too, since more cells relax every constraint of the paper's model
    (docs/model.md; a propulsion rating is the exception, and only a start then)."""
    if run is None:
        return []
    fit = run.front[run.front["feasible"].astype(bool) & (run.front["n_parallel"] <= n_parallel)]
    if not len(fit):
        return []
    i = fit["n_parallel"].idxmax()
    return [(f"{run.path} row {i} (Np {int(fit.loc[i, 'n_parallel'])})", run.accel(i))]


def epsilon_grid_solves(experiment: Experiment, log: Log, n_parallel, reference):
    """The solves of :func:`hlevo.runs.gradient.run_epsilon`, Np by Np, until done or
    stopped: the grid, the best feasible design's row and profile per Np, and whether the
    grid was completed."""
    pack = experiment.pack
    nlp = WeightedSumNLP(experiment, "steps", experiment.baseline.max_iter)
    warm_nlp = WeightedSumNLP(experiment, "steps", experiment.baseline.max_iter, ipopt=WARM_START)
    rows, designs, grid, solved = [], [], [], {}
    try:
        if n_parallel is None:
            smallest = smallest_pack(experiment, nlp, log, solved)
            grid = [] if smallest is None else epsilon_grid(smallest, pack.n_parallel_max)
        else:
            grid = sorted(set(int(n) for n in n_parallel))
        previous = []
        for n in grid:
            warm = previous + run_starts(reference, n)  # feasible at n unless a rating binds
            candidates = list(warm) + constant_starts(experiment, nlp, n, log, solved)
            for label, accel in warm:
                s = log(warm_name(n, label), lambda n=n, label=label, accel=accel:
                        warm_nlp.solve(EPSILON_W, 0.0, 0.0, n_parallel=n, accel=accel,
                                       start=label))
                if s.success:
                    candidates.append((f"IPOPT from {label}", s.accel_m_s2))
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


def check_inputs(experiment: Experiment, n_parallel=None) -> None:
    """A ConfigError unless the references can solve ``experiment`` (one trip: no
    timetable) on the epsilon grid ``n_parallel`` (inside the pack's bounds, ``--np``)."""
    if experiment.timetable is not None:
        raise ConfigError(experiment.source, "timetable", "the gradient references solve one "
                          "trip and take no timetable yet: run them without it (--set "
                          "timetable=null --set life=null)")
    pack = experiment.pack
    outside = [n for n in (n_parallel or ()) if not pack.n_parallel_min <= n <= pack.n_parallel_max]
    if outside:
        raise ConfigError(experiment.source, "--np", f"Np {outside[0]} is outside the pack's "
                          f"bounds [{pack.n_parallel_min}, {pack.n_parallel_max}]")


