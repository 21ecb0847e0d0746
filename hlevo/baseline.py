"""The paper's weighted-sum gradient method (problem (14), Algorithm 1) on hlevo's model.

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
  ``v_q sqrt(1 - i / n_b)``, so they add ``c_b v_q`` with a constant ``c_b``;
* ``||a||_2 = sqrt(z)`` with ``z = sum a_j^2`` an extra variable (no dense Hessian block).
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.linalg import block_diag

from . import plots, store
from .config import Experiment
from .dominance import front_indices
from .model import evaluate, kernel_params, simulate
from .profile import DesignSpace
from .runs import Run, load_run

__all__ = ["Solve", "WeightedSumNLP", "run_baseline"]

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


#: Relative margin on the speed and current limits and on the time limit. IPOPT meets
#: constraints to about 1e-8, the kernel's feasibility test is exact: without the margin a
#: design on its speed or time limit can come back from re-simulation 1e-8 infeasible.
BACKOFF = 1e-6


class WeightedSumNLP:
    """Problem (14) of an experiment, built once and solved for many weights and starts."""

    def __init__(self, experiment: Experiment, profile: str = "steps", max_iter: int = 3000,
                 mu_strategy: str = "adaptive"):
        import casadi as ca  # imported here: only the baseline needs it

        self.experiment, self.profile = experiment, profile
        route, pack = experiment.route, experiment.pack
        p = kernel_params(experiment)
        n, dx = route.n_propelled, route.dx_m
        self.n_series = ns = experiment.n_series
        self.lo, self.hi = route.accel_bounds_m_s2()
        m0 = experiment.capsule.passive_mass_kg
        mass_per_cell = float(experiment.capsule_mass_kg(1) - m0)

        n_par = ca.MX.sym("Np")
        if profile == "spline":
            self.space = DesignSpace(experiment)
            basis = block_diag(*self.space.bases)
            coef = ca.MX.sym("c", basis.shape[1])
            a = self.lo + (self.hi - self.lo) * ca.mtimes(ca.DM(basis), coef)
            controls, self._n_controls = coef, basis.shape[1]
            control_bounds = (np.zeros(basis.shape[1]), np.ones(basis.shape[1]))
        else:
            a = controls = ca.MX.sym("a", n)
            self._n_controls = n
            control_bounds = (self.lo, self.hi)
        v, i, soc = ca.MX.sym("v", n), ca.MX.sym("I", n), ca.MX.sym("soc", n)
        z, w = ca.MX.sym("z"), ca.MX.sym("w")
        v_prev, soc_prev = ca.vertcat(0, v[:-1]), ca.vertcat(p.soc_start, soc[:-1])
        ocv = float(p.ocv_V[0])  # linear in the table, clamped: numpy.interp exactly
        for k in range(len(p.ocv_soc) - 1):
            x0, x1 = float(p.ocv_soc[k]), float(p.ocv_soc[k + 1])
            ocv = ocv + float(p.ocv_slope[k]) * (ca.fmin(ca.fmax(soc_prev, x0), x1) - x0)
        n_cells = ns * n_par
        mass = m0 + n_cells * mass_per_cell
        c_brake = float(np.sum(route.braking_speed_fractions()))
        g = ca.vertcat(
            (v**2 - v_prev**2 - 2 * a * dx) / 1e4,
            (p.efficiency * n_cells * (ocv - p.r_cell_ohm * i) * i
             - (mass * a + p.half_rho_s_cd_kg_m * v**2) * v) / 1e6,
            ((soc_prev - soc) * p.capacity_As * (v_prev + v) - 2 * dx * i) / 1e4,
            (z - ca.sumsqr(a)) / 1e3,
            (ca.sum1(v) + c_brake * v[-1]
             - (1 + BACKOFF) * route.length_m**2 / (dx * route.t_max_s)) / 1e4,
        )
        scale = ns * pack.n_parallel_max + w * float(np.linalg.norm(self.hi))
        f = (n_cells - w * ca.sqrt(z)) / scale
        x = ca.vertcat(n_par, controls, v, i, soc, z)
        self._solver = ca.nlpsol("weighted_sum", "ipopt", {"x": x, "f": f, "g": g, "p": w}, {
            "ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": 0,
            "ipopt.max_iter": max_iter,
            # adaptive barrier update instead of IPOPT's default monotone one: on the long
            # routes at large w several times faster (1000 km, w = 1e5: 68 s against more
            # than 10 min); on Geneva-Zurich 2x slower per solve but a better optimum at
            # 7 of the 9 weights (benchmarks/bench_baseline.py --mu monotone adaptive)
            "ipopt.mu_strategy": mu_strategy,
            "ipopt.honor_original_bounds": "yes"})  # no 1e-8 bound relaxation in the result
        self._objective = ca.Function("objective", [x, w], [n_cells - w * ca.sqrt(z)])
        self._accel = ca.Function("accel", [x], [a])
        self._lbx = np.concatenate([[pack.n_parallel_min], control_bounds[0], np.zeros(2 * n),
                                    np.full(n, p.soc_min), [0.0]])
        self._ubx = np.concatenate([[pack.n_parallel_max], control_bounds[1],
                                    np.full(n, (1 - BACKOFF) * p.v_max_m_s),
                                    np.full(n, (1 - BACKOFF) * p.i_max_A),
                                    np.full(n, p.soc_start), [np.inf]])
        self._lbg = np.zeros(3 * n + 2)
        self._ubg = np.concatenate([np.zeros(3 * n + 1), [np.inf]])
        self._n = n

    def start(self, a_init_m_s2: float, nsnp_init: float) -> np.ndarray:
        """Initial point: constant acceleration (clipped to each zone) and its simulation."""
        n_par = min(max(nsnp_init / self.n_series, self.experiment.pack.n_parallel_min),
                    self.experiment.pack.n_parallel_max)
        accel = np.clip(np.full(self._n, a_init_m_s2), self.lo, self.hi)
        profile = simulate(self.experiment, accel, max(1, round(n_par))).profile
        prop = profile.iloc[:self._n]
        p = kernel_params(self.experiment)

        def padded(values, fill):  # a capsule that stopped has a shorter profile
            return np.concatenate([values, np.full(self._n - len(values), fill)])

        v = padded(prop.speed_m_s.to_numpy(), 1.0)
        cur = padded(np.clip(prop.cell_current_A.to_numpy(), 0, p.i_max_A), 0.0)
        soc = padded(np.clip(prop.soc.to_numpy(), p.soc_min, p.soc_start), p.soc_min)
        if self.profile == "spline":
            frac = (accel - self.lo) / np.where(self.hi > self.lo, self.hi - self.lo, 1.0)
            controls = np.concatenate([np.full(k, np.mean(frac[s]))
                                       for k, s in zip(self.space.knots.values(),
                                           self.experiment.route.zone_slices())])
        else:
            controls = accel
        return np.concatenate([[n_par], controls, v, cur, soc, [np.sum(accel**2)]])

    def solve(self, w: float, a_init_m_s2: float, nsnp_init: float) -> Solve:
        """One IPOPT solve; a failure is reported in the result, never raised."""
        t0 = time.perf_counter()
        try:
            res = self._solver(x0=self.start(a_init_m_s2, nsnp_init), p=w, lbx=self._lbx,
                               ubx=self._ubx, lbg=self._lbg, ubg=self._ubg)
            stats = self._solver.stats()
            status, iterations = stats["return_status"], int(stats["iter_count"])
        except RuntimeError as exc:  # CasADi raises on evaluation errors
            return Solve(w, a_init_m_s2, nsnp_init, f"error: {exc}".splitlines()[0], False, 0,
                         math.nan, time.perf_counter() - t0, math.nan, None, None)
        x = np.asarray(res["x"]).ravel()
        accel = np.clip(np.asarray(self._accel(x)).ravel(), self.lo, self.hi)
        coef = x[1:1 + self._n_controls] if self.profile == "spline" else None
        return Solve(w, a_init_m_s2, nsnp_init, status, status in _OK, iterations,
                     float(self._objective(x, w)), time.perf_counter() - t0, float(x[0]),
                     accel, coef)



def run_baseline(experiment: Experiment, out=None, *, profile: str | None = None,
                 on_solve=None) -> Run:
    """Algorithm 1 into a run folder: every weight x start solved, the best per weight kept,
    rounded up to whole Np and re-simulated. Ctrl-C writes what is done (status interrupted).

    ``profile`` overrides ``baseline.profile`` (and is recorded as such in the run's
    config). ``on_solve(k, total, solve)`` is called after each solve. Returns the run
    read back.
    """
    if profile is not None and profile != experiment.baseline.profile:
        experiment = dataclasses.replace(experiment, baseline=dataclasses.replace(
            experiment.baseline, profile=profile))
    cfg = experiment.baseline
    profile = cfg.profile
    folder = Path(out) if out is not None else experiment.baseline_dir
    store.make_folder(folder)
    store.write_config(folder, experiment)
    t0 = time.perf_counter()
    nlp = WeightedSumNLP(experiment, profile, cfg.max_iter)
    grid = [(w, a, c) for w in cfg.weights for a in cfg.a_init_m_s2 for c in cfg.nsnp_init]
    solves: list[Solve] = []
    complete = True
    try:
        for k, (w, a, c) in enumerate(grid, 1):
            solves.append(nlp.solve(w, a, c))
            store.write_frame_csv(folder / "solves.csv", _log(solves))
            if on_solve is not None:
                on_solve(k, len(grid), solves[-1])
    except KeyboardInterrupt:
        complete = False
    best = {}
    for s in solves:  # Algorithm 1, line 7: per weight, the solve with the smallest objective
        if s.success and (s.w not in best or s.objective < best[s.w].objective):
            best[s.w] = s
    chosen = [best[w] for w in cfg.weights if w in best]
    accel = np.array([s.accel_m_s2 for s in chosen]).reshape(len(chosen), nlp._n)
    # rounded up; IPOPT may step past a bound by its bound_relax_factor (1e-8 relative)
    n_max = experiment.pack.n_parallel_max
    n_parallel = np.array([min(math.ceil(s.n_parallel_continuous - 1e-6), n_max)
                           for s in chosen], int)
    frame = _log(chosen).drop(columns=["success"])
    if chosen:
        result = evaluate(experiment, accel, n_parallel)
        F = experiment.objectives.F(result.metrics)
        for k, column in enumerate(experiment.objectives.columns):
            frame[column] = F[:, k]
        metrics = result.frame().drop(columns=["n_parallel"])
        frame["n_parallel"] = n_parallel
        frame = pd.concat([frame, metrics], axis=1)
        G = np.where(result.metrics["feasible"][:, None], 0.0, 1.0)
        frame["nondominated"] = np.isin(np.arange(len(frame)), front_indices(F, G))
    wall = time.perf_counter() - t0
    store.write_frame_csv(folder / "solves.csv", _log(solves))
    store.write_frame_csv(folder / "front.csv", frame)
    store.write_npy(folder / "accelerations.npy", accel)
    ok = [s for s in solves if s.success]
    store.write_run_info(
        folder, experiment, "baseline", "complete" if complete else "interrupted",
        files=("front.csv", "solves.csv", "accelerations.npy"), profile=profile,
        weights=list(cfg.weights), a_init_m_s2=list(cfg.a_init_m_s2),
        nsnp_init=list(cfg.nsnp_init), wall_time_s=round(wall, 3), n_solves=len(solves),
        n_success=len(ok), seconds_per_solve=round(float(np.mean([s.seconds for s in solves])), 3)
        if solves else None, n_eval=len(solves), n_front=len(frame))
    run = load_run(folder)
    if len(run.front):
        plots.save(plots.weighted_sum_figure(experiment, run.front), folder, "pareto")
    return run


def _log(solves: list[Solve]) -> pd.DataFrame:
    """The per-solve log: weight, start, status, iterations, objective, seconds, Np."""
    return pd.DataFrame([{k: getattr(s, k) for k in (
        "w", "a_init_m_s2", "nsnp_init", "status", "success", "iterations", "objective",
        "seconds", "n_parallel_continuous")} for s in solves],
        columns=["w", "a_init_m_s2", "nsnp_init", "status", "success", "iterations",
                 "objective", "seconds", "n_parallel_continuous"])
