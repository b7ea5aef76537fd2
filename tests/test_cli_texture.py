"""``ps14 texture convert|info`` (ps14.cli.texture), in-process."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

import ps14.cli as cli
from ps14.textures import dds, layouts
from ps14.textures.io import read_image, write_image
from ps14.textures.texture import generate_mips
from tests.clitools import assert_bad, ps14


def smooth_latlong(path: Path, width: int = 64) -> np.ndarray:
    """A lat-long EXR of a smooth field of the direction, 0.5 + 0.4 d (per channel x, y, z)."""
    pixels = (0.5 + 0.4 * layouts.latlong_directions(width)).astype(np.float32)
    write_image(path, pixels)
    return pixels


def cross_png(path: Path, n: int = 4, layout: str = "hcross") -> np.ndarray:
    """A cross of distinct 8-bit faces; returns the faces."""
    rng = np.random.default_rng(1)
    faces = rng.integers(0, 256, (6, n, n, 3), dtype=np.uint8)
    write_image(path, layouts.cube_to_cross(faces, layout))
    return faces


# ----------------------------------------------------------------------------------------------
# --help


@pytest.mark.parametrize("argv", [["texture"], ["texture", "convert"], ["texture", "info"]])
def test_help_shows_examples(capsys: pytest.CaptureFixture[str], argv: list[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        cli.main([*argv, "--help"])
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert "examples:" in out and "ps14 texture " in out


def test_no_action_prints_help_and_exits_2(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = ps14(capsys, "texture")
    assert code == 2 and "convert" in err and "info" in err


# ----------------------------------------------------------------------------------------------
# convert


def test_latlong_to_cross_and_back(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "sky.exr"
    original = smooth_latlong(src)
    cross = tmp_path / "cross.exr"
    code, text, _ = ps14(capsys, "texture", "convert", src, cross, "--layout", "hcross", "--size", "16")
    assert code == 0 and "hcross" in text and "16x16 per face" in text
    assert read_image(cross).pixels.shape == (48, 64, 3)
    back = tmp_path / "back.exr"
    assert ps14(capsys, "texture", "convert", cross, back, "--layout", "latlong")[0] == 0
    again = read_image(back).pixels
    assert again.shape == original.shape
    # Two filtered resamplings of a smooth (linear) field: measured max error 0.0059, mean 0.0011.
    assert np.abs(again - original).max() < 0.01


def test_cross_round_trips_exactly(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "h.png"
    faces = cross_png(src)
    v = tmp_path / "v.png"
    assert ps14(capsys, "texture", "convert", src, v, "--layout", "vcross")[0] == 0
    np.testing.assert_array_equal(layouts.read_cube(str(v), "vcross")[0], faces)
    h = tmp_path / "h2.png"
    assert ps14(capsys, "texture", "convert", v, h, "--layout", "hcross")[0] == 0
    np.testing.assert_array_equal(read_image(h).pixels, read_image(src).pixels)


def test_vertical_cross_to_six_files_and_back(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "v.png"
    faces = cross_png(src, layout="vcross")
    pattern = tmp_path / "sky_{face}.png"
    code, text, _ = ps14(capsys, "texture", "convert", src, pattern)
    assert code == 0 and "faces" in text
    for i, name in enumerate(("posx", "negx", "posy", "negy", "posz", "negz")):
        np.testing.assert_array_equal(read_image(tmp_path / f"sky_{name}.png").pixels, faces[i])
    back = tmp_path / "back.dds"
    assert ps14(capsys, "texture", "convert", pattern, back)[0] == 0
    data = dds.read_dds(back)
    assert data.kind == "cube" and data.format == "X8R8G8B8"
    np.testing.assert_array_equal(data.levels[0], faces)


def test_latlong_to_dds_cube(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "sky.exr"
    smooth_latlong(src)
    out = tmp_path / "sky.dds"
    code, text, _ = ps14(capsys, "texture", "convert", src, out, "--cube", "--size", "8")
    assert code == 0 and "DDS cube A32B32G32R32F" in text
    data = dds.read_dds(out)
    assert data.kind == "cube" and data.levels[0].shape == (6, 8, 8, 4)
    want = layouts.latlong_to_cube(read_image(src).pixels, 8)
    np.testing.assert_allclose(data.levels[0][..., :3], want)
    out2 = tmp_path / "sky_mips.dds"
    assert ps14(capsys, "texture", "convert", src, out2, "--layout", "dds", "--size", "8", "--mips",
                "--format", "A16B16G16R16F")[0] == 0
    data = dds.read_dds(out2)
    assert data.format == "A16B16G16R16F" and len(data.levels) == 4


def test_png_to_dds_2d_with_mips(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "albedo.png"
    pixels = np.random.default_rng(2).integers(0, 256, (8, 16, 4), dtype=np.uint8)
    write_image(src, pixels)
    out = tmp_path / "albedo.dds"
    code, text, _ = ps14(capsys, "texture", "convert", src, out, "--mips")
    assert code == 0 and "5 mip levels" in text
    data = dds.read_dds(out)
    assert data.kind == "2d" and data.format == "A8R8G8B8"
    want = generate_mips(pixels, "2d")
    assert len(data.levels) == len(want) == 5
    for got, exp in zip(data.levels, want, strict=True):
        np.testing.assert_array_equal(got, exp)
    # ... and back to PNG: level 0.
    png = tmp_path / "again.png"
    assert ps14(capsys, "texture", "convert", out, png)[0] == 0
    np.testing.assert_array_equal(read_image(png).pixels, pixels)


@pytest.mark.parametrize("fmt, channels", [("A8R8G8B8", 4), ("X8R8G8B8", 3), ("A32B32G32R32F", 4), ("R16F", 1)])
def test_formats_from_rgb(tmp_path: Path, capsys: pytest.CaptureFixture[str], fmt: str, channels: int) -> None:
    src = tmp_path / "rgb.png"
    pixels = np.random.default_rng(3).integers(0, 256, (4, 4, 3), dtype=np.uint8)
    write_image(src, pixels)
    out = tmp_path / "o.dds"
    assert ps14(capsys, "texture", "convert", src, out, "--format", fmt.lower())[0] == 0
    data = dds.read_dds(out)
    assert data.format == fmt and data.levels[0].shape[-1] == channels
    level = data.levels[0]
    if level.dtype == np.uint8:
        np.testing.assert_array_equal(level[..., :3], pixels)
    else:
        np.testing.assert_allclose(level[..., 0], pixels[..., 0] / 255.0, atol=1e-3)


def test_grey_png_to_l8(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "grey.png"
    pixels = np.arange(16, dtype=np.uint8).reshape(4, 4, 1) * 16
    write_image(src, pixels)
    out = tmp_path / "grey.dds"
    assert ps14(capsys, "texture", "convert", src, out, "--format", "L8")[0] == 0
    data = dds.read_dds(out)
    assert data.format == "L8"
    np.testing.assert_array_equal(data.levels[0], pixels)


def test_packed_dds_formats_decode_to_values(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "r565.dds"
    raw = np.zeros((2, 2, 3), np.uint8)
    raw[0, 0] = (31, 63, 31)
    raw[1, 1] = (0, 21, 0)
    dds.write_dds(src, dds.DdsData("2d", "R5G6B5", [raw]))
    out = tmp_path / "r565.exr"
    assert ps14(capsys, "texture", "convert", src, out)[0] == 0
    got = read_image(out).pixels
    np.testing.assert_allclose(got[0, 0], [1, 1, 1])
    np.testing.assert_allclose(got[1, 1], [0, 21 / 63, 0], atol=1e-6)


def test_dds_cube_resize_and_six_exr_faces(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "c.dds"
    faces = np.full((6, 8, 8, 4), 128, np.uint8)
    dds.write_dds(src, dds.DdsData("cube", "A8R8G8B8", [faces]))
    out = tmp_path / "f{index}.exr"
    assert ps14(capsys, "texture", "convert", src, out, "--size", "4")[0] == 0
    for i in range(6):
        face = read_image(tmp_path / f"f{i}.exr").pixels
        assert face.shape == (4, 4, 4)
        np.testing.assert_allclose(face, 128 / 255, atol=1e-6)  # 8-bit texels written as their values


def test_volume_dds_to_dds(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "v.dds"
    vol = np.random.default_rng(4).integers(0, 256, (4, 4, 4, 4), dtype=np.uint8)
    dds.write_dds(src, dds.DdsData("volume", "A8R8G8B8", [vol]))
    out = tmp_path / "v2.dds"
    code, text, _ = ps14(capsys, "texture", "convert", src, out, "--mips")
    assert code == 0 and "4x4x4" in text
    data = dds.read_dds(out)
    assert data.kind == "volume" and len(data.levels) == 3


@pytest.mark.parametrize("fmt,texels,want", [
    ("R32F", np.array([[[0.5], [0.25]]], np.float32), [[[128, 255, 255, 255], [64, 255, 255, 255]]]),
    ("L8", np.array([[[128], [64]]], np.uint8), [[[128, 128, 128, 255], [64, 64, 64, 255]]]),
])
def test_one_red_channel_is_red_not_grey(tmp_path: Path, capsys: pytest.CaptureFixture[str], fmt: str,
                                         texels: np.ndarray, want: list[Any]) -> None:
    # R32F reads (R, 1, 1, 1) in D3D (formats.to_rgba); a lone L (L8) is grey, replicated to R, G, B.
    src = tmp_path / "one.dds"
    dds.write_dds(src, dds.DdsData("2d", fmt, [texels]))
    out = tmp_path / "argb.dds"
    assert ps14(capsys, "texture", "convert", src, out, "--format", "A8R8G8B8")[0] == 0
    np.testing.assert_array_equal(dds.read_dds(out).levels[0], want)


def test_two_channel_dds_keeps_both_channels(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # U, V (V8U8) and R, G (G32R32F, G16R16) sources are two colour channels, not grey and alpha:
    # each lands in its own channel of the output, and B = A = 1 as D3D reads the missing ones.
    uv = np.array([[[127, -127], [64, 0]], [[-64, 32], [0, 127]]], np.int8)
    src = tmp_path / "uv.dds"
    dds.write_dds(src, dds.DdsData("2d", "V8U8", [uv]))
    out = tmp_path / "uv_float.dds"
    assert ps14(capsys, "texture", "convert", src, out)[0] == 0
    data = dds.read_dds(out)
    assert data.format == "G32R32F"
    np.testing.assert_allclose(data.levels[0], uv / 127.0, atol=1e-7)
    rg = np.array([[[0.25, -0.5], [1.5, 0.0]]], np.float32)
    src2 = tmp_path / "rg.dds"
    dds.write_dds(src2, dds.DdsData("2d", "G32R32F", [rg]))
    out2 = tmp_path / "rg4.dds"
    assert ps14(capsys, "texture", "convert", src2, out2, "--format", "A32B32G32R32F")[0] == 0
    np.testing.assert_array_equal(dds.read_dds(out2).levels[0],
                                  [[[0.25, -0.5, 1, 1], [1.5, 0.0, 1, 1]]])
    g16 = np.array([[[65535, 0], [0, 65535]]], np.uint16)
    src3 = tmp_path / "g16.dds"
    dds.write_dds(src3, dds.DdsData("2d", "G16R16", [g16]))
    out3 = tmp_path / "g16.exr"
    assert ps14(capsys, "texture", "convert", src3, out3)[0] == 0
    np.testing.assert_allclose(read_image(out3).pixels, [[[1, 0], [0, 1]]])
    # A grey-and-alpha source stays grey and alpha; an R, G source is no grey input for A8L8.
    la = np.array([[[10, 200], [30, 40]]], np.uint8)
    src4 = tmp_path / "la.dds"
    dds.write_dds(src4, dds.DdsData("2d", "A8L8", [la]))
    out4 = tmp_path / "la2.dds"
    assert ps14(capsys, "texture", "convert", src4, out4, "--format", "A8R8G8B8")[0] == 0
    np.testing.assert_array_equal(dds.read_dds(out4).levels[0], [[[10, 10, 10, 200], [30, 30, 30, 40]]])
    assert_bad(capsys, ["texture", "convert", src2, tmp_path / "no.dds", "--format", "A8L8"], "A8L8", "grey",
               output=tmp_path / "no.dds")


def test_alpha_only_dds_keeps_its_alpha(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a8 = np.array([[[0], [77]], [[200], [255]]], np.uint8)
    src = tmp_path / "a8.dds"
    dds.write_dds(src, dds.DdsData("2d", "A8", [a8]))
    out = tmp_path / "a8_argb.dds"
    assert ps14(capsys, "texture", "convert", src, out, "--format", "A8R8G8B8")[0] == 0
    got = dds.read_dds(out).levels[0]
    np.testing.assert_array_equal(got[..., 3:], a8)  # A8 reads RGB = 0 (D3D)
    np.testing.assert_array_equal(got[..., :3], 0)


@pytest.mark.parametrize("name, kind", [("V8U8", "2d"), ("V8U8", "volume"), ("Q8W8V8U8", "2d"),
                                        ("Q8W8V8U8", "volume"), ("V16U16", "2d"), ("V16U16", "volume"),
                                        ("X8L8V8U8", "2d"), ("X8L8V8U8", "volume"), ("L6V5U5", "2d"),
                                        ("L6V5U5", "volume")])
def test_signed_formats_round_trip_through_float(tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str,
                                                 kind: str) -> None:
    # signed DDS -> float DDS (the decoded values) -> --format NAME gives the codes back; the
    # most negative code (-1, as the one above it) comes back as the one above it.
    info = dds.FORMATS[name]
    shape = (4, 4) if kind == "2d" else (2, 2, 2)
    rng = np.random.default_rng(7)
    codes = rng.integers(np.array(info.min_values), np.array(info.max_values) + 1,
                         size=(*shape, len(info.channels))).astype(info.dtype)
    codes.reshape(-1, codes.shape[-1])[0] = info.max_values
    codes.reshape(-1, codes.shape[-1])[1] = info.min_values
    src = tmp_path / "s.dds"
    dds.write_dds(src, dds.DdsData(kind, name, [codes]))  # type: ignore[arg-type]
    mid = tmp_path / "f.dds"
    assert ps14(capsys, "texture", "convert", src, mid)[0] == 0
    out = tmp_path / "s2.dds"
    code, text, _ = ps14(capsys, "texture", "convert", mid, out, "--format", name.lower())
    assert code == 0 and f"DDS {kind} {name}" in text and "nothing clipped (peak 1.000)" in text, text
    back = dds.read_dds(out)
    assert back.format == name and back.kind == kind
    low = [-m if s else 0 for m, s in zip(info.max_values, info.channel_signed, strict=True)]
    np.testing.assert_array_equal(back.levels[0], np.maximum(codes, low))
    # and straight from the signed file to the same format
    same = tmp_path / "s3.dds"
    assert ps14(capsys, "texture", "convert", src, same, "--format", name)[0] == 0
    np.testing.assert_array_equal(dds.read_dds(same).levels[0], np.maximum(codes, low))


def test_signed_format_clipping_is_reported(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    src = tmp_path / "dudv.exr"
    write_image(src, np.array([[[1.5, -2.0, 0.0], [0.5, -0.25, 0.0]]], np.float32))
    out = tmp_path / "dudv.dds"
    code, text, _ = ps14(capsys, "texture", "convert", src, out, "--format", "V8U8")
    assert code == 0 and "exposure 1: 50.00% of texel channels clipped to [-1, 1] (peak 2.000)" in text, text
    assert dds.read_dds(out).levels[0].tolist() == [[[127, -127], [64, -32]]]
    code, text, _ = ps14(capsys, "texture", "convert", src, out, "--format", "V8U8", "--exposure", "0.5")
    assert code == 0 and "exposure 0.5: nothing clipped (peak 1.000)" in text, text
    assert dds.read_dds(out).levels[0].tolist() == [[[95, -127], [32, -16]]]
    # The luminance of X8L8V8U8 is unsigned: a negative B clips to 0.
    lum = tmp_path / "lum.exr"
    write_image(lum, np.array([[[0.0, 0.0, -0.5], [0.0, 0.0, 1.0]]], np.float32))
    code, text, _ = ps14(capsys, "texture", "convert", lum, tmp_path / "l.dds", "--format", "X8L8V8U8")
    assert code == 0 and "16.67% of texel channels clipped to [-1, 1] (L to [0, 1])" in text, text
    assert dds.read_dds(tmp_path / "l.dds").levels[0].tolist() == [[[0, 0, 0], [0, 0, 255]]]


# ----------------------------------------------------------------------------------------------
# info


def info(capsys: pytest.CaptureFixture[str], path: Path) -> dict[str, str]:
    code, out, err = ps14(capsys, "texture", "info", path)
    assert code == 0, err
    return dict(line.split(": ", 1) for line in out.strip().splitlines())


def test_info_images(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    sky = tmp_path / "sky.exr"
    smooth_latlong(sky, 32)
    d = info(capsys, sky)
    assert d["kind"] == "2D image" and d["size"] == "32x16" and d["channels"] == "3 (R, G, B)"
    assert d["mips"] == "1" and "latlong" in d["cube layout"] and "faces 8x8" in d["cube layout"]
    assert "float" in d["format"] and "R 0.1" in d["range"]
    cross = tmp_path / "cross.png"
    cross_png(cross, 4)
    d = info(capsys, cross)
    assert "hcross" in d["cube layout"] and "faces 4x4" in d["cube layout"] and "X8R8G8B8" in d["format"]
    odd = tmp_path / "odd.png"
    write_image(odd, np.zeros((3, 5, 1), np.uint8))
    d = info(capsys, odd)
    assert d["cube layout"].startswith("none") and d["channels"].startswith("1") and d["range"] == "Y 0..0"


def test_info_nan_count(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    path = tmp_path / "nan.exr"
    pixels = np.ones((2, 4, 3), np.float32)
    pixels[0, 0, 0] = np.nan
    write_image(path, pixels)
    assert "1 texel(s) with NaN or inf" in info(capsys, path)["range"]


@pytest.mark.parametrize("kind, level, fmt, want_kind, want_size", [
    ("2d", np.zeros((4, 8, 4), np.uint8), "A8R8G8B8", "2D texture (DDS)", "8x4"),
    ("cube", np.ones((6, 4, 4, 1), np.float32), "R32F", "cube map (DDS)", "4x4 per face"),
    ("volume", np.zeros((2, 4, 4, 2), np.uint8), "A8L8", "volume texture (DDS)", "4x4x2"),
])
def test_info_dds(tmp_path: Path, capsys: pytest.CaptureFixture[str], kind: str, level: np.ndarray, fmt: str,
                  want_kind: str, want_size: str) -> None:
    path = tmp_path / f"{kind}.dds"
    levels = list(generate_mips(level, kind))  # type: ignore[arg-type]
    dds.write_dds(path, dds.DdsData(kind, fmt, levels))  # type: ignore[arg-type]
    d = info(capsys, path)
    assert d["kind"] == want_kind and d["size"] == want_size and d["format"].startswith(fmt)
    assert d["mips"] == str(len(levels))


def test_info_six_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for name in ("px", "nx", "py", "ny", "pz", "nz"):
        write_image(tmp_path / f"s_{name}.png", np.full((2, 2, 3), 255, np.uint8))
    d = info(capsys, tmp_path / "s_{short}.png")
    assert d["kind"].startswith("cube") and d["size"] == "2x2 per face" and d["range"] == "R 1..1, G 1..1, B 1..1"


# ----------------------------------------------------------------------------------------------
# Bad input: exit 2, one line naming the file, nothing written


def test_info_bad_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert_bad(capsys, ["texture", "info", tmp_path / "none.png"], "none.png", "no such file")
    good = tmp_path / "good.png"
    write_image(good, np.zeros((8, 8, 3), np.uint8))
    cut = tmp_path / "cut.png"
    cut.write_bytes(good.read_bytes()[:60])
    assert_bad(capsys, ["texture", "info", cut], "cut.png")
    dfile = tmp_path / "good.dds"
    dds.write_dds(dfile, dds.DdsData("2d", "A8R8G8B8", [np.zeros((8, 8, 4), np.uint8)]))
    cutd = tmp_path / "cut.dds"
    cutd.write_bytes(dfile.read_bytes()[:140])
    assert_bad(capsys, ["texture", "info", cutd], "cut.dds", "truncated")
    other = tmp_path / "notes.xyz"
    other.write_text("hello")
    assert_bad(capsys, ["texture", "info", other], "notes.xyz", "unsupported")
    junk = tmp_path / "junk.dds"
    junk.write_bytes(b"NOPE" + bytes(200))
    assert_bad(capsys, ["texture", "info", junk], "junk.dds")


def test_convert_bad_inputs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    png = tmp_path / "a.png"
    write_image(png, np.zeros((4, 6, 3), np.uint8))
    rgb = tmp_path / "rgb.png"
    write_image(rgb, np.zeros((4, 4, 3), np.uint8))
    vol = tmp_path / "v.dds"
    dds.write_dds(vol, dds.DdsData("volume", "L8", [np.zeros((2, 2, 2, 1), np.uint8)]))
    cases: list[tuple[list[str | Path], Path, tuple[str, ...]]] = [
        ([tmp_path / "none.exr"], tmp_path / "o.png", ("none.exr", "no such file")),
        ([png, "--cube"], tmp_path / "o.png", ("a.png", "6x4")),
        ([png, "--size", "4"], tmp_path / "o.png", ("a.png", "--size")),
        ([png, "--size", "0", "--cube"], tmp_path / "o.png", ("--size",)),
        ([png], tmp_path / "o.xyz", ("o.xyz",)),
        ([png, "--mips"], tmp_path / "o.png", ("--mips", ".dds")),
        ([png, "--format", "A8R8G8B8"], tmp_path / "o.png", ("--format", ".dds")),
        ([rgb, "--format", "R5G6B5"], tmp_path / "o.dds", ("R5G6B5", "A8R8G8B8")),
        ([rgb, "--format", "L8"], tmp_path / "o.dds", ("L8", "grey")),
        ([rgb, "--layout", "faces"], tmp_path / "o.png", ("placeholder",)),
        ([rgb, "--layout", "hcross"], tmp_path / "o.dds", ("--layout hcross",)),
        ([vol], tmp_path / "o.png", ("volume",)),
        ([vol, "--cube"], tmp_path / "o.dds", ("v.dds", "volume")),
        ([tmp_path / "s_{face}.png"], tmp_path / "o.png", ("s_posx.png", "no such file")),
    ]
    for extra, out, needles in cases:
        src, *opts = extra
        assert_bad(capsys, ["texture", "convert", src, out, *opts], *needles, output=out)
    # A missing folder is created (README, "Output files"); a file in its place is an error.
    (tmp_path / "afile").write_text("")
    assert_bad(capsys, ["texture", "convert", png, tmp_path / "afile" / "o.png"], "is a file, not a folder")


def test_convert_reports_clipping_and_takes_exposure(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    probe = Path(__file__).resolve().parents[1] / "ps14" / "data" / "courtyard.exr"
    code, out, _ = ps14(capsys, "texture", "convert", probe, tmp_path / "view.png")
    assert code == 0 and "exposure 1: 8.92% of texel channels clipped at 1.0 (peak 54.844)" in out, out
    code, out, _ = ps14(capsys, "texture", "convert", probe, tmp_path / "dim.png", "--exposure", "0.01")
    assert code == 0 and "exposure 0.01: nothing clipped" in out, out
    dim = read_image(tmp_path / "dim.png").pixels
    assert dim.dtype == np.uint8 and 0 < dim.max() < 255
    code, out, _ = ps14(capsys, "texture", "convert", probe, tmp_path / "same.exr", "--exposure", "2")
    assert code == 0 and "clipped" not in out
    assert np.allclose(read_image(tmp_path / "same.exr").pixels, 2 * read_image(probe).pixels, rtol=1e-3)
    assert_bad(capsys, ["texture", "convert", probe, tmp_path / "x.png", "--exposure", "0"], "--exposure",
               output=tmp_path / "x.png")
