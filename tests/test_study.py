"""Seed studies and runs on Dask: attainment surfaces, a real LocalCluster, a worker killed
mid-point, categorical sweep factors, progress lines."""

import dataclasses
import logging
import os
import re
import signal
import threading
import time

import numpy as np
import pandas as pd
import pytest
import yaml
from conftest import ROOT

import hlevo
from hlevo import ConfigError
from hlevo.cli import main
from hlevo.progress import ProgressPrinter
from hlevo.review.compare import compare_runs
from hlevo.runs.store import CHECKPOINT
from hlevo.runs.study import load_study
from hlevo.studies.jobs import JobProgress
from hlevo.studies.study import attainment_surfaces, run_study
from hlevo.studies.sweep import grid, load_sweep, run_sweep

#: Dask's clients leave a socket to the garbage collector when they close (distributed's own,
#: not hlevo's): not an error of these tests.
pytestmark = pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning",
                                        "ignore::ResourceWarning")
CELLS = ROOT / "problems" / "cells"
SEEDS = [1, 2, 3]


@pytest.fixture(scope="module")
def cluster():
    """One real Dask cluster of two worker processes for the module (it takes seconds to start)."""
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0",
                      silence_logs=logging.ERROR) as local:
        yield local


def tiny(exp, population=12, generations=3, **search):
    search.setdefault("edge_packs", 0)  # studies and sweeps here, not the edge stage
    return dataclasses.replace(exp, search=dataclasses.replace(
        exp.search, population_size=population, generations=generations, **search))


def sweep_file(tmp_path, factors, **search):
    data = {"name": "cells", "base": str(ROOT / "experiments" / "geneva_zurich.yaml"),
            "factors": factors, "pick": "O1",
            "search": {"population_size": 12, "generations": 3, "edge_packs": 0, **search}}
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


CELL_FACTORS = {"cell": [str(CELLS / "kokam_slpb11543140h5.yaml"),
                         str(CELLS / "samsung_inr21700_50s.yaml")],
                "m0": {"keys": ["capsule.mechanics_mass_kg"], "values": [1.0, 1.25]}}


@pytest.fixture(scope="module")
def studies(tmp_path_factory, gz, cluster):
    """The same seeds twice: on the shared cluster, and on the local path (its own cluster)."""
    root = tmp_path_factory.mktemp("studies")
    exp = tiny(gz)
    on_cluster = run_study(exp, SEEDS, root / "cluster", scheduler=cluster.scheduler_address)
    local = run_study(exp, SEEDS, root / "local", jobs=2)
    return on_cluster, local


def test_study_on_a_cluster_gives_the_local_tables_bit_for_bit(studies):
    on_cluster, local = studies
    for name in ("attainment.csv", "attainment_gap.csv", "picks.csv"):
        assert (on_cluster.path / name).read_bytes() == (local.path / name).read_bytes(), name
    drop = ["wall_time_s"]
    pd.testing.assert_frame_equal(pd.read_csv(on_cluster.path / "seeds.csv").drop(columns=drop),
                                  pd.read_csv(local.path / "seeds.csv").drop(columns=drop))
    for seed in SEEDS:  # each seed is the run hlevo run makes with that seed
        run = on_cluster.runs[seed]
        assert run.info["seed"] == seed and run.path.name == f"seed_{seed:02d}"


def test_attainment_surfaces_bound_every_front(studies, gz):
    study = studies[0]
    fronts = [run.F for run in study.runs.values()]
    again = attainment_surfaces(fronts, gz.objectives.worst)  # same fronts: same surfaces
    for name in ("best", "median", "worst", "vorobev"):
        np.testing.assert_array_equal(again[name][1], study.surface(name))
    best, worst = study.surface("best"), study.surface("worst")
    for F in fronts:  # every front's point is weakly dominated by the best surface ...
        assert all(np.any(np.all(best <= f, axis=1)) for f in F)
        # ... and every worst-surface point by some point of every front
        assert all(np.any(np.all(F <= w, axis=1)) for w in worst)
    hv = [gz.objectives.hypervolume(study.surface(n)) for n in ("worst", "median", "best")]
    assert hv == sorted(hv)
    seeds = pd.read_csv(study.path / "seeds.csv")
    assert hv[0] <= seeds.hypervolume.min() and seeds.hypervolume.max() <= hv[2]
    text = (study.path / "study.md").read_text()
    assert "## Where the seeds disagree" in text and "attainment.png" in text
    assert (study.path / "attainment.png").exists() and (study.path / "study.html").exists()


