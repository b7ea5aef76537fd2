"""The ps.1.4 -> GL_ATI_fragment_shader translator (benchmarks/atifs.py), without a GL context.

The translator emits its calls as data, so these tests check the op mapping, the pass routing and
the slot-pairing fix-ups directly. One test compares the enum values it writes out with PyOpenGL's
and is skipped without PyOpenGL. The rendering itself is checked by benchmarks/bench_peers.py.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))

import atifs  # noqa: E402
from atifs import ATIFSError, Call, translate  # noqa: E402

A = atifs  # enum namespace
REG = [A.GL_REG_0_ATI + i for i in range(6)]
CON = [A.GL_CON_0_ATI + i for i in range(8)]
TEX = [A.GL_TEXTURE0_ARB + i for i in range(8)]


def arith(t: atifs.Translation) -> list[Call]:
    return [c for c in t.calls if "FragmentOp" in c.name]


def test_chapter_listing_translates_to_two_passes() -> None:
    t = translate((ROOT / "programs" / "diffuse_cube_mapping.psh").read_text())
    names = [c.name for c in t.calls]
    assert names[0] == "glBeginFragmentShaderATI" and names[-1] == "glEndFragmentShaderATI"
    assert t.passes == 2 and t.slots == (7, 2)
    assert t.stages == {0, 2, 3, 4} and t.texcoords == {0, 1, 2, 3, 4}
    assert Call("glSetFragmentShaderConstantATI", (CON[0], (1.0, 1.0, 1.0, 1.0))) in t.calls
    # Phase 1 routing: texld r0, t0 and texcrd r1.xyz, t4.
    assert Call("glSampleMapATI", (REG[0], TEX[0], A.GL_SWIZZLE_STR_ATI)) in t.calls
    assert Call("glPassTexCoordATI", (REG[1], TEX[4], A.GL_SWIZZLE_STR_ATI)) in t.calls
    # Dependent reads in pass 2 take the register as coordinate.
    assert Call("glSampleMapATI", (REG[2], REG[2], A.GL_SWIZZLE_STR_ATI)) in t.calls
    ops = arith(t)
    # dp3 r4.x, r4, r0_bx2: colour DOT3, red mask, _bx2 = BIAS|2X.
    assert ops[0] == Call("glColorFragmentOp2ATI", (A.GL_DOT3_ATI, REG[4], A.GL_RED_BIT_ATI, 0, REG[4], 0, 0,
                                                    REG[0], 0, A.GL_BIAS_BIT_ATI | A.GL_2X_BIT_ATI))
    # dp3_x2 r3.xyz: dstMod 2X, mask NONE (= rgb).
    assert ops[3].args[:4] == (A.GL_DOT3_ATI, REG[3], 0, A.GL_2X_BIT_ATI)
    # mad r2.xyz, -r1, r2, r3: NEGATE on the first argument.
    assert ops[6].args[4:7] == (REG[1], 0, A.GL_NEGATE_BIT_ATI)
    # mul r1.rgb, r3.a, r2: alpha replicate on a colour op.
    assert ops[7].args[4:7] == (REG[3], A.GL_ALPHA, 0)
    # The co-issued pair: colour MAD then alpha MOV of c0.a, in one slot.
    assert ops[-2].name == "glColorFragmentOp3ATI" and ops[-1] == Call(
        "glAlphaFragmentOp1ATI", (A.GL_MOV_ATI, REG[0], 0, CON[0], A.GL_ALPHA, 0))
    assert "DOT3" in t.listing() and "BIAS|2X" in t.listing()


@pytest.mark.parametrize(("line", "op", "order"), [
    ("add r0, r1, r2", A.GL_ADD_ATI, (1, 2)),
    ("sub r0, r1, r2", A.GL_SUB_ATI, (1, 2)),
    ("mul r0, r1, r2", A.GL_MUL_ATI, (1, 2)),
    ("mad r0, r1, r2, r3", A.GL_MAD_ATI, (1, 2, 3)),
    ("lrp r0, r1, r2, r3", A.GL_LERP_ATI, (1, 2, 3)),
    ("cnd r0, r1, r2, r3", A.GL_CND_ATI, (2, 3, 1)),  # a3 is the condition
    ("cmp r0, r1, r2, r3", A.GL_CND0_ATI, (2, 3, 1)),
    ("dp4 r0, r1, r2", A.GL_DOT4_ATI, (1, 2)),
])
def test_rgba_ops_issue_colour_and_alpha(line: str, op: int, order: tuple[int, ...]) -> None:
    text = "ps.1.4\ntexcrd r1.rgb, t1\ntexcrd r2.rgb, t2\ntexcrd r3.rgb, t3\nmov r1.a, r2.b\nmov r2.a, r3.b\n" \
           f"mov r3.a, r1.b\n{line}\n"
    ops = arith(translate(text))
    colour, alpha = ops[-2], ops[-1]
    assert colour.name.startswith("glColorFragmentOp") and alpha.name.startswith("glAlphaFragmentOp")
    assert colour.args[0] == alpha.args[0] == op
    assert colour.args[4::3] == tuple(REG[i] for i in order)
    assert alpha.args[3::3] == tuple(REG[i] for i in order)


@pytest.mark.parametrize(("suffix", "mod"), [
    ("_x2", A.GL_2X_BIT_ATI), ("_x4", A.GL_4X_BIT_ATI), ("_x8", A.GL_8X_BIT_ATI), ("_d2", A.GL_HALF_BIT_ATI),
    ("_d4", A.GL_QUARTER_BIT_ATI), ("_d8", A.GL_EIGHTH_BIT_ATI), ("_sat", A.GL_SATURATE_BIT_ATI),
    ("_x2_sat", A.GL_2X_BIT_ATI | A.GL_SATURATE_BIT_ATI),
])
def test_destination_modifiers(suffix: str, mod: int) -> None:
    ops = arith(translate(f"ps.1.4\ntexcrd r1.rgb, t1\nmov{suffix} r0.rgb, r1\n"))
    assert ops[0].args[3] == mod


@pytest.mark.parametrize(("src", "rep", "mod"), [
    ("r1", A.GL_NONE, 0), ("-r1", A.GL_NONE, A.GL_NEGATE_BIT_ATI), ("r1_bias", A.GL_NONE, A.GL_BIAS_BIT_ATI),
    ("-r1_bias", A.GL_NONE, A.GL_BIAS_BIT_ATI | A.GL_NEGATE_BIT_ATI),
    ("r1_bx2", A.GL_NONE, A.GL_BIAS_BIT_ATI | A.GL_2X_BIT_ATI),
    ("-r1_bx2", A.GL_NONE, A.GL_BIAS_BIT_ATI | A.GL_2X_BIT_ATI | A.GL_NEGATE_BIT_ATI),
    ("1-r1", A.GL_NONE, A.GL_COMP_BIT_ATI), ("r1_x2", A.GL_NONE, A.GL_2X_BIT_ATI),
    ("-r1_x2", A.GL_NONE, A.GL_2X_BIT_ATI | A.GL_NEGATE_BIT_ATI),
    ("r1.r", A.GL_RED, 0), ("r1.g", A.GL_GREEN, 0), ("r1.b", A.GL_BLUE, 0), ("r1.a", A.GL_ALPHA, 0),
])
def test_source_modifiers_and_replicates(src: str, rep: int, mod: int) -> None:
    ops = arith(translate(f"ps.1.4\ntexld r1, t1\nmov r0.rgb, {src}\n"))
    assert ops[0].args[4:7] == (REG[1], rep, mod)


def test_write_masks() -> None:
    ops = arith(translate("ps.1.4\ntexcrd r1.rgb, t1\nmov r0.rb, r1\nmov r0.g, r1\n"))
    assert ops[0].args[2] == A.GL_RED_BIT_ATI | A.GL_BLUE_BIT_ATI
    assert ops[1].args[2] == A.GL_GREEN_BIT_ATI


def test_texture_swizzles() -> None:
    t = translate("ps.1.4\ntexld r0, t0.xyw\ntexcrd r1.rgb, t1\ntexcrd r3.rg, t2_dw.xyw\nmov r3.b, r1\nphase\n"
                  "texld r2, r1_dz\nmul r0.rgb, r0, r2\n+mov r0.a, r2.a\n")
    assert Call("glSampleMapATI", (REG[0], TEX[0], A.GL_SWIZZLE_STQ_ATI)) in t.calls
    assert Call("glPassTexCoordATI", (REG[3], TEX[2], A.GL_SWIZZLE_STQ_DQ_ATI)) in t.calls
    assert Call("glSampleMapATI", (REG[2], REG[1], A.GL_SWIZZLE_STR_DR_ATI)) in t.calls


def test_colours_and_runtime_constants() -> None:
    t = translate("ps.1.4\nmad r0, v0, c1, v1.b\n", constants={"c1": (0.25, 0.5, 0.75, 1.0)})
    ops = arith(t)
    assert ops[0].args[4] == A.GL_PRIMARY_COLOR_ARB and ops[0].args[7] == CON[1]
    assert ops[0].args[10:12] == (A.GL_SECONDARY_INTERPOLATOR_ATI, A.GL_BLUE)
    assert t.global_constants == (Call("glSetFragmentShaderConstantATI", (CON[1], (0.25, 0.5, 0.75, 1.0))),)
    assert t.passes == 1


def test_phase1_registers_read_in_phase2_are_carried() -> None:
    t = translate("ps.1.4\ntexld r1, t0\ntexcrd r2.rgb, t1\nadd r3.rgb, r1, r2\nphase\nmov r0.rgb, r3\n"
                  "+mov r0.a, r3.b\n")
    carried = [c for c in t.calls if c.name == "glPassTexCoordATI" and c.args[1] == c.args[0]]
    assert [c.args[0] for c in carried] == [REG[3]]


def test_dependent_alpha_gets_its_own_slot() -> None:
    # mov r0.a, r0.b after a colour write of r0: joining the colour op's slot would read old r0.b
    # under the spec's parallel pairs; the translator closes the slot with a no-op alpha MOV.
    ops = arith(translate("ps.1.4\ntexcrd r1.rgb, t1\nmov r0.rgb, r1\nmov r0.a, r0.b\n"))
    assert [o.name for o in ops] == ["glColorFragmentOp1ATI", "glAlphaFragmentOp1ATI", "glAlphaFragmentOp1ATI"]
    assert ops[1].args[3] == REG[0] and ops[1].args[4] == A.GL_NONE  # MOV r0.a, r0.a
    assert ops[2].args[3:5] == (REG[0], A.GL_BLUE)


def test_independent_alpha_joins_the_slot() -> None:
    t = translate("ps.1.4\ntexcrd r1.rgb, t1\nmov r0.rgb, r1\nmov r0.a, r1.b\n")
    assert t.slots == (1,)


def test_dp3_rgba_on_its_own_register_copies_alpha() -> None:
    ops = arith(translate("ps.1.4\ntexcrd r1.rgb, t1\ntexcrd r0.rgb, t0\ndp3 r0, r0, r1\n"))
    assert ops[0].args[0] == A.GL_DOT3_ATI
    assert ops[-1].args[:5] == (A.GL_MOV_ATI, REG[0], 0, REG[0], A.GL_RED)


def test_empty_arithmetic_pass_gets_a_noop() -> None:
    t = translate("ps.1.4\ntexld r0, t0\n")
    assert arith(t) == [Call("glColorFragmentOp1ATI", (A.GL_MOV_ATI, REG[0], 0, 0, REG[0], 0, 0))]


@pytest.mark.parametrize("text", [
    "ps.1.4\ntexkill t0\nmov r0, c0\n",
    "ps.1.4\ndef c0, 1, 1, 1, 1\ntexld r1, t0\ntexld r0, t1\nbem r1.rg, r0, r1\nphase\ntexld r1, t0\nmov r0, r1\n",
    "ps.1.4\ntexcrd r1.rgb, t1\nmov r0.rgb, r1\n+dp3 r0.a, r1, r1\n",
    "ps.1.4\ndef c0, -0.5, 0, 0, 0\nmov r0, c0\n",
])
def test_untranslatable_programs_raise(text: str) -> None:
    with pytest.raises(ATIFSError):
        translate(text)


def test_enum_values_match_pyopengl() -> None:
    if importlib.util.find_spec("OpenGL") is None:
        pytest.skip("PyOpenGL not installed")
    try:
        from OpenGL.raw.GL.ATI import fragment_shader as ref
    except Exception as err:  # PyOpenGL without a loadable GL library
        pytest.skip(f"PyOpenGL cannot load: {err}")
    for name in dir(ref):
        if name.startswith("GL_") and hasattr(atifs, name):
            assert getattr(atifs, name) == int(getattr(ref, name)), name
