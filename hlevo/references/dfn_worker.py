"""PyBaMM's DFN driven with one cell's piecewise-constant duty: a standalone worker.

Run in the PyBaMM virtual environment; hlevo never imports it (it imports only the standard
library, numpy and pybamm)::

    /work/pybamm-venv/bin/python hlevo/references/dfn_worker.py IN.json OUT.json

The model is ``pybamm.lithium_ion.DFN(options={"thermal": "lumped"})`` (plus
``"operating mode": "power"`` in power mode) with the parameter set's own lumped heat
transfer, ``pybamm.IDAKLUSolver`` and PyBaMM's default mesh but 80 points per particle
(``PARTICLE_PTS``; ``var_pts`` overrides). Written for PyBaMM 25.12.

IN.json
-------
Required:

* ``parameter_set``: a PyBaMM set, e.g. ``"ORegan2022"``, ``"Chen2020"``, ``"Ecker2015"``;
* ``mode``: ``"current"`` or ``"power"``;
* ``time_s``: the steps' end times [s], increasing, the first > 0;
* ``values``: each step's cell current [A] or power [W], positive = discharge; value ``k``
  applies on ``(time_s[k-1], time_s[k]]``, with ``time_s[-1] = 0``;
* ``initial_soc``: 0..1, PyBaMM's SoC, set as ``sim.solve(initial_soc=...)`` sets it
  (``Simulation.build(initial_soc=...)``): the electrodes' stoichiometries between the
  set's "Open-circuit voltage at 0% SOC [V]" and "... at 100% SOC [V]", with the set's
  cyclable lithium.

Optional:

* ``scale`` (1): the values are multiplied by it before they drive the set's cell (a proxy
  set at the real cell's C-rate: the set's nominal capacity / the real cell's capacity);
* ``t_start_C`` (the set's): the initial and the ambient temperature [degC];
* ``v_cutoff_V`` (the set's): "Lower voltage cut-off [V]", the minimum-voltage termination
  event. "Open-circuit voltage at 0% SOC [V]" (the SoC scale) is left alone: PyBaMM 25.12
  requires nothing of it when the cut-off is below or above it;
* ``v_max_V`` (the set's): "Upper voltage cut-off [V]", the maximum-voltage event;
* ``ocv_100_V`` (the set's): "Open-circuit voltage at 100% SOC [V]", a number or
  ``"initial"``: the OCV at the set's own initial concentrations at its reference
  temperature. (ORegan2022's is 4.4 V, which its electrodes cannot reach: its
  ``initial_soc = 1`` fills the negative electrode to x = 1.000; its initial
  concentrations, OCV 4.181 V, are the 100 % SoC of hlevo's LG M50T.) ``ocv_0_V`` likewise
  for "Open-circuit voltage at 0% SOC [V]" (a number);
* ``rtol`` (1e-4), ``atol`` (1e-6), ``dt_init_s`` (0.03 s, at most a quarter of the
  shortest step), ``dt_max_s`` (none), ``idaklu_options`` (more ``IDAKLUSolver`` options),
  ``var_pts`` (mesh points over PyBaMM's defaults: ``{"r_n": 80, "r_p": 80}`` is
  within 1-3 mV of a converged particle mesh where the default 20 is tens of mV off, at
  1-1.5x the time): for accuracy;
* ``particle_mesh_stretch`` (none: uniform): an exponential particle mesh, denser towards
  the surface (``pybamm.Exponential1DSubMesh``, side "right"); accurate with few points
  at mid SoC but IDA stalled with it from ORegan2022's 100 % SoC: not the default;
* ``max_wall_s`` (none): stop (``"failure: ..."``) when the wall time exceeds it, checked
  between runs;
* ``solver``: ``"idaklu"`` (default; PyBaMM's CasADi solver if IDAKLU cannot be set up) or
  ``"casadi"``; ``stepping``: ``"fast"`` (default, see below) or ``"public"``.

OUT.json
--------
* ``ok`` (false: ``error`` says why, exit status 1), ``parameter_set``, ``mode``,
  ``nominal_capacity_Ah`` (the set's "Nominal cell capacity [A.h]"), ``scale``;
* on the duty's own end-of-step times, up to where the run ended: ``time_s``,
  ``voltage_V`` ("Voltage [V]", the terminal voltage), ``temperature_C``
  ("Volume-averaged cell temperature [C]"), ``heat_W`` ("Total heating [W]": W for the set's
  whole cell, its W.m-2 per electrode pair times the electrode area and the number of
  electrode pairs), ``current_A`` ("Current [A]", the set's cell, as driven: value x scale;
  in power mode what the power takes), ``heat_cum_J`` (the heat's time integral since
  t = 0, an extra ODE state that the solver integrates);
* ``completed``; ``termination``: ``"final time"``, ``"event: Minimum voltage [V]"`` (or
  Maximum), ``"event: ... at step start"`` (the step's new value puts the voltage past the
  cut-off at once: the jump of the algebraic states), ``"failure: ..."`` (the solver's);
  ``cutoff_time_s`` (when the run ended early, else null); ``steps_completed`` (duty steps
  whose end was reached);
* ``v_min_V`` (the least voltage over every saved point: the steps' ends and starts, the
  event), ``heat_J`` (the heat's integral to the end of the run), ``end`` (time, voltage,
  temperature, heat, current at the run's very end: the event's instant);
* ``initial`` (SoC, stoichiometries, the OCV-limit and cut-off parameters in force),
  ``parameter_changes``, ``pybamm_version``, ``solver``, ``solver_settings``, ``stepping``,
  ``mesh_points``, ``notes``, ``wall_time_s``.

How the piecewise-constant duty is solved
-----------------------------------------
The current (power) is an input parameter, and the solver runs from one change of value to
the next (a run of equal values in one solve, its inner step ends as interpolation times);
each change restarts IDA with a consistent initialisation of the algebraic states, which
is what a jump in current is: nothing is ramped or smoothed. ``"stepping": "fast"`` calls
the IDAKLU solver's compiled solve directly (``solver._setup["solver"].solve``, PyBaMM
25.12's internals) from the last state, IDA's own consistent initialisation, and once
more from PyBaMM's (CasADi Newton) where IDA's fails after a large jump: a 3000-step,
1100 s duty in ~45 s on this machine (~13 ms a step). ``"public"`` uses
``solver.step(..., save=False)``: the same numbers (0.02 mV), ~1.5x the time (PyBaMM's
Python-side initialisation and post-processing of every step). A single solve of the duty
as a ``pybamm.Interpolant`` on duplicated breakpoints (t_k, t_k + 1e-6 s), all of them in
``t_eval``, gave the same voltages within 0.15 mV but took 3-7 times as long and failed at
tight tolerances (IDA in the 1e-6 s ramps).

Accuracy: rtol 1e-7, atol 1e-9, dt_max 0.05 s (or 1e-6, 1e-8, 0.1 s on the 3000 steps)
change the voltage by at most 0.3 mV (0.07 mV), the temperature by < 1 mK, the heat by
0.03 %. The particle mesh matters far more (``PARTICLE_PTS``). IDA is made to fail, not
to creep, when 300 steps add up to under 1 ms (``num_steps_no_progress``).
"""

