"""The small-pack end before and after the edge stage, from seed studies.

    python benchmarks/bench_edge.py runs/geneva_zurich_study [runs/route_500km_study ...]
    python benchmarks/bench_edge.py --below experiments/geneva_zurich.yaml runs/REFERENCE

``--below``: the gradient method one Np below a reference's smallest pack: the relaxed
minimum-cells solves (w = 1, Np continuous, from the constant starts of
``baseline.a_init_m_s2``: the bound ``hlevo baseline --method epsilon`` starts its grid at);
with ``--fixed`` also the epsilon-constraint solve at that Np from the constant starts and
from the reference's design at its smallest pack, each capped at ``--cpu`` seconds of
IPOPT's CPU time (minutes of wall time: IPOPT does not converge there), every result
re-simulated by the kernel.

For each study folder (``hlevo study EXPERIMENT --seeds 1-8``, with ``--reference RUN`` for
the reference columns), per seed and then as ranges over the seeds: the smallest feasible
Np and the best ``||a||_2`` there, of NSGA-II alone (the evaluations of stage ``nsga2``:
what the run gives with ``search.edge_packs: 0``, the edge stage running after the
generations) and of the whole run; the O1 pick's Np and ``||a||_2``; the reference's
smallest Np and the whole run's share of the reference's ``||a||_2`` there; and what the
edge stage cost: its designs and seconds, and its share of the search loop's wall time.
"""

import argparse

import numpy as np
import pandas as pd

from hlevo.problem.quantities import CONSTRAINTS
from hlevo.runs.folder import load_run
from hlevo.runs.study import load_study
from hlevo.search.dominance import pick_designs
from hlevo.studies.study import small_end_table


def _smallest(frame: pd.DataFrame) -> tuple[int, float]:
    """Smallest feasible Np among evaluations and the best ||a||_2 there."""
    g = frame[[f"g:{c}" for c in CONSTRAINTS]].to_numpy()
    ok = frame[np.all(g <= 0, axis=1)]
    n = int(ok.n_parallel.min())
    return n, float(-ok.loc[ok.n_parallel == n, "f:-accel_norm"].min())


def seed_rows(study) -> pd.DataFrame:
    reference = study.info.get("reference")
    ends = small_end_table(study.runs, load_run(reference) if reference else None)
    rows = []
    for (seed, run), end in zip(study.runs.items(), ends.itertuples()):
        ev = run.evaluations
        n0, a0 = _smallest(ev[ev.stage == "nsga2"])
        n1, a1 = end.smallest_np, end.accel_norm  # the whole run's
        o1 = run.front.loc[{p.name: p.row for p in pick_designs(run.front)}["O1"]]
        edge = run.info.get("edge") or []
        seconds = sum(e["seconds"] for e in edge)
        row = {"seed": seed, "nsga2_np": n0, "nsga2_accel": a0, "np": n1, "accel": a1,
               "o1_np": int(o1.n_parallel), "o1_accel": float(o1.accel_norm),
               "edge_designs": sum(e["n_eval"] for e in edge), "edge_s": seconds,
               "edge_share": seconds / run.info["wall_time_s"]}
        if reference:
            row["ref_np"] = end.reference_smallest_np
            row["of_ref"] = end.of_reference_percent / 100
        rows.append(row)
    return pd.DataFrame(rows)


def _range(values, fmt="{:.4g}") -> str:
    lo, hi = values.min(), values.max()
    return fmt.format(lo) if lo == hi else f"{fmt.format(lo)}..{fmt.format(hi)}"


def _spread(values) -> str:
    return f"{100 * (values.max() - values.min()) / values.max():.2f} %"


def summary(name: str, t: pd.DataFrame) -> str:
    def at_least(n_col, a_col):
        n = t[n_col].min()
        a = t.loc[t[n_col] == n, a_col]
        return (f"Np {_range(t[n_col])}, ||a||_2 at Np {n}: {_range(a)} "
                f"({len(a)} seeds, spread {_spread(a)})")

    lines = [f"{name}: seeds {_range(t.seed, '{}')}",
             f"  NSGA-II alone  smallest {at_least('nsga2_np', 'nsga2_accel')}",
             f"  with the edge  smallest {at_least('np', 'accel')}",
             f"  O1 pick        Np {_range(t.o1_np)}, ||a||_2 {_range(t.o1_accel)} "
             f"(spread {_spread(t.o1_accel)})"]
    if "ref_np" in t:
        lines.append(f"  reference      smallest Np {t.ref_np.iloc[0]}; the runs reach "
                     f"{_range(100 * t.of_ref, '{:.2f}')} % of its ||a||_2 "
                     "at their smallest Np")
    lines.append(f"  edge stage     {t.edge_designs.mean():,.0f} designs, "
                 f"{t.edge_s.mean():.1f} s a run "
                 f"({_range(100 * t.edge_share, '{:.0f}')} % of the search loop)")
    return "\n".join(lines)


def below(experiment: str, reference: str, cpu_s: float, fixed: bool) -> None:
    import hlevo
    from hlevo.references.gradient import EPSILON_W, WARM_START, WeightedSumNLP

    exp, ref = hlevo.load_experiment(experiment), load_run(reference)
    n = int(ref.front.n_parallel.min()) - 1
    cap = {"max_cpu_time": float(cpu_s)}
    nlp = WeightedSumNLP(exp, "steps", exp.baseline.max_iter, ipopt=cap)
    warm = WeightedSumNLP(exp, "steps", exp.baseline.max_iter, ipopt={**WARM_START, **cap})
    print(f"{exp.name}: the gradient method one Np below {reference}'s smallest pack ({n + 1})")
    for a in exp.baseline.a_init_m_s2:
        s = nlp.solve(1.0, a, exp.pack.n_parallel_max * nlp.n_series, start="min cells")
        print(f"  relaxed min cells from constant {a:g}: {s.status}, {s.iterations} it, "
              f"{s.seconds:.1f} s, Np {s.n_parallel_continuous:.3f}")
    if not fixed:
        return
    row = ref.front.index[ref.front.n_parallel == n + 1][0]
    starts = [(f"constant {a:g}", nlp, a, None) for a in exp.baseline.a_init_m_s2]
    starts.append((f"{reference} Np {n + 1}", warm, 0.0, ref.accel(row)))
    for label, solver, a, accel in starts:
        s = solver.solve(EPSILON_W, a, 0.0, n_parallel=n, accel=accel, start=label)
        ok = s.success and bool(hlevo.simulate(exp, s.accel_m_s2, n).metrics["feasible"])
        print(f"  Np {n} from {label}: {s.status}, {s.iterations} it, {s.seconds:.1f} s, "
              f"{'feasible' if ok else 'no feasible design'}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("studies", nargs="*", help="study folders")
    parser.add_argument("--seeds", action="store_true", help="also print the per-seed table")
    parser.add_argument("--below", nargs=2, metavar=("EXPERIMENT", "REFERENCE"))
    parser.add_argument("--fixed", action="store_true", help="with --below: the fixed-Np solves")
    parser.add_argument("--cpu", type=float, default=30.0, help="IPOPT's limit per solve [s]")
    args = parser.parse_args()
    if args.below:
        below(*args.below, args.cpu, args.fixed)
    for path in args.studies:
        study = load_study(path)
        table = seed_rows(study)
        if args.seeds:
            print(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
        print(summary(study.experiment.name, table))


if __name__ == "__main__":
    main()
