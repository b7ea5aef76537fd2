"""Text -> :class:`ps14.tree.ParsedListing`.

The grammar (``grammar.lark``) gives the shape of a line; this module splits opcodes and registers
into their modifiers against the opcode table, turns lark's errors into :class:`Diagnostic` values
that name what was expected in words, and reports every syntax error of a listing at once.
Validation (ranges, phases, slots, read-before-write) is the next stage, ``ps14.validation``.
"""

from __future__ import annotations

import contextlib
import dataclasses
import difflib
import gc
import math
import os
import re
from collections.abc import Iterator, Mapping, Sequence
from functools import lru_cache
from importlib import resources
from typing import TYPE_CHECKING, Literal

from ps14 import isa
from ps14.diagnostics import DiagnosticSink, ShaderError
from ps14.options import DEFAULT_OPTIONS, LanguageOptions
from ps14.preprocess import SourceMap, needs_preprocessing, preprocess
from ps14.tree import (
    Define,
    Dest,
    Instruction,
    ParsedListing,
    PhaseMarker,
    Pos,
    Register,
    Source,
    Statement,
    Version,
)

if TYPE_CHECKING:
    from lark import Lark, Token, Tree

#: lark terminal names in words, for "expected ..." messages.
TERMINAL_WORDS = {
    "IDENT": "an instruction or register name",
    "NUMBER": "a number",
    "NEG": "'-'",
    "DOT": "'.'",
    "COMMA": "','",
    "COISSUE": "'+'",
    "VERSION": "a version line such as 'ps.1.4'",
    "$END": "the end of the line",
}

_REGISTER_RE = re.compile(r"^([a-z])([0-9]+)$")
#: The most digits a register or version number is read with (Python's int() refuses thousands of
#: digits; any number this long is out of range anyway).
_MAX_DIGITS = 9
_COMMENT_START_RE = re.compile(r";|//")


def _clip(name: str, width: int = 24) -> str:
    """A name for a message, shortened when it is very long (a register of thousands of digits)."""
    return name if len(name) <= width else name[:width] + "..."


_BLOCK_COMMENT_RE = re.compile(r"/\*.*?\*/", re.S)


# -- the quick path for well-formed lines ---------------------------------------------------------
# lark's LALR parser is the costly part of reading a line (BENCHMARKS.md, "Parsing and checking long
# listings"), so a well-formed line is read by regular expressions built from the grammar's
# terminals (the patterns of grammar.lark, VERSION excluded from IDENT as its priority does there)
# straight into the :class:`_Line` that lark's tree converts to, with no tree in between: the line's
# head (``+`` and the instruction name) by one, each operand, the text between two commas, by
# another. Operand spellings repeat throughout a listing (``r0``, `` c1.a``), so each is matched
# once (:func:`_spelling`), and what it means as a source or a destination is worked out once by the
# same reader that reads operands in place (:class:`_Spelling`); a line's operands are then placed.
# Anything else goes to lark, which names the error.

_VERSION_PAT = r"(?i:(?:ps|vs)[._][0-9]+[._](?:[0-9]+|x|sw))(?![A-Za-z0-9_])"
_IDENT_PAT = r"(?!" + _VERSION_PAT + r")[A-Za-z_][A-Za-z0-9_]*(?![A-Za-z0-9_])"
_NUMBER_PAT = r"(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?[fF]?(?![A-Za-z0-9_.])"
_GAP_CHARS = " \t\f\r"
_GAP = r"[ \t\f\r]*"
_MAX_OPERANDS = 5  # def c#, x, y, z, w

#: An operand, blanks around it included: complement register ``1-r0.x``, register ``-r0_bx2.x``
#: or number ``-1.5``, each piece in a group of its own.
_OPERAND_RE = re.compile(
    rf"{_GAP}(?:(?P<one>{_NUMBER_PAT}){_GAP}(?P<cneg>-){_GAP}(?P<cid>{_IDENT_PAT})"
    rf"(?:{_GAP}(?P<cdot>\.){_GAP}(?P<csel>{_IDENT_PAT}))?"
    rf"|(?:(?P<neg>-){_GAP})?(?P<id>{_IDENT_PAT})(?:{_GAP}(?P<dot>\.){_GAP}(?P<sel>{_IDENT_PAT}))?"
    rf"|(?:(?P<nneg>-){_GAP})?(?P<num>{_NUMBER_PAT})){_GAP}"
)
#: A statement line up to its comment: the co-issue ``+``, the instruction name and the operands'
#: text (no token holds ';' or '/').
_HEAD_RE = re.compile(rf"{_GAP}(?:(\+){_GAP})?({_IDENT_PAT})([^;/]*)")
#: A line with a version or nothing (but a comment).
_VERSION_LINE_RE = re.compile(rf"{_GAP}(?:({_VERSION_PAT}){_GAP})?(?:;.*|//.*)?")
_OPERAND_GROUPS = tuple(_OPERAND_RE.groupindex[name]
                        for name in ("one", "cid", "cdot", "csel", "neg", "id", "dot", "sel", "nneg", "num"))


#: A token of a line: its text, 1-based column and exclusive end column (lark's ``column`` and
#: ``end_column``).
_Tok = tuple[str, int, int]
#: An operand: its kind ("plain_register", "complement_register" or "number", the grammar's rule
#: names), the token before the name or number ('-', or the '1' of '1-'), the register name or
#: number, and the selector's '.' and letters.
_Operand = tuple[str, _Tok | None, _Tok, tuple[_Tok, _Tok] | None]


