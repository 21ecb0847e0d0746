"""The reproduction report: the paper's numbers beside hlevo's, from the runs it makes."""

import dataclasses
import re
from pathlib import Path

import pandas as pd
import pytest
from test_baseline import with_baseline
from test_explore import small

from hlevo import load_run
from hlevo.search.dominance import weighted_sum_picks
from hlevo.studies.reproduce import (
    PAPER,
    PAPER_FILE,
    PAPER_SOLVES,
    ROWS,
    Row,
    _difference,
    _fmt,
    corner,
    load_paper,
    paper_values,
    reproduce,
)


def test_weighted_sum_picks_minimise_the_weighted_sum_over_the_front():
    front = pd.DataFrame({"n_cells": [100, 200, 300, 400], "accel_norm": [1.0, 2.0, 2.5, 2.6],
                          "feasible": [True, True, True, False]})
    picks = weighted_sum_picks(front, [1.0, 100.0, 300.0, 1e6])
    assert picks.w.tolist() == [1.0, 100.0, 300.0, 1e6]
    # w = 100: 0, 0, 50: the tie goes to the smaller pack; w = 300: -200, -400, -450
    assert picks.front_row.tolist() == [0, 0, 2, 2]  # the infeasible row 3 is never chosen
    assert picks.n_cells.tolist() == [100, 100, 300, 300]


def test_every_route_has_the_papers_numbers(experiments):
    for exp in experiments.values():
        paper = paper_values(exp)
        assert {"largest_pack", "O1_w100", "O2_w100", "energy_w100", "wall_time"} <= set(paper)
    assert set(PAPER) == {226, 500, 1000}
    exp = experiments["geneva_zurich"]
    other = dataclasses.replace(exp, route=dataclasses.replace(exp.route, length_km=300.0))
    with pytest.raises(ValueError, match="reports routes of 226, 500, 1000 km, not 300"):
        paper_values(other)


def test_the_papers_numbers_come_from_their_sourced_file():
    assert load_paper() == (PAPER, PAPER_SOLVES)
    # the paper's numbers as its text gives them (and README.md and docs/results.md quote them)
    assert [PAPER[km]["largest_pack"] for km in (226, 500, 1000)] == [16468, 21122, 31862]
    assert [PAPER[km]["peak_power_largest"] for km in (226, 500, 1000)] == [6.25, 5.5, 5.5]
    assert PAPER[500]["peak_power"] == PAPER[1000]["peak_power"] == (2.0, 5.5)  # "2 to 5.5 MW"
    assert "peak_power" not in PAPER[226]
    assert PAPER[226]["O1_w100"] == 0.101 and PAPER[226]["cells_w100"] is None
    assert (PAPER[226]["sens_t_avg"], PAPER[226]["sens_cells"]) == (-1.0, 10.0)  # III-F
    for km in PAPER:
        assert PAPER[km]["energy"] == (10, 50)  # the abstract's, over all routes
        assert PAPER[km]["seconds_per_solve"] == (35, 37)
    assert PAPER_SOLVES == 9 * 11 * 11  # Algorithm 1: 9 weights x 11 a_init x 11 NsNp_init
    text = PAPER_FILE.read_text(encoding="utf-8")
    values = [line for line in text.splitlines() if re.match(r"\s+\w+: [^#\s]", line)]
    assert len(values) == sum(map(len, PAPER.values())) + 3  # and Algorithm 1's three
    for line in values:  # every value says where in the paper it is from
        assert re.search(r"#.*(III|abstract|Algorithm 1)", line), line
    with pytest.raises(ValueError, match="routes.500.t_avg: expected a number, null or a range "
                       r"\[low, high\] with low <= high, got \[40, 31\]"):
        load_paper(text.replace("t_avg: [31, 40]", "t_avg: [40, 31]"))
    with pytest.raises(ValueError, match="routes.226: unknown keys largest_pak"):
        load_paper(text.replace("largest_pack: 16468", "largest_pak: 16468"))


def test_the_papers_file_ships_with_the_package():
    tomllib = pytest.importorskip("tomllib")  # Python 3.11 on
    pyproject = tomllib.loads((Path(__file__).parents[1] / "pyproject.toml").read_text())
    globs = pyproject["tool"]["setuptools"]["package-data"]["hlevo.studies"]
    package = Path(__file__).parents[1] / "hlevo" / "studies"
    assert any(Path(str(PAPER_FILE)) in package.glob(g) for g in globs)


def test_the_sensitivity_corner_scales_k_and_m0(gz):
    moved = corner(gz)
    assert moved.propulsion.k_kg_per_W == pytest.approx(2 * gz.propulsion.k_kg_per_W)
    assert moved.capsule.passive_mass_kg == pytest.approx(1.25 * gz.capsule.passive_mass_kg)
    assert moved.cell == gz.cell and moved.route == gz.route