import json
import os
import sys
import time

import numpy as np
import pybamm

DRIVE = "Drive input"  # the input parameter: the cell current [A] or power [W]
HEAT_INT = "Heat integral [J]"
OUTPUTS = ("Voltage [V]", "Volume-averaged cell temperature [C]", "Total heating [W]",
           "Current [A]", HEAT_INT)
KEYS = ("voltage_V", "temperature_C", "heat_W", "current_A", "heat_cum_J")
V_COL = 0
# 80 points in each particle (PyBaMM's default mesh elsewhere) unless ``var_pts`` says
# otherwise. PyBaMM's default 20 are coarse: ORegan2022 against 160 (320) points per
# particle, with 20 the voltage is off by up to 24-37 mV at 1-1.5C (RMS 6-19 mV), the heat
# by 10 %, and a 5C cut-off comes at 39 s instead of 185 s; with 80 by 1-3 mV on a
# capsule-like duty from 90 % SoC and up to 10 mV in a 1.5C pulse from 100 % SoC (160: 2.6
# mV), the heat by 0.4 %, at 1-1.5x the cost of 20 (40 x-points instead of 20: 0.2 mV)
PARTICLE_PTS = {"r_n": 80, "r_p": 80}


class DutyError(ValueError):
    """IN.json is not a valid duty."""


