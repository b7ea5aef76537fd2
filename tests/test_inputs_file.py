"""Inputs files read band by band (ps14.scenes.inputs_file.open_inputs, ps14.render.inputs_to_files,
``ps14 run --inputs``): the same bits as the whole-file path in any band size, for images and
batches, NPZ (stored, compressed, Fortran order) and EXR (scanline and tiled); every name, shape
and size checked against the limits before anything is allocated, with one clear line naming the
file and the limit.
"""

from __future__ import annotations

import tracemalloc
import zipfile
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
import pytest

from ps14.cli import main
from ps14.diagnostics import InputError
from ps14.limits import MAX_BATCH, MAX_FRAME_SIDE
from ps14.program import plan
from ps14.render import inputs_to_files, outputs_of, render_inputs, write_outputs
from ps14.scenes.inputs_file import load_inputs, open_inputs
from ps14.shader import assemble
from ps14.textures.texture import texture_2d
from tests.clitools import assert_bad

ROOT = Path(__file__).resolve().parents[1]


def _registers(shape: tuple[int, ...], seed: int = 0) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {"t0": rng.uniform(-0.2, 1.2, shape + (3,)), "t1": rng.uniform(0.0, 1.0, shape + (2,)),
            "v0": rng.uniform(0.0, 1.0, shape + (4,))}


def _textures() -> dict[int, object]:
    rng = np.random.default_rng(7)
    return {k: texture_2d(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8), filter="linear", address="wrap")
            for k in (0, 1)}


def _whole_and_banded(tmp_path: Path, program: str, source: Path, band_pixels: int) -> None:
    """The files of the whole-file path and of the banded one, byte for byte."""
    p = plan(assemble((ROOT / "programs" / program).read_text(), program))
    tex = _textures()
    whole = outputs_of(p, str(tmp_path / "whole" / "a.png"), str(tmp_path / "whole" / "a.exr"))
    banded = outputs_of(p, str(tmp_path / "banded" / "a.png"), str(tmp_path / "banded" / "a.exr"))
    write_outputs(render_inputs(p, None, "r200", "numpy", textures=tex,  # type: ignore[arg-type]
                                inputs=load_inputs(source)), whole)
    with open_inputs(source) as f:
        inputs_to_files(p, f, banded, "r200", "numpy", textures=tex, band_pixels=band_pixels)
    assert sorted(whole) == sorted(banded)
    for kind in whole:
        assert Path(whole[kind]).read_bytes() == Path(banded[kind]).read_bytes(), kind


@pytest.mark.parametrize("shape", [(6, 8), (7, 8), (5, 7), (37,)], ids=["even", "odd-height", "odd", "batch"])
@pytest.mark.parametrize("program", ["alpha_test_cutout.psh", "depth_sprite.psh"])
def test_banded_files_are_the_whole_files(tmp_path: Path, shape: tuple[int, ...], program: str) -> None:
    source = tmp_path / "in.npz"
    np.savez_compressed(source, **_registers(shape))  # type: ignore[arg-type]
    _whole_and_banded(tmp_path, program, source, band_pixels=16)


def test_fortran_order_and_stored_npz(tmp_path: Path) -> None:
    regs = _registers((6, 8))
    regs["t1"] = np.asfortranarray(regs["t1"])
    source = tmp_path / "in.npz"
    np.savez(source, **regs)  # type: ignore[arg-type]
    with zipfile.ZipFile(source) as z:
        assert {i.compress_type for i in z.infolist()} == {zipfile.ZIP_STORED}
    _whole_and_banded(tmp_path, "alpha_test_cutout.psh", source, band_pixels=8)


@pytest.mark.parametrize("tiled", [False, True])
def test_exr_in_bands(tmp_path: Path, tiled: bool) -> None:
    regs = _registers((20, 8))
    channels = [(r, c) for r in regs for c in range(regs[r].shape[-1])]
    data = np.stack([regs[r][..., c] for r, c in channels], axis=-1).astype(np.float32)
    spec = oiio.ImageSpec(8, 20, len(channels), oiio.FLOAT)
    spec.channelnames = tuple(f"{r}.{'xyzw'[c]}" for r, c in channels)
    spec.alpha_channel = -1
    if tiled:
        spec.tile_width = spec.tile_height = 16
    source = tmp_path / "in.exr"
    out = oiio.ImageOutput.create(str(source))
    assert out is not None and out.open(str(source), spec) and out.write_image(data)
    out.close()
    with open_inputs(source) as f:
        assert f.shape == (20, 8)
        parts = [f.read(y, min(y + 6, 20)) for y in range(0, 20, 6)]
    for reg in regs:
        np.testing.assert_array_equal(np.concatenate([p[reg] for p in parts]), regs[reg].astype(np.float32))
    _whole_and_banded(tmp_path, "alpha_test_cutout.psh", source, band_pixels=8 * 6)


