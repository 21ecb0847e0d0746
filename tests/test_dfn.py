"""``hlevo verify``: a design's trip flown by PyBaMM's DFN (docs/methods.md, A physics-based
check), in PyBaMM's own environment (.venv-dfn), against an independent DFN run of the same
exported trip (benchmarks/dfn_independent.py), and its errors."""

import json
import re
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from conftest import small

import hlevo
from hlevo.cli import main
from hlevo.problem.config import changed
from hlevo.references.dfn import COLUMNS
from hlevo.runs.explorer import run_explorer

ROOT = Path(__file__).resolve().parents[1]
PYBAMM_PYTHON = ROOT / ".venv-dfn" / "bin" / "python"
needs_pybamm = pytest.mark.skipif(not PYBAMM_PYTHON.exists(), reason=(
    "no .venv-dfn: make it as the README's test command does (python3 -m venv .venv-dfn && "
    ".venv-dfn/bin/pip install pybamm==25.12.2)"))


@pytest.fixture(scope="module")
def kokam_run(gz, tmp_path_factory):
    """A small run of the default Geneva-Zurich experiment (the Kokam cell, Ecker2015 its
    set, a proxy) with a cut-off of 3.3 V, which the DFN reaches within the first
    acceleration however the small search's O1 flies (the DFN sags hundreds of mV below
    hlevo's one resistance at 30C), its O1 exported."""
    path = tmp_path_factory.mktemp("dfn") / "run"
    run_explorer(small(changed(gz, {"cell.v_cutoff_V": 3.3}), population=24, generations=6),
                 path)
    assert main(["export", str(path), "--design", "O1"]) == 0
    return hlevo.load_run(path)


@needs_pybamm
def test_verify_gives_the_independent_dfn_cut_off(kokam_run, capsys):
    run = kokam_run
    assert main(["verify", str(run.path), "--design", "O1"]) == 0
    out = capsys.readouterr().out
    table = pd.read_csv(run.path / "verify_O1.csv")
    assert tuple(table.columns) == COLUMNS
    summary = json.loads((run.path / "verify_O1.json").read_text())
    assert summary["parameter_set"] == "Ecker2015" and summary["proxy"]
    assert "a proxy" in out and "reaches the cut-off at" in out
    cut = summary["current"]["cutoff_time_s"]
    assert cut is not None and 0 < cut < summary["trip_s"]
    # the table ends where the DFN did, on hlevo's step ends, its voltage above the cut-off
    assert table.time_s.iloc[-1] <= cut and (table.v_dfn_V >= 3.3 - 1e-9).all()
    # an independent run of the exported trip: another way of driving PyBaMM, the same
    # cut-off time within 1 s
    cell = run.experiment.cell
    done = subprocess.run([str(PYBAMM_PYTHON), str(ROOT / "benchmarks/dfn_independent.py"),
                           str(run.path / "profile_O1.csv"), "--set", "Ecker2015",
                           "--capacity-ah", str(cell.capacity_Ah), "--cutoff-v",
                           str(cell.v_cutoff_V)], capture_output=True, text=True, check=True)
    independent = float(re.search(r"reaches the cut-off at ([\d.]+) s", done.stdout).group(1))
    assert abs(cut - independent) < 1.0
    # the power-driven run asks the same power: it reaches the cut-off too, and no later
    # than the current-driven one (a sagging voltage draws more current for the power)
    power = summary["power"]["cutoff_time_s"]
    assert power is not None and power <= cut + 1e-6


def test_verify_needs_a_parameter_set_and_pybamm(tmp_path, gz, kokam_run, capsys):
    exp = changed(gz, {"cell.pybamm_parameter_set": None})
    path = tmp_path / "run"
    run_explorer(small(exp, population=8, generations=1), path)
    assert main(["verify", str(path), "--design", "O1"]) == 2
    err = capsys.readouterr().err
    assert "cell.pybamm_parameter_set" in err and "names no PyBaMM parameter set" in err
    assert err.count("\n") == 1
    proc = subprocess.run([sys.executable, "-m", "hlevo.cli", "verify", str(kokam_run.path),
                           "--design", "O1", "--python", str(tmp_path / "nowhere")],
                          capture_output=True, text=True)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert "no PyBaMM environment" in proc.stderr and ".venv-dfn" in proc.stderr


def test_a_set_pybamm_does_not_have_names_the_key(gz):
    with pytest.raises(hlevo.ConfigError) as err:
        changed(gz, {"cell.pybamm_parameter_set": "Ecker2016"})
    assert err.value.key == "cell.pybamm_parameter_set" and "Ecker2015" in str(err.value)


def test_a_check_of_another_design_is_not_shown(kokam_run, tmp_path):
    # a verify_O1.json left in the folder by an earlier run (another design at O1) is not
    # this run's check: the caveats ask for one
    import shutil

    from hlevo.review.report import caveat_lines, dfn_checks

    path = tmp_path / "copy"
    shutil.copytree(kokam_run.path, path)
    front = kokam_run.front.loc[kokam_run.row("O1")]
    check = {"design": "O1", "row": int(kokam_run.row("O1")),
             "n_parallel": int(front["n_parallel"]) + 1, "accel_norm": float(front["accel_norm"])}
    (path / "verify_O1.json").write_text(json.dumps(check))
    run = hlevo.load_run(path)
    assert dfn_checks(run) == {}
    assert any("hlevo verify RUN --design O1" in line for line in caveat_lines(run))
