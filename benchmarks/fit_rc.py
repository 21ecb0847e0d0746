"""Fit a Thevenin equivalent circuit (R0 and one or two RC pairs) to PyBaMM's DFN on pulse
tests, in hlevo's own discretisation, and print the values as a cell file's ``rc:`` block.

    /work/pybamm-venv/bin/python benchmarks/fit_rc.py
    /work/pybamm-venv/bin/python benchmarks/fit_rc.py --set Chen2020 --cell problems/cells/xxx.yaml

Standalone: the standard library, numpy, scipy, pybamm and pyyaml (the cell file), never
hlevo; the DFN runs in ``hlevo/references/dfn_worker.py`` (a subprocess of the same
Python), its result cached under ``/tmp/hlevo_fit_rc/`` by a hash of its input and of the
worker's source (``--no-cache`` runs it again).

The test (pulse tests only, no capsule trip): from 100 % SoC at rest (``initial_soc`` 1
with the set's "Open-circuit voltage at 100% SOC [V]" at its initial concentrations'
OCV, ``--ocv-100``), at each SoC level (``--soc``, default 95, 80, 60, 40, 25 %, reached
by ``--position-c`` discharges, 1C, each followed by a rest) discharge pulses
(``--discharge-c`` 0.5, 1, 1.5 C for ``--discharge-s`` 180, 120, 60 s) and charge pulses
(``--charge-c`` 0.3, 0.5, 0.7 C for ``--charge-s`` 30 s), each followed by ``--rest-s``
600 s of rest; 1 s steps; 1C = the cell file's ``capacity_Ah`` in A. The DFN:
``pybamm.lithium_ion.DFN(options={"thermal": "lumped"})``, the set's own heat transfer,
initial and ambient temperature ``--t-c`` 25 degC, the cell's ``v_cutoff_V``, the
worker's mesh (80 points per particle, PyBaMM's default elsewhere: its 20 points per
particle move the fitted values by 5-15 %; 80 are within 1-2 % of 160's), the current
times ``--scale`` (``nominal``: the set's nominal capacity / the cell's, the worker's rule
for a proxy set; ``window``: the set's capacity between its 0 and 100 % SoC / the cell's,
which makes its SoC the cell's coulomb count; or a number).

The model fitted, hlevo's (``hlevo.physics.rc_voltage_V``, ``hlevo.model.kernel``): SoC by
coulomb counting with ``capacity_Ah`` from 1; step ``n`` (current ``I_n`` held over it,
dt = 1 s) has ``V_n = OCV(SoC_n) - sum_i v_i,n - R0 I_n`` with SoC and the RC voltages at
the step's start, then ``v_i <- v_i e_i + R_i I_n (1 - e_i)``, ``e_i = exp(-dt / tau_i)``;
OCV linear in the cell file's ``ocv_soc_percent`` / ``ocv_V`` table. ``V_n`` is compared
with the DFN's terminal voltage at the step's end (what the worker gives on a duty's
times). scipy.optimize.least_squares on the voltage errors of every step fits R0, R1,
tau1 (and R0, R1, tau1, R2, tau2), from several starts; the zero-order model
``V = OCV - R I`` gets its least-squares R. Printed: the values (3 significant digits),
RMS and max errors over all steps, over the loaded steps and at the rests' ends (the OCV
table's and the SoC scale's own floor, which no R fits), and the ``rc:`` snippets.
"""

import argparse
import hashlib
import json
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import yaml
from scipy.optimize import least_squares
from scipy.signal import lfilter

ROOT = Path(__file__).resolve().parent.parent
WORKER = ROOT / "hlevo" / "references" / "dfn_worker.py"
CACHE = Path("/tmp/hlevo_fit_rc")
DT = 1.0


