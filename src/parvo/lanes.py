"""The threads that run a kernel's lanes (:func:`parvo.pipeline.in_lanes`).

A frame calls a few dozen kernels one after another, each split into lanes, one a thread,
and many take well under a millisecond. Waking a thread that sleeps on a lock can cost
50-200 microseconds (on a virtual machine, whose idle processor the host has to wake up),
so a pool whose threads sleep between kernels loses a good part of each one. Here each
thread of the pool waits for the next kernel by reading a shared word in compiled code,
without the GIL (:func:`parvo._kernels.wait_for_change`), for about ``SPIN_SECONDS`` after
its last one; only then does it sleep on a condition, until the next kernel wakes it. The
calling thread runs lane 0 itself and waits for the others' lanes the same way.

Lanes never depend on the thread that runs them, so images do not either. A pool serves one
kernel at a time: a kernel started while it is busy (from another thread of the user's, or
from within a lane) runs all its lanes on the calling thread.
"""

import os
import threading
import time
from contextlib import contextmanager

import numpy as np

#: How long an idle thread of the pool waits for the next kernel before it sleeps (read when
#: the pool is made, at the first kernel on more than one thread; 0: it sleeps at once).
SPIN_SECONDS = 0.002

_POOLS = {}  # threads -> LanePool
_SPINS = []  # [reads of a word in SPIN_SECONDS], measured once


def _spins():
    """How many reads of :func:`wait_for_change` take about ``SPIN_SECONDS``."""
    if not _SPINS:
        from ._kernels import wait_for_change

        word = np.zeros(1, np.int64)
        wait_for_change(word, 0, 1)  # compiled (or loaded) before it is timed
        n = 1 << 14
        t = time.perf_counter()
        wait_for_change(word, 0, n)
        t = max(time.perf_counter() - t, 1e-7)
        _SPINS.append(max(1000, int(n * SPIN_SECONDS / t)) if SPIN_SECONDS > 0 else 0)
    return _SPINS[0]


class LanePool:
    """``threads - 1`` threads that, with the calling thread, run the lanes of one kernel at
    a time (:meth:`run`)."""

    def __init__(self, threads):
        self.threads = threads
        self.spins = _spins()
        # posted[0]: the number of the last kernel posted; done[i, 0]: the last kernel lane i
        # finished (rows a cache line apart, each written by its own thread).
        self.posted = np.zeros(1, np.int64)
        self.done = np.zeros((threads, 8), np.int64)
        self.job = None
        self.errors = [None] * threads
        self.busy = threading.Lock()
        self.sleeping = 0  # threads asleep on ``posting``
        self.nudges = 0  # wake() calls that found threads asleep
        self.posting = threading.Condition()
        self.finishing = threading.Condition()
        for lane in range(1, threads):
            threading.Thread(target=self._serve, args=(lane,), daemon=True,
                             name=f"parvo-lane-{lane}").start()

    def run(self, kernel, args):
        """kernel(lane, threads, *args) for every lane, lane 0 on this thread. Returns False,
        having run nothing, if the pool is running another kernel. Every lane has ended
        before an error of one is raised (lane 0's first)."""
        from ._kernels import publish, wait_for_change

        if not self.busy.acquire(blocking=False):
            return False
        try:
            self.job = (kernel, args)
            number = int(self.posted[0]) + 1
            with self.posting:
                publish(self.posted, number)
                self.posting.notify_all()
            try:
                kernel(0, self.threads, *args)
            finally:
                for lane in range(1, self.threads):
                    done = self.done[lane, :1]
                    if done[0] != number and not wait_for_change(done, number - 1, self.spins):
                        with self.finishing:
                            self.finishing.wait_for(lambda: done[0] == number)
                self.job = None
            for err in self.errors:
                if err is not None:
                    raise err
        finally:
            self.errors = [None] * self.threads  # (for the next kernel; no tracebacks kept)
            self.busy.release()
        return True

    def wake(self):
        """Wake the threads that sleep, to wait for work (a kernel soon to come) as they do
        after one: waking takes them longer than many kernels take."""
        if self.sleeping and not _RESTING[0]:
            with self.posting:
                self.nudges += 1
                self.posting.notify_all()

    def _serve(self, lane):
        from ._kernels import publish, wait_for_change

        seen = 0
        while True:
            spins = 0 if _RESTING[0] else self.spins
            if not wait_for_change(self.posted, seen, spins):
                with self.posting:
                    nudges = self.nudges
                    self.sleeping += 1
                    self.posting.wait_for(lambda: self.posted[0] != seen
                                          or self.nudges != nudges)
                    self.sleeping -= 1
                if self.posted[0] == seen:
                    continue  # woken by wake(): wait for the kernel
            seen = int(self.posted[0])
            kernel, args = self.job
            try:
                kernel(lane, self.threads, *args)
            except BaseException as err:  # raised by the thread that posted the kernel
                self.errors[lane] = err
            del kernel, args
            publish(self.done[lane, :1], seen)
            with self.finishing:
                self.finishing.notify_all()


def lane_pool(threads):
    """The pool of ``threads`` lanes (``threads - 1`` threads besides the caller's), made
    once."""
    if threads not in _POOLS:
        _POOLS[threads] = LanePool(threads)
    return _POOLS[threads]


@contextmanager
def resting():
    """Within the block, the pools' threads sleep as soon as their kernel ends, rather than
    wait for the next: for Python code that calls kernels now and then (a NumPy shader's),
    between which a waiting thread would only take power and the core's resources from the
    thread beside it. (Nested blocks, and blocks of several threads, end when the last does.)"""
    with _RESTING_LOCK:
        _RESTING[0] += 1
    try:
        yield
    finally:
        with _RESTING_LOCK:
            _RESTING[0] -= 1


_RESTING = [0]  # how many resting() blocks are open
_RESTING_LOCK = threading.Lock()


def wake(threads):
    """:meth:`LanePool.wake` on the pool of ``threads`` lanes, if there is one."""
    pool = _POOLS.get(threads)
    if pool is not None and threads > 1:
        pool.wake()


def _forget_pools():
    # A process forked from this one has none of its threads.
    _POOLS.clear()


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_pools)
