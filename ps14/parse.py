"""Text -> :class:`ps14.tree.Program`.

The grammar (``grammar.lark``) gives the shape of a line; this module splits opcodes and registers
into their modifiers against the opcode table, turns lark's errors into :class:`Diagnostic` values
that name what was expected in words, and reports every syntax error of a listing at once.
Validation (ranges, phases, slots, read-before-write) is the next stage, ``ps14.validate``.
"""

from __future__ import annotations

import difflib
import re
from functools import lru_cache
from importlib import resources

from lark import Lark, Token, Tree, UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from ps14 import isa
from ps14.diagnostics import DiagnosticSink, ShaderError
from ps14.options import DEFAULT_OPTIONS, LanguageOptions
from ps14.tree import (
    Define,
    Dest,
    Instruction,
    PhaseMarker,
    Pos,
    Program,
    Register,
    Source,
    Statement,
    Version,
)

#: lark terminal names in words, for "expected ..." messages.
TERMINAL_WORDS = {
    "IDENT": "an instruction or register name",
    "NUMBER": "a number",
    "NEG": "'-'",
    "DOT": "'.'",
    "COMMA": "','",
    "COISSUE": "'+'",
    "VERSION": "the version line 'ps.1.4'",
    "$END": "the end of the line",
}

_REGISTER_RE = re.compile(r"^([a-z])([0-9]+)$")
_BLOCK_COMMENT_RE = re.compile(r"/\*.*?\*/", re.S)


@lru_cache(maxsize=1)
def _parser() -> Lark:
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


