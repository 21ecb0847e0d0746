"""A gradient reference's wall time on W workers, from its task graph and its own solves.

    python benchmarks/eps_schedule.py RUN [--workers 1,2,16]

RUN is a finished ``hlevo baseline --method epsilon`` folder; its ``solves.csv`` has every
solve's start and seconds. The task graph (``hlevo.runs.gradient.solve_plan``) has three parts:

1. the search for the grid's smallest pack (starts ``min cells``), serial, before the rest;
2. the independent solves (the constant starts and the starts from ``--start-from``'s
   designs at every grid ``Np``), on the workers, each as soon as one is free, in the
   plan's order (Dask's list scheduling);
3. the chain: at each ``Np``, in order, the start from the best design of the ``Np`` below
   (``Np N's best``), which waits for that ``Np``'s other solves; serial.

Each solve is taken at the seconds it took in RUN. Prints the time of each part and the
expected wall time for each number of workers, with the lower bound of part 2 (its longest
solve, or its total over the workers).
"""

import argparse
import heapq
from pathlib import Path

import pandas as pd


def makespan(seconds, workers: int) -> float:
    """List scheduling in the given order: each task on the first worker that is free."""
    free = [0.0] * workers
    for s in seconds:
        heapq.heappush(free, heapq.heappop(free) + s)
    return max(free)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("run", type=Path)
    parser.add_argument("--workers", default="1,2,16")
    args = parser.parse_args()
    log = pd.read_csv(args.run / "solves.csv")
    start = log["start"].astype(str)
    search = log[start == "min cells"]
    chain = log[start.str.match(r"Np \d+'s best")]
    independent = log.drop(index=search.index.union(chain.index))
    parts = {"search for the smallest pack (serial)": search, "independent solves": independent,
             "chain from the Np below (serial)": chain}
    for label, part in parts.items():
        print(f"{label:<40}{len(part):>4} solves  {part.seconds.sum():8.0f} s of solving")
    serial = search.seconds.sum() + chain.seconds.sum()
    longest = independent.seconds.max()
    print(f"{'workers':>8}  {'expected wall [s]':>18}  {'lower bound [s]':>16}")
    for w in (int(x) for x in args.workers.split(",")):
        bound = serial + max(longest, independent.seconds.sum() / w)
        print(f"{w:>8}  {serial + makespan(independent.seconds, w):>18.0f}  {bound:>16.0f}")


if __name__ == "__main__":
    main()
