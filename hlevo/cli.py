"""hlevo: capsule propulsion design; run, report, export, baseline, compare, sweep, study, evaluate.

Exit codes: 0 done; 2 a user error (bad files, keys, values: one line on stderr);
3 ``hlevo run`` found no feasible design (the diagnosis is printed and in the run folder's
``diagnosis.md``); 130 interrupted (Ctrl-C; the work done is kept).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path

import pandas as pd
import yaml

from .config import load_experiment
from .model import simulate
from .profile import constant_per_zone
from .quantities import CONSTRAINTS, DISPLAY, format_value
from .schema import ConfigError
from .store import make_folder, write_atomic

#: Exit code of ``hlevo run`` when no evaluated design is feasible.
NO_FEASIBLE_DESIGN = 3


def _floats(text: str) -> list[float]:
    try:
        return [float(v) for v in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None


def _cmd_evaluate(args) -> int:
    exp = load_experiment(args.experiment)
    accel = constant_per_zone(exp.route, args.accel_g)
    sim = simulate(exp, accel, args.np, args.ns)
    m = sim.metrics
    if args.json:
        print(json.dumps({"metrics": m, "violations": sim.violations}, indent=2))
        return 0
    zones = ", ".join(f"{z.name} {a:g} g" for z, a in zip(exp.route.propelled_zones, args.accel_g))
    print(f"{exp.route.name} ({exp.route.length_km:g} km, {exp.route.t_max_label}), "
          f"Ns x Np = {m['n_series']} x {m['n_parallel']}, {zones}")
    for key, d in DISPLAY.items():
        print(f"  {d.label:<28}{format_value(exp, key, m[key]):>14} {d.unit}")
    if m["feasible"]:
        print("feasible: yes")
    else:
        bad = ", ".join(f"{CONSTRAINTS[k].label} by {CONSTRAINTS[k].format(v)}"
                        for k, v in sim.violations.items() if v > 0)
        print(f"feasible: no ({bad})")
    return 0


class _ProgressPrinter:
    """Progress on stderr: one updating line on a terminal, every 10 % otherwise."""

    def __init__(self):
        self.tty = sys.stderr.isatty()

    def __call__(self, progress):
        if not hasattr(progress, "generation"):  # the edge stage: a line per pack size
            print(progress.line(), file=sys.stderr, flush=True)
        elif self.tty:
            end = "\n" if progress.generation == progress.generations else ""
            print(f"\r{progress.line()}", end=end, file=sys.stderr, flush=True)
        elif progress.generation % max(1, progress.generations // 10) == 0:
            print(progress.line(), file=sys.stderr, flush=True)


def _overrides(args) -> dict:
    """``--set key=value`` (values read as YAML scalars), ``--seed``, ``--generations``."""
    out = {}
    for text in args.set or ():
        key, eq, value = text.partition("=")
        if not eq or not key.strip():
            raise ConfigError("--set", text, "expected key=value, e.g. search.generations=50")
        try:
            out[key.strip()] = yaml.safe_load(value)
        except yaml.YAMLError:
            raise ConfigError("--set", key.strip(), f"{value!r} is not a YAML value") from None
    for key in ("seed", "generations"):  # hlevo run's shorthands
        value = getattr(args, key, None)
        if value is not None:
            out[f"search.{key}"] = value
    return out


def _cmd_run(args) -> int:
    from .api import run as run_main

    experiment = load_experiment(args.experiment, _overrides(args))
    run = run_main(experiment, args.out, resume=args.resume, force=args.force,
                   report=not args.no_report,
                   on_progress=None if args.quiet else _ProgressPrinter())
    info, front = run.info, run.front
    if info["status"] != "complete":
        again = shlex.join(a for a in args.argv if a not in ("--force", "--resume"))
        print(f"hlevo: interrupted after generation {info['generations_done']}: the front so far "
              f"is in {run.path}; continue with: hlevo {again} --resume", file=sys.stderr)
        return 130
    if len(front):
        print(f"{len(front)} Pareto-optimal feasible designs: Np {front.n_parallel.min()}.."
              f"{front.n_parallel.max()} ({front.n_cells.min():,}..{front.n_cells.max():,} cells), "
              f"||a||_2 {front.accel_norm.min():.2f}..{front.accel_norm.max():.2f} m/s^2, "
              f"T_avg {front.travel_time_avg_s.max() / 60:.1f}..{front.travel_time_avg_s.min() / 60:.1f}"
              f" min; {info['n_eval']:,} designs in {info['wall_time_s']:.1f} s")
    else:
        print(run.diagnosis.text(), end="")
    files = ("front.csv", "evaluations.parquet", "config.yaml", "run.json", "diagnosis.md")
    figures = ["pareto.png", "hypervolume.png"] if len(front) else []  # no empty front plot
    print(f"wrote {run.path}/: "
          + ", ".join([n for n in files if (run.path / n).exists()] + figures))
    if not len(front):
        print(f"hlevo: no feasible design: see {run.path / 'diagnosis.md'}", file=sys.stderr)
        return NO_FEASIBLE_DESIGN
    if not args.no_report:
        _print_picks(run.path / "report.md")
    return 0


def _print_picks(report) -> None:
    picks = pd.read_csv(report.parent / "picks.csv")
    for _, row in picks.iterrows():
        print(f"  {row['pick']:<16} Np {row['n_parallel']:>4}  {row['n_cells']:>7,} cells  "
              f"T_avg {row['travel_time_avg_s'] / 60:5.2f} min  O1 {row['O1_MW_per_min']:.4f}"
              f"  O2 {row['O2_Wh_per_km_pax_min']:.4f}   ({row['criterion']})")
    figures = sorted(p.name for p in report.parent.glob("*.png")
                     if p.stem not in ("pareto", "hypervolume"))
    print(f"wrote {report}, picks.csv and the figures {', '.join(figures)}")


def _cmd_export(args) -> int:
    from .runs import load_run

    run = load_run(args.run)
    try:
        row = run.row(args.design)
    except ValueError as exc:
        raise ConfigError(args.run, "--design", str(exc)) from None
    sim = run.simulate(row)
    safe = "".join(c if c.isalnum() or c in "-_" else "_" for c in str(args.design))
    out = Path(args.out) if args.out else run.path / f"profile_{safe}.csv"
    if out.is_dir():
        raise ConfigError(out, "--out", "is a folder; give a file name")
    make_folder(out.parent)
    write_atomic(out, sim.profile.to_csv(index=False))  # shortest round-trip floats
    m = sim.metrics
    print(f"wrote {out}: design {args.design} (front row {row}, Ns x Np = {m['n_series']} x "
          f"{m['n_parallel']}), {len(sim.profile)} rows from rest to "
          f"{sim.profile['position_m'].iloc[-1] / 1000:g} km; columns "
          f"{', '.join(sim.profile.columns)} (SI units)")
    return 0


def _cmd_report(args) -> int:
    from .report import write_report
    from .runs import load_run

    diagnosis = load_run(args.run).diagnosis
    if diagnosis is not None:  # nothing to report on: say why instead
        print(diagnosis.text(), end="")
        return NO_FEASIBLE_DESIGN
    _print_picks(write_report(args.run, args.weights))
    return 0


def _whole_numbers(text: str) -> list[int]:
    """``17,18,20`` or ``17-30`` (both ends included), or a mix: ``17-20,30,40``."""
    out = []
    try:
        for part in text.split(","):
            lo, _, hi = part.partition("-")
            out += list(range(int(lo), int(hi or lo) + 1))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected whole numbers like 17,18,20 or 17-30, "
                                         f"got {text!r}") from None
    return out


def _solve_printer(quiet: bool):
    def on_solve(k, total, solve):
        if not quiet:
            print(f"solve {k:>4}{f'/{total}' if total else ''}  w {solve.w:8.0e}  "
                  f"start {solve.start[:24]:<24}  {solve.status:<28} {solve.iterations:>5} it "
                  f"{solve.seconds:6.2f} s  Np {solve.n_parallel_continuous:7.3f}",
                  file=sys.stderr, flush=True)
    return on_solve


def _cmd_baseline(args) -> int:
    from .baseline import run_baseline, run_epsilon

    exp = load_experiment(args.experiment, _overrides(args))
    if args.method == "epsilon":
        if args.profile is not None:
            raise ConfigError(args.experiment, "--profile", "the epsilon-constraint method "
                              "solves one acceleration per step; drop --profile")
        run = run_epsilon(exp, args.out, n_parallel=args.np, start_from=args.start_from,
                          on_solve=_solve_printer(args.quiet))
        info, front = run.info, run.front
        print(f"{info['n_solves']} solves, {info['seconds_per_solve']:.2f} s per solve, "
              f"{info['wall_time_s']:.1f} s in all; best feasible profile per Np:")
        for _, row in front.iterrows():
            print(f"  Np {row['n_parallel']:>4}  ||a||_2 {row['accel_norm']:6.2f} m/s^2  "
                  f"T_avg {row['travel_time_avg_s'] / 60:5.2f} min  from {row['start']}")
        print(f"wrote {run.path}/: front.csv, solves.csv, accelerations.npy, run.json, pareto.png")
        return 0 if info["status"] == "complete" else 130
    if args.np is not None or args.start_from is not None:
        raise ConfigError(args.experiment, "--np" if args.np is not None else "--start-from",
                          "only for --method epsilon")
    run = run_baseline(exp, args.out, profile=args.profile, on_solve=_solve_printer(args.quiet))
    info, front = run.info, run.front
    print(f"{info['n_success']}/{info['n_solves']} solves succeeded, "
          f"{info['seconds_per_solve']:.2f} s per solve, {info['wall_time_s']:.1f} s in all")
    for _, row in front.iterrows():
        print(f"  w {row['w']:8.0e}  Np {row['n_parallel_continuous']:8.3f} -> {row['n_parallel']:>4}"
              f"  ||a||_2 {row['accel_norm']:6.2f} m/s^2  T_avg {row['travel_time_avg_s'] / 60:5.2f}"
              f" min  {'feasible' if row['feasible'] else 'INFEASIBLE after rounding'}")
    print(f"wrote {run.path}/: front.csv, solves.csv, accelerations.npy, run.json, pareto.png")
    return 0 if info["status"] == "complete" else 130


def _cmd_compare(args) -> int:
    from .compare import compare_runs

    compare_runs(args.runs, args.out)
    with open(f"{args.out}/compare.md") as f:  # the table, the coverage and the conclusion
        print(f.read(), end="")
    print(f"wrote {args.out}/: compare.csv, compare.md, compare.png")
    return 0


class _JobsPrinter:
    """Progress of many runs on stderr: one updating line on a terminal, every 10 % of the
    runs and every failure otherwise (like :class:`_ProgressPrinter` for generations)."""

    def __init__(self):
        self.tty = sys.stderr.isatty()
        self.shown = None

    def __call__(self, progress):
        finished = progress.done + progress.failed
        if self.tty:
            if self.shown != "end":  # the last line once, then a newline
                end = "\n" if finished == progress.total else ""
                print(f"\r{progress.line()}", end=end, file=sys.stderr, flush=True)
                self.shown = "end" if end else None
            return
        step = max(1, progress.total // 10)
        mark = (finished // step, progress.failed, finished == progress.total)
        if mark != self.shown:
            print(progress.line(), file=sys.stderr, flush=True)
            self.shown = mark


def _cmd_sweep(args) -> int:
    from .sweep import run_sweep

    table = run_sweep(args.sweep, args.out, args.jobs, None if args.quiet else _JobsPrinter(),
                      scheduler=args.scheduler)
    cols = [c for c in table.columns[:table.columns.get_loc("run")]]
    view = table[cols + ["n_cells", "n_parallel", "travel_time_avg_s"]].copy()
    view["travel_time_avg_s"] /= 60
    print(view.rename(columns={"travel_time_avg_s": "T_avg_min"}).to_markdown(
        index=False, floatfmt=".4g"))
    return 0


def _cmd_study(args) -> int:
    from .study import run_study

    study = run_study(load_experiment(args.experiment), args.seeds, args.out,
                      reference=args.reference, scheduler=args.scheduler, jobs=args.jobs,
                      on_progress=None if args.quiet else _JobsPrinter())
    text = (study.path / "study.md").read_text(encoding="utf-8")
    print(text.split("## Attainment surfaces")[0].rstrip())
    print(f"wrote {study.path}/: study.md, attainment.csv, attainment.png, attainment_gap.csv, "
          "seeds.csv, picks.csv, study.json")
    return 0


def _cmd_reproduce(args) -> int:
    from .reproduce import reproduce

    def say(text):
        print(text, file=sys.stderr, flush=True)

    table = reproduce(load_experiment(args.experiment), args.out, args.figures, docs=args.docs, say=say,
                      on_solve=_solve_printer(args.quiet),
                      on_progress=None if args.quiet else _ProgressPrinter())
    print(table.to_markdown(index=False))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hlevo", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    ev = sub.add_parser("evaluate", help="metrics of one design: constant acceleration per zone")
    ev.add_argument("experiment", help="experiment YAML file")
    ev.add_argument("--np", type=int, required=True, help="cells in parallel")
    ev.add_argument("--ns", type=int, default=None, help="cells in series (default: from the "
                    "pack voltage target)")
    ev.add_argument("--accel-g", type=_floats, required=True, metavar="A1,A2,...",
                    help="one acceleration per propelled zone, in g")
    ev.add_argument("--json", action="store_true", help="print metrics as JSON")
    ev.set_defaults(func=_cmd_evaluate)
    run = sub.add_parser("run", help="NSGA-II: the Pareto front of pack size vs ||a||_2")
    run.add_argument("experiment", help="experiment YAML file")
    run.add_argument("--out", default=None, help="run folder (default: the experiment's output)")
    run.add_argument("--resume", action="store_true", help="continue an interrupted run")
    run.add_argument("--force", action="store_true", help="replace the run in the folder "
                     "(interrupted or finished): its files are removed first")
    run.add_argument("--set", action="append", metavar="KEY=VALUE",
                     help="override a key of the experiment (dotted, e.g. "
                     "search.generations=50, pack.n_parallel_max=80; a YAML value); repeatable")
    run.add_argument("--seed", type=int, default=None, metavar="N", help="--set search.seed=N")
    run.add_argument("--generations", type=int, default=None, metavar="N",
                     help="--set search.generations=N")
    run.add_argument("--quiet", action="store_true", help="no progress display")
    run.add_argument("--no-report", action="store_true", help="skip the design-review report")
    run.set_defaults(func=_cmd_run)
    rep = sub.add_parser("report", help="design-review report of a run folder")
    rep.add_argument("run", help="run folder written by hlevo run")
    rep.add_argument("--weights", type=_floats, default=None, metavar="W1,W2",
                     help="preference per objective for the pseudo-weights pick (default: equal)")
    rep.set_defaults(func=_cmd_report)
    exp_ = sub.add_parser("export", help="one design's per-step profile as CSV")
    exp_.add_argument("run", help="run folder (hlevo run or hlevo baseline)")
    exp_.add_argument("--design", required=True, metavar="NAME",
                      help="a pick (O1, O2, knee, weights, smallest, 'max accel_norm', ...) or "
                      "a front row number")
    exp_.add_argument("--out", default=None, metavar="FILE",
                      help="CSV file (default: RUN/profile_NAME.csv)")
    exp_.set_defaults(func=_cmd_export)
    base = sub.add_parser("baseline", help="the paper's weighted-sum gradient method (IPOPT), "
                          "or the epsilon-constraint reference front")
    base.add_argument("experiment", help="experiment YAML file")
    base.add_argument("--method", choices=("weighted-sum", "epsilon"), default="weighted-sum",
                      help="weighted-sum: the paper's Algorithm 1; epsilon: max ||a||_2 with "
                      "Np fixed, for each Np of a grid")
    base.add_argument("--np", type=_whole_numbers, default=None, metavar="N1,N2|A-B",
                      help="epsilon: the Np grid (default: from the smallest pack the method "
                      "finds feasible to n_parallel_max)")
    base.add_argument("--start-from", default=None, metavar="RUN",
                      help="epsilon: also start each Np from this run's design with the most "
                      "cells up to it")
    base.add_argument("--out", default=None, help="run folder (default: baseline.output; "
                      "epsilon: the output with _epsilon)")
    base.add_argument("--profile", choices=("steps", "spline"), default=None,
                      help="decision variables: one acceleration per step, or the explorer's "
                      "splines (default: baseline.profile)")
    base.add_argument("--quiet", action="store_true", help="no per-solve lines")
    base.add_argument("--set", action="append", metavar="KEY=VALUE", help="change a value of "
                      "the experiment, as for run (baseline.max_iter=300)")
    base.set_defaults(func=_cmd_baseline)
    cmp_ = sub.add_parser("compare", help="indicators and an overlay of several runs' fronts")
    cmp_.add_argument("runs", nargs="+", help="run folders")
    cmp_.add_argument("--out", default="runs/compare", help="folder for the table and figure")
    cmp_.set_defaults(func=_cmd_compare)
    sw = sub.add_parser("sweep", help="one explorer run per grid point of a sweep file")
    sw.add_argument("sweep", help="sweep YAML file (see experiments/sensitivity.yaml)")
    sw.add_argument("--out", default=None, help="folder (default: the sweep's output)")
    sw.add_argument("--jobs", type=int, default=None, help="parallel runs (default: cores)")
    sw.add_argument("--scheduler", default=None, metavar="ADDRESS", help="run the points on "
                    "the Dask cluster of this scheduler (tcp://host:8786); workers must share "
                    "the filesystem (default: a local cluster of --jobs processes)")
    sw.add_argument("--quiet", action="store_true", help="no progress line")
    sw.set_defaults(func=_cmd_sweep)
    st = sub.add_parser("study", help="one explorer run per seed: attainment surfaces, spread "
                        "of hypervolume and picks")
    st.add_argument("experiment", help="experiment YAML file")
    st.add_argument("--seeds", type=_whole_numbers, required=True, metavar="A-B|S1,S2",
                    help="the seeds, e.g. 1-8")
    st.add_argument("--out", default=None, help="study folder (default: the experiment's "
                    "output with _study)")
    st.add_argument("--reference", default=None, metavar="RUN", help="a run folder (the "
                    "epsilon-constraint reference) to hold the seeds' smallest packs against")
    st.add_argument("--jobs", type=int, default=None, help="parallel runs (default: cores)")
    st.add_argument("--scheduler", default=None, metavar="ADDRESS", help="run the seeds on "
                    "the Dask cluster of this scheduler (as for sweep)")
    st.add_argument("--quiet", action="store_true", help="no progress line")
    st.set_defaults(func=_cmd_study)
    rp = sub.add_parser("reproduce", help="the paper's section III numbers beside hlevo's")
    rp.add_argument("experiment", help="experiment YAML file of one of the paper's routes")
    rp.add_argument("--out", default=None, help="folder (default: runs/{name}_reproduction)")
    rp.add_argument("--figures", default=None, metavar="DIR", help="also copy the figures to DIR "
                    "as {name}_reproduction_{compare,by_w}.png")
    rp.add_argument("--docs", default=None, metavar="PAGE", help="also write the tables into the "
                    "Markdown PAGE, between its lines <!-- reproduce:NAME --> and "
                    "<!-- /reproduce:NAME -->")
    rp.add_argument("--quiet", action="store_true", help="no progress or per-solve lines")
    rp.set_defaults(func=_cmd_reproduce)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(argv)
    args.argv = argv  # to repeat the command in a hint
    try:
        return args.func(args)
    except (ConfigError, ValueError) as exc:
        print(f"hlevo: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("hlevo: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
