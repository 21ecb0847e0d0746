"""An independent DFN run of an exported trip, to hold ``hlevo verify`` against.

Written apart from hlevo's worker (hlevo/references/dfn_worker.py), with another way of
driving PyBaMM: the whole per-cell current of ``hlevo export``'s CSV as one
``pybamm.Interpolant`` of time (each step's current held over the step, ramped to it in
the step's first millisecond), one ``Simulation.solve`` with PyBaMM's default solver and its
minimum-voltage event. Run it in PyBaMM's environment::

    .venv-dfn/bin/python benchmarks/dfn_independent.py runs/geneva_zurich/profile_O1.csv \\
        --set Ecker2015 --capacity-ah 5.0 --cutoff-v 2.7

It prints the DFN's lowest voltage, the time it reaches the cut-off (or that it completes
the trip), and its terminal voltage against the CSV's (hlevo's) on the steps' ends it ran,
RMS and largest difference. A proxy set is driven at the cell's C-rate: the current times the
set's nominal capacity over ``--capacity-ah``.
"""

import argparse
import csv
import time

import numpy as np
import pybamm


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("profile", help="hlevo export's CSV (time_s, cell_current_A)")
    ap.add_argument("--set", required=True, help="PyBaMM parameter set")
    ap.add_argument("--capacity-ah", type=float, required=True, help="the design's cell's")
    ap.add_argument("--cutoff-v", type=float, required=True)
    ap.add_argument("--soc", type=float, default=1.0, help="initial SoC (PyBaMM's)")
    ap.add_argument("--t0-c", type=float, default=25.0, help="initial and ambient [degC]")
    ap.add_argument("--ocv-100", default=None, help="'initial': 100 %% SoC at the set's "
                    "initial concentrations (as hlevo's ORegan2022 cells)")
    args = ap.parse_args()
    with open(args.profile) as f:
        rows = list(csv.DictReader(f))
    t = np.array([float(r["time_s"]) for r in rows])
    i = np.array([float(r["cell_current_A"]) for r in rows])
    v_hlevo = np.array([float(r["cell_voltage_V"]) for r in rows])
    pv = pybamm.ParameterValues(args.set)
    scale = pv["Nominal cell capacity [A.h]"] / args.capacity_ah
    # step k's current i[k] holds on (t[k-1], t[k]]: breakpoints 1 ms after each step's
    # start and at its end (so that at a step's end the current is still the step's)
    starts, ends = t[:-1], t[1:]
    knots = np.concatenate([[0.0], np.column_stack([starts + 1e-3, ends]).ravel()])
    values = np.concatenate([[i[1] * scale], np.repeat(i[1:] * scale, 2)])
    current = pybamm.Interpolant(knots, values, pybamm.t, interpolator="linear")
    kelvin = args.t0_c + 273.15
    pv.update({"Current function [A]": current, "Initial temperature [K]": kelvin,
               "Ambient temperature [K]": kelvin, "Lower voltage cut-off [V]": args.cutoff_v})
    if args.ocv_100 == "initial":
        sto_n = pv["Initial concentration in negative electrode [mol.m-3]"] / \
            pv["Maximum concentration in negative electrode [mol.m-3]"]
        sto_p = pv["Initial concentration in positive electrode [mol.m-3]"] / \
            pv["Maximum concentration in positive electrode [mol.m-3]"]
        ocv = pv.evaluate(pv["Positive electrode OCP [V]"](pybamm.Scalar(sto_p))
                          - pv["Negative electrode OCP [V]"](pybamm.Scalar(sto_n)))
        pv.update({"Open-circuit voltage at 100% SOC [V]": float(ocv)})
    model = pybamm.lithium_ion.DFN(options={"thermal": "lumped"})
    # PyBaMM's default mesh, but 80 points in each particle (its 20 are coarse at these
    # C-rates: hlevo/references/dfn_worker.py, PARTICLE_PTS)
    mesh = dict(model.default_var_pts) | {"r_n": 80, "r_p": 80}
    sim = pybamm.Simulation(model, parameter_values=pv, var_pts=mesh)
    t0 = time.perf_counter()
    sol = sim.solve(t_eval=[0.0, float(t[-1])], t_interp=knots, initial_soc=args.soc)
    wall = time.perf_counter() - t0
    v = sol["Voltage [V]"].entries
    end = float(sol.t[-1])
    reached = end < t[-1] - 1e-6
    ran = (t > 0) & (t <= end)  # the step ends it ran
    d = np.interp(t[ran], sol.t, v) - v_hlevo[ran]
    print(f"{args.set} (x{scale:.4g}): V min {v.min():.4f} V; "
          + (f"reaches the cut-off at {end:.2f} s" if reached else
             f"completes the {t[-1]:.1f} s trip")
          + f"; against the CSV's voltage {1e3 * np.sqrt(np.mean(d**2)):.1f} mV RMS, "
          f"{1e3 * np.abs(d).max():.1f} mV max ({wall:.1f} s)")


if __name__ == "__main__":
    main()
