"""Mutations of listings and bytecode streams, and the check that every outcome is clean.

Shared by the hypothesis fuzz tests (``tests/test_fuzz_shaders.py``) and the longer on-demand run
(``benchmarks/fuzz_shaders.py``): a mutation is a function of a ``random.Random``, so hypothesis
(``st.randoms()``) drives it in the tests and a seeded generator in the long run.

A clean outcome is one of:

- a :class:`ps14.ShaderError` whose diagnostics each carry a position: a listing's ``P``/``V`` codes
  a line and column (line >= 1), a stream's ``B`` codes the token or byte count they refer to;
- a valid program, which then round-trips (listing -> bytecode -> listing) and runs on a few pixels
  in the numpy and the reference engine with the same bits.

Anything else (another exception, a failed round trip, engines that disagree) fails the check.
"""

from __future__ import annotations

import random
import re
import struct
from pathlib import Path

import numpy as np

import ps14
from ps14 import isa
from ps14.bytecode import decode
from ps14.diagnostics import ShaderError
from ps14.parse import parse
from ps14.program import plan
from ps14.tree import format_program

ROOT = Path(__file__).resolve().parents[1]
#: The shipped listings and the invalid examples: the seeds of listing mutations.
LISTINGS: tuple[str, ...] = tuple(p.read_text() for p in sorted((ROOT / "programs").glob("*.psh"))
                                  + sorted((ROOT / "programs" / "invalid").glob("*.psh")))
#: What a mutation inserts: the vocabulary of the language, near misses and hostile characters.
FRAGMENTS: tuple[str, ...] = (
    "r0", "r5", "r6", "r99", "c0", "c7", "c8", "t0", "t5", "t6", "v0", "v1", "v2", "x1", "_dz", "_db", "_dw",
    "_da", "_bx2", "_bias", "_x2", "_sat", "_x8", "_d8", "_x3", ".rgba", ".xyzw", ".xyw", ".rga", ".r", ".a",
    ".q", ".yx", "1-", "2-", "-", "+", ",", ", ", " ", "\t", "\n", "\r\n", ";", "//", "/*", "*/", "#define X 1",
    "def c0, 1, 2, 3, 4", "def c1, 1e39, 0, 0, 0", "def c2, -3.4028235e38, 1e-45, 0, 0", "phase", "nop",
    "texld r1, t0", "texcrd r2.rg, t1_dw.xyw", "texkill t2", "texdepth r5", "bem r1.rg, c0, r0",
    "mov r0, c0", "cnd r0, r0.a, r1, r2", "dp4 r0, r1, r2", "ps.1.4", "ps_1_4", "ps.1.1", "vs.1.1", "ps.2.0",
    "1e39", "-1e38", "0.5", "1.", ".5", "5f", "0x10", "inf", "nan", "\ufeff", "\x00", "\x7f", "\u00e9",
    "\u200b", "\U0001f600", "9" * 40,
)
#: DWORDs a bytecode mutation writes: ends, versions, non-finite floats, every opcode token, the
#: register and modifier fields at their extremes, and reserved bits.
WORDS: tuple[int, ...] = (
    0x00000000, 0xFFFFFFFF, 0x0000FFFF, 0xFFFF0104, 0xFFFF0101, 0xFFFF0200, 0xFFFE0101, 0x0000FFFE,
    0x7F800000, 0xFF800000, 0x7FC00000, 0x00000001, 0x80000000, 0x800F0000, 0x801F0000, 0x80E40000,
    0x80E40800, 0xA00F0000, 0xB00F0000, 0x900F0000, 0x8F0F0000, 0x40000000, 0x20000000, 0x10000000,
    0x00010000, 0x0FFF0000, *sorted({info.token for info in isa.OPCODES.values() if info.token is not None}),
)
#: Pixels of a valid mutant's run, and the profiles it runs in.
SHAPE = (2, 2)
PROFILES = ("r200", "swiftshader", "float32", "ideal")
_B_POSITION = re.compile(r"token \d+|\bbytes?\b|DWORD")


def seed_streams() -> tuple[bytes, ...]:
    """The seeds' bytecode: every listing of :data:`LISTINGS` that assembles."""
    out = []
    for text in LISTINGS:
        try:
            out.append(ps14.assemble(text).to_bytecode())
        except ShaderError:
            pass
    return tuple(out)


def mutate_listing(rng: random.Random, text: str, long_numbers: bool = False) -> str:
    """``text`` after 1-5 random edits: fragments inserted, spans deleted or replaced, lines
    duplicated, dropped or swapped, digit runs changed, case changed. ``long_numbers``: digit runs
    may be thousands of digits long (beyond Python's default integer-string limit of 4300)."""
    for _ in range(rng.randint(1, 5)):
        op = rng.randrange(8)
        at = rng.randint(0, len(text))
        if op == 0:
            text = text[:at] + rng.choice(FRAGMENTS) + text[at:]
        elif op == 1:
            text = text[:at] + text[at + rng.randint(1, 12):]
        elif op == 2:
            text = text[:at] + rng.choice(FRAGMENTS + tuple("0123456789abcxyzw.,-+_ ")) + text[at + 1:]
        elif op in (3, 4, 5):
            lines = text.split("\n")
            i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
            if op == 3:
                lines.insert(j, lines[i])
            elif op == 4 and len(lines) > 1:
                del lines[i]
            else:
                lines[i], lines[j] = lines[j], lines[i]
            text = "\n".join(lines)
        elif op == 6:
            digits = list(re.finditer(r"\d+", text))
            if digits:
                m = rng.choice(digits)
                n = rng.choice((1, 2, 3, 12, 40) + ((5000,) if long_numbers else ()))
                text = text[:m.start()] + "".join(rng.choice("0123456789") for _ in range(n)) + text[m.end():]
        else:
            end = min(len(text), at + rng.randint(1, 20))
            text = text[:at] + text[at:end].swapcase() + text[end:]
    return text