def read_duty(cfg):
    """The checked duty of IN.json's dict ``cfg``: times, values, initial SoC, scale."""
    for key in ("parameter_set", "mode", "time_s", "values", "initial_soc"):
        if key not in cfg:
            raise DutyError(f"IN.json lacks {key!r}")
    if cfg["mode"] not in ("current", "power"):
        raise DutyError(f"mode must be 'current' or 'power', not {cfg['mode']!r}")
    t = np.asarray(cfg["time_s"], dtype=float)
    v = np.asarray(cfg["values"], dtype=float)
    if t.ndim != 1 or t.size == 0 or t.shape != v.shape:
        raise DutyError("time_s and values must be lists of the same, non-zero length")
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
        raise DutyError("time_s and values must be finite")
    if t[0] <= 0.0 or np.any(np.diff(t) <= 0.0):
        raise DutyError("time_s must increase, its first entry > 0")
    soc = float(cfg["initial_soc"])
    if not 0.0 <= soc <= 1.0:
        raise DutyError("initial_soc must be in 0..1")
    scale = 1.0 if cfg.get("scale") is None else float(cfg["scale"])
    if not scale > 0.0:
        raise DutyError("scale must be > 0")
    return t, v, soc, scale


def ocv_at_initial_concentrations(pv):
    """The set's OCV [V] at its own initial concentrations, at its reference temperature."""
    param = pybamm.LithiumIonParameters()
    x = (pv["Initial concentration in negative electrode [mol.m-3]"]
         / pv["Maximum concentration in negative electrode [mol.m-3]"])
    y = (pv["Initial concentration in positive electrode [mol.m-3]"]
         / pv["Maximum concentration in positive electrode [mol.m-3]"])
    ocv = (param.p.prim.U(pybamm.Scalar(y), param.T_ref)
           - param.n.prim.U(pybamm.Scalar(x), param.T_ref))
    return float(pv.evaluate(ocv))


def set_parameters(cfg, pv):
    """Apply IN.json's temperatures and voltage limits to ``pv``; what was changed."""
    changes = {}

    def put(name, value):
        old = pv[name] if name in pv.keys() else None
        changes[name] = {"was": old if old is None or isinstance(old, (int, float))
                         else str(old), "now": value}
        pv.update({name: value}, check_already_exists=False)

    if cfg.get("ocv_100_V") is not None:  # before any temperature change: a SoC scale
        v100 = cfg["ocv_100_V"]
        put("Open-circuit voltage at 100% SOC [V]",
            ocv_at_initial_concentrations(pv) if v100 == "initial" else float(v100))
    if cfg.get("ocv_0_V") is not None:
        put("Open-circuit voltage at 0% SOC [V]", float(cfg["ocv_0_V"]))
    if cfg.get("t_start_C") is not None:
        kelvin = float(cfg["t_start_C"]) + 273.15
        put("Initial temperature [K]", kelvin)
        put("Ambient temperature [K]", kelvin)
    if cfg.get("v_cutoff_V") is not None:
        put("Lower voltage cut-off [V]", float(cfg["v_cutoff_V"]))
    if cfg.get("v_max_V") is not None:
        put("Upper voltage cut-off [V]", float(cfg["v_max_V"]))
    return changes


def make_model(mode):
    """The lumped-thermal DFN, with the heat's time integral as an extra ODE state."""
    options = {"thermal": "lumped"}
    if mode == "power":
        options["operating mode"] = "power"
    model = pybamm.lithium_ion.DFN(options=options)
    q = pybamm.Variable(HEAT_INT, scale=100.0)
    model.rhs[q] = model.variables["Total heating [W]"]
    model.initial_conditions[q] = pybamm.Scalar(0.0)
    model.variables[HEAT_INT] = q
    return model


