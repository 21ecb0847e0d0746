"""Config loading fails loudly: one line naming the file, the key and what is allowed."""

import copy
from pathlib import Path

import pytest
import yaml

import hlevo
from hlevo import ConfigError

ROOT = Path(__file__).resolve().parents[1]


def part(name):
    paths = {"route": "routes/geneva_zurich_226km.yaml", "capsule": "capsules/paper_capsule.yaml",
             "cell": "cells/kokam_slpb11543140h5.yaml",
             "propulsion": "propulsion/paper_lim_vsi.yaml"}
    return yaml.safe_load((ROOT / "problems" / paths[name]).read_text())


def base():
    exp = yaml.safe_load((ROOT / "experiments" / "geneva_zurich.yaml").read_text())
    for key in ("route", "capsule", "cell", "propulsion"):
        exp[key] = part(key)  # inline, so one temporary file holds everything
    return exp


def load(tmp_path, data):
    path = tmp_path / "exp.yaml"
    path.write_text(yaml.safe_dump(data))
    return hlevo.load_experiment(path)


def error(tmp_path, edit):
    data = copy.deepcopy(base())
    edit(data)
    with pytest.raises(ConfigError) as info:
        load(tmp_path, data)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(str(tmp_path / "exp.yaml"))
    return message


def test_inline_and_file_parts_give_the_same_experiment(tmp_path, gz):
    exp = load(tmp_path, base())
    assert exp.route == gz.route and exp.cell == gz.cell and exp.capsule == gz.capsule


def test_unknown_key_names_the_closest_and_the_allowed(tmp_path):
    msg = error(tmp_path, lambda d: d["pack"].update(n_paralel_max=3))
    assert "pack.n_paralel_max: unknown key (did you mean 'n_parallel_max'?)" in msg
    assert "allowed: v_pack_target_V, n_series, n_parallel_min, n_parallel_max" in msg


def test_all_missing_keys_in_one_message(tmp_path):
    def edit(d):
        del d["cell"]["capacity_Ah"], d["cell"]["mass_kg"]
    assert "cell: missing keys: capacity_Ah, mass_kg" in error(tmp_path, edit)


