"""A design's trip checked by PyBaMM's DFN (docs/methods.md, A physics-based check):
``hlevo verify RUN --design NAME``.

PyBaMM runs in an environment of its own (``.venv-dfn``, docs/methods.md says why), driven
by :mod:`hlevo.references.dfn_worker`, a script that imports PyBaMM and NumPy only. This
module writes the design's per-cell duty for it, runs it twice (the current the design
draws, then the power it asks for), and compares: the terminal voltage and temperature
step by step, the lowest voltage and the time to the cut-off, the heat.

The parameter set is the cell file's ``pybamm_parameter_set``. Where it is another cell's
(``pybamm_proxy``), the set's cell is driven at the same C-rate (the current or power times
the set's capacity over the cell's) and its heat compared per ampere-hour of capacity.
"""

from __future__ import annotations

import json
import os
import subprocess
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from ..problem.schema import ConfigError, UserError

__all__ = ["COLUMNS", "pybamm_python", "summary_lines", "verify"]

#: The columns of RUN/verify_NAME.csv (the current-driven run).
COLUMNS = ("time_s", "v_ecm_V", "v_dfn_V", "t_ecm_C", "t_dfn_C")
#: Where hlevo looks for PyBaMM's Python: HLEVO_PYBAMM_PYTHON, then .venv-dfn in the current
#: folder and in the checkout hlevo runs from.
ENV = "HLEVO_PYBAMM_PYTHON"
_WORKER = Path(__file__).with_name("dfn_worker.py")
#: The temperature [degC] the DFN starts at, and its surroundings, without a thermal section.
T_DEFAULT_C = 25.0


def pybamm_python(given: str | None = None) -> Path:
    """The Python of the environment that has PyBaMM (module doc); a UserError naming how to
    make one if there is none."""
    candidates = [given] if given else [os.environ.get(ENV), Path(".venv-dfn/bin/python"),
                                        Path(__file__).parents[2] / ".venv-dfn/bin/python"]
    for c in candidates:
        if c and Path(c).is_file():
            return Path(c)
    raise UserError(f"no PyBaMM environment ({given or 'looked in $' + ENV + ' and .venv-dfn'})"
                    ": make one with python3 -m venv .venv-dfn && .venv-dfn/bin/pip install "
                    "pybamm==25.12.2, or give --python PATH")


def _duty(sim, mode: str) -> np.ndarray:
    """The design's per-cell duty of each step: current [A] or terminal power [W]."""
    p = sim.profile.iloc[1:]
    current = p["cell_current_A"].to_numpy()
    return current if mode == "current" else current * p["cell_voltage_V"].to_numpy()


#: PyBaMM's environment for the worker: no usage statistics sent (there is no network).
_QUIET = {"PYBAMM_DISABLE_TELEMETRY": "true"}


def _nominal_capacity_Ah(python: Path, parameter_set: str) -> float:
    """The parameter set's "Nominal cell capacity [A.h]"."""
    done = subprocess.run([str(python), "-c", "import sys, pybamm; print(pybamm.ParameterValues("
                           "sys.argv[1])['Nominal cell capacity [A.h]'])", parameter_set],
                          capture_output=True, text=True, env={**os.environ, **_QUIET})
    if done.returncode != 0:
        tail = " | ".join(done.stderr.strip().splitlines()[-2:])
        raise UserError(f"PyBaMM ({python}) cannot load the set {parameter_set}: {tail}")
    return float(done.stdout.split()[-1])


def _run_worker(python: Path, job: dict) -> dict:
    """The worker's output for ``job``; a UserError with its last lines if it failed."""
    with tempfile.TemporaryDirectory(prefix="hlevo-dfn-") as tmp:
        src, dst = Path(tmp) / "in.json", Path(tmp) / "out.json"
        src.write_text(json.dumps(job))
        done = subprocess.run([str(python), str(_WORKER), str(src), str(dst)],
                              capture_output=True, text=True, env={**os.environ, **_QUIET})
        if done.returncode != 0 or not dst.exists():
            tail = " | ".join((done.stderr or done.stdout).strip().splitlines()[-3:])
            raise UserError(f"PyBaMM's DFN failed ({python}): {tail}")
        return json.loads(dst.read_text())


