"""The parsed program: frozen, typed dataclasses that carry their source positions.

The parser (``ps14.parse``) and the bytecode decoder (``ps14.bytecode``) both produce a
:class:`ParsedListing`; the validator reads it; :func:`format_program` prints the canonical text.
Positions are 1-based line and column; decoded programs carry the position of the canonical text
they print as.
"""

from __future__ import annotations

import inspect
from collections.abc import Iterable
from dataclasses import MISSING, dataclass, field, fields
from functools import lru_cache
from typing import Any, Protocol, TypeVar

from ps14 import isa


class SourceOrigin(Protocol):
    """Maps diagnostics about a preprocessed listing back to the files it came from
    (:class:`ps14.preprocess.SourceMap`, a layer above this one)."""

    def remap(self, diagnostics: Iterable[Any]) -> list[Any]: ...


_T = TypeVar("_T", bound=type)


class _Factory:
    """The default of a parameter whose field has a default factory (shown as dataclasses shows it)."""

    def __repr__(self) -> str:
        return "<factory>"


_FACTORY = _Factory()


def slot_init(cls: _T) -> _T:
    """Give a frozen dataclass with ``__slots__`` an ``__init__`` that stores each field through its
    slot's descriptor.

    The ``__init__`` that ``dataclass(frozen=True)`` writes stores each field with
    ``object.__setattr__``, the generic path, which makes a frozen object cost about twice a plain
    one; a listing makes several per line (positions, registers, operands) and a diagnostic per
    problem. The ``__init__`` written here takes the same parameters, with the same defaults and
    default factories, so the class reads and behaves as its dataclass declaration says; a class
    whose ``__init__`` does more (``__post_init__``, init-only or keyword-only fields) is refused.
    """
    names = [f.name for f in fields(cls)]
    declared = cls.__dict__.get("__init__")  # the one dataclass wrote
    if ("__slots__" not in cls.__dict__ or hasattr(cls, "__post_init__") or any(f.kw_only for f in fields(cls))
            or declared is None or list(inspect.signature(declared).parameters)[1:] != names):
        raise TypeError(f"slot_init takes a dataclass with slots=True, no __post_init__ and only plain "
                        f"positional fields, not {cls.__name__}")
    env: dict[str, Any] = {"_FACTORY": _FACTORY}
    params, body = [], []
    for f in fields(cls):
        env[f"_set_{f.name}"] = cls.__dict__[f.name].__set__  # the slot's member descriptor
        if f.default is not MISSING:
            env[f"_default_{f.name}"] = f.default
            params.append(f"{f.name}=_default_{f.name}")
        elif f.default_factory is not MISSING:
            env[f"_factory_{f.name}"] = f.default_factory
            params.append(f"{f.name}=_FACTORY")
            body.append(f"if {f.name} is _FACTORY: {f.name} = _factory_{f.name}()")
        else:
            params.append(f.name)
        body.append(f"_set_{f.name}(self, {f.name})")
    exec(f"def __init__(self, {', '.join(params)}):\n    " + "\n    ".join(body), env)
    init = env["__init__"]
    init.__qualname__ = f"{cls.__qualname__}.__init__"
    cls.__init__ = init  # type: ignore[misc]
    return cls


@slot_init
@dataclass(frozen=True, slots=True)
class Pos:
    """A source span on one line: 1-based ``line``, ``col`` and exclusive ``end_col``."""

    line: int
    col: int
    end_col: int

    @staticmethod
    def none() -> Pos:
        return Pos(0, 0, 0)


@slot_init
@dataclass(frozen=True, slots=True)
class Register:
    """A register reference such as ``r0`` or ``c7``: its file letter and index."""

    file: isa.RegFile
    index: int
    pos: Pos = field(default_factory=Pos.none, compare=False)

    def __str__(self) -> str:
        return f"{self.file}{self.index}"


@slot_init
@dataclass(frozen=True, slots=True)
class Source:
    """A source operand: register, source modifier (an ``isa.SOURCE_MODIFIERS`` name) and the
    swizzle as four component indices (identity ``(0, 1, 2, 3)`` when no selector is written)."""

    reg: Register
    modifier: str = "none"
    swizzle: tuple[int, int, int, int] = isa.IDENTITY
    pos: Pos = field(default_factory=Pos.none, compare=False)
    #: position of the selector text, when one was written (for diagnostics)
    selector_pos: Pos | None = field(default=None, compare=False)

    def __str__(self) -> str:
        mod = isa.SOURCE_MODIFIERS[self.modifier]
        return f"{mod.prefix}{self.reg}{mod.suffix}{format_swizzle(self.swizzle)}"


@slot_init
@dataclass(frozen=True, slots=True)
class Dest:
    """A destination: register and write mask as a sorted string over ``xyzw``."""

    reg: Register
    mask: str = "xyzw"
    pos: Pos = field(default_factory=Pos.none, compare=False)
    mask_pos: Pos | None = field(default=None, compare=False)

    def __str__(self) -> str:
        return f"{self.reg}" + ("" if self.mask == "xyzw" else "." + self.mask)

    @property
    def components(self) -> tuple[int, ...]:
        """The component indices the mask writes, in order (``"xw"`` -> ``(0, 3)``)."""
        return _mask_components(self.mask)


