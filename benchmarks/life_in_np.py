"""One front design of a timetable run flown at other pack sizes: whether it flies its day
and its years, and its ten-year capacity by hlevo's kernel and by BLAST-Lite itself (in
its own environment, .venv-blast), with and without BLAST-Lite's energy-throughput
conservation (hlevo's life conserves it).

    python benchmarks/life_in_np.py RUN --design-np 202 --np 202,203,204,205
"""

import argparse
import json
import subprocess
import tempfile
from pathlib import Path

import numpy as np

import hlevo
from hlevo.model import forward

ROOT = Path(__file__).resolve().parents[1]
BLAST_PYTHON = ROOT / ".venv-blast" / "bin" / "python"
_BLAST = """
import json, sys, numpy as np
from blast import models
out = {}
for name, (path, model, years) in json.loads(sys.argv[1]).items():
    d, out[name] = np.load(path), []
    for conserve in (True, False):
        cell = getattr(models, model)()
        cell.simulate_battery_life({"Time_s": d["t"], "SOC": d["soc"], "Temperature_C": d["T"]},
                                   threshold_time=years, is_conserve_energy_throughput=conserve)
        out[name].append(float(np.interp(years, np.array(cell.stressors["t_days"]) / 365,
                                         cell.outputs["q"])))
print(json.dumps(out))
"""


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("run")
    parser.add_argument("--design-np", type=int, required=True,
                        help="the front design of this Np (the fastest if several)")
    parser.add_argument("--np", required=True, help="the pack sizes to fly it at")
    args = parser.parse_args()
    run = hlevo.load_run(args.run)
    exp, front = run.experiment, run.front
    rows = front.index[front["n_parallel"] == args.design_np]
    row = int(front.loc[rows, "accel_norm"].idxmax())
    accel, years = run.accel(row), exp.life.years
    print(f"{run.path}: the front design at Np {args.design_np} (||a||_2 "
          f"{front.loc[row, 'accel_norm']:.3f} m/s^2) at other pack sizes, "
          f"{exp.cell.ageing_model}, {years:g} years")
    print(f"{'Np':>5}{'flies':>7}{'SoC swing':>12}{'q kernel':>10}{'q BLAST':>9}"
          f"{'q BLAST, not conserved':>24}")
    with tempfile.TemporaryDirectory() as tmp:
        results, ask = {}, {}
        for n in (int(v) for v in args.np.split(",")):
            m = forward.evaluate(exp, accel[None], n).metrics
            s = forward.day_series(exp, accel, n).series
            path = Path(tmp) / f"{n}.npz"
            np.savez(path, t=s["time_s"].to_numpy(), soc=s["soc"].to_numpy(),
                     T=s["cell_temperature_C"].to_numpy())
            ask[str(n)] = (str(path), exp.cell.ageing_model, years)
            results[n] = (bool(m["feasible"][0]), s["soc"].max() - s["soc"].min(),
                          float(m["eol_capacity_fraction"][0]))
        proc = subprocess.run([str(BLAST_PYTHON), "-c", _BLAST, json.dumps(ask)], check=True,
                              capture_output=True, text=True)
        blast = json.loads(proc.stdout)
    for n, (flies, dod, q) in results.items():
        kept, free = blast[str(n)]
        print(f"{n:>5}{'yes' if flies else 'no':>7}{dod:>12.5f}{q:>10.4f}{kept:>9.4f}{free:>24.4f}")


if __name__ == "__main__":
    main()