def make_solver(kind, cfg, t):
    """The solver of ``kind`` and the settings it was given."""
    rtol = float(cfg.get("rtol", 1e-4))
    atol = float(cfg.get("atol", 1e-6))
    settings = {"rtol": rtol, "atol": atol}
    if kind == "casadi":
        settings["mode"] = "safe"
        return pybamm.CasadiSolver(mode="safe", rtol=rtol, atol=atol), settings
    shortest = float(np.min(np.diff(np.r_[0.0, t])))
    options = {"dt_init": float(cfg.get("dt_init_s", min(0.03, 0.25 * shortest))),
               # fail a solve that creeps (300 steps adding up to under 1 ms) rather
               # than hang: seen with exponential particle meshes at 100 % SoC
               "num_steps_no_progress": 300, "t_no_progress": 1e-3}
    if cfg.get("dt_max_s") is not None:
        options["dt_max"] = float(cfg["dt_max_s"])
    options.update(cfg.get("idaklu_options") or {})
    settings.update(options)
    solver = pybamm.IDAKLUSolver(rtol=rtol, atol=atol, options=options,
                                 output_variables=list(OUTPUTS))
    return solver, settings


def runs_of(values):
    """(first, last) step indices of each run of equal consecutive values."""
    edges = np.flatnonzero(np.diff(values) != 0.0) + 1
    starts = np.r_[0, edges]
    ends = np.r_[edges - 1, values.size - 1]
    return list(zip(starts.tolist(), ends.tolist()))


class FastStepper:
    """Runs through the IDAKLU solver's compiled solve, from the last state each time."""

    name = "fast"

    def __init__(self, solver, built, drive0):
        inputs = {DRIVE: drive0}
        solver.set_up(built, inputs)
        solver._set_consistent_initialization(built, 0.0, inputs)
        if list(solver.output_variables) != list(OUTPUTS):
            raise RuntimeError("IDAKLU output variables not as asked")
        self.cpp = solver._setup["solver"]
        self.solver, self.built = solver, built
        self.y = np.asarray(built.y0full, dtype=float).reshape(1, -1)
        self.yp = np.asarray(built.ydot0full, dtype=float).reshape(1, -1)
        self.t = 0.0

    def solve(self, t_end, t_inner, drive, y, yp):
        """The compiled solve from (``y``, ``yp``): its result, or the error's text."""
        try:
            return self.cpp.solve(np.array([self.t, t_end]), np.asarray(t_inner, dtype=float),
                                  y, yp, np.array([[drive]]))[0], ""
        except ValueError as exc:  # IDA failing at t0 throws
            return None, str(exc)

    def python_consistent(self, drive):
        """PyBaMM's own (Python, CasADi Newton) consistent initialisation of the last state
        at ``drive``: sturdier than IDA's after a large jump."""
        self.built.y0 = self.y.reshape(-1)
        self.solver._set_consistent_initialization(self.built, self.t, {DRIVE: drive})
        return (np.asarray(self.built.y0full, dtype=float).reshape(1, -1),
                np.asarray(self.built.ydot0full, dtype=float).reshape(1, -1))

    def run(self, t_end, t_inner, drive):
        """Solve to ``t_end`` at ``drive``: (times, OUTPUTS columns, status, message)."""
        res, err = self.solve(t_end, t_inner, drive, self.y, self.yp)
        if res is None or res.flag < 0:  # once more from PyBaMM's initialisation
            try:
                y, yp = self.python_consistent(drive)
            except Exception as exc:  # noqa: BLE001 - no consistent state at this value
                y, err = None, err or f"{type(exc).__name__}: {exc}"
            if y is not None:
                res2, err2 = self.solve(t_end, t_inner, drive, y, yp)
                if res2 is not None:
                    res, err = res2, ""
                else:
                    err = err2
        if res is None:
            return (np.array([self.t]), np.full((1, len(OUTPUTS)), np.nan), "failure",
                    err)
        ts = np.asarray(res.t, dtype=float)
        cols = np.asarray(res.y, dtype=float).reshape(ts.size, -1)
        if res.flag < 0:
            status = "failure"
            try:
                message = pybamm.solvers.idaklu_solver.idaklu.sundials_error_message(
                    res.flag)
            except Exception:  # noqa: BLE001 - only the message
                message = f"IDA flag {res.flag}"
        else:
            status, message = ("event" if res.flag == 2 else "final time"), ""
        self.y = np.asarray(res.y_term, dtype=float).reshape(1, -1)
        self.yp = np.zeros_like(self.y)
        self.t = float(ts[-1])
        return ts, cols, status, message