def floats(text):
    """A comma-separated list of numbers."""
    return [float(x) for x in text.split(",") if x.strip()]


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--set", default="ORegan2022", help="PyBaMM parameter set")
    p.add_argument("--cell", default=str(ROOT / "problems/cells/lg_inr21700_m50t.yaml"),
                   help="hlevo cell file (capacity_Ah, ocv_soc_percent, ocv_V, v_cutoff_V)")
    p.add_argument("--soc", type=floats, default=[95, 80, 60, 40, 25],
                   help="SoC levels [%%] of the pulses")
    p.add_argument("--discharge-c", type=floats, default=[0.5, 1.0, 1.5])
    p.add_argument("--discharge-s", type=floats, default=[180, 120, 60],
                   help="the discharge pulses' durations [s], one per C-rate")
    p.add_argument("--charge-c", type=floats, default=[0.3, 0.5, 0.7])
    p.add_argument("--charge-s", type=float, default=30.0)
    p.add_argument("--rest-s", type=float, default=600.0)
    p.add_argument("--position-c", type=float, default=1.0,
                   help="C-rate of the discharges between SoC levels")
    p.add_argument("--t-c", type=float, default=25.0, help="initial and ambient [degC]")
    p.add_argument("--scale", default="nominal",
                   help="'nominal', 'window' or a number (see the module's doc)")
    p.add_argument("--ocv-100", default="initial",
                   help="'initial' (the set's initial concentrations' OCV), 'set' or [V]")
    p.add_argument("--ocv", choices=("table", "set"), default="table",
                   help="the fitted model's OCV: the cell file's table (hlevo's) or the "
                        "set's own OCV curve at the coulomb-counted SoC (diagnostic)")
    p.add_argument("--var-pts", default=None,
                   help='JSON mesh points over PyBaMM\'s defaults (the worker\'s), e.g. '
                        '\'{"r_n": 80, "r_p": 80}\'')
    p.add_argument("--particle-stretch", type=float, default=None,
                   help="exponential particle mesh towards the surface (worker option)")
    p.add_argument("--no-cache", action="store_true")
    p.add_argument("--python", default=sys.executable, help="Python to run the worker")
    args = p.parse_args(argv)
    if len(args.discharge_s) != len(args.discharge_c):
        p.error("--discharge-s needs one duration per --discharge-c")
    return args


def protocol(cell_q_ah, socs, dis_c, dis_s, chg_c, chg_s, rest_s, pos_c):
    """The test's 1 s step currents [A, discharge positive] and a label per step."""
    one_c = cell_q_ah
    currents, labels = [], []
    soc = 1.0

    def add(current, seconds, label):
        nonlocal soc
        n = int(round(seconds / DT))
        currents.extend([current] * n)
        labels.extend([label] * n)
        soc -= current * n * DT / (cell_q_ah * 3600.0)

    add(0.0, 60.0, "rest")
    for level in socs:
        drop = soc - level / 100.0
        if drop > 0:
            add(pos_c * one_c, drop * cell_q_ah * 3600.0 / (pos_c * one_c), "position")
            add(0.0, rest_s, "rest")
        for c, s in zip(dis_c, dis_s):
            add(c * one_c, s, f"{level:g}%: discharge {c:g}C")
            add(0.0, rest_s, "rest")
        for c in chg_c:
            add(-c * one_c, chg_s, f"{level:g}%: charge {c:g}C")
            add(0.0, rest_s, "rest")
    return np.array(currents), labels


def stoichiometry_ends(set_name, ocv_100):
    """The set's (negative, positive) electrode stoichiometries at 0 and at 100 % SoC, as
    ``initial_soc`` sets them (with its "Open-circuit voltage at 100% SOC [V]" at
    ``ocv_100`` when given)."""
    import pybamm

    ends = []
    for soc in (0.0, 1.0):
        p = pybamm.ParameterValues(set_name)
        if ocv_100 is not None:
            p.update({"Open-circuit voltage at 100% SOC [V]": ocv_100})
        p.set_initial_state(soc)
        ends.append((p["Initial concentration in negative electrode [mol.m-3]"]
                     / p["Maximum concentration in negative electrode [mol.m-3]"],
                     p["Initial concentration in positive electrode [mol.m-3]"]
                     / p["Maximum concentration in positive electrode [mol.m-3]"]))
    return ends


