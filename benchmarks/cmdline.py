"""The command line a benchmark prints at the top of its table: paths relative to the repository,
so BENCHMARKS.md never holds the absolute paths of the machine that measured it."""

from __future__ import annotations

import shlex
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def shown_path(path: str | Path) -> str:
    """``path`` relative to the repository when it lies inside it, else as given."""
    p = Path(path).resolve()
    return p.relative_to(ROOT).as_posix() if p.is_relative_to(ROOT) else str(path)


def command_line(argv: list[str] | None = None) -> str:
    """``python benchmarks/NAME.py ARGS...`` for this process (``argv`` default ``sys.argv``)."""
    args = list(sys.argv if argv is None else argv)
    return shlex.join(["python", shown_path(args[0]), *args[1:]])
