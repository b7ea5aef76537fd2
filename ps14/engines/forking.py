"""Worker processes for the plane engine: a frame's tiles shared out between forked copies of
this process, which write their rows into shared staging memory for this process to copy into
the (private) result.

Why processes and not threads: a tile is hundreds of short numpy calls, and two threads pass the
GIL back and forth between them more than their loops overlap (chapter listing, 1024x1024, r200,
2-core machine: one thread 172 ms, two threads 222 ms a frame). Two processes each running the
whole frame alone took 172 ms each side by side, so the loops themselves scale; a fork per frame
ran the frame in about 100 ms.

A fork per frame (not a standing pool) because the child then has the job as it is (the traced
program, textures, input arrays of any size, the sampler caches) without copying or pickling
anything: memory is shared copy-on-write, and only what the child writes is copied. Its cost, the
fork and the pages either side then writes, measured 2-4 ms and about 2,000 page faults a frame.

The fork is only taken where it is safe and pays (:func:`workers_for`):

- on Linux (``os.fork`` and anonymous shared ``mmap``; macOS system libraries are not fork-safe);
- when this process runs one Python thread and no more OS threads than it had when this module
  was imported (:data:`BASELINE_THREADS`; the first public name of ``ps14`` a program uses, or the
  first engine, imports it; ``ps14 check`` never does, and so runs without numpy): a fork copies
  only the calling thread, and a lock another thread holds (in numba's, OpenImageIO's or the
  caller's threads) would stay locked in the child forever. The threads already there at import
  are normally numpy's OpenBLAS pool (numpy starts it when it is imported; OpenBLAS stops and
  restarts it around a fork with ``pthread_atfork``); native threads some other library started
  before then are counted with them, and cannot be told apart. A process that has started threads
  since runs its frames in one process;
- for frames of at least :data:`MIN_SPANS` tiles.

A child that fails in any way (an exception, a signal, a failed fork, or reaped by another
waiter) has its tiles run again by the parent, so that an error is raised here (the parent's own
tiles run first, so where several tiles would fail, the error may be another tile's than in one
process); the results never depend on the number of processes.
"""

from __future__ import annotations

import gc
import mmap
import os
import signal
import sys
import threading
import time
import warnings
from collections.abc import Callable, Iterator, Sequence
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

from ps14.diagnostics import PS14Error
from ps14.outputs import HeldSignals


def processes_setting() -> int:
    """Processes per frame at most, where the caller does not say (``processes=`` of
    :func:`ps14.run`): ``$PS14_PROCESSES`` (a whole number >= 1; anything else is a clear error),
    default the usable CPUs, at most 8. Read for each frame large enough to share
    (:func:`workers_for`)."""
    text = os.environ.get("PS14_PROCESSES", "").strip()
    if text:
        if not text.isdigit() or int(text) < 1:
            raise PS14Error(f"PS14_PROCESSES={text!r}: give a whole number of processes, 1 or more")
        return int(text)
    try:
        cpus = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cpus = os.cpu_count() or 1
    return max(1, min(cpus, 8))


#: Frames of fewer tiles run in one process: a fork and its page faults cost about a tile's time
#: (BENCHMARKS.md, "numpy engine: one process against two"), and the child's first tiles refill
#: caches of its own.
MIN_SPANS = 4

T = TypeVar("T")


def os_threads() -> int | None:
    """The number of OS threads of this process (Linux's ``/proc``), or None where unknown."""
    try:
        with open("/proc/self/status", "rb") as f:
            for line in f:
                if line.startswith(b"Threads:"):
                    return int(line.split()[1])
    except (OSError, ValueError, IndexError):
        return None
    return None


#: This process's OS threads when the module was imported (after numpy, which it imports, so
#: numpy's BLAS pool is counted, and whatever native threads had started before).
BASELINE_THREADS = os_threads()


