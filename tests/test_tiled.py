"""Frames built, run and written band by band (ps14.render.render_to_files): the same bits as the
whole frame, bounded memory, and every user-given size checked before anything is allocated."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from ps14.data import chapter_listing
from ps14.program import plan
from ps14.render import bands, outputs_of, render, render_to_files, write_outputs
from ps14.scenes import ChapterScene, scene_inputs
from ps14.shader import load_shader
from ps14.textures.io import read_image
from ps14.textures.texture import texture_2d
from tests.clitools import assert_bad

ROOT = Path(__file__).resolve().parents[1]


@given(st.integers(1, 70), st.integers(1, 70), st.integers(1, 300))
def test_bands_cover_the_frame_and_keep_quads(width: int, height: int, band_pixels: int) -> None:
    out = bands(width, height, band_pixels)
    assert out[0][0] == 0 and out[-1][1] == height
    assert all(a[1] == b[0] for a, b in zip(out, out[1:], strict=False))
    quads = width % 2 == 0 and height % 2 == 0
    for y0, y1 in out:
        assert y1 > y0
        # A band has 2x2 quads (ps14.run: even sides) exactly when the whole frame has them.
        assert (width % 2 == 0 and (y1 - y0) % 2 == 0) == quads or len(out) == 1


def _mipped() -> dict[int, object]:
    rng = np.random.default_rng(3)
    return {s: texture_2d(rng.integers(0, 256, (32, 32, 4), dtype=np.uint8), filter="linear", mips=True,
                          mip_filter="linear")
            for s in range(6)}


@pytest.mark.parametrize(("program", "kind", "size"), [
    ("diffuse_cube_mapping.psh", "sphere", (40, 34)),
    ("depth_sprite.psh", "quad", (33, 21)),
    ("alpha_test_cutout.psh", "torus", (30, 17)),
    ("dot3_bump_lighting.psh", "sphere", (24, 18)),
])
def test_banded_files_are_the_whole_frames_bits(tmp_path: Path, program: str, kind: str,
                                                size: tuple[int, int]) -> None:
    shader = load_shader(str(ROOT / "programs" / program))
    p = plan(shader)
    scene = ChapterScene(kind, *size)
    from ps14.cli.bindings import bind_textures

    tex = bind_textures(shader.program.source, p.stages, scene, {}, {}, {})
    if program == "dot3_bump_lighting.psh":  # mip chains: the quad LOD must not change by band
        tex = {s: t for s, t in _mipped().items() if s in p.stages}
    whole = outputs_of(p, str(tmp_path / "whole.png"), str(tmp_path / "whole.exr"))
    banded = outputs_of(p, str(tmp_path / "band.png"), str(tmp_path / "band.exr"))
    frame = render(p, scene, "r200", "numpy", textures=tex, inputs=scene_inputs(scene))
    write_outputs(frame, whole)
    done = render_to_files(p, scene, banded, "r200", "numpy", textures=tex, band_pixels=size[0] * 3)
    assert done.killed == int(frame.result.killed.sum())
    assert [k for k, _ in done.written] == [k for k, _ in write_outputs(frame, whole)]
    for kind_ in whole:
        a, b = read_image(whole[kind_]).pixels, read_image(banded[kind_]).pixels
        assert a.tobytes() == b.tobytes(), kind_


def test_auto_is_decided_for_the_whole_frame(tmp_path: Path) -> None:
    scene = ChapterScene("sphere", 8, 8)
    done = render_to_files(chapter_listing()[0], scene, {"rgba8": str(tmp_path / "a.png")}, engine="auto",
                           band_pixels=16)
    assert done.engine in ("numpy", "compiled")


@pytest.mark.parametrize(("argv", "needle"), [
    (["run", "programs/lrp_blend.psh", "--size", ""], "--size: the value is empty"),
    (["run", "programs/lrp_blend.psh", "--size", "99999999999999999999x2"], "1 to 8192"),
    (["run", "programs/lrp_blend.psh", "--size", "1" + "0" * 5000 + "x2"], "1 to 8192"),
    (["run", "programs/lrp_blend.psh", "--size", "8193x1"], "1 to 8192"),
    (["trace", "programs/lrp_blend.psh", "--size", "8192x8192", "--pixel", "0,0"], "limit"),
    (["trace", "programs/lrp_blend.psh", "--size", "8192x8192", "--html", "x.html"], "at most"),
    (["demo", "--size", "8192x8192"], "limit"),
    (["cubemap", "diffuse", "--light", "directional:0,-1,1", "-o", "o.png", "--size", "100000"], "2048"),
    (["cubemap", "diffuse", "--light", "directional:0,-1,1", "-o", "o.png", "--size", "99999999999999999999"],
     "2048"),
    (["cubemap", "diffuse", "--probe", "ps14/data/courtyard.exr", "-o", "o.png", "--input-size", "100000"], "2048"),
    (["texture", "convert", "ps14/data/courtyard.exr", "o.dds", "--cube", "--size", "100000"], "2048"),
    (["asm", "programs/lrp_blend.psh", "-o", ""], "-o/--output: the value is empty"),
])
def test_sizes_and_empty_values_are_refused_before_any_work(capsys: pytest.CaptureFixture[str],
                                                            monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                                                            argv: list[str], needle: str) -> None:
    monkeypatch.chdir(ROOT)
    argv = [a if a not in ("x.html", "o.png", "o.dds") else str(tmp_path / a) for a in argv]
    if argv[0] == "demo":
        argv += ["-o", str(tmp_path / "demo")]
    assert_bad(capsys, argv, needle)
    assert list(tmp_path.iterdir()) == []


def test_declared_image_size_is_checked_before_reading(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The size a file's header declares is checked against the budget before the pixels are read
    (OpenImageIO has its own, looser limits: a header alone must not decide an allocation)."""
    import ps14.limits
    from ps14.diagnostics import InputError
    from ps14.textures.io import write_image

    path = tmp_path / "big.png"
    write_image(path, np.zeros((64, 48, 4), np.uint8))
    monkeypatch.setattr(ps14.limits, "MEMORY_BUDGET", 48 * 64 * 4 - 1)
    with pytest.raises(InputError, match=r"big\.png: a 48x64 image with 4 channels needs .* limit"):
        read_image(path)


def test_deeply_nested_light_file(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    for name, text in (("deep.json", "[" * 100000), ("deep.toml", "a = " + "[" * 100000)):
        (tmp_path / name).write_text(text)
        assert_bad(capsys, ["cubemap", "diffuse", "--lights", tmp_path / name, "-o", tmp_path / "o.png"],
                   "nested too deeply", output=tmp_path / "o.png")
