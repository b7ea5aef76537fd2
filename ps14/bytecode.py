"""D3D9 shader bytecode for ps_1_1 to ps_1_4: :func:`encode`, :func:`decode` and hex text.

The token stream is the one Microsoft's assembler writes for ``ps_1_1``-``ps_1_4`` (D3DAssemble with or
without D3DCOMPILE_SKIP_VALIDATION): the version token (0xFFFF0101 ... 0xFFFF0104), one instruction token
per statement followed by its parameter tokens, and the end token. ps_1_x instruction tokens carry no
length, so the decoder takes each instruction's operand count from the opcode table of the version
(``ps14.isa``: tex and texld share a code, so do texcoord and texcrd); nothing here re-lists opcodes.
In ps_1_1-1_3 a texture instruction's destination is a texture register (type 3), t(m).

The decoder accepts exactly the streams whose canonical text (:func:`ps14.tree.format_program`)
assembles back to the same tokens, comments aside; anything else is a :class:`ShaderError` with a
``B3xx`` code that names the token index, its value and what was expected. It never raises anything
else, whatever the input. Decoded statements carry the positions of that canonical text (line 1 is
``ps.1.4``, statement ``k`` is on line ``k + 2``), so later stages can point at decoded programs.

Token layout (Microsoft's D3D9 shader bytecode documentation: version, instruction, destination
and source parameter tokens)::

    instruction  bits 0-15 opcode, 16-23 controls (0), 24-27 length (0 below 2.0), 28 predicated (0),
                 29 reserved (0), 30 co-issue, 31 zero
    destination  bit 31 set, 28-30 + 11-12 register type, 0-10 index, 13 relative (0), 14-15 (0),
                 16-19 write mask, 20-23 result modifier (1 = saturate), 24-27 signed shift
    source       bit 31 set, 28-30 + 11-12 register type, 0-10 index, 13 relative (0), 14-15 (0),
                 16-23 swizzle (2 bits a component), 24-27 source modifier (D3DSPSM)
    def          opcode 0x51, a destination token, four IEEE float32 bit patterns
    comment      low word 0xFFFE, DWORD count in bits 16-30, then that many DWORDs

References
----------
docs/reference.md; Wine's d3dcompiler assembler tests (dlls/d3dcompiler_43/tests/asm.c,
run against native D3DAssemble); vkd3d-shader libs/vkd3d-shader/d3dbc.c (field definitions).
"""

from __future__ import annotations

import math
import operator
import re
import struct
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, replace

from ps14 import isa
from ps14.diagnostics import Diagnostic, ShaderError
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
    format_program,
    format_swizzle,
)

# -- token fields (the one place the layout is written down) ---------------------------------------
#: Parameter tokens (destination and source) have bit 31 set; instruction tokens have it clear.
PARAM_BIT = 1 << 31
#: Register type: its low three bits in 28-30, its high two bits in 11-12 (D3DSP_REGTYPE_*).
REGTYPE_LOW_SHIFT = 28
REGTYPE_LOW_MASK = 0x7 << REGTYPE_LOW_SHIFT
REGTYPE_HIGH_SHIFT = 11
REGTYPE_HIGH_MASK = 0x3 << REGTYPE_HIGH_SHIFT
#: Register number, bits 0-10.
REG_INDEX_MASK = 0x7FF
#: Relative addressing (vs and ps_3_0 only) and two reserved bits; all zero in ps_1_4.
RELATIVE_BIT = 1 << 13
PARAM_RESERVED_MASK = 0x3 << 14
#: Destination: write mask (x = bit 16 ... w = bit 19), result modifier, signed shift.
WRITEMASK_SHIFT = 16
WRITEMASK_MASK = 0xF << WRITEMASK_SHIFT
RESULTMOD_SHIFT = 20
RESULTMOD_MASK = 0xF << RESULTMOD_SHIFT
RESULTMOD_SATURATE = 0x1
SHIFT_SHIFT = 24
SHIFT_MASK = 0xF << SHIFT_SHIFT
#: Source: swizzle, two bits per component (component i in bits 16 + 2i), and D3DSPSM code.
SWIZZLE_SHIFT = 16
SWIZZLE_MASK = 0xFF << SWIZZLE_SHIFT
SRCMOD_SHIFT = 24
SRCMOD_MASK = 0xF << SRCMOD_SHIFT
#: Instruction token fields besides the opcode and the co-issue bit (isa.COISSUE_BIT).
OPCODE_MASK = 0xFFFF
OPCODE_CONTROLS_MASK = 0xFF << 16
LENGTH_MASK = 0xF << 24
PREDICATED_BIT = 1 << 28
INSTRUCTION_RESERVED_MASK = (1 << 29) | (1 << 31)
#: Comment tokens: DWORD count in bits 16-30 (bit 31 is zero like every instruction token).
COMMENT_COUNT_SHIFT = 16
COMMENT_COUNT_MASK = 0x7FFF << COMMENT_COUNT_SHIFT
#: Version tokens: high word 0xFFFF for pixel shaders, 0xFFFE for vertex shaders; major, minor bytes.
PIXEL_VERSION_WORD = 0xFFFF
VERTEX_VERSION_WORD = 0xFFFE
#: Number of float32 literals after a def's destination token.
DEF_VALUES = 4