def _moved(op: _Operand, by: int) -> _Operand:
    """``op`` with every column ``by`` further right."""
    kind, before, ident, sel = op
    return (kind, None if before is None else (before[0], before[1] + by, before[2] + by),
            (ident[0], ident[1] + by, ident[2] + by),
            None if sel is None else ((sel[0][0], sel[0][1] + by, sel[0][2] + by),
                                      (sel[1][0], sel[1][1] + by, sel[1][2] + by)))


#: How a spelling's source is placed (:func:`_place_source`): register file and index, modifier,
#: swizzle, and the columns (at column 1) of the register, of the whole operand (``None``: the
#: register's) and of the selector (``None``: none written).
_SourcePlan = tuple[isa.RegFile, int, str, tuple[int, int, int, int], int, int, int | None, int, int | None, int]
#: How a spelling's destination is placed (:func:`_place_dest`): as :data:`_SourcePlan`, with the
#: write mask for the modifier and swizzle and the mask's columns for the selector's.
_DestPlan = tuple[isa.RegFile, int, str, int, int, int | None, int, int | None, int]


class _Spelling:
    """One operand as written: the text between two commas (or after the instruction name), blanks
    included, read as if it began at column 1.

    ``source`` and ``dest`` hold what the spelling means as a source or destination, worked out the
    first time it is needed (:meth:`_LineReader.learn_source`, :meth:`_LineReader.learn_dest`):
    ``None`` until then, ``False`` when the spelling has a problem in that role (the line's reader
    then reads it in place and reports it), else the plan that places it (:func:`_place_source`,
    :func:`_place_dest`). An operand's meaning depends on its text alone (the version and the
    options only change instructions and messages), so a listing's copies of one spelling share it
    and differ only in their positions.
    """

    __slots__ = ("operand", "number", "source", "dest")

    def __init__(self, operand: _Operand):
        self.operand = operand
        self.number = operand[0] == "number"
        self.source: _SourcePlan | Literal[False] | None = None
        self.dest: _DestPlan | Literal[False] | None = None


@lru_cache(maxsize=4096)
def _spelling(text: str) -> _Spelling | None:
    """The :class:`_Spelling` of one operand's text, or ``None`` when it is not one operand (bounded
    cache: a listing may spell thousands of different operands)."""
    m = _OPERAND_RE.fullmatch(text)
    if m is None:
        return None
    g = (None, *m.groups())  # indexed by group number, as m.regs is
    r = m.regs

    def tok(i: int) -> _Tok:
        s, e = r[i]
        return (g[i], s + 1, e + 1)  # type: ignore[return-value]

    one, cid, cdot, csel, neg, ident, dot, sel, nneg, num = _OPERAND_GROUPS
    if g[ident] is not None:
        return _Spelling(("plain_register", tok(neg) if g[neg] is not None else None, tok(ident),
                          (tok(dot), tok(sel)) if g[dot] is not None else None))
    if g[num] is not None:
        return _Spelling(("number", tok(nneg) if g[nneg] is not None else None, tok(num), None))
    return _Spelling(("complement_register", tok(one), tok(cid),
                      (tok(cdot), tok(csel)) if g[cdot] is not None else None))


class _Line:
    """The syntax of one line, as the grammar shapes it: a version, a statement or nothing.

    Both readers of a line produce it, lark's parser (:func:`_from_lark`) and the quick scanner
    (:func:`_quick_line`); :class:`_LineReader` builds the statement from it, so there is one
    definition of how a statement is built. The quick scanner gives the operands as ``pieces``,
    each spelling with the offset of its column 1 in the line; :attr:`operands` places them.
    """

    __slots__ = ("version", "plus", "head", "_operands", "pieces")

    def __init__(self, version: _Tok | None = None, plus: _Tok | None = None, head: _Tok | None = None,
                 operands: tuple[_Operand, ...] = (), pieces: tuple[tuple[_Spelling, int], ...] | None = None):
        self.version, self.plus, self.head, self.pieces = version, plus, head, pieces
        self._operands = operands if pieces is None else None

    def count(self) -> int:
        """How many operands the line has."""
        return len(self.pieces) if self.pieces is not None else len(self.operands)

    def first_number(self) -> int:
        """The index of the first operand that is a number, -1 when none is."""
        if self.pieces is not None:
            for k, (sp, _) in enumerate(self.pieces):
                if sp.number:
                    return k
            return -1
        return next((k for k, op in enumerate(self.operands) if op[0] == "number"), -1)

    @property
    def operands(self) -> tuple[_Operand, ...]:
        """The operands' tokens, with their columns on the line."""
        if self._operands is None:
            assert self.pieces is not None
            self._operands = tuple(_moved(sp.operand, by) for sp, by in self.pieces)
        return self._operands

    def _key(self) -> tuple[object, ...]:
        return (self.version, self.plus, self.head, self.operands)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, _Line) and self._key() == other._key()

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"_Line{self._key()!r}"


def _tok(t: Token) -> _Tok:
    col = t.column or 0
    return (str(t), col, t.end_column or col + len(t))


