"""What an edge-stage gradient costs: forward differences against forward mode.

    python benchmarks/bench_gradient.py [--experiment FILE]

The edge stage's gradient of its objective and margins by all the edge family's genes, on
one edge design (NSGA-II genes drawn as the edge stage samples them, taken into the edge
family, at the middle of the pack's bounds; the first feasible one), best of 20:

1. forward differences, as the edge stage took them before forward mode: one kernel call
   of genes + 1 designs (``CapsuleProblem.edge_evaluations``), all threads;
2. forward mode, as the edge stage takes them (``CapsuleProblem.edge_gradient``): one
   simulation per thread, each carrying its share of the genes' derivatives
   (``hlevo.model.kernel.blend_tangents``), then the objective's and margins' derivatives from
   the results' (central differences of the metrics' algebra);
3. the tangent pass of 2 alone (``hlevo.model.forward._blend_tangents``);
4. the design alone (one design in one kernel call, with the Python around the call, as
   the edge stage evaluates a line-search point);
5. the design, then its gradient, as a line search's accepted point is evaluated and
   differentiated: whatever the evaluation leaves running (as idle threads that spin) slows
   the gradient's threads.
"""

import argparse
import time
from pathlib import Path

import numpy as np

import hlevo
from hlevo.model import forward as model
from hlevo.search.explorer import STEP, CapsuleProblem, ProfileSampling

ROOT = Path(__file__).resolve().parents[1]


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
    step = np.where(u[0, :-1] + STEP <= 1.0, STEP, -STEP)
    perturbed = np.vstack([u, u + np.pad(np.diag(step), ((0, 0), (0, 1)))])
    k = exp.objectives.at_fixed_pack
    n_cells = float(exp.n_series * n_parallel)
    mass = float(exp.capsule_mass_kg(np.array([n_cells]))[0])
    genes, down = u[0, :-1], u[0, :-1] + STEP > 1.0
    print(f"{exp.route.name}, {n_steps} steps, {n_genes} genes, Np {n_parallel}")
    fd = best(lambda: problem.edge_evaluations(perturbed))
    print(f"  forward differences ({len(perturbed)} designs, one kernel call) {fd * 1e3:6.2f} ms")
    fm = best(lambda: problem.edge_gradient(u[0], k))
    print(f"  forward mode (edge_gradient)                       {fm * 1e3:6.2f} ms"
          f"  ({fd / fm:.1f}x)")
    tangents = best(lambda: model._blend_tangents(exp, genes, down,
                                                  problem.edge_space._interpolation,
                                                  n_cells, mass))
    print(f"    of which the tangent pass                        {tangents * 1e3:6.2f} ms")
    alone = best(lambda: problem.edge_evaluations(u))
    print(f"  the design alone                                   {alone * 1e3:6.2f} ms")
    both = best(lambda: (problem.edge_evaluations(u), problem.edge_gradient(u[0], k)))
    print(f"  the design, then its gradient                      {both * 1e3:6.2f} ms")


if __name__ == "__main__":
    main()