_MASK_BITS = {c: 1 << i for i, c in enumerate(isa.XYZW)}
_DWORD = 0xFFFFFFFF

#: Every decode error code, with what it means (for ``ps14 check --codes`` and the docs).
DECODE_ERRORS: dict[str, str] = {
    "B300": "empty input: no tokens at all",
    "B301": "byte length is not a multiple of 4 (bytecode is a sequence of 32-bit little-endian DWORDs)",
    "B302": "hex text that is not a list of DWORDs",
    "B303": "the first token is not a ps_1_1 to ps_1_4 version token (0xFFFF0101 to 0xFFFF0104)",
    "B304": "unknown opcode",
    "B305": "the stream ends inside an instruction or comment",
    "B306": "no end token 0x0000FFFF",
    "B307": "tokens after the end token",
    "B308": "a register type that ps_1_4 does not have",
    "B309": "a malformed parameter token (bit 31 clear, relative addressing or reserved bits set)",
    "B310": "a destination modifier that ps_1_4 does not have (result modifier or shift)",
    "B311": "a source modifier that ps_1_4 does not have",
    "B312": "a malformed instruction token (controls, length, predicate or reserved bits, bad co-issue)",
    "B313": "a write mask that the text cannot express (empty, or partial on def)",
    "B314": "a def value that the text cannot express (infinity or NaN)",
    "B315": "a token that is not an integer in 0 .. 0xFFFFFFFF",
    "B320": "a program that cannot be encoded as ps_1_1-1_4 (wrong version, bad register, missing operand)",
}


#: What a stream of bytecode starts with (the B300 diagnostics say so).
_VERSION_FIRST = "expected a ps_1_1 to ps_1_4 version token (0xffff0101 to 0xffff0104) first"


def _fail(code: str, message: str, filename: str) -> ShaderError:
    return ShaderError(Diagnostic(code, message, filename=filename))


def _hex(value: int) -> str:
    return f"0x{value:08x}"


# -- encoding ------------------------------------------------------------------------------------
def _register_bits(reg: Register, filename: str) -> int:
    rf = isa.REGISTER_FILES.get(reg.file)
    if rf is None:
        raise _fail("B320", f"'{reg}': no such register file; ps_1_4 has r#, v#, c# and t#", filename)
    if not 0 <= reg.index <= REG_INDEX_MASK:
        raise _fail("B320", f"'{reg}': register number {reg.index} does not fit the token's 11 bits "
                    f"(0..{REG_INDEX_MASK})", filename)
    kind = rf.token_type
    return (PARAM_BIT | ((kind & 0x7) << REGTYPE_LOW_SHIFT) | (((kind >> 3) & 0x3) << REGTYPE_HIGH_SHIFT)
            | reg.index)


def _mask_bits(mask: str) -> int:
    return sum(_MASK_BITS[c] for c in mask) << WRITEMASK_SHIFT


def encode_dest(reg: Register, mask: str = "xyzw", shift: int = 0, saturate: bool = False,
                filename: str = "<string>") -> int:
    """One destination parameter token.

    Parameters
    ----------
    reg: the register written.
    mask: the write mask as letters over ``xyzw``.
    shift: the instruction's shift (log2 of its scale, -3..3).
    saturate: the ``_sat`` modifier.
    """
    if shift not in isa.SHIFT_TEXT and shift != 0:
        raise _fail("B320", f"shift {shift} has no encoding; ps_1_4 has _x2 _x4 _x8 _d2 _d4 _d8", filename)
    return (_register_bits(reg, filename) | _mask_bits(mask)
            | ((RESULTMOD_SATURATE if saturate else 0) << RESULTMOD_SHIFT)
            | ((shift & 0xF) << SHIFT_SHIFT))


