"""The HTML pages (hlevo.review.html): report.html of a run folder, self-contained, with the data of
every front design, and what a person sees of it in a real headless Chromium."""

import dataclasses
import json
import re
import shutil
import time

import numpy as np
import pytest
from browser import available, chromium, click_point, front_points, open_page, severe_console

from hlevo.review.compare import compare_runs
from hlevo.review.html import energy_breakdown, profile_rows, report_page, rounded, yaml_sources
from hlevo.review.report import binding_along_front, front_designs, pick_table, review_designs

MAX_BYTES = 10 * 2**20


def _data(text: str) -> dict:
    match = re.search(r'<script type="application/json" id="hlevo-data">(.*?)</script>', text,
                      re.S)
    return json.loads(match.group(1))


def test_report_html_is_one_file_with_every_front_design(tiny):
    path = tiny.path / "report.html"
    text = path.read_text(encoding="utf-8")
    assert path.stat().st_size <= MAX_BYTES
    assert not re.search(r'<(script|link|img)[^>]+(src|href)="(https?:)?//', text)  # offline
    data = _data(text)
    front = data["front"]["data"][0]
    assert front["type"] == "scatter" and len(front["x"]) == len(tiny.front)
    assert front["customdata"] == list(range(len(tiny.front)))
    assert set(data["designs"]) == {str(i) for i in tiny.front.index}
    for i, row in tiny.front.iterrows():
        design = data["designs"][str(i)]
        assert f"Np {row['n_parallel']} " in design["title"]
        prof = design["profile"]
        assert 2 < len(prof["x"]) <= 1.1 * 400 and prof["x"][0] == 0
        assert prof["x"][-1] == pytest.approx(tiny.experiment.route.length_km)
        assert max(prof["speed_m_s"]) == pytest.approx(row["peak_speed_m_s"] * 3.6, rel=1e-3)
    picks = data["front"]["data"][1]["customdata"]
    assert set(picks) == set(tiny.picks["front_row"])
    assert "proxy" in text and "paper (21): 4.4 mOhm" in text  # the cell file's sources


def test_the_energy_breakdown_adds_up_to_the_energy_metric(tiny):
    exp, sim = tiny.experiment, tiny.simulate(0)
    rows = energy_breakdown(exp, sim)
    value = {what: kwh for _, what, kwh in rows}
    for group, total in (("drive", "drawn from the pack (at its terminals)"),
                         ("braking", "kinetic energy when braking starts")):
        parts = [kwh for g, what, kwh in rows if g == group and what.startswith("· of it")]
        assert len(parts) == 3 and sum(parts) == pytest.approx(value[total])
    net = value["net energy from the pack (drawn - regenerated)"]
    per_pax_km = (net * 1000 / exp.capsule.charging_efficiency
                  / (exp.capsule.passengers * exp.route.length_km))
    assert per_pax_km == pytest.approx(sim.metrics["energy_Wh_per_pax_km"], rel=1e-9)
    assert all(kwh >= 0 for kwh in value.values())
    # the work accelerating the capsule is the kinetic energy at braking's start, plus the
    # m dv^2 / 2 a step of the model's power at the step's end speed (as its label says)
    accelerating = next(kwh for what, kwh in value.items() if "accelerating" in what)
    dv = np.diff(sim.profile["speed_m_s"].to_numpy())[:exp.route.n_propelled]
    extra = sim.metrics["mass_kg"] * np.sum(dv**2) / 2 / 3.6e6
    assert accelerating == pytest.approx(value["kinetic energy when braking starts"] + extra,
                                         rel=1e-9)


def test_profiles_are_decimated_keeping_the_ends(gz, tiny):
    prof = tiny.simulate(0).profile
    rows = profile_rows(gz, prof)
    assert rows[0] == 0 and rows[-1] == len(prof) - 1 and len(rows) <= 1.1 * 400
    assert np.all(np.diff(rows) > 0)


def test_a_set_run_names_its_overrides_in_title_and_heading(tiny):
    run = dataclasses.replace(tiny, info={**tiny.info, "overrides": {"pack.n_parallel_max": 80}})
    designs = review_designs(run)
    table, _ = pick_table(run, designs=designs)
    along = front_designs(run)
    text = report_page(run, designs, along, table, binding_along_front(run, along))
    title = re.search(r"<title>(.*?)</title>", text).group(1)
    heading = re.search(r"<h1>(.*?)</h1>", text).group(1)
    for part in (title, heading):
        assert "--set pack.n_parallel_max=80" in part


