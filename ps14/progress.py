"""What ps14 says on the way: the ``ps14`` logger (:data:`log`) and progress bars for the steps
that can run for more than a few seconds (a kernel compile, the reference engine on a large
frame, an HTML trace, a probe's ground truth, the study).

:data:`log` gets ``auto``'s engine choice at DEBUG and a kernel compile about to start at INFO;
the command line prints INFO and above on stderr, and DEBUG with ``-v``.

Bars go to stderr, and by default only when stderr is a terminal (a log file or a pipe gets
none); the command line's ``--progress`` shows them anyway and ``--no-progress`` never
(:func:`policy`). tqdm's monitor thread is off: a thread started by ps14 would keep the numpy
engine from forking (:mod:`ps14.engines.forking`).
"""

from __future__ import annotations

import contextlib
import logging
import sys
import threading
import time
from collections.abc import Iterable, Iterator
from typing import TYPE_CHECKING, Any, TypeVar

if TYPE_CHECKING:
    from tqdm import tqdm

T = TypeVar("T")

#: The ``ps14`` logger (module docstring).
log = logging.getLogger("ps14")

#: The active setting: None (a bar when stderr is a terminal), True (always) or False (never).
_SHOW: list[bool | None] = [None]
#: Jobs below this many pixels finish in a moment in any engine: no bar.
MIN_PIXELS = 1 << 14


@contextlib.contextmanager
def policy(show: bool | None) -> Iterator[None]:
    """Show bars always (True), never (False) or on a terminal (None) while the block runs."""
    _SHOW.append(show)
    try:
        yield
    finally:
        _SHOW.pop()


def enabled() -> bool:
    """Whether a bar started now is shown."""
    show = _SHOW[-1]
    if show is None:
        isatty = getattr(sys.stderr, "isatty", None)
        return bool(isatty and isatty())
    return show


def bar(total: int | None = None, desc: str = "", unit: str = "it", *, hide: bool = False,
        **options: Any) -> tqdm[Any]:
    """A tqdm bar on stderr, shown when :func:`enabled` and not ``hide`` (e.g. a job too small to
    need one); it disappears when done. tqdm is imported here, so commands without a long step
    (``ps14 check``) do not pay for it."""
    from tqdm import tqdm

    tqdm.monitor_interval = 0
    return tqdm(total=total, desc=desc, unit=unit, disable=hide or not enabled(), file=sys.stderr, leave=False,
                dynamic_ncols=True, **options)


def each(items: Iterable[T], total: int, desc: str, unit: str = "it", *, hide: bool = False) -> Iterator[T]:
    """``items`` one by one, with a :func:`bar` of ``total``."""
    with bar(total, desc, unit, hide=hide) as b:
        for item in items:
            yield item
            b.update(1)


@contextlib.contextmanager
def ticking(desc: str) -> Iterator[None]:
    """A bar of elapsed seconds for a step that reports no progress of its own (a compile)."""
    if not enabled():
        yield
        return
    done = threading.Event()
    with bar(desc=desc, unit="s", bar_format="{desc}: {elapsed}") as b:
        def tick() -> None:
            while not done.wait(0.5):
                b.refresh()

        thread = threading.Thread(target=tick, daemon=True)
        thread.start()
        start = time.perf_counter()
        try:
            yield
        finally:
            done.set()
            thread.join()
            b.set_postfix_str(f"{time.perf_counter() - start:.1f} s")


__all__ = ["MIN_PIXELS", "log", "bar", "each", "enabled", "policy", "ticking"]