def encode_source(src: Source, filename: str = "<string>") -> int:
    """One source parameter token: register, swizzle and D3DSPSM modifier code."""
    swizzle = sum((c & 0x3) << (2 * i) for i, c in enumerate(src.swizzle))
    return (_register_bits(src.reg, filename) | (swizzle << SWIZZLE_SHIFT)
            | (isa.SOURCE_MODIFIERS[src.modifier].token << SRCMOD_SHIFT))


def float_bits(value: float) -> int:
    """The IEEE float32 bit pattern of ``value``, rounded to nearest (overflow gives infinity)."""
    try:
        (bits,) = struct.unpack("<I", struct.pack("<f", value))  # (C's float cast: round to nearest)
    except OverflowError:  # (beyond float32's largest finite value after rounding)
        bits = 0x7F800000 | (0x80000000 if value < 0 else 0)
    return int(bits)


def _shortest_float32(value: float) -> float:
    """The shortest decimal that reads back as the float32 ``value`` (numpy's Dragon4, imported
    here: the assembler and checker run without numpy)."""
    import numpy as np

    return float(np.format_float_scientific(np.float32(value), unique=True))


def encode_statement(stmt: Statement, filename: str = "<string>") -> list[int]:
    """The tokens of one statement (instruction token first)."""
    if isinstance(stmt, PhaseMarker):
        return [isa.OPCODES["phase"].token]
    if isinstance(stmt, Define):
        return [isa.OPCODES["def"].token, encode_dest(stmt.reg, stmt.mask, filename=filename)] + [
            float_bits(v) for v in stmt.values]
    info = isa.ALL_OPCODES.get(stmt.opcode)
    if info is None or info.kind in ("def", "phase"):
        raise _fail("B320", f"'{stmt.opcode}' is not an instruction that ps_1_x encodes", filename)
    head = info.token | (isa.COISSUE_BIT if stmt.coissue else 0)
    tokens = [head]
    if info.has_dest:
        if stmt.dest is None:
            raise _fail("B320", f"'{stmt.opcode}' needs a destination", filename)
        tokens.append(encode_dest(stmt.dest.reg, stmt.dest.mask, stmt.shift, stmt.saturate, filename))
    if len(stmt.sources) != info.n_src:
        raise _fail("B320", f"'{stmt.opcode}' takes {info.n_src} source(s), not {len(stmt.sources)}",
                    filename)
    tokens += [encode_source(s, filename) for s in stmt.sources]
    return tokens


def encode(program: ParsedListing) -> list[int]:
    """The DWORD stream Microsoft's assembler writes for a ps_1_1-1_4 program.

    Statements are encoded in program order (defs where they are written), whether or not the program
    passes validation, as D3DAssemble does with D3DCOMPILE_SKIP_VALIDATION (e.g. ``texld r5, c0``,
    ``texcrd_sat r4, t3``). A program without a version line is encoded as ps_1_4.

    Parameters
    ----------
    program: a parsed (not necessarily valid) program.

    Returns
    -------
    list[int]: the tokens, the version (``0xFFFF0104`` for ps_1_4, ``0xFFFF0101`` for ps_1_1 ...) first and
    end ``0x0000FFFF`` last.

    Raises
    ------
    ShaderError: ``B320`` when the program declares another shader version, or names a register or
        modifier that has no ps_1_4 encoding.
    """
    version = program.version
    if version is not None and (version.major != 1 or version.minor not in isa.VERSIONS):
        kind = "vs" if version.major < 0 else "ps"
        minor = "x" if version.minor < 0 else version.minor
        raise _fail("B320", f"the listing declares {kind}_{abs(version.major)}_{minor}; ps14 encodes "
                    "ps_1_1, ps_1_2, ps_1_3 and ps_1_4", program.filename)
    tokens = [program.rules.version_token]
    for stmt in program.statements:
        tokens += encode_statement(stmt, program.filename)
    tokens.append(isa.END_TOKEN)
    return tokens


