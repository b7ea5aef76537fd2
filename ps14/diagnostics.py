"""Errors that point at the source: :class:`Diagnostic`, :class:`ShaderError` and caret rendering.

Every problem ps14 finds in a listing is a :class:`Diagnostic` with a stable code, a position and a
sentence that says what is allowed instead. :class:`ShaderError` carries all of them at once. Errors
about other inputs (images, data files, run-time inputs) are :class:`InputError`, naming the file or
argument and the reason. Both are ``PS14Error``, which the CLI prints without a traceback.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from operator import attrgetter
from pathlib import Path

from ps14.tree import Pos, slot_init


class PS14Error(Exception):
    """Base of every error ps14 raises on purpose; the CLI prints ``str(err)`` and exits non-zero."""


@slot_init
@dataclass(frozen=True, slots=True)
class Diagnostic:
    """One problem in a listing.

    Attributes
    ----------
    code: stable identifier, ``P1xx`` for syntax and ``V2xx`` for validation (see ``ps14 check --codes``).
    message: what is wrong and what is allowed instead.
    line, col, end_col: 1-based position of the offending token (0 when not known).
    source_line: the text of that line, for the caret display.
    filename: the listing's name.
    severity: ``"error"`` (the only kind ps14 reports today).
    included_from: the include chain, when the listing came through ``#include``.
    """

    code: str
    message: str
    line: int = 0
    col: int = 0
    end_col: int = 0
    source_line: str = ""
    filename: str = "<string>"
    severity: str = "error"
    #: the ``#include`` lines that led to ``filename``, innermost first, as ``(file, line)``
    included_from: tuple[tuple[str, int], ...] = ()

    def render(self) -> str:
        """``file:line:col: error CODE: message``, then the source line and a caret under the token."""
        if self.line <= 0:
            where = "" if self.filename.startswith("<") else f"{self.filename}: "
            return f"{where}{self.severity} {self.code}: {self.message}"
        head = f"{self.filename}:{self.line}:{self.col}: {self.severity} {self.code}: {self.message}"
        chain = "".join(f"\n    included from {name}:{line}" for name, line in self.included_from) \
            if self.included_from else ""
        if not self.source_line:
            return head + chain
        text = self.source_line.rstrip("\n").expandtabs(1)
        width = max(1, self.end_col - self.col) if self.end_col > self.col else 1
        caret = " " * max(0, self.col - 1) + "^" * width
        return f"{head}\n    {text}\n    {caret}{chain}"

    def __str__(self) -> str:
        return self.render()


class ShaderError(PS14Error):
    """A listing (or bytecode, or a run request) that ps14 cannot accept; carries every diagnostic."""

    def __init__(self, diagnostics: list[Diagnostic] | Diagnostic | str):
        if isinstance(diagnostics, str):
            # A run-time problem (inputs, textures, bytecode framing) that has no source position.
            diagnostics = [Diagnostic("R000", diagnostics)]
        elif isinstance(diagnostics, Diagnostic):
            diagnostics = [diagnostics]
        self.diagnostics: list[Diagnostic] = list(diagnostics)
        super().__init__(self.diagnostics)  # (so that a pickled error comes back with its diagnostics)

    def __str__(self) -> str:
        """Every diagnostic rendered, one after another (when asked for: a caller that reads
        :attr:`diagnostics` renders them itself, and a long listing may have thousands)."""
        return "\n".join(d.render() for d in self.diagnostics)


class InputError(PS14Error):
    """Bad non-shader input: an image, a data file, an argument; the message names it and says why."""


class Unavailable(InputError):
    """A request that needs an optional package which is not installed (numba for the compiled
    engine, matplotlib for the study's charts); the message names the package and how to get it."""


class ArgumentError(InputError, TypeError):
    """An argument of the wrong type or value passed to a public function; the message names the
    argument and the call that takes what was meant (e.g. ``textures={0: ps14.texture_2d(array)}``).
    A ``TypeError`` too, so code that catches the built-in error for a wrong type still does."""


def read_bytes(path: str | os.PathLike[str]) -> bytes:
    """A file's bytes, or an :class:`InputError` naming the file and the reason."""
    try:
        return Path(path).read_bytes()
    except OSError as err:
        raise InputError(f"{path}: cannot read: {err.strerror or err}") from None


#: The order diagnostics are reported in: by line, column and code.
_ORDER = attrgetter("line", "col", "code")


class DiagnosticSink:
    """Collects diagnostics for one listing, filling in the file name and the source line."""

    def __init__(self, source: str, filename: str):
        self.lines = source.splitlines()
        self.filename = filename
        self.items: list[Diagnostic] = []

    def add(self, code: str, message: str, pos: Pos | None) -> None:
        p = pos or Pos.none()
        line_text = self.lines[p.line - 1] if 0 < p.line <= len(self.lines) else ""
        self.items.append(Diagnostic(code, message, p.line, p.col, p.end_col, line_text, self.filename))

    def sorted(self) -> list[Diagnostic]:
        return sorted(self.items, key=_ORDER)
