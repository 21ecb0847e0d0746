"""Reproducing the paper: every number of its section III beside hlevo's, for one route.

``hlevo reproduce EXPERIMENT`` runs, or reuses when a finished run of the same configuration
is there, the explorer (``hlevo run``) and the weighted-sum baseline (``hlevo baseline``), and
both again at the corner of the paper's sensitivity study (``k1 + k2`` x 2, ``m0`` x 1.25,
paper III-F). It then tabulates the paper's reported numbers beside

* **weighted sum**: hlevo's rerun of the paper's method, one design per weight ``w``;
* **NSGA-II, same w**: per ``w``, the front design that minimises the same weighted sum
  ``Ns Np - w ||a||_2`` (:func:`hlevo.search.dominance.weighted_sum_picks`), so that every per-``w``
  statement of the paper has an explorer counterpart;
* **NSGA-II front**: the whole front; where the paper speaks of its dominant ``w = 100``
  design, the front's O1 design (its minimiser of O1, and of O2 for the O2 row).

and writes ``reproduction.csv``/``.md``, the fronts compared (``compare.*``) and the analogue
of the paper's Fig. 8-15 (``by_w.*``: the designs' figures against ``w``).
"""

from __future__ import annotations

import dataclasses
import math
import os
import shutil
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from ..problem.config import Experiment, scaled
from ..problem.quantities import display_value
from ..problem.schema import ConfigError, UserError
from ..runs.folder import load_run
from ..runs.store import make_folder, reuse, write_atomic, write_frame_csv
from ..search.dominance import pick_designs, weighted_sum_picks

__all__ = ["PAPER", "PAPER_FILE", "PAPER_SOLVES", "ROWS", "SENSITIVITY_CORNER", "load_paper",
           "paper_values", "reproduce"]


@dataclass(frozen=True)
class Row:
    """One reported quantity: table label, unit, number format, how to state a difference
    from the paper (``rel``: per cent of the paper's value; ``abs``: in the row's unit;
    ``ratio``: how many times less or more; ``None``: none) and what joins the two numbers
    of a pair (a range: low - high)."""

    key: str
    label: str
    unit: str
    fmt: str = "{:.3g}"
    diff: str | None = "rel"
    pair: str = " – "


ROWS = (
    Row("largest_pack", "largest pack (w = 1e7-1e8)", "cells", "{:,.0f}"),
    Row("peak_power_largest", "peak traction power of the largest pack", "MW"),
    Row("peak_accel_strong_w", "largest peak acceleration for w > 1e3", "g", "{:.2f}"),
    Row("peak_power", "peak traction power over the designs", "MW", "{:.2f}"),
    Row("peak_speed", "peak speed over the designs", "km/h", "{:.0f}"),
    Row("t_avg", "average travel time over the designs", "min", "{:.1f}"),
    Row("bess_mass", "battery mass over the designs", "t", "{:.2f}"),
    Row("bess_mass_weak_w", "largest battery mass for w <= 100", "t", "{:.2f}"),
    Row("energy", "energy over the designs (paper: over all routes)", "Wh/(pax km)", "{:.1f}",
        None),
    Row("energy_w100", "energy at w = 100", "Wh/(pax km)", "{:.1f}"),
    Row("O1_w100", "O1 at w = 100", "MW/min", "{:.3f}"),
    Row("O2_w100", "O2 at w = 100", "Wh/(km pax min)", "{:.3f}"),
    Row("w_min_O1", "w of the smallest O1", "", "{:g}", None),
    Row("w_min_O2", "w of the smallest O2", "", "{:g}", None),
    Row("cells_w100", "pack at w = 100", "cells", "{:,.0f}"),
    Row("peak_speed_w100", "peak speed at w = 100", "km/h", "{:.0f}"),
    Row("current_ratio_w100", "peak cell current / I_max at w = 100", "", "{:.2f}"),
    Row("sens_t_avg", "sensitivity at w = 100: change of T_avg", "min", "{:+.2f}", "abs"),
    Row("sens_cells", "sensitivity at w = 100: change of the pack", "%", "{:+.1f}", "abs"),
    Row("seconds_per_solve", "seconds per solve", "s", "{:.3g}", "ratio"),
    Row("solves", "solves (NSGA-II: designs evaluated)", "", "{:,.0f}", None),
    Row("wall_time", "wall time for all designs", "min", "{:.3g}", None),
    Row("feasible", "designs feasible with Np rounded up", "", "{:.0f}", None, " of "),
)

