"""Processes forked from a run: the one way hlevo forks its children (the edge stage's
solving processes, the process that compiles ahead, the figures drawn beside a report).

A child is forked with this process's data as it is: nothing is pickled. Around the fork
(:func:`forking`; :func:`start` forks a task) what is buffered on stdout and stderr is
written first (the child would write it again) and Ctrl-C is held back; the child first
runs :func:`forked_init`, from
which on Ctrl-C is its parent's to answer, and it ends with its parent. Where the system
cannot fork, or this process may have no children (a daemon, such as a
``multiprocessing.Pool`` worker), :func:`can_fork` says so, and the callers do the work
in this process instead.

Ctrl-C as a request to stop between two units of work (generations, solves, the writing
of a run folder): :func:`stop_on_sigint`.
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing
import os
import signal
import sys
import warnings
from collections.abc import Callable

__all__ = ["StopRequest", "can_fork", "forked_init", "forking", "start", "stop_on_sigint"]

#: Linux's prctl option that signals a process when its parent ends.
_PR_SET_PDEATHSIG = 1


def can_fork() -> bool:
    """Whether this process can fork children: the system can, and it is no daemon."""
    return ("fork" in multiprocessing.get_all_start_methods()
            and not multiprocessing.current_process().daemon)


@contextlib.contextmanager
def forking():
    """Around forking a child that runs :func:`forked_init` first: what is buffered here is
    written first, and Ctrl-C is held back until the child ignores it (one that came before
    would end the child, not the work of this process)."""
    sys.stdout.flush()
    sys.stderr.flush()
    blocked = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        with warnings.catch_warnings():  # (Python >= 3.12, for the kernel's idle pool
            # threads: the children are single-threaded and use no pool)
            warnings.filterwarnings("ignore", r"This process .* is multi-threaded",
                                    DeprecationWarning)
            yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, blocked)


def forked_init(parent: int, initializer: Callable[[], None] | None = None) -> None:
    """A forked child's set-up, before its work: Ctrl-C is ignored (its parent, pid
    ``parent``, answers it and ends its children), the child ends with its parent (one
    killed leaves no child working), and then ``initializer()``."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})  # (blocked while forked)
    try:
        ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    except (AttributeError, OSError):  # not Linux (a pool's worker ends at its next task)
        pass
    if os.getppid() != parent:  # it ended before the line above
        os._exit(1)
    if initializer is not None:
        initializer()


def start(task: Callable[..., object], *args, initializer: Callable[[], None] | None = None,
          name: str | None = None) -> multiprocessing.Process:
    """A daemon child forked now that runs :func:`forked_init` (with ``initializer``) and
    then ``task(*args)``; the caller joins it (or ends it)."""
    child = multiprocessing.get_context("fork").Process(
        target=_run, args=(os.getpid(), initializer, task, args), name=name, daemon=True)
    with forking():
        child.start()
    return child


def _run(parent: int, initializer: Callable[[], None] | None, task: Callable[..., object],
         args: tuple) -> None:
    forked_init(parent, initializer)
    task(*args)


class StopRequest:
    """Ctrl-C as a request to stop between two units of work (generations, solves): the
    first SIGINT sets ``requested``, a second one interrupts at once."""

    def __init__(self):
        self.requested = False

    def __call__(self, signum, frame):
        if self.requested:
            raise KeyboardInterrupt
        self.requested = True


@contextlib.contextmanager
def stop_on_sigint():
    """A :class:`StopRequest` installed as the SIGINT handler while the block runs (none
    outside the main thread, where signals cannot be handled)."""
    stop = StopRequest()
    try:
        previous = signal.signal(signal.SIGINT, stop)
    except ValueError:
        previous = None
    try:
        yield stop
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
