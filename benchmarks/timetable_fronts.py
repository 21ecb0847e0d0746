"""What sizes the smallest pack of a timetable: each run's smallest feasible pack, its
day and life, and the best ||a||_2 at grid pack sizes, across runs (seeds or variants).

    python benchmarks/timetable_fronts.py RUN [RUN ...] [--grid 105,120,150,200,300] [--seeds]
        [--reference EPSILON_RUN]

Each RUN a finished run folder of a timetable experiment (its front.csv); ``--seeds``: the
runs are seeds of one experiment, and their spread at each grid Np is printed.
``--reference``: an epsilon-constraint reference of the same experiment (``hlevo baseline
EXPERIMENT --method epsilon --np ...``): at each of its Np, its ||a||_2 and each run's best
with at most as many strings, as a share of it (the Done-when of issue 39: >= 99.5 %).
"""

import argparse

import hlevo

COLUMNS = (("n_parallel", "Np", "{:.0f}"), ("n_cells", "cells", "{:,.0f}"),
           ("accel_norm", "||a||_2", "{:.2f}"), ("day_soc_min", "SoC min", "{:.3f}"),
           ("day_t_peak_C", "T peak", "{:.1f}"), ("charge_min_needed", "charge min", "{:.1f}"),
           ("grid_kWh_per_day", "kWh/day", "{:,.0f}"),
           ("eol_min_cell_voltage_V", "aged V min", "{:.3f}"),
           ("eol_capacity_fraction", "q end", "{:.3f}"),
           ("eol_resistance_factor", "r end", "{:.2f}"))


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("runs", nargs="+")
    parser.add_argument("--grid", default="105,120,150,200,300")
    parser.add_argument("--seeds", action="store_true")
    parser.add_argument("--reference")
    args = parser.parse_args()
    grid = [int(n) for n in args.grid.split(",")]
    print("smallest feasible pack of each run:")
    print(f"{'run':<28}" + "".join(f"{h:>12}" for _, h, _ in COLUMNS))
    best = {}
    for path in args.runs:
        run = hlevo.load_run(path)
        front = run.front[run.front["feasible"]]
        row = front.loc[front["n_parallel"].idxmin()]
        print(f"{run.path.name:<28}" + "".join(
            f"{fmt.format(row[key]) if key in row else '-':>12}" for key, _, fmt in COLUMNS))
        best[run.path.name] = [front.loc[front["n_parallel"] <= n, "accel_norm"].max()
                               for n in grid]
    print("\nbest ||a||_2 [m/s^2] with at most Np strings:")
    print(f"{'run':<28}" + "".join(f"{'Np ' + str(n):>10}" for n in grid))
    for name, values in best.items():
        print(f"{name:<28}" + "".join(f"{v:>10.2f}" for v in values))
    if args.seeds:
        spread = [100 * (max(v) / min(v) - 1) for v in zip(*best.values())]
        print(f"{'spread (max / min - 1)':<28}" + "".join(f"{s:>9.2f}%" for s in spread))
    if args.reference:
        against(args.reference, args.runs)


def against(reference: str, runs: list[str]):
    """Each run's best ||a||_2 with at most Np strings as a share of the reference's at Np,
    at each Np the reference flies (and its smallest feasible pack beside each run's)."""
    loaded = hlevo.load_run(reference)
    ref = loaded.front[loaded.front["feasible"]].sort_values("n_parallel")
    grid = [int(n) for n in ref["n_parallel"]]
    none = ", ".join(str(n) for n in loaded.info.get("without_design", ())) or "none"
    print(f"\nshare of the reference {reference} (smallest feasible Np {grid[0]}; "
          f"Np without a feasible design: {none}):")
    print(f"{'run':<28}{'smallest':>9}" + "".join(f"{'Np ' + str(n):>9}" for n in grid))
    print(f"{'reference ||a||_2':<28}{grid[0]:>9}" + "".join(f"{v:>9.3f}"
                                                           for v in ref["accel_norm"]))
    for path in runs:
        run = hlevo.load_run(path)
        front = run.front[run.front["feasible"]]
        shares = [100 * front.loc[front["n_parallel"] <= n, "accel_norm"].max() / v
                  for n, v in zip(grid, ref["accel_norm"])]
        print(f"{run.path.name:<28}{int(front['n_parallel'].min()):>9}"
              + "".join(f"{s:>8.2f}%" for s in shares))


if __name__ == "__main__":
    main()