def workers_for(spans: int, processes: int | None = None) -> int:
    """How many processes (this one included) should share a frame of ``spans`` tiles: 1 unless
    every condition of the module docstring holds (and children can be waited for: not where
    SIGCHLD is ignored, which reaps them unasked)."""
    if spans < MIN_SPANS or not sys.platform.startswith("linux") or not hasattr(os, "fork"):
        return 1  # (before the setting: small jobs, a pixel at a time say, skip reading it)
    chosen = processes is not None or bool(os.environ.get("PS14_PROCESSES", "").strip())
    want = processes_setting() if processes is None else max(1, processes)
    if want <= 1:
        return 1
    if not chosen:
        # Nobody asked for a number: take as many processes as the machine has had cores to spare
        # (a second process on a core another program keeps busy only adds the fork's cost). A
        # core counts when three quarters of it were spare: a child sharing its core with another
        # program still runs half the time, which must not read as a free core.
        spare = spare_cores(want)
        if spare is not None:
            want = max(1, min(want, int(spare + 0.25)))
            if want <= 1:
                return 1
    now = os_threads()
    if now is None or BASELINE_THREADS is None or now > BASELINE_THREADS or threading.active_count() != 1:
        return 1
    if signal.getsignal(signal.SIGCHLD) == signal.SIG_IGN:
        return 1
    return min(want, spans // 2)


def cpu_sample() -> tuple[float, float, int, int] | None:
    """(wall seconds, this process's CPU seconds with its reaped children's, idle jiffies, all
    jiffies) now, from ``/proc/stat``; None where that is not readable (not Linux)."""
    try:
        with open("/proc/stat", "rb") as f:
            fields = [int(v) for v in f.readline().split()[1:9]]
    except (OSError, ValueError):
        return None
    if len(fields) < 5:
        return None
    t = os.times()
    own = t.user + t.system + t.children_user + t.children_system
    return time.perf_counter(), own, fields[3] + fields[4], sum(fields)


def spare_from(before: tuple[float, float, int, int], after: tuple[float, float, int, int],
               cpus: int) -> float | None:
    """Cores this process had to spare between two :func:`cpu_sample` readings: the machine's idle
    share times ``cpus``, plus the cores this process itself kept busy (it would have them again);
    None over less than 20 ms (``/proc/stat`` counts in 10 ms jiffies)."""
    wall, total = after[0] - before[0], after[3] - before[3]
    if wall < 0.02 or total <= 0:
        return None
    return (after[2] - before[2]) / total * cpus + (after[1] - before[1]) / wall


#: The last :func:`cpu_sample` (taken at import, then at every frame :func:`spare_cores` judges).
_LAST_SAMPLE: list[tuple[float, float, int, int]] = []


def spare_cores(cpus: int) -> float | None:
    """:func:`spare_from` over the time since the previous call (since ``import ps14`` at first),
    for a machine of ``cpus`` usable cores; None where unknown."""
    now = cpu_sample()
    if now is None:
        return None
    before = _LAST_SAMPLE[0] if _LAST_SAMPLE else None
    _LAST_SAMPLE[:] = [now]
    return None if before is None else spare_from(before, now, cpus)


def shared_empty(shape: tuple[int, ...], dtype: Any) -> NDArray[Any]:
    """An array in anonymous shared memory (zero-filled): a forked child's writes to it are the
    parent's. The mapping lives as long as the array or a view of it."""
    dt = np.dtype(dtype)
    count = int(np.prod(shape, dtype=np.int64))
    buf = mmap.mmap(-1, max(count * dt.itemsize, 1), flags=mmap.MAP_SHARED | mmap.MAP_ANONYMOUS)
    return np.frombuffer(buf, dtype=dt, count=count).reshape(shape)


def run_shared(items: Sequence[T], run: Callable[[T, bool], None], workers: int) -> list[T]:
    """``run(item, in_child)`` for every item, ``workers`` processes at once (this one and
    ``workers - 1`` children forked here). Returns the items children completed (their results are
    in that shared memory); every other item ran here (``in_child`` False).

    Items are handed out one at a time, in order, to whichever process is free: each process
    takes the next item from a pipe filled before the fork (a read of one token from a pipe is
    atomic on Linux). So a process that the machine gives less time (another program busy on
    the other core) simply completes fewer items; and when the pipe is empty this process waits for
    the items children still hold about as long as it takes for one of its own, then runs what is
    still open itself and stops the children. So a starved or failed child never holds a frame up
    for longer than about one item of this process's own, and the results never depend on who ran
    what.

    A child must write its results to shared memory (:func:`shared_empty`); what it changes
    elsewhere is lost. It marks each item it completes in a shared array; an item a child held
    without completing runs here (``in_child`` False), so that its exception, if any, is raised
    here."""
    if workers <= 1 or len(items) < 2:
        for item in items:
            run(item, False)
        return []
    # Tokens of one or more consecutive items, at most _MAX_TOKENS of them so that the pipe holds
    # them all before the fork (its default capacity is 64 KiB; a token is 4 bytes).
    per = -(-len(items) // _MAX_TOKENS)
    groups = [range(k, min(k + per, len(items))) for k in range(0, len(items), per)]
    # who[g]: 0 not completed, j the child j (1-based) or `workers` this process completed group g.
    who = shared_empty((len(groups),), np.uint8)
    read_end, write_end = os.pipe()
    children: dict[int, int] = {}
    try:
        os.write(write_end, np.arange(len(groups), dtype="<u4").tobytes())
        os.close(write_end)
        write_end = -1
        for j in range(1, workers):
            pid = _fork(children, j)
            if pid == 0:  # pragma: no cover - the child's coverage is not collected
                code = 1
                try:
                    # No collection here: a cycle's finalizer (a temporary file's, say) would run
                    # in the child too.
                    gc.disable()
                    for g in _tokens(read_end):
                        for i in groups[g]:
                            run(items[i], True)
                        who[g] = j
                    code = 0
                finally:
                    # No atexit handlers, no flushing of buffers the parent also holds.
                    os._exit(code)
            # (pid None: the fork failed, EAGAIN or ENOMEM; the others take its share.)
        t0, ran = time.perf_counter(), 0
        for g in _tokens(read_end):
            for i in groups[g]:
                run(items[i], False)
            who[g] = workers
            ran += 1
        # The pipe is empty: what is left are the groups children hold. Wait for them about as long
        # as this process takes for a group of its own, then run what is still open here: a child
        # the machine starves (another program busy on its core) never holds the frame up for
        # longer than that, nor does one that failed (its open group runs here, raising its error).
        mine: set[int] = set()
        if children:
            deadline = time.perf_counter() + (time.perf_counter() - t0) / max(ran, 1)
            while time.perf_counter() < deadline and not who.all():
                time.sleep(0.0002)
            for g in np.flatnonzero(who == 0).tolist():
                for i in groups[g]:
                    run(items[i], False)
                mine.add(g)
        # Every group is complete: stop the children (one may still be on a group run here again),
        # then read what they marked; their exit makes their writes visible here.
        _stop(children)
        done: list[T] = []
        for g, j in enumerate(who.tolist()):
            if g in mine or j == workers:
                continue
            if j == 0:  # (cannot happen: every open group ran here above)
                for i in groups[g]:
                    run(items[i], False)
            else:
                done += [items[i] for i in groups[g]]
        return done
    finally:
        if write_end >= 0:
            os.close(write_end)
        os.close(read_end)
        # Interrupted or failed here: stop and reap the children still running.
        _stop(children)


def _stop(children: dict[int, int]) -> None:
    """Kill and reap every child in ``children`` (emptied): a child that already exited is reaped,
    one reaped by another waiter is forgotten. An interrupt meanwhile is held until every child is
    reaped (:class:`ps14.outputs.HeldSignals`), so none is left running."""
    with HeldSignals():
        for pid in list(children):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            try:
                os.waitpid(pid, 0)
            except ChildProcessError:
                pass
            del children[pid]


#: Tokens in the pipe of :func:`run_shared` at most (4 bytes each, within a pipe's 64 KiB).
_MAX_TOKENS = 8192


def _tokens(fd: int) -> Iterator[int]:
    """The group numbers this process takes from the pipe ``fd``, one at a time, until it is empty
    (every writer closed it before the fork, so an empty read is the end)."""
    while True:
        data = os.read(fd, 4)
        if len(data) < 4:
            return
        yield int.from_bytes(data, "little")


def _fork(children: dict[int, int], j: int) -> int | None:
    """Fork child ``j`` and record it in ``children``: its pid here, 0 in the child, None when the
    fork fails. Signals are held (:class:`ps14.outputs.HeldSignals`) from before the fork until the
    child is recorded, so that an interrupt cannot leave a child running unrecorded (it would never
    be stopped or reaped); in the child they get their default action, so that a signal (Ctrl-C
    reaches the whole process group) stops it at once, never running the parent's handlers and
    cleanup in it. Python 3.12 warns of forking with any second OS thread; the only ones allowed
    here are the BLAS pool's, which OpenBLAS stops and restarts around a fork (module docstring)."""
    with HeldSignals() as held:
        try:
            if sys.version_info >= (3, 12):
                with warnings.catch_warnings():
                    warnings.filterwarnings("ignore", r"This process .* is multi-threaded", DeprecationWarning)
                    pid = os.fork()
            else:
                pid = os.fork()
        except OSError:
            return None
        if pid:
            children[pid] = j
        else:
            held.drop_in_child()
        return pid


_first = cpu_sample()
if _first is not None:
    _LAST_SAMPLE.append(_first)

__all__ = ["processes_setting", "MIN_SPANS", "BASELINE_THREADS", "os_threads", "workers_for",
           "shared_empty", "run_shared", "cpu_sample", "spare_from", "spare_cores"]
