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
  was imported (:data:`BASELINE_THREADS`): a fork copies only the calling thread, and a lock another
  thread holds (in numba's, OpenImageIO's or the caller's threads) would stay locked in the child
  forever. The threads already there at import are numpy's OpenBLAS pool (numpy starts it when it
  is imported; OpenBLAS stops and restarts it around a fork with ``pthread_atfork``). A process
  that has started other threads since runs its frames in one process;
- for frames of at least :data:`MIN_SPANS` tiles.

A child that fails in any way (an exception, a signal) has its tiles run again by the parent,
which so raises the same exception the single-process run would; the results never depend on the
number of processes.
"""

from __future__ import annotations

import mmap
import os
import signal
import sys
import threading
import warnings
from collections.abc import Callable, Sequence
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray


def _processes_default() -> int:
    text = os.environ.get("PS14_PROCESSES", "").strip()
    if text.isdigit():
        return max(1, int(text))
    try:
        cpus = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cpus = os.cpu_count() or 1
    return max(1, min(cpus, 8))


#: Processes per frame at most: ``$PS14_PROCESSES``, default the usable CPUs (at most 8).
PROCESSES = _processes_default()
#: Frames of fewer tiles run in one process: a tile of 32k pixels takes about 5 ms, the fork and
#: its page faults a few (measured above), and the child's first tiles refill caches of its own.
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


#: This process's OS threads when the module was imported (after numpy, so its BLAS pool's).
BASELINE_THREADS = os_threads()


def workers_for(spans: int, processes: int | None = None) -> int:
    """How many processes (this one included) should share a frame of ``spans`` tiles: 1 unless
    every condition of the module docstring holds."""
    want = PROCESSES if processes is None else max(1, processes)
    if want <= 1 or spans < MIN_SPANS or not sys.platform.startswith("linux") or not hasattr(os, "fork"):
        return 1
    now = os_threads()
    if now is None or BASELINE_THREADS is None or now > BASELINE_THREADS or threading.active_count() != 1:
        return 1
    return min(want, spans // 2)


def shared_empty(shape: tuple[int, ...], dtype: Any) -> NDArray[Any]:
    """An array in anonymous shared memory (zero-filled): a forked child's writes to it are the
    parent's. The mapping lives as long as the array or a view of it."""
    dt = np.dtype(dtype)
    count = int(np.prod(shape, dtype=np.int64))
    buf = mmap.mmap(-1, max(count * dt.itemsize, 1), flags=mmap.MAP_SHARED | mmap.MAP_ANONYMOUS)
    return np.frombuffer(buf, dtype=dt, count=count).reshape(shape)


def run_shared(items: Sequence[T], run: Callable[[T, bool], None], workers: int) -> list[T]:
    """``run(item, in_child)`` for every item, ``workers`` processes at once: this one runs items
    0, k, 2k, ..., child j (forked here) runs j, j + k, ... (interleaved, so that costly parts of a
    frame are shared out). A child must write its results to shared memory (:func:`shared_empty`);
    what it changes elsewhere is lost. Returns the items children completed (their results are in
    that shared memory); where a child does not finish cleanly its items are run here instead
    (``in_child`` False), so that its exception, if any, is raised here."""
    if workers <= 1:
        for item in items:
            run(item, False)
        return []
    children: dict[int, int] = {}
    done: list[T] = []
    try:
        for j in range(1, workers):
            with warnings.catch_warnings():
                # Python 3.12+ warns of any second OS thread; the BLAS pool's are fork-safe (above).
                warnings.filterwarnings("ignore", r"This process .* is multi-threaded", DeprecationWarning)
                pid = os.fork()
            if pid == 0:  # pragma: no cover - the child's coverage is not collected
                code = 1
                try:
                    for item in items[j::workers]:
                        run(item, True)
                    code = 0
                finally:
                    # No atexit handlers, no flushing of buffers the parent also holds.
                    os._exit(code)
            children[pid] = j
        for item in items[0::workers]:
            run(item, False)
        failed = []
        for pid, j in list(children.items()):
            _, status = os.waitpid(pid, 0)
            del children[pid]
            if os.WIFEXITED(status) and os.WEXITSTATUS(status) == 0:
                done += items[j::workers]
            else:
                failed.append(j)
        for j in failed:
            for item in items[j::workers]:
                run(item, False)
        return done
    finally:
        # Interrupted or failed here: stop and reap the children still running.
        for pid in children:
            try:
                os.kill(pid, signal.SIGKILL)
                os.waitpid(pid, 0)
            except (ProcessLookupError, ChildProcessError):
                pass


__all__ = ["PROCESSES", "MIN_SPANS", "BASELINE_THREADS", "os_threads", "workers_for", "shared_empty", "run_shared"]