@pytest.mark.parametrize("edit,expected", [
    (lambda d: d["route"]["zones"][1].update(end_km=4),
     "route.zones[1].end_km: zone ends must increase"),
    (lambda d: d["route"]["zones"][0].update(end_km=5.05), "not a multiple of dx_m = 100.0 m"),
    (lambda d: d["route"].update(length_km=226.05), "not a whole number of 100.0 m steps"),
    (lambda d: d["route"]["zones"][0].update(a_min_g=0.95),
     "a_min = 0.95 g exceeds a_max_g = 0.9 g"),
    (lambda d: d["route"]["zones"][3].update(braking=False, a_min_g=0, a_max_g=0.001),
     "route.zones[3].braking: braking zone missing"),
    (lambda d: d["route"]["zones"][3].pop("braking"), "(or braking: true for the braking zone)"),
    (lambda d: d["route"]["zones"].insert(1, {"name": "B", "end_km": 10, "braking": True}),
     "route.zones[1].braking: exactly one braking zone, the last"),
    (lambda d: d["route"]["zones"][2].pop("a_max_g"), "zones[2].a_max_g: missing"),
    (lambda d: d["cell"].update(soc_min_percent=100), "SoC_min = 100.0 % must be below"),
    (lambda d: d["cell"].update(capacity_Ah=0), "cell.capacity_Ah: 0 is outside the allowed range"),
    (lambda d: d["capsule"].update(mechanics_mass_kg=-6000), "capsule.mechanics_mass_kg: -6000"),
    (lambda d: d["route"].update(t_max_min=10), "T_max = 10 min is unreachable even at v_max"),
    (lambda d: d["pack"].update(n_parallel_min=50, n_parallel_max=40), "the Np bounds are empty"),
    (lambda d: d["route"]["zones"][0].update(a_max_g=8.83), "accelerations are in g, not m/s^2"),
    (lambda d: d["cell"].update(r_cell_ohm=4.4), "give ohm, not milliohm"),
    (lambda d: d["cell"].update(soc_max_percent=1.0, soc_min_percent=0.1), "looks like a fraction"),
    (lambda d: d["cell"].update(ocv_V=[3.0, 4.0]), "needs as many values as ocv_soc_percent"),
    (lambda d: d["route"].update(dx_m="100 m"),
     "route.dx_m: expected a finite number, got '100 m'"),
    (lambda d: d["pack"].update(n_parallel_max=10.5), "expected a whole number"),
    (lambda d: d["search"]["knots"].update(M4=3), "search.knots.M4: not a propelled zone"),
    (lambda d: d.update(route=3), "route: expected a path to a route file or a mapping"),
    (lambda d: d["search"].update(objectives=["n_cells", "-accel"]),
     "search.objectives[1]: unknown objective '-accel'; allowed: n_cells, accel_norm"),
    (lambda d: d["search"].update(objectives=["n_cells"]), "give two or three objectives"),
    (lambda d: d["search"].update(population_size=2), "search.population_size: 2 is outside"),
    (lambda d: d["route"].update(time_limit="average"), "route.time_limit: 'average' is not a "
     "time that t_max_min can bound; allowed: t_avg (the paper's average travel time"),
    (lambda d: d["route"].update(time_limit="trip", t_max_min=12.2),
     "T_max = 12.2 min is unreachable even at v_max with a_max in every zone (fastest trip time"),
    (lambda d: d["propulsion"].update(max_traction_power_MW=6250), "propulsion."
     "max_traction_power_MW: 6250 is outside the allowed range (0, 500] (give MW, not kW)"),
    (lambda d: d["propulsion"].update(max_thrust_kN=120000), "(give kN, not N)"),
    (lambda d: d["propulsion"].update(max_thrust_kN=0), "max_thrust_kN: 0 is outside"),
    (lambda d: d["propulsion"].update(max_traction_power_MW="6.25 MW"), "expected a finite number"),
    (lambda d: d["cell"].update(v_cutoff_V=3.5), "cell.v_cutoff_V: 3.5 V is not below the OCV at "
     "SoC_min (3.459 V)"),
    (lambda d: d["cell"].update(v_cutoff_V=2700), "cell.v_cutoff_V: 2700 is outside"),
])
def test_impossible_input_is_rejected_with_the_reason(tmp_path, edit, expected):
    assert expected in error(tmp_path, edit)


def test_error_in_a_referenced_file_names_that_file(tmp_path):
    route = part("route")
    route["zones"][0]["a_max_g"] = 0.01
    route["zones"][0]["a_min_g"] = 0.02
    (tmp_path / "route.yaml").write_text(yaml.safe_dump(route))
    data = base()
    data["route"] = "route.yaml"
    with pytest.raises(ConfigError, match=r"route\.yaml: zones\[0\]\.a_min_g: a_min"):
        load(tmp_path, data)