def to_bytes(tokens: Sequence[int]) -> bytes:
    """Tokens as little-endian DWORDs, the layout of a ``.bin``/``.pso`` file and of D3D's blobs."""
    return struct.pack(f"<{len(tokens)}I", *tokens)


# -- decoding ------------------------------------------------------------------------------------
@dataclass(frozen=True)
class _Chunk:
    """One run of tokens: a statement (without positions yet), or a comment when ``stmt`` is None."""

    start: int
    end: int
    stmt: Statement | None


class _Reader:
    """Walks a token list, checking every field; errors name the token index and value."""

    def __init__(self, tokens: list[int], filename: str):
        self.tokens = tokens
        self.filename = filename
        #: the minor version of the stream (its version token says; 4 until it is read)
        self.minor = 4

    def error(self, code: str, index: int, what: str) -> ShaderError:
        value = self.tokens[index] if 0 <= index < len(self.tokens) else None
        at = f"token {index} ({_hex(value)})" if value is not None else f"token {index}"
        return _fail(code, f"{at}: {what}", self.filename)

    def version(self) -> None:
        tok = self.tokens[0]
        for rules in isa.VERSIONS.values():
            if tok == rules.version_token:
                self.minor = rules.minor
                return
        word, major, minor = tok >> 16, (tok >> 8) & 0xFF, tok & 0xFF
        # The version first, then what ps14 reads, as the listing's V202 (ps14.parse.unsupported_version).
        taken = "ps14 reads pixel shaders ps_1_1 to ps_1_4 (version tokens 0xffff0101 to 0xffff0104)"
        if word in (PIXEL_VERSION_WORD, VERTEX_VERSION_WORD):
            kind = "pixel shader" if word == PIXEL_VERSION_WORD else "vertex shader"
            name = f"{'ps' if word == PIXEL_VERSION_WORD else 'vs'}_{major}_{minor}"
            raise _fail("B303", f"{name} bytecode (token 0, {_hex(tok)}) is {kind} {major}.{minor}, which ps14 "
                        f"does not read; {taken}. The rest of the stream is not decoded", self.filename)
        raise _fail("B303", f"token 0 ({_hex(tok)}) is not a shader version token; {taken}", self.filename)

    @property
    def name(self) -> str:
        return f"ps_1_{self.minor}"

    def register(self, index: int, role: str) -> Register:
        tok = self.tokens[index]
        if not tok & PARAM_BIT:
            raise self.error("B309", index, f"expected a {role} parameter token (bit 31 set); is the "
                             "instruction before it missing an operand?")
        if tok & (RELATIVE_BIT | PARAM_RESERVED_MASK):
            raise self.error("B309", index, f"{role} token has relative addressing or reserved bits 13-15 "
                             f"set; {self.name} has neither")
        kind = ((tok & REGTYPE_LOW_MASK) >> REGTYPE_LOW_SHIFT) | (
            ((tok & REGTYPE_HIGH_MASK) >> REGTYPE_HIGH_SHIFT) << 3)
        letter = isa.REGISTER_TYPE_BY_TOKEN.get(kind)
        if letter is None:
            known = ", ".join(f"{rf.token_type} ({rf.letter}#)" for rf in isa.REGISTER_FILES.values())
            raise self.error("B308", index, f"register type {kind} in a {role} token; {self.name} has types "
                             f"{known}")
        return Register(letter, tok & REG_INDEX_MASK)

    def dest(self, index: int) -> tuple[Dest, int, bool]:
        reg = self.register(index, "destination")
        tok = self.tokens[index]
        bits = (tok & WRITEMASK_MASK) >> WRITEMASK_SHIFT
        if bits == 0:
            raise self.error("B313", index, "empty write mask (bits 16-19); a destination writes at least "
                             "one component")
        mask = "".join(c for c in isa.XYZW if bits & _MASK_BITS[c])
        resmod = (tok & RESULTMOD_MASK) >> RESULTMOD_SHIFT
        if resmod not in (0, RESULTMOD_SATURATE):
            raise self.error("B310", index, f"result modifier {resmod:#x} (bits 20-23); {self.name} has only "
                             f"saturate ({RESULTMOD_SATURATE:#x})")
        nibble = (tok & SHIFT_MASK) >> SHIFT_SHIFT
        shift = nibble - 16 if nibble >= 8 else nibble
        if shift != 0 and shift not in isa.SHIFT_TEXT:
            codes = ", ".join(f"_{t}={s & 0xF:#x}" for s, t in sorted(isa.SHIFT_TEXT.items()))
            raise self.error("B310", index, f"shift {nibble:#x} (bits 24-27); {self.name} has {codes}")
        return Dest(reg, mask), shift, bool(resmod)

    def source(self, index: int) -> Source:
        reg = self.register(index, "source")
        tok = self.tokens[index]
        code = (tok & SRCMOD_MASK) >> SRCMOD_SHIFT
        mod = isa.SOURCE_MODIFIER_BY_TOKEN.get(code)
        if mod is None:
            raise self.error("B311", index, f"source modifier {code} (bits 24-27); {self.name} has codes 0-"
                             f"{max(isa.SOURCE_MODIFIER_BY_TOKEN)}")
        sw = (tok & SWIZZLE_MASK) >> SWIZZLE_SHIFT
        swizzle = ((sw >> 0) & 3, (sw >> 2) & 3, (sw >> 4) & 3, (sw >> 6) & 3)
        return Source(reg, mod.name, swizzle)

    def need(self, index: int, count: int, what: str) -> None:
        if index + count > len(self.tokens):
            have = len(self.tokens) - index
            raise self.error("B305", index - 1, f"{what} needs {count} more token(s) but the stream has "
                             f"{have}; it is truncated")

    def walk(self) -> Iterator[_Chunk]:
        """Yield every statement and comment after the version token, up to the end token."""
        if not self.tokens:
            raise _fail("B300", "no tokens; " + _VERSION_FIRST,
                        self.filename)
        self.version()
        i = 1
        while True:
            if i >= len(self.tokens):
                raise _fail("B306", f"the stream ends after token {i - 1} without the end token 0x0000ffff",
                            self.filename)
            tok = self.tokens[i]
            if tok == isa.END_TOKEN:
                if i + 1 != len(self.tokens):
                    extra = len(self.tokens) - i - 1
                    raise self.error("B307", i + 1, f"{extra} token(s) after the end token (token {i}); "
                                     "expected nothing more")
                return
            opcode = tok & OPCODE_MASK
            if opcode == isa.COMMENT_OPCODE and not tok & INSTRUCTION_RESERVED_MASK:
                count = (tok & COMMENT_COUNT_MASK) >> COMMENT_COUNT_SHIFT
                self.need(i + 1, count, "this comment")
                yield _Chunk(i, i + 1 + count, None)
                i += 1 + count
                continue
            chunk = self.instruction(i)
            yield chunk
            i = chunk.end

    def instruction(self, i: int) -> _Chunk:
        tok = self.tokens[i]
        if tok & PARAM_BIT:
            raise self.error("B312", i, "expected an instruction token (bit 31 clear), found a parameter "
                             "token; does the instruction before it have too many operands?")
        opcode = tok & OPCODE_MASK
        table = isa.opcode_by_token(self.minor)
        info = table.get(opcode)
        if info is None or opcode == isa.END_TOKEN:
            names = ", ".join(f"{o.name} {o.token:#x}" for o in sorted(table.values(), key=lambda o: o.token))
            raise self.error("B304", i, f"unknown opcode {opcode:#06x}; {self.name} has {names}")
        extra = tok & (OPCODE_CONTROLS_MASK | LENGTH_MASK | PREDICATED_BIT | INSTRUCTION_RESERVED_MASK)
        if extra:
            raise self.error("B312", i, f"bits {extra:#010x} set in the instruction token; {self.name} uses "
                             "only the opcode (bits 0-15) and co-issue (bit 30)")
        coissue = bool(tok & isa.COISSUE_BIT)
        if coissue and info.kind in ("def", "phase", "nop"):
            raise self.error("B312", i, f"co-issue bit on '{info.name}'; only instructions with operands "
                             "pair with the one before")
        n_params = int(info.has_dest) + info.n_src + (DEF_VALUES if info.kind == "def" else 0)
        self.need(i + 1, n_params, f"'{info.name}'")
        j = i + 1
        stmt: Statement
        if info.kind == "phase":
            stmt = PhaseMarker()
        elif info.kind == "def":
            dest, shift, sat = self.dest(j)
            if dest.mask != "xyzw" or shift or sat:
                raise self.error("B313", j, "def's destination must have the full mask and no modifiers "
                                 "(the def text has no place for them)")
            values: list[float] = []
            for k in range(DEF_VALUES):
                bits = self.tokens[j + 1 + k]
                (value,) = struct.unpack("<f", struct.pack("<I", bits))
                if not math.isfinite(value):
                    raise self.error("B314", j + 1 + k, "def value is infinite or NaN; a def takes finite "
                                     "numbers")
                # Keep the value the canonical text reads back as (the shortest decimal that rounds to
                # these float32 bits), so a decoded program equals the parse of its listing.
                values.append(_shortest_float32(value))
            stmt = Define(dest.reg, (values[0], values[1], values[2], values[3]))
        else:
            dest_opt: Dest | None = None
            shift, sat = 0, False
            if info.has_dest:
                dest_opt, shift, sat = self.dest(j)
                j += 1
            sources = tuple(self.source(j + k) for k in range(info.n_src))
            stmt = Instruction(info.name, dest_opt, sources, shift, sat, coissue)
        return _Chunk(i, i + 1 + n_params, stmt)


