"""What each command of the command line does and prints (:mod:`hlevo.cli` parses the
command and calls one of these with its arguments); each returns its exit code, or None
when done."""

import dataclasses
import json
import math
import shlex
import sys
from pathlib import Path

import pandas as pd

from .api import run as run_explorer
from .model.forward import simulate
from .model.spaces import constant_per_zone
from .problem.config import Experiment
from .problem.quantities import CONSTRAINTS, DISPLAY, display_of, format_value
from .problem.schema import ConfigError, UserError
from .runs.folder import load_run
from .runs.store import RUN_FILES, make_folder, write_atomic

NO_FEASIBLE_DESIGN = 3  # the exit code of hlevo run when no evaluated design is feasible
INTERRUPTED = 130  # Ctrl-C, as a shell says it (128 + SIGINT)
BROKEN_PIPE = 141  # the output's reader stopped reading, as a shell says it (128 + SIGPIPE)
RUN_FIGURES = ("pareto", "hypervolume")  # the explorer's; the report draws the others




def wrote(folder: Path, names, figures=()) -> None:
    """``wrote FOLDER/: ...``: those of the files ``names`` (a run's in the order of
    :data:`hlevo.runs.store.RUN_FILES`, after any others) and of the PNG ``figures`` that exist."""
    names = sorted(names, key=lambda n: RUN_FILES.index(n) if n in RUN_FILES else -1)
    names = [n for n in [*names, *(f"{s}.png" for s in figures)] if (folder / n).exists()]
    print(f"wrote {folder}/: {', '.join(names)}")


def evaluate(args) -> int | None:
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
    shown = {k: d for k, d in DISPLAY.items() if not math.isnan(m[k])}
    width = max(len(d.label) for d in shown.values()) + 2
    for key, d in shown.items():
        print(f"  {d.label:<{width}}{format_value(exp, key, m[key]):>12} {d.unit}".rstrip())
    if unmodelled := [d.label for k, d in DISPLAY.items() if k not in shown]:
        print("  not modelled by this experiment: " + "; ".join(unmodelled))
    bad = ", ".join(f"{CONSTRAINTS[k].label} by {CONSTRAINTS[k].format(v)}"
                    for k, v in sim.violations.items() if v > 0)
    print("feasible: yes" if m["feasible"] else f"feasible: no ({bad})")


def run(args) -> int | None:
    run = run_explorer(args.exp, args.out, resume=args.resume, force=args.force,
                       report=not args.no_report, on_progress=args.on_progress)
    info, f = run.info, run.front
    if info["status"] != "complete":
        again = shlex.join(a for a in args.argv if a not in ("--force", "--resume"))
        print(f"hlevo: interrupted after generation {info['generations_done']}: the front so far "
              f"is in {run.path}; continue with: hlevo {again} --resume", file=sys.stderr)
        return INTERRUPTED
    if len(f):
        if run.experiment.cells:
            print("cells on the front: " + "; ".join(
                f"{name} ({n})" for name, n in f["cell_name"].value_counts().items()) + "; "
                f"capsule mass {f.mass_kg.min() / 1e3:.3f}..{f.mass_kg.max() / 1e3:.3f} t")
        print(f"{len(f)} Pareto-optimal feasible designs: Np {f.n_parallel.min()}.."
              f"{f.n_parallel.max()} ({f.n_cells.min():,}..{f.n_cells.max():,} cells), "
              f"||a||_2 {f.accel_norm.min():.2f}..{f.accel_norm.max():.2f} m/s^2, T_avg "
              f"{f.travel_time_avg_s.max() / 60:.1f}..{f.travel_time_avg_s.min() / 60:.1f} min; "
              f"{info['n_eval']:,} designs in {info['wall_time_s']:.1f} s")
    else:
        print(run.diagnosis.text(), end="")
    wrote(run.path, [*info["files"], "config.yaml", "run.json"], RUN_FIGURES)
    if not len(f):
        print(f"hlevo: no feasible design: see {run.path / 'diagnosis.md'}", file=sys.stderr)
        return NO_FEASIBLE_DESIGN
    if not args.no_report:
        print_picks(run.path / "report.md")


def print_picks(report: Path) -> None:
    for _, row in pd.read_csv(report.parent / "picks.csv").iterrows():
        cell = (f"{row['cell']:<24} {row['mass_kg'] / 1e3:6.3f} t  " if "cell" in row
                else "")  # the cell as a gene: the pick's cell and capsule mass
        print(f"  {row['pick']:<16} {cell}Np {row['n_parallel']:>4}  {row['n_cells']:>7,} cells  "
              f"T_avg {row['travel_time_avg_s'] / 60:5.2f} min  O1 {row['O1_MW_per_min']:.4f}"
              f"  O2 {row['O2_Wh_per_km_pax_min']:.4f}   ({row['criterion']})")
    from .review.report import caveat_lines  # (matplotlib: only where a report was written)
    for line in caveat_lines(load_run(report.parent)):
        print(f"  {line}")
    figures = sorted(p.name for p in report.parent.glob("*.png") if p.stem not in RUN_FIGURES)
    print(f"wrote {report}, summary.md, report.html, picks.csv and the figures "
          f"{', '.join(figures)}")


