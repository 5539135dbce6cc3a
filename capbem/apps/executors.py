"""Where the points of a regime map run: in this process, in a local process pool, or on a Dask cluster.

Each executor takes a module-level ``task(scene, *point)`` (picklable by
reference) and yields its results as they finish; :class:`Progress` is the
one-line report on a terminal.
"""

import concurrent.futures as cf
import contextlib
import math
import multiprocessing
import os
import signal
import sys
import threading
import time

from capbem.apps.output import MissingDependency
from capbem.errors import CapbemError

__all__ = ["results", "Progress"]


def _serial(task, scene, points):
    for p in points:
        yield task(scene, *p)


@contextlib.contextmanager
def _terminate_as_exit():
    """While points run, SIGTERM raises SystemExit(143) here instead of killing this process at once.

    The default action leaves a pool's workers waiting forever on their queue
    (they hold both of its ends) and drops the finished points not yet written;
    raised here, the exit shuts the pool down, so the workers end with this
    process, and the finished points are written.
    """
    received = []  # the signal, for _exit_if_terminated
    if threading.current_thread() is not threading.main_thread():
        yield received
        return

    def terminated(signum, frame):
        received.append(signum)
        raise SystemExit(128 + signum)

    previous = signal.signal(signal.SIGTERM, terminated)
    try:
        yield received
    finally:
        signal.signal(signal.SIGTERM, previous)


def _exit_if_terminated(received):
    """Exit for a SIGTERM whose SystemExit was swallowed: a handler that runs inside a finaliser (``__del__``)
    or a callback raises there, and Python only prints "Exception ignored" and goes on with the points."""
    if received:
        raise SystemExit(128 + received[0])


def _pool(task, scene, points, workers):
    ctx = multiprocessing.get_context("spawn")
    with cf.ProcessPoolExecutor(max_workers=workers, mp_context=ctx) as ex:
        futures = [ex.submit(task, scene, *p) for p in points]
        try:
            for f in cf.as_completed(futures):
                yield f.result()
        finally:
            for f in futures:
                f.cancel()


#: How often one map point is resubmitted after the worker running it died (or its future was lost).
LOST_RETRIES = 3


def _lost(exc):
    """Whether a Dask future failed because its worker died or its data was lost, not in the task itself."""
    from distributed import CancelledError
    from distributed.scheduler import KilledWorker

    return isinstance(exc, (KilledWorker, CancelledError))


def _dask(task, scene, points, address):
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise MissingDependency("--scheduler needs Dask distributed: pip install 'capbem[cluster]'") from None
    try:
        client = Client(address, timeout="20s")
    except (OSError, TimeoutError) as exc:
        raise CapbemError(f"cannot reach the Dask scheduler at {address}: {exc}") from None
    except ValueError as exc:  # not an address at all: 'host', 'http://...'
        raise CapbemError(f"--scheduler {address!r} is not a Dask scheduler address ({exc}); give one as "
                          "tcp://host:port") from None

    def finished():
        # The scene goes with every task (it is small), not scattered once: a scattered copy dies with the
        # workers holding it. A task whose worker dies is rescheduled by Dask itself; one that still comes
        # back lost (KilledWorker after the scheduler's allowed failures, or cancelled) is resubmitted here,
        # so a worker death loses no point.
        try:
            which = {}
            for p in points:
                which[client.submit(task, scene, *p, pure=False)] = (p, 0)
            ac = as_completed(list(which))
            try:
                for f in ac:
                    p, tries = which.pop(f)
                    try:
                        value = f.result()
                    except Exception as exc:
                        if not _lost(exc) or tries >= LOST_RETRIES:
                            raise
                        again = client.submit(task, scene, *p, pure=False)
                        which[again] = (p, tries + 1)
                        ac.add(again)
                        continue
                    yield value
            finally:
                client.cancel(list(which))
        finally:
            client.close()

    return finished()


def results(task, scene, points, workers=None, scheduler=None):
    """A generator of ``task(scene, *p)`` for every p in ``points``, in the order they finish.

    ``scheduler`` (a Dask address) wins over ``workers`` (local processes,
    default ``os.cpu_count()``; 1, or a single point, runs in this process).
    """
    if workers is None:
        workers = os.cpu_count() or 1
    if scheduler:
        return _until_terminated(_dask(task, scene, points, scheduler))
    if workers > 1 and len(points) > 1:
        return _until_terminated(_pool(task, scene, points, min(workers, len(points))))
    return _until_terminated(_serial(task, scene, points))


def _until_terminated(finished):
    """The values of ``finished`` (an executor's generator) while SIGTERM raises SystemExit(143) here.

    Raised inside ``finished`` or around it, the exit closes it: a pool shuts down with its workers, and
    the caller writes the finished points. A signal whose SystemExit was swallowed is caught up with after
    the next point (:func:`_exit_if_terminated`).
    """
    with _terminate_as_exit() as received:
        try:
            for value in finished:
                _exit_if_terminated(received)
                yield value
            _exit_if_terminated(received)
        finally:
            finished.close()


class Progress:
    """A one-line progress report on stderr, only when it is a terminal."""

    def __init__(self, total, done):
        self.total, self.done, self.failed, self.t0 = total, done, 0, time.monotonic()
        self.start = done
        self.on = sys.stderr.isatty()

    def point(self, ok):
        self.done += 1
        self.failed += not ok
        if self.on:
            el = time.monotonic() - self.t0
            rate = (self.done - self.start) / el if el > 0 else 0.0
            left = (self.total - self.done) / rate if rate > 0 else math.inf
            eta = f", ~{left:.0f} s left" if math.isfinite(left) else ""
            sys.stderr.write(f"\rcapbem map: {self.done}/{self.total} points, {self.failed} failed, "
                             f"{el:.0f} s{eta}   ")
            sys.stderr.flush()

    def close(self):
        if self.on:
            sys.stderr.write("\n")
            sys.stderr.flush()
