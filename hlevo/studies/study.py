"""Seed studies: one explorer run per seed, and what the seeds agree on.

An evolutionary front is a random variable; ``hlevo study EXPERIMENT --seeds 1-8`` runs the
explorer once per seed (:mod:`hlevo.studies.jobs`: locally or on a Dask cluster) into
``seed_01/``, ``seed_02/`` ... of the study folder and summarises them:

- the **empirical attainment surfaces** of the fronts (moocore's ``eaf``): *best*, the
  boundary of what at least one seed attains; *median*, what half the seeds attain; *worst*,
  what every seed attains; and the Vorob'ev expectation (``vorob_t``), the attainment
  surface whose hypervolume equals the seeds' mean; in ``attainment.csv`` and a figure;
- where the surfaces differ along the first objective (``attainment_gap.csv``), a gap
  within :data:`hlevo.problem.quantities.DOMINANCE_TOL` of the second objective's range being
  "equal" (numerical noise, not a difference);
- each seed's hypervolume, and its O1, O2 and knee picks (``seeds.csv``, ``picks.csv``);
- ``study.md``: the tables above with their spread; ``study.html``: the surfaces and each
  seed's front in a browser (:func:`hlevo.review.html.study_page`); ``study.json``: what was run.

A study folder is read back with :func:`hlevo.runs.study.load_study`; ``hlevo compare``
takes one in place of a run and compares its median attainment surface
(:func:`hlevo.runs.study.median_run`).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from ..problem.config import Experiment, changed
from ..problem.quantities import DISPLAY, DOMINANCE_TOL, display_value
from ..problem.schema import ConfigError, UserError
from ..review import figures as plots
from ..review import html
from ..runs.folder import MedianSurface, Run, load_run
from ..runs.store import (
    folder_lock,
    sha256_of,
    write_atomic,
    write_frame_csv,
)
from ..runs.study import Study, load_study
from ..search.dominance import pick_designs
from .jobs import JobProgress, Task, run_tasks

__all__ = ["STUDY_PICKS", "attainment_surfaces", "gap_tolerance", "run_study", "small_end_table",
           "study_folder", "summarise"]

#: The picks a study follows across seeds (names of :func:`hlevo.search.dominance.pick_designs`).
STUDY_PICKS = ("O1", "O2", "knee")
#: The metrics of each pick that ``picks.csv`` keeps.
PICK_METRICS = ("n_parallel", "n_cells", "accel_norm", "O1_MW_per_min", "O2_Wh_per_km_pax_min",
                "travel_time_avg_s")
_FILES = ("attainment.csv", "attainment_gap.csv", "seeds.csv", "picks.csv")


def study_folder(experiment: Experiment) -> Path:
    """Default folder of a study: the experiment's output with ``_study``."""
    return Path(experiment.output.format(name=f"{experiment.name}_study"))


def _seed_tasks(experiment: Experiment, seeds: Sequence[int], folder: Path) -> list[Task]:
    return [Task(f"seed_{seed:02d}", changed(experiment, {"search.seed": seed}, "--seeds"),
                 folder / f"seed_{seed:02d}") for seed in seeds]


def run_study(experiment: Experiment, seeds: Sequence[int], out: str | Path | None = None, *,
              reference: str | Path | None = None, scheduler: str | None = None,
              jobs: int | None = None,
              on_progress: Callable[[JobProgress], None] | None = None) -> Study:
    """One explorer run per seed (finished ones are kept), then the study's summary.

    ``scheduler``: a Dask scheduler address; without it a local cluster of ``jobs`` worker
    processes (:func:`hlevo.studies.jobs.run_tasks`). ``reference``: a run folder (the
    epsilon-constraint reference, say) that the seeds' small-pack end is held against in
    ``study.md``. Returns the study folder read back.
    """
    seeds = sorted(set(int(s) for s in seeds))
    if len(seeds) < 2:
        raise ConfigError(experiment.source, "--seeds", f"a study needs two seeds or more, got "
                          f"{seeds}")
    if len(experiment.objectives) != 2:
        raise ConfigError(experiment.source, "search.objectives", "a seed study compares "
                          "attainment surfaces of two objectives; give two")
    if reference is not None:
        load_run(reference)  # a wrong folder is an error before the seeds run
    with folder_lock(Path(out) if out is not None else study_folder(experiment)) as folder:
        run_tasks(_seed_tasks(experiment, seeds, folder), scheduler, jobs, on_progress,
                  unit="seed")
        return summarise(folder, experiment, seeds, reference)