class PublicStepper:
    """Runs through ``solver.step(..., save=False)``."""

    name = "public"

    def __init__(self, solver, built, kind):
        self.solver, self.built, self.kind, self.sol = solver, built, kind, None

    def run(self, t_end, t_inner, drive):
        t_now = 0.0 if self.sol is None else float(self.sol.t[-1])
        dt = t_end - t_now
        rel = np.asarray(t_inner, dtype=float) - t_now
        inputs = {DRIVE: drive}
        try:
            if self.kind == "idaklu":
                step = self.solver.step(self.sol, self.built, dt, inputs=inputs, save=False,
                                        t_interp=rel if rel.size else None)
            else:
                step = self.solver.step(self.sol, self.built, dt, inputs=inputs, save=False,
                                        t_eval=np.r_[0.0, rel, dt])
        except pybamm.SolverError as exc:
            msg = str(exc)
            if "non-positive at initial conditions" not in msg:
                return np.array([t_now]), np.full((1, len(OUTPUTS)), np.nan), "failure", msg
            # the new value takes the voltage past a cut-off at once: the state after the
            # jump (PyBaMM's consistent initialisation, in built.y0) as the event's
            try:
                y = self.built.y0
                y = np.asarray(y.full() if hasattr(y, "full") else y,
                               dtype=float).reshape(-1, 1)
                row = [float(np.asarray(self.built.get_processed_variable(name).evaluate(
                    t=t_now, y=y, inputs=inputs)).reshape(-1)[0]) for name in OUTPUTS]
            except Exception:  # noqa: BLE001 - the state after the jump is only a report
                row = [np.nan] * len(OUTPUTS)
            return np.array([t_now]), np.array([row]), "event", msg
        ts = np.asarray(step.t, dtype=float)
        cols = np.column_stack([np.asarray(step[name].entries, dtype=float).reshape(-1)
                                for name in OUTPUTS])
        self.sol = step
        status = "final time" if step.termination == "final time" else "event"
        return ts, cols, status, step.termination


def event_name(v, v_lo, v_hi):
    """Which voltage event ended a run at voltage ``v``."""
    return "Minimum voltage [V]" if abs(v - v_lo) <= abs(v - v_hi) else "Maximum voltage [V]"


def build(cfg, kind, pv, mode, soc0, t, var_pts):
    """Model, solver, settings, built simulation."""
    solver, settings = make_solver(kind, cfg, t)
    model = make_model(mode)
    submesh = None
    stretch = cfg.get("particle_mesh_stretch")
    if stretch:
        submesh = dict(model.default_submesh_types)
        for domain in ("negative particle", "positive particle"):
            submesh[domain] = pybamm.MeshGenerator(
                pybamm.Exponential1DSubMesh,
                submesh_params={"side": "right", "stretch": float(stretch)})
    sim = pybamm.Simulation(model, parameter_values=pv, solver=solver, var_pts=var_pts,
                            submesh_types=submesh)
    sim.build(initial_soc=soc0)
    return solver, settings, sim


