"""The teaching trace: values, codes, error against ideal, each step's own error, texture reads,
registers as written, a 100-column layout, and register traces that bind textures on the CLI."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import ps14
from ps14.diagnostics import PS14Error
from ps14.html_trace import png_bytes
from ps14.program import plan
from ps14.tracing import WIDTH, Row, trace

ROOT = Path(__file__).resolve().parents[1]
CHAPTER = ROOT / "programs" / "diffuse_cube_mapping.psh"
HALF = (0.5, 0.5, 0.5, 0.5)


def _row(tr: ps14.Trace, model: str, line: int) -> Row:
    return next(r for r in tr.rows if r.model == model and r.line == line and r.kind == "instruction")


def test_half_times_half_in_r200_is_explained_by_the_constants() -> None:
    tr = trace("ps.1.4\nmul r0.rgb, c0, c1\nmov r0.a, c1", ("r200", "ideal"), c0=HALF, c1=HALF)
    row = _row(tr, "r200", 2)
    assert row.register == "r0.rgb" and row.components == "xyz"
    assert row.value == (0.251953125,) * 3 and row.codes == (1032,) * 3 and row.code_scale == 4096
    assert row.error == pytest.approx((0.251953125 - 0.25) * 255)
    # The product itself rounds (2056^2 / 4096 = 1032.02 -> 1032): almost nothing of the error is its own.
    assert row.own == pytest.approx((1032 / 4096 - (2056 / 4096) ** 2) * 255)
    consts = [r for r in tr.rows if r.kind == "input" and r.model == "r200"]
    assert [r.register for r in consts] == ["c0", "c1"]
    assert consts[0].codes == (2056,) * 4 and consts[0].own == pytest.approx((2056 / 4096 - 0.5) * 255)
    ideal = _row(tr, "ideal", 2)
    assert ideal.error == 0 and ideal.own == 0 and ideal.codes is None


def test_own_error_shows_a_clamp_that_the_sum_before_it_did_not_have() -> None:
    tr = trace("ps.1.4\nadd_x4 r0, c0, c0", ("r200", "float32"), c0=(1.0, 0.5, 0.0, 1.0))
    r200 = _row(tr, "r200", 2)
    # 8 is clamped to 8 - 1/4096 in s3.12 (float32 clamps to 8 exactly, ideal does not clamp).
    assert r200.value[0] == 32767 / 4096
    assert r200.own == pytest.approx((32767 / 4096 - 8.0) * 255)
    f32 = _row(tr, "float32", 2)
    assert f32.value[0] == 8.0 and f32.own == pytest.approx(0.0) and f32.error == pytest.approx(0.0)


def test_swiftshader_constant_one_is_4095_and_the_error_starts_at_the_input() -> None:
    tr = trace("ps.1.4\nmov r0, c0", ("swiftshader",), c0=(1, 1, 1, 1))
    inp = next(r for r in tr.rows if r.kind == "input")
    assert inp.codes == (4095,) * 4 and inp.own == pytest.approx(-255 / 4096)
    mov = _row(tr, "swiftshader", 2)
    assert mov.own == 0 and mov.error == pytest.approx(-255 / 4096)


def test_texld_rows_show_taps_weights_and_texels() -> None:
    rng = np.random.default_rng(3)
    pixels = rng.integers(0, 256, (4, 8, 4), dtype=np.uint8)
    tex = ps14.texture_2d(pixels, filter="linear")
    tr = trace("ps.1.4\ntexld r1, t0\nmov r0, r1", ("r200", "ideal"), textures={1: tex}, t0=(0.33, 0.4, 0, 1))
    for model in ("r200", "ideal"):
        row = _row(tr, model, 2)
        read = row.texture
        assert read is not None and read.filter == "linear" and read.face is None and len(read.taps) == 4
        assert sum(t.weight for t in read.taps) == pytest.approx(1.0)
        # Texel-space 0.33 * 8 - 0.5 = 2.14 and 0.4 * 4 - 0.5 = 1.1: taps (2, 1), (3, 1), (2, 2), (3, 2).
        assert [t.address for t in read.taps] == [(2, 1), (3, 1), (2, 2), (3, 2)]
        assert [t.texel for t in read.taps] == [tuple(int(v) for v in pixels[j, i]) for i, j in
                                                [(2, 1), (3, 1), (2, 2), (3, 2)]]
        # The weights reproduce the value (float filter in ideal; 8-bit weights in r200 within a code).
        est = sum(t.weight * np.array(t.texel, dtype=float) for t in read.taps) / 255
        assert np.allclose(est, row.value, atol=1 / 4096 + 1e-12)
    assert _row(tr, "r200", 2).texture.weight_unit == "1/256"  # type: ignore[union-attr]


def test_cube_read_names_the_face() -> None:
    faces = np.zeros((6, 2, 2, 4), dtype=np.uint8)
    faces[4] = 200  # +Z
    tr = trace("ps.1.4\ntexld r0, t0", ("r200",), textures={0: ps14.texture_cube(faces)}, t0=(0.1, 0.2, 0.9, 1))
    read = _row(tr, "r200", 2).texture
    assert read is not None and read.face == "+Z" and read.face_coord is not None


def test_empty_profiles_is_a_clear_error() -> None:
    with pytest.raises(PS14Error, match="at least one number model"):
        ps14.trace("ps.1.4\nmov r0, v0", profiles=(), v0=HALF)


def test_chapter_trace_fits_100_columns_and_wide_keeps_one_line_per_model() -> None:
    from ps14.cli.bindings import bind_textures
    from ps14.scenes import ChapterScene, scene_inputs

    listing = CHAPTER.read_text()
    scene = ChapterScene("sphere", 16, 16)
    p = plan(listing)
    tr = trace(p, ("r200", "swiftshader", "float32"), textures=bind_textures(listing, p.stages, scene),
               inputs=dict(scene_inputs(scene)), pixel=(8, 6))
    narrow = tr.table().splitlines()
    assert max(len(x) for x in narrow) <= WIDTH
    assert any(x.strip() == "24 mul r3.xyz, r4, r3" for x in narrow)
    wide = tr.table(wide=True).splitlines()
    assert any(x.startswith("  24 mul r3.xyz, r4, r3") and "r200" in x for x in wide)
    assert "<table>" in tr._repr_html_() and "r1.rgb" in tr._repr_html_()
    # Registers as written: the listing writes r1.rgb, not r1.xyz.
    assert any(r.register == "r1.rgb" for r in tr.rows)


# -- the CLI ----------------------------------------------------------------------------------------

TOON = """ps.1.4
texcrd r0.rgb, t0
texld r1, t1
dp3_sat r2.r, r0_bx2, c0
mul r0.rgb, r1, v0
mad r0.rgb, r0, c1, r2.r
+mov r0.a, v0
"""
REGS = ["--t0", "0.7,0.6,0.9,1", "--t1", "0.33,0.4,0,1", "--v0", "0.8,0.5,0.3,1", "--c0", "0.6,0.6,0.5,0",
        "--c1", "0.5,0.5,0.5,1"]


@pytest.fixture()
def toon(tmp_path: Path) -> tuple[Path, Path]:
    prog = tmp_path / "toon.psh"
    prog.write_text(TOON)
    img = np.zeros((4, 8, 4), np.uint8)
    img[..., 0] = np.arange(8) * 32
    img[..., 3] = 255
    ramp = tmp_path / "ramp.png"
    ramp.write_bytes(png_bytes(img))
    return prog, ramp


def test_cli_register_trace_binds_a_texture(toon: tuple[Path, Path], capsys: pytest.CaptureFixture[str]) -> None:
    from ps14.cli import main

    prog, ramp = toon
    assert main(["trace", str(prog), *REGS, "--tex", f"1={ramp}", "--profiles", "r200"]) == 0
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert max(len(x) for x in lines) <= WIDTH
    # One line per instruction with its value, codes, err and own.
    mul = next(x for x in lines if x.lstrip().startswith("5 mul r0.rgb, r1, v0"))
    assert "[" in mul and mul.count("+") + mul.count("-") >= 5
    assert "level 0 texel (2, 1)" in out


def test_cli_register_trace_names_the_missing_binding(toon: tuple[Path, Path],
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    from ps14.cli import main

    prog, _ = toon
    assert main(["trace", str(prog), *REGS]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "stage 1" in err and "--tex 1=" in err
    assert "textures=" not in err and "R000" not in err


@pytest.mark.parametrize("profile", ["r200", "swiftshader", "float32", "ideal"])
@pytest.mark.parametrize("kind", ["2d", "cube"])
def test_a_probed_sample_gives_the_same_bits_and_its_taps_rebuild_the_value(profile: str, kind: str) -> None:
    from ps14.textures.sampler import SampleProbe, sample

    rng = np.random.default_rng(7)
    if kind == "2d":
        tex = ps14.texture_2d(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8), filter="linear")
        coords = rng.uniform(-0.5, 1.5, (4, 4, 3))
    else:
        tex = ps14.texture_cube(rng.integers(0, 256, (6, 4, 4, 4), dtype=np.uint8), filter="linear")
        coords = rng.normal(size=(4, 4, 3))
    model = ps14.get_model(profile)
    plain = sample(tex, coords, model)
    probe = SampleProbe()
    probed = sample(tex, coords, model, probe=probe)
    assert np.array_equal(plain, probed)
    values = model.to_float(probed.reshape(-1, 4))
    table = tex.levels[0].reshape(-1, 4).astype(float) / 255
    for k in range(16):
        sets = probe.taps_of(k)
        assert len(sets) == 1
        ts, j = sets[0]
        est = np.zeros(4)
        for t, idx in enumerate(ts.index):
            w = 1.0
            for a, (w0, w1) in enumerate(ts.weights):
                w *= float((w1 if (t >> a) & 1 else w0)[j])
            est += w * table[int(idx[j])]
        # Exact for ideal; within the weights' resolution and one code for the fixed models.
        assert np.allclose(est, values[k], atol=2e-6 if profile == "ideal" else 3 / 256), (k, est, values[k])


def test_cli_register_trace_refuses_a_texture_for_a_stage_not_sampled(toon: tuple[Path, Path],
                                                                      capsys: pytest.CaptureFixture[str]) -> None:
    from ps14.cli import main

    prog, ramp = toon
    assert main(["trace", str(prog), *REGS, "--tex", f"1={ramp}", "--tex", f"3={ramp}"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "--tex 3" in err and "stages 1" in err


def test_cli_register_trace_with_a_sampler_setting(toon: tuple[Path, Path], capsys: pytest.CaptureFixture[str]) -> None:
    from ps14.cli import main

    prog, ramp = toon
    assert main(["trace", str(prog), *REGS, "--tex", f"1={ramp}", "--sampler", "1=filter:point",
                 "--profiles", "r200"]) == 0
    out = capsys.readouterr().out
    assert "point" in out and "weight 1.00000" in out