def _from_lark(tree: Tree) -> _Line:
    """The :class:`_Line` of lark's tree for a line (``start``)."""
    from lark import Token, Tree
    if not tree.children:
        return _Line()
    node = tree.children[0]
    assert isinstance(node, Tree)
    if node.data == "version":
        tok = node.children[0]
        assert isinstance(tok, Token)
        return _Line(version=_tok(tok))
    kids = list(node.children)
    plus = None
    first = kids[0]
    if isinstance(first, Token) and first.type == "COISSUE":
        plus = _tok(first)
        kids.pop(0)
    head = kids.pop(0)
    assert isinstance(head, Token)
    operands: list[_Operand] = []
    for op in (kids[0].children if kids and isinstance(kids[0], Tree) else []):
        assert isinstance(op, Tree)
        parts = list(op.children)
        sel: tuple[_Tok, _Tok] | None = None
        if parts and isinstance(parts[-1], Tree):
            dot, letters = parts.pop().children
            assert isinstance(dot, Token) and isinstance(letters, Token)
            sel = (_tok(dot), _tok(letters))
        toks = [_tok(p) for p in parts if isinstance(p, Token)]
        if op.data == "complement_register":
            operands.append((op.data, toks[0], toks[2], sel))  # the '-' of '1-' is implied
        else:
            operands.append((str(op.data), toks[0] if len(toks) == 2 else None, toks[-1], sel))
    return _Line(plus=plus, head=_tok(head), operands=tuple(operands))


def _quick_line(line: str) -> _Line | None:
    """The :class:`_Line` of a well-formed line, as lark's tree gives it, or ``None`` (see above)."""
    m = _HEAD_RE.match(line)
    if m is None:
        v = _VERSION_LINE_RE.fullmatch(line)
        if v is None:
            return None
        if v.group(1) is None:
            return _Line()
        s, e = v.span(1)
        return _Line(version=(line[s:e], s + 1, e + 1))
    plus_text, name, code = m.groups()
    r = m.regs
    head = (name, r[2][0] + 1, r[2][1] + 1)
    plus = None if plus_text is None else ("+", r[1][0] + 1, r[1][0] + 2)
    start, end = r[3]
    if end != len(line) and not line.startswith((";", "//"), end):
        return None  # a '/' that starts no comment
    texts = code.split(",")
    if len(texts) == 1 and not code.strip(_GAP_CHARS):
        return _Line(None, plus, head, (), ())
    if len(texts) > _MAX_OPERANDS:
        return None
    pieces = []
    for text in texts:
        sp = _spelling(text)
        if sp is None:
            return None
        pieces.append((sp, start))
        start += len(text) + 1
    return _Line(None, plus, head, (), tuple(pieces))


#: The largest finite float32; a def value rounds to it or below, or to infinity.
_FLOAT32_MAX = (2.0 - 2.0 ** -23) * 2.0 ** 127


def _finite_float32(value: float) -> bool:
    """Whether ``value`` rounds to a finite float32 (round to nearest: overflow happens from
    FLT_MAX plus half an ulp on, 2**128 - 2**103)."""
    return math.isfinite(value) and abs(value) < 2.0 ** 128 - 2.0 ** 103


@lru_cache(maxsize=1)
def _parser() -> Lark:
    from lark import Lark

    grammar = resources.files("ps14").joinpath("grammar.lark").read_text()
    return Lark(grammar, parser="lalr", propagate_positions=True, maybe_placeholders=False)


def _blank_block_comments(text: str, sink: DiagnosticSink) -> str:
    """Replace each ``/* ... */`` by spaces (newlines kept) so positions stay where they were."""

    def blank(m: re.Match[str]) -> str:
        return "".join(c if c == "\n" else " " for c in m.group(0))

    out = _BLOCK_COMMENT_RE.sub(blank, text)
    start = out.find("/*")
    if start >= 0:
        line = out.count("\n", 0, start) + 1
        col = start - (out.rfind("\n", 0, start) + 1) + 1
        sink.add("P101", "unterminated block comment: '/*' needs a closing '*/'", Pos(line, col, col + 2))
        out = out[:start] + "".join(c if c == "\n" else " " for c in out[start:])
    return out


def _words(expected: set[str] | frozenset[str]) -> str:
    names = sorted({TERMINAL_WORDS.get(e, repr(e)) for e in expected})
    return " or ".join(names) if names else "nothing more"


# Register names, selectors and masks repeat throughout a listing: what each spelling means is worked
# out once (the caches are bounded, as a listing may spell thousands of different names).

@lru_cache(maxsize=4096)
def _register_parts(lowered: str) -> tuple[str, int] | None:
    """(file, index) of a register name in lower case, or ``None`` when it is none
    (:meth:`_LineReader.register_name` says why)."""
    m = _REGISTER_RE.match(lowered)
    if not m or m.group(1) not in isa.REGISTER_FILES or len(m.group(2)) > _MAX_DIGITS:
        return None
    return m.group(1), int(m.group(2))


@lru_cache(maxsize=4096)
def _selector_parts(letters: str, for_mask: bool) -> tuple[int, ...] | str:
    """Component indices of a selector's (or, ``for_mask``, a write mask's) letters in lower case, or
    the code of what is wrong with them: P120 (not component letters, or more than four), P121 (the
    xyzw and rgba sets mixed), P122 (a mask naming a component twice or out of order)."""
    if len(letters) > 4 or any(c not in isa.COMPONENT_LETTERS for c in letters):
        return "P120"
    if set(letters) & set("xyzw") and set(letters) & set("rgba"):
        return "P121"
    comps = tuple(isa.COMPONENT_LETTERS[c] for c in letters)
    if for_mask and (list(comps) != sorted(set(comps))):
        return "P122"
    return comps


@lru_cache(maxsize=256)
def _swizzle(comps: tuple[int, ...]) -> tuple[int, int, int, int]:
    """A selector's four component indices: the last letter repeats (``.xy`` reads x, y, y, y)."""
    a, b, c, d = (list(comps) + [comps[-1]] * 4)[:4]
    return (a, b, c, d)