def simulate(cfg):
    """The OUT.json dict of IN.json's dict ``cfg``."""
    t, values, soc0, scale = read_duty(cfg)
    mode = cfg["mode"]
    pv = pybamm.ParameterValues(cfg["parameter_set"])
    changes = set_parameters(cfg, pv)
    drive_name = "Current function [A]" if mode == "current" else "Power function [W]"
    pv.update({drive_name: pybamm.InputParameter(DRIVE)}, check_already_exists=False)
    var_pts = dict(make_model(mode).default_var_pts)
    var_pts.update(PARTICLE_PTS)
    var_pts.update({k: int(n) for k, n in (cfg.get("var_pts") or {}).items()})
    stepper, kind, settings, sim, notes = make_stepper(cfg, pv, mode, soc0, t, var_pts,
                                                       float(values[0] * scale))
    pset = sim.parameter_values
    run = run_duty(cfg, stepper, pset, t, values, scale)
    out = {
        "ok": True,
        "parameter_set": cfg["parameter_set"],
        "mode": mode,
        "nominal_capacity_Ah": float(pset["Nominal cell capacity [A.h]"]),
        "scale": scale,
        **run,
        "initial": initial_state(pset, soc0),
        "parameter_changes": changes,
        "pybamm_version": pybamm.__version__,
        "solver": "IDAKLUSolver" if kind == "idaklu" else "CasadiSolver",
        "solver_settings": settings,
        "stepping": stepper.name,
        "mesh_points": {k: int(v) for k, v in sim.var_pts.items()
                        if k in ("x_n", "x_s", "x_p", "r_n", "r_p")},
        "notes": notes,
    }
    return out


def make_stepper(cfg, pv, mode, soc0, t, var_pts, drive0):
    """The solver's stepper of the duty (IDAKLU's fast stepping, else its public stepping,
    else CasADi's), and the solver's kind, settings, the simulation and notes on what was
    tried."""
    kind = str(cfg.get("solver", "idaklu")).lower()
    if kind not in ("idaklu", "casadi"):
        raise DutyError(f"solver must be 'idaklu' or 'casadi', not {kind!r}")
    stepping = str(cfg.get("stepping", "fast")).lower()
    notes = []
    stepper = None
    if kind == "idaklu":
        try:
            solver, settings, sim = build(cfg, kind, pv, mode, soc0, t, var_pts)
        except Exception as exc:  # noqa: BLE001 - IDAKLU missing
            notes.append(f"IDAKLU unavailable ({type(exc).__name__}: {exc}): CasADi used")
            kind = "casadi"
        else:
            if stepping == "fast":
                try:
                    stepper = FastStepper(solver, sim.built_model, drive0)
                except Exception as exc:  # noqa: BLE001 - PyBaMM's internals changed
                    notes.append(f"fast stepping failed to set up ({type(exc).__name__}: "
                                 f"{exc}): public stepping used")
                    solver, settings, sim = build(cfg, kind, pv, mode, soc0, t, var_pts)
            if stepper is None:
                stepper = PublicStepper(solver, sim.built_model, kind)
    if stepper is None:
        solver, settings, sim = build(cfg, kind, pv, mode, soc0, t, var_pts)
        stepper = PublicStepper(solver, sim.built_model, kind)
    return stepper, kind, settings, sim, notes


def initial_state(pset, soc0):
    """The SoC, stoichiometries and the set's voltages and temperatures at t = 0."""
    initial = {"soc": soc0}
    try:
        initial["x_negative"] = float(
            pset["Initial concentration in negative electrode [mol.m-3]"]
            / pset["Maximum concentration in negative electrode [mol.m-3]"])
        initial["y_positive"] = float(
            pset["Initial concentration in positive electrode [mol.m-3]"]
            / pset["Maximum concentration in positive electrode [mol.m-3]"])
    except (TypeError, KeyError):  # concentrations given as functions
        pass
    for key in ("Open-circuit voltage at 0% SOC [V]", "Open-circuit voltage at 100% SOC [V]",
                "Lower voltage cut-off [V]", "Upper voltage cut-off [V]",
                "Initial temperature [K]", "Ambient temperature [K]",
                "Total heat transfer coefficient [W.m-2.K-1]"):
        if key in pset.keys() and isinstance(pset[key], (int, float)):
            initial[key] = float(pset[key])
    return initial