#: The paper's reported results, each number with its source: :data:`PAPER` and
#: :data:`PAPER_SOLVES` are read from it at import (:func:`load_paper`).
PAPER_FILE = resources.files(__package__).joinpath("data", "paper_results.yaml")
#: The row keys the file may give per route: every row's but those computed from Algorithm 1.
_PAPER_KEYS = tuple(row.key for row in ROWS if row.key not in ("solves", "wall_time"))


def _paper_error(where: str, reason: str) -> ValueError:
    return ValueError(f"{PAPER_FILE}: {where}: {reason}")


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _paper_mapping(value, where: str, allowed, required=()) -> dict:
    """``value`` if it is a mapping with only ``allowed`` keys and every ``required`` one."""
    if not isinstance(value, dict):
        raise _paper_error(where, f"expected a mapping, got {value!r}")
    unknown = [str(k) for k in value if k not in allowed]
    missing = [k for k in required if k not in value]
    if unknown or missing:
        found = [f"{what} keys {', '.join(names)}" for what, names in
                 (("unknown", unknown), ("missing", missing)) if names]
        raise _paper_error(where, f"{'; '.join(found)}; allowed: {', '.join(map(str, allowed))}")
    return value


def _paper_value(value, where: str):
    """A reported value as the table uses it: a number, a (low, high) tuple or None."""
    if value is None or _is_number(value):
        return value
    if (isinstance(value, list) and len(value) == 2 and all(map(_is_number, value))
            and value[0] <= value[1]):
        return tuple(value)
    raise _paper_error(where, "expected a number, null or a range [low, high] with low <= high, "
                       f"got {value!r}")


def load_paper(text: str | None = None) -> tuple[dict[int, dict], int]:
    """The paper's numbers by route length [km] (per route: row key -> number, (low, high)
    range, or None where the paper gives no number) and its number of solves (Algorithm 1's
    grid), from :data:`PAPER_FILE` (or the YAML ``text``), every value checked. A mistake is
    a ValueError naming the key: the file is hlevo's own, so it is a bug, not a user's."""
    data = yaml.safe_load(PAPER_FILE.read_text(encoding="utf-8") if text is None else text)
    grid = ("weights", "a_init", "nsnp_init")
    _paper_mapping(data, "top level", ("algorithm_1", "routes"), ("algorithm_1", "routes"))
    algorithm = _paper_mapping(data["algorithm_1"], "algorithm_1", grid, grid)
    for key, n in algorithm.items():
        if not isinstance(n, int) or isinstance(n, bool) or n < 1:
            raise _paper_error(f"algorithm_1.{key}", f"expected a whole number >= 1, got {n!r}")
    routes = _paper_mapping(data["routes"], "routes", data["routes"] or ())  # lengths: below
    paper = {}
    for length, found in routes.items():
        where = f"routes.{length}"
        if not isinstance(length, int) or isinstance(length, bool) or length < 1:
            raise _paper_error(where, "expected a route length in whole km")
        found = _paper_mapping(found, where, _PAPER_KEYS, ("seconds_per_solve",))
        paper[length] = {k: _paper_value(v, f"{where}.{k}") for k, v in found.items()}
        if not isinstance(paper[length]["seconds_per_solve"], tuple):
            raise _paper_error(f"{where}.seconds_per_solve", "expected a range [low, high]")
    return paper, math.prod(algorithm.values())


