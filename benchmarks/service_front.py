"""The service front beside the paper-model front, and the cooling a design would need.

    python benchmarks/service_front.py runs/geneva_zurich runs/geneva_zurich_service

For the two run folders (the paper model's and the service experiment's): the size of each
pick (``hlevo report``'s picks) on both fronts and its difference; the cells the service
front needs for each paper pick's ``||a||_2`` (its smallest design with at least that
norm); then, for each paper pick's design simulated with the service experiment's cell
temperature (its new and its end-of-life cell), the thermal resistance per cell ``R_th``
[K/W] to the coolant that keeps it at the cell's ``t_max_C`` (bisection; "adiabatic" where
no cooling is needed, "none" where even ``R_th`` -> 0 is not enough).
"""

import argparse
import dataclasses

import numpy as np

import hlevo
from hlevo.problem.config import changed
from hlevo.problem.parts import R_TH_MIN_K_W, Thermal


def peak_temperature(exp, accel, n_parallel, r_th, key="peak_cell_temperature_C"):
    """The design's peak cell temperature [degC] with ``R_th`` (None: adiabatic); ``key``
    names the cell (``eol_...``: the end-of-life one)."""
    thermal = dataclasses.replace(exp.thermal, r_th_K_W=r_th)
    return hlevo.simulate(dataclasses.replace(exp, thermal=thermal), accel,
                          n_parallel).metrics[key]


def r_th_needed(exp, accel, n_parallel, key):
    """The largest R_th [K/W] that keeps the design at t_max (None: adiabatic is enough;
    0: not even the smallest R_th the model allows, R_TH_MIN_K_W)."""
    t_max = exp.cell.t_max_C
    if peak_temperature(exp, accel, n_parallel, None, key) <= t_max:
        return None
    lo, hi = R_TH_MIN_K_W, 1e4  # peak temperature grows with R_th
    if peak_temperature(exp, accel, n_parallel, lo, key) > t_max:
        return 0.0
    for _ in range(60):
        mid = np.sqrt(lo * hi)
        ok = peak_temperature(exp, accel, n_parallel, mid, key) <= t_max
        lo, hi = (mid, hi) if ok else (lo, mid)
    return lo


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("paper")
    parser.add_argument("service")
    args = parser.parse_args()
    paper, service = hlevo.load_run(args.paper), hlevo.load_run(args.service)
    exp = service.experiment
    print(f"{'pick':<16} {'paper Np':>8} {'cells':>7} {'service Np':>10} {'cells':>7} "
          f"{'more':>7}   service cells at the paper pick's ||a||_2")
    front = service.front.sort_values("n_cells")
    for name in paper.picks.index.unique():
        p = paper.picks.loc[[name]].iloc[0]
        s = service.picks.loc[[name]].iloc[0] if name in service.picks.index else None
        reach = front[front["accel_norm"] >= p["accel_norm"]]
        at = (f"{int(reach['n_cells'].iloc[0]):,} (Np {int(reach['n_parallel'].iloc[0])})"
              if len(reach) else "none: beyond the service front")
        print(f"{name:<16} {int(p['n_parallel']):>8} {int(p['n_cells']):>7,} "
              + (f"{int(s['n_parallel']):>10} {int(s['n_cells']):>7,} "
                 f"{int(s['n_cells'] - p['n_cells']):>+7,}" if s is not None else " " * 27)
              + f"   {at}")
    thermal_only = changed(paper.experiment, {
        "cell.specific_heat_J_kgK": exp.cell.specific_heat_J_kgK, "cell.t_max_C": exp.cell.t_max_C,
        "thermal": dataclasses.asdict(exp.thermal or Thermal(25.0, 25.0)),
        "ageing": None if exp.ageing is None else dataclasses.asdict(exp.ageing)})
    print(f"\nR_th per cell to keep each paper pick at t_max = {exp.cell.t_max_C:g} degC "
          f"(from {thermal_only.thermal.t_start_C:g} degC, coolant "
          f"{thermal_only.thermal.t_coolant_C:g} degC, new and end-of-life cell):")
    for name in paper.picks.index.unique():
        row = int(paper.picks.loc[[name], "front_row"].iloc[0])
        n = int(paper.front.loc[row, "n_parallel"])
        accel = paper.accel(row)
        parts = []
        for cell, key in (("new", "peak_cell_temperature_C"),
                          ("end of life", "eol_peak_cell_temperature_C")):
            if key.startswith("eol") and thermal_only.ageing is None:
                continue
            adiabatic = peak_temperature(thermal_only, accel, n, None, key)
            need = r_th_needed(thermal_only, accel, n, key)
            parts.append(f"{cell}: adiabatic {adiabatic:5.1f} degC, " + (
                "no cooling needed" if need is None else
                f"not even R_th = {R_TH_MIN_K_W:g} K/W" if need == 0 else
                f"R_th <= {need:.3g} K/W"))
        print(f"  {name:<16} Np {n:>4}:  " + ";  ".join(parts))


if __name__ == "__main__":
    main()
