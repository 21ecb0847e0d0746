"""Where the explorer's search loop spends its time, its distance to the kernel's pace, and
the alternative a user would write, side by side in one run.

    python benchmarks/profile_explore.py [--experiment FILE ...] [--generations N] [--numpy]

For each experiment (default: Geneva-Zurich, its own budget), after a short warm-up run
(compilation excluded): the search loop's wall time (run.json's ``wall_time_s``, NSGA-II's
generations and the edge stage) with the batch kernel wrapped in a wall-clock timer: the one
pass that decodes the genes into per-step accelerations and simulates the designs on the
kernel's threads; and the edge stage's gradients, each one pass of the tangent kernel on its
threads (``hlevo.model.forward._blend_tangents``); the kernel's time in NSGA-II's generations and in
the edge stage apart. The edge stage's solves and sampled designs in the processes it forks
are timed there, and a process's share of their sum counts (they run side by side, one a
core), as a kernel call in the run's own process counts its wall time on the threads it has.
The loop's ratio to the kernel's time for the same evaluations is its distance to the
kernel's pace. No profiler runs: cProfile would slow the many small Python calls and
overstate their share, not the kernel's.

With ``--numpy``, then the same budget the way a user would write it without hlevo's kernel:
pymoo's own NSGA2 (pymoo's objects; SBX, PM, no duplicates) on a pymoo problem that decodes
spline genes in NumPy (:class:`hlevo.model.spaces.SplineSpace`) and simulates the population with
the NumPy model (``numpy_model.py``, checked against the kernel in ``bench_kernel.py``); its
wall time end to end against hlevo's loop, and both fronts' hypervolumes in one box.
"""

import argparse
import dataclasses
import json
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.problem import Problem
from pymoo.operators.crossover.sbx import SBX
from pymoo.operators.mutation.pm import PM
from pymoo.optimize import minimize

import hlevo
from hlevo.model import forward as model
from hlevo.model import kernel
from hlevo.model.forward import kernel_params
from hlevo.model.spaces import SplineSpace
from hlevo.problem.quantities import constraint_matrix
from hlevo.runs.explorer import run_explorer
from hlevo.search import edge
from hlevo.search import explorer as explore
from hlevo.search.dominance import front_indices
from hlevo.search.explorer import ProfileSampling, WholeNp

sys.path.insert(0, str(Path(__file__).parent))
from numpy_model import simulate_population  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def budget(exp, generations):
    return dataclasses.replace(exp, search=dataclasses.replace(exp.search,
                                                                generations=generations))