def verify(run, design: str, python: str | None = None) -> tuple[pd.DataFrame, dict]:
    """The DFN check of design ``design`` of ``run`` (a :class:`hlevo.runs.folder.Run`):
    the step table of :data:`COLUMNS` (the current-driven run, on hlevo's step ends up to
    where the DFN ended) and the summary written to RUN/verify_NAME.json."""
    try:
        row = run.row(design)
    except UserError as exc:
        raise ConfigError(run.path, "--design", str(exc)) from None
    exp = run.experiment_of(row)
    cell = exp.cell
    if cell.pybamm_parameter_set is None:
        raise ConfigError(exp.source or run.path, "cell.pybamm_parameter_set",
                          f"the cell {cell.name} names no PyBaMM parameter set; add "
                          "pybamm_parameter_set (its own, or its closest twin's with "
                          "pybamm_proxy: true) to its file")
    python = pybamm_python(python)
    sim = run.simulate(row)
    p = sim.profile
    time = p["time_s"].to_numpy()
    t0 = exp.thermal.t_start_C if exp.thermal is not None else T_DEFAULT_C
    # the set's cell at this cell's C-rate, from this cell's SoC on its own OCV's scale
    scale = _nominal_capacity_Ah(python, cell.pybamm_parameter_set) / cell.capacity_Ah
    job = {"parameter_set": cell.pybamm_parameter_set, "time_s": time[1:].tolist(),
           "initial_soc": float(cell.soc_max), "t_start_C": t0, "scale": scale,
           "v_cutoff_V": float(cell.v_cutoff_V),
           "ocv_100_V": float(cell.ocv_at(1.0)), "ocv_0_V": float(cell.ocv_at(0.0))}
    # the worker's output of each drive (its keys: hlevo.references.dfn_worker)
    runs = {mode: _run_worker(python, {**job, "mode": mode, "values": _duty(sim, mode).tolist()})
            for mode in ("current", "power")}
    table = _table(p, runs["current"])
    summary = {
        "design": str(design), "row": int(row), "cell": cell.name,
        "n_parallel": int(run.front.loc[row, "n_parallel"]),
        "accel_norm": float(run.front.loc[row, "accel_norm"]),
        "parameter_set": cell.pybamm_parameter_set, "proxy": bool(cell.pybamm_proxy),
        "scale": scale, "trip_s": float(time[-1]),
        "ecm": {"v_min_V": float(p["cell_voltage_V"].min()),
                "heat_J": _heat_until(p, float(time[-1])),
                "model": (f"Thevenin, R0 and {len(exp.rc.r_ohm)} RC pair(s)" if exp.rc
                          else "one series R (the paper's)")},
        **{mode: _mode_summary(out, p, table if mode == "current" else None)
           for mode, out in runs.items()}}
    return table, summary


def _heat_until(profile: pd.DataFrame, end_s: float) -> float:
    """hlevo's heat [J] of one cell from the start to ``end_s`` (a step cut short in part)."""
    t = profile["time_s"].to_numpy()
    dt = np.clip(np.minimum(t[1:], end_s) - t[:-1], 0.0, None)
    return float(np.sum(profile["cell_heat_W"].to_numpy()[1:] * dt))


def _table(profile: pd.DataFrame, out: dict) -> pd.DataFrame:
    """:data:`COLUMNS` on the DFN's time points (hlevo's step ends, up to where it ended)."""
    n = len(out["time_s"])
    rows = profile.iloc[1:1 + n]
    return pd.DataFrame({"time_s": rows["time_s"].to_numpy(),
                         "v_ecm_V": rows["cell_voltage_V"].to_numpy(),
                         "v_dfn_V": np.asarray(out["voltage_V"], float),
                         "t_ecm_C": rows["cell_temperature_C"].to_numpy(),
                         "t_dfn_C": np.asarray(out["temperature_C"], float)})


def _mode_summary(out: dict, profile: pd.DataFrame, table: pd.DataFrame | None) -> dict:
    """What one DFN run found, beside hlevo's ``profile`` over the same span (to the
    DFN's cut-off, if it reached one): its lowest voltage, cut-off time, heat (scaled from
    the set's cell to the design's by the capacities' ratio) against hlevo's, and with
    ``table`` the voltage difference over the steps both ran."""
    end = out["cutoff_time_s"] if out["cutoff_time_s"] is not None else out["time_s"][-1]
    heat, heat_ecm = out["heat_J"] / out["scale"], _heat_until(profile, end)
    upto = profile[profile["time_s"] <= end + 1e-9]
    found = {"completed": bool(out["completed"]), "cutoff_time_s": out["cutoff_time_s"],
             "span_s": end, "v_min_V": out["v_min_V"],
             "ecm_v_min_V": float(upto["cell_voltage_V"].min()), "heat_J": heat,
             "ecm_heat_J": heat_ecm, "heat_ratio": heat / heat_ecm if heat_ecm > 0 else None,
             "seconds": out.get("wall_time_s")}
    if table is not None:
        d = table["v_ecm_V"] - table["v_dfn_V"]
        found |= {"v_rms_mV": float(1e3 * np.sqrt(np.mean(d**2))),
                  "v_max_mV": float(1e3 * np.max(np.abs(d)))}
    return found


def summary_lines(summary: dict) -> list[str]:
    """The printed lines of a check (``hlevo verify``)."""
    s, ecm = summary, summary["ecm"]
    set_ = (f"{s['parameter_set']} (a proxy: another cell's set, driven at this cell's C-rate, "
            f"x{s['scale']:.4g})" if s["proxy"] else s["parameter_set"])
    lines = [f"design {s['design']} (front row {s['row']}), {s['cell']}: PyBaMM's DFN, lumped "
             f"thermal, set {set_}; hlevo's cell: {ecm['model']}"]
    for mode in ("current", "power"):
        m = s[mode]
        end = (f"reaches the cut-off at {m['cutoff_time_s']:.1f} s of {s['trip_s']:.1f} s"
               if not m["completed"] else f"completes the {s['trip_s']:.1f} s trip")
        volt = (f"; terminal voltage against hlevo's: {m['v_rms_mV']:.0f} mV RMS, "
                f"{m['v_max_mV']:.0f} mV max" if "v_rms_mV" in m else "")
        ratio = (f", {m['heat_ratio']:.2f}x hlevo's {m['ecm_heat_J']:.0f} J"
                 if m["heat_ratio"] else "")
        span = "" if m["completed"] else f" over the {m['span_s']:.1f} s it ran"
        lines.append(f"  driven by the design's {mode}: {end}; {span.strip() or 'over the trip'}"
                     f": V min {m['v_min_V']:.3f} V (hlevo {m['ecm_v_min_V']:.3f} V){volt}; "
                     f"heat {m['heat_J']:.0f} J a cell{ratio}")
    return lines