def test_yaml_comments_are_the_sources(tmp_path):
    path = tmp_path / "cell.yaml"
    path.write_text("# A cell.\n# Its data sheet.\nname: x\ncapacity_Ah: 5  # sheet p. 2\n"
                    "r_cell_ohm: 0.01  # measured\n            # at 25 degC\n"
                    "# a proxy curve\nocv_V: [3, 4]\npack:\n  n_max: 3  # bound\n")
    header, comments = yaml_sources(path)
    assert header == "A cell. Its data sheet."
    assert comments == {"name": "", "capacity_Ah": "sheet p. 2",
                        "r_cell_ohm": "measured at 25 degC", "ocv_V": "a proxy curve",
                        "pack": "", "pack.n_max": "bound"}


@pytest.fixture(scope="module")
def browser():
    why = available()
    if why:
        pytest.skip(f"no browser test: {why}")
    with chromium() as driver:
        yield driver


def test_report_html_in_a_real_browser(tiny, browser, tmp_path):
    """Opened from file:// with no network: no console error, one SVG marker per front
    design, a click on a marker shows that design's profiles, and the page is drawn."""
    open_page(browser, tiny.path / "report.html")
    assert severe_console(browser) == []
    points = front_points(browser)
    assert len(points) == len(tiny.front)
    shown = browser.execute_script("return DATA.shown")
    row = max(tiny.front.index, key=lambda i: (i != shown, i))  # another design than shown
    title = click_point(browser, points[row])
    assert f"Np {tiny.front.loc[row, 'n_parallel']} " in title
    assert browser.execute_script("return DATA.shown") == row
    n_traces = browser.execute_script(
        "return document.querySelectorAll('#profiles .scatterlayer .trace').length")
    assert n_traces >= 6
    shot = tmp_path / "report.png"
    browser.save_screenshot(str(shot))
    from PIL import Image

    pixels = np.asarray(Image.open(shot).convert("RGB")).reshape(-1, 3)
    assert len(np.unique(pixels, axis=0)) > 200  # a drawn page, not a blank one
    assert severe_console(browser) == []


def test_compare_html_toggles_each_run_from_the_legend(tiny, browser, tmp_path):
    """compare.html: one trace per run, hidden and shown again by a click on its legend entry."""
    from selenium.webdriver.common.by import By

    other = tmp_path / "again"
    shutil.copytree(tiny.path, other)
    compare_runs([tiny.path, other], tmp_path / "cmp")
    page = tmp_path / "cmp" / "compare.html"
    assert page.stat().st_size <= MAX_BYTES
    open_page(browser, page)
    assert severe_console(browser) == []
    assert browser.execute_script("return document.getElementById('front').data.length") == 2
    entry = browser.find_elements(By.CSS_SELECTOR, "#front .legend .traces")[0]
    entry.click()
    visible = "return document.getElementById('front').data[0].visible"
    end = time.monotonic() + 5
    while browser.execute_script(visible) != "legendonly" and time.monotonic() < end:
        time.sleep(0.05)
    assert browser.execute_script(visible) == "legendonly"


def test_rounded_rounds_as_format_does():
    """Significant digits on the whole array, as ``float(format(v, ".4g"))`` gives them one
    by one: halves, powers of ten, every magnitude; zero's sign; NaN and infinities null."""
    rng = np.random.default_rng(7)
    values = np.concatenate([
        rng.normal(size=20000) * 10.0 ** rng.integers(-40, 40, 20000),
        rng.integers(-99999, 99999, 2000) / 10.0 ** rng.integers(0, 9, 2000),  # halves, ties
        [0.0, -0.0, 0.5, 2.5, 125.25, 9999.5, 99995.0, 1e22, 1e23, 5e-324, 1.7e308,
         np.nan, np.inf, -np.inf]])
    for digits in (1, 3, 4, 6, 15, 16, 17):
        expected = [float(format(v, f".{digits}g")) if np.isfinite(v) else None
                    for v in values.tolist()]
        got = rounded(values, digits)
        assert [None if v is None else (v, np.copysign(1, v)) for v in got] == \
            [None if v is None else (v, np.copysign(1, v)) for v in expected]
