"""hlevo: capsule propulsion design: evaluate, run, report, export, baseline, compare, sweep,
study, reproduce.

Exit codes: 0 done; 1 a bug of hlevo (traceback printed) or failed runs of a sweep or study;
2 a user error (one line); 3 ``hlevo run`` found no feasible design; 130 interrupted; 141
the output's reader stopped reading (``| head``).
"""

import argparse
import json
import math
import os
import shlex
import sys
import traceback
from pathlib import Path

import pandas as pd
import yaml

from .api import run as run_explorer
from .model.forward import simulate
from .model.spaces import constant_per_zone
from .problem.config import load_experiment
from .problem.quantities import CONSTRAINTS, DISPLAY, format_value
from .problem.schema import ConfigError, UserError
from .progress import ProgressPrinter, SolvePrinter
from .runs.folder import load_run
from .runs.store import RUN_FILES, make_folder, write_atomic

NO_FEASIBLE_DESIGN = 3  # the exit code of hlevo run when no evaluated design is feasible
BROKEN_PIPE = 141  # the output's reader stopped reading, as a shell says it (128 + SIGPIPE)
RUN_FIGURES = ("pareto", "hypervolume")  # the explorer's; the report draws the others


def numbers(text: str) -> list[float]:
    """``0.2,0.05``: an option's type (argparse names it in the error of a wrong value)."""
    return [float(v) for v in text.split(",")]


def whole_numbers(text: str) -> list[int]:
    """``17,18,20`` or ``17-30`` (both ends included), or a mix: ``17-20,30,40``."""
    spans = [part.partition("-") for part in text.split(",")]
    return [n for lo, _, hi in spans for n in range(int(lo), int(hi or lo) + 1)]


def _wrote(folder: Path, names, figures=()) -> None:
    """``wrote FOLDER/: ...``: those of the files ``names`` (a run's in the order of
    :data:`hlevo.store.RUN_FILES`, after any others) and of the PNG ``figures`` that exist."""
    names = sorted(names, key=lambda n: RUN_FILES.index(n) if n in RUN_FILES else -1)
    names = [n for n in [*names, *(f"{s}.png" for s in figures)] if (folder / n).exists()]
    print(f"wrote {folder}/: {', '.join(names)}")


def _overrides(args) -> dict:
    """``--set key=value`` (values read as YAML scalars), ``--seed``, ``--generations``."""
    out = {}
    for text in getattr(args, "set", None) or ():
        key, eq, value = text.partition("=")
        if not eq or not key.strip():
            raise ConfigError("--set", text, "expected key=value, e.g. search.generations=50")
        try:
            out[key.strip()] = yaml.safe_load(value)
        except yaml.YAMLError:
            raise ConfigError("--set", key.strip(), f"{value!r} is not a YAML value") from None
    return out | {f"search.{key}": getattr(args, key) for key in ("seed", "generations")
                  if getattr(args, key, None) is not None}  # hlevo run's shorthands


def _own_folder(args) -> None:
    """A what-if (``--set``, ``--seed``, ``--generations``) of a command that writes a run
    folder must be given one (``--out`` or ``--set output=...``): the experiment's own
    ``output`` holds its own run, the what-if's base, which it would replace."""
    overrides = dict(args.exp.overrides)
    if "out" in args and args.out is None and overrides and "output" not in overrides:
        raise ConfigError(args.experiment, "--out", "a run with --set, --seed or --generations "
                          "is a what-if: give it a folder of its own with --out DIR (the "
                          "default folder is the experiment's own run's, which it would replace)")


def _cmd_evaluate(args) -> int | None:
    exp = args.exp
    sim = simulate(exp, constant_per_zone(exp.route, args.accel_g), args.np, args.ns)
    m = sim.metrics
    if args.json:  # what the experiment does not model (NaN) is null
        print(json.dumps({"metrics": {k: None if isinstance(v, float) and math.isnan(v) else v
                                      for k, v in m.items()},
                          "violations": sim.violations}, indent=2))
        return None
    zones = ", ".join(f"{z.name} {a:g} g" for z, a in zip(exp.route.propelled_zones, args.accel_g))
    print(f"{exp.route.name} ({exp.route.length_km:g} km, {exp.route.t_max_label}), "
          f"Ns x Np = {m['n_series']} x {m['n_parallel']}, {zones}")
    unmodelled = {k for k in DISPLAY if math.isnan(m[k])}
    shown = {k: d for k, d in DISPLAY.items() if k not in unmodelled}
    width = max(len(d.label) for d in shown.values()) + 2
    for key, d in shown.items():
        print(f"  {d.label:<{width}}{format_value(exp, key, m[key]):>12} {d.unit}".rstrip())
    if unmodelled:
        print("  not modelled by this experiment: "
              + "; ".join(d.label for k, d in DISPLAY.items() if k in unmodelled))
    bad = ", ".join(f"{CONSTRAINTS[k].label} by {CONSTRAINTS[k].format(v)}"
                    for k, v in sim.violations.items() if v > 0)
    print("feasible: yes" if m["feasible"] else f"feasible: no ({bad})")