def test_a_rerun_keeps_the_seeds_and_compare_reads_a_study(studies, tmp_path, capsys):
    study = studies[0]
    stamp = (study.path / "seed_01" / "run.json").stat().st_mtime_ns
    exp_file = tmp_path / "exp.yaml"
    data = yaml.safe_load((ROOT / "experiments" / "geneva_zurich.yaml").read_text())
    for part in ("route", "capsule", "cell", "propulsion"):
        data[part] = str((ROOT / "experiments" / data[part]).resolve())
    data["search"].update(population_size=12, generations=3, edge_packs=0)
    exp_file.write_text(yaml.safe_dump(data))
    assert main(["study", str(exp_file), "--seeds", "1-3", "--out", str(study.path),
                 "--quiet"]) == 0
    assert (study.path / "seed_01" / "run.json").stat().st_mtime_ns == stamp
    printed = capsys.readouterr().out
    assert "## Hypervolume" in printed and "**No reference front was given**" in printed
    # against a reference: here seed 2's own run, so seed 2 flies 100 % of it
    assert main(["study", str(exp_file), "--seeds", "1-3", "--out", str(study.path),
                 "--quiet", "--reference", str(study.path / "seed_02")]) == 0
    printed = capsys.readouterr().out
    assert "No reference front" not in printed and "Against the reference" in printed
    seed2 = load_study(study.path).runs[2].front
    assert f"is Np {seed2.n_parallel.min()}," in printed
    table = compare_runs([study.path, study.path / "seed_02"], tmp_path / "cmp")
    assert list(table.kind) == ["study", "nsga2"]
    median = load_study(study.path).surface("median")
    assert table.hypervolume[0] == pytest.approx(hlevo.load_run(study.path / "seed_02")
                                                 .experiment.objectives.hypervolume(median))


def test_sweep_of_cells_on_a_cluster_gives_the_local_table(tmp_path, cluster):
    path = sweep_file(tmp_path, CELL_FACTORS, population_size=20, generations=5)  # both feasible
    on_cluster = run_sweep(path, tmp_path / "cluster", scheduler=cluster.scheduler_address)
    local = run_sweep(path, tmp_path / "local", jobs=2)
    pd.testing.assert_frame_equal(on_cluster, local)
    assert list(on_cluster.cell) == ["kokam_slpb11543140h5"] * 2 + ["samsung_inr21700_50s"] * 2
    assert ((tmp_path / "cluster" / "summary.csv").read_bytes()
            == (tmp_path / "local" / "summary.csv").read_bytes())
    run = hlevo.load_run(tmp_path / "cluster" / "point_002")
    assert run.experiment.cell.name == "Samsung INR21700-50S"


def test_a_worker_killed_mid_point_loses_no_point(tmp_path, cluster):
    """SIGKILL the worker running a point: the scheduler retries it on the restarted worker
    (from its checkpoint), every point finishes, and a rerun recomputes nothing."""
    from distributed import Client

    path = sweep_file(tmp_path, {"m0": {"keys": ["capsule.mechanics_mass_kg"],
                                        "values": [1.0, 1.1, 1.2]}},
                      generations=300, checkpoint_every=20)
    out = tmp_path / "out"
    killed = []

    def kill_a_running_worker():
        with Client(cluster.scheduler_address) as client:
            deadline = time.monotonic() + 120
            while not killed and time.monotonic() < deadline:
                started = any((out / f"point_{i:03d}" / CHECKPOINT).exists()
                              for i in range(3))
                busy = [w for w, keys in client.processing().items() if keys]
                if started and busy:
                    pid = client.run(os.getpid, workers=busy[:1])[busy[0]]
                    os.kill(pid, signal.SIGKILL)
                    killed.append(pid)
                time.sleep(0.02)

    watcher = threading.Thread(target=kill_a_running_worker)
    watcher.start()
    table = run_sweep(path, out, scheduler=cluster.scheduler_address)
    watcher.join()
    assert killed, "no point was seen running"
    assert len(table) == 3 and list(table.run) == ["point_000", "point_001", "point_002"]
    stamps = {p: (out / p / "run.json").stat().st_mtime_ns for p in table.run}
    seen = []
    again = run_sweep(path, out, scheduler=cluster.scheduler_address, on_progress=seen.append)
    pd.testing.assert_frame_equal(again, table)
    assert {p: (out / p / "run.json").stat().st_mtime_ns for p in table.run} == stamps
    assert seen[-1].reused == 3 and seen[-1].done == 3
    for name in table.run:  # no checkpoint left behind
        assert not (out / name / CHECKPOINT).exists()