def report(args) -> int | None:
    from .review.report import write_report
    diagnosis = load_run(args.run).diagnosis
    if diagnosis is not None:  # nothing to report on: say why instead
        print(diagnosis.text(), end="")
        return NO_FEASIBLE_DESIGN
    print_picks(write_report(args.run, args.weights, args.base))


def _file_safe(name) -> str:
    """A design's name as part of a file name: letters, digits, - and _."""
    return "".join(c if c.isalnum() or c in "-_" else "_" for c in str(name))


def export(args) -> int | None:
    run = load_run(args.run)
    try:
        row = run.row(args.design)
    except UserError as exc:
        raise ConfigError(args.run, "--design", str(exc)) from None
    safe = _file_safe(args.design)
    kind = "day" if args.day else "profile"
    out = Path(args.out) if args.out else run.path / f"{kind}_{safe}.csv"
    if out.is_dir():
        raise ConfigError(out, "--out", "is a folder; give a file name")
    if args.day and run.experiment.timetable is None:
        raise ConfigError(args.run, "--day", "the run's experiment has no timetable section")
    n_series, n_parallel = (int(run.front.loc[row, k]) for k in ("n_series", "n_parallel"))
    p = run.day(row).series if args.day else run.simulate(row).profile
    write_atomic(make_folder(out.parent) / out.name, p.to_csv(index=False))  # round-trip floats
    span = (f"the 24 hours from midnight ({p['trip'].max()} trips)" if args.day else
            f"rest to {p['position_m'].iloc[-1] / 1000:g} km")
    print(f"wrote {out}: design {args.design} (front row {row}, Ns x Np = {n_series} x "
          f"{n_parallel}), {len(p)} rows from {span}; columns {', '.join(p.columns)} (SI units)")


#: hlevo baseline --method: the options it refuses (and why), its summary line (of run.json),
#: and what begins and ends each front row's line (of front.csv).
BASELINE_METHODS = {
    "weighted-sum": (dict.fromkeys(("--np", "--start-from"), "only for --method epsilon"),
                     "{n_success}/{n_solves} solves succeeded, {seconds_per_solve:.2f} s per "
                     "solve, {wall_time_s:.1f} s in all",
                     "w {w:8.0e}  Np {n_parallel_continuous:8.3f} -> {n_parallel:>4}",
                     lambda r: "feasible" if r["feasible"] else "INFEASIBLE after rounding"),
    "epsilon": ({"--profile": "the epsilon-constraint method solves one acceleration per step"},
                "{n_solves} solves, {seconds_per_solve:.2f} s per solve, {wall_time_s:.1f} s in "
                "all; best feasible profile per Np:",
                "Np {n_parallel:>4}", lambda r: f"from {r['start']}"),
}


def baseline(args) -> int | None:
    from .studies.jobs import run_baseline
    refuses, summary, pack, end = BASELINE_METHODS[args.method]
    for option, why in refuses.items():
        if getattr(args, option.lstrip("-").replace("-", "_")) is not None:
            raise ConfigError(args.experiment, option, why)
    run = run_baseline(_one_cell(args), args.out, method=args.method, n_parallel=args.np,
                       start_from=args.start_from, profile=args.profile, scheduler=args.scheduler,
                       jobs=args.jobs, on_solve=args.on_solve,
                       say=None if args.quiet else lambda line: print(line, file=sys.stderr))
    print(summary.format(**run.info))
    print(*(f"  {line}\n" for line in run.solve_notes), sep="", end="")
    for _, r in run.front.iterrows():
        print(f"  {pack.format(**r)}  ||a||_2 {r['accel_norm']:6.2f} m/s^2  "
              f"T_avg {r['travel_time_avg_s'] / 60:5.2f} min  {end(r)}")
    wrote(run.path, [*run.info["files"], "config.yaml", "run.json"], ["pareto"])
    return 0 if run.info["status"] == "complete" else INTERRUPTED


