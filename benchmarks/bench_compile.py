"""How long Numba takes to compile hlevo's kernels, counted by Numba's own compile events.

    python benchmarks/bench_compile.py [--repeat 3]

Each repeat is a new process with an empty Numba cache (``NUMBA_CACHE_DIR`` a new temporary
folder) that calls what a first ``hlevo run`` compiles: a population of NSGA-II's designs
(the arcs decoded and simulated in the batch kernel), the edge stage's designs, a lone one
(one block, on the calling thread) and one of their gradients (the tangent kernel), and one
design's profile, one after the other. It prints the seconds of each kernel's compilation
(its callees included) and their sum. A first ``hlevo run`` compiles the tangent kernel in
a process of its own while it compiles the batch kernel (``hlevo.search.edge.ahead``), so the
difference of a cold and a warm run (``bench_explore.py``, which moves by a second from
run to run) is about the batch kernel's alone.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile

CHILD = r"""
import collections, json, time
from numba.core import event

seconds, stack = collections.defaultdict(float), []


class Count(event.Listener):
    def on_start(self, ev):
        stack.append((time.perf_counter(), ev.data["dispatcher"]))

    def on_end(self, ev):
        t0, dispatcher = stack.pop()
        if not stack:  # a kernel called from Python: its callees' compilation counts in it
            seconds[dispatcher.py_func.__qualname__] += time.perf_counter() - t0


event.register("numba:compile", Count())
import numpy as np
import hlevo
from hlevo.search.explorer import CapsuleProblem

exp = hlevo.load_experiment(EXPERIMENT)
problem = CapsuleProblem(exp)
X = np.random.default_rng(0).random((40, problem.n_var))  # more than a kernel block
X[:, -1] = 40
problem.objectives_and_constraints(X)
U = problem.into_edge_space(X, 40)
problem.edge_evaluations(U)
problem.edge_evaluations(U[:1])  # a lone design: on the calling thread
problem.edge_gradient(U[0], exp.objectives.at_fixed_pack)
hlevo.simulate(exp, problem.space.accel(X[:1])[0], 40)
print(json.dumps(seconds))
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--experiment", default=os.path.join(
        os.path.dirname(__file__), "..", "experiments", "geneva_zurich.yaml"))
    args = parser.parse_args()
    code = CHILD.replace("EXPERIMENT", repr(os.path.abspath(args.experiment)))
    for i in range(args.repeat):
        with tempfile.TemporaryDirectory() as cache:
            out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                                 env=os.environ | {"NUMBA_CACHE_DIR": cache}, check=True)
        seconds = json.loads(out.stdout.strip().splitlines()[-1])
        parts = ", ".join(f"{name} {s:.2f}" for name, s in
                          sorted(seconds.items(), key=lambda kv: -kv[1]))
        print(f"run {i + 1}: compiled in {sum(seconds.values()):.2f} s ({parts})")


if __name__ == "__main__":
    main()
