"""Progress on stderr, as the command line prints it: a run's generations and edge-stage
solves, many runs (a study's seeds, a sweep's points), the baseline's solves."""

from __future__ import annotations

import sys
import time

__all__ = ["ProgressPrinter", "SolvePrinter"]


class ProgressPrinter:
    """``on_progress`` of :func:`hlevo.run`, :func:`hlevo.studies.study.run_study` and the
    sweep: one updating line on a terminal; elsewhere a line at each tenth of the generations
    or runs (reached or passed), at each new failure and at the end, never one state twice.
    A progress without a count (an edge-stage solve) is a line of its own."""

    def __init__(self):
        self.tty = sys.stderr.isatty()
        self.shown, self.seen = None, (0, 0, False)  # the state last printed, last reported

    def __call__(self, progress) -> None:
        if hasattr(progress, "generations"):  # hlevo.search.explorer.Progress
            done, total, failed = progress.generation, progress.generations, 0
        elif hasattr(progress, "total"):  # hlevo.studies.jobs.JobProgress
            done, total, failed = progress.done + progress.failed, progress.total, progress.failed
        else:
            print(progress.line(), file=sys.stderr, flush=True)
            return
        line = progress.line()
        if self.tty:
            if self.shown != "end":  # the last line once, then a newline
                self.shown = "end" if done == total else None
                print(f"\r{line}", end="\n" if self.shown else "", file=sys.stderr, flush=True)
            return
        step = max(1, total // 10)
        mark = (done // step, failed, done == total)
        if (done % step == 0 or mark != self.seen) and mark != self.shown:
            print(line, file=sys.stderr, flush=True)
            self.shown = mark
        self.seen = mark


class SolvePrinter:
    """``on_solve`` of the baseline's methods: a line per NLP solve, with the time so far
    and, where the number of solves is known (the weighted sum's), the time to go at the
    mean pace so far."""

    def __init__(self):
        self.t0 = time.perf_counter()

    def __call__(self, k: int, total: int | None, solve) -> None:
        elapsed = time.perf_counter() - self.t0
        clock = (f"ETA {_clock(elapsed / k * (total - k))}" if total else
                 f"elapsed {_clock(elapsed)}")
        print(f"solve {k:>4}{f'/{total}' if total else ''}  w {solve.w:8.0e}  "
              f"start {solve.start[:24]:<24}  {solve.status:<28} {solve.iterations:>5} it "
              f"{solve.seconds:6.2f} s  Np {solve.n_parallel_continuous:7.3f}  {clock}",
              file=sys.stderr, flush=True)


def _clock(seconds: float) -> str:
    minutes, s = divmod(int(round(seconds)), 60)
    return f"{minutes // 60}:{minutes % 60:02d}:{s:02d}"
