"""Running ps.1.1-1.3 listings: the lowering's semantics (ps14.lowering) and the same bits from the
reference, numpy and compiled engines on random valid ps.1.1-1.3 programs."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import ps14
from ps14.diagnostics import ShaderError
from ps14.program import plan
from ps14.validation import validate
from tests.ps1x_strategies import ps1x_programs as front_end_programs
from tests.strategies import ps1x_programs, random_textures
from tests.test_engines import random_inputs

PROFILES = ("r200", "swiftshader", "float32", "ideal")
THOROUGH = os.environ.get("PS14_HYPOTHESIS") == "thorough"
ROOT = Path(__file__).resolve().parents[1]


def _bump(p: ps14.Plan, seed: int) -> dict[int, tuple[float, ...]]:
    rng = np.random.default_rng(seed)
    return {s: tuple(rng.uniform(-1.5, 1.5, 6)) for s in (1, 2, 3)}


def _run(text: str, seed: int, profile: str, engine: str) -> ps14.Result:
    p = plan(text)
    inputs = random_inputs(seed, (4, 4), wide=seed % 2 == 1)
    rng = np.random.default_rng(seed)
    projected = {int(s): int(rng.choice([3, 4])) for s in range(4) if rng.random() < 0.3}
    return ps14.run(text, inputs, {"c0": tuple(rng.uniform(-1.2, 1.2, 4))},
                    random_textures(p, seed, linear=seed % 2 == 0), _bump(p, seed), profile=profile,
                    engine=engine, projected=projected)  # type: ignore[arg-type]


#: Both strategies: ps1x_strategies' (the front end's round trip) and strategies' (every texture
#: instruction, texkill, cnd, t# destinations).
PROGRAMS = st.one_of(ps1x_programs(), front_end_programs())


@given(PROGRAMS, st.integers(0, 2**16), st.sampled_from(PROFILES))
@settings(max_examples=40, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
def test_reference_and_numpy_agree_on_random_ps1x_programs(text: str, seed: int, profile: str) -> None:
    ref, fast = _run(text, seed, profile, "reference"), _run(text, seed, profile, "numpy")
    assert fast.same_bits(ref), text


@pytest.mark.parametrize("profile", PROFILES)
@given(PROGRAMS, st.integers(0, 2**16))
@settings(max_examples=500 if THOROUGH else 1, suppress_health_check=[HealthCheck.too_slow,
                                                                       HealthCheck.filter_too_much])
def test_compiled_agrees_on_random_ps1x_programs(profile: str, text: str, seed: int) -> None:
    # Each example compiles kernels (20-40 s each on two loaded cores): one per model by default,
    # so every model's compiled kernels meet a ps.1.1-1.3 program; 500 per model under thorough.
    pytest.importorskip("numba")
    ref, comp = _run(text, seed, profile, "reference"), _run(text, seed, profile, "compiled")
    assert comp.engine == "compiled" and comp.same_bits(ref), text


def test_the_strategy_knows_every_texture_instruction() -> None:
    # Every ps.1.1-1.3 texture instruction of the opcode table is one the strategy draws (the pads
    # come with their sequences, texkill after the others), in the versions that have it.
    from ps14 import isa
    from tests.strategies import PS1X_TEXTURE_OPS

    names = set(PS1X_TEXTURE_OPS) | {"texm3x2pad", "texm3x3pad", "texkill"}
    table = {n for n, i in isa.ALL_OPCODES.items() if i.kind == "tex" and 4 not in i.versions} | {"texkill"}
    assert table <= names, table - names
    for name, first in PS1X_TEXTURE_OPS.items():
        assert min(isa.ALL_OPCODES[name].versions) == first, name


# -- semantics -------------------------------------------------------------------------------------

def test_results_name_the_listing_registers() -> None:
    got = ps14.run_pixel("ps.1.1\ntexcoord t0\ntexcoord t2\nmov r1, t2\nmov r0, t0\n", profile="ideal",
                         t0=(0.25, -3.0, 2.0, 0.5), t2=(0.5, 0.5, 0.5, 7.0))
    assert set(got.registers) == {"r0", "r1", "t0", "t1", "t2", "t3"}
    # texcoord: u, v, w clamped to [0, 1], alpha 1 (Microsoft Learn, texcoord: "UVW1").
    assert got.registers["t0"] == (0.25, 0.0, 1.0, 1.0) == got.registers["r0"]
    assert got.registers["r1"] == (0.5, 0.5, 0.5, 1.0)


def test_initial_registers_use_the_listing_names() -> None:
    got = ps14.run_pixel("ps.1.1\nmov r0, v0\n", profile="ideal", v0=(1, 1, 1, 1), r1=(0.5, 0.5, 0.5, 0.5))
    assert got.registers["r1"] == (0.5,) * 4
    with pytest.raises(ShaderError, match="only temporaries r0, r1"):
        ps14.run("ps.1.1\nmov r0, v0\n", {"v0": (1, 1, 1, 1)}, initial={"r4": (1, 1, 1, 1)})


def _gradient() -> ps14.Texture:
    # texel (x, y) of a 16x16 map holds (16 x, 16 y, 0, 255): a point sample names its coordinates.
    y, x = np.mgrid[0:16, 0:16]
    return ps14.texture_2d(np.stack([x * 16, y * 16, np.zeros_like(x), np.full_like(x, 255)], -1).astype(np.uint8),
                           filter="point", address="clamp")


def _uv(rgba8: tuple[int, ...]) -> tuple[float, float]:
    return (rgba8[0] / 16 + 0.5) / 16, (rgba8[1] / 16 + 0.5) / 16


def test_texreg2ar_and_gb_sample_at_register_channels() -> None:
    src = np.array([[[40, 200, 120, 250]]], dtype=np.uint8)  # r, g, b, a
    tex = {0: ps14.texture_2d(src, filter="point"), 1: _gradient(), 2: _gradient()}
    for engine in ("reference", "numpy"):
        got = ps14.run_pixel("ps.1.1\ntex t0\ntexreg2ar t1, t0\ntexreg2gb t2, t0\nmov r0, t1\nmov r1, t2\n",
                             profile="ideal", engine=engine, textures=tex, t0=(0.5, 0.5))  # type: ignore[arg-type]
        ar = got.registers["t1"]
        gb = got.registers["t2"]
        assert (int(ar[0] * 255 + 0.5) // 16, int(ar[1] * 255 + 0.5) // 16) == (250 * 16 // 255, 40 * 16 // 255)
        assert (int(gb[0] * 255 + 0.5) // 16, int(gb[1] * 255 + 0.5) // 16) == (200 * 16 // 255, 120 * 16 // 255)


def test_texm3x3_texdp3_and_texm3x2depth_values() -> None:
    normal = np.array([[[255, 128, 0, 255]]], dtype=np.uint8)
    n = np.array([255, 128, 0]) / 255
    rows = {"t1": (0.5, 0.25, -1.0, 0.3), "t2": (0.0, 1.0, 0.5, 0.6), "t3": (2.0, 0.0, 0.0, 0.9)}
    tex = {0: ps14.texture_2d(normal, filter="point")}
    got = ps14.run_pixel("ps.1.2\ntex t0\ntexm3x3pad t1, t0\ntexm3x3pad t2, t0\ntexm3x3 t3, t0\nmov r0, t3\n",
                         profile="ideal", textures=tex, t0=(0.5, 0.5), **rows)
    want = [float(np.dot(rows[f"t{i}"][:3], n)) for i in (1, 2, 3)] + [1.0]
    assert np.allclose(got.registers["t3"], want, rtol=0, atol=1e-12)
    got = ps14.run_pixel("ps.1.2\ntex t0\ntexdp3 t1, t0\nmov r0, t1\n", profile="ideal", textures=tex,
                         t0=(0.5, 0.5), t1=rows["t1"])
    assert np.allclose(got.registers["t1"], [np.dot(rows["t1"][:3], n)] * 4, rtol=0, atol=1e-12)
    got = ps14.run_pixel("ps.1.3\ntex t0\ntexm3x2pad t1, t0\ntexm3x2depth t2, t0\nmov r0, t0\n", profile="ideal",
                         textures=tex, t0=(0.5, 0.5), t1=(0.125, 0.25, 0.0, 0.0), t2=rows["t2"])
    z, w = np.dot((0.125, 0.25, 0.0), n), np.dot(rows["t2"][:3], n)
    assert got.depth == pytest.approx(z / w, abs=1e-12)


def test_texm3x3spec_reflects_the_eye_vector() -> None:
    # N = (0, 0, 1) from an identity matrix, E = (1, 0, 1): R = 2 N (N.E) / (N.N) - E = (-1, 0, 1),
    # which selects the +Z face near its -X edge... read through a cube whose faces are flat colours.
    faces = np.zeros((6, 2, 2, 4), np.uint8)
    for f in range(6):
        faces[f] = (40 * f, 0, 0, 255)
    tex = {0: ps14.texture_2d(np.array([[[128, 128, 255, 255]]], np.uint8), filter="point"),
           3: ps14.texture_cube(faces, filter="point")}
    text = ("ps.1.1\ndef c0, 1, 0, -0.25, 0\ntex t0\ntexm3x3pad t1, t0_bx2\ntexm3x3pad t2, t0_bx2\n"
            "texm3x3spec t3, t0_bx2, c0\nmov r0, t3\n")
    rows = {"t1": (1, 0, 0, 0), "t2": (0, 1, 0, 0), "t3": (0, 0, 1, 0)}
    for profile in ("ideal", "r200"):
        got = ps14.run_pixel(text, profile=profile, textures=tex, t0=(0.5, 0.5), **rows)
        # N = (1/255, 1/255, 1) (bx2 of 128, 128, 255), E = (1, 0, -0.25): R.x = 2 N.x k - 1 < 0 and
        # R.z = 2 k + 0.25 with k = N.E / N.N, about -0.25: |R.x| ~ 1 > |R.z|: the -X face (1).
        assert got.rgba8[0] == 40, (profile, got.rgba8)


def test_texbeml_scales_by_the_luminance() -> None:
    bump = ps14.texture_2d(np.array([[[0, 0, 128]]], dtype=np.int16), format="X8L8V8U8", filter="point")
    white = ps14.texture_2d(np.full((2, 2, 4), 255, np.uint8), filter="point")
    text = "ps.1.1\ntex t0\ntexbeml t1, t0\nmov r0, t1\n"
    for scale, offset in ((1.0, 0.0), (0.5, 0.25), (0.0, 0.0)):
        got = ps14.run_pixel(text, profile="ideal", textures={0: bump, 1: white}, t0=(0.5, 0.5), t1=(0.5, 0.5),
                             bump={1: (0, 0, 0, 0, scale, offset)})
        assert got.registers["t1"] == pytest.approx((128 / 255 * scale + offset,) * 4, abs=1e-12)
    # D3D's default luminance scale and offset are 0: black.
    got = ps14.run_pixel(text, profile="ideal", textures={0: bump, 1: white}, t0=(0.5, 0.5), t1=(0.5, 0.5),
                         bump={1: (0, 0, 0, 0)})
    assert got.registers["t1"] == (0.0,) * 4


def test_lowering_opcodes_are_not_a_language() -> None:
    for text in ("ps.1.4\none r0\n", "ps.1.1\nreflect r0, v0, v1\n", "ps.1.4\nlum r0, v0\n"):
        assert validate(text), text


# -- the tool ---------------------------------------------------------------------------------------

def test_cli_trace_of_a_ps11_listing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from ps14.cli import main
    from ps14.textures.io import write_image

    src = tmp_path / "bem.psh"
    src.write_text("ps.1.1\ntex t0\ntexbeml t1, t0\nmov r0, t1\n")
    png = tmp_path / "t.png"
    write_image(png, np.random.default_rng(0).integers(0, 256, (4, 4, 4)).astype(np.uint8))
    assert main(["trace", str(src), "--t0", "0.5,0.5,0,1", "--t1", "0.25,0.5,0,1", "--tex", f"0={png}",
                 "--tex", f"1={png}", "--bump", "1=0.5,0,0,0.5,0.5,0.25"]) == 0
    out = capsys.readouterr().out
    assert "machine r1 = t1, r2 = t2, r3 = t3, r4 = t0, r5 = r1" in out
    assert "bem r1.xy, r1, r4" in out and "lum r5.x, r4.z" in out
    html = tmp_path / "t.html"
    assert main(["trace", str(ROOT / "programs" / "ps11_texm3x3spec.psh"), "--scene", "sphere", "--size", "8x6",
                 "--html", str(html)]) == 0
    assert html.stat().st_size > 1000
    capsys.readouterr()
    assert main(["run", str(src), "--size", "8x6", "-o", str(tmp_path / "x.png"), "--projected", "1=2"]) != 0
    assert "--projected 1=2: give the stage's coordinate count" in capsys.readouterr().err
    assert not (tmp_path / "x.png").exists()


def test_cli_run_projected_and_luminance(tmp_path: Path) -> None:
    from ps14.cli import main
    from ps14.textures.io import read_image

    src = ROOT / "programs" / "ps11_texbeml_luminance.psh"
    outs = []
    for extra in ([], ["--bump", "1=0,0,0,0,1,0"], ["--bump", "1=0,0,0,0,1,0", "--projected", "1=4"]):
        out = tmp_path / f"{len(outs)}.png"
        assert main(["run", str(src), "--size", "16x12", "-o", str(out), "--engine", "numpy", *extra]) == 0
        outs.append(read_image(out).pixels)
    # D3D's default luminance scale 0 leaves only v0; scale 1 adds the light map; a projected
    # stage 1 (w = 0 on the scene: the divide's 1.0 rule) moves the lookup.
    assert not np.array_equal(outs[0], outs[1]) and not np.array_equal(outs[1], outs[2])


def test_cli_projected_last_and_its_divisor_hint(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``--projected STAGE=last`` takes the scene's fourth coordinate (w), as ``4`` does; the hint
    about a divisor the scene holds at 0 names the component the lowered ``tex`` divides by (w for
    COUNT4, z for COUNT3), not its selector's third."""
    from ps14.cli import main
    from ps14.textures.io import read_image, write_image

    src = ROOT / "programs" / "ps11_texbeml_luminance.psh"
    outs = {}
    for value in ("4", "last", "3"):
        out = tmp_path / f"{value}.png"
        assert main(["run", str(src), "--size", "16x12", "-o", str(out), "--engine", "numpy", "--bump",
                     "1=0,0,0,0,1,0", "--projected", f"1={value}"]) == 0
        outs[value] = (read_image(out).pixels, capsys.readouterr().err)
    assert np.array_equal(outs["4"][0], outs["last"][0]) and outs["4"][1] == outs["last"][1]
    # The scene's t1 has w = 0 and z != 0 (ps14 run --help's register table).
    assert "divides by t1.w" in outs["4"][1] and "t1.z" not in outs["4"][1]
    assert "t1.w" not in outs["3"][1]
    text = tmp_path / "p.psh"
    text.write_text("ps.1.1\ntex t0\nmov r0, t0\n")
    png = tmp_path / "t.png"
    write_image(png, np.zeros((4, 4, 4), np.uint8))
    assert main(["trace", str(text), "--t0", "0.5,0.5", "--tex", f"0={png}", "--projected", "0=last"]) == 2
    assert "--projected 0=last: t0 has 2 component(s)" in capsys.readouterr().err
    assert main(["trace", str(text), "--t0", "0.5,0.5,2", "--tex", f"0={png}", "--projected", "0=last"]) == 0
    assert "t0_dz" in capsys.readouterr().out