@lru_cache(maxsize=256)
def _mask(comps: tuple[int, ...]) -> str:
    """A write mask's text over ``xyzw``."""
    return "".join(isa.XYZW[c] for c in comps)


@lru_cache(maxsize=1024)
def _head_words(spelling: str) -> tuple[str, tuple[str, ...]]:
    """An instruction name in lower case and its ``_`` modifiers (``add_x2_sat`` -> add, (x2, sat))."""
    name, *mods = spelling.lower().split("_")
    return name, tuple(mods)


@lru_cache(maxsize=1024)
def _instruction_modifiers(mods: tuple[str, ...], sat_before_shift: bool) -> tuple[int, bool] | tuple[str, str]:
    """(shift, saturate) of an instruction's modifiers, or the P107 code and message of what is wrong
    with them (``sat_before_shift``: ``LanguageOptions.sat_before_shift``)."""
    shift, sat = 0, False
    for i, m in enumerate(mods):
        if m == "sat":
            if sat:
                return "P107", "_sat is written twice"
            if i != len(mods) - 1 and not sat_before_shift:
                return "P107", "write the shift before _sat (add_x2_sat)"
            sat = True
        elif m in isa.SHIFT_SUFFIXES:
            if shift:
                return "P107", "only one of _x2 _x4 _x8 _d2 _d4 _d8 may be used, with an optional _sat"
            shift = isa.SHIFT_SUFFIXES[m]
        else:
            return "P107", (f"'_{m}' is not an instruction modifier; the modifiers are _x2 _x4 _x8 _d2 _d4 "
                            "_d8 and _sat")
    return shift, sat


def _place_source(plan: _SourcePlan, line: int, by: int) -> Source:
    """A spelling's source where one of its copies lies: on ``line``, ``by`` columns to the right of
    column 1 (:class:`_Spelling`)."""
    file, index, modifier, swizzle, rc, re_, pc, pe, sc, se = plan
    reg_pos = Pos(line, rc + by, re_ + by)
    return Source(Register(file, index, reg_pos), modifier, swizzle,
                  reg_pos if pc is None else Pos(line, pc + by, pe + by),
                  None if sc is None else Pos(line, sc + by, se + by))


def _place_dest(plan: _DestPlan, line: int, by: int) -> Dest:
    """A spelling's destination where one of its copies lies (as :func:`_place_source`)."""
    file, index, mask, rc, re_, pc, pe, mc, me = plan
    reg_pos = Pos(line, rc + by, re_ + by)
    return Dest(Register(file, index, reg_pos), mask,
                reg_pos if pc is None else Pos(line, pc + by, pe + by),
                None if mc is None else Pos(line, mc + by, me + by))


def _same_span(a: Pos, b: Pos) -> bool:
    return (a.col, a.end_col) == (b.col, b.end_col)


