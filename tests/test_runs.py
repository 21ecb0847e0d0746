"""Run folders read back (hlevo.runs): the kinds of run, and the diagnosis of a run without
a feasible design."""

import dataclasses
import json

import numpy as np
import pandas as pd
import pytest
from conftest import small

import hlevo
from hlevo.cli import main
from hlevo.runs.explorer import run_explorer
from hlevo.runs.folder import (
    KINDS,
    EpsilonRun,
    ExplorerRun,
    MedianSurface,
    WeightedSumRun,
    load_run,
)


def test_a_folder_of_an_unknown_kind_is_refused_naming_run_json(gz, tmp_path):
    """run.json's ``kind`` picks the reader; a kind of no run folder (a study's median
    surface is not one either) is an error in run.json's ``kind`` that lists the kinds."""
    path = tmp_path / "run"
    run_explorer(small(gz, population=16, generations=2, edge_packs=0), path)  # no edge stage
    assert type(load_run(path)) is ExplorerRun
    info = json.loads((path / "run.json").read_text())
    assert KINDS[info["kind"]] is ExplorerRun
    for kind in ("simplex", MedianSurface.kind):
        (path / "run.json").write_text(json.dumps(dict(info, kind=kind)))
        with pytest.raises(hlevo.ConfigError, match=f"run.json: kind: '{kind}' is not a run "
                           "folder's; allowed: ") as error:
            load_run(path)
        assert error.value.file == str(path / "run.json") and error.value.key == "kind"
        allowed = error.value.reason.split("allowed: ")[1].split(", ")
        assert allowed == [k.kind for k in (ExplorerRun, WeightedSumRun, EpsilonRun)]


def test_a_median_surface_has_no_designs_behind_its_points(gz, tmp_path):
    front = pd.DataFrame({"f:n_cells": [6000.0, 9000.0], "f:-accel_norm": [-20.0, -25.0],
                          "n_cells": [6000, 9000], "n_parallel": [20, 30],
                          "accel_norm": [20.0, 25.0], "feasible": [True, True]})
    info = {"kind": MedianSurface.kind, "status": "complete",
            "objectives": ["n_cells", "-accel_norm"], "seeds": [1, 2, 3]}
    surface = MedianSurface(tmp_path, front, info, gz)
    assert KINDS[MedianSurface.kind] is MedianSurface
    np.testing.assert_array_equal(surface.F, [[6000, -20], [9000, -25]])
    assert surface.legend("gz") == "gz (median of 3 seeds)"
    with pytest.raises(hlevo.UserError, match="median of seeds has no designs behind its "
                       "points"):
        surface.accel(0)
    with pytest.raises(hlevo.UserError, match="no designs behind its points"):
        surface.simulate(1)


def test_an_infeasible_run_is_diagnosed_not_plotted(gz, tmp_path):
    # ten cells in parallel at most: far below the 17 that Geneva-Zurich needs
    exp = small(gz, population=16, generations=4)
    exp = dataclasses.replace(exp, pack=dataclasses.replace(exp.pack, n_parallel_max=10))
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "pareto.png").write_bytes(b"an earlier run's figure")
    run = hlevo.run(exp, tmp_path / "run")
    assert run.info["status"] == "complete" and len(run.front) == 0
    assert "no feasible design" in repr(run)
    d = run.diagnosis
    G = run.evaluations.filter(like="g:").to_numpy()
    assert d.n_eval == len(G) == 64
    best = int(np.argmin(np.clip(G, 0, None).sum(axis=1)))
    assert d.n_parallel == run.evaluations["n_parallel"].iloc[best] <= 10
    by_name = {f.constraint: f for f in d.failures}
    # counted and measured as stored
    for k, name in enumerate(hlevo.problem.quantities.CONSTRAINTS):
        assert (name in by_name) == bool(np.any(G[:, k] > 0))
        if name in by_name:
            assert by_name[name].n_designs == np.count_nonzero(G[:, k] > 0)
            assert by_name[name].relative == pytest.approx(max(G[best, k], 0))
    # a small pack runs out of charge: SoC fails in every design, and the advice says so
    assert by_name["soc"].n_designs == d.n_eval and by_name["soc"] in d.binding
    text = (tmp_path / "run" / "diagnosis.md").read_text()
    assert "SoC below SoC_min: violated by 64 of 64 designs" in text
    assert "pack.n_parallel_max" in text and "capacity_Ah" in text
    assert run.info["diagnosis"]["n_parallel"] == d.n_parallel
    assert not list((tmp_path / "run").glob("*.png"))  # no empty Pareto plot, no stale one
    with pytest.raises(ValueError, match="no feasible design, nothing to pick; see its diagnosis"):
        _ = run.picks
    assert hlevo.load_run(run.path).diagnosis == d


def test_the_diagnosis_names_the_one_constraint_that_fails(gz, tmp_path, capsys):
    """SoC_min 99 %: every design uses more than 1 % of its charge, nothing else must fail."""
    out = tmp_path / "run"
    argv = ["run", str(gz.source), "--out", str(out), "--quiet", "--set",
            "cell.soc_min_percent=99", "--set", "search.population_size=16", "--generations", "4"]
    assert main(argv) == 3  # no feasible design
    stdout, stderr = capsys.readouterr()
    run = load_run(out)
    assert run.diagnosis.failures[0].constraint == "soc"
    assert run.diagnosis.failures[0].n_designs == run.diagnosis.n_eval == 64
    assert "SoC_min 99 %" in stdout and "- SoC below SoC_min: more cells" in stdout
    assert "diagnosis.md" in stdout and f"see {out / 'diagnosis.md'}" in stderr
    assert not (out / "report.md").exists()
    assert main(["report", str(out)]) == 3  # no report of nothing: the diagnosis again
    assert capsys.readouterr().out == run.diagnosis.text()


def test_every_constraint_has_advice():
    from hlevo.runs.folder import RELAX
    assert set(RELAX) == set(hlevo.problem.quantities.CONSTRAINTS)


def test_the_speed_advice_names_a_min_only_where_a_min_alone_passes_v_max(gz):
    from hlevo.runs.folder import _advice

    assert "a_min_g" not in _advice(gz, "speed", "speed")  # a_min alone stays below v_max
    fast = hlevo.problem.config.changed(gz, {"route.v_max_km_h": 500.0, "route.t_max_min": 40.0})
    assert _advice(fast, "speed", "speed").startswith("lower a_min_g in the zones")
