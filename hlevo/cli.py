"""Command line: ``hlevo evaluate``.

User errors (bad files, keys, values) print one line to stderr and exit with code 2.
"""

from __future__ import annotations

import argparse
import json
import sys

from .config import ConfigError, load_experiment
from .model import simulate
from .profile import constant_per_zone

#: How metrics are shown to a designer: key, label, scale from SI ("g": 1/g), unit, format.
DISPLAY = (
    ("n_cells", "cells (Ns x Np)", 1, "", "{:,.0f}"),
    ("mass_kg", "capsule mass", 1, "kg", "{:,.0f}"),
    ("bess_mass_kg", "battery mass", 1, "kg", "{:,.0f}"),
    ("ps_mass_kg", "motor + inverter mass", 1, "kg", "{:,.0f}"),
    ("accel_norm", "||a||_2", 1, "m/s^2", "{:.3f}"),
    ("peak_speed_m_s", "peak speed", 3.6, "km/h", "{:.1f}"),
    ("peak_accel_m_s2", "peak acceleration", "g", "g", "{:.3f}"),
    ("peak_traction_power_W", "peak traction power", 1e-6, "MW", "{:.3f}"),
    ("peak_cell_current_A", "peak cell current", 1, "A", "{:.1f}"),
    ("soc_end_cruise", "SoC before braking", 100, "%", "{:.1f}"),
    ("soc_final", "SoC at arrival", 100, "%", "{:.1f}"),
    ("travel_time_avg_s", "average travel time T_avg", 1 / 60, "min", "{:.2f}"),
    ("travel_time_s", "travel time", 1 / 60, "min", "{:.2f}"),
    ("energy_Wh_per_pax_km", "energy", 1, "Wh/(pax km)", "{:.2f}"),
    ("O1_MW_per_min", "O1 = max P / T_avg", 1, "MW/min", "{:.4f}"),
    ("O2_Wh_per_km_pax_min", "O2 = E / T_avg", 1, "Wh/(km pax min)", "{:.4f}"),
)
VIOLATION_UNITS = {"speed": "m/s", "current": "A", "power": "W", "soc": "(SoC)",
                   "time": "m/s of mean speed"}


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
    print(f"{exp.route.name} ({exp.route.length_km:g} km), Ns x Np = {m['n_series']} x "
          f"{m['n_parallel']}, {zones}")
    for key, label, scale, unit, fmt in DISPLAY:
        scale = 1 / exp.route.gravity_m_s2 if scale == "g" else scale
        print(f"  {label:<28}{fmt.format(m[key] * scale):>14} {unit}")
    if m["feasible"]:
        print("feasible: yes")
    else:
        bad = ", ".join(f"{k} {v:.4g} {VIOLATION_UNITS[k]}"
                        for k, v in sim.violations.items() if v > 0)
        print(f"feasible: no (violated by {bad})")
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
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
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