class _LineReader:
    """Turns the :class:`_Line` of one line into a statement, reporting problems to the sink."""

    def __init__(self, lineno: int, text: str, sink: DiagnosticSink, options: LanguageOptions,
                 where: _Logical | None = None, minor: int = 4):
        self.lineno = lineno
        self.text = text
        self.sink = sink
        self.options = options
        self.where = where
        #: the version the line follows (the minor number of ps.1.x): its instructions and register files
        self.minor = minor

    def span(self, col: int, end_col: int) -> Pos:
        """The source span of columns ``[col, end_col)`` of the parsed text (a statement continued on
        the next line maps each part to its own line)."""
        if self.where is None:
            return Pos(self.lineno, col, end_col)
        return self.where.span(col, end_col)

    def pos(self, tok: _Tok, end: _Tok | None = None) -> Pos:
        """The span from the start of ``tok`` to the end of ``end`` (default ``tok``)."""
        end_col = end[2] if end is not None else tok[2]
        if self.where is None:  # the common case, inlined: a listing makes several per line
            return Pos(self.lineno, tok[1], end_col)
        return self.where.span(tok[1], end_col)

    def error(self, code: str, message: str, pos: Pos) -> None:
        self.sink.add(code, message, pos)

    # -- operands -------------------------------------------------------------------------------
    def register_name(self, tok: _Tok, name: str) -> Register | None:
        where = self.span(tok[1], tok[1] + len(name))
        parts = _register_parts(name.lower())
        if parts is not None:
            return Register(parts[0], parts[1], where)  # type: ignore[arg-type]
        m = _REGISTER_RE.match(name.lower())
        if not m or m.group(1) not in isa.REGISTER_FILES:
            self.error(
                "P110",
                f"'{_clip(name)}' is not a {isa.VERSIONS[self.minor].name} register; the register files are "
                "r# (temporary), c# (constant), "
                "t# (texture coordinate) and v# (colour)",
                where,
            )
            return None
        # Python refuses to convert very long digit strings, and no register file has such numbers.
        self.error("P110", f"'{_clip(name)}' has a register number of {len(m.group(2))} digits; "
                   f"{isa.VERSIONS[self.minor].name} registers are numbered 0 to 7", where)
        return None

    def selector(self, sel: tuple[_Tok, _Tok] | None, for_mask: bool) -> tuple[tuple[int, ...] | None, Pos | None]:
        if sel is None:
            return None, None
        dot, tok = sel
        ident = tok[0]
        pos = self.pos(dot, tok)
        comps = _selector_parts(ident.lower(), for_mask)
        if comps == "P120":
            self.error("P120", f"'.{ident}' is not a selector or write mask; use letters from xyzw or rgba, "
                       "at most four", pos)
            return None, pos
        if comps == "P121":
            self.error("P121", f"'.{ident}' mixes the xyzw and rgba letter sets; use one set", pos)
            return None, pos
        if comps == "P122":
            self.error("P122", f"write mask '.{ident}' must name each component once, in the order "
                       "x, y, z, w (r, g, b, a)", pos)
            return None, pos
        assert isinstance(comps, tuple)
        return comps, pos

    def source(self, op: _Operand) -> tuple[Register, str, tuple[_Tok, _Tok] | None, Pos, bool] | None:
        """Register, modifier name, selector, position and whether '-'/'1-' was written."""
        kind, before, ident, sel = op
        prefix = "none"
        start = ident
        if kind == "complement_register":
            assert before is not None
            if float(before[0].rstrip("fF")) != 1.0:
                self.error("P111", f"'{_clip(before[0])}-' is not a source modifier; only '1-' (invert) exists",
                           self.pos(before))
                return None
            prefix, start = "comp", before
        elif before is not None:
            prefix, start = "neg", before
        name, *suffixes = ident[0].split("_")
        reg = self.register_name(ident, name)
        pos = self.pos(start, sel[1] if sel is not None else ident)
        if reg is None:
            return None
        if len(suffixes) > 1 or (suffixes and suffixes[0].lower() not in isa.SOURCE_SUFFIXES):
            self.error("P112", f"'_{'_'.join(suffixes)}' is not a source modifier; one of _bias, _bx2, _x2, "
                       "_dz (_db), _dw (_da) may follow a register", self.pos(ident))
            return None
        base = isa.SOURCE_SUFFIXES[suffixes[0].lower()] if suffixes else "none"
        if prefix == "comp":
            if base != "none":
                self.error("P113", "invert (1-) cannot be combined with another source modifier", pos)
                return None
            modifier = "comp"
        elif prefix == "neg":
            if base not in isa.NEGATED:
                self.error("P114", f"negate (-) cannot be combined with _{base}; it combines with _bias, _bx2 "
                           "and _x2", pos)
                return None
            modifier = isa.NEGATED[base]
        else:
            modifier = base
        return reg, modifier, sel, pos, prefix != "none"

    def operand_source(self, op: _Operand) -> Source | None:
        got = self.source(op)
        if got is None:
            return None
        reg, modifier, sel, pos, _ = got
        comps, sel_pos = self.selector(sel, for_mask=False)
        if sel is not None and comps is None:
            return None
        swizzle = isa.IDENTITY if comps is None else _swizzle(comps)
        return Source(reg, modifier, swizzle, pos, sel_pos)

    def operand_dest(self, op: _Operand) -> Dest | None:
        got = self.source(op)
        if got is None:
            return None
        reg, modifier, sel, pos, _ = got
        if modifier != "none":
            self.error("P115", "a destination takes no source modifier; write the register and an optional "
                       "write mask, e.g. r0.rgb", pos)
            return None
        comps, mask_pos = self.selector(sel, for_mask=True)
        if sel is not None and comps is None:
            return None
        mask = "xyzw" if comps is None else _mask(comps)
        return Dest(reg, mask, pos, mask_pos)

    def placed(self, pieces: tuple[tuple[_Spelling, int], ...],
               has_dest: bool) -> tuple[Dest | None, list[Source]] | None:
        """The destination (when ``has_dest``) and sources of a line the quick scanner read, each placed
        from its spelling's plan (:class:`_Spelling`); ``None`` when a spelling has a problem in its
        role, which reading the operands in place then reports."""
        lineno = self.lineno
        dest = None
        srcs: list[Source] = []
        for sp, by in pieces:
            if has_dest and dest is None:
                dplan = sp.dest if sp.dest is not None else self.learn_dest(sp)
                if not dplan:
                    return None
                dest = _place_dest(dplan, lineno, by)
            else:
                splan = sp.source if sp.source is not None else self.learn_source(sp)
                if not splan:
                    return None
                srcs.append(_place_source(splan, lineno, by))
        return dest, srcs

    def _probe(self) -> _LineReader:
        """A reader of operands at column 1 of line 0, reporting to a sink of its own."""
        return _LineReader(0, "", DiagnosticSink("", ""), self.options, minor=self.minor)

    def learn_source(self, sp: _Spelling) -> _SourcePlan | Literal[False]:
        """The plan of ``sp`` as a source, or ``False`` when it has a problem there; kept in ``sp``."""
        probe = self._probe()
        src = probe.operand_source(sp.operand)
        sp.source = False if src is None or probe.sink.items else (
            src.reg.file, src.reg.index, src.modifier, src.swizzle, src.reg.pos.col, src.reg.pos.end_col,
            None if _same_span(src.pos, src.reg.pos) else src.pos.col, src.pos.end_col,
            None if src.selector_pos is None else src.selector_pos.col,
            0 if src.selector_pos is None else src.selector_pos.end_col)
        return sp.source

    def learn_dest(self, sp: _Spelling) -> _DestPlan | Literal[False]:
        """The plan of ``sp`` as a destination, or ``False`` when it has a problem there; kept in ``sp``."""
        probe = self._probe()
        d = probe.operand_dest(sp.operand)
        sp.dest = False if d is None or probe.sink.items else (
            d.reg.file, d.reg.index, d.mask, d.reg.pos.col, d.reg.pos.end_col,
            None if _same_span(d.pos, d.reg.pos) else d.pos.col, d.pos.end_col,
            None if d.mask_pos is None else d.mask_pos.col, 0 if d.mask_pos is None else d.mask_pos.end_col)
        return sp.dest

    # -- statements -----------------------------------------------------------------------------
    def statement(self, line: _Line) -> Statement | None:
        """The statement of a line that has one (``line.head`` set)."""
        coissue = line.plus is not None
        head = line.head
        assert head is not None
        name, mods = _head_words(head[0])
        info = _opcodes(self.minor).get(name)
        head_pos = Pos(self.lineno, head[1], head[2]) if self.where is None else self.pos(head)
        if info is None:
            self.error("P102", _unknown_opcode(name, self.minor), head_pos)
            return None
        if info.kind == "phase" or info.kind == "nop":
            if mods or line.count():
                self.error("P103", f"'{info.name}' takes no modifiers and no operands", head_pos)
                return None
            if coissue:
                self.error("P104", f"'{info.name}' cannot be co-issued; only arithmetic instructions pair",
                           head_pos)
            if info.kind == "phase":
                return PhaseMarker(head_pos, self.text)
            return Instruction("nop", coissue=coissue, pos=head_pos, text=self.text)
        shift, sat = 0, False
        if mods:
            got = _instruction_modifiers(mods, self.options.sat_before_shift)
            if isinstance(got[0], str):
                self.error(got[0], got[1], self.span(head[1], head[1] + len(head[0])))
                return None
            shift, sat = got
        if info.kind == "def":
            line_pos = self.span(1, len(self.text.rstrip()) + 1) if self.where is None else self.where.whole()
            return self.define(head, line.operands, line_pos, bool(mods) or coissue)
        count = line.count()
        want = int(info.has_dest) + info.n_src
        if count != want:
            noun = "operand" if want == 1 else "operands"
            self.error("P105", f"'{info.name}' takes {want} {noun} ({'destination' if info.has_dest else ''}"
                       f"{', ' if info.n_src and info.has_dest else ''}"
                       f"{str(info.n_src) + ' source' + ('s' if info.n_src > 1 else '') if info.n_src else ''}),"
                       f" not {count}", head_pos)
            return None
        if line.pieces is not None and self.where is None:
            built = self.placed(line.pieces, info.has_dest)
            if built is not None:
                return Instruction(info.name, built[0], tuple(built[1]), shift, sat, coissue, head_pos, self.text)
        number = line.first_number()
        if number >= 0:
            op = line.operands[number]
            self.error("P106", f"'{info.name}' takes registers, not numbers; put the value in a constant "
                       "with def", self.pos(op[1] or op[2], op[2]))
            return None
        operands = line.operands
        dest = self.operand_dest(operands[0]) if info.has_dest else None
        failed = info.has_dest and dest is None
        srcs: list[Source] = []
        for op in operands[1:] if info.has_dest else operands:
            src = self.operand_source(op)
            if src is None:
                failed = True  # the other operands are still read, so that each reports its problems
            else:
                srcs.append(src)
        if failed:
            return None
        return Instruction(info.name, dest, tuple(srcs), shift, sat, coissue, head_pos, self.text)

    def define(self, head: _Tok, operands: tuple[_Operand, ...], line_pos: Pos, bad_mods: bool) -> Define | None:
        if bad_mods:
            self.error("P108", "def takes no modifiers and is never co-issued", self.pos(head))
            return None
        if len(operands) != 5 or operands[0][0] == "number" or any(op[0] != "number" for op in operands[1:]):
            self.error("P109", "def is written 'def c#, x, y, z, w' with four numbers", line_pos)
            return None
        dest = self.operand_dest(operands[0])
        if dest is None:
            return None
        values = []
        for _kind, neg, num, _sel in operands[1:]:
            text = ((neg[0] if neg is not None else "") + num[0]).rstrip("fF")
            values.append(float(text))
            if not _finite_float32(values[-1]):
                # Bytecode holds def values as float32 and the decoder refuses infinities (B314).
                self.error("P116", f"def value {text} is beyond the float32 range (largest magnitude "
                           f"{_FLOAT32_MAX:.7g}); bytecode stores def values as float32",
                           self.pos(neg if neg is not None else num, num))
        if any(not _finite_float32(v) for v in values):
            return None
        return Define(dest.reg, (values[0], values[1], values[2], values[3]), line_pos, self.text, dest.mask)

    def version(self, tok: _Tok) -> Version:
        spelling = tok[0]
        kind = spelling[:2].lower()
        # A number too long for int() is no version either; the validator names the spelling. The
        # minors 'x' and 'sw' (ps_2_x, vs_2_sw) read as -1: versions ps14 does not take.
        major, minor = (int(n) if n.isdigit() and len(n) <= _MAX_DIGITS else
                        (10 ** _MAX_DIGITS if n.isdigit() else -1) for n in re.split(r"[._]", spelling)[1:3])
        if kind == "vs":
            major = -major  # marks a vertex-shader version for the validator's message
        return Version(major, minor, self.pos(tok), spelling)


