"""The edge stage: the small-pack end of the front, searched one pack size at a time.

NSGA-II spreads its effort along the whole front, and its smallest feasible pack is carried
by the one individual at the front's end: whether a seed reaches the last `Np`, and how
well it flies it, is a draw. That end is where the paper's dominance metrics O1 and O2
choose. After the generations the explorer therefore searches it with `Np` fixed:

1. **down**: from the smallest feasible `Np` of all evaluations, `Np − 1`, `Np − 2`, … are
   searched until one has no feasible design. In the paper's model more cells relax every
   limit (a profile that flies `Np` flies `Np + 1`), so a pack size without a design means
   none below it has one either; with a propulsion rating that holds only nearly;
2. **up**: the performance objective (the second; the first is the pack size) is maximised
   at the ``search.edge_packs`` smallest feasible `Np`, in :data:`SWEEPS` passes.

Each pack size gets three runs of pymoo's single-objective GA (SBX, polynomial mutation,
binary tournament by feasibility first, then the objective) over the profile genes with `Np`
fixed, one kernel call per generation, from three kinds of start:

- the best designs evaluated at that `Np` and the stage's designs of `Np − 1`;
- the best designs of the next :data:`NEAR` pack sizes and the stage's of `Np + 1`, moved
  to `Np`;
- random profiles (:func:`_fresh`): NSGA-II's kind, and one arc alone in one zone.

Under feasibility first the designs that already fly `Np` would win every tournament
against the others, whose profiles are often the better ones once shrunk to fit or the
only ones that fit at all: so they are searched apart. Every evaluation joins the run's
archive: the front is the non-dominated set of all of them. The budget of each GA run is
``search.edge_population`` × ``search.edge_generations``
(:attr:`hlevo.config.Search.edge_budget`).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from pymoo.algorithms.soo.nonconvex.ga import GA
from pymoo.core.population import Population
from pymoo.core.problem import Problem
from pymoo.operators.crossover.sbx import SBX
from pymoo.operators.mutation.pm import PM
from pymoo.optimize import minimize

__all__ = ["EdgeSolve", "Evaluations", "FixedNp", "search_edge"]

#: Designs with Np in [n + 1, n + NEAR] start one of the searches at n.
NEAR = 3
#: Passes over the smallest packs: each after the first starts from its neighbours' results.
SWEEPS = 3
#: Random profiles of each kind (:func:`_fresh`) per GA run, in populations.
FRESH = 2


@dataclass(frozen=True)
class Evaluations:
    """Designs (genes, Np last) and what they give: pymoo's F and G."""

    X: np.ndarray
    F: np.ndarray
    G: np.ndarray

    @staticmethod
    def join(parts) -> Evaluations:
        parts = list(parts)
        return Evaluations(*(np.concatenate([getattr(p, f) for p in parts])
                             for f in ("X", "F", "G")))

    def at(self, mask) -> Evaluations:
        return Evaluations(self.X[mask], self.F[mask], self.G[mask])


#: Design vectors (designs, genes + Np) -> their evaluations, one kernel call.
Evaluator = Callable[[np.ndarray], Evaluations]


@dataclass(frozen=True)
class EdgeSolve:
    """One pack size of the edge stage: every design it evaluated, the best feasible value
    of the objective it found (None: no feasible design) and NSGA-II's there."""

    phase: str  # "down" or "up"
    n_parallel: int
    evaluations: Evaluations
    best: float | None
    before: float | None
    seconds: float

    def line(self, label: str, sign: float) -> str:
        """One progress line: ``label`` names the objective, ``sign`` turns F into its value."""
        head = (f"edge  Np {self.n_parallel:>4}  {self.phase:<4}  "
                f"evals {len(self.evaluations.X):>6,}  {self.seconds:4.1f} s  ")
        if self.best is None:
            return head + "no feasible design"
        was = "none" if self.before is None else f"{sign * self.before:.4g}"
        return head + f"best {label} {sign * self.best:.4g} (NSGA-II's: {was})"

    def as_dict(self) -> dict:
        return {"phase": self.phase, "n_parallel": self.n_parallel,
                "n_eval": len(self.evaluations.X), "best": self.best, "before": self.before,
                "seconds": round(self.seconds, 3)}


class FixedNp(Problem):
    """The profile genes of a design space with Np fixed: one objective, column ``k`` of F,
    and every constraint. Every evaluation is kept in ``seen``."""

    def __init__(self, evaluator: Evaluator, n_parallel: int, n_genes: int, n_constr: int,
                 k: int):
        self.evaluator, self.n_parallel, self.k = evaluator, n_parallel, k
        self.seen: list[Evaluations] = []
        super().__init__(n_var=n_genes, n_obj=1, xl=np.zeros(n_genes), xu=np.ones(n_genes),
                         n_ieq_constr=n_constr)

    def full(self, genes: np.ndarray) -> np.ndarray:
        return np.hstack([genes, np.full((len(genes), 1), float(self.n_parallel))])

    def _evaluate(self, X, out, *args, **kwargs):
        e = self.evaluator(self.full(X))
        self.seen.append(e)
        out["F"], out["G"] = e.F[:, self.k:self.k + 1], e.G


class _Stopped(Exception):
    """``stop()`` asked the stage to end between two solves."""