def _cmd_run(args) -> int | None:
    run = run_explorer(args.exp, args.out, resume=args.resume, force=args.force,
                       report=not args.no_report, on_progress=args.on_progress)
    info, f = run.info, run.front
    if info["status"] != "complete":
        again = shlex.join(a for a in args.argv if a not in ("--force", "--resume"))
        print(f"hlevo: interrupted after generation {info['generations_done']}: the front so far "
              f"is in {run.path}; continue with: hlevo {again} --resume", file=sys.stderr)
        return 130
    if len(f):
        print(f"{len(f)} Pareto-optimal feasible designs: Np {f.n_parallel.min()}.."
              f"{f.n_parallel.max()} ({f.n_cells.min():,}..{f.n_cells.max():,} cells), "
              f"||a||_2 {f.accel_norm.min():.2f}..{f.accel_norm.max():.2f} m/s^2, T_avg "
              f"{f.travel_time_avg_s.max() / 60:.1f}..{f.travel_time_avg_s.min() / 60:.1f} min; "
              f"{info['n_eval']:,} designs in {info['wall_time_s']:.1f} s")
    else:
        print(run.diagnosis.text(), end="")
    _wrote(run.path, [*info["files"], "config.yaml", "run.json"], RUN_FIGURES)
    if not len(f):
        print(f"hlevo: no feasible design: see {run.path / 'diagnosis.md'}", file=sys.stderr)
        return NO_FEASIBLE_DESIGN
    if not args.no_report:
        _print_picks(run.path / "report.md")


def _print_picks(report: Path) -> None:
    for _, row in pd.read_csv(report.parent / "picks.csv").iterrows():
        print(f"  {row['pick']:<16} Np {row['n_parallel']:>4}  {row['n_cells']:>7,} cells  "
              f"T_avg {row['travel_time_avg_s'] / 60:5.2f} min  O1 {row['O1_MW_per_min']:.4f}"
              f"  O2 {row['O2_Wh_per_km_pax_min']:.4f}   ({row['criterion']})")
    figures = sorted(p.name for p in report.parent.glob("*.png") if p.stem not in RUN_FIGURES)
    print(f"wrote {report}, summary.md, report.html, picks.csv and the figures "
          f"{', '.join(figures)}")


def _cmd_report(args) -> int | None:
    from .review.report import write_report
    diagnosis = load_run(args.run).diagnosis
    if diagnosis is not None:  # nothing to report on: say why instead
        print(diagnosis.text(), end="")
        return NO_FEASIBLE_DESIGN
    _print_picks(write_report(args.run, args.weights, args.base))


def _cmd_export(args) -> int | None:
    run = load_run(args.run)
    try:
        row = run.row(args.design)
    except UserError as exc:
        raise ConfigError(args.run, "--design", str(exc)) from None
    safe = "".join(c if c.isalnum() or c in "-_" else "_" for c in str(args.design))
    out = Path(args.out) if args.out else run.path / f"profile_{safe}.csv"
    if out.is_dir():
        raise ConfigError(out, "--out", "is a folder; give a file name")
    m, p = (sim := run.simulate(row)).metrics, sim.profile
    write_atomic(make_folder(out.parent) / out.name, p.to_csv(index=False))  # round-trip floats
    print(f"wrote {out}: design {args.design} (front row {row}, Ns x Np = {m['n_series']} x "
          f"{m['n_parallel']}), {len(p)} rows from rest to {p['position_m'].iloc[-1] / 1000:g} "
          f"km; columns {', '.join(p.columns)} (SI units)")