@lru_cache(maxsize=8)
def _opcodes(minor: int) -> dict[str, isa.OpInfo]:
    return isa.opcodes_for(minor)


@lru_cache(maxsize=256)
def _unknown_opcode(name: str, minor: int) -> str:
    """The P102 message: an instruction of another version says which versions have it, and every
    unknown name gets the nearest instruction of this version."""
    version = isa.VERSIONS[minor].name
    close = difflib.get_close_matches(name, list(_opcodes(minor)), n=1)
    hint = f"; did you mean '{close[0]}'?" if close else ""
    other = isa.ALL_OPCODES.get(name)
    if other is not None:
        return (f"'{name}' is a {isa.versions_text(other.versions)} instruction, not {version}{hint} "
                f"(ps14 ops --version {version[3:]} lists them)")
    return f"'{name}' is not a {version} instruction{hint} (ps14 ops lists them)"


def unsupported_version(v: Version) -> str | None:
    """Why ps14 does not take the version ``v`` (``None`` for ps.1.1-1.4): the one diagnostic such a
    listing gets, naming the version first."""
    if v.major == 1 and v.minor in isa.VERSIONS:
        return None
    taken = "ps14 runs pixel shaders ps.1.1, ps.1.2, ps.1.3 and ps.1.4 (also spelled ps_1_1 ...)"
    if v.major < 0:
        return f"'{v.spelling}' is a vertex-shader version; {taken}. The rest of the listing is not checked"
    if v.major == 1 and v.minor == 0:
        return f"'{v.spelling}' (pixel shader 1.0) is not supported; {taken}: write ps.1.1"
    minor = re.split(r"[._]", v.spelling)[-1].lower() if v.minor < 0 else v.minor  # ps_2_x, ps_3_sw
    return (f"'{v.spelling}' is pixel shader {v.major}.{minor}, which ps14 does not run; {taken}. "
            "The rest of the listing is not checked")