@slot_init
@dataclass(frozen=True, slots=True)
class Instruction:
    """An instruction: opcode, instruction modifiers, operands and co-issue flag."""

    opcode: str
    dest: Dest | None = None
    sources: tuple[Source, ...] = ()
    shift: int = 0
    saturate: bool = False
    coissue: bool = False
    pos: Pos = field(default_factory=Pos.none, compare=False)
    #: the whole source line's text (for diagnostics and traces)
    text: str = field(default="", compare=False)

    @property
    def info(self) -> isa.OpInfo:
        return isa.ALL_OPCODES[self.opcode]

    def __str__(self) -> str:
        name = self.opcode + (f"_{isa.SHIFT_TEXT[self.shift]}" if self.shift else "") + (
            "_sat" if self.saturate else "")
        ops = ([str(self.dest)] if self.dest is not None else []) + [str(s) for s in self.sources]
        head = ("+" if self.coissue else "") + name
        return head + (" " + ", ".join(ops) if ops else "")


@slot_init
@dataclass(frozen=True, slots=True)
class Define:
    """``def c#, f0, f1, f2, f3``: the four floats exactly as written (float32 bits in bytecode)."""

    reg: Register
    values: tuple[float, float, float, float]
    pos: Pos = field(default_factory=Pos.none, compare=False)
    text: str = field(default="", compare=False)
    mask: str = "xyzw"

    def __str__(self) -> str:
        mask = "" if self.mask == "xyzw" else "." + self.mask  # only invalid listings have one
        return f"def {self.reg}{mask}, " + ", ".join(_format_float(v) for v in self.values)


@slot_init
@dataclass(frozen=True, slots=True)
class PhaseMarker:
    """The ``phase`` marker."""

    pos: Pos = field(default_factory=Pos.none, compare=False)
    text: str = field(default="", compare=False)

    def __str__(self) -> str:
        return "phase"


Statement = Instruction | Define | PhaseMarker


@slot_init
@dataclass(frozen=True, slots=True)
class Version:
    """The version line: major and minor numbers and the spelling used (``ps.1.4`` or ``ps_1_4``, ``ps.1.1``
    ...; a vertex-shader version has a negative ``major``)."""

    major: int
    minor: int
    pos: Pos = field(default_factory=Pos.none, compare=False)
    spelling: str = field(default="ps.1.4", compare=False)


@slot_init
@dataclass(frozen=True, slots=True)
class ParsedListing:
    """A parsed listing (not necessarily valid): its statements with their positions, the tree
    the validator reads and the bytecode encoder writes.

    ``versions`` holds every version line met (a valid program has exactly one, first).
    """

    statements: tuple[Statement, ...]
    versions: tuple[Version, ...] = ()
    source: str = field(default="", compare=False)
    filename: str = field(default="<string>", compare=False)
    #: for a preprocessed listing, the :class:`ps14.preprocess.SourceMap` from ``source`` back to the
    #: files it came from (``None`` when ``source`` is the listing as written)
    origin: SourceOrigin | None = field(default=None, compare=False, repr=False)

    @property
    def version(self) -> Version | None:
        return self.versions[0] if self.versions else None

    @property
    def minor(self) -> int:
        """The minor number of the ps.1.x version the statements follow: that of the first version line,
        4 (ps.1.4) without one or for a version ps14 does not take (which the validator reports)."""
        v = self.version
        return v.minor if v is not None and v.major == 1 and v.minor in isa.VERSIONS else 4

    @property
    def rules(self) -> isa.VersionRules:
        """The :class:`ps14.isa.VersionRules` of :attr:`minor`."""
        return isa.VERSIONS[self.minor]

    @property
    def instructions(self) -> tuple[Instruction, ...]:
        return tuple(s for s in self.statements if isinstance(s, Instruction))

    @property
    def defines(self) -> tuple[Define, ...]:
        return tuple(s for s in self.statements if isinstance(s, Define))


@lru_cache(maxsize=256)
def _mask_components(mask: str) -> tuple[int, ...]:
    return tuple(isa.XYZW.index(c) for c in mask)


def format_swizzle(sw: tuple[int, int, int, int]) -> str:
    """Canonical selector text: ``""`` for identity, ``.x`` for a replicate, else the letters with
    trailing repeats dropped (``.xyz`` for (0, 1, 2, 2), ``.xyw`` for (0, 1, 3, 3))."""
    if sw == isa.IDENTITY:
        return ""
    letters = [isa.XYZW[i] for i in sw]
    while len(letters) > 1 and letters[-1] == letters[-2]:
        letters.pop()
    return "." + "".join(letters)


def _format_float(v: float) -> str:
    """Shortest text that reads back as the same float32 value."""
    import numpy as np

    f = np.float32(v)
    text = np.format_float_positional(f, trim="-", unique=True)
    if "e" in text or len(text) > 14:
        text = np.format_float_scientific(f, trim="-", unique=True)
    return text


def format_program(program: ParsedListing) -> str:
    """The canonical assembly text of a program: one statement a line, its version (``ps.1.4``, ``ps.1.1``
    ...) first."""
    lines = [program.rules.name]
    lines += [str(s) for s in program.statements]
    return "\n".join(lines) + "\n"
