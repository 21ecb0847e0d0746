"""The comparison of runs (hlevo.review.compare): coverage, the table and the overlay of fronts, the
conclusion that names who dominates whom."""

import re

import numpy as np
import pandas as pd
import pytest
from conftest import small
from test_baseline import with_baseline

from hlevo.cli import main
from hlevo.review.compare import compare_runs, conclusion, coverage
from hlevo.runs.explorer import run_explorer
from hlevo.runs.gradient import run_baseline


def test_coverage():
    A = np.array([[0.0, 1.0], [1.0, 0.0]])
    B = np.array([[0.5, 1.0], [2.0, 2.0], [-1.0, 3.0]])
    assert coverage(A, B) == pytest.approx(2 / 3)
    assert coverage(B, A) == 0.0
    assert coverage(A, A) == 1.0


def test_compare_table_and_overlay(gz, tmp_path, capsys):
    nsga = run_explorer(small(gz, population=30, generations=6), tmp_path / "nsga")
    base = run_baseline(with_baseline(gz, weights=(100.0, 1e5), a_init_m_s2=(0.6,),
                                      nsnp_init=(2000.0,)), tmp_path / "base")
    table = compare_runs([tmp_path / "nsga", tmp_path / "base"], tmp_path / "cmp")
    assert list(table.kind) == ["nsga2", "baseline"]
    assert table.hypervolume[0] == pytest.approx(
        gz.objectives.hypervolume(nsga.F))
    feasible = base.front[base.front.feasible]
    assert table.hypervolume[1] <= gz.objectives.hypervolume(
        feasible[gz.objectives.columns].to_numpy()) + 1e-12
    assert np.all((table["C(this, others)"] >= 0) & (table["C(this, others)"] <= 1))
    assert np.all(table["IGD+"] >= 0) and np.all(table["eps+"] >= 0)
    for name in ("compare.csv", "compare.md", "compare.png", "compare.svg", "compare.html"):
        assert (tmp_path / "cmp" / name).stat().st_size > 0
    assert main(["compare", str(tmp_path / "nsga"), str(tmp_path / "base"), "--out",
                 str(tmp_path / "cmp2")]) == 0
    assert "hypervolume" in capsys.readouterr().out


def test_conclusion_names_who_dominates_whom_and_where():
    table = pd.DataFrame({"run": ["a", "b"], "hypervolume": [0.2, 0.3]})
    fronts = {"a": np.array([[1.0, -1.0], [2.0, -2.0], [3.0, -3.0]]),
              "b": np.array([[1.0, -1.5], [2.0, -2.0], [4.0, -3.5]])}
    text = conclusion(table, fronts, {"a": np.array([10, 20, 30]), "b": np.array([10, 20, 40])})
    assert text.startswith("**b** has the largest hypervolume (0.3; a 0.2).")
    # a's design at Np 10 is dominated by b's, the one at Np 20 equals b's; none of b's is
    # dominated by a's
    assert ("Of a's 3 designs (Np 10..30), 1 (33.3 %) is dominated by b's, at Np 10; "
            "1 equal b's.") in text
    assert "Of b's 3 designs (Np 10..40), 1 equal a's." in text


def test_a_difference_within_the_tolerance_is_equal_not_dominated(gz):
    """A median surface through its seeds' designs, or a front equal to rounding, differs
    by far less than DOMINANCE_TOL of the objectives' range: "equal", never "dominated"."""
    table = pd.DataFrame({"run": ["median", "seed"], "hypervolume": [0.30000001, 0.3]})
    seed = np.array([[6086.0, -19.69], [7160.0, -21.8]])
    median = seed * (1 + 2e-9)  # 2e-7 % better in both objectives
    text = conclusion(table, {"median": median, "seed": seed},
                      {"median": np.array([17, 20]), "seed": np.array([17, 20])}, gz.objectives)
    assert "Of seed's 2 designs (Np 17..20), 2 equal median's within 1e-06" in text
    assert "dominated by median" not in text
    worse = seed + [[0.0, 0.01], [0.0, 0.0]]  # 0.01 m/s^2 less at Np 17: more than the tolerance
    text = conclusion(table, {"median": seed, "seed": worse},
                      {"median": np.array([17, 20]), "seed": np.array([17, 20])}, gz.objectives)
    assert "1 (50 %) is dominated by median's, at Np 17; 1 equal median's" in text


def test_conclusion_says_first_who_reaches_the_smaller_pack(gz):
    """A front that reaches a smaller feasible pack, or flies more at the smallest one, is
    named before anything else, whatever the hypervolumes say."""
    table = pd.DataFrame({"run": ["explorer", "baseline"], "hypervolume": [0.3, 0.2]})
    fronts = {"explorer": np.array([[24.0, -20.0], [30.0, -25.0]]),
              "baseline": np.array([[23.0, -18.0], [30.0, -24.0]])}
    n_parallel = {"explorer": np.array([24, 30]), "baseline": np.array([23, 30])}
    text = conclusion(table, fronts, n_parallel, gz.objectives)
    assert text.startswith("**The smallest feasible pack, Np 23, is reached by baseline only; "
                           "explorer stops at Np 24.**\n\n**explorer** has the largest")
    fronts["explorer"][0, 0], n_parallel["explorer"][0] = 23.0, 23
    text = conclusion(table, fronts, n_parallel, gz.objectives)
    assert text.startswith("Every front reaches the same smallest feasible pack, Np 23.\n\n"
                           "At Np 23, explorer flies the most accel_norm, 20; "
                           "baseline 18 (90.00 %).")


def test_compare_of_two_tiny_runs_states_its_conclusion(tiny, gz, tmp_path, capsys):
    other = run_explorer(small(gz, population=24, generations=3, seed=5), tmp_path / "short")
    out = tmp_path / "cmp"
    assert main(["compare", str(tiny.path), str(other.path), "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    table = pd.read_csv(out / "compare.csv")
    best = table.loc[table.hypervolume.idxmax(), "run"]
    assert f"**{best}** has the largest hypervolume" in printed
    assert "## Conclusion" in (out / "compare.md").read_text()
    assert re.search(r"C\(row, column\)", printed)
    assert (out / "compare.png").stat().st_size > 10_000