class _Logical:
    """One statement's text, possibly joined from several lines, and where each part came from.

    Microsoft's assembler reads a listing as tokens, with line breaks as blanks (Wine's lexer, which
    its tests check against native ``D3DAssemble``, counts a newline as white space:
    ``dlls/d3dcompiler_43/asmshader.l``), so an instruction may continue on the next line after a
    comma, and a co-issue ``+`` may end the line before the instruction it marks. ps14 joins those
    lines into one statement and maps every column back to its own line.
    """

    __slots__ = ("text", "parts", "first", "first_text")

    def __init__(self, first: int, first_text: str):
        self.text = ""
        #: (offset in ``text``, line, column of that offset on the line), in order
        self.parts: list[tuple[int, int, int]] = []
        self.first = first
        self.first_text = first_text

    def add(self, piece: str, line: int, col: int) -> None:
        if self.text:
            self.text += " "
        self.parts.append((len(self.text), line, col))
        self.text += piece

    def locate(self, col: int) -> tuple[int, int]:
        """(line, column) of 1-based column ``col`` of :attr:`text`."""
        off = col - 1
        at, line, start = self.parts[0]
        for part in self.parts:
            if part[0] <= off:
                at, line, start = part
        return line, start + off - at

    def span(self, col: int, end_col: int) -> Pos:
        line, c = self.locate(max(col, 1))
        end_line, e = self.locate(max(end_col - 1, 1))
        if end_line != line or end_col <= col:
            e = c if end_col <= col else c + (end_col - col) - 1
        return Pos(line, c, e + 1)

    def whole(self) -> Pos:
        return Pos(self.first, 1, len(self.first_text.rstrip()) + 1)


def _logical_lines(lines: list[str]) -> list[tuple[int, str, _Logical | None]]:
    """Statements of a listing: ``(line, text, joined)`` with ``joined`` None for a one-line one."""
    out: list[tuple[int, str, _Logical | None]] = []
    pending: _Logical | None = None  # a statement whose last line ended with ','
    carry: tuple[int, int] | None = None  # (line, column) of a '+' that ended the line before
    for lineno, line in enumerate(lines, start=1):
        m = _COMMENT_START_RE.search(line)
        code = line[:m.start()] if m else line
        stripped = code.rstrip()
        if not stripped.strip():
            continue
        if stripped.lstrip().startswith("#"):
            out.append((lineno, line, None))
            continue
        trailing_plus = stripped.endswith("+") and not stripped.endswith("++")
        plus_col = len(stripped)
        if trailing_plus:
            code = stripped[:-1] + " "
        if pending is None and carry is None and not trailing_plus and not stripped.endswith(","):
            out.append((lineno, line, None))
            continue
        if pending is None:
            pending = _Logical(lineno, line)
            if carry is not None:
                pending.add("+", carry[0], carry[1])
                carry = None
        if code.strip():
            pending.add(code.rstrip(), lineno, 1)
        if trailing_plus:
            carry = (lineno, plus_col)
        if stripped.endswith(",") and not trailing_plus:
            continue
        if pending.text.strip() not in ("", "+"):
            out.append((pending.first, pending.text, pending))
            pending = None
    if pending is not None and pending.text.strip() not in ("", "+"):
        out.append((pending.first, pending.text, pending))
    elif carry is not None:
        out.append((carry[0], lines[carry[0] - 1], None))  # a lone '+' at the end: the parser reports it
    return out


def parse(text: str, filename: str = "<string>", options: LanguageOptions = DEFAULT_OPTIONS, *,
          defines: Mapping[str, str | int | float | None] | None = None,
          include_dirs: Sequence[str | os.PathLike[str]] = ()) -> ParsedListing:
    """Parse a ps.1.1-1.4 listing, running the C preprocessor first when it has directives.

    Parameters
    ----------
    text: the listing (a UTF-8 byte-order mark at its start is dropped).
    filename: used in diagnostics, and to find ``#include "..."`` files beside it.
    options: language choices (``ps14.options``).
    defines: macros defined before the listing (as ``-D NAME=VALUE``); see :mod:`ps14.preprocess`.
    include_dirs: folders searched by ``#include`` (as ``-I DIR``).

    Returns
    -------
    ParsedListing: the statements in order, with positions. Not yet validated. When the listing was
    preprocessed, ``source`` is the preprocessed text and ``origin`` maps it back.

    Raises
    ------
    ShaderError: with every syntax error of the listing, each with its position and a caret (at the
        original file and line of a preprocessed listing).
    """
    text = text.removeprefix("\ufeff")
    if not needs_preprocessing(text, defines):
        return _parse(text, filename, options)
    return parse_preprocessed(preprocess(text, filename, defines, include_dirs), options)