# ----------------------------------------------------------------------------- attainment


def attainment_surfaces(fronts: Sequence[np.ndarray], worst_corner: np.ndarray
                        ) -> dict[str, tuple[float, np.ndarray]]:
    """``{name: (percent, points)}`` of the fronts' (minimised objectives) attainment:
    best (attained by one front), median (by half), worst (by all), and the Vorob'ev
    expectation (``worst_corner``: the hypervolume reference point; percent: its threshold)."""
    import moocore

    n = len(fronts)
    points = np.vstack(fronts)
    sets = np.repeat(np.arange(1, n + 1), [len(F) for F in fronts])
    levels = {"best": 100.0 / n, "median": 50.0, "worst": 100.0}
    eaf = moocore.eaf(points, sets, percentiles=list(levels.values()))
    out = {}
    for name, level in levels.items():
        surface = eaf[np.isclose(eaf[:, -1], level), :-1]
        out[name] = (level, surface[np.lexsort(surface.T[::-1])])
    vorob = moocore.vorob_t(points, sets, ref=np.asarray(worst_corner, dtype=float))
    ve = np.asarray(vorob["ve"], dtype=float)
    out["vorobev"] = (float(vorob["threshold"]), ve[np.lexsort(ve.T[::-1])])
    return out


def _step_value(surface: np.ndarray, x: np.ndarray) -> np.ndarray:
    """The second objective an attainment surface reaches at first objective ``x`` (both
    minimised): the least among its points with a first objective <= x; inf where none."""
    surface = surface[np.argsort(surface[:, 0], kind="stable")]
    best = np.minimum.accumulate(surface[:, 1])
    i = np.searchsorted(surface[:, 0], x, side="right") - 1
    return np.where(i >= 0, best[np.maximum(i, 0)], np.inf)


def gap_tolerance(experiment: Experiment) -> float:
    """The gap below which the best and worst surfaces are "equal": :data:`DOMINANCE_TOL`
    of the second objective's range (its hypervolume box), in its designer unit."""
    objectives = experiment.objectives
    span = abs(objectives.worst[1] - objectives.best[1])
    return float(abs(display_value(experiment, objectives.items[1].metric, DOMINANCE_TOL * span)))


def _gap_table(experiment: Experiment, fronts: Sequence[np.ndarray],
               surfaces: dict[str, tuple[float, np.ndarray]]) -> pd.DataFrame:
    """Per value of the first objective among the fronts: what the best, median and worst
    surfaces reach in the second, in its designer unit, the gap best - worst (also in % of
    the best), the tolerance (:func:`gap_tolerance`, in % of the best) and whether the gap
    is within it (``equal``)."""
    (o1, o2) = experiment.objectives.items
    x = np.unique(np.concatenate([F[:, 0] for F in fronts]))
    table = pd.DataFrame({o1.metric: display_value(experiment, o1.metric, o1.sign * x)})
    if o1.metric == "n_cells":
        table.insert(1, "n_parallel", np.round(x / experiment.n_series).astype(np.int64))
    for name in ("best", "median", "worst"):
        y = _step_value(surfaces[name][1], x)
        table[f"{name}_{o2.metric}"] = np.where(np.isfinite(y), display_value(
            experiment, o2.metric, o2.sign * y), np.nan)
    best, worst = table[f"best_{o2.metric}"], table[f"worst_{o2.metric}"]
    table["gap"] = (best - worst).abs()
    table["gap_percent"] = 100 * table["gap"] / best.abs()
    tol = gap_tolerance(experiment)
    table["tolerance_percent"] = 100 * tol / best.abs()
    table["equal"] = table["gap"] <= tol
    return table