def profile(exp, generations):
    """The explorer's loop with its kernel timed: (run, loop s, kernel s in NSGA-II's
    generations, in the edge stage's evaluations and in its gradients, and the seconds of
    SciPy's SLSQP less the evaluations and gradients it asked for), and the processes the
    edge stage forked (timed there: the module's docstring)."""
    run_explorer(budget(exp, 2), tempfile.mkdtemp())  # compile or load the cache
    in_kernel = {"nsga2": 0.0, "edge": 0.0, "gradients": 0.0}
    stage = "nsga2"
    batch = kernel.batch
    run_edge, tangents = explore.run_edge, model._blend_tangents
    problem, minimize_ = explore.CapsuleProblem, edge.minimize
    forked = {name: getattr(edge, name) for name in ("_polish_forked", "_sampled_forked")}
    solver = {"minimize": 0.0, "asked": 0.0}
    asked = (problem.edge_evaluations, problem.edge_gradient)
    children = Path(tempfile.mkdtemp())
    at_fork = {}  # per child: its clocks as it was forked (the parent's)

    def in_child(task):  # a forked process's task; then what its clocks added so far
        def timed(*args):
            clocks = at_fork.setdefault(os.getpid(), {**in_kernel, **solver})
            try:
                return task(*args)
            finally:
                added = {part: t - clocks[part] for part, t in {**in_kernel, **solver}.items()}
                (children / f"{os.getpid()}.json").write_text(json.dumps(added))
        timed.__module__, timed.__qualname__ = task.__module__, task.__qualname__
        return timed

    def in_solver(f, part):
        def timed(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return f(*args, **kwargs)
            finally:
                solver[part] += time.perf_counter() - t0
        return timed

    def timer(f, part=None):
        def timed(*args):
            t0 = time.perf_counter()
            try:
                return f(*args)
            finally:
                in_kernel[part or stage] += time.perf_counter() - t0
        return timed

    def edge_stage(*args, **kwargs):
        nonlocal stage
        stage = "edge"
        return run_edge(*args, **kwargs)

    # called through these modules: the batch kernel on its threads, and the gradients'
    # pass on its threads, each as one call
    kernel.batch = timer(batch)
    explore.run_edge = edge_stage
    model._blend_tangents = timer(tangents, "gradients")
    edge.minimize = in_solver(minimize_, "minimize")
    problem.edge_evaluations, problem.edge_gradient = (in_solver(f, "asked") for f in asked)
    for name, task in forked.items():  # (found by name in the children: they are forked)
        setattr(edge, name, in_child(task))
    try:
        run = run_explorer(budget(exp, generations), tempfile.mkdtemp())
    finally:
        kernel.batch = batch
        explore.run_edge, model._blend_tangents = run_edge, tangents
        edge.minimize = minimize_
        for name, task in forked.items():
            setattr(edge, name, task)
        problem.edge_evaluations, problem.edge_gradient = asked
    # the forked processes' kernel time: a process's share of their sum (they run side by
    # side, on their cores), as a kernel call here counts its wall time on the threads it has
    added = [json.loads(path.read_text()) for path in children.glob("*.json")]
    processes = len(added)
    for part in (*in_kernel, *solver):
        t = sum(a[part] for a in added) / max(processes, 1)
        (in_kernel if part in in_kernel else solver)[part] += t
    # (the one evaluation of each start before its solve counts as asked: a few dozen)
    return (run, run.info["wall_time_s"], in_kernel, solver["minimize"] - solver["asked"],
            processes)


class NumpyProblem(Problem):
    """The explorer's problem as a user would write it in NumPy: spline genes, the NumPy
    model, hlevo's objectives and constraints."""

    def __init__(self, exp):
        self.exp, self.space, self.params = exp, SplineSpace(exp), kernel_params(exp)
        xl, xu = self.space.bounds
        super().__init__(n_var=self.space.n_var, n_obj=len(exp.objectives),
                         n_ieq_constr=len(kernel.VIOLATIONS), xl=xl, xu=xu)

    def _evaluate(self, X, out, *args, **kwargs):
        n_cells = self.exp.n_series * self.space.n_parallel(X).astype(float)
        raw, viol = simulate_population(self.space.accel(X), n_cells,
                                        self.exp.capsule_mass_kg(n_cells), self.params)
        violations = dict(zip(kernel.VIOLATIONS, viol.T))
        violations["temperature"] = np.zeros(len(X))  # not modelled in the NumPy model
        out["F"] = self.exp.objectives.F({"n_cells": n_cells,
                                          "accel_norm": raw[:, kernel.RAW.index("accel_norm")]})
        out["G"] = constraint_matrix(self.exp, violations)


def numpy_alternative(exp, generations):
    """pymoo's NSGA2 on :class:`NumpyProblem`: (wall s, feasible F of every evaluation)."""
    s = exp.search
    problem = NumpyProblem(exp)
    seen = []

    def callback(algorithm):  # every generation's evaluations (the first: the population)
        F, G = (algorithm.off if algorithm.off is not None else algorithm.pop).get("F", "G")
        seen.append(F[np.all(G <= 0, axis=1)])

    algorithm = NSGA2(pop_size=s.population_size, sampling=ProfileSampling(),
                      crossover=SBX(eta=15, prob=0.9), mutation=PM(eta=20), repair=WholeNp(),
                      eliminate_duplicates=True)
    t0 = time.perf_counter()
    minimize(problem, algorithm, ("n_gen", generations), seed=s.seed, callback=callback)
    return time.perf_counter() - t0, np.vstack(seen)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--experiment", nargs="+",
                        default=[str(ROOT / "experiments" / "geneva_zurich.yaml")])
    parser.add_argument("--generations", type=int, default=None,
                        help="default: each experiment's own")
    parser.add_argument("--numpy", action="store_true",
                        help="also pymoo's NSGA2 on the NumPy model, the same budget")
    args = parser.parse_args()
    for path in args.experiment:
        exp = hlevo.load_experiment(path)
        generations = args.generations or exp.search.generations
        run, loop, by_stage, slsqp, processes = profile(exp, generations)
        in_kernel = sum(by_stage.values())
        n_eval = run.info["n_eval"]
        print(f"{exp.name}, population {exp.search.population_size}, {generations} "
              f"generations: search loop {loop:.2f} s, {n_eval:,} designs, {n_eval / loop:,.0f}"
              " designs/s")
        for label, seconds in (("kernel (decode and simulate)", in_kernel),
                               ("the rest (NSGA-II, SLSQP, ours)", loop - in_kernel)):
            print(f"  {label:<33}{seconds:7.2f} s  {100 * seconds / loop:5.1f} %")
        edge = run.info.get("edge") or []
        seconds = sum(e["seconds"] for e in edge)  # hlevo.edge, after the generations
        print(f"  NSGA-II's generations            {loop - seconds:7.2f} s  "
              f"{100 * (loop - seconds) / loop:5.1f} %  (kernel {by_stage['nsga2']:.2f} s)")
        if edge:
            edge_kernel = by_stage["edge"] + by_stage["gradients"]
            print(f"  the edge stage                   {seconds:7.2f} s  "
                  f"{100 * seconds / loop:5.1f} %  (kernel {edge_kernel:.2f} s, of which "
                  f"gradients {by_stage['gradients']:.2f} s; {len(edge)} pack sizes, "
                  f"{sum(e['n_eval'] for e in edge):,} designs kept; "
                  f"{processes or 'no'} processes forked)")
            print(f"    SciPy's SLSQP, less the designs and gradients it asked for {slsqp:.2f} s")
        print(f"  loop / kernel: {loop / in_kernel:.2f}x")
        if args.numpy:
            wall, F = numpy_alternative(exp, generations)
            hv_np = exp.objectives.hypervolume(F[front_indices(F, np.zeros((len(F), 1)))])
            hv = exp.objectives.hypervolume(run.front[exp.objectives.columns].to_numpy())
            print(f"  pymoo NSGA2 + NumPy model, same budget: {wall:.2f} s end to end; "
                  f"hlevo's loop {wall / loop:.1f}x faster")
            print(f"  hypervolume: hlevo {hv:.4f}, the NumPy alternative {hv_np:.4f}")


if __name__ == "__main__":
    main()