class _LineBuilder:
    """Builds one canonical line piece by piece, returning the span of each piece as the parser would."""

    def __init__(self, line: int):
        self.line = line
        self.text = ""

    def add(self, piece: str) -> Pos:
        start = len(self.text) + 1
        self.text += piece
        return Pos(self.line, start, len(self.text) + 1)

    def register(self, reg: Register) -> Register:
        return replace(reg, pos=self.add(str(reg)))

    def selector(self, text: str) -> Pos | None:
        return self.add(text) if text else None

    def dest(self, dest: Dest) -> Dest:
        start = len(self.text) + 1
        reg = self.register(dest.reg)
        mask_pos = self.selector("" if dest.mask == "xyzw" else "." + dest.mask)
        return replace(dest, reg=reg, pos=Pos(self.line, start, len(self.text) + 1), mask_pos=mask_pos)

    def source(self, src: Source) -> Source:
        mod = isa.SOURCE_MODIFIERS[src.modifier]
        start = len(self.text) + 1
        self.add(mod.prefix)
        reg = self.register(src.reg)
        self.add(mod.suffix)
        sel_pos = self.selector(format_swizzle(src.swizzle))
        return replace(src, reg=reg, pos=Pos(self.line, start, len(self.text) + 1), selector_pos=sel_pos)