# ----------------------------------------------------------------------------- summary


def _seed_rows(runs: dict[int, Run]) -> tuple[pd.DataFrame, pd.DataFrame]:
    seeds, picks = [], []
    for seed, run in runs.items():
        exp, front = run.experiment, run.front
        seeds.append({"seed": seed, "hypervolume": exp.objectives.hypervolume(run.F),
                      "n_front": len(front),
                      "smallest_np": int(front.n_parallel.min()) if len(front) else None,
                      "n_eval": run.info.get("n_eval"), "wall_time_s": run.info.get("wall_time_s")})
        chosen = {p.name: p.row for p in pick_designs(front)} if len(front) else {}
        for name in STUDY_PICKS:
            if name in chosen:
                row = front.loc[chosen[name]]
                picks.append({"seed": seed, "pick": name,
                              **{k: row[k].item() for k in PICK_METRICS}})
    return pd.DataFrame(seeds), pd.DataFrame(picks)


def _spread(values: pd.Series) -> str:
    return (f"{values.mean():.4g} ± {values.std(ddof=1):.2g} (min {values.min():.4g}, "
            f"max {values.max():.4g})")


def _best_up_to(front: pd.DataFrame, metric: str, sign: float, n_parallel: int) -> float:
    """The best value of ``metric`` among ``front``'s feasible designs with at most
    ``n_parallel`` cells in parallel (NaN where none)."""
    rows = front[front.n_parallel <= n_parallel]
    if "feasible" in rows:
        rows = rows[rows["feasible"].astype(bool)]
    if not len(rows):
        return float("nan")
    return float(rows[metric].min() if sign > 0 else rows[metric].max())


def small_end_table(runs: dict[int, Run], reference: Run | None = None) -> pd.DataFrame:
    """Per seed, the small-pack end where O1 and O2 choose: its smallest feasible Np, the
    second objective there, and, with a ``reference`` run, the reference's best with at most
    as many cells and the seed's share of it."""
    rows = []
    for seed, run in runs.items():
        (_, goal) = run.experiment.objectives.items
        n = int(run.front.n_parallel.min())
        row = {"seed": seed, "smallest_np": n,
               goal.metric: _best_up_to(run.front, goal.metric, goal.sign, n)}
        if reference is not None:
            ref = _best_up_to(reference.front, goal.metric, goal.sign, n)
            row["reference_smallest_np"] = int(reference.front.n_parallel.min())
            row[f"reference_{goal.metric}"] = ref
            row["of_reference_percent"] = 100 * row[goal.metric] / ref
        rows.append(row)
    return pd.DataFrame(rows)


def _small_end_lines(exp: Experiment, info: dict, table: pd.DataFrame) -> list[str]:
    (_, goal) = exp.objectives.items
    label = f"{DISPLAY[goal.metric].label} [{DISPLAY[goal.metric].unit}]"
    least = table.smallest_np.min()
    at = table[table.smallest_np == least][goal.metric]
    lines = ["## The small-pack end", "",
             f"Where O1 and O2 choose: each seed's smallest feasible pack and its {label} "
             "there.", "", table.to_markdown(index=False, floatfmt=".4g"), "",
             f"Smallest feasible Np {least}..{table.smallest_np.max()}; at Np {least} "
             f"{at.min():.4g}..{at.max():.4g} "
             f"({100 * (at.max() - at.min()) / at.abs().max():.2f} % spread, {len(at)} of "
             f"{len(table)} seeds there).", ""]
    if info.get("reference") is None:
        lines += ["**No reference front was given**: the spread says how far the seeds agree "
                  "with each other, not whether they are right. A reference front says that: "
                  "`hlevo study EXPERIMENT --seeds ... --reference RUN`, for example the "
                  "epsilon-constraint reference `hlevo baseline EXPERIMENT --method epsilon "
                  "--np N-1,N --start-from SEED_RUN` run down from the seeds' smallest pack "
                  "`N`.", ""]
    else:
        ref_least = int(table.reference_smallest_np.iloc[0])
        verdict = ("every seed reaches it" if table.smallest_np.max() <= ref_least else
                   f"{int((table.smallest_np > ref_least).sum())} of {len(table)} seeds do not")
        share = table.of_reference_percent
        lines += [f"Against the reference `{info['reference']}`: its smallest feasible pack "
                  f"is Np {ref_least}, and {verdict}; at its smallest pack each seed flies "
                  f"{share.min():.2f}..{share.max():.2f} % of the reference's {goal.metric} "
                  "with at most as many cells.", ""]
    return lines


