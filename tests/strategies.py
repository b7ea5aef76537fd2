"""Hypothesis strategies for random VALID ps.1.4 programs, for any test that needs them.

``valid_programs()`` draws listing text; ``valid_program_parts()`` draws a :class:`ProgramParts` with
the :class:`~ps14.tree.ParsedListing` and what it uses (the texture stages it samples, the t# it reads, its
bem stage, whether it reads v#), so that an engine test knows what to bind. Both take the same
keyword arguments, e.g.::

    from tests.strategies import valid_programs, valid_program_parts

    @given(valid_programs(textures=False, max_instructions=4))   # arithmetic only, short
    def test_engine_agrees(text): ...

    @given(valid_program_parts(bem=False))
    def test_with_textures(parts): bind(parts.stages); run(parts.program) ...

Programs are valid by construction under the default :class:`~ps14.options.LanguageOptions`; every
rule is kept by how each operand is chosen, never by filtering. What they contain:

* ``ps.1.4``; optional defs (distinct c#, float32 values in [-1, 1]).
* optional phase 1 (never empty) and the marker: up to ``max_textures`` texld/texcrd from t#, then up
  to ``max_instructions`` arithmetic slots on r#/c#, with at most one bem (two slots, .rg).
* phase 2: texld from t# or (dependent read) from a phase-1 r# whose xyz were written in phase 1
  (plain, ``.xyz``, ``_dz``, ``_dz.xyz``; ``_dz`` at most twice), texcrd from t#, texkill t#; then
  arithmetic that may also read v#.
* texld/texcrd use only the forms of the closed list; each t(n) keeps one of the .xyz and .xyw families
  (.xyw mixes with ``_dw.xyw``); an r# is the destination of at most one texture instruction a phase.
* every component read was written before (per component, with r#.a lost at the marker and texcrd's
  undefined w, and z after ``.rg, _dw.xyw``); arithmetic reads follow the validator's rule: per-component
  ops read the swizzled components of the write mask, dp3 the swizzle of xyz, dp4 all four, bem rg.
* read ports: at most 2 distinct c# per instruction, at most 3 distinct registers of one file per pair.
* random source modifiers on r#/v# (never on c#), identity or replicate selectors, shifts and _sat,
  write masks; occasional co-issued pairs (first half a subset of .rgb, second half .a; dp4 and bem
  never pair). The second half never reads a component the first half writes, so a pair means the
  same under "simultaneous" and sequential semantics.
* r0 written in full (xyzw) at the end; texdepth is not generated.

Hostile values (:data:`HOSTILE_VALUES`, :func:`hostile_floats`, :func:`hostile_array`, and
``random_textures(..., hostile=True)``) are what no documented range admits -- NaN, infinities,
float32 overflow, denormals, and values just outside the ranges the models clamp to -- for the tests
that every engine gives the same bits on any input.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from hypothesis import strategies as st

import ps14
from ps14 import isa
from ps14.tree import (
    Define,
    Dest,
    Instruction,
    ParsedListing,
    PhaseMarker,
    Register,
    Source,
    Statement,
    format_program,
)

#: The arithmetic opcodes, from the table.
ARITH_OPS: tuple[str, ...] = tuple(n for n, i in isa.OPCODES.items() if i.kind == "arith")
#: Source modifiers of arithmetic instructions (not the texture-only _dz/_dw).
ARITH_MODIFIERS: tuple[str, ...] = tuple(m.name for m in isa.SOURCE_MODIFIERS.values() if not m.texture_only)
#: Every non-empty write mask, letters in xyzw order.
MASKS: tuple[str, ...] = tuple(
    "".join(c for i, c in enumerate(isa.XYZW) if bits & (1 << i)) for bits in range(1, 16))
REPLICATES: tuple[tuple[int, int, int, int], ...] = tuple((c, c, c, c) for c in range(4))
N_TEMPS = isa.REGISTER_FILES["r"].count
N_CONSTS = isa.REGISTER_FILES["c"].count
N_TEXCOORDS = isa.REGISTER_FILES["t"].count
N_COLORS = isa.REGISTER_FILES["v"].count


@dataclass(frozen=True)
class ProgramParts:
    """A generated valid program and what it uses.

    Attributes
    ----------
    program: the statements (positions not set; parse ``text`` for positions).
    text: the canonical listing (``format_program(program)``).
    has_phase: whether it has a phase marker.
    stages: texture stages it samples (destination numbers of its texld instructions).
    texcoords: the t# it reads.
    bem_stages: the stage whose bump matrix its bem uses (empty or one).
    uses_colors: whether it reads v0 or v1.
    uses_texkill: whether it has a texkill.
    """

    program: ParsedListing
    text: str
    has_phase: bool
    stages: frozenset[int]
    texcoords: frozenset[int]
    bem_stages: frozenset[int]
    uses_colors: bool
    uses_texkill: bool


@dataclass
class _State:
    """What the generator knows at the current point of the program."""

    phase: int
    written: list[set[int]] = field(default_factory=lambda: [set() for _ in range(N_TEMPS)])
    phase1_written: list[set[int]] | None = None
    tex_dests: set[int] = field(default_factory=set)
    t_family: dict[int, str] = field(default_factory=dict)
    dz_count: int = 0
    bem_used: bool = False
    stages: set[int] = field(default_factory=set)
    texcoords: set[int] = field(default_factory=set)
    bem_stages: set[int] = field(default_factory=set)
    uses_colors: bool = False
    uses_texkill: bool = False


def _components_read(op: str, mask: str, swizzle: tuple[int, int, int, int]) -> set[int]:
    """The components of a source register an arithmetic instruction reads (the validator's rule)."""
    if op == "dp3":
        return set(swizzle[:3])
    if op == "dp4":
        return set(swizzle)
    if op == "bem":
        return set(swizzle[:2])
    return {swizzle[isa.XYZW.index(c)] for c in mask}


@dataclass
class _Ports:
    """Distinct registers read, per file, in the current instruction and the current pair."""

    instr: dict[str, set[int]] = field(default_factory=lambda: {"r": set(), "c": set(), "v": set()})
    pair: dict[str, set[int]] = field(default_factory=lambda: {"r": set(), "c": set(), "v": set()})

    def allows(self, file: str, index: int) -> bool:
        limit = isa.REGISTER_FILES[file].read_ports
        in_instr = self.instr[file] | {index}
        in_pair = self.pair[file] | {index}
        return len(in_instr) <= limit and len(in_pair) <= isa.COISSUE_READ_PORTS

    def take(self, file: str, index: int) -> None:
        self.instr[file].add(index)
        self.pair[file].add(index)


def _source(draw: Any, s: _State, op: str, mask: str, k: int, ports: _Ports,
            forbidden: set[tuple[int, int]], modifiers: bool) -> Source | None:
    """One arithmetic source operand that reads only written components; None if there is none."""
    swizzle = draw(st.sampled_from((isa.IDENTITY,) * 3 + REPLICATES))
    need = _components_read(op, mask, swizzle)
    temps = [r for r in range(N_TEMPS) if need <= s.written[r] and not any((r, c) in forbidden for c in need)
             and ports.allows("r", r)]
    consts = [c for c in range(N_CONSTS) if ports.allows("c", c)]
    colors = [v for v in range(N_COLORS) if ports.allows("v", v)] if s.phase == 2 else []
    if op == "bem":  # src0 r# or c#, src1 r#
        consts, colors = (consts if k == 0 else []), []
    choices = [("r", r) for r in temps] * 3 + [("c", c) for c in consts] + [("v", v) for v in colors]
    if not choices:
        return None
    file, index = draw(st.sampled_from(choices))
    ports.take(file, index)
    modifier = "none"
    if file != "c" and modifiers:  # ps.1.4 allows no source modifier on constants
        modifier = draw(st.sampled_from(("none",) * 4 + ARITH_MODIFIERS))
    if file == "v":
        s.uses_colors = True
    return Source(Register(file, index), modifier, swizzle)


def _arith(draw: Any, s: _State, op: str, mask: str, ports: _Ports, forbidden: set[tuple[int, int]],
           modifiers: bool, shifts: bool, coissue: bool = False) -> Instruction | None:
    info = isa.OPCODES[op]
    dest = draw(st.integers(0, N_TEMPS - 1))
    sources = []
    for k in range(info.n_src):
        src = _source(draw, s, op, mask, k, ports, forbidden, modifiers)
        if src is None:
            return None
        sources.append(src)
    shift = draw(st.sampled_from((0,) * 4 + tuple(isa.SHIFT_TEXT))) if shifts else 0
    sat = draw(st.booleans()) if shifts else False
    return Instruction(op, Dest(Register("r", dest), mask), tuple(sources), shift, sat, coissue)


def _fallback(draw: Any, s: _State, mask: str, coissue: bool = False) -> Instruction:
    """``mov r#.mask, c#``: always valid (constants are always readable)."""
    dest = draw(st.integers(0, N_TEMPS - 1))
    const = draw(st.integers(0, N_CONSTS - 1))
    return Instruction("mov", Dest(Register("r", dest), mask), (Source(Register("c", const)),), 0, False,
                       coissue)


def _commit(s: _State, ins: Instruction) -> None:
    assert ins.dest is not None
    s.written[ins.dest.reg.index] |= set(ins.dest.components)
    if ins.opcode == "bem":
        s.bem_used = True
        s.bem_stages.add(ins.dest.reg.index)


def _arith_block(draw: Any, s: _State, budget: int, opts: dict[str, bool]) -> list[Instruction]:
    """Arithmetic instructions using at most ``budget`` slots."""
    out: list[Instruction] = []
    slots = 0
    n = draw(st.integers(0, budget))
    while slots < n:
        pair = opts["coissue"] and draw(st.integers(0, 3)) == 0
        ops = [o for o in ARITH_OPS if o != "bem" or (opts["bem"] and s.phase == 1 and not s.bem_used
                                                      and slots + 2 <= n and not pair)]
        if pair:
            ops = [o for o in ops if isa.OPCODES[o].can_coissue]
        op = draw(st.sampled_from(ops))
        if pair:
            first_mask = draw(st.sampled_from([m for m in MASKS if "w" not in m]))
            ports = _Ports()
            first = _arith(draw, s, op, first_mask, ports, set(), opts["modifiers"], opts["shifts"]) or \
                _fallback(draw, s, first_mask)
            assert first.dest is not None
            forbidden = {(first.dest.reg.index, c) for c in first.dest.components}
            ports.instr = {"r": set(), "c": set(), "v": set()}
            op2 = draw(st.sampled_from([o for o in ARITH_OPS if isa.OPCODES[o].can_coissue]))
            second = _arith(draw, s, op2, "w", ports, forbidden, opts["modifiers"], opts["shifts"],
                            coissue=True) or _fallback(draw, s, "w", coissue=True)
            # both halves read before either writes: commit after the pair
            _commit(s, first)
            _commit(s, second)
            out += [first, second]
            slots += 1
            continue
        mask = "xy" if op == "bem" else draw(st.sampled_from(MASKS))
        ins = _arith(draw, s, op, mask, _Ports(), set(), opts["modifiers"], opts["shifts"])
        if ins is None:
            ins = _fallback(draw, s, mask)
        _commit(s, ins)
        out.append(ins)
        slots += isa.OPCODES[ins.opcode].slots
    return out


def _t_source(draw: Any, s: _State, op: str) -> tuple[Source, str]:
    """A t# source of texld/texcrd in one of the closed-list forms, and the mask texcrd writes."""
    t = draw(st.integers(0, N_TEXCOORDS - 1))
    family = s.t_family.get(t) or draw(st.sampled_from(("xyz", "xyw")))
    s.t_family[t] = family
    s.texcoords.add(t)
    if family == "xyz":
        sw = draw(st.sampled_from((isa.IDENTITY, isa.SEL_XYZ)))
        return Source(Register("t", t), "none", sw), "xyz"
    if draw(st.booleans()):
        return Source(Register("t", t), "dw", isa.SEL_XYW), "xy"
    return Source(Register("t", t), "none", isa.SEL_XYW), "xyz"


def _texture_block(draw: Any, s: _State, budget: int) -> list[Instruction]:
    out: list[Instruction] = []
    for _ in range(draw(st.integers(0, budget))):
        free = [r for r in range(N_TEMPS) if r not in s.tex_dests]
        kinds = ["texld", "texcrd"] if free else []
        coords: list[int] = []
        if s.phase == 2:
            kinds.append("texkill")
            if s.phase1_written is not None and free:
                coords = [r for r in range(N_TEMPS)
                          if {0, 1, 2} <= s.phase1_written[r] and r not in s.tex_dests]
                if coords:
                    kinds.append("texld_r")
        if not kinds:
            break
        kind = draw(st.sampled_from(kinds))
        if kind == "texkill":
            t = draw(st.integers(0, N_TEXCOORDS - 1))
            s.texcoords.add(t)
            s.uses_texkill = True
            out.append(Instruction("texkill", Dest(Register("t", t))))
            continue
        dest = draw(st.sampled_from(free))
        if kind == "texld_r":
            src_r = draw(st.sampled_from(coords))
            mods = ("none", "dz") if s.dz_count < isa.MAX_DZ else ("none",)
            modifier = draw(st.sampled_from(mods))
            s.dz_count += modifier == "dz"
            src = Source(Register("r", src_r), modifier, draw(st.sampled_from((isa.IDENTITY, isa.SEL_XYZ))))
            ins = Instruction("texld", Dest(Register("r", dest)), (src,))
        else:
            src, crd_mask = _t_source(draw, s, kind)
            mask = "xyzw" if kind == "texld" else crd_mask
            ins = Instruction(kind, Dest(Register("r", dest), mask), (src,))
        s.tex_dests.add(dest)
        if ins.opcode == "texld":
            s.written[dest] = {0, 1, 2, 3}
            s.stages.add(dest)
        else:  # texcrd: w is undefined afterwards, and z too with .rg, _dw.xyw
            assert ins.dest is not None
            s.written[dest] = (s.written[dest] - {2, 3}) | set(ins.dest.components)
        out.append(ins)
    return out


@st.composite
def valid_program_parts(draw: Any, *, textures: bool = True, phases: bool = True, coissue: bool = True,
                        bem: bool = True, defs: bool = True, modifiers: bool = True, shifts: bool = True,
                        max_instructions: int = isa.ARITH_SLOTS_PER_PHASE,
                        max_textures: int = isa.TEX_SLOTS_PER_PHASE) -> ProgramParts:
    """Draw a valid ps.1.4 program and what it uses (see the module docstring for the rules kept).

    Parameters
    ----------
    textures: allow texture instructions (False: arithmetic only, no t#, no samplers).
    phases: allow a phase marker (phase 1 and bem need it).
    coissue: allow co-issued pairs.
    bem: allow a bem in phase 1.
    defs: allow def statements.
    modifiers: allow source modifiers on arithmetic sources.
    shifts: allow instruction modifiers (_x2 ... _d8, _sat).
    max_instructions: arithmetic slots per phase, 1-8 (a pair is one slot, bem two).
    max_textures: texture instructions per phase, 0-6.
    """
    assert 1 <= max_instructions <= isa.ARITH_SLOTS_PER_PHASE
    assert 0 <= max_textures <= isa.TEX_SLOTS_PER_PHASE
    opts = {"coissue": coissue, "bem": bem, "modifiers": modifiers, "shifts": shifts}
    tex_budget = max_textures if textures else 0
    stmts: list[Statement] = []
    if defs:
        for c in sorted(draw(st.sets(st.integers(0, N_CONSTS - 1), max_size=N_CONSTS))):
            values = draw(st.tuples(*[st.floats(-1, 1, width=32)] * 4))
            stmts.append(Define(Register("c", c), values))
    has_phase = phases and draw(st.booleans())
    s = _State(phase=1 if has_phase else 2)
    if has_phase:
        block: list[Statement] = [*_texture_block(draw, s, tex_budget),
                                  *_arith_block(draw, s, max_instructions, opts)]
        if not block:  # a phase 1 is never empty
            ins = _fallback(draw, s, draw(st.sampled_from(MASKS)))
            _commit(s, ins)
            block = [ins]
        stmts += block
        stmts.append(PhaseMarker())
        s.phase1_written = [set(w) for w in s.written]
        for w in s.written:
            w.discard(3)  # the alpha of temporaries is lost at the phase marker
        s.phase, s.tex_dests = 2, set()
    stmts += _texture_block(draw, s, tex_budget)
    stmts += _arith_block(draw, s, max_instructions - 1, opts)  # one slot kept for r0
    missing = "".join(c for i, c in enumerate(isa.XYZW) if i not in s.written[0])
    if missing:
        src = draw(st.sampled_from([Source(Register("c", c)) for c in range(N_CONSTS)]
                                   + [Source(Register("v", v)) for v in range(N_COLORS)]))
        s.uses_colors |= src.reg.file == "v"
        stmts.append(Instruction("mov", Dest(Register("r", 0), missing), (src,)))
    program = ParsedListing(tuple(stmts))
    return ProgramParts(program, format_program(program), has_phase, frozenset(s.stages),
                        frozenset(s.texcoords), frozenset(s.bem_stages), s.uses_colors, s.uses_texkill)


def valid_programs(**kwargs: Any) -> st.SearchStrategy[str]:
    """Listing text of random valid ps.1.4 programs; keyword arguments as :func:`valid_program_parts`."""
    return valid_program_parts(**kwargs).map(lambda parts: parts.text)


def random_textures(parts: ProgramParts | Any, seed: int, linear: bool, hostile: bool = False,
                    cubes: frozenset[int] | None = None) -> dict[int, ps14.Texture]:
    """A random 2-D (8x8) or cube (4x4) RGBA8 texture, point or bilinear, on every sampled stage
    (``parts.stages``: a :class:`ProgramParts` or a :class:`~ps14.program.Plan`).

    ``hostile``: most stages get a float texture (A32B32G32R32F, or A16B16G16R16F where 1e30
    overflows to inf) whose texels are :func:`hostile_array` values, and 2-D stages any address
    mode. ``cubes``: stages that must be cube maps (the others then 2-D), else drawn at random.
    """
    rng = np.random.default_rng(seed + 7)
    f: Any = "linear" if linear else "point"
    out: dict[int, ps14.Texture] = {}
    for s in sorted(parts.stages):
        cube = bool(rng.integers(2)) if cubes is None else s in cubes
        shape = (6, 4, 4, 4) if cube else (8, 8, 4)
        if hostile and rng.random() < 0.75:
            with np.errstate(over="ignore"):  # 1e39 is inf in float32, as a float texture holds it
                data: Any = hostile_array(rng, shape).astype(np.float32)
            fmt: Any = str(rng.choice(["A32B32G32R32F", "A16B16G16R16F"]))
        else:
            data, fmt = rng.integers(0, 256, shape, dtype=np.uint8), None
        modes = ["wrap", "clamp", "mirror"] + (["border", "mirroronce"] if hostile else [])
        if cube:
            out[s] = ps14.texture_cube(data, format=fmt, filter=f)
        else:
            out[s] = ps14.texture_2d(data, format=fmt, filter=f, address=rng.choice(modes))
    return out


#: Inputs no documented range admits, and the edges of the ranges the models clamp or limit to:
#: NaN, infinities, beyond float32 (1e39), float32's largest and smallest (denormal) magnitudes,
#: float64 denormals, just outside the colour [0, 1], constant [-1, 1], texcrd [-8, 8] and s3.12
#: ranges, the coordinate limit 2**20 (common.COORD_LIMIT) and half steps of 2**-12.
HOSTILE_VALUES: tuple[float, ...] = (
    float("nan"), float("inf"), float("-inf"), 1e30, -1e30, 1e39, -1e39, 3.4028234663852886e38,
    -3.4028234663852886e38, 2.0 ** -149, -(2.0 ** -149), 1e-40, 5e-324, -5e-324, 0.0, -0.0,
    1.0 + 2.0 ** -23, -(1.0 + 2.0 ** -23), -(2.0 ** -24), 8.0 + 2.0 ** -20, -(8.0 + 2.0 ** -20),
    8.0 - 2.0 ** -12, -8.0 - 2.0 ** -12, 2.0 ** 20, 2.0 ** 20 + 1.0, -(2.0 ** 21), 0.5 / 4096, 255.5 / 255,
)


def hostile_floats(width: int = 64) -> st.SearchStrategy[float]:
    """Single hostile values: one of :data:`HOSTILE_VALUES`, or any float of ``width`` bits
    (NaN and infinities included)."""
    return st.one_of(st.sampled_from(HOSTILE_VALUES),
                     st.floats(allow_nan=True, allow_infinity=True, width=width))  # type: ignore[arg-type]


def hostile_array(rng: np.random.Generator, shape: tuple[int, ...], span: float = 2.0,
                  fraction: float = 0.5) -> np.ndarray:
    """float64 values uniform in [-span, span] with a ``fraction`` of them replaced by
    :data:`HOSTILE_VALUES` (NaN, infinities, overflow, denormals, range edges)."""
    out = rng.uniform(-span, span, shape)
    pick = rng.random(shape) < fraction
    out[pick] = rng.choice(np.array(HOSTILE_VALUES), int(pick.sum()))
    return out


# -- ps.1.1-1.3 listings ----------------------------------------------------------------------------

#: The texture instructions a ps.1.1-1.3 listing may use, by the first minor version that has them.
PS1X_TEXTURE_OPS: dict[str, int] = {
    "tex": 1, "texcoord": 1, "texbem": 1, "texbeml": 1, "texreg2ar": 1, "texreg2gb": 1, "texreg2rgb": 2,
    "texdp3tex": 2, "texdp3": 2, "texm3x2tex": 1, "texm3x2depth": 3, "texm3x3tex": 1, "texm3x3spec": 1,
    "texm3x3vspec": 1, "texm3x3": 2}
PS1X_ARITH_OPS: dict[str, int] = {"mov": 1, "add": 1, "sub": 1, "mul": 1, "mad": 1, "lrp": 1, "dp3": 1, "cnd": 1,
                                  "dp4": 2, "cmp": 2}


@st.composite
def ps1x_programs(draw: Any) -> str:
    """A valid ps.1.1-1.3 listing (checked with the validator; invalid draws are rejected):
    texture instructions over t0-t3 in order (every kind the version has, texkill included),
    then up to four arithmetic instructions on r0, r1 and the t# registers written, then r0."""
    from hypothesis import assume

    from ps14.validation import validate

    minor = draw(st.sampled_from([1, 2, 3]))
    lines = [f"ps.1.{minor}", "def c1, " + ", ".join(draw(st.lists(
        st.sampled_from(["0", "0.5", "-1", "1", "0.25", "-0.75"]), min_size=4, max_size=4)))]
    values: list[str] = []  # t# registers holding a value
    m = 0
    while m < 4 and (m == 0 or draw(st.booleans())):
        kinds = [k for k, v in PS1X_TEXTURE_OPS.items() if v <= minor and (m > 0 or k in ("tex", "texcoord"))]
        kinds = [k for k in kinds if not k.startswith("texm3x2") or m + 1 < 4]
        kinds = [k for k in kinds if not k.startswith("texm3x3") or m + 2 < 4]
        kind = draw(st.sampled_from(kinds))
        src = draw(st.sampled_from(values)) if values else "t0"
        bx2 = "_bx2" if draw(st.booleans()) else ""
        if kind in ("tex", "texcoord"):
            lines.append(f"{kind} t{m}")
            values.append(f"t{m}")
        elif kind.startswith("texm3x2"):
            lines += [f"texm3x2pad t{m}, {src}{bx2}", f"{kind} t{m + 1}, {src}{bx2}"]
            if kind == "texm3x2tex":
                values.append(f"t{m + 1}")
            m += 1
        elif kind.startswith("texm3x3"):
            eye = ", c1" if kind == "texm3x3spec" else ""
            lines += [f"texm3x3pad t{m}, {src}{bx2}", f"texm3x3pad t{m + 1}, {src}{bx2}",
                      f"{kind} t{m + 2}, {src}{bx2}{eye}"]
            values.append(f"t{m + 2}")
            m += 2
        else:
            lines.append(f"{kind} t{m}, {src}")
            values.append(f"t{m}")
        m += 1
    if draw(st.booleans()):
        lines.append(f"texkill t{draw(st.integers(0, 3))}")
    sources = values + ["v0", "c0", "c1"]
    written: list[str] = []
    for _ in range(draw(st.integers(0, 4))):
        op = draw(st.sampled_from([k for k, v in PS1X_ARITH_OPS.items() if v <= minor]))
        n = 3 if op in ("mad", "lrp", "cnd", "cmp") else 1 if op == "mov" else 2
        pool = sources + written
        srcs = [draw(st.sampled_from(pool)) for _ in range(n)]
        if op == "cnd":
            if "r0" not in written:
                continue
            srcs[0] = "r0.a"
        mod = draw(st.sampled_from(["", "_bx2", "_bias"])) if srcs[0] != "r0.a" else ""
        shift = draw(st.sampled_from(["", "_x2", "_d2", "_sat"]))
        dest = draw(st.sampled_from(["r0", "r1"] + values))
        lines.append(f"{op}{shift} {dest}, {srcs[0]}{mod}" + "".join(f", {s}" for s in srcs[1:]))
        if dest not in written and dest not in values:
            written.append(dest)
    lines.append(f"mov r0, {draw(st.sampled_from(sources + written))}")
    text = "\n".join(lines) + "\n"
    assume(not validate(text))
    return text