def place(stmt: Statement, line: int) -> Statement:
    """``stmt`` with the positions and text it has as line ``line`` of the canonical listing.

    The spans are those the parser gives when it reads that line: an instruction's ``pos`` is its
    opcode (with modifiers), a def's is the whole line, each operand's covers its prefix to its selector.
    """
    b = _LineBuilder(line)
    if isinstance(stmt, PhaseMarker):
        pos = b.add(str(stmt))
        return replace(stmt, pos=pos, text=b.text)
    if isinstance(stmt, Define):
        b.add("def ")
        reg = b.register(stmt.reg)
        b.add(str(stmt)[len(b.text):])
        return replace(stmt, reg=reg, pos=Pos(line, 1, len(b.text) + 1), text=b.text)
    if stmt.coissue:
        b.add("+")
    head = str(stmt).lstrip("+").split(" ", 1)[0]
    pos = b.add(head)
    dest = None
    if stmt.dest is not None:
        b.add(" ")
        dest = b.dest(stmt.dest)
    sources = []
    for k, src in enumerate(stmt.sources):
        b.add(", " if (dest is not None or k) else " ")
        sources.append(b.source(src))
    return replace(stmt, dest=dest, sources=tuple(sources), pos=pos, text=b.text)


def _as_tokens(data: bytes | bytearray | memoryview | str | Sequence[int], filename: str) -> list[int]:
    """Bytes (binary or hex text), hex text or a sequence of ints -> checked DWORDs."""
    if isinstance(data, str):
        return read_hex(data, filename)
    if isinstance(data, (bytes, bytearray, memoryview)):
        raw = bytes(data)
        if not raw:
            raise _fail("B300", "no bytes; " + _VERSION_FIRST, filename)
        if not _binary_version(raw) and _is_text(raw):
            return read_hex(raw.decode("utf-8"), filename)
        if len(raw) % 4:
            raise _fail("B301", f"{len(raw)} bytes is not a whole number of DWORDs ({len(raw) % 4} byte(s) "
                        "left over); bytecode is 32-bit little-endian tokens", filename)
        return list(struct.unpack(f"<{len(raw) // 4}I", raw))
    try:
        items = list(data)
    except TypeError:
        raise _fail("B315", f"cannot read bytecode from a {type(data).__name__}; pass bytes, hex text or a "
                    "sequence of DWORDs", filename) from None
    tokens = []
    for k, item in enumerate(items):
        try:
            value = operator.index(item)
        except TypeError:
            raise _fail("B315", f"token {k} ({item!r}) is not an integer", filename) from None
        if not 0 <= value <= _DWORD:
            raise _fail("B315", f"token {k} ({value}) is not a DWORD; expected 0 .. 0xffffffff", filename)
        tokens.append(value)
    return tokens