def _markdown(exp: Experiment, info: dict, seeds: pd.DataFrame, picks: pd.DataFrame,
              surfaces: dict, gap: pd.DataFrame, edge: pd.DataFrame) -> str:
    (o1, o2) = exp.objectives.items
    hv = seeds["hypervolume"]
    s = exp.search
    lines = [f"# Seed study: {exp.name}", "",
             f"{len(seeds)} explorer runs of `{info['experiment']}` (population "
             f"{s.population_size}, {s.generations} generations, `{s.profile}` profiles), "
             f"seeds {', '.join(map(str, info['seeds']))}.", "",
             "## Hypervolume", "",
             f"In the experiment's fixed box: {_spread(hv)}; spread (max - min) / max = "
             f"{100 * (hv.max() - hv.min()) / hv.max():.2f} %.", "",
             seeds.to_markdown(index=False, floatfmt=("g", ".4f", "g", "g", "g", ".1f")), "",
             "## The picks of each seed", ""]
    view = picks.copy()
    view["T_avg_min"] = view.pop("travel_time_avg_s") / 60
    lines += [view.to_markdown(index=False, floatfmt=".4g"), "", "Spread over the seeds "
              "(mean ± standard deviation, min, max):", "",
              "| pick | " + " | ".join(c for c in view.columns[2:]) + " |",
              "|---|" + "---|" * (len(view.columns) - 2)]
    for name, rows in view.groupby("pick", sort=False):
        lines.append(f"| {name} | " + " | ".join(_spread(rows[c]) for c in view.columns[2:])
                     + " |")
    if edge is not None:
        lines += [""] + _small_end_lines(exp, info, edge)[:-1]
    hv_of = {name: exp.objectives.hypervolume(points) for name, (_, points) in surfaces.items()}
    lines += ["", "## Attainment surfaces", "",
              "![attainment surfaces](attainment.png)", "",
              "| surface | attained by | points | hypervolume |", "|---|---|---|---|"]
    n = len(seeds)
    for name, (percent, points) in surfaces.items():
        share = (f"Vorob'ev threshold {percent:.1f} %" if name == "vorobev"
                 else f"{int(np.ceil(percent * n / 100 - 1e-9))} of {n} seeds")
        lines.append(f"| {name} | {share} | {len(points)} | {hv_of[name]:.4f} |")
    label2 = f"{DISPLAY[o2.metric].label} [{DISPLAY[o2.metric].unit}]"
    where = "n_parallel" if "n_parallel" in gap else o1.metric
    full = gap[gap[f"worst_{o2.metric}"].notna()]
    partial = gap[gap[f"worst_{o2.metric}"].isna()]
    lines += ["", "## Where the seeds disagree", "",
              f"Of {label2}, what the best surface reaches minus what every seed reaches "
              f"(the worst surface), at each {where} of the fronts "
              "(`attainment_gap.csv`):", ""]
    if len(partial):
        lines.append(f"- reached by some seeds but not all: {where} "
                     f"{partial[where].min():g}..{partial[where].max():g};")
    if len(full):
        differ, equal = full[~full["equal"]], full[full["equal"]]
        lines.append(f"- reached by every seed from {where} {full[where].min():g}; the seeds "
                     f"differ at {len(differ)} of these {len(full)} {where}" + (
                         f": gap median {differ['gap_percent'].median():.3f} %, largest "
                         f"{differ['gap_percent'].max():.3f} % at {where} "
                         f"{differ.loc[differ['gap_percent'].idxmax(), where]:g};"
                         if len(differ) else ";"))
        if len(equal):
            tol = gap_tolerance(exp)
            lines.append(f"- equal at {len(equal)} (the gap within {DOMINANCE_TOL:g} of the "
                         f"{DISPLAY[o2.metric].label} range, {tol:.2g} "
                         f"{DISPLAY[o2.metric].unit}: numerical noise, drawn at that floor): "
                         f"{where} {_spans(equal[where])};")
        if len(differ) > 1:
            top = differ.nlargest(min(5, len(differ)), "gap_percent")
            lines.append(f"- the {len(top)} largest gaps at {where} "
                         f"{', '.join(f'{v:g}' for v in top[where])}.")
    return "\n".join(lines) + "\n"