def _one_cell(args) -> Experiment:
    """The experiment a reference solves: with a cells list, that of ``--cell``'s cell (its
    folder named after its place in the list), else the experiment."""
    exp, cell = args.exp, args.cell
    names = [o.cell.name for o in exp.cells]
    if not exp.cells:
        if cell is not None:
            raise ConfigError(args.experiment, "--cell", "the experiment has one cell, no "
                              "cells list to choose from")
        return exp
    if cell not in names:
        got = "a reference solves one cell" if cell is None else f"{cell!r} is not in the list"
        raise ConfigError(args.experiment, "--cell", f"{got}: give --cell with one of "
                          + ", ".join(repr(n) for n in names))
    i = names.index(cell)
    return dataclasses.replace(exp.with_cell(i), name=f"{exp.name}_cell{i}")


#: The exit code of hlevo check when the design fails a limit under the conditions checked.
CHECK_FAILS = 4


def check(args) -> int | None:
    from .problem.config import changed, load_experiment
    from .review.report import check_design

    run = load_run(args.run)
    row = run.row(args.design)
    base = (load_experiment(args.with_experiment) if args.with_experiment
            else run.experiment_of(row))
    exp = changed(base, args.overrides, "hlevo check --set") if args.overrides else base
    row, found = check_design(run, args.design, exp)
    what = (f"the limits of {args.with_experiment}" if args.with_experiment else
            "the run's experiment") + (" with " + ", ".join(
                f"--set {k}={json.dumps(v)}" for k, v in args.overrides.items())
                if args.overrides else "")
    print(f"{run.path} design {args.design} (front row {row}, Np "
          f"{int(run.front.loc[row, 'n_parallel'])}) under {what}:")
    labels = [f"{display_of(m.limit.metric).label} {'<=' if m.limit.upper else '>='} "
              f"{m.limit.name}" for m in found]
    width = max(map(len, labels)) + 2
    for m, label in zip(found, labels):
        unit = display_of(m.limit.metric).unit
        print(f"  {label:<{width}} {format_value(exp, m.limit.metric, m.value):>10} of "
              f"{format_value(exp, m.limit.metric, m.bound):>10} {unit:<6} "
              f"{100 * m.relative:+7.1f} %" + (f"  ({m.qualifier})" if m.qualifier else "")
              + ("  FAILS" if m.relative < 0 else ""))
    fails = [m for m in found if m.relative < 0]
    if not fails:
        print("meets every limit")
        return None
    print("fails: " + ", ".join(
        f"{m.limit.name}" + (f" ({m.qualifier})" if m.qualifier else "") + " by "
        f"{format_value(exp, m.limit.metric, abs(m.value - m.bound))} "
        f"{display_of(m.limit.metric).unit} ({100 * m.relative:+.1f} %)" for m in fails))
    return CHECK_FAILS


def verify(args) -> int | None:
    from .references.dfn import summary_lines
    from .references.dfn import verify as dfn_verify

    run = load_run(args.run)
    table, summary = dfn_verify(run, args.design, args.python)
    safe = _file_safe(args.design)
    write_atomic(run.path / f"verify_{safe}.csv", table.to_csv(index=False))
    write_atomic(run.path / f"verify_{safe}.json", json.dumps(summary, indent=2) + "\n")
    print(*summary_lines(summary), sep="\n")
    print(f"wrote {run.path}/: verify_{safe}.csv, verify_{safe}.json")


def compare(args) -> int | None:
    from .review.compare import compare_runs
    compare_runs(args.runs, args.out, across=args.across)
    out = Path(args.out)
    print((out / "compare.md").read_text(encoding="utf-8"), end="")  # table, coverage, conclusion
    wrote(out, ("compare.csv", "compare.md", "compare.html"), ("compare",))


def sweep(args) -> int | None:
    from .studies.sweep import run_sweep
    table = run_sweep(args.sweep, args.out, args.jobs, args.on_progress, scheduler=args.scheduler)
    view = table[[*table.columns[:table.columns.get_loc("run")], "n_cells", "n_parallel"]].copy()
    view["T_avg_min"] = table["travel_time_avg_s"] / 60
    print(view.to_markdown(index=False, floatfmt=".4g"))


def study(args) -> int | None:
    from .studies.study import run_study
    study = run_study(args.exp, args.seeds, args.out, reference=args.reference,
                      scheduler=args.scheduler, jobs=args.jobs, on_progress=args.on_progress)
    print((study.path / "study.md").read_text(encoding="utf-8"), end="")
    wrote(study.path, ["study.md", "study.html", *study.info.get("files", {}), "study.json"],
           ("attainment",))


def reproduce(args) -> int | None:
    from .studies.reproduce import reproduce
    table = reproduce(args.exp, args.out, args.figures, docs=args.docs,
                      say=lambda text: print(text, file=sys.stderr, flush=True),
                      on_solve=args.on_solve, on_progress=args.on_progress)
    print(table.to_markdown(index=False))