def _cmd_baseline(args) -> int | None:
    from .studies.jobs import run_baseline
    exp, eps = args.exp, args.method == "epsilon"
    for option, value in ({"--profile": args.profile} if eps else
                          {"--np": args.np, "--start-from": args.start_from}).items():
        if value is not None:
            raise ConfigError(args.experiment, option, "the epsilon-constraint method solves "
                              "one acceleration per step" if eps else "only for --method epsilon")
    run = run_baseline(exp, args.out, method=args.method, n_parallel=args.np,
                       start_from=args.start_from, profile=args.profile, scheduler=args.scheduler,
                       jobs=args.jobs, on_solve=args.on_solve,
                       say=None if args.quiet else lambda line: print(line, file=sys.stderr))
    info = run.info
    print(f"{info['n_solves']} solves" if eps else
          f"{info['n_success']}/{info['n_solves']} solves succeeded",
          f"{info['seconds_per_solve']:.2f} s per solve, {info['wall_time_s']:.1f} s in all"
          + ("; best feasible profile per Np:" if eps else ""), sep=", ")
    print(*(f"  {line}\n" for line in run.solve_notes), sep="", end="")
    for _, r in run.front.iterrows():
        pack = (f"Np {r['n_parallel']:>4}" if eps else
                f"w {r['w']:8.0e}  Np {r['n_parallel_continuous']:8.3f} -> {r['n_parallel']:>4}")
        tail = (f"from {r['start']}" if eps else
                "feasible" if r["feasible"] else "INFEASIBLE after rounding")
        print(f"  {pack}  ||a||_2 {r['accel_norm']:6.2f} m/s^2  "
              f"T_avg {r['travel_time_avg_s'] / 60:5.2f} min  {tail}")
    _wrote(run.path, [*info["files"], "config.yaml", "run.json"], ["pareto"])
    return 0 if info["status"] == "complete" else 130


def _cmd_compare(args) -> int | None:
    from .review.compare import compare_runs
    compare_runs(args.runs, args.out)
    out = Path(args.out)
    print((out / "compare.md").read_text(encoding="utf-8"), end="")  # table, coverage, conclusion
    _wrote(out, ("compare.csv", "compare.md", "compare.html"), ("compare",))


def _cmd_sweep(args) -> int | None:
    from .studies.sweep import run_sweep
    table = run_sweep(args.sweep, args.out, args.jobs, args.on_progress, scheduler=args.scheduler)
    view = table[[*table.columns[:table.columns.get_loc("run")], "n_cells", "n_parallel"]].copy()
    view["T_avg_min"] = table["travel_time_avg_s"] / 60
    print(view.to_markdown(index=False, floatfmt=".4g"))


def _cmd_study(args) -> int | None:
    from .studies.study import run_study
    study = run_study(args.exp, args.seeds, args.out, reference=args.reference,
                      scheduler=args.scheduler, jobs=args.jobs, on_progress=args.on_progress)
    print((study.path / "study.md").read_text(encoding="utf-8"), end="")
    _wrote(study.path, ["study.md", "study.html", *study.info.get("files", {}), "study.json"],
           ("attainment",))


def _cmd_reproduce(args) -> int | None:
    from .studies.reproduce import reproduce
    table = reproduce(args.exp, args.out, args.figures, docs=args.docs,
                      say=lambda text: print(text, file=sys.stderr, flush=True),
                      on_solve=args.on_solve, on_progress=args.on_progress)
    print(table.to_markdown(index=False))


_FLAG = {"action": "store_true"}
#: Options of several commands (a parent parser each); each command's function, help, options.
_SHARED = {
    "experiment": {"experiment": dict(help="experiment YAML file")},
    "out": {"--out": dict(help="folder to write (default: from the experiment's output)")},
    "quiet": {"--quiet": dict(**_FLAG, help="no progress lines")},
    "set": {"--set": dict(action="append", metavar="KEY=VALUE", help="change a value of the "
                          "experiment (pack.n_parallel_max=80: a YAML value); repeatable")},
    "cluster": {"--jobs": dict(type=int, help="parallel workers (default: one per core)"),
                "--scheduler": dict(metavar="ADDRESS", help="a Dask scheduler's address")}}
