"""Translate a ps.1.4 program into GL_ATI_fragment_shader calls (the OpenGL twin of ps.1.4).

:func:`translate` turns a listing (text, :class:`ps14.Shader`, :class:`ps14.tree.ParsedListing` or plan)
into a :class:`Translation`: the exact sequence of ``gl*ATI`` calls, as plain data, that defines the
same shader between ``glBeginFragmentShaderATI`` and ``glEndFragmentShaderATI``. It needs no GL
context (the enum values are the registry's, written out below), so the mapping can be unit-tested
anywhere; :func:`compile_shader` replays it through PyOpenGL into a live context.

Mapping (GL_ATI_fragment_shader rev 1.8, KhronosGroup OpenGL-Registry, and Mesa's implementation)
-------------------------------------------------------------------------------------------------
* phases -> passes. ``texld r(n), t(m)`` -> ``glSampleMapATI(REG_n, TEXTURE_m, SWIZZLE_STR)``
  (``.xyw`` -> STQ, ``_dw.xyw`` -> STQ_DQ); ``texld r(n), r(m)`` in pass 2 -> ``glSampleMapATI(REG_n,
  REG_m, STR)`` (``_dz`` -> STR_DR); ``texcrd`` -> ``glPassTexCoordATI``.
* Arithmetic: mov/add/sub/mul/mad/lrp/dp3/dp4 -> MOV/ADD/SUB/MUL/MAD/LERP/DOT3/DOT4;
  ``cnd d, s0, s1, s2`` -> ``CND_ATI(a1=s1, a2=s2, a3=s0)`` (spec: ``a3 > 0.5 ? a1 : a2``);
  ``cmp`` -> ``CND0_ATI`` with the same order (``a3 >= 0 ? a1 : a2``).
* Write masks: the .rgb part is a colour op (``dstMask`` NONE = all of rgb, else RED/GREEN/BLUE
  bits); a written .a is an alpha op. A .rgba instruction is issued as both, a co-issued pair as the
  colour op of one half and the alpha op of the other.
* Instruction modifiers _x2/_x4/_x8/_d2/_d4/_d8 -> 2X/4X/8X/HALF/QUARTER/EIGHTH, _sat -> SATURATE.
* Source modifiers: ``-`` NEGATE, ``_bias`` BIAS, ``_x2`` 2X, ``_bx2`` BIAS|2X, ``1-`` COMP (the
  spec applies COMP, BIAS, 2X, NEGATE in that order, as D3D does). Replicate selectors
  ``.r/.g/.b/.a`` -> argRep RED/GREEN/BLUE/ALPHA; the alpha op of an unswizzled source reads alpha
  (argRep NONE).
* ``def`` -> ``glSetFragmentShaderConstantATI`` inside Begin/End (a shader-local constant);
  runtime constants are returned in :attr:`Translation.global_constants`, to be set outside.

What GL does differently, and how the translation keeps ps14's (D3D's) meaning
-------------------------------------------------------------------------------
1. Slots. Mesa starts a new instruction slot at every colour op, and an alpha op joins the slot of
   a directly preceding colour op (``_mesa_FragmentOpXATI``). The spec runs the two halves of a slot
   in parallel; gallium (``st_atifs_to_nir.c``) runs the colour half first and lets the alpha half
   see its result. Both readings agree exactly when the alpha op reads no component the colour op
   writes, so the translator never builds a slot that does: it closes a slot with a no-op alpha
   ``MOV r.a, r.a`` or opens one with a no-op colour ``MOV r.rgb, r`` (each costs at most a slot),
   and splits ``dp3 r, r, x`` (.rgba) into the colour DOT3 and a later ``MOV r.a, r.b``.
2. Pass 2 reads 0 from any register not routed into it (gallium's ``regs_written`` per pass; the
   spec calls them undefined), while D3D keeps phase-1 .rgb. Every register that phase 1 wrote and
   phase 2 reads (and r0, the output) is carried with ``glPassTexCoordATI(REG_n, REG_n, STR)``.
3. gallium evaluates a pass's routing in register order, so ``texld r3, r2`` after a phase-2
   ``texld r2, ...`` would read the new r2; such a program is refused rather than mistranslated.
4. An empty phase 1 is dropped (one pass); a pass without arithmetic gets a no-op ``MOV`` because
   Mesa rejects a final pass without one (``glEndFragmentShaderATI(noarithinst)``).

Not translatable (raises :class:`ATIFSError`): ``texkill``, ``texdepth``, ``bem`` (no ATIFS
equivalent), alpha-only ``dp3``/``dp4`` and co-issued dot products whose halves differ (an alpha
dot product takes the colour op's arguments in swrast and must match it in Mesa), ``v1.a`` (the
secondary colour has no alpha in ATIFS), constants outside [0, 1] (undefined per the spec; pass
``strict=False`` to send them anyway, Mesa's gallium uses them unclamped), and more than 8 slots
in a pass after the fix-ups above.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from ps14.program import ArithStep, PhaseStep, Plan, TexStep, plan
from ps14.shader import Shader, assemble
from ps14.tree import Instruction, ParsedListing, Source, format_program

# -- enum values (OpenGL registry gl.xml; identical to PyOpenGL's OpenGL.raw.GL.ATI.fragment_shader) --
GL_NONE = 0
GL_RED, GL_GREEN, GL_BLUE, GL_ALPHA = 0x1903, 0x1904, 0x1905, 0x1906
GL_TEXTURE0_ARB = 0x84C0
GL_PRIMARY_COLOR_ARB = 0x8577
GL_FRAGMENT_SHADER_ATI = 0x8920
GL_REG_0_ATI = 0x8921
GL_CON_0_ATI = 0x8941
GL_MOV_ATI, GL_ADD_ATI, GL_MUL_ATI, GL_SUB_ATI = 0x8961, 0x8963, 0x8964, 0x8965
GL_DOT3_ATI, GL_DOT4_ATI, GL_MAD_ATI, GL_LERP_ATI = 0x8966, 0x8967, 0x8968, 0x8969
GL_CND_ATI, GL_CND0_ATI, GL_DOT2_ADD_ATI = 0x896A, 0x896B, 0x896C
GL_SECONDARY_INTERPOLATOR_ATI = 0x896D
GL_SWIZZLE_STR_ATI, GL_SWIZZLE_STQ_ATI = 0x8976, 0x8977
GL_SWIZZLE_STR_DR_ATI, GL_SWIZZLE_STQ_DQ_ATI = 0x8978, 0x8979
GL_RED_BIT_ATI, GL_GREEN_BIT_ATI, GL_BLUE_BIT_ATI = 0x1, 0x2, 0x4
GL_2X_BIT_ATI, GL_4X_BIT_ATI, GL_8X_BIT_ATI = 0x1, 0x2, 0x4
GL_HALF_BIT_ATI, GL_QUARTER_BIT_ATI, GL_EIGHTH_BIT_ATI = 0x8, 0x10, 0x20
GL_SATURATE_BIT_ATI = 0x40
GL_COMP_BIT_ATI, GL_NEGATE_BIT_ATI, GL_BIAS_BIT_ATI = 0x2, 0x4, 0x8

#: Per pass, instruction slots (GL_NUM_INSTRUCTIONS_PER_PASS_ATI in Mesa).
SLOTS_PER_PASS = 8

#: ps14 opcode -> (ATIFS op, argument order as indices into the D3D sources).
ARITH_OPS: dict[str, tuple[int, tuple[int, ...]]] = {
    "mov": (GL_MOV_ATI, (0,)),
    "add": (GL_ADD_ATI, (0, 1)),
    "sub": (GL_SUB_ATI, (0, 1)),
    "mul": (GL_MUL_ATI, (0, 1)),
    "mad": (GL_MAD_ATI, (0, 1, 2)),
    "lrp": (GL_LERP_ATI, (0, 1, 2)),  # LERP: a1*a2 + (1-a1)*a3, the D3D order
    "dp3": (GL_DOT3_ATI, (0, 1)),
    "dp4": (GL_DOT4_ATI, (0, 1)),
    "cnd": (GL_CND_ATI, (1, 2, 0)),  # CND: a3 > 0.5 ? a1 : a2; D3D: s0 > 0.5 ? s1 : s2
    "cmp": (GL_CND0_ATI, (1, 2, 0)),  # CND0: a3 >= 0 ? a1 : a2; D3D: s0 >= 0 ? s1 : s2
}
DOT_OPS = (GL_DOT3_ATI, GL_DOT4_ATI)

#: ps14 source modifier -> ATIFS argMod bits.
SOURCE_MODS: dict[str, int] = {
    "none": GL_NONE,
    "neg": GL_NEGATE_BIT_ATI,
    "bias": GL_BIAS_BIT_ATI,
    "biasneg": GL_BIAS_BIT_ATI | GL_NEGATE_BIT_ATI,
    "bx2": GL_BIAS_BIT_ATI | GL_2X_BIT_ATI,
    "bx2neg": GL_BIAS_BIT_ATI | GL_2X_BIT_ATI | GL_NEGATE_BIT_ATI,
    "comp": GL_COMP_BIT_ATI,
    "x2": GL_2X_BIT_ATI,
    "x2neg": GL_2X_BIT_ATI | GL_NEGATE_BIT_ATI,
}
#: Instruction shift -> ATIFS dstMod bits.
SHIFT_MODS: dict[int, int] = {
    0: GL_NONE, 1: GL_2X_BIT_ATI, 2: GL_4X_BIT_ATI, 3: GL_8X_BIT_ATI,
    -1: GL_HALF_BIT_ATI, -2: GL_QUARTER_BIT_ATI, -3: GL_EIGHTH_BIT_ATI,
}
REP_BY_COMPONENT = (GL_RED, GL_GREEN, GL_BLUE, GL_ALPHA)
MASK_BITS = (GL_RED_BIT_ATI, GL_GREEN_BIT_ATI, GL_BLUE_BIT_ATI)


class ATIFSError(Exception):
    """The program (or a part of it, named in the message) has no GL_ATI_fragment_shader form."""


@dataclass(frozen=True)
class Call:
    """One GL call: the PyOpenGL function name and its arguments (enums as ints, floats for
    constants). ``note`` is the ps.1.4 line it came from, or why it was added."""

    name: str
    args: tuple[Any, ...]
    note: str = field(default="", compare=False)

    def __str__(self) -> str:
        text = f"{self.name}({', '.join(_enum_text(self.name, i, a) for i, a in enumerate(self.args))})"
        return text + (f"  // {self.note}" if self.note else "")


@dataclass(frozen=True)
class Translation:
    """A ps.1.4 program as GL_ATI_fragment_shader calls.

    Attributes
    ----------
    calls: everything from ``glBeginFragmentShaderATI`` to ``glEndFragmentShaderATI``, in order.
    passes: 1 or 2.
    stages: texture units that ``glSampleMapATI`` samples (the destination register numbers).
    texcoords: texture-coordinate sets the shader reads (``GL_TEXTURE0 + m``).
    global_constants: ``glSetFragmentShaderConstantATI`` calls for runtime constants (those the
        program reads without a ``def``), to be made outside Begin/End.
    slots: arithmetic slots used per pass.
    """

    calls: tuple[Call, ...]
    passes: int
    stages: frozenset[int]
    texcoords: frozenset[int]
    global_constants: tuple[Call, ...]
    slots: tuple[int, ...]

    def listing(self) -> str:
        """The calls as readable text, one a line, enums by name."""
        return "\n".join(str(c) for c in (*self.calls, *self.global_constants))

    def replay(self, ati: Any) -> None:
        """Make the calls on ``ati`` (e.g. PyOpenGL's ``OpenGL.GL.ATI.fragment_shader``) with the target
        shader bound. Constant values go as a 4-float sequence, which PyOpenGL accepts."""
        for call in self.calls:
            getattr(ati, call.name)(*call.args)


# -- operands ---------------------------------------------------------------------------------------

@dataclass(frozen=True)
class _Arg:
    """An ATIFS argument and the register components it reads (for hazard checks)."""

    reg: int
    rep: int
    mod: int
    #: (temp index, component) pairs read, temporaries only (c#, v# are never written).
    reads: frozenset[tuple[int, int]]


@dataclass(frozen=True)
class _Op:
    """One colour or alpha op ready to emit."""

    alpha: bool
    op: int
    dst: int  # temp index
    mask: int  # colour ops: RED/GREEN/BLUE bits or NONE; alpha ops: unused
    mod: int
    args: tuple[_Arg, ...]
    note: str

    @property
    def writes(self) -> frozenset[tuple[int, int]]:
        if self.alpha:
            return frozenset({(self.dst, 3)})
        comps = (0, 1, 2) if self.mask == GL_NONE else tuple(i for i, b in enumerate(MASK_BITS) if self.mask & b)
        return frozenset((self.dst, c) for c in comps)

    @property
    def reads(self) -> frozenset[tuple[int, int]]:
        out: set[tuple[int, int]] = set()
        for a in self.args:
            out |= a.reads
        return frozenset(out)

    def same_arguments(self, other: _Op) -> bool:
        return self.op == other.op and self.mod == other.mod and all(
            (a.reg, a.mod) == (b.reg, b.mod) and a.reads == b.reads for a, b in zip(self.args, other.args, strict=True))

    def call(self) -> Call:
        n = len(self.args)
        flat: list[int] = []
        for a in self.args:
            flat += [a.reg, a.rep, a.mod]
        if self.alpha:
            return Call(f"glAlphaFragmentOp{n}ATI", (self.op, GL_REG_0_ATI + self.dst, self.mod, *flat), self.note)
        return Call(f"glColorFragmentOp{n}ATI", (self.op, GL_REG_0_ATI + self.dst, self.mask, self.mod, *flat),
                    self.note)


def _source_reg(src: Source, where: str) -> int:
    reg = src.reg
    if reg.file == "r":
        return GL_REG_0_ATI + reg.index
    if reg.file == "c":
        return GL_CON_0_ATI + reg.index
    if reg.file == "v":
        return GL_PRIMARY_COLOR_ARB if reg.index == 0 else GL_SECONDARY_INTERPOLATOR_ATI
    raise ATIFSError(f"{where}: {reg} cannot be an arithmetic source")


def _arg(src: Source, alpha: bool, comps: Sequence[int], where: str) -> _Arg:
    """An ATIFS argument for a D3D source, read by a colour op over ``comps`` or an alpha op."""
    sw = src.swizzle
    if sw == (0, 1, 2, 3):
        rep = GL_NONE
    elif len(set(sw)) == 1:
        rep = REP_BY_COMPONENT[sw[0]]
    else:
        raise ATIFSError(f"{where}: selector {src} is neither identity nor a replicate")
    if src.modifier not in SOURCE_MODS:
        raise ATIFSError(f"{where}: source modifier {src.modifier!r} has no ATIFS argMod")
    reg = _source_reg(src, where)
    if reg == GL_SECONDARY_INTERPOLATOR_ATI and (
            (alpha and rep in (GL_NONE, GL_ALPHA)) or (not alpha and rep == GL_ALPHA)):
        raise ATIFSError(f"{where}: v1.a (secondary colour alpha) does not exist in ATI_fragment_shader")
    reads: frozenset[tuple[int, int]] = frozenset()
    if src.reg.file == "r":
        reads = frozenset((src.reg.index, sw[c]) for c in comps)
    return _Arg(reg, rep, SOURCE_MODS[src.modifier], reads)


def _ops_of(ins: Instruction) -> list[_Op]:
    """The colour and/or alpha op of one arithmetic instruction (each reading pre-instruction values)."""
    where = f"line {ins.pos.line}: {ins.text.strip() or ins}"
    if ins.opcode not in ARITH_OPS:
        raise ATIFSError(f"{where}: {ins.opcode} has no GL_ATI_fragment_shader equivalent")
    assert ins.dest is not None
    op, order = ARITH_OPS[ins.opcode]
    comps = ins.dest.components
    color = [c for c in comps if c < 3]
    mod = SHIFT_MODS[ins.shift] | (GL_SATURATE_BIT_ATI if ins.saturate else 0)
    dot_reads = {GL_DOT3_ATI: (0, 1, 2), GL_DOT4_ATI: (0, 1, 2, 3)}
    ops: list[_Op] = []
    if color:
        mask = GL_NONE if color == [0, 1, 2] else sum(MASK_BITS[c] for c in color)
        rc = dot_reads.get(op, color)
        args = tuple(_arg(ins.sources[i], False, rc, where) for i in order)
        ops.append(_Op(False, op, ins.dest.reg.index, mask, mod, args, str(ins)))
    if 3 in comps:
        ra = dot_reads.get(op, (3,))
        args = tuple(_arg(ins.sources[i], True, ra, where) for i in order)
        ops.append(_Op(True, op, ins.dest.reg.index, GL_NONE, mod, args, str(ins)))
    return ops


def _noop_alpha(reg: int, why: str) -> _Op:
    """``MOV r.a, r.a``: changes nothing, closes the open slot so the next alpha op starts a new one."""
    return _Op(True, GL_MOV_ATI, reg, GL_NONE, GL_NONE,
               (_Arg(GL_REG_0_ATI + reg, GL_NONE, GL_NONE, frozenset({(reg, 3)})),), why)


def _noop_color(reg: int, why: str) -> _Op:
    """``MOV r.rgb, r``: changes nothing, opens a slot."""
    return _Op(False, GL_MOV_ATI, reg, GL_NONE, GL_NONE,
               (_Arg(GL_REG_0_ATI + reg, GL_NONE, GL_NONE, frozenset((reg, c) for c in range(3))),), why)


class _Pass:
    """Emits one pass's arithmetic, tracking Mesa's slot pairing (see the module docstring, 1)."""

    def __init__(self, number: int, out: list[Call]):
        self.number = number
        self.out = out
        self.slots = 0
        self.open: _Op | None = None  # colour op of the current slot while it has no alpha op

    def _emit(self, op: _Op) -> None:
        if not op.alpha or self.open is None:
            # Mesa: every colour op starts a slot; so does an alpha op that follows an alpha op.
            self.slots += 1
            if self.slots > SLOTS_PER_PASS:
                raise ATIFSError(f"pass {self.number} needs more than {SLOTS_PER_PASS} instruction slots "
                                 f"(at {op.note!r}, after the pairing fix-ups)")
        self.out.append(op.call())
        self.open = None if op.alpha else op

    @staticmethod
    def _can_join(color: _Op, alpha: _Op) -> bool:
        """Whether ``alpha`` may share ``color``'s slot with the same result under the spec's parallel
        reading and gallium's colour-first one, and Mesa accepts the pair."""
        if color.op == GL_DOT4_ATI and alpha.op != GL_DOT4_ATI:
            return False  # Mesa: "AFragmentOpATI(op)"
        if alpha.op in DOT_OPS and not (alpha.op == color.op and alpha.same_arguments(color)):
            return False
        return not (alpha.reads & color.writes)

    def color(self, op: _Op) -> None:
        self._emit(op)

    def lone_alpha(self, op: _Op) -> None:
        """An alpha op that must see every earlier op's result."""
        if op.alpha and op.op in DOT_OPS:
            raise ATIFSError(f"{op.note!r}: an alpha-only dot product needs a matching colour dot product in "
                             "its slot (ATIFS takes the alpha result from the colour op's arguments)")
        if self.open is not None and not self._can_join(self.open, op):
            if self.open.op == GL_DOT4_ATI:
                # A DOT4 slot takes no other alpha op: open a fresh slot with a no-op colour MOV.
                self._emit(_noop_color(op.dst, "no-op: a DOT4 slot takes no other alpha op"))
            else:
                self._emit(_noop_alpha(self.open.dst, f"no-op: keeps {op.note!r} out of the previous slot"))
        self._emit(op)

    def step(self, ops: list[_Op]) -> None:
        """One D3D arithmetic slot: its ops all read the registers as they were before it."""
        colors = [o for o in ops if not o.alpha]
        alphas = [o for o in ops if o.alpha]
        if len(colors) > 1 or len(alphas) > 1:
            raise ATIFSError(f"{ops[0].note!r}: a co-issued pair must be one colour (.rgb) and one alpha (.a) half")
        c = colors[0] if colors else None
        a = alphas[0] if alphas else None
        if c is None:
            assert a is not None
            self.lone_alpha(a)
        elif a is None:
            self.color(c)
        elif self._can_join(c, a):
            self.color(c)
            self._emit(a)
        elif a.op in DOT_OPS and a.same_arguments(c) and c.dst == a.dst:
            # dp3/dp4 r, r, x (.rgba): the alpha would read what the colour half wrote. The colour half
            # holds the result in every written component, so copy one into alpha afterwards.
            self.color(c)
            comp = min(cc for _, cc in c.writes)
            src = _Arg(GL_REG_0_ATI + c.dst, REP_BY_COMPONENT[comp], GL_NONE, frozenset({(c.dst, comp)}))
            self.lone_alpha(_Op(True, GL_MOV_ATI, c.dst, GL_NONE, GL_NONE, (src,), f"{a.note} (alpha copy)"))
        elif not (c.reads & a.writes) and a.op not in DOT_OPS:
            # The alpha half reads what the colour half writes: run the alpha half first.
            self.lone_alpha(a)
            self.color(c)
        elif a.op in DOT_OPS:
            raise ATIFSError(f"{a.note!r}: the alpha dot product's arguments differ from the colour op's")
        else:
            raise ATIFSError(f"{c.note!r} / {a.note!r}: each half reads what the other writes; no slot order "
                             "keeps both pre-pair reads")

    def finish(self, fallback_reg: int) -> None:
        if self.slots == 0:
            # Mesa rejects a last pass without arithmetic and merges an arithmetic-free pass 1 into 2.
            self._emit(_noop_color(fallback_reg, "no-op: a pass needs an arithmetic instruction"))


# -- the translation ----------------------------------------------------------------------------------

def _as_plan(program: str | Shader | ParsedListing | Plan) -> Plan:
    if isinstance(program, Plan):
        return program
    if isinstance(program, ParsedListing):
        # Through canonical text so that it is validated like any listing.
        return plan(assemble(format_program(program), program.filename))
    return plan(program)


def _coord_swizzle(ins: Instruction, where: str) -> int:
    """The ATIFS swizzle of a texld/texcrd source (its selector and projective divide)."""
    src = ins.sources[0]
    xyw = src.swizzle[2] == 3
    if src.modifier == "dw":
        return GL_SWIZZLE_STQ_DQ_ATI
    if src.modifier == "dz":
        return GL_SWIZZLE_STR_DR_ATI
    if src.modifier != "none":
        raise ATIFSError(f"{where}: source modifier {src.modifier!r} on a texture instruction")
    return GL_SWIZZLE_STQ_ATI if xyw else GL_SWIZZLE_STR_ATI


def _constant_values(values: Iterable[float], where: str, strict: bool) -> tuple[float, float, float, float]:
    # ps14 clamps c# to [-1, 1] (the D3D register range) in every model; do the same before GL.
    v = tuple(min(1.0, max(-1.0, float(x))) for x in values)
    v4 = (v + (0.0, 0.0, 0.0, 1.0)[len(v):])[:4]
    if strict and any(not 0.0 <= x <= 1.0 for x in v4):
        raise ATIFSError(f"{where}: {v4} is outside [0, 1], where ATI_fragment_shader constants are undefined "
                         "(strict=False sends it anyway)")
    return (v4[0], v4[1], v4[2], v4[3])


def _needs_carry(ariths: Sequence[ArithStep], routed: set[int]) -> set[int]:
    """Temporaries whose phase-1 value phase 2 uses: read before written there, or r0 components that
    phase 2 never writes (the output). Registers routed by phase-2 texture instructions are new."""
    written = {(r, c) for r in routed for c in range(4)}
    need: set[int] = set()
    for st in ariths:
        ops = [o for ins in st.instrs if ins.opcode != "nop" for o in _ops_of(ins)]
        need |= {r for o in ops for (r, c) in o.reads if (r, c) not in written and c < 3}
        written |= {w for o in ops for w in o.writes}
    if any((0, c) not in written for c in range(3)):
        need.add(0)
    return need


def translate(program: str | Shader | ParsedListing | Plan, constants: Mapping[Any, Sequence[float]] | None = None,
              strict: bool = True) -> Translation:
    """A ps.1.4 program as GL_ATI_fragment_shader calls (see the module docstring for the mapping).

    Parameters
    ----------
    program: a listing, shader, parsed program or plan; it must pass ps14 validation.
    constants: runtime constants ``{"c1": (x, y, z, w)}`` for c# the program reads without ``def``
        (missing ones are 0, as in ps14).
    strict: refuse constants outside [0, 1] (undefined in ATI_fragment_shader).

    Raises
    ------
    ATIFSError: naming the line that cannot be translated.
    ps14.ShaderError: the program does not validate.
    """
    p = _as_plan(program)
    calls: list[Call] = [Call("glBeginFragmentShaderATI", ())]
    for index, values in sorted(p.defines.items()):
        calls.append(Call("glSetFragmentShaderConstantATI",
                          (GL_CON_0_ATI + index, _constant_values(values, f"def c{index}", strict)), f"def c{index}"))

    phases: dict[int, tuple[list[TexStep], list[ArithStep]]] = {1: ([], []), 2: ([], [])}
    for step in p.steps:
        if isinstance(step, TexStep):
            phases[step.phase][0].append(step)
        elif isinstance(step, ArithStep):
            phases[step.phase][1].append(step)
        else:
            assert isinstance(step, PhaseStep)
    two_pass = p.has_phase and bool(phases[1][0] or phases[1][1])
    order = (1, 2) if two_pass else (2,)
    if not two_pass and (phases[1][0] or phases[1][1]):  # pragma: no cover - has_phase False puts all in 2
        raise AssertionError("phase-1 steps without a marker")

    stages: set[int] = set()
    texcoords: set[int] = set()
    written_p1: set[int] = set()
    slots: list[int] = []
    for n_pass, phase in enumerate(order, start=1):
        texs, ariths = phases[phase]
        setup: dict[int, Call] = {}
        for ts in texs:
            ins = ts.instr
            where = f"line {ins.pos.line}: {ins.text.strip() or ins}"
            if ins.opcode in ("texkill", "texdepth"):
                raise ATIFSError(f"{where}: {ins.opcode} has no GL_ATI_fragment_shader equivalent")
            assert ins.dest is not None
            dst = ins.dest.reg.index
            if dst in setup:
                raise ATIFSError(f"{where}: r{dst} is routed twice in one pass (ATIFS allows one per register)")
            src = ins.sources[0].reg
            swz = _coord_swizzle(ins, where)
            if src.file == "t":
                coord = GL_TEXTURE0_ARB + src.index
                texcoords.add(src.index)
            elif src.file == "r" and n_pass == 2:
                coord = GL_REG_0_ATI + src.index
                if swz not in (GL_SWIZZLE_STR_ATI, GL_SWIZZLE_STR_DR_ATI):
                    raise ATIFSError(f"{where}: a register source takes only .xyz (STR) or _dz (STR_DR)")
            else:
                raise ATIFSError(f"{where}: {src} cannot be a {ins.opcode} source in pass {n_pass}")
            name = "glSampleMapATI" if ins.opcode == "texld" else "glPassTexCoordATI"
            if ins.opcode == "texld":
                stages.add(dst)
            setup[dst] = Call(name, (GL_REG_0_ATI + dst, coord, swz), str(ins))
        if n_pass == 2:
            # Carry phase-1 registers that phase 2 reads (and r0, the output) into pass 2 (docstring, 2).
            for r in sorted(_needs_carry(ariths, set(setup)) & written_p1 - set(setup)):
                setup[r] = Call("glPassTexCoordATI", (GL_REG_0_ATI + r, GL_REG_0_ATI + r, GL_SWIZZLE_STR_ATI),
                                f"carry r{r}.rgb from phase 1 (D3D keeps it; ATIFS pass 2 would read 0)")
            # gallium runs the routing in register order (docstring, 3).
            for dst, call in setup.items():
                coord = call.args[1]
                m = coord - GL_REG_0_ATI
                if 0 <= m < 6 and m < dst and m in setup and setup[m].args[1] != GL_REG_0_ATI + m:
                    raise ATIFSError(f"{call.note!r}: reads phase-1 r{m}, which pass 2 re-routes first (Mesa "
                                     "evaluates the routing in register order)")
        calls.extend(setup[r] for r in sorted(setup))
        emitter = _Pass(n_pass, calls)
        for st in ariths:
            ops: list[_Op] = []
            for ins in st.instrs:
                if ins.opcode != "nop":
                    ops += _ops_of(ins)
            if ops:
                emitter.step(ops)
        emitter.finish(min(setup) if setup else 0)
        slots.append(emitter.slots)
        if n_pass == 1:
            written_p1 = set(setup) | {i.dest.reg.index for st in ariths for i in st.instrs if i.dest is not None}
    calls.append(Call("glEndFragmentShaderATI", ()))

    given = {str(k).lower().lstrip("c"): v for k, v in (constants or {}).items()}
    global_constants = tuple(
        Call("glSetFragmentShaderConstantATI",
             (GL_CON_0_ATI + c, _constant_values(given.get(str(c), (0, 0, 0, 0)), f"c{c}", strict)), f"c{c}")
        for c in sorted(p.constants))
    return Translation(tuple(calls), len(order), frozenset(stages), frozenset(texcoords), global_constants,
                       tuple(slots))


def compile_shader(translation: Translation, ati: Any = None) -> int:
    """Build the shader in the current GL context and return its name (bound, not yet enabled).

    ``ati`` holds the ``gl*ATI`` entry points: by default PyOpenGL's
    ``OpenGL.GL.ATI.fragment_shader``, whose error checking turns a rejected call into ``GLError``.
    """
    if ati is None:
        import importlib

        ati = importlib.import_module("OpenGL.GL.ATI.fragment_shader")
    shader = int(ati.glGenFragmentShadersATI(1))
    ati.glBindFragmentShaderATI(shader)
    translation.replay(ati)
    for call in translation.global_constants:
        ati.glSetFragmentShaderConstantATI(*call.args)
    return shader


# -- printing ---------------------------------------------------------------------------------------

def _names(prefix: str, first: int, count: int) -> dict[int, str]:
    return {first + i: f"{prefix}{i}" for i in range(count)}


_ARG_NAMES: dict[int, str] = {
    **_names("REG_", GL_REG_0_ATI, 6), **_names("CON_", GL_CON_0_ATI, 8), **_names("TEXTURE", GL_TEXTURE0_ARB, 8),
    GL_PRIMARY_COLOR_ARB: "PRIMARY_COLOR", GL_SECONDARY_INTERPOLATOR_ATI: "SECONDARY_INTERPOLATOR",
}
_OP_NAMES = {v: k for k, v in globals().items() if k.startswith("GL_") and k.endswith("_ATI") and 0x8960 < v < 0x8970}
_SWIZZLE_NAMES = {GL_SWIZZLE_STR_ATI: "STR", GL_SWIZZLE_STQ_ATI: "STQ", GL_SWIZZLE_STR_DR_ATI: "STR_DR",
                  GL_SWIZZLE_STQ_DQ_ATI: "STQ_DQ"}
_REP_NAMES = {GL_NONE: "NONE", GL_RED: "RED", GL_GREEN: "GREEN", GL_BLUE: "BLUE", GL_ALPHA: "ALPHA"}


def _bits(v: int, names: Sequence[tuple[int, str]]) -> str:
    return "|".join(n for b, n in names if v & b) or "NONE"


_DST_MODS = ((GL_2X_BIT_ATI, "2X"), (GL_4X_BIT_ATI, "4X"), (GL_8X_BIT_ATI, "8X"), (GL_HALF_BIT_ATI, "HALF"),
             (GL_QUARTER_BIT_ATI, "QUARTER"), (GL_EIGHTH_BIT_ATI, "EIGHTH"), (GL_SATURATE_BIT_ATI, "SAT"))
_ARG_MODS = ((GL_COMP_BIT_ATI, "COMP"), (GL_BIAS_BIT_ATI, "BIAS"), (GL_2X_BIT_ATI, "2X"), (GL_NEGATE_BIT_ATI, "NEG"))
_MASKS = ((GL_RED_BIT_ATI, "RED"), (GL_GREEN_BIT_ATI, "GREEN"), (GL_BLUE_BIT_ATI, "BLUE"))


def _enum_text(name: str, i: int, a: Any) -> str:
    """An argument by its role in the call, for :meth:`Call.__str__`."""
    if isinstance(a, tuple):
        return "(" + ", ".join(f"{x:g}" for x in a) + ")"
    fmt: Callable[[int], str]
    if name in ("glSampleMapATI", "glPassTexCoordATI"):
        fmt = (lambda v: _ARG_NAMES.get(v, str(v))) if i < 2 else (lambda v: _SWIZZLE_NAMES.get(v, str(v)))
    elif name == "glSetFragmentShaderConstantATI":
        fmt = lambda v: _ARG_NAMES.get(v, str(v))  # noqa: E731
    elif "FragmentOp" in name:
        alpha = name.startswith("glAlpha")
        head = ["op", "dst", "mod"] if alpha else ["op", "dst", "mask", "mod"]
        role = head[i] if i < len(head) else ("arg", "rep", "amod")[(i - len(head)) % 3]
        fmt = {
            "op": lambda v: _OP_NAMES.get(v, str(v)).removeprefix("GL_").removesuffix("_ATI"),
            "dst": lambda v: _ARG_NAMES.get(v, str(v)), "arg": lambda v: _ARG_NAMES.get(v, str(v)),
            "mask": lambda v: _bits(v, _MASKS), "mod": lambda v: _bits(v, _DST_MODS),
            "rep": lambda v: _REP_NAMES.get(v, str(v)), "amod": lambda v: _bits(v, _ARG_MODS),
        }[role]
    else:
        fmt = str
    return fmt(int(a))