def run_duty(cfg, stepper, pset, t, values, scale):
    """The duty stepped run by run (consecutive equal values) to its end or a cut-off: the
    OUT.json keys of the series and of how the run ended."""
    v_lo = float(pset["Lower voltage cut-off [V]"])
    v_hi = float(pset["Upper voltage cut-off [V]"])
    n = t.size
    duty = np.full((n, len(OUTPUTS)), np.nan)
    v_min, end = np.inf, None
    done = 0  # duty steps whose end was reached
    termination, cutoff = "final time", None
    t_now = 0.0
    max_wall = cfg.get("max_wall_s")
    started = time.perf_counter()
    for first, last in runs_of(values):
        if max_wall is not None and time.perf_counter() - started > float(max_wall):
            termination, cutoff = f"failure: max_wall_s {max_wall} s reached", t_now
            break
        drive = float(values[first] * scale)
        ts, cols, status, message = stepper.run(float(t[last]), t[first:last], drive)
        finite = np.isfinite(cols[:, V_COL])
        if finite.any():
            v_min = min(v_min, float(np.min(cols[finite, V_COL])))
            end = (float(ts[finite][-1]), cols[finite][-1])
        v0 = cols[0, V_COL]
        if np.isfinite(v0) and (v0 < v_lo - 1e-9 or v0 > v_hi + 1e-9):
            # past a cut-off at the run's start, after the jump (IDA sees no root there)
            termination = f"event: {event_name(v0, v_lo, v_hi)} at step start"
            cutoff, end = t_now, (t_now, cols[0])
            break
        if status == "event" and stepper.name == "public" and ts.size == 1:
            termination, cutoff = f"event at step start: {message}", t_now
            break
        t_stop = float(ts[-1])
        idx = np.arange(first, last + 1)
        idx = idx[t[idx] <= t_stop + 1e-9 * max(1.0, t_stop)]
        if idx.size and finite.all():
            duty[idx] = np.column_stack([np.interp(t[idx], ts, c) for c in cols.T])
            done = int(idx[-1]) + 1
        if status == "failure":
            termination, cutoff = f"failure: {message}", t_stop
            break
        if status == "event":
            termination = (f"event: {event_name(float(cols[-1, V_COL]), v_lo, v_hi)}"
                           if stepper.name == "fast" else message)
            cutoff = t_stop
            break
        t_now = t_stop
    out = {"time_s": t[:done].tolist()}
    for j, key in enumerate(KEYS):
        out[key] = duty[:done, j].tolist()
    end_d = {}
    if end is not None:
        end_d = {"time_s": end[0]}
        end_d.update({key: float(end[1][j]) for j, key in enumerate(KEYS)})
    return out | {
        "completed": done == n and cutoff is None,
        "termination": termination,
        "cutoff_time_s": cutoff,
        "steps_completed": done,
        "v_min_V": None if v_min == np.inf else v_min,
        "heat_J": end_d.get("heat_cum_J"),
        "end": end_d,
    }


def finite(obj):
    """``obj`` with NaN and infinities as None (valid JSON)."""
    if isinstance(obj, dict):
        return {k: finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [finite(v) for v in obj]
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    return obj


def main(argv):
    """``dfn_worker.py IN.json OUT.json``: exit status 0 when OUT.json says ok."""
    if len(argv) != 3:
        print("usage: dfn_worker.py IN.json OUT.json", file=sys.stderr)
        return 2
    start = time.perf_counter()
    with open(argv[1], encoding="utf-8") as f:
        cfg = json.load(f)
    pybamm.set_logging_level("ERROR")
    try:
        out = simulate(cfg)
        status = 0
    except Exception as exc:  # noqa: BLE001 - reported in OUT.json
        out = {"ok": False, "error": f"{type(exc).__name__}: {exc}",
               "parameter_set": cfg.get("parameter_set"),
               "pybamm_version": pybamm.__version__}
        status = 1
    out["wall_time_s"] = time.perf_counter() - start
    tmp = argv[2] + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(finite(out), f)
    os.replace(tmp, argv[2])
    return status


if __name__ == "__main__":
    sys.exit(main(sys.argv))