#: Paper section III by route length [km]: per route, each reported row's number, (low,
#: high) range, or None where the paper gives no number; rows the paper does not report for
#: a route are absent. From :data:`PAPER_FILE`, where each value has its source.
#: ``PAPER_SOLVES``: Algorithm 1's grid in the paper, 9 weights x 11 a_init x 11 NsNp_init.
PAPER, PAPER_SOLVES = load_paper()

#: The far corner of the paper's sensitivity study (III-F): each key scaled by its factor.
SENSITIVITY_CORNER = {
    "propulsion.k_motor_kg_per_kW": 2.0, "propulsion.k_inverter_kg_per_kW": 2.0,  # k1 + k2
    "capsule.mass_per_passenger_kg": 1.25, "capsule.mechanics_mass_kg": 1.25,     # m0
}


def paper_values(experiment: Experiment) -> dict:
    """The paper's numbers for the experiment's route (matched by its length)."""
    length = round(experiment.route.length_km)
    if length not in PAPER:
        raise UserError(f"{experiment.source}: route.length_km: the paper reports routes of "
                         f"{', '.join(map(str, PAPER))} km, not {experiment.route.length_km:g}")
    paper = dict(PAPER[length])
    lo, hi = paper["seconds_per_solve"]
    paper |= {"solves": PAPER_SOLVES, "wall_time": (PAPER_SOLVES * lo / 60, PAPER_SOLVES * hi / 60)}
    return paper


def corner(experiment: Experiment) -> Experiment:
    """The experiment at the paper's sensitivity corner."""
    for key, factor in SENSITIVITY_CORNER.items():
        experiment = scaled(experiment, key, factor)
    return dataclasses.replace(experiment, name=f"{experiment.name}_corner")


# ----------------------------------------------------------------------------- hlevo's numbers


def _span(values) -> tuple[float, float] | None:
    values = np.asarray(values, dtype=float)
    return (float(values.min()), float(values.max())) if len(values) else None


def _spans(exp: Experiment, d: pd.DataFrame) -> dict:
    """Ranges over a set of designs ``d`` (SI metrics), in the designer units of
    :data:`hlevo.problem.quantities.DISPLAY`, which the rows' units are."""
    return {row: _span(display_value(exp, key, d[key])) for row, key in (
        ("peak_speed", "peak_speed_m_s"), ("t_avg", "travel_time_avg_s"),
        ("peak_power", "peak_traction_power_W"), ("bess_mass", "bess_mass_kg"),
        ("energy", "energy_Wh_per_pax_km"))}


def _dominant(exp: Experiment, o1: pd.DataFrame, o2: pd.DataFrame) -> dict:
    """Figures of the dominant design ``o1`` (one row or none), O2 from ``o2``."""
    if not len(o1):
        return {}
    d = o1.iloc[0]
    return {"energy_w100": d.energy_Wh_per_pax_km, "O1_w100": d.O1_MW_per_min,
            "O2_w100": float(o2.O2_Wh_per_km_pax_min.iloc[0]), "cells_w100": d.n_cells,
            "peak_speed_w100": display_value(exp, "peak_speed_m_s", d.peak_speed_m_s),
            "current_ratio_w100": d.peak_cell_current_A / exp.cell.i_max_A}


def _per_weight(exp: Experiment, designs: pd.DataFrame) -> dict:
    """The paper's per-w figures of one design per weight (a ``w`` column, SI metrics)."""
    d = designs[designs.feasible.astype(bool)]
    largest, strong, weak, at100 = d[d.w >= 1e7], d[d.w > 1e3], d[d.w <= 100], _at_w100(d)
    out = _spans(exp, d) | _dominant(exp, at100, at100)
    out["feasible"] = (len(d), len(designs))
    if len(strong):
        out["peak_accel_strong_w"] = display_value(exp, "peak_accel_m_s2",
                                                   float(strong.peak_accel_m_s2.max()))
    if len(largest):
        out |= _largest(exp, largest)
    if len(weak):
        out["bess_mass_weak_w"] = display_value(exp, "bess_mass_kg", float(weak.bess_mass_kg.max()))
    if len(d):  # every weight whose design attains the minimum (several w may share one)
        out |= {f"w_min_{o}": ", ".join(f"{w:g}" for w in d.w[d[col] == d[col].min()])
                for o, col in (("O1", "O1_MW_per_min"), ("O2", "O2_Wh_per_km_pax_min"))}
    return out


