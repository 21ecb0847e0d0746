"""Issue 39's Done-when checks on a finished timetable run: the days of the smallest pack,
the O1 and knee picks and the largest pack as ``hlevo export --day`` writes them, against the
pure-Python day of the specification (tests/naive.py) flown with the run's own
accelerations; and BLAST-Lite itself, in its own environment (.venv-blast), on each
exported day with the cell file's model, against the run's end-of-life factors.

    python benchmarks/timetable_checks.py RUN

Prints the largest differences (SoC, temperature [K], current [A]) and the shares.
"""

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

import hlevo

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
from naive import day_naive  # noqa: E402
from test_day import _BLAST, BLAST_PYTHON  # noqa: E402


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("run")
    args = parser.parse_args()
    run = hlevo.load_run(args.run)
    exp, front = run.experiment, run.front
    rows = {"smallest": int(front["n_parallel"].idxmin()), "O1": run.row("O1"),
            "knee": run.row("knee"), "largest": int(front["n_parallel"].idxmax())}
    print(f"{run.path}: the exported day against the specification's, and BLAST-Lite "
          f"({exp.cell.ageing_model}, energy throughput conserved, {exp.life.years:g} years) "
          "on it")
    print(f"{'design':<10}{'Np':>5}{'|dSoC|':>11}{'|dT| [K]':>11}{'|dI| [A]':>11}"
          f"{'q run':>9}{'q BLAST':>9}{'share':>9}{'r run':>8}{'r BLAST':>9}{'share':>9}")
    with tempfile.TemporaryDirectory() as tmp:
        for name, row in rows.items():
            out = Path(tmp) / f"{name}.csv"
            subprocess.run([sys.executable, "-m", "hlevo.cli", "export", str(run.path),
                            "--design", str(row), "--day", "--out", str(out)], check=True,
                           capture_output=True)
            kernel = pd.read_csv(out)
            n_parallel, n_series = (int(front.loc[row, k]) for k in ("n_parallel", "n_series"))
            naive = pd.DataFrame(day_naive(exp, run.accel(row), n_parallel, n_series),
                                 columns=kernel.columns)
            assert len(naive) == len(kernel) and (naive["phase"] == kernel["phase"]).all()
            diff = [np.abs(naive[k] - kernel[k]).max()
                    for k in ("soc", "cell_temperature_C", "cell_current_A")]
            path = Path(tmp) / f"{name}.npz"
            np.savez(path, t=kernel["time_s"].to_numpy(), soc=kernel["soc"].to_numpy(),
                     T=kernel["cell_temperature_C"].to_numpy(),
                     model=np.array(exp.cell.ageing_model))
            proc = subprocess.run([str(BLAST_PYTHON), "-c", _BLAST,
                                   json.dumps({name: (str(path), exp.life.years)})],
                                  check=True, capture_output=True, text=True)
            days, q, r = (np.array(v) for v in json.loads(proc.stdout)[name])
            qb, rb = (np.interp(exp.life.years, days / 365, v) for v in (q, r))
            qr, rr = front.loc[row, "eol_capacity_fraction"], front.loc[row,
                                                                        "eol_resistance_factor"]
            print(f"{name:<10}{n_parallel:>5}{diff[0]:>11.2e}{diff[1]:>11.2e}{diff[2]:>11.2e}"
                  f"{qr:>9.4f}{qb:>9.4f}{100 * qr / qb:>8.2f}%{rr:>8.3f}{rb:>9.3f}"
                  f"{100 * rr / rb:>8.2f}%")


if __name__ == "__main__":
    main()