def decode(data: bytes | str | Sequence[int], filename: str = "<bytecode>") -> ParsedListing:
    """D3D9 bytecode -> :class:`~ps14.tree.ParsedListing`.

    Parameters
    ----------
    data: little-endian bytes, hex text (anything :func:`read_hex` reads, also as bytes) or DWORDs.
    filename: used in diagnostics.

    Returns
    -------
    ParsedListing: the statements, each carrying the position and text of its line in the canonical listing
        (``format_program`` of the result, whose line 1 is the version, ``ps.1.4`` ...); ``source`` is that
        listing.
        Comment tokens are skipped. The program is decoded, not validated.

    Raises
    ------
    ShaderError: a ``B3xx`` diagnostic (see :data:`DECODE_ERRORS`) naming the token index and value and
        what was expected. No other exception escapes, whatever the input.
    """
    try:
        tokens = _as_tokens(data, filename)
        reader = _Reader(tokens, filename)
        statements = [c.stmt for c in reader.walk() if c.stmt is not None]
        placed = tuple(place(s, k + 2) for k, s in enumerate(statements))
        name = isa.VERSIONS[reader.minor].name
        program = ParsedListing(placed, (Version(1, reader.minor, Pos(1, 1, len(name) + 1), name),),
                                filename=filename)
        return replace(program, source=format_program(program))
    except ShaderError:
        raise
    except Exception as err:  # pragma: no cover - a decoder bug must still surface as a ShaderError
        raise _fail("B315", f"cannot decode this input ({type(err).__name__}: {err})", filename) from None


# -- hex text ------------------------------------------------------------------------------------
_COMMENT_RE = re.compile(r"/\*.*?\*/|//[^\n]*|;[^\n]*", re.S)
#: ``#if 0`` ... ``#endif`` (fxc /Fh puts the disassembly there); other directive lines are dropped.
_IF0_RE = re.compile(r"^[ \t]*#[ \t]*if[ \t]+0\b.*?^[ \t]*#[ \t]*endif\b[^\n]*", re.S | re.M)
_DIRECTIVE_RE = re.compile(r"^[ \t]*#[^\n]*", re.M)
#: A C array declaration up to its brace, e.g. ``const DWORD g_ps14_main[] = {``.
_DECL_RE = re.compile(r"\b(?:[A-Za-z_]\w*[ \t\n*]+)*[A-Za-z_]\w*[ \t]*\[[ \t]*\w*[ \t]*\][ \t\n]*=[ \t\n]*\{")
_SEPARATORS_RE = re.compile(r"[{},]")
_ITEM_RE = re.compile(r"\S+")
_DWORD_RE = re.compile(r"(?:0[xX]([0-9a-fA-F]{1,8})[uUlL]*|([0-9a-fA-F]{8}))")


def _blank(m: re.Match[str]) -> str:
    return "".join(c if c == "\n" else " " for c in m.group(0))


def _clean_hex_text(text: str) -> str:
    """Comments, directives, C declarations and separators blanked, keeping every line and column."""
    text = text.lstrip("\ufeff")
    text = _IF0_RE.sub(_blank, text)
    text = _COMMENT_RE.sub(_blank, text)
    if "/*" in text:
        text = text[:text.index("/*")]  # an unterminated block comment runs to the end
    text = _DIRECTIVE_RE.sub(_blank, text)
    text = _DECL_RE.sub(_blank, text)
    return _SEPARATORS_RE.sub(" ", text)


