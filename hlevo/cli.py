"""hlevo: capsule propulsion design: evaluate, run, report, export, baseline, compare, sweep,
study, reproduce.

Exit codes: 0 done; 1 a bug of hlevo (traceback printed) or failed runs of a sweep or study;
2 a user error (one line); 3 ``hlevo run`` found no feasible design; 130 interrupted; 141
the output's reader stopped reading (``| head``).
"""

import argparse
import os
import sys
import traceback

import yaml

from . import commands
from .commands import BASELINE_METHODS, BROKEN_PIPE, INTERRUPTED
from .problem.config import load_experiment
from .problem.schema import ConfigError, UserError
from .progress import ProgressPrinter, SolvePrinter


def numbers(text: str) -> list[float]:
    """``0.2,0.05``: an option's type (argparse names it in the error of a wrong value)."""
    return [float(v) for v in text.split(",")]


def whole_numbers(text: str) -> list[int]:
    """``17,18,20`` or ``17-30`` (both ends included), or a mix: ``17-20,30,40``."""
    spans = [part.partition("-") for part in text.split(",")]
    return [n for lo, _, hi in spans for n in range(int(lo), int(hi or lo) + 1)]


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


_FLAG = {"action": "store_true"}
#: Options of several commands; each command's function, help, shared options and own options.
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
    "evaluate": (commands.evaluate, "one design, a constant acceleration per zone",
                 ["experiment", "set"], {
        "--np": dict(type=int, required=True, help="cells in parallel"),
        "--ns": dict(type=int, help="cells in series (default: from the pack voltage target)"),
        "--accel-g": dict(type=numbers, required=True, metavar="A1,A2,...", help="per zone, in g"),
        "--json": dict(**_FLAG, help="print metrics as JSON")}),
    "run": (commands.run, "NSGA-II and the edge stage: the front of pack size vs ||a||_2", _RUN, {
        "--resume": dict(**_FLAG, help="continue an interrupted run"),
        "--force": dict(**_FLAG, help="replace an interrupted run in the folder instead of "
                         "resuming it (a finished one is replaced without it)"),
        "--seed": dict(type=int, metavar="N", help="--set search.seed=N"),
        "--generations": dict(type=int, metavar="N", help="--set search.generations=N"),
        "--no-report": dict(**_FLAG, help="skip the design-review report")}),
    "report": (commands.report, "the design-review report of a run folder", [], {
        "run": dict(help="run folder written by hlevo run"),
        "--weights": dict(type=numbers, metavar="W1,W2", help="for the pseudo-weights pick"),
        "--base": dict(metavar="BASE_RUN", help="the run a what-if is compared with (default: "
                       "for a run with --set, the experiment's own output folder, where it "
                       "holds a finished run)")}),
    "export": (commands.export, "one design's per-step profile (or day) as CSV", [], {
        "run": dict(help="run folder (hlevo run or hlevo baseline)"),
        "--design": dict(required=True, metavar="NAME", help="a pick (O1, knee, ...) or a row"),
        "--out": dict(metavar="FILE", help="CSV file (default: RUN/profile_NAME.csv, "
                      "RUN/day_NAME.csv)"),
        "--day": dict(action="store_true", help="the timetable's 24-hour series from midnight "
                      "instead of one trip's profile")}),
    "check": (commands.check, "a finished run's design re-checked under other conditions",
              ["set"], {
        "run": dict(help="run folder (hlevo run)"),
        "--design": dict(required=True, metavar="NAME", help="a pick (O1, knee, ...) or a row"),
        "--with": dict(dest="with_experiment", metavar="EXPERIMENT", help="check against this "
                       "experiment's limits (its route and cell must be the run's)")}),
    "verify": (commands.verify, "a finished run's design flown by PyBaMM's DFN", [], {
        "run": dict(help="run folder (hlevo run)"),
        "--design": dict(required=True, metavar="NAME", help="a pick (O1, knee, ...) or a row"),
        "--python": dict(metavar="PATH", help="PyBaMM's Python (default: $HLEVO_PYBAMM_PYTHON, "
                         "else .venv-dfn/bin/python)")}),
    "baseline": (commands.baseline, "the paper's weighted sum or epsilon front",
                 _RUN + ["cluster"], {
        "--method": dict(choices=tuple(BASELINE_METHODS), default="weighted-sum"),
        "--np": dict(type=whole_numbers, metavar="N1,N2|A-B", help="epsilon: the Np grid"),
        "--start-from": dict(metavar="RUN", help="epsilon: also start from this run's designs"),
        "--cell": dict(metavar="NAME", help="with a cells list: the cell whose front to solve"),
        "--profile": dict(choices=("steps", "spline"), help="default: baseline.profile")}),
    "compare": (commands.compare, "indicators and an overlay of several runs' fronts", [], {
        "runs": dict(nargs="+", help="run folders (or study folders: their median surface)"),
        "--out": dict(default="runs/compare", help="folder for the table and figure"),
        "--across": dict(**_FLAG, help="conclude on dominance across runs of different "
                         "problems too")}),
    "sweep": (commands.sweep, "one explorer run per point of a sweep file", ["cluster", "quiet"], {
        "sweep": dict(help="sweep YAML file (see experiments/sensitivity.yaml)"),
        "--out": dict(help="folder (default: the sweep's output)")}),
    "study": (commands.study, "one explorer run per seed, and their spread",
              ["experiment", "out", "cluster", "quiet"], {
        "--seeds": dict(type=whole_numbers, required=True, metavar="A-B|S1,S2", help="e.g. 1-8"),
        "--reference": dict(metavar="RUN", help="a run to hold the smallest packs against")}),
    "reproduce": (commands.reproduce, "the paper's section III numbers beside hlevo's",
                  ["experiment", "out", "quiet"], {
        "--figures": dict(metavar="DIR", help="also copy the figures to DIR"),
        "--docs": dict(metavar="PAGE", help="also write the tables into the Markdown PAGE")}),
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="hlevo", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (func, text, shared, options) in _COMMANDS.items():
        command = sub.add_parser(name, help=text)
        command.set_defaults(func=func)
        for group in [*(_SHARED[s] for s in shared), options]:
            for option, keywords in group.items():
                command.add_argument(option, **keywords)
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(argv)
    args.argv = argv  # to repeat the command in a hint
    quiet = getattr(args, "quiet", True)
    args.on_progress, args.on_solve = (None, None) if quiet else (ProgressPrinter(), SolvePrinter())
    try:
        if not hasattr(args, "experiment"):  # (hlevo check: its --set changes a run's)
            args.overrides = _overrides(args)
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
        return INTERRUPTED
    except Exception as exc:  # a bug: its traceback, then one line saying so
        from .studies.jobs import TasksFailed  # failed runs of a batch: each error named
        if not isinstance(exc, TasksFailed):
            traceback.print_exception(exc)
        print(f"hlevo: error: {exc}" if isinstance(exc, TasksFailed) else f"hlevo: internal "
              f"error ({type(exc).__name__}): a bug of hlevo, not a mistake in its input; please "
              "report it with the traceback above", file=sys.stderr)
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
