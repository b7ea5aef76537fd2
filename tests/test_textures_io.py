"""Image files, DDS, cube layouts and resampling (ps14.textures.io, .dds, .layouts).

Every file is made by the tests in tmp_path, except the real probes in shared/data/probes (skipped
when that folder is absent).
"""

from __future__ import annotations

import os
import re
import struct
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
import pytest

from ps14.diagnostics import InputError
from ps14.textures import cubegeom, dds, layouts
from ps14.textures.io import Image, read_image, write_image
from tests.conftest import SHARED, missing_shared

RNG = np.random.default_rng(1234)


def _shared() -> Path | None:
    return SHARED if SHARED.is_dir() else None


def _smooth_rgb(h: int = 32, w: int = 48) -> np.ndarray:
    """A smooth uint8 image (JPEG-friendly)."""
    y, x = np.mgrid[0:h, 0:w]
    img = np.stack([x / (w - 1), y / (h - 1), 0.5 + 0.5 * np.sin(x / 5.0) * np.cos(y / 7.0)], axis=-1)
    return np.rint(img * 255).astype(np.uint8)


def _random_level(info: dds.FormatInfo, shape: tuple[int, ...]) -> np.ndarray:
    c = len(info.channels)
    if info.is_float:
        v = RNG.standard_normal((*shape, c)) * 100.0
        # Half formats only hold half values exactly.
        return v.astype(np.float16 if info.float_bits == 16 else np.float32).astype(np.float32)
    lo = np.array(info.min_values)
    hi = np.array(info.max_values)
    return RNG.integers(lo, hi + 1, size=(*shape, c)).astype(info.dtype)


# ----------------------------------------------------------------------------------------------
# 2-D image files
# ----------------------------------------------------------------------------------------------

@pytest.mark.parametrize("ext", [".png", ".tga", ".bmp"])
@pytest.mark.parametrize("channels", [3, 4])
def test_lossless_8bit_round_trip(tmp_path: Path, ext: str, channels: int) -> None:
    if ext == ".bmp" and channels == 4:
        pytest.skip("BMP alpha support varies between writers")
    px = RNG.integers(0, 256, size=(20, 30, channels)).astype(np.uint8)
    path = tmp_path / f"img{ext}"
    write_image(path, px)
    im = read_image(path)
    assert isinstance(im, Image)
    assert im.pixels.dtype == np.uint8 and not im.is_float
    assert im.pixels.shape == (20, 30, channels)
    assert np.array_equal(im.pixels, px)
    assert im.path == str(path) and len(im.channel_names) == channels


def test_png_grey_and_float_conversion(tmp_path: Path) -> None:
    grey = RNG.integers(0, 256, size=(8, 9)).astype(np.uint8)
    write_image(tmp_path / "g.png", grey)
    assert np.array_equal(read_image(tmp_path / "g.png").pixels[..., 0], grey)
    # Floats are clamped to [0, 1] and rounded to 8 bits.
    f = np.array([[[-0.5, 0.0, 0.2], [0.5, 1.0, 7.0]]], dtype=np.float32)
    write_image(tmp_path / "f.png", f)
    assert read_image(tmp_path / "f.png").pixels.tolist() == [[[0, 0, 51], [128, 255, 255]]]


def test_jpeg_round_trip_within_tolerance(tmp_path: Path) -> None:
    px = _smooth_rgb()
    write_image(tmp_path / "a.jpg", px, quality=95)
    back = read_image(tmp_path / "a.jpg").pixels.astype(int)
    assert back.shape == px.shape
    err = np.abs(back - px)
    assert err.mean() < 2.0 and err.max() < 24  # lossy: 8x8 DCT blocks, 4:2:0 chroma


def test_exr_float_and_half_round_trip(tmp_path: Path) -> None:
    px = (RNG.standard_normal((16, 24, 4)) * 1000.0).astype(np.float32)
    write_image(tmp_path / "a.exr", px)
    im = read_image(tmp_path / "a.exr")
    assert im.is_float and im.pixels.dtype == np.float32
    assert np.array_equal(im.pixels, px)
    write_image(tmp_path / "h.exr", px, half=True)
    back = read_image(tmp_path / "h.exr").pixels
    assert np.array_equal(back, px.astype(np.float16).astype(np.float32))