def _lying_npz(path: Path, arrays: dict[str, tuple[tuple[int, ...], int]]) -> None:
    """An NPZ whose arrays' headers declare ``shape`` but hold only ``nbytes`` bytes of data."""
    import io

    with zipfile.ZipFile(path, "w") as z:
        for name, (shape, nbytes) in arrays.items():
            buf = io.BytesIO()
            np.lib.format.write_array_header_1_0(buf, {"descr": "<f8", "fortran_order": False, "shape": shape})
            z.writestr(f"{name}.npy", buf.getvalue() + bytes(nbytes))


@pytest.mark.parametrize("arrays, needles", [
    ({"t0": ((100000, 100000, 4), 64)}, ["100000x100000", f"limit of {MAX_FRAME_SIDE}", "MAX_FRAME_SIDE"]),
    ({"t0": ((4, 9000, 4), 64)}, ["9000x4", "MAX_FRAME_SIDE"]),
    ({"t0": ((MAX_BATCH + 1, 4), 64)}, [f"batch of {MAX_BATCH + 1} pixels", "MAX_BATCH"]),
    ({"t0": ((64, 64, 4), 64)}, ["t0 is damaged or truncated", "shape (64, 64, 4)"]),
    ({"t0": ((8, 8, 4), 8 * 8 * 4 * 8), "v0": ((8, 9, 4), 8 * 9 * 4 * 8)}, ["different pixel shapes"]),
    ({"t0": ((8, 8, 6), 8 * 8 * 6 * 8)}, ["6 components"]),
], ids=["huge", "wide", "batch", "truncated", "shapes", "components"])
def test_sizes_are_checked_before_anything_is_allocated(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], arrays: dict[str, tuple[tuple[int, ...], int]],
        needles: list[str]) -> None:
    source = tmp_path / "bad.npz"
    _lying_npz(source, arrays)
    tracemalloc.start()
    try:
        with pytest.raises(InputError) as err:
            open_inputs(source)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 4 << 20, peak  # the headers only, never the array a header declares
    assert str(err.value).startswith(f"{source}: ")
    out = tmp_path / "o.png"
    assert_bad(capsys, ["run", str(ROOT / "programs" / "lrp_blend.psh"), "--inputs", source, "-o", out],
               "bad.npz", *needles, output=out)


def test_a_bad_value_in_a_later_band_leaves_no_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    regs = _registers((8, 8))
    regs["t0"][7, 3, 1] = np.nan
    source = tmp_path / "in.npz"
    np.savez(source, **regs)  # type: ignore[arg-type]
    p = plan(assemble((ROOT / "programs" / "alpha_test_cutout.psh").read_text()))
    paths = outputs_of(p, str(tmp_path / "o" / "a.png"))
    with pytest.raises(InputError, match="array t0 has non-finite values"), open_inputs(source) as f:
        inputs_to_files(p, f, paths, "r200", "numpy", textures=_textures(), band_pixels=16)
    assert sorted(q.name for q in tmp_path.iterdir()) == ["in.npz"]


def test_run_inputs_cli_matches_the_scene(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``ps14 run --inputs`` of a saved scene frame gives that frame's pixels on the object."""
    from ps14.scenes import ChapterScene, save_inputs, scene_inputs
    from ps14.textures.io import read_image

    regs = scene_inputs(ChapterScene("sphere", 16, 12))
    save_inputs(tmp_path / "in.npz", dict(regs))
    chapter = ROOT / "programs" / "diffuse_cube_mapping.psh"
    assert main(["run", str(chapter), "--inputs", str(tmp_path / "in.npz"), "-o", str(tmp_path / "a.png"),
                 "--engine", "numpy"]) == 0
    assert main(["run", str(chapter), "--size", "16x12", "-o", str(tmp_path / "b.png"), "--engine", "numpy"]) == 0
    assert "16x12 inputs" in capsys.readouterr().out
    a, b = read_image(tmp_path / "a.png").pixels, read_image(tmp_path / "b.png").pixels
    assert np.array_equal(a[regs.mask], b[regs.mask])