def _largest(exp: Experiment, d: pd.DataFrame) -> dict:
    """The largest pack among designs ``d`` and the peak power of that design."""
    design = d.loc[d.n_cells.idxmax()]
    return {"largest_pack": float(design.n_cells), "peak_power_largest": display_value(
        exp, "peak_traction_power_W", float(design.peak_traction_power_W))}


def _whole_front(exp: Experiment, front: pd.DataFrame, picks: dict) -> dict:
    """The front's figures; the dominant-design rows from its O1 (and O2) pick."""
    d = front[front.feasible.astype(bool)]
    return _spans(exp, d) | _largest(exp, d) | _dominant(exp, front.loc[[picks["O1"]]],
                                               front.loc[[picks["O2"]]])


def _change(exp: Experiment, base: pd.DataFrame, moved: pd.DataFrame) -> dict:
    """Sensitivity rows: the change of T_avg [min] and of the pack [%] from base to moved."""
    if not len(base) or not len(moved):
        return {}
    b, m = base.iloc[0], moved.iloc[0]
    return {"sens_t_avg": display_value(exp, "travel_time_avg_s",
                                        m.travel_time_avg_s - b.travel_time_avg_s),
            "sens_cells": 100 * (m.n_cells / b.n_cells - 1)}


def _at_w100(designs: pd.DataFrame) -> pd.DataFrame:
    return designs[(designs.w == 100) & designs.feasible.astype(bool)]


def _picks(front: pd.DataFrame) -> dict:
    """Front row of each pick of :func:`hlevo.search.dominance.pick_designs`, by name."""
    return {p.name: p.row for p in pick_designs(front)}


# ----------------------------------------------------------------------------- the table


def _fmt(row: Row, value) -> str:
    if value is None or (isinstance(value, float) and np.isnan(value)):
        return "—"
    if isinstance(value, str):
        return value
    if isinstance(value, tuple):
        return row.pair.join(row.fmt.format(v) for v in value)
    return row.fmt.format(value)


def _difference(row: Row, paper, ours) -> str:
    """How far hlevo's value is from the paper's: per end of a range, in % or in the unit."""
    if row.diff is None or paper is None or ours is None:
        return ""
    paper_t = paper if isinstance(paper, tuple) else (paper, paper)
    ours_t = ours if isinstance(ours, tuple) else (ours, ours)
    if row.diff == "rel":
        parts = [f"{100 * (o / p - 1):+.0f} %" for p, o in zip(paper_t, ours_t)]
    elif row.diff == "ratio":
        parts = [f"{p / o:.1f}x less" if o < p else f"{o / p:.1f}x more"
                 for p, o in zip(paper_t, ours_t)]
    else:
        unit = "points" if row.unit == "%" else row.unit  # a change of per cents
        parts = [f"{o - p:+.2f} {unit}" for p, o in zip(paper_t, ours_t)]
    return parts[0] if parts[0] == parts[1] else " / ".join(parts)


COLUMNS = ("weighted sum", "NSGA-II, same w", "NSGA-II front")


def reproduction_table(values: dict[str, dict]) -> pd.DataFrame:
    """The table: per row the paper's value, hlevo's per column and the differences."""
    paper = values["paper"]
    rows = []
    for row in ROWS:
        r = {"quantity": row.label, "unit": row.unit, "paper": _fmt(row, paper.get(row.key))}
        for column in COLUMNS:
            ours = values[column].get(row.key)
            r[column] = _fmt(row, ours)
            if column != COLUMNS[-1]:
                r[f"Δ {column}"] = _difference(row, paper.get(row.key), ours)
        rows.append(r)
    return pd.DataFrame(rows)