@pytest.fixture(scope="module")
def reproduced(gz, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("reproduce")
    exp = dataclasses.replace(small(gz, population=40, generations=15),
                              output=str(tmp / "{name}"))
    exp = with_baseline(exp, weights=(1.0, 100.0, 1e8), a_init_m_s2=(0.6,), nsnp_init=(2000.0,),
                        output=str(tmp / "{name}_baseline"))
    lines = []
    (tmp / "page.md").write_text(f"# Results\n\nprose before\n\n<!-- reproduce:{exp.name} -->\n"
                                 f"old table\n<!-- /reproduce:{exp.name} -->\n\nprose after\n")
    table = reproduce(exp, tmp / "rep", figures=tmp / "fig", say=lines.append,
                      docs=tmp / "page.md")
    return exp, tmp, table, lines


def test_the_table_has_hlevos_value_beside_every_paper_number(reproduced):
    exp, tmp, table, _ = reproduced
    paper = paper_values(exp)
    assert table.quantity.tolist() == [row.label for row in ROWS]
    for row, (_, line) in zip(ROWS, table.iterrows()):
        if paper.get(row.key) is not None:
            assert line.paper != "—" and line["weighted sum"] != "—", row.key
            if row.key not in ("seconds_per_solve", "solves", "wall_time"):
                assert line["NSGA-II, same w"] != "—", row.key
    line = table.set_index("quantity").loc["largest pack (w = 1e7-1e8)"]
    assert line.paper == "16,468" and line["weighted sum"] == "42,960"  # the Np bound, 120
    assert line["Δ weighted sum"] == f"{100 * (42960 / 16468 - 1):+.0f} %"
    for name in ("reproduction.md", "reproduction.csv", "compare.png", "by_w.png", "by_w.svg"):
        assert (tmp / "rep" / name).exists()
    assert (tmp / "fig" / f"{exp.name}_reproduction_by_w.png").exists()


def test_table_values_come_from_the_runs(reproduced):
    exp, tmp, _, _ = reproduced
    raw = pd.read_csv(tmp / "rep" / "reproduction.csv").set_index(["quantity", "source"])
    ws = load_run(tmp / f"{exp.name}_baseline").front.set_index("w")
    front = load_run(tmp / exp.name).front
    assert raw.loc[("largest_pack", "weighted sum"), "high"] == ws.loc[1e8, "n_cells"]
    assert raw.loc[("O1_w100", "weighted sum"), "low"] == pytest.approx(
        ws.loc[100, "O1_MW_per_min"])
    # the explorer's w = 100 design: the front's minimiser of Ns Np - 100 ||a||, by brute force
    ok = front[front.feasible]
    best = ok.loc[(ok.n_cells - 100 * ok.accel_norm).idxmin()]
    assert raw.loc[("energy_w100", "NSGA-II, same w"), "low"] == pytest.approx(
        best.energy_Wh_per_pax_km)
    assert raw.loc[("O1_w100", "NSGA-II front"), "low"] == pytest.approx(ok.O1_MW_per_min.min())
    lo, hi = raw.loc[("t_avg", "NSGA-II front"), ["low", "high"]]
    assert (lo, hi) == pytest.approx((ok.travel_time_avg_s.min() / 60,
                                      ok.travel_time_avg_s.max() / 60))
    # the heavier capsule of the corner needs a larger pack to meet the same time limit
    assert raw.loc[("sens_cells", "weighted sum"), "low"] > 0


def test_a_second_reproduction_reuses_every_finished_run(reproduced):
    exp, tmp, table, lines = reproduced
    folders = [tmp / exp.name, tmp / f"{exp.name}_baseline", tmp / "rep" / "corner",
               tmp / "rep" / "corner_baseline"]
    stamps = [(f / "run.json").stat().st_mtime_ns for f in folders]
    again = []
    assert reproduce(exp, tmp / "rep", say=again.append).equals(table)
    assert [(f / "run.json").stat().st_mtime_ns for f in folders] == stamps
    assert len(again) == 4 and all("reusing" in line for line in again)
    assert not any("reusing" in line for line in lines)


def test_the_docs_page_gets_the_tables_between_its_markers_and_keeps_its_prose(reproduced):
    exp, tmp, table, _ = reproduced
    page = (tmp / "page.md").read_text()
    assert page.startswith("# Results\n\nprose before\n\n") and page.endswith("\n\nprose after\n")
    assert "old table" not in page
    block = page.split(f"<!-- reproduce:{exp.name} -->")[1].split("<!-- /reproduce")[0]
    assert table.to_markdown(index=False) in block
    assert f"](fig/{exp.name}_reproduction_by_w.png)" in block  # relative to the page
    assert "| run " in block and "hypervolume" in block  # the fronts compared


def test_differences_are_stated_per_end_of_a_range():
    rel, delta = Row("x", "x", "min", "{:.1f}"), Row("x", "x", "%", "{:+.1f}", "abs")
    assert _difference(rel, (10.0, 20.0), (11.0, 19.0)) == "+10 % / -5 %"
    assert _difference(rel, (10.0, 20.0), (11.0, 22.0)) == "+10 %"  # both ends alike: once
    assert _difference(rel, 10.0, (5.0, 15.0)) == "-50 % / +50 %"
    assert _difference(delta, 10.0, 17.5) == "+7.50 points"
    ratio = Row("x", "x", "s", diff="ratio")
    assert _difference(ratio, (35.0, 37.0), 3.7) == "9.5x less / 10.0x less"
    assert _difference(Row("x", "x", "", diff=None), 1.0, 2.0) == ""
    assert _difference(rel, None, 2.0) == "" and _difference(rel, 2.0, None) == ""
    assert _fmt(rel, (1.0, 2.0)) == "1.0 – 2.0" and _fmt(rel, None) == "—"


def test_cli_checks_the_figures_folder_before_any_run(tmp_path, capsys):
    from conftest import EXPERIMENTS

    from hlevo.cli import main

    in_the_way = tmp_path / "figures"
    in_the_way.write_text("")
    assert main(["reproduce", str(EXPERIMENTS["geneva_zurich"]), "--out", str(tmp_path / "rep"),
                 "--figures", str(in_the_way)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--figures: is a file, not a folder" in err
    assert list((tmp_path / "rep").iterdir()) == []  # nothing was run
    page = tmp_path / "page.md"
    page.write_text("# Results without markers\n")
    assert main(["reproduce", str(EXPERIMENTS["geneva_zurich"]), "--out", str(tmp_path / "rep"),
                 "--docs", str(page)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "needs one block '<!-- reproduce:geneva_zurich -->'" in err
    assert list((tmp_path / "rep").iterdir()) == []