def test_hdr_round_trip_within_rgbe_precision(tmp_path: Path) -> None:
    px = np.exp(RNG.uniform(-6, 8, size=(10, 12, 3))).astype(np.float32)
    write_image(tmp_path / "a.hdr", px)
    back = read_image(tmp_path / "a.hdr").pixels
    # RGBE: 8-bit mantissas on a shared exponent; the largest channel keeps >= 1/256 relative
    # precision, so every channel is within 1/128 of the pixel's largest channel.
    peak = px.max(axis=-1, keepdims=True)
    assert np.all(np.abs(back - px) <= peak / 128.0)


def test_dds_2d_through_read_image_and_write_image(tmp_path: Path) -> None:
    px = RNG.integers(0, 256, size=(8, 16, 4)).astype(np.uint8)
    write_image(tmp_path / "a.dds", px)
    im = read_image(tmp_path / "a.dds")
    assert im.channel_names == ("R", "G", "B", "A") and np.array_equal(im.pixels, px)
    assert dds.read_dds(tmp_path / "a.dds").format == "A8R8G8B8"


# ----------------------------------------------------------------------------------------------
# Bad files
# ----------------------------------------------------------------------------------------------

def test_missing_file(tmp_path: Path) -> None:
    p = tmp_path / "nope.png"
    with pytest.raises(InputError, match=r"nope\.png: no such file"):
        read_image(p)
    with pytest.raises(InputError, match=r"nope\.dds: no such file"):
        dds.read_dds(tmp_path / "nope.dds")


@pytest.mark.parametrize("ext", [".png", ".exr", ".hdr", ".jpg", ".tga", ".bmp"])
def test_truncated_file(tmp_path: Path, ext: str) -> None:
    px = _smooth_rgb(64, 64)
    full = tmp_path / f"full{ext}"
    write_image(full, px.astype(np.float32) / 255 if ext in (".exr", ".hdr") else px)
    data = full.read_bytes()
    cut = tmp_path / f"cut{ext}"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(InputError, match=rf"cut\{ext}: "):
        read_image(cut)