def window_capacity_ah(set_name, ocv_100):
    """The set's capacity [Ah] between its 0 and 100 % SoC (the electrode-SoH window)."""
    import pybamm

    pv = pybamm.ParameterValues(set_name)
    if ocv_100 is not None:
        pv.update({"Open-circuit voltage at 100% SOC [V]": ocv_100})
    cn_max = pv["Maximum concentration in negative electrode [mol.m-3]"]
    x = [x_n for x_n, _ in stoichiometry_ends(set_name, ocv_100)]
    area = (pv["Electrode height [m]"] * pv["Electrode width [m]"]
            * pv["Number of electrodes connected in parallel to make a cell"])
    q_n = (pv["Negative electrode active material volume fraction"]
           * pv["Negative electrode thickness [m]"] * area * cn_max * 96485.33212 / 3600.0)
    return q_n * (x[1] - x[0])


def set_ocv_curve(set_name, ocv_100, n=401):
    """The set's OCV [V] against SoC [%]: stoichiometries linear in SoC between its 0 and
    100 % SoC (as ``initial_soc`` sets them), the OCPs at the reference temperature."""
    import pybamm

    param = pybamm.LithiumIonParameters()
    ends = stoichiometry_ends(set_name, ocv_100)
    soc = np.linspace(0.0, 1.0, n)
    x = ends[0][0] + soc * (ends[1][0] - ends[0][0])
    y = ends[0][1] + soc * (ends[1][1] - ends[0][1])
    pv = pybamm.ParameterValues(set_name)
    ocv = [float(pv.evaluate(param.p.prim.U(pybamm.Scalar(b), param.T_ref)
                             - param.n.prim.U(pybamm.Scalar(a), param.T_ref)))
           for a, b in zip(x, y)]
    return 100.0 * soc, np.array(ocv)


def ocv_initial(set_name):
    """The set's OCV [V] at its initial concentrations, reference temperature."""
    import pybamm

    pv = pybamm.ParameterValues(set_name)
    param = pybamm.LithiumIonParameters()
    x = (pv["Initial concentration in negative electrode [mol.m-3]"]
         / pv["Maximum concentration in negative electrode [mol.m-3]"])
    y = (pv["Initial concentration in positive electrode [mol.m-3]"]
         / pv["Maximum concentration in positive electrode [mol.m-3]"])
    return float(pv.evaluate(param.p.prim.U(pybamm.Scalar(y), param.T_ref)
                             - param.n.prim.U(pybamm.Scalar(x), param.T_ref)))


def run_dfn(duty, python, use_cache):
    """The worker's OUT dict for ``duty`` (cached), and whether it came from the cache."""
    blob = json.dumps(duty, sort_keys=True).encode()
    key = hashlib.sha256(blob + WORKER.read_bytes()).hexdigest()[:20]
    CACHE.mkdir(parents=True, exist_ok=True)
    out_path = CACHE / f"dfn_{key}.json"
    if use_cache and out_path.exists():
        return json.loads(out_path.read_text()), True
    in_path = CACHE / f"in_{key}.json"
    in_path.write_text(json.dumps(duty))
    proc = subprocess.run([python, str(WORKER), str(in_path), str(out_path)],
                          capture_output=True, text=True)
    if not out_path.exists():
        sys.exit(f"the DFN worker wrote nothing: {proc.stderr[-2000:]}")
    out = json.loads(out_path.read_text())
    if not out.get("ok"):
        out_path.unlink()
        sys.exit(f"the DFN worker failed: {out.get('error')}")
    return out, False


class Thevenin:
    """hlevo's discretisation of OCV - R0 I - sum of RC pairs, on the test's steps."""

    def __init__(self, current, cell_q_ah, soc_table, ocv_table):
        self.i = current
        charge = np.r_[0.0, np.cumsum(current * DT)[:-1]]  # before each step
        self.soc = 1.0 - charge / (cell_q_ah * 3600.0)
        self.ocv = np.interp(self.soc * 100.0, soc_table, ocv_table)

    def rc(self, r, tau):
        """An RC pair's voltage at each step's start."""
        a = np.exp(-DT / tau)
        return lfilter([0.0, r * (1.0 - a)], [1.0, -a], self.i)

    def voltage(self, r0, pairs=()):
        v = self.ocv - r0 * self.i
        for r, tau in pairs:
            v = v - self.rc(r, tau)
        return v