def mutate_bytecode(rng: random.Random, data: bytes) -> bytes | str:
    """``data`` after 1-4 random edits of its DWORDs (bit flips, :data:`WORDS` written, inserted,
    deleted, duplicated, the stream cut) and sometimes of its bytes; now and then as hex text."""
    words = list(struct.unpack(f"<{len(data) // 4}I", data))
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(6)
        i = rng.randrange(len(words)) if words else 0
        if op == 0 and words:
            words[i] ^= 1 << rng.randrange(32)
        elif op == 1 and words:
            words[i] = rng.choice(WORDS) if rng.random() < 0.7 else rng.getrandbits(32)
        elif op == 2:
            words.insert(i, rng.choice(WORDS))
        elif op == 3 and words:
            del words[i]
        elif op == 4 and words:
            words.insert(i, words[rng.randrange(len(words))])
        else:
            words = words[:i]
    out = struct.pack(f"<{len(words)}I", *words)
    if rng.random() < 0.1:
        out = out[:rng.randint(0, len(out))] if rng.random() < 0.5 else out + bytes([rng.randrange(256)])
    return out.hex() if rng.random() < 0.1 else out


def _positioned(err: ShaderError) -> None:
    """Every diagnostic of ``err`` names where: a line and column, or a token or byte count."""
    assert err.diagnostics, err
    for d in err.diagnostics:
        assert d.code[:1] in "PVB" and d.message, d
        if d.code.startswith("B"):
            assert _B_POSITION.search(d.message), d
        else:
            assert d.line >= 1 and d.col >= 1, d
    assert str(err)


def run_agrees(shader: ps14.Shader, seed: int) -> None:
    """Run a valid program on :data:`SHAPE` pixels of random inputs and textures in one profile:
    the numpy engine gives the reference engine's bits."""
    p = plan(shader)
    rng = np.random.default_rng(seed)
    inputs = {name: rng.uniform(-1.5, 1.5, SHAPE + (4,)) for name in ("t0", "t1", "t2", "t3", "t4", "t5", "v0", "v1")}
    textures = {s: ps14.texture_2d(rng.integers(0, 256, (4, 4, 4), dtype=np.uint8), filter="linear")
                for s in p.stages}
    bump = {s: tuple(rng.uniform(-2, 2, 4)) for s in p.bem_stages}
    constants = {f"c{i}": tuple(rng.uniform(-1.5, 1.5, 4)) for i in range(8)}
    profile = PROFILES[seed % len(PROFILES)]
    fast = ps14.run(p, inputs, constants, textures, bump, profile=profile, engine="numpy")
    ref = ps14.run(p, inputs, constants, textures, bump, profile=profile, engine="reference")
    assert fast.same_bits(ref), (format_program(shader.program), profile)


def check_listing(text: str, seed: int = 0, run: bool = True) -> str:
    """Assemble a listing; ``"invalid"`` (a positioned ShaderError) or ``"valid"`` (it round-trips
    through bytecode and, with ``run``, runs alike in two engines). Fails on anything else."""
    try:
        shader = ps14.assemble(text)
    except ShaderError as err:
        _positioned(err)
        return "invalid"
    data = shader.to_bytecode()
    again = ps14.Shader.from_bytecode(data)  # what the assembler writes, the decoder takes
    assert again.to_bytecode() == data
    assert format_program(again.program) == format_program(shader.program)
    if run:
        run_agrees(shader, seed)
    return "valid"


def check_bytecode(data: bytes | str, seed: int = 0, run: bool = True) -> str:
    """Decode a stream: ``"undecodable"`` (a B diagnostic naming its token or byte count),
    ``"invalid"`` (decodes, its canonical text parses, validation fails with positioned V
    diagnostics) or ``"valid"`` (the text reassembles to a stream that decodes to the same text,
    and with ``run`` it runs alike in two engines). Fails on anything else."""
    try:
        program = decode(data)
    except ShaderError as err:
        _positioned(err)
        return "undecodable"
    text = format_program(program)
    parse(text)  # the decoder refuses what the text cannot express: its text always parses
    try:
        shader = ps14.Shader.from_bytecode(data)
    except ShaderError as err:
        _positioned(err)
        return "invalid"
    assert ps14.disassemble(data) == text
    again = ps14.assemble(text)
    assert format_program(decode(again.to_bytecode())) == text
    if run:
        run_agrees(shader, seed)
    return "valid"
