"""Sweeps: a grid of scaled experiments, one run each, the chosen design across the grid."""

import re

import pytest
import yaml
from conftest import ROOT

from hlevo import ConfigError, load_run
from hlevo.cli import main
from hlevo.studies.sweep import grid, load_sweep, run_sweep


def sweep_file(tmp_path, **overrides):
    data = yaml.safe_load((ROOT / "experiments" / "sensitivity.yaml").read_text())
    data["base"] = str(ROOT / "experiments" / "geneva_zurich.yaml")
    data["factors"]["k1+k2"]["values"] = [1.0, 2.0]
    data["factors"]["m0"]["values"] = [1.0, 1.25]
    data["search"] = {"population_size": 40, "generations": 8, "edge_packs": 0}
    data.update(overrides)
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_grid_scales_the_named_numbers(tmp_path, gz):
    sweep, base = load_sweep(sweep_file(tmp_path))
    points = grid(sweep, base)
    assert [values for values, _ in points] == [
        {"k1+k2": 1.0, "m0": 1.0}, {"k1+k2": 1.0, "m0": 1.25},
        {"k1+k2": 2.0, "m0": 1.0}, {"k1+k2": 2.0, "m0": 1.25}]
    exp = points[3][1]
    assert exp.propulsion.k_kg_per_W == pytest.approx(2 * gz.propulsion.k_kg_per_W)
    assert exp.capsule.passive_mass_kg == pytest.approx(1.25 * gz.capsule.passive_mass_kg)
    assert exp.search.population_size == 40 and exp.route == gz.route


def test_sweep_runs_every_point_and_keeps_finished_ones(tmp_path, capsys):
    path = sweep_file(tmp_path)
    table = run_sweep(path, tmp_path / "out", jobs=2)
    assert len(table) == 4 and set(table.pick) == {"O1"}
    for _, row in table.iterrows():  # each row is its point's O1-minimising design
        front = load_run(tmp_path / "out" / row.run).front
        assert row.O1_MW_per_min == front.O1_MW_per_min.min()
        assert row.mass_kg == front.loc[front.O1_MW_per_min.idxmin(), "mass_kg"]
    for name in ("summary.csv", "summary.md", "sweep_cells.png", "sweep_travel_time.svg"):
        assert (tmp_path / "out" / name).exists()
    stamp = (tmp_path / "out" / "point_000" / "run.json").stat().st_mtime_ns
    assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    assert (tmp_path / "out" / "point_000" / "run.json").stat().st_mtime_ns == stamp
    assert "T_avg_min" in capsys.readouterr().out


@pytest.mark.parametrize("overrides,expected", [
    ({"factors": {"x": {"keys": ["capsule.nope"], "values": [1.0]}}}, "is not a number"),
    ({"factors": {"x": {"keys": ["capsule.mechanics_mass_kg"], "values": [0.0]}}}, "positive"),
    ({"search": {"popsize": 3}}, "search.popsize: unknown key (did you mean 'pop"),
    ({"search": {"generations": -3}}, "search.generations: -3 is outside"),
    ({"factorz": {}}, "unknown key (did you mean 'factors'?)"),
])
def test_sweep_file_errors(tmp_path, overrides, expected):
    with pytest.raises(ConfigError, match=re.escape(expected)):
        load_sweep(sweep_file(tmp_path, **overrides))


def test_a_sweep_value_out_of_range_is_a_one_line_error_naming_the_factor(tmp_path):
    """Sweeps change an experiment the validated way --set does: a scale factor that takes
    a number out of its range is caught before any point runs."""
    path = sweep_file(tmp_path, factors={"eta": {"keys": ["propulsion.efficiency"],
                                                 "values": [1.0, 1.2]}})
    with pytest.raises(ConfigError) as info:
        load_sweep(path)
    message = str(info.value)
    assert message.startswith(f"{path}: factors.eta: value 1.2: propulsion.efficiency: ")
    assert "outside" in message and "\n" not in message
