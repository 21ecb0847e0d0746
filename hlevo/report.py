"""Design-review report of a run folder: the chosen designs, their numbers and figures."""

from __future__ import annotations

from pathlib import Path

import pandas as pd

from . import plots
from .dominance import pick_designs
from .quantities import DISPLAY, format_value
from .runs import Run, load_run
from .store import write_atomic, write_frame_csv

__all__ = ["TABLE", "pick_table", "write_report"]

#: The key figures of each chosen design, in table order.
TABLE = ("n_cells", "n_parallel", "bess_mass_kg", "mass_kg", "peak_traction_power_W",
         "peak_speed_m_s", "peak_accel_m_s2", "travel_time_avg_s", "travel_time_s",
         "energy_Wh_per_pax_km", "soc_final", "O1_MW_per_min", "O2_Wh_per_km_pax_min")


def pick_table(run: Run, weights=None) -> tuple[pd.DataFrame, dict]:
    """The picks with their key figures from a fresh :func:`hlevo.simulate` of each design.

    Returns the table (one row per pick, values in SI as in the metrics) and, for each
    distinct design, ``(front row, simulation)`` keyed by a label naming all its picks.
    """
    picks = pick_designs(run.front, weights)
    rows, sims = [], {}
    for pick in picks:
        sim = run.simulate(pick.row)
        rows.append({"pick": pick.name, "criterion": pick.criterion, "front_row": pick.row,
                     **{k: sim.metrics[k] for k in TABLE}})
        sims.setdefault(pick.row, []).append((pick.name, sim))
    table = pd.DataFrame(rows)
    by_label = {" = ".join(name for name, _ in group): (row, group[0][1])
                for row, group in sims.items()}
    return table, by_label


def _markdown(run: Run, table: pd.DataFrame) -> str:
    """The picks as a Markdown table in designer units."""
    exp = run.experiment
    out = pd.DataFrame({"design": table["pick"], "chosen by": table["criterion"]})
    for key in TABLE:
        if key == "n_parallel":
            out["Np"] = table[key].astype(int).astype(str)
            continue
        d = DISPLAY[key]
        out[f"{d.label} [{d.unit}]" if d.unit else d.label] = [
            format_value(exp, key, v) for v in table[key]]
    return out.to_markdown(index=False, disable_numparse=True)


def write_report(path: str | Path, weights=None) -> Path:
    """Write ``report.md`` and its figures (PNG and SVG) into the run folder ``path``."""
    run = load_run(path)
    exp, front, info = run.experiment, run.front, run.info
    table, designs = pick_table(run, weights)
    sims = {label: sim for label, (_, sim) in designs.items()}
    marks = {label: row for label, (row, _) in designs.items()}
    plots.save(plots.profiles_figure(exp, sims), run.path, "profiles")
    plots.save(plots.front_metrics_figure(exp, front, marks), run.path, "front_metrics")
    route = exp.route
    n_front = int(front["nondominated"].sum()) if "nondominated" in front else len(front)
    text = f"""# Design review: {exp.name}

{route.name}, {route.length_km:g} km; T_max {route.t_max_min:g} min, v_max {route.v_max_km_h:g} km/h.
Cell {exp.cell.name}, Ns = {int(front['n_series'].iloc[0])} in series; capsule {exp.capsule.name}.

Front: {n_front} feasible Pareto-optimal designs from {info['n_eval']:,} evaluated
({info.get('kind', 'nsga2')}, seed {info.get('seed')}, {info['wall_time_s']:.1f} s, status {info['status']}).
Objectives: {', '.join(info['objectives'])} (a leading '-' is maximised).

![Pareto front](pareto.png)

## Chosen designs

{_markdown(run, table)}

O1 and O2 are the paper's dominance metrics (section III-E); the knee is pymoo's high
trade-off point and the pseudo-weights pick pymoo's, both on the front normalised to [0, 1].
Every number above comes from a fresh simulation of the design (`hlevo.load_run(...).simulate(row)`).

## Profiles of the chosen designs

![profiles](profiles.png)

## The front against pack size

![front metrics](front_metrics.png)
"""
    out = run.path / "report.md"
    write_atomic(out, text)
    write_frame_csv(run.path / "picks.csv", table)
    return out