def test_texcoord_alpha_is_an_option() -> None:
    from ps14.options import LanguageOptions
    from ps14.shader import assemble

    text = "ps.1.1\ntexcoord t0\nmov r0, t0\n"
    wine = assemble(text, options=LanguageOptions(texcoord_alpha="clamp"))
    for engine in ("reference", "numpy"):
        assert ps14.run_pixel(text, profile="ideal", engine=engine, t0=(0.5, 0.5, 0.5, 0.25)).registers["t0"][3] == 1.0
        got = ps14.run_pixel(wine, profile="ideal", engine=engine, t0=(0.5, 0.5, 0.5, 0.25))  # type: ignore[arg-type]
        assert got.registers["t0"] == (0.5, 0.5, 0.5, 0.25)
        got = ps14.run_pixel(wine, profile="ideal", engine=engine, t0=(0.5, 0.5, 0.5, 7.0))  # type: ignore[arg-type]
        assert got.registers["t0"][3] == 1.0


def test_a_plan_and_its_listing_agree_on_a_projection_the_inputs_cannot_carry() -> None:
    """COUNT3 over a two-component t0 reads unprojected (docs/reference.md): with the listing that
    is what runs; a plan made to divide by z is a different program, so projected= refuses it
    rather than divide by a z the input never gave."""
    src = "ps.1.1\ntex t0\nmov r0, t0\n"
    tex = {0: ps14.texture_2d(np.random.default_rng(1).integers(0, 256, (4, 4, 4), dtype=np.uint8))}
    t0 = [[0.3, 0.6]]
    unprojected = ps14.run(src, {"t0": t0}, textures=tex)
    assert ps14.run(src, {"t0": t0}, textures=tex, projected={0: 3}).same_bits(unprojected)
    with pytest.raises(ShaderError, match="projected= changes the program"):
        ps14.run(plan(src, ((0, 3),)), {"t0": t0}, textures=tex, projected={0: 3})
    assert ps14.run(plan(src), {"t0": t0}, textures=tex, projected={0: 3}).same_bits(unprojected)