def _raw(values: dict[str, dict]) -> pd.DataFrame:
    """The numbers behind the table, one row per (quantity, column), ranges as low/high;
    the weights of a minimum as text."""
    rows = []
    for column, found in values.items():
        for row in ROWS:
            v = found.get(row.key)
            text = v if isinstance(v, str) else None  # the weights of a minimum
            lo, hi = v if isinstance(v, tuple) else (None, None) if text else (v, v)
            rows.append({"quantity": row.key, "source": column, "low": lo, "high": hi,
                         "text": text})
    return pd.DataFrame(rows)


# ----------------------------------------------------------------------------- running


def _explorer(exp: Experiment, folder: Path, say, on_progress=None):
    from ..review import figures as plots
    from ..runs.explorer import explorer_run

    run, how = explorer_run(exp, folder, on_progress=on_progress,
                            say=lambda line: say(f"explorer: {line}"))
    if how != "reused":
        plots.run_figures(run)
    return run


def _baseline(exp: Experiment, folder: Path, say, on_solve=None):
    from ..review import figures as plots
    from ..runs.gradient import run_baseline

    done, why = reuse(folder, exp, "baseline")
    say(f"weighted sum: {why}")
    if done:
        return load_run(folder)
    run = run_baseline(exp, folder, on_solve=on_solve)
    plots.run_figures(run)
    return run


def docs_block(exp: Experiment, table: pd.DataFrame, compared: pd.DataFrame,
               figures: Path | None, docs: Path) -> str:
    """The generated part of a results page for one route: the reproduction table, the
    fronts compared and (with ``figures``) links to the two figures."""
    def image(name, alt):
        path = Path(os.path.relpath(figures / f"{exp.name}_reproduction_{name}.png", docs.parent))
        return f"\n![{alt}, {exp.route.name}]({path.as_posix()})\n"

    return "\n".join([
        f"Generated by `hlevo reproduce {exp.source} --figures {figures} --docs {docs}`"
        if figures is not None else f"Generated by `hlevo reproduce {exp.source} --docs {docs}`",
        "(do not edit by hand).", "", table.to_markdown(index=False),
        image("by_w", "the designs against w") if figures is not None else "",
        "The fronts compared (`hlevo compare` of the two runs):", "",
        compared.to_markdown(index=False, floatfmt=".4g"),
        image("compare", "fronts and the paper's largest pack") if figures is not None else "",
    ])


def _around_block(path: Path, name: str) -> tuple[str, str]:
    """The Markdown page ``path`` up to its line ``<!-- reproduce:name -->`` and from its
    line ``<!-- /reproduce:name -->`` on; a ConfigError if it has no such block."""
    start, end = f"<!-- reproduce:{name} -->", f"<!-- /reproduce:{name} -->"
    try:
        page = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(path, "--docs", f"cannot be read ({exc.strerror})") from None
    if page.count(start) != 1 or page.count(end) != 1 or page.index(start) > page.index(end):
        raise ConfigError(path, "--docs", f"needs one block '{start}' ... '{end}' where the "
                          "tables go")
    head, rest = page.split(start)
    return head + start, end + rest.split(end, 1)[1]


def replace_block(path: Path, name: str, text: str) -> None:
    """Put ``text`` between the lines ``<!-- reproduce:name -->`` and
    ``<!-- /reproduce:name -->`` of the Markdown page ``path``."""
    head, tail = _around_block(path, name)
    write_atomic(path, f"{head}\n{text.strip()}\n{tail}")