_RUN = ["experiment", "out", "set", "quiet"]
_COMMANDS = {
    "evaluate": (_cmd_evaluate, "one design, a constant acceleration per zone", ["experiment"], {
        "--np": dict(type=int, required=True, help="cells in parallel"),
        "--ns": dict(type=int, help="cells in series (default: from the pack voltage target)"),
        "--accel-g": dict(type=numbers, required=True, metavar="A1,A2,...", help="per zone, in g"),
        "--json": dict(**_FLAG, help="print metrics as JSON")}),
    "run": (_cmd_run, "NSGA-II and the edge stage: the front of pack size vs ||a||_2", _RUN, {
        "--resume": dict(**_FLAG, help="continue an interrupted run"),
        "--force": dict(**_FLAG, help="replace an interrupted run in the folder instead of "
                         "resuming it (a finished one is replaced without it)"),
        "--seed": dict(type=int, metavar="N", help="--set search.seed=N"),
        "--generations": dict(type=int, metavar="N", help="--set search.generations=N"),
        "--no-report": dict(**_FLAG, help="skip the design-review report")}),
    "report": (_cmd_report, "the design-review report of a run folder", [], {
        "run": dict(help="run folder written by hlevo run"),
        "--weights": dict(type=numbers, metavar="W1,W2", help="for the pseudo-weights pick"),
        "--base": dict(metavar="BASE_RUN", help="the run a what-if is compared with (default: "
                       "for a run with --set, the experiment's own output folder, where it "
                       "holds a finished run)")}),
    "export": (_cmd_export, "one design's per-step profile as CSV", [], {
        "run": dict(help="run folder (hlevo run or hlevo baseline)"),
        "--design": dict(required=True, metavar="NAME", help="a pick (O1, knee, ...) or a row"),
        "--out": dict(metavar="FILE", help="CSV file (default: RUN/profile_NAME.csv)")}),
    "baseline": (_cmd_baseline, "the paper's weighted sum or epsilon front", _RUN + ["cluster"], {
        "--method": dict(choices=("weighted-sum", "epsilon"), default="weighted-sum"),
        "--np": dict(type=whole_numbers, metavar="N1,N2|A-B", help="epsilon: the Np grid"),
        "--start-from": dict(metavar="RUN", help="epsilon: also start from this run's designs"),
        "--profile": dict(choices=("steps", "spline"), help="default: baseline.profile")}),
    "compare": (_cmd_compare, "indicators and an overlay of several runs' fronts", [], {
        "runs": dict(nargs="+", help="run folders (or study folders: their median surface)"),
        "--out": dict(default="runs/compare", help="folder for the table and figure")}),
    "sweep": (_cmd_sweep, "one explorer run per point of a sweep file", ["cluster", "quiet"], {
        "sweep": dict(help="sweep YAML file (see experiments/sensitivity.yaml)"),
        "--out": dict(help="folder (default: the sweep's output)")}),
    "study": (_cmd_study, "one explorer run per seed, and their spread",
              ["experiment", "out", "cluster", "quiet"], {
        "--seeds": dict(type=whole_numbers, required=True, metavar="A-B|S1,S2", help="e.g. 1-8"),
        "--reference": dict(metavar="RUN", help="a run to hold the smallest packs against")}),
    "reproduce": (_cmd_reproduce, "the paper's section III numbers beside hlevo's",
                  ["experiment", "out", "quiet"], {
        "--figures": dict(metavar="DIR", help="also copy the figures to DIR"),
        "--docs": dict(metavar="PAGE", help="also write the tables into the Markdown PAGE")}),
}


def _add(parser: argparse.ArgumentParser, options: dict) -> argparse.ArgumentParser:
    for name, keywords in options.items():
        parser.add_argument(name, **keywords)
    return parser


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hlevo", description=__doc__.split("\n\n")[0])
    shared = {k: _add(argparse.ArgumentParser(add_help=False), v) for k, v in _SHARED.items()}
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (func, text, parents, options) in _COMMANDS.items():
        command = sub.add_parser(name, help=text, parents=[shared[p] for p in parents])
        _add(command, options).set_defaults(func=func)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(argv)
    args.argv = argv  # to repeat the command in a hint
    quiet = getattr(args, "quiet", True)
    args.on_progress, args.on_solve = (None, None) if quiet else (ProgressPrinter(), SolvePrinter())
    try:
        if hasattr(args, "experiment"):
            args.exp = load_experiment(args.experiment, _overrides(args))
            _own_folder(args)
            sys.stderr.writelines(f"hlevo: warning: {line}\n" for line in args.exp.warnings)
        code = args.func(args) or 0  # a command returns None when done
        sys.stdout.flush()  # a reader that stopped reading shows here, not at exit
        return code
    except UserError as exc:  # ConfigError included
        print(f"hlevo: error: {exc}", file=sys.stderr)
        return 2
    except BrokenPipeError:  # the output's reader stopped reading (| head): not a bug
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # nor at exit
        return BROKEN_PIPE
    except KeyboardInterrupt as exc:  # (what was done before it, where it says so)
        print(f"hlevo: interrupted{f': {exc}' if str(exc) else ''}", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug: its traceback, then one line saying so
        from .studies.jobs import (
            TasksFailed,  # (failed runs of a batch: the message names each error)
        )
        if not isinstance(exc, TasksFailed):
            traceback.print_exception(exc)
        print(f"hlevo: error: {exc}" if isinstance(exc, TasksFailed) else f"hlevo: internal "
              f"error ({type(exc).__name__}): a bug of hlevo, not a mistake in its input; please "
              "report it with the traceback above", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
