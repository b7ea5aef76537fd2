"""The ps.1.x instruction set (ps.1.1, 1.2, 1.3 and 1.4): the one table that every stage reads.

The parser uses it to recognise opcodes and modifiers, the validator for phases, slots, operand
counts and pairing, the bytecode encoder and decoder for token codes and operand counts, the engines
for each instruction's semantics, and ``ps14 ops`` for its listing. Nothing here is listed twice.
Each instruction names the versions that have it (:attr:`OpInfo.versions`), and :data:`VERSIONS`
holds what differs between the versions: register files, slots, modifiers, write masks and
selectors (:class:`VersionRules`).

Semantics are written once over "values of the number model": each arithmetic body receives the
model (an object with the primitive operations ``lift``, ``mul``, ``add``, ``comp``, ``gt_half``,
``ge_zero``, ``where``), its source values after selectors and source modifiers (arrays whose last
axis is the four components), and an :class:`OpEnv`. It returns the exact, unrounded result; the
model's ``finish`` step applies the instruction modifiers and the engine's ``write_dest`` the mask.

References
----------
docs/reference.md.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

Kind = Literal["arith", "tex", "def", "phase", "nop"]
RegFile = Literal["r", "c", "t", "v"]

#: Register files of ps.1.4 (docs/reference.md): count, read ports per instruction, and the
#: D3DSPR register type code used in bytecode tokens (TEMP 0, INPUT 1, CONST 2, TEXTURE 3).
REGISTER_FILES: dict[str, RegisterFile] = {}


@dataclass(frozen=True)
class RegisterFile:
    """One register file: its letter, size, read-port limit, bytecode type and description."""

    letter: RegFile
    count: int
    read_ports: int
    token_type: int
    name: str
    writable: bool


for _rf in (
    RegisterFile("r", 6, 3, 0, "temporary", True),
    RegisterFile("v", 2, 2, 1, "colour input", False),
    RegisterFile("c", 8, 2, 2, "constant", False),
    RegisterFile("t", 6, 1, 3, "texture coordinate", False),
):
    REGISTER_FILES[_rf.letter] = _rf

REGISTER_TYPE_BY_TOKEN: dict[int, RegFile] = {rf.token_type: rf.letter for rf in REGISTER_FILES.values()}


@dataclass(frozen=True)
class SourceModifier:
    """A source-register modifier: its canonical name, D3DSPSM token code and text spelling."""

    name: str
    token: int
    prefix: str  # "-" or "1-" or ""
    suffix: str  # "_bias", "_bx2", "_x2", "_dz", "_dw" or ""
    texture_only: bool = False


#: D3DSPSM codes (docs/reference.md). `_db` and `_da` are spelling aliases of DZ and DW.
SOURCE_MODIFIERS: dict[str, SourceModifier] = {
    m.name: m
    for m in (
        SourceModifier("none", 0, "", ""),
        SourceModifier("neg", 1, "-", ""),
        SourceModifier("bias", 2, "", "_bias"),
        SourceModifier("biasneg", 3, "-", "_bias"),
        SourceModifier("bx2", 4, "", "_bx2"),
        SourceModifier("bx2neg", 5, "-", "_bx2"),
        SourceModifier("comp", 6, "1-", ""),
        SourceModifier("x2", 7, "", "_x2"),
        SourceModifier("x2neg", 8, "-", "_x2"),
        SourceModifier("dz", 9, "", "_dz", texture_only=True),
        SourceModifier("dw", 10, "", "_dw", texture_only=True),
    )
}
SOURCE_MODIFIER_BY_TOKEN: dict[int, SourceModifier] = {m.token: m for m in SOURCE_MODIFIERS.values()}
#: Text suffix -> base modifier name (before a leading "-" is folded in).
SOURCE_SUFFIXES: dict[str, str] = {
    "bias": "bias", "bx2": "bx2", "x2": "x2", "dz": "dz", "db": "dz", "dw": "dw", "da": "dw",
}
#: Modifier name -> its negated form, for a leading "-".
NEGATED: dict[str, str] = {"none": "neg", "bias": "biasneg", "bx2": "bx2neg", "x2": "x2neg"}

#: Instruction (destination) modifiers: text suffix -> shift (log2 of the scale). spec 5.5.
SHIFT_SUFFIXES: dict[str, int] = {"x2": 1, "x4": 2, "x8": 3, "d2": -1, "d4": -2, "d8": -3}
SHIFT_TEXT: dict[int, str] = {v: k for k, v in SHIFT_SUFFIXES.items()}

#: Component letters: both sets, x=r=0 ... w=a=3 (spec 5.2, 5.4).
COMPONENT_LETTERS: dict[str, int] = {"x": 0, "y": 1, "z": 2, "w": 3, "r": 0, "g": 1, "b": 2, "a": 3}
XYZW = "xyzw"
IDENTITY: tuple[int, int, int, int] = (0, 1, 2, 3)
#: The texld/texcrd source selectors: .xyz maps to x,y,z,z and .xyw to x,y,w,w (spec 5.2).
SEL_XYZ: tuple[int, int, int, int] = (0, 1, 2, 2)
SEL_XYW: tuple[int, int, int, int] = (0, 1, 3, 3)


@dataclass(frozen=True)
class OpEnv:
    """What an arithmetic body may need beyond its sources.

    Attributes
    ----------
    bump:
        For ``bem``: the bump-environment matrix of the destination's stage in the model's
        representation, as four values (M00, M01, M10, M11).
    """

    bump: tuple[Any, Any, Any, Any] | None = None


Semantic = Callable[[Any, Sequence[Any], OpEnv], Any]

#: The minor version numbers of every ps.1.x version ps14 takes (the major is 1).
ALL_VERSIONS = frozenset({1, 2, 3, 4})


@dataclass(frozen=True)
class OpInfo:
    """One ps.1.4 instruction.

    Attributes
    ----------
    name: the mnemonic.
    token: the D3DSIO opcode (bits 0-15 of the instruction token).
    kind: ``arith``, ``tex`` (texture-address), ``def``, ``phase`` or ``nop``.
    n_src: number of source operands.
    has_dest: whether the first operand is a destination.
    slots: arithmetic slots consumed (bem 2, nop 0); texture instructions use one texture slot.
    phases: the phases the instruction may appear in (1, 2; a shader without a marker is phase 2).
    can_coissue: whether it may be one half of a co-issued pair.
    semantic: the arithmetic body (``None`` for the texture ops, which the machine runs itself).
    summary: one line for ``ps14 ops`` and the docs.
    reads: the source components a non-componentwise op reads (dp3 xyz, dp4 xyzw, bem rg); ``None``
        for componentwise ops, which read (through the selector) just the components they write.
        A componentwise body works on any number of components; the others return the full
        four-vector or one value replicated to every written component.
    versions: the minor version numbers of the ps.1.x versions that have the instruction (1 to 4).
    src_files: for the ps.1.1-1.3 texture instructions, the register files each source may name
        (``t`` for the earlier result, ``c`` for texm3x3spec's eye ray); empty for the others.
    matrix: for the texm3x2*/texm3x3* instructions, (rows, final): the sequence's number of rows and
        whether this is its last instruction (the pads come first, on consecutive t registers).
    bx2_from: for the ps.1.1-1.3 texture instructions with a source, the first minor version in which
        that source may take ``_bx2`` (``None``: never).
    writes: whether the destination receives a value that later instructions may read (the pads and
        texm3x2depth leave their t# without one; texkill only tests).
    masks_1x: the write masks the instruction allows in ps.1.1-1.3 when it allows fewer than the
        version's (dp3 runs in the vector pipe there: .rgb or all four).
    slots_1x, max_1x, distinct_dest_1x: the ps.1.2-1.3 limits of dp4 and cmp: arithmetic slots taken
        (``None``: as :attr:`slots`), uses per shader, and whether the destination must differ from
        every source register.
    claims_source: whether only instructions of the same kind may read the source register afterwards
        (texbem and texbeml: Microsoft Learn, "texbem - ps").
    """

    name: str
    token: int
    kind: Kind
    n_src: int
    has_dest: bool
    slots: int
    phases: frozenset[int]
    can_coissue: bool
    summary: str
    semantic: Semantic | None = field(default=None, compare=False)
    reads: tuple[int, ...] | None = None
    versions: frozenset[int] = ALL_VERSIONS
    src_files: tuple[tuple[RegFile, ...], ...] = ()
    matrix: tuple[int, bool] | None = None
    bx2_from: int | None = None
    writes: bool = True
    masks_1x: frozenset[str] | None = None
    slots_1x: int | None = None
    max_1x: int | None = None
    distinct_dest_1x: bool = False
    claims_source: bool = False


#: Every instruction of every version ps14 takes, by name (the names differ across versions: ps.1.4's texld
#: and texcrd are tex and texcoord in ps.1.1-1.3).
ALL_OPCODES: dict[str, OpInfo] = {}
#: The instructions of ps.1.4, by name and by D3DSIO code (:func:`opcodes_for` gives another version's).
OPCODES: dict[str, OpInfo] = {}
OPCODE_BY_TOKEN: dict[int, OpInfo] = {}

BOTH = frozenset({1, 2})
PHASE2 = frozenset({2})
PHASE1 = frozenset({1})
#: Minor version numbers: ps.1.4 alone, ps.1.1-1.3, 1.2 on, 1.2-1.3 (ALL_VERSIONS: every one).
PS14_ONLY = frozenset({4})
PS1X = frozenset({1, 2, 3})
FROM_12 = frozenset({2, 3, 4})
PS12_13 = frozenset({2, 3})


def _register(info: OpInfo) -> OpInfo:
    ALL_OPCODES[info.name] = info
    if 4 in info.versions:
        OPCODES[info.name] = info
        OPCODE_BY_TOKEN[info.token] = info
    return info


def op(
    name: str, token: int, n_src: int, summary: str, *, slots: int = 1,
    phases: frozenset[int] = BOTH, can_coissue: bool = True, reads: tuple[int, ...] | None = None,
    versions: frozenset[int] = ALL_VERSIONS, masks_1x: frozenset[str] | None = None,
    slots_1x: int | None = None, max_1x: int | None = None, distinct_dest_1x: bool = False,
) -> Callable[[Semantic], Semantic]:
    """Register an arithmetic instruction next to its body."""

    def deco(fn: Semantic) -> Semantic:
        _register(OpInfo(name, token, "arith", n_src, True, slots, phases, can_coissue, summary, fn, reads,
                         versions, masks_1x=masks_1x, slots_1x=slots_1x, max_1x=max_1x,
                         distinct_dest_1x=distinct_dest_1x))
        return fn

    return deco


def splat(m: Any, scalar: Any) -> Any:
    """A per-pixel scalar result, replicated to every written component when it is written."""
    import numpy as np  # (here, not at the top: the assembler and validator read this table without numpy)

    return np.asarray(scalar)[..., None]


@op("mov", 0x01, 1, "d = s0")
def _mov(m: Any, s: Sequence[Any], env: OpEnv) -> Any:
    return m.lift(s[0])


@op("add", 0x02, 2, "d = s0 + s1")
def _add(m: Any, s: Sequence[Any], env: OpEnv) -> Any:
    return m.add(m.lift(s[0]), m.lift(s[1]))


@op("sub", 0x03, 2, "d = s0 - s1")
def _sub(m: Any, s: Sequence[Any], env: OpEnv) -> Any:
    return m.sub(m.lift(s[0]), m.lift(s[1]))


@op("mad", 0x04, 3, "d = s0 * s1 + s2")
def _mad(m: Any, s: Sequence[Any], env: OpEnv) -> Any:
    return m.add(m.mul(s[0], s[1]), m.lift(s[2]))


@op("mul", 0x05, 2, "d = s0 * s1")
def _mul(m: Any, s: Sequence[Any], env: OpEnv) -> Any:
    return m.mul(s[0], s[1])


def dot3(m: Any, a: Any, b: Any) -> Any:
    """The exact sum a.x b.x + a.y b.y + a.z b.z over the model's primitives (dp3's, and the
    dot products of ps.1.1-1.3's texm3x3spec reflection)."""
    return m.add(m.add(m.mul(a[..., 0], b[..., 0]), m.mul(a[..., 1], b[..., 1])), m.mul(a[..., 2], b[..., 2]))


@op("dp3", 0x08, 2, "d = s0.x*s1.x + s0.y*s1.y + s0.z*s1.z, replicated (1.1-1.3: .rgb or .rgba)",
    reads=(0, 1, 2), masks_1x=frozenset({"xyz", "xyzw"}))
def _dp3(m: Any, s: Sequence[Any], env: OpEnv) -> Any:
    return splat(m, dot3(m, s[0], s[1]))


# ps.1.2-1.3 limits of dp4 and cmp: Microsoft Learn, "dp4 - ps" and "cmp - ps".
@op("dp4", 0x09, 2, "d = s0 . s1 over four components, replicated (not co-issued; 1.2-1.3: 2 slots, 4 at most)",
    can_coissue=False, reads=(0, 1, 2, 3), versions=FROM_12, slots_1x=2, max_1x=4)
def _dp4(m: Any, s: Sequence[Any], env: OpEnv) -> Any:
    a, b = s
    acc = m.add(m.add(m.mul(a[..., 0], b[..., 0]), m.mul(a[..., 1], b[..., 1])), m.mul(a[..., 2], b[..., 2]))
    return splat(m, m.add(acc, m.mul(a[..., 3], b[..., 3])))


@op("lrp", 0x12, 3, "d = s0*s1 + (1 - s0)*s2")
def _lrp(m: Any, s: Sequence[Any], env: OpEnv) -> Any:
    a, b, c = s
    return m.add(m.mul(a, b), m.mul(m.comp(a), c))


@op("cnd", 0x50, 3, "d.c = s0.c > 0.5 ? s1.c : s2.c (per component in 1.4; s0 is r0.a in 1.1-1.3)")
def _cnd(m: Any, s: Sequence[Any], env: OpEnv) -> Any:
    return m.where(m.gt_half(s[0]), m.lift(s[1]), m.lift(s[2]))


@op("cmp", 0x58, 3, "d.c = s0.c >= 0 ? s1.c : s2.c (1.2-1.3: 3 at most, d not a source)", versions=FROM_12,
    max_1x=3, distinct_dest_1x=True)
def _cmp(m: Any, s: Sequence[Any], env: OpEnv) -> Any:
    return m.where(m.ge_zero(s[0]), m.lift(s[1]), m.lift(s[2]))


@op("bem", 0x59, 2, "d.r = s0.r + M00*s1.r + M10*s1.g; d.g = s0.g + M01*s1.r + M11*s1.g (phase 1, .rg)",
    slots=2, phases=PHASE1, can_coissue=False, reads=(0, 1), versions=PS14_ONLY)
def _bem(m: Any, s: Sequence[Any], env: OpEnv) -> Any:
    a, b = s
    assert env.bump is not None, "bem needs the bump matrix of its stage"
    m00, m01, m10, m11 = env.bump
    r = m.add(m.add(m.lift(a[..., 0]), m.mul(m00, b[..., 0])), m.mul(m10, b[..., 1]))
    g = m.add(m.add(m.lift(a[..., 1]), m.mul(m01, b[..., 0])), m.mul(m11, b[..., 1]))
    return rg_result(r, g)


def components(*xs: Any) -> Any:
    """Per-pixel values that may differ in broadcast shape (c# vs r#) stacked as the last axis."""
    import numpy as np  # (see splat)

    return np.stack(np.broadcast_arrays(*xs), axis=-1)


def rg_result(r: Any, g: Any) -> Any:
    """(r, g) from two per-pixel values that may differ in broadcast shape (c# vs r#)."""
    return components(r, g)


for _info in (
    OpInfo("texcrd", 0x40, "tex", 1, True, 0, BOTH, False, "d.rgb = coordinates of t# (no [0,1] clamp)",
           versions=PS14_ONLY),
    OpInfo("texkill", 0x41, "tex", 0, True, 0, PHASE2, False, "discard the pixel if any of x, y, z < 0",
           writes=False),
    OpInfo("texld", 0x42, "tex", 1, True, 0, BOTH, False,
           "d = sample(stage of d, coordinates from t# or phase-1 r#)", versions=PS14_ONLY),
    OpInfo("texdepth", 0x57, "tex", 0, True, 0, PHASE2, False, "depth = r5.r / r5.g (1.0 if r5.g = 0); r5 only",
           versions=PS14_ONLY),
    OpInfo("nop", 0x00, "nop", 0, False, 0, BOTH, False, "no operation; 0 slots"),
    OpInfo("def", 0x51, "def", 0, True, 0, BOTH, False, "def c#, f0, f1, f2, f3: a shader-local constant"),
    OpInfo("phase", 0xFFFD, "phase", 0, False, 0, BOTH, False, "the phase marker between phase 1 and phase 2",
           versions=PS14_ONLY),
):
    _register(_info)


def _tex1x(name: str, token: int, summary: str, sources: tuple[tuple[RegFile, ...], ...] = (), *,
           versions: frozenset[int] = PS1X, matrix: tuple[int, bool] | None = None, bx2_from: int | None = None,
           writes: bool = True, claims_source: bool = False) -> None:
    """Register a ps.1.1-1.3 texture instruction: its destination is t(m), the register of stage m."""
    _register(OpInfo(name, token, "tex", len(sources), True, 0, PHASE2, False, summary, None, None, versions,
                     sources, matrix, bx2_from, writes, claims_source=claims_source))


# The ps.1.1-1.3 texture instructions (D3DSIO_* codes of the public D3D9 enumeration; docs/reference.md).
# _bx2 on a source: ps.1.1 only on the texm3x* rows, ps.1.2-1.3 on every source (docs/choices.md).
_T: tuple[RegFile, ...] = ("t",)
_tex1x("tex", 0x42, "t(m) = sample(stage m, texture coordinates m)")
_tex1x("texcoord", 0x40, "t(m) = (u, v, w, 1) of texture coordinates m, clamped to [0, 1]")
_tex1x("texbem", 0x43, "t(m) = sample(stage m, uv + bump matrix(m) * t(n).rg)", (_T,), bx2_from=2,
       claims_source=True)
_tex1x("texbeml", 0x44, "texbem, then scaled by the luminance t(n).b * scale(m) + offset(m)", (_T,), bx2_from=2,
       claims_source=True)
_tex1x("texreg2ar", 0x45, "t(m) = sample(stage m, (t(n).a, t(n).r))", (_T,), bx2_from=2)
_tex1x("texreg2gb", 0x46, "t(m) = sample(stage m, (t(n).g, t(n).b))", (_T,), bx2_from=2)
_tex1x("texreg2rgb", 0x52, "t(m) = sample(stage m, t(n).rgb)", (_T,), versions=PS12_13, bx2_from=2)
_tex1x("texm3x2pad", 0x47, "first row of a 3x2 matrix: u = texcoord(m) . t(n).rgb (no sample)", (_T,),
       matrix=(2, False), bx2_from=1, writes=False)
_tex1x("texm3x2tex", 0x48, "second row: v = texcoord(m+1) . t(n).rgb; t(m+1) = sample(stage m+1, (u, v))",
       (_T,), matrix=(2, True), bx2_from=1)
_tex1x("texm3x2depth", 0x54, "second row: w = texcoord(m+1) . t(n).rgb; depth = u / w (1.0 if w = 0)",
       (_T,), versions=frozenset({3}), matrix=(2, True), bx2_from=1, writes=False)
_tex1x("texm3x3pad", 0x49, "a row of a 3x3 matrix: texcoord(m) . t(n).rgb (no sample)", (_T,),
       matrix=(3, False), bx2_from=1, writes=False)
_tex1x("texm3x3tex", 0x4A, "third row; t(m+2) = sample(stage m+2, the product vector)", (_T,),
       matrix=(3, True), bx2_from=1)
_tex1x("texm3x3spec", 0x4C, "third row; t(m+2) = sample(stage m+2, the product N reflecting the eye ray c#)",
       (_T, ("c",)), matrix=(3, True), bx2_from=1)
_tex1x("texm3x3vspec", 0x4D, "third row; t(m+2) = sample(stage m+2, N reflecting the eye ray in the q's)",
       (_T,), matrix=(3, True), bx2_from=1)
_tex1x("texm3x3", 0x56, "third row; t(m+2) = (the product vector, 1), no sample", (_T,), versions=PS12_13,
       matrix=(3, True), bx2_from=1)
_tex1x("texdp3", 0x55, "t(m) = texcoord(m) . t(n).rgb, replicated (no sample)", (_T,), versions=PS12_13,
       bx2_from=2)
_tex1x("texdp3tex", 0x53, "t(m) = sample(stage m, (texcoord(m) . t(n).rgb, 0))", (_T,), versions=PS12_13,
       bx2_from=2)


def opcodes_for(minor: int) -> dict[str, OpInfo]:
    """The instructions of ps.1.``minor``, by name."""
    return {name: info for name, info in ALL_OPCODES.items() if minor in info.versions}


def opcode_by_token(minor: int) -> dict[int, OpInfo]:
    """The instructions of ps.1.``minor``, by D3DSIO code (tex and texld share 0x42, texcoord and
    texcrd 0x40: the version token says which)."""
    return _BY_TOKEN[minor]


def versions_text(versions: frozenset[int]) -> str:
    """``ps.1.1-1.3``, ``ps.1.4``, ``ps.1.2-1.4``, ``ps.1.3``: the versions of an instruction in words."""
    lo, hi = min(versions), max(versions)
    return f"ps.1.{lo}" if lo == hi else f"ps.1.{lo}-1.{hi}"


@dataclass(frozen=True)
class VersionRules:
    """What one pixel-shader version allows (docs/reference.md, "ps.1.1, 1.2 and 1.3").

    Attributes
    ----------
    minor: the minor version number (major is 1).
    registers: the register files: count, read ports per instruction, bytecode type, writability.
    tex_slots: texture instructions per phase (ps.1.1-1.3 have one phase).
    arith_slots: arithmetic slots per phase.
    shifts: the instruction shifts (log2 of the scale) the version has, 0 included.
    source_modifiers: the arithmetic source modifiers (:data:`SOURCE_MODIFIERS` names).
    masks: the destination write masks of arithmetic instructions (``None``: any).
    texture_dest: the register file a texture instruction writes (``r`` in 1.4, ``t`` in 1.1-1.3).
    """

    minor: int
    registers: dict[str, RegisterFile]
    tex_slots: int
    arith_slots: int
    shifts: frozenset[int]
    source_modifiers: frozenset[str]
    masks: frozenset[str] | None
    texture_dest: RegFile

    @property
    def name(self) -> str:
        return f"ps.1.{self.minor}"

    @property
    def version_token(self) -> int:
        return (PIXEL_VERSION_WORD << 16) | 0x0100 | self.minor


def _files(t_ports: int) -> dict[str, RegisterFile]:
    return {rf.letter: rf for rf in (
        RegisterFile("r", 2, 2, 0, "temporary", True),
        RegisterFile("v", 2, 2, 1, "colour input", False),
        RegisterFile("c", 8, 2, 2, "constant", False),
        # t# hold texture results (or coordinates) and are temporaries for arithmetic in 1.1-1.3
        RegisterFile("t", 4, t_ports, 3, "texture", True),
    )}


#: Bytecode framing tokens (spec 10).
VERSION_TOKEN = 0xFFFF0104
PIXEL_VERSION_WORD = 0xFFFF
END_TOKEN = 0x0000FFFF
COMMENT_OPCODE = 0xFFFE
COISSUE_BIT = 0x40000000
#: Per phase: texture-instruction slots and arithmetic slots (spec 1.6).
TEX_SLOTS_PER_PHASE = 6
ARITH_SLOTS_PER_PHASE = 8
#: At most this many `_dz` reads per shader (spec 5.3).
MAX_DZ = 2
#: Across a co-issued pair at most this many distinct registers of one file may be read (spec 2), in
#: every ps.1.x version.
COISSUE_READ_PORTS = 3

_ALL_SOURCE_MODIFIERS = frozenset(m.name for m in SOURCE_MODIFIERS.values() if not m.texture_only)
#: ps.1.1-1.3 have the shifts _x2 _x4 _d2 and no scale-by-two source modifier _x2 (both are ps.1.4's).
_SHIFTS_1X = frozenset({0, 1, 2, -1})
_MODIFIERS_1X = _ALL_SOURCE_MODIFIERS - {"x2", "x2neg"}
_MASKS_1X = frozenset({"xyzw", "xyz", "w"})

#: The versions ps14 takes, by minor number. Register counts and read ports from Microsoft's "ps_1_1__ps_1_2__
#: ps_1_3__ps_1_4 Registers" page (t# read ports: 2 in 1.1, 3 in 1.2 and 1.3, 1 in 1.4).
VERSIONS: dict[int, VersionRules] = {
    1: VersionRules(1, _files(2), 4, 8, _SHIFTS_1X, _MODIFIERS_1X, _MASKS_1X, "t"),
    2: VersionRules(2, _files(3), 4, 8, _SHIFTS_1X, _MODIFIERS_1X, _MASKS_1X, "t"),
    3: VersionRules(3, _files(3), 4, 8, _SHIFTS_1X, _MODIFIERS_1X, _MASKS_1X, "t"),
    4: VersionRules(4, REGISTER_FILES, TEX_SLOTS_PER_PHASE, ARITH_SLOTS_PER_PHASE,
                    frozenset({0, *SHIFT_TEXT}), _ALL_SOURCE_MODIFIERS, None, "r"),
}
PS14 = VERSIONS[4]
_BY_TOKEN: dict[int, dict[int, OpInfo]] = {
    minor: {info.token: info for info in ALL_OPCODES.values() if minor in info.versions} for minor in VERSIONS}