def reproduce(exp: Experiment, out: str | Path | None = None, figures: str | Path | None = None,
              say=print, on_solve=None, on_progress=None, docs: str | Path | None = None
              ) -> pd.DataFrame:
    """Run what is missing, then write the reproduction table and figures into ``out``
    (default ``runs/{name}_reproduction``); ``figures`` also gets the figures as
    ``{name}_reproduction_{compare,by_w}.png``, and the Markdown page ``docs`` the tables
    (:func:`replace_block`). Returns the table."""
    from ..review import figures as plots
    from ..review.compare import compare_runs

    paper = paper_values(exp)
    folder = make_folder(Path(out) if out else exp.output_dir.parent / f"{exp.name}_reproduction")
    target = make_folder(Path(figures), "--figures") if figures is not None else None
    if docs is not None:  # a wrong page is found before the runs, not after
        _around_block(Path(docs), exp.name)
    explorer = _explorer(exp, exp.output_dir, say, on_progress)
    baseline = _baseline(exp, exp.baseline_dir, say, on_solve)
    moved = corner(exp)  # the paper's sensitivity study is at w = 100
    moved = dataclasses.replace(moved, baseline=dataclasses.replace(moved.baseline,
                                                                    weights=(100.0,)))
    moved_explorer = _explorer(moved, folder / "corner", say, on_progress)
    moved_baseline = _baseline(moved, folder / "corner_baseline", say, on_solve)
    for run in (explorer, moved_explorer):
        if not run.front.feasible.any():
            raise UserError(f"{run.path}: no feasible design found: nothing to compare with "
                             "the paper (raise search.generations or the Np bounds)")

    ws = baseline.front
    picks = weighted_sum_picks(explorer.front, exp.baseline.weights)
    moved_picks = weighted_sum_picks(moved_explorer.front, (100.0,))
    front_picks = _picks(explorer.front)
    o1, moved_o1 = front_picks["O1"], _picks(moved_explorer.front)["O1"]
    values = {
        "paper": paper,
        "weighted sum": _per_weight(exp, ws)
        | _change(exp, _at_w100(ws), _at_w100(moved_baseline.front))
        | {"seconds_per_solve": baseline.info["seconds_per_solve"],
           "solves": baseline.info["n_solves"], "wall_time": baseline.info["wall_time_s"] / 60},
        "NSGA-II, same w": _per_weight(exp, picks) | _change(exp, _at_w100(picks),
                                                              _at_w100(moved_picks)),
        "NSGA-II front": _whole_front(exp, explorer.front, front_picks)
        | _change(exp, explorer.front.loc[[o1]], moved_explorer.front.loc[[moved_o1]])
        | {"solves": explorer.info["n_eval"], "wall_time": explorer.info["wall_time_s"] / 60},
    }
    table = reproduction_table(values)
    write_frame_csv(folder / "reproduction.csv", _raw(values))
    n_starts = len(exp.baseline.a_init_m_s2) * len(exp.baseline.nsnp_init)
    header = (f"# {exp.route.name}: the paper's section III beside hlevo\n\n"
              f"Weighted sum: {len(exp.baseline.weights)} weights x {n_starts} starts "
              f"({baseline.path}); NSGA-II: population {exp.search.population_size} x "
              f"{exp.search.generations} generations, seed {exp.search.seed} ({explorer.path}); "
              "sensitivity: the paper's corner k1+k2 x 2, m0 x 1.25 "
              f"({folder / 'corner'}, {folder / 'corner_baseline'}).\n\n")
    write_atomic(folder / "reproduction.md", header + table.to_markdown(index=False) + "\n")
    compared = compare_runs([explorer.path, baseline.path], folder,
                            marks={"paper: largest pack (w = 1e7-1e8)": paper["largest_pack"]})
    plots.save(plots.by_weight_figure(exp, ws, picks, paper), folder, "by_w")
    if target is not None:
        for name in ("compare", "by_w"):
            shutil.copyfile(folder / f"{name}.png", target / f"{exp.name}_reproduction_{name}.png")
    if docs is not None:
        replace_block(Path(docs), exp.name, docs_block(exp, table, compared, target, Path(docs)))
    return table