def _rank(e: Evaluations, k: int) -> np.ndarray:
    """Indices by feasibility first (total violation), then objective ``k``."""
    return np.lexsort((e.F[:, k], np.maximum(e.G, 0.0).sum(axis=1)))


def _best(e: Evaluations, k: int) -> float | None:
    ok = np.all(e.G <= 0.0, axis=1)
    return float(e.F[ok, k].min()) if ok.any() else None


def _fresh(rng: np.random.Generator, n: int, n_genes: int, zones: list[np.ndarray]
           ) -> np.ndarray:
    """Random profiles, ``n`` of each kind: genes raised to a power in [1, 20], as in
    NSGA-II's first population (short, weak arcs); and for each zone, its genes uniform and
    every other zone's zero (one arc anywhere in one zone, ``a_min`` elsewhere)."""
    kinds = [rng.random((n, n_genes)) ** np.exp(rng.uniform(0.0, np.log(20.0), (n, 1)))]
    for genes in zones:
        one = np.zeros((n, n_genes))
        one[:, genes] = rng.random((n, len(genes)))
        kinds.append(one)
    return np.vstack(kinds)


def _ga(problem: FixedNp, start: np.ndarray, population: int, generations: int,
        seed: int) -> None:
    """pymoo's GA from the ``population`` best of ``start`` (genes, evaluated first)."""
    e = problem.evaluator(problem.full(start))
    problem.seen.append(e)
    first = start[_rank(e, problem.k)[:population]]
    algorithm = GA(pop_size=population, sampling=Population.new(X=first),
                   crossover=SBX(eta=15, prob=0.9), mutation=PM(eta=20),
                   eliminate_duplicates=True)
    minimize(problem, algorithm, ("n_gen", generations), seed=seed, verbose=False)


def _best_at(e: Evaluations, k: int, m: int, population: int) -> np.ndarray:
    """The genes of the ``population`` best designs with Np ``m`` (feasibility first, then
    objective ``k``, at Np ``m``)."""
    here = e.at(e.X[:, -1] == m)
    return here.X[_rank(here, k)[:population], :-1]


def _solve(evaluator: Evaluator, pool: Evaluations, n: int, found: dict[int, np.ndarray],
           zones: list[np.ndarray], phase: str, before: float | None, k: int,
           population: int, generations: int, seed: int, fresh: bool) -> EdgeSolve:
    """The GA runs at Np ``n`` of the module's description (without random profiles
    unless ``fresh``); ``found``: the stage's feasible designs so far, per Np."""
    t0 = time.perf_counter()
    n_genes = pool.X.shape[1] - 1
    problem = FixedNp(evaluator, n, n_genes, pool.G.shape[1], k)
    empty = pool.X[:0, :-1]
    here = np.vstack([_best_at(pool, k, n, population), found.get(n - 1, empty)])
    above = np.vstack([found.get(n + 1, empty)] + [_best_at(pool, k, m, population)
                                                   for m in range(n + 1, n + NEAR + 1)])
    starts = [here, above]
    if fresh:
        starts.append(_fresh(np.random.default_rng([seed, n]), FRESH * population, n_genes,
                             zones))
    for start in starts:
        if len(start):
            _ga(problem, np.unique(start, axis=0), population, generations, seed)
    e = Evaluations.join(problem.seen)
    return EdgeSolve(phase, n, e, _best(e, k), before, time.perf_counter() - t0)


def search_edge(evaluator: Evaluator, archive: Evaluations, k: int, zones: list[np.ndarray],
                n_parallel_min: int, n_parallel_max: int, packs: int, population: int,
                generations: int, seed: int,
                stop: Callable[[], bool] = lambda: False,
                on_solve: Callable[[EdgeSolve], None] | None = None) -> list[EdgeSolve] | None:
    """The edge stage over the evaluations ``archive``, for objective ``k`` (minimised, as
    pymoo minimises); ``zones``: the genes of each zone. Returns the solves in order, or
    None when ``stop()`` said so between two of them (the stage is then run again whole: it
    is deterministic)."""
    ok = np.all(archive.G <= 0.0, axis=1)
    if not ok.any() or packs == 0:
        return []
    n_min = int(archive.X[ok, -1].min())
    solves, found = [], {}

    def solve(n, phase, fresh=True):
        if stop():
            raise _Stopped
        pool = Evaluations.join([archive] + [s.evaluations for s in solves])
        s = _solve(evaluator, pool, n, found, zones, phase,
                   _best(archive.at(archive.X[:, -1] == n), k), k, population, generations,
                   seed, fresh)
        feasible = s.evaluations.at(np.all(s.evaluations.G <= 0.0, axis=1))
        found[n] = feasible.X[np.argsort(feasible.F[:, k], kind="stable")[:population], :-1]
        solves.append(s)
        if on_solve is not None:
            on_solve(s)
        return s

    try:
        n = n_min - 1
        while n >= n_parallel_min and solve(n, "down").best is not None:
            n_min, n = n, n - 1
        for sweep in range(SWEEPS):  # random profiles in the first only
            for n in range(n_min, min(n_min + packs, n_parallel_max + 1)):
                solve(n, "up", fresh=sweep == 0)
    except _Stopped:
        return None
    return solves