def read_hex(text: str, filename: str = "<hex>") -> list[int]:
    """Hex text -> DWORDs.

    Accepts what tools print: ``0xffff0104, 0x00000042``, bare eight-digit words ``ffff0104 00000042``,
    C arrays (``const DWORD g_ps[] = { 0xffff0104, ... };``), with ``//``, ``/* */`` and ``;`` comments,
    preprocessor lines and ``#if 0`` blocks (where fxc /Fh puts its disassembly), and the output of
    :func:`format_hex`. Bare words must have eight digits so that a decimal list is not misread.

    Raises
    ------
    ShaderError: ``B302`` for anything else, pointing at the first word that is not a DWORD; ``B300``
        when there is no DWORD at all.
    """
    lines = text.split("\n")
    cleaned = _clean_hex_text(text)
    tokens: list[int] = []
    for lineno, line in enumerate(cleaned.split("\n"), start=1):
        for m in _ITEM_RE.finditer(line):
            hm = _DWORD_RE.fullmatch(m.group(0))
            if hm is None:
                word = m.group(0)
                shown = word if len(word) <= 20 else word[:17] + "..."
                raise ShaderError(Diagnostic(
                    "B302", f"'{shown}' is not a DWORD; hex bytecode is 0x-prefixed or eight-digit hex "
                    "words, separated by commas or spaces, with // or /* */ comments",
                    lineno, m.start() + 1, m.end() + 1, lines[lineno - 1] if lineno <= len(lines) else "",
                    filename))
            tokens.append(int(hm.group(1) or hm.group(2), 16))
    if not tokens:
        raise _fail("B300", "no hex DWORDs in this text; " + _VERSION_FIRST,
                    filename)
    return tokens


def format_hex(tokens: Sequence[int]) -> str:
    """Tokens as a C-style hex listing: one instruction a line, its assembly in a ``//`` comment.

    The result reads back with :func:`read_hex` (and pastes into a C array).

    Raises
    ------
    ShaderError: when the tokens do not decode (:func:`decode`).
    """
    toks = _as_tokens(tokens, "<tokens>")
    reader = _Reader(toks, "<tokens>")
    chunks = list(reader.walk())  # reads the version token first
    rows: list[tuple[list[int], str]] = [([toks[0]], isa.VERSIONS[reader.minor].name)]
    for chunk in chunks:
        words = toks[chunk.start:chunk.end]
        if chunk.stmt is None:
            rows.append((words, f"comment, {len(words) - 1} DWORD(s)"))
        else:
            rows.append((words, str(chunk.stmt)))
    rows.append(([isa.END_TOKEN], "end"))
    cells = [", ".join(_hex(w) for w in words) + ("," if k < len(rows) - 1 else "")
             for k, (words, _) in enumerate(rows)]
    width = min(max(len(c) for c in cells), 72)
    return "".join(f"{c:<{width}}  // {note}\n" for c, (_, note) in zip(cells, rows, strict=True))


# -- sniffing ------------------------------------------------------------------------------------
def _version_word_ok(tok: int) -> bool:
    """A ps or vs version token of shader model 1-3 (vs is taken so that its error names it)."""
    return (tok >> 16) in (PIXEL_VERSION_WORD, VERTEX_VERSION_WORD) and 1 <= (tok >> 8) & 0xFF <= 3


def _binary_version(raw: bytes) -> bool:
    return len(raw) >= 4 and _version_word_ok(struct.unpack("<I", raw[:4])[0])


def _is_text(raw: bytes) -> bool:
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        return False
    return all(c.isprintable() or c in "\t\n\r\f\v" for c in text)


_FIRST_WORD_RE = re.compile(r"\s*(?:0[xX])?([0-9a-fA-F]{8})(?![0-9a-fA-F])")


def looks_like_bytecode(data: bytes) -> bool:
    """Whether a file's bytes are bytecode rather than a listing.

    True for binary that starts with a shader version token (a pixel shader's ``0xFFFF....``, or a
    vertex shader's, so that decoding can say what it is), and for hex text whose first word, after
    comments and a C declaration, is such a token (``0xffff0104``).
    """
    if _binary_version(data):
        return True
    # A cut at 64 KiB may split a character; only the first word matters, so replace it.
    text = data[:65536].decode("utf-8", errors="replace")
    m = _FIRST_WORD_RE.match(_clean_hex_text(text))
    return m is not None and _version_word_ok(int(m.group(1), 16))