def test_truncated_real_probe(tmp_path: Path) -> None:
    shared = _shared()
    if shared is None:
        pytest.skip(missing_shared("data", "probes", "studio.exr"))
    data = (shared / "data" / "probes" / "studio.exr").read_bytes()
    cut = tmp_path / "studio_cut.exr"
    cut.write_bytes(data[: len(data) * 2 // 3])
    with pytest.raises(InputError, match=r"studio_cut\.exr: "):
        read_image(cut)


def test_unsupported_extension_and_garbage(tmp_path: Path) -> None:
    p = tmp_path / "a.gif"
    p.write_bytes(b"GIF89a")
    with pytest.raises(InputError, match=r"a\.gif: unsupported image type"):
        read_image(p)
    with pytest.raises(InputError, match=r"b\.xyz: cannot write"):
        write_image(tmp_path / "b.xyz", np.zeros((2, 2, 3), np.uint8))
    junk = tmp_path / "junk.png"
    junk.write_bytes(b"this is not a png at all")
    with pytest.raises(InputError, match=r"junk\.png: cannot decode"):
        read_image(junk)


def test_wrong_channel_count(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"a\.hdr: .*3 channels"):
        write_image(tmp_path / "a.hdr", np.ones((4, 4, 2), np.float32))
    with pytest.raises(InputError, match=r"a\.png: 5 channels"):
        write_image(tmp_path / "a.png", np.ones((4, 4, 5), np.uint8))
    # A five-channel EXR (written with OpenImageIO directly) is refused on reading.
    p = str(tmp_path / "five.exr")
    out = oiio.ImageOutput.create(p)
    assert out is not None
    assert out.open(p, oiio.ImageSpec(4, 4, 5, "float"))
    assert out.write_image(np.zeros((4, 4, 5), np.float32))
    out.close()
    with pytest.raises(InputError, match=r"five\.exr: has 5 channels"):
        read_image(p)


def test_failed_write_leaves_nothing(tmp_path: Path) -> None:
    target = tmp_path / "keep.hdr"
    write_image(target, np.ones((2, 2, 3), np.float32))
    before = target.read_bytes()
    with pytest.raises(InputError):
        write_image(target, np.ones((2, 2, 4), np.float32))  # HDR refuses 4 channels
    with pytest.raises(InputError):
        dds.write_dds(tmp_path / "x.dds", dds.DdsData("2d", "L8", [np.full((2, 2, 1), 300)]))
    assert target.read_bytes() == before
    assert sorted(os.listdir(tmp_path)) == ["keep.hdr"]  # no temporary or partial files


# ----------------------------------------------------------------------------------------------
# DDS
# ----------------------------------------------------------------------------------------------

_KIND_SHAPES: dict[str, list[tuple[int, ...]]] = {
    "2d": [(8, 16), (4, 8), (2, 4), (1, 2), (1, 1)],
    "cube": [(6, 8, 8), (6, 4, 4), (6, 2, 2), (6, 1, 1)],
    "volume": [(4, 8, 16), (2, 4, 8), (1, 2, 4)],
}


@pytest.mark.parametrize("fmt", list(dds.FORMATS))
@pytest.mark.parametrize("kind", ["2d", "cube", "volume"])
def test_dds_round_trip_every_format_and_kind(tmp_path: Path, fmt: str, kind: dds.DdsKind) -> None:
    info = dds.FORMATS[fmt]
    levels = [_random_level(info, s) for s in _KIND_SHAPES[kind]]
    path = tmp_path / f"{fmt}_{kind}.dds"
    dds.write_dds(path, dds.DdsData(kind, fmt, levels))
    back = dds.read_dds(path)
    assert back.kind == kind and back.format == fmt and len(back.levels) == len(levels)
    for a, b in zip(levels, back.levels, strict=True):
        assert b.dtype == info.dtype and b.shape == a.shape
        assert np.array_equal(a, b)
    # Single level too (no mip-count flag).
    dds.write_dds(path, dds.DdsData(kind, fmt, levels[:1]))
    assert len(dds.read_dds(path).levels) == 1


def test_dds_unpack_known_bits() -> None:
    # R5G6B5 0xF81F = R 31, G 0, B 31; A1R5G5B5 0x8000 = alpha only.
    assert dds.FORMATS["R5G6B5"].unpack(np.array([[0x1F, 0xF8]], np.uint8)).tolist() == [[31, 0, 31]]
    assert dds.FORMATS["A1R5G5B5"].unpack(np.array([[0x00, 0x80]], np.uint8)).tolist() == [[0, 0, 0, 1]]
    # A8R8G8B8 is stored B, G, R, A in memory.
    assert dds.FORMATS["A8R8G8B8"].unpack(np.array([[1, 2, 3, 4]], np.uint8)).tolist() == [[3, 2, 1, 4]]
    # V8U8: U in the low byte, two's complement.
    assert dds.FORMATS["V8U8"].unpack(np.array([[0x80, 0x7F]], np.uint8)).tolist() == [[-128, 127]]
    q = dds.FORMATS["Q8W8V8U8"]
    assert q.unpack(q.pack(np.array([[-1, 2, -3, 4]]))).tolist() == [[-1, 2, -3, 4]]
    assert dds.FORMATS["X8R8G8B8"].pack(np.array([[1, 2, 3]])).tolist() == [[3, 2, 1, 255]]
    with pytest.raises(ValueError, match="channel G must be in"):
        dds.FORMATS["R5G6B5"].pack(np.array([[0, 64, 0]]))


def test_dds_readable_by_openimageio(tmp_path: Path) -> None:
    # An independent reader agrees with our header and channel order.
    px = RNG.integers(0, 256, size=(4, 6, 4)).astype(np.uint8)
    dds.write_dds(tmp_path / "a.dds", dds.DdsData("2d", "A8R8G8B8", [px]))
    inp = oiio.ImageInput.open(str(tmp_path / "a.dds"))
    assert inp is not None
    got = np.asarray(inp.read_image(0, 0, 0, 4, "uint8"))
    inp.close()
    assert np.array_equal(got, px)
    cube = RNG.integers(0, 256, size=(6, 4, 4, 4)).astype(np.uint8)
    dds.write_dds(tmp_path / "c.dds", dds.DdsData("cube", "A8R8G8B8", [cube, cube[:, :2, :2]]))
    inp = oiio.ImageInput.open(str(tmp_path / "c.dds"))
    assert inp is not None
    got = np.asarray(inp.read_image(0, 0, 0, 4, "uint8"))  # OpenImageIO stacks the faces vertically
    inp.close()
    assert np.array_equal(got.reshape(6, 4, 4, 4), cube)


def _dds_header(*, fourcc: bytes = b"\0\0\0\0", pf_flags: int = dds.DDPF_RGB, bits: int = 32,
                masks: tuple[int, int, int, int] = (0xFF0000, 0xFF00, 0xFF, 0), caps2: int = 0,
                w: int = 4, h: int = 4) -> bytes:
    head = struct.pack("<7I", 124, 0x1007, h, w, 0, 0, 0) + b"\0" * 44
    head += struct.pack("<2I", 32, pf_flags) + fourcc + struct.pack("<5I", bits, *masks)
    head += struct.pack("<4I", dds.DDSCAPS_TEXTURE, caps2, 0, 0) + b"\0" * 4
    return b"DDS " + head


def test_dds_errors(tmp_path: Path) -> None:
    def check(name: str, data: bytes, pattern: str, exc: type[Exception] = InputError) -> None:
        p = tmp_path / name
        p.write_bytes(data)
        with pytest.raises(exc, match=re.escape(name) + ": " + pattern):
            dds.read_dds(p)

    check("magic.dds", b"XXXX" + b"\0" * 200, "not a DDS file")
    check("short.dds", b"DDS " + b"\0" * 10, "truncated DDS header")
    check("trunc.dds", _dds_header() + b"\0" * 10, r"truncated DDS data .*needs 64")
    check("dxt1.dds", _dds_header(fourcc=b"DXT1", pf_flags=dds.DDPF_FOURCC) + b"\0" * 64,
          r"unsupported DDS format FourCC 'DXT1'", dds.CompressedDdsError)
    check("abcd.dds", _dds_header(fourcc=b"ABCD", pf_flags=dds.DDPF_FOURCC) + b"\0" * 64,
          r"unsupported DDS format FourCC 'ABCD'")
    check("masks.dds", _dds_header(masks=(0x3FF, 0xFFC00, 0x3FF00000, 0)) + b"\0" * 64,
          r"unsupported DDS format 32-bit .*R 0x000003ff")
    partial = dds.DDSCAPS2_CUBEMAP | 0x400 | 0x800
    check("partial.dds", _dds_header(caps2=partial) + b"\0" * 6 * 64, r"partial cube map \(faces \+Y")
    cube = dds.DDSCAPS2_CUBEMAP | dds.DDSCAPS2_CUBEMAP_ALLFACES
    check("rect.dds", _dds_header(caps2=cube, w=4, h=2) + b"\0" * 6 * 32,
          "cube map faces are 4x2, not square")


def test_dds_compressed_2d_falls_back_to_openimageio(tmp_path: Path) -> None:
    # One 4x4 DXT1 block: colour0 = colour1 = pure red (R5G6B5 0xF800), all indices 0.
    block = struct.pack("<HHI", 0xF800, 0xF800, 0)
    p = tmp_path / "red.dds"
    p.write_bytes(_dds_header(fourcc=b"DXT1", pf_flags=dds.DDPF_FOURCC) + block)
    im = read_image(p)
    assert im.pixels.shape[:2] == (4, 4)
    assert np.all(im.pixels[..., 0] == 255) and np.all(im.pixels[..., 1:3] == 0)


# ----------------------------------------------------------------------------------------------
# Cube layouts
# ----------------------------------------------------------------------------------------------

_COLOURS = np.array([[255, 0, 0], [0, 255, 255], [0, 255, 0], [255, 0, 255], [0, 0, 255], [255, 255, 0]],
                    dtype=np.uint8)


def _painted_faces(n: int = 8) -> np.ndarray:
    return np.broadcast_to(_COLOURS[:, None, None, :], (6, n, n, 3)).copy()


@pytest.mark.parametrize("layout", ["hcross", "vcross", "hstrip", "vstrip"])
def test_cross_faces_land_where_they_should(tmp_path: Path, layout: str) -> None:
    n = 8
    path = tmp_path / f"{layout}.png"
    layouts.write_cube(path, _painted_faces(n), layout)  # type: ignore[arg-type]
    image = read_image(path).pixels
    # The documented cells: the +Y face is above +Z, -X left of it, and so on.
    cells = {"hcross": layouts.HCROSS_CELLS, "vcross": layouts.VCROSS_CELLS}.get(layout)
    if cells is not None:
        for f, (r, c) in enumerate(cells):
            assert np.all(image[r * n:(r + 1) * n, c * n:(c + 1) * n] == _COLOURS[f])
    faces, info = layouts.read_cube(path)  # auto-detected by aspect ratio
    assert info.layout == layout and faces.shape == (6, n, n, 3)
    # Each face centre direction (cubegeom) reads its own colour.
    centres = np.eye(3).repeat(2, axis=0) * np.array([1, -1] * 3)[:, None]
    face, s, t = cubegeom.select_face(centres)
    assert face.tolist() == [0, 1, 2, 3, 4, 5]
    got = faces[face, (t * n).astype(int), (s * n).astype(int)]
    assert np.array_equal(got, _COLOURS)


@pytest.mark.parametrize("layout", ["hcross", "vcross"])
def test_cross_is_a_continuous_unfolding(layout: str) -> None:
    """Neighbouring pixels of the cross, across every face boundary, are neighbouring directions."""
    n = 16
    dirs = cubegeom.texel_directions(n)
    cross = layouts.cube_to_cross(dirs, layout)
    filled = np.linalg.norm(cross, axis=-1) > 0.5
    step = 2.5 / n  # a bit more than the largest angle between adjacent texel centres
    for axis in (0, 1):
        a = np.take(cross, np.arange(cross.shape[axis] - 1), axis=axis)
        b = np.take(cross, np.arange(1, cross.shape[axis]), axis=axis)
        both = np.take(filled, np.arange(filled.shape[axis] - 1), axis=axis) & \
            np.take(filled, np.arange(1, filled.shape[axis]), axis=axis)
        assert np.linalg.norm(a - b, axis=-1)[both].max() < step
    if layout == "hcross":
        # Explicitly: the top row of +Z (cell (1, 1)) touches the bottom row of +Y (cell (0, 1)).
        top_z = cross[n, n:2 * n]
        bottom_y = cross[n - 1, n:2 * n]
        assert np.allclose(top_z, dirs[4, 0]) and np.allclose(bottom_y, dirs[2, n - 1])
        assert np.linalg.norm(top_z - bottom_y, axis=-1).max() < step


def test_vertical_cross_minus_z_is_rotated() -> None:
    n = 4
    faces = np.zeros((6, n, n, 1), np.float32)
    faces[5, 0, 0] = 1.0  # top-left texel of -Z
    cross = layouts.cube_to_cross(faces, "vcross")
    assert cross[4 * n - 1, 2 * n - 1, 0] == 1.0  # bottom-right of the bottom cell
    back = layouts.cube_from_image(cross, "vcross")
    assert np.array_equal(back, faces)


def test_cube_file_round_trips(tmp_path: Path) -> None:
    n = 8
    faces = RNG.integers(0, 256, size=(6, n, n, 3)).astype(np.uint8)
    hdr_faces = (RNG.random((6, n, n, 4)) * 50).astype(np.float32)
    # Crosses and strips in PNG and EXR.
    for layout, ext, f in (("hcross", "png", faces), ("vcross", "exr", hdr_faces), ("hstrip", "png", faces)):
        p = tmp_path / f"c_{layout}.{ext}"
        layouts.write_cube(p, f, layout)  # type: ignore[arg-type]
        back, info = layouts.read_cube(p)
        assert info.layout == layout and np.array_equal(back, f)
    # Six files, by pattern and by list.
    pattern = str(tmp_path / "sky_{face}.png")
    layouts.write_cube(pattern, faces, "faces")
    back, info = layouts.read_cube(pattern)
    assert info.layout == "faces" and np.array_equal(back, faces)
    assert Path(info.sources[3]).name == "sky_negy.png"
    back, _ = layouts.read_cube(list(info.sources))
    assert np.array_equal(back, faces)
    # DDS cube with its mips; asking for a mip's size returns that level.
    mips = [faces[:, ::2, ::2], faces[:, ::4, ::4]]
    layouts.write_cube(tmp_path / "c.dds", faces, mips=mips)
    back, info = layouts.read_cube(tmp_path / "c.dds")
    assert info.layout == "dds" and info.format == "X8R8G8B8" and np.array_equal(back, faces)
    assert info.mips is not None and len(info.mips) == 3 and np.array_equal(info.mips[2], mips[1])
    back, _ = layouts.read_cube(tmp_path / "c.dds", size=4)
    assert np.array_equal(back, mips[0])


def test_cube_resize_keeps_a_constant_exactly() -> None:
    faces = np.full((6, 16, 16, 3), 0.25, np.float32)
    small = layouts.resample_cube(faces, 5)
    assert small.shape == (6, 5, 5, 3) and np.allclose(small, 0.25, atol=1e-7)


def test_bad_cube_faces(tmp_path: Path) -> None:
    names = [str(tmp_path / f"f{i}.png") for i in range(6)]
    for i, p in enumerate(names):
        write_image(p, np.zeros((8, 8 if i != 3 else 6, 3), np.uint8))
    with pytest.raises(InputError, match=r"f3\.png: cube face -Y is 6x8, not square"):
        layouts.read_cube(names)
    write_image(names[3], np.zeros((4, 4, 3), np.uint8))
    with pytest.raises(InputError, match=r"f3\.png: cube face -Y is 4x4x3 .*all six faces must match"):
        layouts.read_cube(names)
    with pytest.raises(InputError, match="needs six face files"):
        layouts.read_cube(names[:5])
    odd = tmp_path / "odd.png"
    write_image(odd, np.zeros((10, 17, 3), np.uint8))
    with pytest.raises(InputError, match=r"odd\.png: cannot tell the cube layout of a 17x10 image"):
        layouts.read_cube(odd)
    with pytest.raises(InputError, match=r"odd\.png: a hcross layout is 4x3 faces"):
        layouts.read_cube(odd, layout="hcross")
    flat = tmp_path / "flat.dds"
    dds.write_dds(flat, dds.DdsData("2d", "L8", [np.zeros((4, 4, 1), np.uint8)]))
    with pytest.raises(InputError, match=r"flat\.dds: is a DDS 2d texture, not a cube map"):
        layouts.read_cube(flat)
    with pytest.raises(InputError, match=r"out\.png: cube faces are 8x4, not square"):
        layouts.write_cube(tmp_path / "out.png", np.zeros((6, 4, 8, 3), np.uint8))


# ----------------------------------------------------------------------------------------------
# Lat-long and angular maps: closed forms that pin the orientation
# ----------------------------------------------------------------------------------------------

# The test's own statement of the conventions (not the module's functions): lat-long top row +Y,
# centre column +Z, u towards +X; angular centre +Z, right +X, up +Y.
def _latlong_field(width: int) -> np.ndarray:
    h = width // 2
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(h) + 0.5) / h
    theta = np.pi * v[:, None]
    phi = 2 * np.pi * (u[None, :] - 0.5)
    return np.stack(np.broadcast_arrays(np.sin(theta) * np.sin(phi), np.cos(theta),
                                        np.sin(theta) * np.cos(phi)), axis=-1).astype(np.float32)


def _angular_field(size: int) -> np.ndarray:
    c = 2 * (np.arange(size) + 0.5) / size - 1
    a, b = np.meshgrid(c, -c)
    r = np.hypot(a, b)
    return np.stack([np.sin(np.pi * r) * a / r, np.sin(np.pi * r) * b / r, np.cos(np.pi * r)],
                    axis=-1).astype(np.float32)


# Filtering a direction field over a texel shortens it by O(texel^2): 5e-4 at 32x32 (measured),
# so 2e-3 leaves room while any orientation error (a sign, a swapped axis) gives errors near 2.
TOL = 2e-3


@pytest.mark.parametrize("component", [0, 1, 2])
def test_latlong_to_cube_closed_form(component: int) -> None:
    field = _latlong_field(512)[..., component:component + 1]
    faces = layouts.cube_from_image(field, "auto", 32)
    want = cubegeom.texel_directions(32)[..., component]
    assert faces.shape == (6, 32, 32, 1) and faces.dtype == np.float32
    assert np.abs(faces[..., 0] - want).max() < TOL


@pytest.mark.parametrize("component", [0, 1, 2])
def test_angular_to_cube_closed_form(component: int) -> None:
    field = _angular_field(512)[..., component:component + 1]
    faces = layouts.cube_from_image(field, "auto", 32)
    want = cubegeom.texel_directions(32)[..., component]
    assert np.abs(faces[..., 0] - want).max() < TOL


def test_orientation_options() -> None:
    field = _latlong_field(256)
    d = cubegeom.texel_directions(16)
    # Turned 90 degrees about +Y (from +Z towards +X): the map's forward lands on the world's +X,
    # so the world direction d sees the map at R(-90) d = (-d_z, d_y, d_x).
    rot = layouts.cube_from_image(field, "latlong", 16, rotate_y_degrees=90)
    want = np.stack([-d[..., 2], d[..., 1], d[..., 0]], axis=-1)
    assert np.abs(rot - want).max() < 5 * TOL
    flip = layouts.cube_from_image(field, "latlong", 16, flip_u=True)
    assert np.abs(flip - d * np.array([-1, 1, 1])).max() < 5 * TOL
    # The same options on a cross resample it consistently.
    faces = layouts.cube_from_image(field, "latlong", 16)
    cross = layouts.cube_to_cross(faces, "hcross")
    assert np.abs(layouts.cube_from_image(cross, "hcross", rotate_y_degrees=90) - want).max() < 0.05


def test_cube_to_latlong_and_angular() -> None:
    faces = cubegeom.texel_directions(32).astype(np.float32)
    ll = layouts.cube_to_latlong(faces, 128)
    assert ll.shape == (64, 128, 3)
    assert np.abs(ll - _latlong_field(128)).max() < 0.02
    ang = layouts.cube_to_angular(faces, 128)
    inside = np.hypot(*np.meshgrid(np.linspace(-1, 1, 128), np.linspace(-1, 1, 128))) < 0.95
    assert np.abs(ang - _angular_field(128))[inside].max() < 0.02
    assert np.all(ang[0, 0] == 0)  # outside the circle


def test_latlong_file_round_trip(tmp_path: Path) -> None:
    faces = cubegeom.texel_directions(16).astype(np.float32)
    layouts.write_cube(tmp_path / "ll.exr", faces, "latlong")
    back, info = layouts.read_cube(tmp_path / "ll.exr")
    assert info.layout == "latlong" and back.shape == (6, 16, 16, 3)
    assert np.abs(back - faces).max() < 0.03


def test_latlong_solid_angles_and_directions() -> None:
    omega = layouts.latlong_solid_angles(64)
    assert omega.shape == (32, 64) and abs(omega.sum() - 4 * np.pi) < 1e-12
    assert np.allclose(layouts.latlong_directions(64), _latlong_field(64), atol=1e-6)
    d, inside = layouts.angular_directions(64)
    assert np.allclose(d[inside], _angular_field(64)[inside], atol=1e-6)
    u, v = layouts.direction_to_latlong(layouts.latlong_directions(64))
    assert np.allclose(u, ((np.arange(64) + 0.5) / 64)[None, :])
    assert np.allclose(v, ((np.arange(32) + 0.5) / 32)[:, None])


def test_uint8_latlong_stays_uint8() -> None:
    img = np.full((32, 64, 3), 200, np.uint8)
    faces = layouts.cube_from_image(img, "latlong", 8)
    assert faces.dtype == np.uint8 and np.all(faces == 200)


def test_real_probes_load_as_cube_maps() -> None:
    shared = _shared()
    if shared is None:
        pytest.skip(missing_shared("data", "probes"))
    probes = sorted((shared / "data" / "probes").glob("*.exr"))
    if not probes:
        pytest.skip(missing_shared("data", "probes", "*.exr"))
    omega = cubegeom.texel_solid_angles(32)[..., None]
    for p in probes:
        faces, info = layouts.read_cube(p, size=32)
        assert info.layout == "latlong" and info.is_float
        assert faces.shape == (6, 32, 32, 3) and faces.dtype == np.float32
        assert np.all(np.isfinite(faces)) and faces.min() >= 0
        # The filter preserves the mean radiance over the sphere (the clipped suns are single
        # pixels, the worst case for the sub-sampling).
        src = read_image(p).pixels.astype(np.float64)
        w = np.sin(np.pi * (np.arange(src.shape[0]) + 0.5) / src.shape[0])[:, None, None]
        mean_src = (src * w).sum(axis=(0, 1)) / (w.sum() * src.shape[1])
        mean_cube = (faces * omega).sum(axis=(0, 1, 2)) / omega.sum()
        assert np.allclose(mean_cube, mean_src, rtol=0.03), p.name


@pytest.mark.parametrize("ext", ["exr", "png", "hdr"])
def test_the_same_pixels_make_the_same_file(tmp_path: Path, ext: str) -> None:
    """No time stamp in the files ps14 writes (OpenImageIO's EXR writer adds the current
    time unless told not to), so two writes a second apart are byte for byte equal."""
    import time

    pixels = np.linspace(0, 1, 4 * 4 * 3, dtype=np.float32).reshape(4, 4, 3)
    write_image(tmp_path / f"a.{ext}", pixels)
    time.sleep(1.1)
    write_image(tmp_path / f"b.{ext}", pixels)
    assert (tmp_path / f"a.{ext}").read_bytes() == (tmp_path / f"b.{ext}").read_bytes()