def test_missing_file_and_bad_yaml(tmp_path):
    with pytest.raises(ConfigError, match="nope.yaml: file not found"):
        hlevo.load_experiment(tmp_path / "nope.yaml")
    moved = tmp_path / "moved.yaml"  # an experiment copied away from its problem files
    moved.write_text((ROOT / "experiments" / "geneva_zurich.yaml").read_text())
    with pytest.raises(ConfigError) as info:
        hlevo.load_experiment(moved)
    looked = (tmp_path / "../problems/routes/geneva_zurich_226km.yaml").resolve()
    assert str(info.value) == (f"{moved}: route: ../problems/routes/geneva_zurich_226km.yaml: "
                               f"file not found (looked for {looked}: a path is relative to the "
                               "experiment file's folder)")
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: [unclosed\n")
    with pytest.raises(ConfigError, match="bad.yaml: line 2: not valid YAML"):
        hlevo.load_experiment(bad)


def test_baseline_settings(tmp_path):
    data = base()
    data["baseline"] = {"weights": ["1e2", 1e5], "profile": "spline"}  # PyYAML: '1e2' is a str
    exp = load(tmp_path, data)
    assert exp.baseline.weights == (100.0, 1e5) and exp.baseline.profile == "spline"
    data["baseline"] = {"profile": "knots"}
    with pytest.raises(ConfigError, match="baseline.profile: 'knots' is not a profile"):
        load(tmp_path, data)
    data["baseline"] = {"weights": [0, 1]}
    with pytest.raises(ConfigError, match="baseline.weights: values must be positive"):
        load(tmp_path, data)


def test_ratings_are_optional_and_in_si_inside(tmp_path):
    data = base()
    assert load(tmp_path, data).propulsion.max_traction_power_W is None
    data["propulsion"].update(max_traction_power_MW=6.25, max_thrust_kN=120)
    data["route"]["time_limit"] = "trip"
    exp = load(tmp_path, data)
    assert exp.propulsion.max_traction_power_W == 6.25e6 and exp.propulsion.max_thrust_N == 120e3
    assert exp.route.t_max_label == "T_max 20 min on trip time"


def test_every_shipped_experiment_loads():
    from hlevo.studies.sweep import load_sweep

    for path in sorted((ROOT / "experiments").glob("*.yaml")):
        if "factors" in yaml.safe_load(path.read_text()):
            load_sweep(path)
        else:
            hlevo.load_experiment(path)


@pytest.mark.parametrize("edit,expected", [
    # a cell mass in g (70 for 70 g): 0.26 Wh/kg, where cells store 10..500
    (lambda d: d["cell"].update(mass_kg=70), "cell.mass_kg: 5 Ah x 3.71 V (mean OCV) in 70 kg "
     "is 0.265 Wh/kg, outside the plausible 10..500 Wh/kg; give mass_kg in kg (not g) and "
     "capacity_Ah in Ah (not mAh)"),
    (lambda d: d["cell"].update(capacity_Ah=5000), "cell.capacity_Ah: 5000 Ah is implausible "
     "for one cell (at most 2000 Ah); give Ah, not mAh"),
    # a capacity in mAh that passes the capacity bound is caught by the specific energy
    (lambda d: d["cell"].update(capacity_Ah=1500, i_max_A=150), "cell.mass_kg: 1500 Ah"),
    (lambda d: d["cell"].update(i_max_A=30_000), "cell.i_max_A: 30000 A is 6e+03 C for a 5 Ah "
     "cell, above a plausible 200 C; give A, not mA"),
    (lambda d: d["cell"].update(i_charge_max_A=5000), "cell.i_charge_max_A: 5000 A is 1e+03 C"),
    (lambda d: d["capsule"].update(mechanics_mass_kg=6), "capsule.mechanics_mass_kg: 6 kg is "
     "implausibly light (below 100 kg); give kg, not t"),
    (lambda d: d["capsule"].update(mass_per_passenger_kg=0.08), "capsule.mass_per_passenger_kg: "
     "0.08 kg is implausibly light"),
    (lambda d: d["capsule"].update(charging_efficiency=89.4), "give a fraction, not percent"),
    (lambda d: d["propulsion"].update(efficiency=95), "give a fraction, not percent"),
    (lambda d: d["propulsion"].update(k_motor_kg_per_kW=0.000091), "propulsion.k_motor_kg_per_kW: "
     "9.1e-05 kg/kW is 10,989 kW/kg, implausibly light (below 0.01 kg/kW); "
     "give kg per kW, not per W"),
    (lambda d: d["propulsion"].update(k_inverter_kg_per_kW=75), None),  # heavy, but a machine
])
def test_unit_slips_are_one_line_errors_naming_the_key(tmp_path, edit, expected):
    if expected is None:
        data = copy.deepcopy(base())
        edit(data)
        load(tmp_path, data)  # plausible: accepted
    else:
        assert expected in error(tmp_path, edit)


def test_plausible_extremes_are_accepted(tmp_path):
    data = copy.deepcopy(base())
    # a 300 Wh/kg cell of 1000 Ah, a light passenger, a motor mass left out
    data["cell"].update(capacity_Ah=1000, i_max_A=1000, i_charge_max_A=500, mass_kg=12.4,
                        r_cell_ohm=0.0001)
    data["capsule"].update(mass_per_passenger_kg=20)
    data["propulsion"].update(k_motor_kg_per_kW=0)
    exp = load(tmp_path, data)
    assert exp.cell.capacity_Ah == 1000 and exp.propulsion.k_motor_kg_per_kW == 0


def test_overrides_replace_values_before_validation(gz):
    exp = hlevo.load_experiment(gz.source, {"search.generations": 7, "route.t_max_min": 25,
                                            "route.zones.0.a_max_g": 0.5})
    assert (exp.search.generations, exp.route.t_max_min, exp.route.zones[0].a_max_g) == (7, 25, 0.5)
    assert exp.cell == gz.cell and exp.search.seed == gz.search.seed
    assert exp.overrides == (("search.generations", 7), ("route.t_max_min", 25),
                             ("route.zones.0.a_max_g", 0.5))


@pytest.mark.parametrize("overrides,expected", [
    ({"pack.n_paralel_max": 3}, "with --set: pack.n_paralel_max: unknown key (did you mean "
     "'n_parallel_max'?)"),
    ({"serch.generations": 3}, "with --set: serch: unknown key (did you mean 'search'?)"),
    ({"search.generations": "many"}, "with --set: search.generations: expected a whole number"),
    ({"cell.mass_kg": 70}, "with --set: cell.mass_kg: 5 Ah x 3.71 V"),
    ({"route.zones.0.a_max_g": 9}, "with --set: route.zones[0].a_max_g: 9 is outside"),
    ({"route.zones.9.a_max_g": 0.1}, "--set: route.zones.9: no item 9 in a list of 4"),
    ({"name.first": 1}, "--set: name: holds 'geneva_zurich', not keys to set"),
    ({"pack.v_pack_target_V": 1.5}, "with --set: pack.v_pack_target_V: 1.5 V is below one "
     "cell's v_max_V (4.2 V): give the pack's voltage in V"),
])
def test_a_wrong_override_is_a_one_line_error_naming_its_key(gz, overrides, expected):
    with pytest.raises(ConfigError) as info:
        hlevo.load_experiment(gz.source, overrides)
    assert expected in str(info.value) and "\n" not in str(info.value)


def test_a_cell_without_an_ocv_curve_is_told_it_is_required_and_what_to_do(gz):
    with pytest.raises(ConfigError) as info:
        hlevo.load_experiment(gz.source, {"cell.ocv_soc_percent": [], "cell.ocv_V": []})
    message = str(info.value)
    assert "open-circuit-voltage curve is required" in message
    assert "proxy" in message and "ocv_proxy: true" in message and "\n" not in message


def test_an_ocv_top_that_is_not_v_max_is_a_warning_naming_both_ns(gz):
    assert gz.warnings == ()  # the Kokam curve ends at v_max_V
    samsung = hlevo.load_experiment(ROOT / "experiments" / "geneva_zurich_samsung.yaml")
    (line,) = samsung.warnings
    assert "4.181 V" in line and "359 cells in series (358 with 4.2 V)" in line
    assert samsung.n_series == 359
    fixed = hlevo.load_experiment(samsung.source, {"pack.n_series": 358})
    assert fixed.warnings == () and fixed.n_series == 358


@pytest.mark.parametrize("changes,expected", [
    ({"thermal": {"t_start_C": 25, "t_coolant_C": 25}, "cell.t_max_C": None},
     "thermal: the cell temperature needs the cell's t_max_C"),
    ({"thermal": {"t_start_C": 70, "t_coolant_C": 25}}, "thermal.t_start_C: 70 degC is not below"),
    ({"thermal": {"t_start_C": 300, "t_coolant_C": 25}}, "thermal.t_start_C: 300 is outside"),
    ({"ageing": {"capacity_fraction": 80, "resistance_factor": 1.5}},
     "ageing.capacity_fraction: 80 is outside the allowed range (0, 1] (give a fraction"),
    ({"ageing": {"capacity_fraction": 0.8, "resistance_factor": 0.5}},
     "ageing.resistance_factor: 0.5: an aged cell's resistance does not fall"),
    ({"margins": {"soc_reserve_percent": 95}}, "margins.soc_reserve_percent: SoC_min + reserve"),
    ({"margins": {"i_max_fraction": 90}}, "margins.i_max_fraction: 90 is outside"),
])
def test_service_sections_are_checked_in_one_line(gz, changes, expected):
    with pytest.raises(ConfigError) as info:
        hlevo.load_experiment(gz.source, changes)
    assert expected in str(info.value) and "\n" not in str(info.value)