def fit(model, v_dfn, n_pairs):
    """Least-squares R0 and ``n_pairs`` (R, tau), several starts: (params, residuals)."""
    if n_pairs == 0:
        r = float(np.dot(model.ocv - v_dfn, model.i) / np.dot(model.i, model.i))
        return [r], model.voltage(r) - v_dfn

    def unpack(x):
        return x[0], [(x[1 + 2 * k], x[2 + 2 * k]) for k in range(n_pairs)]

    def residual(x):
        r0, pairs = unpack(x)
        return model.voltage(r0, pairs) - v_dfn

    if n_pairs == 1:
        starts = [[0.02, 0.01, tau] for tau in (5.0, 30.0, 150.0, 600.0)]
        lo, hi = [0, 0, 0.5], [1, 1, 2e4]
    else:
        starts = [[0.02, 0.005, t1, 0.01, t2] for t1 in (3.0, 15.0, 60.0)
                  for t2 in (100.0, 400.0, 1500.0) if t2 > 3 * t1]
        lo, hi = [0, 0, 0.5, 0, 0.5], [1, 1, 2e4, 1, 2e4]
    best = None
    for x0 in starts:
        res = least_squares(residual, x0, bounds=(lo, hi), x_scale="jac", method="trf")
        if best is None or res.cost < best.cost:
            best = res
    r0, pairs = unpack(best.x)
    pairs = sorted(pairs, key=lambda p: p[1])
    return [r0] + [v for p in pairs for v in p], residual(best.x)


def sig(x, n=3):
    """``x`` to ``n`` significant digits, as a number."""
    return float(f"{x:.{n}g}")


def errors(res, mask):
    e = res[mask]
    return 1e3 * float(np.sqrt(np.mean(e * e))), 1e3 * float(np.max(np.abs(e)))


