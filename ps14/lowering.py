"""ps.1.1-1.3 listings as steps of the ps.1.4 machine.

The texture-addressing instructions of ps.1.1, 1.2 and 1.3 (``tex``, ``texbem``, the ``texm3x*``
sequences ...) are not run by any engine. :func:`lower` rewrites each into steps every engine
already runs: coordinate reads (``texcrd``), arithmetic (``dp3``, ``mov``, ``bem`` ... of
:mod:`ps14.isa`, and the three bodies of :data:`OPCODES` below) and texture reads at computed
coordinates (ps.1.4's dependent ``texld`` from a register). This is how the Radeon 8500 ran these
versions: its fragment pipeline has no texbem or texm3x3 hardware, and its driver mapped
ps.1.1-1.3 onto the two-phase ps.1.4-style pipeline (ATI_fragment_shader: "dependent reads ...
PASS_TEX / SAMPLE from a register"). The reference, numpy and compiled engines then run them
with no code of their own, so they give the same bits by construction.

Registers
---------
ps.1.1-1.3 have two temporaries r0, r1 and four texture registers t0-t3; the machine has six
temporaries. A texld writes the register of its stage, so texture register t(n) of stages 1-3 is
machine register n; r0 stays r0 (the output); t0 is machine r4 and r1 machine r5
(:data:`MACHINE_REGISTER`). The interpolated coordinates stay the machine's t# inputs. ``tex t0``
samples into r0 and moves the texel to r4 (r0 is unwritten until the arithmetic, which comes after
every texture instruction in these versions). During the texture instructions r0 and r5 are free,
and the lowered sequences use them as scratch.

Semantics (Microsoft Learn, "ps_1_1 - ps_1_3 instructions"; docs/choices.md)
---------------------------------------------------------------------------
- ``tex t(m)``: sample stage m at texture coordinate set m; divided by its z (``_dz``) or w
  (``_dw``) where the stage's D3DTTFF_PROJECTED flag asks (``projected={m: 3 | 4 | "last"}``, the
  D3DTTFF_COUNTn of the stage, or none: :func:`resolve_projection`).
- ``texcoord t(m)``: t(m).rgb = the coordinates clamped to [0, 1], alpha = 1 ("UVW1"; or the
  clamped fourth coordinate, Wine's reading: ``LanguageOptions.texcoord_alpha``).
- ``texkill t(m)``: the coordinates (not the register), as ps.1.4's ``texkill t#``.
- ``texbem t(m), t(n)``: (u, v) + the stage-m bump matrix times t(n).rg, sampled at stage m
  (ps.1.4's ``bem``); a projected stage divides (u, v) first (Wine's ``texbem_test``: the same
  image with D3DTTFF_COUNT4 | PROJECTED and w = 128). ``texbeml`` then scales the texel by
  t(n).b * BUMPENVLSCALE(m) + BUMPENVLOFFSET(m).
- ``texreg2ar``/``gb``/``rgb``: sample at (a, r), (g, b), (r, g, b) of t(n).
- ``texm3x2pad``/``texm3x3pad``: one row of the matrix: texture coordinates m . t(n).
  ``texm3x2tex``/``texm3x3tex`` sample at the rows' results; ``texm3x3`` keeps them (alpha 1);
  ``texm3x2depth`` writes depth = row 1 / row 2 (1.0 where row 2 is 0: ps.1.4's texdepth rule);
  ``texm3x3spec``/``vspec`` sample at the reflection of the eye vector (c#, or the three
  coordinate sets' w) about the normal the rows make: 2 N (N.E) / (N.N) - E.
- ``texdp3tex``: sample at (coordinates . t(n), 0, 0); ``texdp3``: the dot product, replicated.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from ps14 import isa
from ps14.diagnostics import ShaderError
from ps14.tree import Dest, Instruction, Register, Source

#: Machine temporary of each ps.1.1-1.3 register (module docstring).
MACHINE_REGISTER: dict[tuple[str, int], int] = {
    ("r", 0): 0, ("t", 1): 1, ("t", 2): 2, ("t", 3): 3, ("t", 0): 4, ("r", 1): 5}
#: The listing's name of each machine temporary r0-r5.
LISTING_NAMES: tuple[str, ...] = ("r0", "t1", "t2", "t3", "t0", "r1")
#: Scratch temporaries while the texture instructions run (ps r0 and r1, unwritten until then).
_SCRATCH_A, _SCRATCH_B = 5, 0
#: Where texbeml's luminance (scale, offset) of stage m rides: machine bump slot and pair
#: (.x: entries 0, 1; .z: entries 2, 3). The slots are those of the scratch registers, which no
#: bem of these versions writes (a texbem destination is t1-t3): the luminance op finds its pair
#: in the slot of its destination register, as bem finds its matrix (:func:`_lum`).
LUMINANCE_SLOT: dict[int, tuple[int, str]] = {1: (_SCRATCH_A, "x"), 2: (_SCRATCH_A, "z"), 3: (_SCRATCH_B, "x")}
#: D3DTTFF_COUNTn of a projected stage -> the divide of its coordinates.
PROJECTION_MODIFIER: dict[int, str] = {3: "dz", 4: "dw"}
#: A projected stage's flags with no valid count: D3DTTFF_PROJECTED alone, or an invalid word such
#: as 0xffffffff (:func:`resolve_projection`).
LAST = "last"


def resolve_projection(projected: Mapping[int, int | str],
                       components: Mapping[int, int]) -> tuple[tuple[int, int], ...]:
    """The divide each projected stage's ``tex`` makes, from its flags and its coordinate set's size.

    ``projected``: ``{stage: 3 | 4 | "last"}``, checked already; ``components``: ``{stage: k}``, how
    many components (1-4) the coordinate set of the stage carries, as the vertex declaration gives
    them; a stage not named carries four (a scene's or an :class:`~ps14.Affine` input's).

    The rules are D3D9's as Wine's ``projected_textures_test`` (dlls/d3d9/tests/visual.c) records
    them with a fixed-function vertex stage and a ps_1_3 ``tex``: a count divides by that
    component (3: z, 4: w), and a count beyond the components the coordinate set carries leaves
    the read unprojected ("D3DTTFF_COUNT3 | D3DTTFF_PROJECTED (draws non-projected)" over a FLOAT2
    coordinate); with no valid count (``"last"``: D3DTTFF_PROJECTED alone, and 0xffffffff) the
    divisor is the last component the coordinate set carries, z of three, w of four ("like COUNT3
    | PROJECTED, texcoord has only 3 components"). Fewer than three components with ``"last"`` is
    an error: Wine records no ps_1_x result for it.

    Returns
    -------
    Sorted ``(stage, count)`` pairs, count 3 or 4, of the stages that divide (:func:`lower_texture`).

    Raises
    ------
    ShaderError: ``"last"`` on a stage whose coordinate set has fewer than three components.
    """
    out = []
    for stage, count in projected.items():
        k = components.get(stage, 4)
        if count == LAST:
            if k < 3:
                raise ShaderError(f"projected={{{stage}: 'last'}}: t{stage} has {k} component{'s' * (k > 1)}; "
                                  "D3DTTFF_PROJECTED without a count divides by the last of three (z) or four (w): "
                                  f"give t{stage} three or four components, or a count")
            out.append((stage, k))
        elif isinstance(count, int) and count <= k:
            out.append((stage, count))
    return tuple(sorted(out))


# -- the opcodes the lowering adds (isa.py's style: bodies over the model's primitives) -------------

def _one(m: Any, s: Sequence[Any], env: isa.OpEnv) -> Any:
    # 1 - 0 is exactly 1 in every model's source scale.
    return isa.splat(m, m.lift(m.comp(0)))


def _zero(m: Any, s: Sequence[Any], env: isa.OpEnv) -> Any:
    return isa.splat(m, m.lift(m.comp(m.comp(0))))


def _reflect(m: Any, s: Sequence[Any], env: isa.OpEnv) -> Any:
    """2 N (N.E) / (N.N) - E: the ratio rounded to a source value (``quotient``), then one
    product and the subtraction in the exact scale; N.N = 0 gives the ratio 0 (the model's
    ``quotient``), so -E."""
    n, e = s
    k = m.quotient(isa.dot3(m, n, e), isa.dot3(m, n, n))
    out = []
    for c in range(3):
        p = m.mul(n[..., c], k)
        out.append(m.sub(m.add(p, p), m.lift(e[..., c])))
    return isa.components(*out)


def _lum(m: Any, s: Sequence[Any], env: isa.OpEnv) -> Any:
    """d.xy = s.x * B0 + B1 and d.zw = s.z * B2 + B3, with (B0 .. B3) the stage state in the
    slot of d (:data:`LUMINANCE_SLOT`: texbeml's luminance scale and offset)."""
    assert env.bump is not None, "lum needs the luminance entries of its slot"
    b0, b1, b2, b3 = env.bump
    x = m.add(m.mul(s[0][..., 0], b0), m.lift(b1))
    z = m.add(m.mul(s[0][..., 2], b2), m.lift(b3))
    return isa.components(x, x, z, z)


#: Opcodes that only lowered programs contain (never parsed: no token, ``kind`` arith).
OPCODES: dict[str, isa.OpInfo] = {info.name: info for info in (
    isa.OpInfo("one", -1, "arith", 0, True, 1, isa.BOTH, False, "d = 1 (texcoord's and texm3x3's alpha)", _one),
    isa.OpInfo("zero", -2, "arith", 0, True, 1, isa.BOTH, False, "d = 0 (texdp3tex's v, w)", _zero),
    isa.OpInfo("reflect", -3, "arith", 2, True, 1, isa.BOTH, False,
               "d.xyz = 2 s0 (s0.s1) / (s0.s0) - s1 (texm3x3spec, texm3x3vspec)", _reflect, (0, 1, 2)),
    isa.OpInfo("lum", -4, "arith", 1, True, 1, isa.BOTH, False,
               "d.xy = s.x B0 + B1, d.zw = s.z B2 + B3 with B the stage state of d's slot (texbeml)", _lum,
               (0, 1, 2, 3)),
)}


class Lowered(Instruction):
    """A machine instruction made by :func:`lower`: its opcode may be one of :data:`OPCODES`."""

    __slots__ = ()

    @property
    def info(self) -> isa.OpInfo:
        got = OPCODES.get(self.opcode)
        return got if got is not None else isa.OPCODES[self.opcode]


# -- building machine instructions ----------------------------------------------------------------

_SWIZZLES: dict[str, tuple[int, int, int, int]] = {
    "ar": (3, 0, 0, 0), "gb": (1, 2, 2, 2), "rgb": isa.IDENTITY, "b": (2, 2, 2, 2), "x": (0, 0, 0, 0),
    "z": (2, 2, 2, 2)}


@dataclass
class _Builder:
    """Machine instructions for one listing instruction ``like`` (they carry its line and text)."""

    like: Instruction
    out: list[Instruction]

    def ins(self, opcode: str, dest: int, mask: str, sources: Sequence[Source], *, saturate: bool = False,
            shift: int = 0) -> None:
        d = Dest(Register("r", dest), mask, self.like.pos)
        self.out.append(Lowered(opcode, d, tuple(sources), shift, saturate, False, self.like.pos, self.like.text))

    def texld(self, stage: int, source: Source) -> None:
        self.ins("texld", stage, "xyzw", [source])

    def texcrd(self, dest: int, t: int, modifier: str = "none", swizzle: tuple[int, int, int, int] = isa.IDENTITY
               ) -> None:
        self.ins("texcrd", dest, "xyz", [Source(Register("t", t), modifier, swizzle, self.like.pos)])


def reg(i: int, modifier: str = "none", swizzle: tuple[int, int, int, int] = isa.IDENTITY) -> Source:
    """A machine temporary as a source."""
    return Source(Register("r", i), modifier, swizzle)


def rename(src: Source) -> Source:
    """A listing source in machine registers (r# and t# to their temporaries; c#, v# unchanged)."""
    if src.reg.file in "rt":
        return Source(Register("r", MACHINE_REGISTER[(src.reg.file, src.reg.index)], src.reg.pos),
                      src.modifier, src.swizzle, src.pos, src.selector_pos)
    return src


def _dest(ins: Instruction) -> int:
    assert ins.dest is not None
    return MACHINE_REGISTER[(ins.dest.reg.file, ins.dest.reg.index)]


def _rows(b: _Builder, ins: Instruction, n: int) -> tuple[int, int]:
    """The last row of a texm3x* sequence: coordinates of its stage, their dot product with the
    normal t(n) in the row's component (y of texm3x2, z of texm3x3). Returns (machine register,
    stage) of the instruction."""
    assert ins.dest is not None
    stage = ins.dest.reg.index
    b.texcrd(stage, stage)
    b.ins("dp3", stage, "xyzw"[n - 1], [reg(stage), rename(ins.sources[0])])
    return stage, stage


def _gather(b: _Builder, stage: int, n: int) -> None:
    """Move the earlier rows' results (component x of the pad registers) into place."""
    for k in range(n - 1):
        b.ins("mov", stage, "xyzw"[k], [reg(stage - (n - 1) + k, swizzle=_SWIZZLES["x"])])


def lower_texture(ins: Instruction, projected: Mapping[int, int], texcoord_alpha: str = "one") -> list[Instruction]:
    """The machine instructions of one ps.1.1-1.3 texture instruction (module docstring).

    ``projected``: ``{stage: 3 | 4}`` (D3DTTFF_COUNTn of the projected stages); ``texcoord_alpha``:
    ``"one"`` or ``"clamp"`` (:class:`ps14.options.LanguageOptions`).
    """
    out: list[Instruction] = []
    b = _Builder(ins, out)
    op = ins.opcode
    assert ins.dest is not None
    m = ins.dest.reg.index
    dest = _dest(ins)
    proj = PROJECTION_MODIFIER.get(projected.get(m, 0), "none")
    src = rename(ins.sources[0]) if ins.sources else None
    if op == "tex":
        b.texld(m, Source(Register("t", m), proj, isa.IDENTITY, ins.pos))
        if dest != m:
            b.ins("mov", dest, "xyzw", [reg(m)])
    elif op == "texcoord":
        b.texcrd(dest, m)
        b.ins("mov", dest, "xyz", [reg(dest)], saturate=True)
        if texcoord_alpha == "clamp":
            b.texcrd(_SCRATCH_A, m, swizzle=isa.SEL_XYW)  # w into the scratch register's z
            b.ins("mov", dest, "w", [reg(_SCRATCH_A, swizzle=_SWIZZLES["z"])], saturate=True)
        else:
            b.ins("one", dest, "w", [])
    elif op == "texkill":
        out.append(Lowered("texkill", Dest(Register("t", m), "xyzw", ins.pos), (), 0, False, False, ins.pos, ins.text))
    elif op in ("texbem", "texbeml"):
        assert src is not None
        b.texcrd(m, m, proj)
        b.ins("bem", m, "xy", [reg(m), src])
        b.texld(m, reg(m))
        if op == "texbeml":
            slot, pair = LUMINANCE_SLOT[m]
            b.ins("lum", slot, pair, [reg(src.reg.index, src.modifier, _SWIZZLES["b"])])
            b.ins("mul", m, "xyzw", [reg(m), reg(slot, swizzle=_SWIZZLES[pair])])
    elif op in ("texreg2ar", "texreg2gb", "texreg2rgb"):
        assert src is not None
        kind = op.removeprefix("texreg2")
        b.ins("mov", m, "xyz" if kind == "rgb" else "xy",
              [Source(src.reg, src.modifier, _SWIZZLES[kind], src.pos)])
        b.texld(m, reg(m))
    elif op in ("texm3x2pad", "texm3x3pad"):
        assert src is not None
        b.texcrd(m, m)
        b.ins("dp3", m, "x", [reg(m), src])
    elif op in ("texm3x2tex", "texm3x2depth"):
        _rows(b, ins, 2)
        if op == "texm3x2tex":
            _gather(b, m, 2)
            b.texld(m, reg(m))
        else:
            # depth = row 1 / row 2: ps.1.4's texdepth of r5 (= r / g), a scratch register here.
            b.ins("mov", _SCRATCH_A, "x", [reg(m - 1, swizzle=_SWIZZLES["x"])])
            b.ins("mov", _SCRATCH_A, "y", [reg(m, swizzle=(1, 1, 1, 1))])
            out.append(Lowered("texdepth", Dest(Register("r", _SCRATCH_A), "xyzw", ins.pos), (), 0, False, False,
                               ins.pos, ins.text))
    elif op in ("texm3x3tex", "texm3x3", "texm3x3spec", "texm3x3vspec"):
        _rows(b, ins, 3)
        _gather(b, m, 3)
        if op == "texm3x3":
            b.ins("one", m, "w", [])
        elif op == "texm3x3tex":
            b.texld(m, reg(m))
        else:
            if op == "texm3x3spec":
                eye = rename(ins.sources[1])
            else:
                # The eye vector is the w of the three rows' coordinate sets.
                for k, row in enumerate((m - 2, m - 1, m)):
                    b.texcrd(_SCRATCH_A, row, swizzle=isa.SEL_XYW)
                    b.ins("mov", _SCRATCH_B, "xyz"[k], [reg(_SCRATCH_A, swizzle=_SWIZZLES["z"])])
                eye = reg(_SCRATCH_B)
            b.ins("reflect", m, "xyz", [reg(m), eye])
            b.texld(m, reg(m))
    elif op in ("texdp3tex", "texdp3"):
        assert src is not None
        b.texcrd(m, m)
        if op == "texdp3":
            b.ins("dp3", m, "xyzw", [reg(m), src])
        else:
            b.ins("dp3", m, "x", [reg(m), src])
            b.ins("zero", m, "yz", [])
            b.texld(m, reg(m))
    else:
        raise ValueError(f"{op} is not a ps.1.1-1.3 texture instruction")
    return out


def lower_arithmetic(ins: Instruction) -> Instruction:
    """An arithmetic instruction with its registers renamed (the semantics are ps.1.4's)."""
    assert ins.dest is not None
    d = Dest(Register("r", _dest(ins), ins.dest.reg.pos), ins.dest.mask, ins.dest.pos, ins.dest.mask_pos)
    return Lowered(ins.opcode, d, tuple(rename(s) for s in ins.sources), ins.shift, ins.saturate, ins.coissue,
                   ins.pos, ins.text)


#: The ps.1.1-1.3 texture instructions :func:`lower_texture` rewrites.
TEXTURE_OPCODES = frozenset({
    "tex", "texcoord", "texkill", "texbem", "texbeml", "texreg2ar", "texreg2gb", "texreg2rgb", "texm3x2pad",
    "texm3x2tex", "texm3x2depth", "texm3x3pad", "texm3x3tex", "texm3x3spec", "texm3x3vspec", "texm3x3",
    "texdp3tex", "texdp3"})


def luminance_slots(instrs: Sequence[Instruction]) -> dict[int, dict[str, int]]:
    """Bump slots that hold texbeml luminance pairs: ``{slot: {pair: stage}}``."""
    out: dict[int, dict[str, int]] = {}
    for ins in instrs:
        if ins.opcode == "texbeml" and ins.dest is not None:
            slot, pair = LUMINANCE_SLOT[ins.dest.reg.index]
            out.setdefault(slot, {})[pair] = ins.dest.reg.index
    return out
