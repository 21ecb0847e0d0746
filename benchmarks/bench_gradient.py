"""What an edge-stage gradient costs, and what one by forward mode would cost at least.

    python benchmarks/bench_gradient.py [--experiment FILE]

The edge stage's gradient is a forward difference of all the edge family's genes: one
kernel call of genes + 1 designs (``CapsuleProblem.edge_evaluations``). Forward mode would
simulate the design once and carry each state's and each result's derivative with respect
to every gene through the step loop. This times, best of 20, on one edge design (NSGA-II
genes drawn as the edge stage samples them, taken into the edge family, at the middle of
the pack's bounds; the first feasible one):

1. the forward-difference gradient, as the edge stage evaluates it (all threads);
2. the design alone (its primal pass: one design in one kernel call, with the Python
   around the call, as the edge stage evaluates a line-search point);
3. the tangent updates alone, on one thread: per step, each of ``n_state`` state tangents
   from two others and each of ``n_acc`` result tangents by one multiply-add, all of them
   vectors over the genes, with made-up coefficients. This leaves out the partial
   derivatives each step needs (about a second primal step), so it is a lower bound.
"""

import argparse
import time
from pathlib import Path

import numpy as np
from numba import njit

import hlevo
from hlevo.explore import CapsuleProblem, ProfileSampling

ROOT = Path(__file__).resolve().parents[1]


@njit(cache=True)
def tangent_pass(coef, n_steps, n_genes, n_state, n_acc):
    S, A = np.zeros((n_state, n_genes)), np.zeros((n_acc, n_genes))
    tmp = np.empty(n_genes)
    for j in range(n_steps):
        c = coef[j % coef.shape[0]]
        for s in range(n_state):
            a, b, s2 = c[s], c[s + n_state], (s + 1) % n_state
            for g in range(n_genes):
                tmp[g] = a * S[s, g] + b * S[s2, g]
            S[s] = tmp
        for k in range(n_acc):
            for g in range(n_genes):
                A[k, g] += c[k] * S[k % n_state, g]
    return A.sum()


def best(f, repeat=20) -> float:
    f()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--experiment", default=str(ROOT / "experiments" / "geneva_zurich.yaml"))
    args = parser.parse_args()
    exp = hlevo.load_experiment(args.experiment)
    problem = CapsuleProblem(exp)
    n_parallel = (exp.pack.n_parallel_min + exp.pack.n_parallel_max) // 2
    X = ProfileSampling.at_pack(problem, 200, n_parallel, 1)
    U = problem.into_edge_space(X, n_parallel)
    feasible = problem.evaluate_designs(U, problem.edge_space).metrics["feasible"]
    u = U[np.argmax(feasible)][None]  # one that arrives: every step simulated
    n_genes, n_steps = u.shape[1] - 1, exp.route.n_steps
    step = np.where(u[0, :-1] + 1e-6 <= 1.0, 1e-6, -1e-6)
    perturbed = np.vstack([u, u + np.pad(np.diag(step), ((0, 0), (0, 1)))])
    coef = np.random.default_rng(0).random((64, 40)) * 0.01
    print(f"{exp.route.name}, {n_steps} steps, {n_genes} genes, Np {n_parallel}")
    fd = best(lambda: problem.edge_evaluations(perturbed))
    print(f"  forward difference ({len(perturbed)} designs, one kernel call)  {fd * 1e3:6.2f} ms")
    alone = best(lambda: problem.edge_evaluations(u))
    print(f"  the design alone                                  {alone * 1e3:6.2f} ms")
    for n_state, n_acc in ((6, 14), (8, 20)):
        t = best(lambda s=n_state, a=n_acc: tangent_pass(coef, n_steps, n_genes, s, a))
        print(f"  tangent updates alone, {n_state} states and {n_acc} results    "
              f"{t * 1e3:6.2f} ms")


if __name__ == "__main__":
    main()