def main(argv=None):
    args = parse_args(argv)
    cell_path = Path(args.cell)
    cell = yaml.safe_load(cell_path.read_text())
    q = float(cell["capacity_Ah"])
    soc_table = np.asarray(cell["ocv_soc_percent"], dtype=float)
    ocv_table = np.asarray(cell["ocv_V"], dtype=float)
    current, labels = protocol(q, args.soc, args.discharge_c, args.discharge_s,
                               args.charge_c, args.charge_s, args.rest_s, args.position_c)
    n = current.size
    t = DT * np.arange(1, n + 1)

    import pybamm

    set_q = float(pybamm.ParameterValues(args.set)["Nominal cell capacity [A.h]"])
    ocv_100 = None if args.ocv_100 == "set" else (
        ocv_initial(args.set) if args.ocv_100 == "initial" else float(args.ocv_100))
    if args.scale == "nominal":
        scale = set_q / q
    elif args.scale == "window":
        scale = window_capacity_ah(args.set, ocv_100) / q
    else:
        scale = float(args.scale)
    duty = {"parameter_set": args.set, "mode": "current", "time_s": t.tolist(),
            "values": current.tolist(), "scale": scale, "initial_soc": 1.0,
            "t_start_C": args.t_c, "v_cutoff_V": float(cell["v_cutoff_V"]),
            "v_max_V": float(cell.get("v_max_V", 4.2)) + 0.3}
    if ocv_100 is not None:
        duty["ocv_100_V"] = ocv_100
    if args.var_pts:
        duty["var_pts"] = json.loads(args.var_pts)
    if args.particle_stretch:
        duty["particle_mesh_stretch"] = args.particle_stretch

    t0 = time.perf_counter()
    out, cached = run_dfn(duty, args.python, not args.no_cache)
    wall = time.perf_counter() - t0
    m = out["steps_completed"]
    print(f"cell {cell.get('name', cell_path.stem)} ({q:g} Ah, 1C = {q:g} A), PyBaMM "
          f"{out['pybamm_version']} DFN '{args.set}' (nominal {out['nominal_capacity_Ah']:g}"
          f" Ah), lumped thermal at {args.t_c:g} degC, scale {scale:.4g}, "
          f"mesh {out['mesh_points']}{' exp. particles' if args.particle_stretch else ''}")
    print(f"test: {n} s of 1 s steps, SoC levels {args.soc} %, DFN "
          f"{'from cache' if cached else f'run in {wall:.1f} s'} "
          f"(worker {out['wall_time_s']:.1f} s), {out['termination']}, "
          f"{m}/{n} steps, initial x={out['initial']['x_negative']:.4f} "
          f"y={out['initial']['y_positive']:.4f}")
    if m < n:
        print(f"  (fitting the {m} steps before the run ended)")
    v_dfn = np.asarray(out["voltage_V"], dtype=float)
    if args.ocv == "set":
        soc_table, ocv_table = set_ocv_curve(args.set, ocv_100)
        print(f"OCV: the set's own curve ({soc_table.size} points), not the cell file's "
              "table")
    else:
        fine, exact = (set_ocv_curve(args.set, ocv_100) if not cell.get("ocv_proxy", True)
                       else (None, None))
        if fine is not None:
            gap = np.interp(fine, soc_table, ocv_table) - exact
            inside = fine >= 10.0
            rms = 1e3 * np.sqrt(np.mean(gap[inside] ** 2))
            print(f"OCV: the cell file's table ({soc_table.size} points); linear between "
                  f"them it is off the set's own curve by RMS {rms:.1f} / max "
                  f"{1e3 * np.max(np.abs(gap[inside])):.1f} mV over 10-100 % SoC")
    model = Thevenin(current[:m], q, soc_table, ocv_table)
    lab = np.array(labels[:m])
    load = current[:m] != 0.0
    rest_end = np.r_[(~load[:-1]) & load[1:], False] | \
        np.r_[np.zeros(m - 1, bool), ~load[-1]]
    masks = (("all steps", np.ones(m, bool)), ("loaded", load), ("rests' ends", rest_end))

    results = {}
    for n_pairs in (0, 1, 2):
        params, res = fit(model, v_dfn, n_pairs)
        results[n_pairs] = (params, res)
    print()
    print(f"{'model':<10} {'values':<52} " + "  ".join(f"{name:>20}" for name, _ in masks))
    print(f"{'':<10} {'':<52} " + "  ".join(f"{'RMS / max [mV]':>20}" for _ in masks))
    for n_pairs, (params, res) in results.items():
        if n_pairs == 0:
            name, text = "R only", f"R = {sig(params[0]) * 1e3:g} mOhm"
        else:
            name = f"{n_pairs} RC" + (" pair" if n_pairs == 1 else " pairs")
            text = f"R0 = {sig(params[0]) * 1e3:g} mOhm"
            for k in range(n_pairs):
                text += (f", R{k + 1} = {sig(params[1 + 2 * k]) * 1e3:g} mOhm, "
                         f"tau{k + 1} = {sig(params[2 + 2 * k]):g} s")
        cols = "  ".join(f"{'{:.2f} / {:.2f}'.format(*errors(res, mk)):>20}"
                         for _, mk in masks)
        print(f"{name:<10} {text:<52} {cols}")
    print()
    print("by pulse, RMS / max [mV] of the pulse's steps (R only, 1 pair, 2 pairs):")
    kinds = [k for k in dict.fromkeys(lab.tolist()) if k != "rest"]
    for kind in kinds:
        mk = lab == kind
        row = "  ".join(f"{'{:.1f}/{:.1f}'.format(*errors(results[k][1], mk)):>12}"
                        for k in (0, 1, 2))
        print(f"  {kind:<24} {row}")
    print()
    for n_pairs in (1, 2):
        params = results[n_pairs][0]
        r = ", ".join(f"{sig(params[1 + 2 * k])}" for k in range(n_pairs))
        tau = ", ".join(f"{sig(params[2 + 2 * k])}" for k in range(n_pairs))
        print(f"# {n_pairs} pair{'s' if n_pairs > 1 else ''}:")
        print(f"rc: {{r0_ohm: {sig(params[0])}, r_ohm: [{r}], tau_s: [{tau}]}}")
    print(f"# zero-order: r_cell_ohm: {sig(results[0][0][0])}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