class _LineReader:
    """Turns the lark tree of one line into a statement, reporting problems to the sink."""

    def __init__(self, lineno: int, text: str, sink: DiagnosticSink, options: LanguageOptions):
        self.lineno = lineno
        self.text = text
        self.sink = sink
        self.options = options

    def pos(self, tok: Token, end: Token | None = None) -> Pos:
        last = end if end is not None else tok
        return Pos(self.lineno, tok.column or 0, last.end_column or (tok.column or 0) + len(tok))

    def error(self, code: str, message: str, pos: Pos) -> None:
        self.sink.add(code, message, pos)

    # -- operands -------------------------------------------------------------------------------
    def register_name(self, tok: Token, name: str) -> Register | None:
        m = _REGISTER_RE.match(name.lower())
        if not m or m.group(1) not in isa.REGISTER_FILES:
            self.error(
                "P110",
                f"'{name}' is not a ps.1.4 register; the register files are r# (temporary), c# (constant), "
                "t# (texture coordinate) and v# (colour)",
                Pos(self.lineno, tok.column or 0, (tok.column or 0) + len(name)),
            )
            return None
        return Register(m.group(1), int(m.group(2)), Pos(self.lineno, tok.column or 0, (tok.column or 0) + len(name)))  # type: ignore[arg-type]

    def selector(self, tree: Tree | None, for_mask: bool) -> tuple[tuple[int, ...] | None, Pos | None]:
        if tree is None:
            return None, None
        dot, ident = tree.children
        assert isinstance(dot, Token) and isinstance(ident, Token)
        letters = ident.lower()
        pos = self.pos(dot, ident)
        if len(letters) > 4 or any(c not in isa.COMPONENT_LETTERS for c in letters):
            self.error("P120", f"'.{ident}' is not a selector or write mask; use letters from xyzw or rgba, "
                       "at most four", pos)
            return None, pos
        if set(letters) & set("xyzw") and set(letters) & set("rgba"):
            self.error("P121", f"'.{ident}' mixes the xyzw and rgba letter sets; use one set", pos)
            return None, pos
        comps = tuple(isa.COMPONENT_LETTERS[c] for c in letters)
        if for_mask and (list(comps) != sorted(set(comps))):
            self.error("P122", f"write mask '.{ident}' must name each component once, in the order "
                       "x, y, z, w (r, g, b, a)", pos)
            return None, pos
        return comps, pos

    def source(self, tree: Tree) -> tuple[Register, str, Tree | None, Pos, bool] | None:
        """Register, modifier name, selector subtree, position and whether '-'/'1-' was written."""
        kids = list(tree.children)
        sel = kids.pop() if kids and isinstance(kids[-1], Tree) else None
        prefix = "none"
        if tree.data == "complement_register":
            one, _neg, ident = kids
            assert isinstance(one, Token) and isinstance(ident, Token)
            if float(one.rstrip("fF")) != 1.0:
                self.error("P111", f"'{one}-' is not a source modifier; only '1-' (invert) exists",
                           self.pos(one))
                return None
            prefix, start = "comp", one
        else:
            if len(kids) == 2:
                neg, ident = kids
                assert isinstance(neg, Token)
                prefix, start = "neg", neg
            else:
                (ident,) = kids
                assert isinstance(ident, Token)
                start = ident
        assert isinstance(ident, Token) and isinstance(start, Token)
        name, *suffixes = str(ident).split("_")
        reg = self.register_name(ident, name)
        pos = self.pos(start, sel.children[1] if sel is not None else ident)  # type: ignore[arg-type]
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

    def operand_source(self, tree: Tree) -> Source | None:
        got = self.source(tree)
        if got is None:
            return None
        reg, modifier, sel, pos, _ = got
        comps, sel_pos = self.selector(sel, for_mask=False)
        if sel is not None and comps is None:
            return None
        swizzle = isa.IDENTITY if comps is None else tuple((list(comps) + [comps[-1]] * 4)[:4])
        return Source(reg, modifier, swizzle, pos, sel_pos)  # type: ignore[arg-type]

    def operand_dest(self, tree: Tree) -> Dest | None:
        got = self.source(tree)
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
        mask = "xyzw" if comps is None else "".join(isa.XYZW[c] for c in comps)
        return Dest(reg, mask, pos, mask_pos)

    # -- statements -----------------------------------------------------------------------------
    def statement(self, tree: Tree) -> Statement | None:
        kids = list(tree.children)
        coissue = False
        if isinstance(kids[0], Token) and kids[0].type == "COISSUE":
            coissue = True
            kids.pop(0)
        head = kids.pop(0)
        assert isinstance(head, Token)
        operands: list[Tree] = list(kids[0].children) if kids and isinstance(kids[0], Tree) else []
        name, *mods = str(head).lower().split("_")
        info = isa.OPCODES.get(name)
        head_pos = self.pos(head)
        if info is None:
            close = difflib.get_close_matches(name, list(isa.OPCODES), n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            self.error("P102", f"'{name}' is not a ps.1.4 instruction{hint} (ps14 ops lists them)", head_pos)
            return None
        line_pos = Pos(self.lineno, 1, len(self.text.rstrip()) + 1)
        if info.kind == "phase" or info.kind == "nop":
            if mods or operands:
                self.error("P103", f"'{info.name}' takes no modifiers and no operands", head_pos)
                return None
            if coissue:
                self.error("P104", f"'{info.name}' cannot be co-issued; only arithmetic instructions pair",
                           head_pos)
            if info.kind == "phase":
                return PhaseMarker(head_pos, self.text)
            return Instruction("nop", coissue=coissue, pos=head_pos, text=self.text)
        shift, sat = self.instruction_modifiers(head, name, mods)
        if shift is None:
            return None
        if info.kind == "def":
            return self.define(head, operands, line_pos, bool(mods) or coissue)
        want = int(info.has_dest) + info.n_src
        if len(operands) != want:
            noun = "operand" if want == 1 else "operands"
            self.error("P105", f"'{info.name}' takes {want} {noun} ({'destination' if info.has_dest else ''}"
                       f"{', ' if info.n_src and info.has_dest else ''}"
                       f"{str(info.n_src) + ' source' + ('s' if info.n_src > 1 else '') if info.n_src else ''}),"
                       f" not {len(operands)}", head_pos)
            return None
        if any(t.data == "number" for t in operands):
            bad = next(t for t in operands if t.data == "number")
            first = bad.children[0]
            assert isinstance(first, Token)
            self.error("P106", f"'{info.name}' takes registers, not numbers; put the value in a constant with "
                       "def", self.pos(first, bad.children[-1]))  # type: ignore[arg-type]
            return None
        dest = self.operand_dest(operands[0]) if info.has_dest else None
        srcs = [self.operand_source(t) for t in operands[int(info.has_dest):]]
        if (info.has_dest and dest is None) or any(s is None for s in srcs):
            return None
        return Instruction(info.name, dest, tuple(s for s in srcs if s is not None), shift, sat, coissue,
                           head_pos, self.text)

    def instruction_modifiers(self, head: Token, name: str, mods: list[str]) -> tuple[int | None, bool]:
        shift, sat, seen_sat = 0, False, False
        for i, m in enumerate(mods):
            where = Pos(self.lineno, (head.column or 0), (head.column or 0) + len(head))
            if m == "sat":
                if sat:
                    self.error("P107", "_sat is written twice", where)
                    return None, False
                if i != len(mods) - 1 and not self.options.sat_before_shift:
                    self.error("P107", "write the shift before _sat (add_x2_sat)", where)
                    return None, False
                sat, seen_sat = True, True
            elif m in isa.SHIFT_SUFFIXES:
                if shift:
                    self.error("P107", "only one of _x2 _x4 _x8 _d2 _d4 _d8 may be used, with an optional _sat",
                               where)
                    return None, False
                shift = isa.SHIFT_SUFFIXES[m]
            else:
                self.error("P107", f"'_{m}' is not an instruction modifier; the modifiers are _x2 _x4 _x8 _d2 _d4 "
                           "_d8 and _sat", where)
                return None, False
        del seen_sat
        return shift, sat

    def define(self, head: Token, operands: list[Tree], line_pos: Pos, bad_mods: bool) -> Define | None:
        if bad_mods:
            self.error("P108", "def takes no modifiers and is never co-issued", self.pos(head))
            return None
        if len(operands) != 5 or operands[0].data == "number" or any(t.data != "number" for t in operands[1:]):
            self.error("P109", "def is written 'def c#, x, y, z, w' with four numbers", line_pos)
            return None
        dest = self.operand_dest(operands[0])
        if dest is None:
            return None
        values = []
        for t in operands[1:]:
            toks = [c for c in t.children if isinstance(c, Token)]
            text = "".join(str(c) for c in toks).rstrip("fF")
            values.append(float(text))
        return Define(dest.reg, (values[0], values[1], values[2], values[3]), line_pos, self.text, dest.mask)

    def version(self, tree: Tree) -> Version:
        tok = tree.children[0]
        assert isinstance(tok, Token)
        nums = re.findall(r"[0-9]+", str(tok))
        kind = str(tok)[:2].lower()
        major, minor = int(nums[0]), int(nums[1])
        if kind == "vs":
            major = -major  # marks a vertex-shader version for the validator's message
        return Version(major, minor, self.pos(tok), str(tok))


def parse(text: str, filename: str = "<string>", options: LanguageOptions = DEFAULT_OPTIONS) -> Program:
    """Parse a ps.1.4 listing.

    Parameters
    ----------
    text: the listing.
    filename: used in diagnostics.
    options: language choices (``ps14.options``).

    Returns
    -------
    Program: the statements in order, with positions. Not yet validated.

    Raises
    ------
    ShaderError: with every syntax error of the listing, each with its position and a caret.
    """
    sink = DiagnosticSink(text, filename)
    cleaned = _blank_block_comments(text, sink)
    statements: list[Statement] = []
    versions: list[Version] = []
    parser = _parser()
    for lineno, line in enumerate(cleaned.split("\n"), start=1):
        if not line.strip():
            continue
        if line.lstrip().startswith("#"):
            col = len(line) - len(line.lstrip()) + 1
            sink.add("P100", "preprocessor directives are not supported; expand #define and #include "
                     "before assembling", Pos(lineno, col, len(line.rstrip()) + 1))
            continue
        try:
            tree = parser.parse(line)
        except UnexpectedInput as err:
            col = getattr(err, "column", 1) or 1
            if isinstance(err, UnexpectedCharacters):
                ch = line[col - 1] if 0 < col <= len(line) else "?"
                msg = f"unexpected character '{ch}'"
                span = Pos(lineno, col, col + 1)
            elif isinstance(err, UnexpectedToken):
                tok = err.token
                if tok.type == "$END":
                    msg = f"the line ends too early; expected {_words(err.expected)}"
                    end = len(line.rstrip()) + 1
                    span = Pos(lineno, end, end + 1)
                else:
                    msg = f"unexpected '{tok}'; expected {_words(err.expected)}"
                    span = Pos(lineno, tok.column or col, tok.end_column or col + 1)
            else:  # pragma: no cover - lark's other error kinds carry no position we can use
                msg, span = f"cannot parse this line ({type(err).__name__})", Pos(lineno, 1, 2)
            sink.add("P100", msg, span)
            continue
        if not tree.children:
            continue
        reader = _LineReader(lineno, text.split("\n")[lineno - 1], sink, options)
        node = tree.children[0]
        assert isinstance(node, Tree)
        if node.data == "version":
            versions.append(reader.version(node))
            continue
        stmt = reader.statement(node)
        if stmt is not None:
            statements.append(stmt)
    if sink.items:
        raise ShaderError(sink.sorted())
    return Program(tuple(statements), tuple(versions), text, filename)