def _spans(values) -> str:
    """``17-20, 25``: sorted whole numbers as runs of consecutive ones."""
    values = sorted(int(v) for v in values)
    runs: list[list[int]] = []
    for v in values:
        if runs and v == runs[-1][-1] + 1:
            runs[-1].append(v)
        else:
            runs.append([v])
    return ", ".join(f"{r[0]}-{r[-1]}" if len(r) > 1 else f"{r[0]}" for r in runs)


def summarise(folder: str | Path, experiment: Experiment, seeds: Sequence[int],
              reference: str | Path | None = None) -> Study:
    """Write the summary of the seeds' finished runs in ``folder`` and read it back;
    ``reference``: a run folder whose front the small-pack end is held against."""
    folder = Path(folder)
    runs = {seed: load_run(folder / f"seed_{seed:02d}") for seed in seeds}
    empty = [seed for seed, run in runs.items() if len(run.front) == 0]
    if empty:
        raise UserError(f"{folder}: seeds {empty} found no feasible design: no attainment "
                         "surface to compute")
    exp = runs[seeds[0]].experiment
    objectives = exp.objectives
    fronts = [run.F for run in runs.values()]
    surfaces = attainment_surfaces(fronts, objectives.worst)
    rows = []
    for name, (percent, points) in surfaces.items():
        frame = pd.DataFrame(points, columns=objectives.columns)
        for o, column in zip(objectives, objectives.columns):
            frame[o.metric] = o.sign * frame[column]
        frame.insert(0, "percent", percent)
        frame.insert(0, "surface", name)
        rows.append(frame)
    attainment = pd.concat(rows, ignore_index=True)
    gap = _gap_table(exp, fronts, surfaces)
    seed_table, picks = _seed_rows(runs)
    edge = (small_end_table(runs, None if reference is None else load_run(reference))
            if objectives.at_fixed_pack is not None else None)
    write_frame_csv(folder / "attainment.csv", attainment)
    write_frame_csv(folder / "attainment_gap.csv", gap)
    write_frame_csv(folder / "seeds.csv", seed_table)
    write_frame_csv(folder / "picks.csv", picks)
    info = {"kind": MedianSurface.kind, "experiment": str(experiment.source), "seeds": list(seeds),
            "runs": {str(seed): f"seed_{seed:02d}" for seed in seeds},
            "objectives": list(objectives.names),
            "reference": None if reference is None else str(reference),
            "files": {name: sha256_of(folder / name) for name in _FILES}}
    plots.save(plots.attainment_figure(exp, {seed: run.front for seed, run in runs.items()},
                                       {k: v[1] for k, v in surfaces.items()}, gap),
               folder, "attainment")
    write_atomic(folder / "study.html",
                 html.study_page(exp, {seed: run.front for seed, run in runs.items()},
                                 {k: v[1] for k, v in surfaces.items()}))
    write_atomic(folder / "study.md", _markdown(exp, info, seed_table, picks, surfaces, gap, edge))
    write_atomic(folder / "study.json", json.dumps(info, indent=2) + "\n")
    return load_study(folder)


# ----------------------------------------------------------------------------- reading back
