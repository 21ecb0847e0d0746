"""Whether the edge stage's profile family holds a reference's designs: each epsilon-
constraint design at the given Np taken into the family
(:meth:`hlevo.model.spaces.BlendSpace.genes_of`), evaluated, then polished by the edge
stage's own solve (:func:`hlevo.search.edge.polish`) from there, beside the run's best
with at most that many strings; and the end-of-life cell's SoC at the end of the cruise of
the run's design and of the reference's (the limit: SoC_min plus the reserve).

    python benchmarks/edge_from_reference.py RUN EPSILON_RUN --np 99,100,101
"""

import argparse
import time

import hlevo
from hlevo.model import forward
from hlevo.search.edge import polish
from hlevo.search.explorer import CapsuleProblem


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("run")
    parser.add_argument("reference")
    parser.add_argument("--np", required=True)
    args = parser.parse_args()
    run, ref = hlevo.load_run(args.run), hlevo.load_run(args.reference)
    problem = CapsuleProblem(run.experiment)
    k = run.experiment.objectives.at_fixed_pack
    iterations = run.experiment.search.edge_iterations
    print(f"{run.path} against {ref.path}: ||a||_2 [m/s^2]")
    print(f"{'Np':>5}{'reference':>11}{'run':>9}{'in the family':>15}{'its margin':>12}"
          f"{'polished':>10}{'share':>9}{'seconds':>9}{'aged SoC run':>14}{'reference':>11}")
    for n in (int(v) for v in args.np.split(",")):
        row = int(ref.front.index[ref.front["n_parallel"] == n][0])
        x = problem.edge_space.genes_of(ref.accel(row)[None], n)
        e = problem.edge_evaluations(x)
        t0 = time.perf_counter()
        solved, _ = polish(problem.edge_evaluations, problem.edge_gradient, x[0], k,
                           iterations)
        ok = solved.feasible
        best = -solved.F[ok, k].min() if ok.any() else float("nan")
        front = run.front[run.front["n_parallel"] <= n]
        mine = int(front["accel_norm"].idxmax())
        target = ref.front.loc[row, "accel_norm"]
        soc = [forward.evaluate(run.experiment, d.accel(i)[None], n).metrics[
            "eol_soc_end_cruise"][0] for d, i in ((run, mine), (ref, row))]
        print(f"{n:>5}{target:>11.3f}{front.loc[mine, 'accel_norm']:>9.3f}{-e.F[0, k]:>15.3f}"
              f"{e.M.min():>12.4f}{best:>10.3f}{100 * best / target:>8.2f}%"
              f"{time.perf_counter() - t0:>9.1f}{soc[0]:>14.4f}{soc[1]:>11.4f}")


if __name__ == "__main__":
    main()