def parse_preprocessed(source_map: SourceMap, options: LanguageOptions = DEFAULT_OPTIONS) -> ParsedListing:
    """Parse text that is already preprocessed (``source_map.text``); diagnostics and the program's
    ``origin`` map back through ``source_map`` (an effect's ``asm { }`` block uses this)."""
    try:
        program = _parse(source_map.text, source_map.filename, options)
    except ShaderError as err:
        raise ShaderError(source_map.remap(err.diagnostics)) from None
    return dataclasses.replace(program, origin=source_map)


@contextlib.contextmanager
def _collector_paused() -> Iterator[None]:
    """Pause Python's cycle collector, if it runs, while a listing's statements are built.

    The statements hold no reference cycles, yet each of the collector's passes walks all of them
    as they accumulate: with it running, a 20,000-line listing parses in about 1.5x the time
    (``benchmarks/bench_parse.py``). It runs again on leaving, also on an error, unless it was
    already off. On leaving, the objects made meanwhile are moved to the oldest generation without
    being walked (``gc.freeze`` then ``gc.unfreeze``), as the first young collection would otherwise
    walk every one of them (a tenth of a second at 20,000 lines) only to find no cycle; the oldest
    generation is walked by the full collections, which run as seldom as before. This is skipped
    when the program froze objects of its own (``gc.unfreeze`` would release them).
    """
    was_on = gc.isenabled()
    if was_on:
        gc.disable()
    try:
        yield
    finally:
        if was_on:
            if gc.get_freeze_count() == 0:
                gc.freeze()
                gc.unfreeze()
            gc.enable()


def _parse(text: str, filename: str, options: LanguageOptions) -> ParsedListing:
    with _collector_paused():
        return _parse_lines(text, filename, options)


def _parse_lines(text: str, filename: str, options: LanguageOptions) -> ParsedListing:
    sink = DiagnosticSink(text, filename)
    cleaned = _blank_block_comments(text, sink)
    statements: list[Statement] = []
    versions: list[Version] = []
    minor = 4  # the version the statements follow: ps.1.4 until a version line says otherwise
    original_lines = text.split("\n")
    line_reader = _LineReader(0, "", sink, options)  # reads each one-line statement in turn
    for lineno, line, joined in _logical_lines(cleaned.split("\n")):
        if "#" in line and line.lstrip().startswith("#"):
            # Reached only by a directive the preprocessor passed through (there is none today).
            col = len(line) - len(line.lstrip()) + 1
            sink.add("P100", "a preprocessor directive after preprocessing", Pos(lineno, col, len(line.rstrip()) + 1))
            continue
        form = _quick_line(line)
        if form is None:
            # lark (imported and built when a line needs it) names what is wrong with the line
            from lark import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

            try:
                form = _from_lark(_parser().parse(line))
            except UnexpectedInput as err:
                col = getattr(err, "column", 1) or 1
                where = joined.span if joined is not None else (lambda c, e, n=lineno: Pos(n, c, e))
                if isinstance(err, UnexpectedCharacters):
                    ch = line[col - 1] if 0 < col <= len(line) else "?"
                    msg = f"unexpected character '{ch}'"
                    span = where(col, col + 1)
                elif isinstance(err, UnexpectedToken):
                    tok = err.token
                    if tok.type == "$END":
                        msg = f"the line ends too early; expected {_words(err.expected)}"
                        end = len(line.rstrip()) + 1
                        span = where(end - 1, end) if joined is not None else Pos(lineno, end, end + 1)
                        if joined is not None:
                            span = Pos(span.line, span.end_col, span.end_col + 1)
                    else:
                        msg = f"unexpected '{_clip(str(tok))}'; expected {_words(err.expected)}"
                        span = where(tok.column or col, tok.end_column or col + 1)
                else:  # pragma: no cover - lark's other error kinds carry no position we can use
                    msg, span = f"cannot parse this line ({type(err).__name__})", Pos(lineno, 1, 2)
                sink.add("P100", msg, span)
                continue
        if form.version is None and form.head is None:
            continue
        if joined is None:
            reader = line_reader
            reader.lineno, reader.text, reader.minor = lineno, original_lines[lineno - 1], minor
        else:
            shown = " ".join(original_lines[n - 1].strip() for n in sorted({p[1] for p in joined.parts}))
            reader = _LineReader(lineno, shown, sink, options, joined, minor)
        if form.version is not None:
            version = reader.version(form.version)
            versions.append(version)
            if len(versions) == 1 and unsupported_version(version) is not None:
                # The rest is another language: the validator gives the one diagnostic about the version
                # (V202), not one per instruction that ps.1.x does not have.
                break
            if len(versions) == 1:
                minor = version.minor
            continue
        stmt = reader.statement(form)
        if stmt is not None:
            statements.append(stmt)
    if sink.items:
        raise ShaderError(sink.sorted())
    return ParsedListing(tuple(statements), tuple(versions), text, filename)