@pytest.mark.parametrize("factors,key,expected", [
    ({"cell": ["nope.yaml"]}, "factors.cell[0]",
     "nope.yaml: not a usable cell file (file not found)"),
    ({"cell": [str(ROOT / "problems" / "capsules" / "paper_capsule.yaml")]}, "factors.cell[0]",
     "not a usable cell file (passengers: unknown key"),
    ({"battery": [str(CELLS / "kokam_slpb11543140h5.yaml")]}, "factors.battery",
     "name the factor route, capsule, cell, propulsion"),
    ({"cell": {"files": [str(CELLS / "kokam_slpb11543140h5.yaml")], "values": [1.0]}},
     "factors.cell", "not both"),
    ({"x": {}}, "factors.x", "give keys and values"),
])
def test_categorical_factor_errors_are_one_line(tmp_path, factors, key, expected, capsys):
    path = sweep_file(tmp_path, factors)
    with pytest.raises(ConfigError, match=re.escape(expected)) as info:
        load_sweep(path)
    assert info.value.key == key and info.value.file == str(path)
    assert main(["sweep", str(path), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"hlevo: error: {path}: {key}: ") and err.count("\n") == 1


def test_categorical_factor_replaces_the_part(tmp_path, gz):
    sweep, base = load_sweep(sweep_file(tmp_path, CELL_FACTORS))
    points = grid(sweep, base, tmp_path / "sweep.yaml")
    assert [v for v, _ in points] == [
        {"cell": "kokam_slpb11543140h5", "m0": 1.0}, {"cell": "kokam_slpb11543140h5", "m0": 1.25},
        {"cell": "samsung_inr21700_50s", "m0": 1.0}, {"cell": "samsung_inr21700_50s", "m0": 1.25}]
    assert points[0][1].cell == gz.cell
    assert points[3][1].cell.mass_kg == 0.072 and points[3][1].n_series != gz.n_series
    assert points[3][1].capsule.mechanics_mass_kg == 1.25 * gz.capsule.mechanics_mass_kg


def test_progress_prints_every_tenth_off_a_terminal(capsys):
    printer = ProgressPrinter()
    printer.tty = False
    for done in range(21):
        printer(JobProgress(20, done, 0, 2 if done < 20 else 0, 0, 3.0 * done))
    printer(JobProgress(20, 20, 0, 0, 0, 60.0))  # the same state again: not repeated
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 11
    assert (lines[0].startswith("points   0/20 done  2 running  0 failed")
            and "ETA    --" in lines[0])
    assert "points  10/20 done" in lines[5] and "ETA 0:30" in lines[5]
    assert lines[-1].startswith("points  20/20 done  0 running") and lines[-1].endswith("ETA 0:00")
    assert JobProgress(10, 4, 2, 2, 1, 20.0).eta_s == pytest.approx(50.0)  # 2 computed in 20 s
    printer = ProgressPrinter()
    printer.tty = True  # one line rewritten in place, ended once
    for done in (0, 1, 2, 2):
        printer(JobProgress(2, done, 0, 2 - done, 0, float(done)))
    err = capsys.readouterr().err
    assert err.count("\r") == 3 and err.endswith("ETA 0:00\n") and err.count("\n") == 1


def test_study_and_scheduler_errors_are_one_line(tmp_path, capsys):
    exp = str(ROOT / "experiments" / "geneva_zurich.yaml")
    assert main(["study", exp, "--seeds", "3", "--out", str(tmp_path / "s")]) == 2
    assert "--seeds: a study needs two seeds or more, got [3]" in capsys.readouterr().err
    from hlevo.studies.jobs import Task, run_tasks

    task = Task("point_000", hlevo.load_experiment(exp), tmp_path / "p")
    with pytest.raises(ConfigError, match="--scheduler: no Dask scheduler answers there"):
        run_tasks([task], scheduler="tcp://127.0.0.1:9", connect_s=0.5)


def test_gaps_within_the_tolerance_are_equal_and_drawn_at_the_floor(tmp_path, request):
    """Three copies of one run: every gap between the surfaces is zero, so every pack size
    is "equal", drawn at the tolerance and said so; a gap above it stays data."""
    import shutil

    from hlevo.problem.quantities import DOMINANCE_TOL
    from hlevo.review import figures as plots
    from hlevo.studies.study import _gap_table, gap_tolerance, summarise

    run = request.getfixturevalue("tiny")  # conftest's run (this module's tiny is a helper)
    for seed in (1, 2, 3):
        shutil.copytree(run.path, tmp_path / f"seed_{seed:02d}")
    study = summarise(tmp_path, run.experiment, [1, 2, 3])
    gap = pd.read_csv(study.path / "attainment_gap.csv")
    assert gap["equal"].all() and (gap["gap"] == 0).all()
    o = run.experiment.objectives
    assert gap_tolerance(run.experiment) == pytest.approx(DOMINANCE_TOL * (o.worst[1] - o.best[1]))
    text = (study.path / "study.md").read_text()
    assert f"the seeds differ at 0 of these {len(gap)} n_parallel;" in text
    assert f"- equal at {len(gap)} (the gap within 1e-06 of the ||a||_2 range" in text
    # another front a hair (1e-12) worse at the smallest pack, and 1 % worse at the largest
    F = run.F
    hair, worse = F.copy(), F.copy()
    hair[np.argmin(F[:, 0]), 1] += 1e-12
    worse[np.argmax(F[:, 0]), 1] *= 0.99  # -accel_norm, minimised: 1 % less ||a||_2
    surfaces = attainment_surfaces([F, hair, worse], o.worst)
    table = _gap_table(run.experiment, [F, hair, worse], surfaces)
    assert table["equal"].iloc[0] and not table["equal"].iloc[-1]
    fig = plots.attainment_figure(run.experiment, {1: run.front},
                                  {k: v[1] for k, v in surfaces.items()}, table)
    low = fig.axes[1]
    floor = table["tolerance_percent"].min()
    assert low.get_ylim()[0] >= 0.4 * floor  # no decades of noise below the tolerance
    for line in low.get_lines():
        assert np.all(np.asarray(line.get_ydata(), float) >= floor * (1 - 1e-9))
    plots.plt.close(fig)
