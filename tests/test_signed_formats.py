"""The signed (bump) texture formats that ps.1.1-1.3 listings read: V8U8, Q8W8V8U8, V16U16 and the
bump-luminance formats X8L8V8U8 and L6V5U5, as 2-D and volume textures, in DDS files and in the
samplers of the r200 and float32 models.

Values: D3D's signed normalisation (Microsoft Learn, "Data Conversion Rules", SNORM -> float: "the
most negative value maps to -1.0 ... as does the value one above it"; D3D9's bump formats follow the
same rule: V8U8 0x80 and 0x81 -> -1.0, 0x7F -> +1.0). The luminance of X8L8V8U8/L6V5U5 is unsigned
(UNORM, v / (2**n - 1)) and lands in the blue channel, where texbeml reads it (Microsoft Learn,
"texbeml - ps").
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np
import pytest

import ps14
from ps14.diagnostics import ShaderError
from ps14.textures import dds
from ps14.textures.formats import get_format, to_rgba, unit_to_codes, unit_values

SIGNED = ("V8U8", "Q8W8V8U8", "V16U16", "X8L8V8U8", "L6V5U5")


def test_bump_luminance_layouts_follow_d3dformat() -> None:
    # DirectXTex DDS.h: DDSPF_L6V5U5 = BUMPLUMINANCE, 16 bits, masks 0x001f, 0x03e0, 0xfc00;
    # DDSPF_X8L8V8U8 = BUMPLUMINANCE, 32 bits, masks 0xff, 0xff00, 0xff0000.
    l6 = dds.FORMATS["L6V5U5"]
    assert (l6.d3dfmt, l6.bits, l6.channels) == (61, 16, ("U", "V", "L"))
    assert dds._mask_fields(l6) == (0x001F, 0x03E0, 0xFC00, 0)
    x8 = dds.FORMATS["X8L8V8U8"]
    assert (x8.d3dfmt, x8.bits, x8.channels) == (62, 32, ("U", "V", "L"))
    assert dds._mask_fields(x8) == (0xFF, 0xFF00, 0xFF0000, 0)
    assert l6.pf_flags == x8.pf_flags == dds.DDPF_BUMPLUMINANCE
    # U, V two's complement; L unsigned.
    assert l6.min_values == (-16, -16, 0) and l6.max_values == (15, 15, 63)
    assert x8.min_values == (-128, -128, 0) and x8.max_values == (127, 127, 255)
    assert x8.dtype == np.int16 and l6.dtype == np.int8


def test_bump_luminance_known_bits() -> None:
    l6 = dds.FORMATS["L6V5U5"]
    # 0xFC10 = L 63, V 0 (bits 5-9), U 0x10 = -16.
    assert l6.unpack(np.array([[0x10, 0xFC]], np.uint8)).tolist() == [[-16, 0, 63]]
    # U 15 (0x0F), V -1 (0x1F << 5 = 0x3E0), L 1 (0x0400): 0x07EF.
    assert l6.pack(np.array([[15, -1, 1]])).tolist() == [[0xEF, 0x07]]
    x8 = dds.FORMATS["X8L8V8U8"]
    # U 0x80 = -128, V 0x7F = 127, L 0xFF = 255, X byte written as ones (as D3DX does).
    assert x8.unpack(np.array([[0x80, 0x7F, 0xFF, 0x00]], np.uint8)).tolist() == [[-128, 127, 255]]
    assert x8.pack(np.array([[-1, 2, 200]])).tolist() == [[0xFF, 0x02, 200, 0xFF]]
    with pytest.raises(ValueError, match=r"channel L must be in \[0, 63\]"):
        l6.pack(np.array([[0, 0, -1]]))


@pytest.mark.parametrize("name, raw, want", [
    # V8U8: 0x80 -> -1 (the most negative code clamps), 0x81 -> -1, 0x7F -> +1; B = A = 1.
    ("V8U8", [-128, 127], [-1.0, 1.0, 1.0, 1.0]),
    ("V8U8", [-127, 0], [-1.0, 0.0, 1.0, 1.0]),
    ("Q8W8V8U8", [-128, 127, 64, -64], [-1.0, 1.0, 64 / 127, -64 / 127]),
    ("V16U16", [-32768, 32767], [-1.0, 1.0, 1.0, 1.0]),
    ("V16U16", [-32767, 16384], [-1.0, 16384 / 32767, 1.0, 1.0]),
    # The luminance formats: L unsigned, in B; A = 1.
    ("X8L8V8U8", [-128, 127, 255], [-1.0, 1.0, 1.0, 1.0]),
    ("X8L8V8U8", [1, -1, 128], [1 / 127, -1 / 127, 128 / 255, 1.0]),
    ("L6V5U5", [-16, 15, 63], [-1.0, 1.0, 1.0, 1.0]),
    ("L6V5U5", [-15, 7, 21], [-1.0, 7 / 15, 21 / 63, 1.0]),
])
def test_signed_values_as_d3d_defines_them(name: str, raw: list[int], want: list[float]) -> None:
    fmt = get_format(name)
    rgba = to_rgba(fmt, np.array([raw], dtype=fmt.dtype))
    assert unit_values(fmt, rgba)[0].tolist() == want


def _level(name: str, shape: tuple[int, ...], seed: int) -> np.ndarray:
    info = dds.FORMATS[name]
    rng = np.random.default_rng(seed)
    return rng.integers(np.array(info.min_values), np.array(info.max_values) + 1,
                        size=(*shape, len(info.channels))).astype(info.dtype)


@pytest.mark.parametrize("name", SIGNED)
@pytest.mark.parametrize("kind", ["2d", "volume"])
def test_signed_dds_round_trip_through_load_texture(tmp_path: Path, name: str, kind: str) -> None:
    shapes = [(4, 8), (2, 4)] if kind == "2d" else [(4, 4, 2), (2, 2, 1)]
    levels = [_level(name, s, k) for k, s in enumerate(shapes)]
    path = tmp_path / f"{name}.dds"
    dds.write_dds(path, dds.DdsData(kind, name, levels))  # type: ignore[arg-type]
    tex = ps14.load_texture(path, filter="point")
    assert tex.format == name and tex.kind == kind and tex.mip_count == 2
    fmt = get_format(name)
    for a, b in zip(levels, tex.levels, strict=True):
        assert np.array_equal(to_rgba(fmt, a), b)
    # And the file the reader saw is what the writer wrote, bit for bit, header included.
    again = tmp_path / "again.dds"
    dds.write_dds(again, dds.read_dds(path))
    assert again.read_bytes() == path.read_bytes()


def _all_codes(name: str) -> np.ndarray:
    """Every raw code of each channel (a sample of 1,000 per channel for the 16-bit V16U16)."""
    info = dds.FORMATS[name]
    spans = [np.arange(lo, hi + 1) for lo, hi in zip(info.min_values, info.max_values, strict=True)]
    n = max(len(v) for v in spans)
    cols = [np.resize(v, n) if len(v) <= 1000 else np.resize(np.linspace(v[0], v[-1], 1000).round(), n)
            for v in spans]
    return np.stack(cols, axis=-1).astype(info.dtype)


@pytest.mark.parametrize("name", SIGNED)
def test_unit_to_codes_inverts_the_decoding(name: str) -> None:
    # Quantising what a reader decodes gives the codes back, bit for bit, through float32 as
    # ``ps14 texture convert`` carries them, except the most negative code of a signed channel,
    # which means -1 as the code above it does and comes back as that one.
    codes = _all_codes(name)
    fmt = get_format(name)
    rgba = unit_values(fmt, to_rgba(fmt, codes)).astype(np.float32)
    source = rgba[..., [{"U": 0, "V": 1, "W": 2, "Q": 3, "L": 2}[c] for c in fmt.source]]
    info = dds.FORMATS[name]
    want = np.maximum(codes, [-m if s else 0 for m, s in zip(info.max_values, info.channel_signed, strict=True)])
    got = unit_to_codes(name, source)
    assert got.dtype == info.dtype
    np.testing.assert_array_equal(got, want)


def test_unit_to_codes_clamps_and_rounds() -> None:
    x = np.array([[1.5, -2.0], [0.5, -0.5], [np.nan, 1 / 254], [-np.inf, np.inf]])
    assert unit_to_codes("V8U8", x).tolist() == [[127, -127], [64, -64], [0, 0], [-127, 127]]
    # L is unsigned: clamped to [0, 1] and scaled by 2**n - 1 (63 for L6V5U5's six bits).
    assert unit_to_codes("L6V5U5", np.array([[-1.0, 1.0, -0.5], [0.2, 0.2, 0.5]])).tolist() == [
        [-15, 15, 0], [3, 3, 32]]


def test_bump_luminance_dds_header_bits(tmp_path: Path) -> None:
    path = tmp_path / "x.dds"
    dds.write_dds(path, dds.DdsData("2d", "X8L8V8U8", [_level("X8L8V8U8", (2, 2), 0)]))
    data = path.read_bytes()
    flags = struct.unpack_from("<I", data, 80)[0]
    bits, r, g, b, a = struct.unpack_from("<5I", data, 88)
    assert flags == dds.DDPF_BUMPLUMINANCE and (bits, r, g, b, a) == (32, 0xFF, 0xFF00, 0xFF0000, 0)


def _texel(tex: ps14.Texture, profile: str, engine: str, coords: tuple[float, ...]) -> tuple[float, ...]:
    res = ps14.run_pixel("ps.1.4\ntexld r0, t0", profile=profile, engine=engine, textures={0: tex}, t0=coords)
    return res.registers["r0"]


@pytest.mark.parametrize("profile", ["r200", "float32"])
@pytest.mark.parametrize("engine", ["reference", "numpy"])
def test_signed_texels_read_in_a_shader(profile: str, engine: str) -> None:
    # 2-D X8L8V8U8 and a volume of L6V5U5, point-sampled at a texel centre.
    x8 = ps14.texture_2d(np.array([[[-128, 127, 255], [64, -64, 128]]], dtype=np.int16), format="X8L8V8U8")
    got = _texel(x8, profile, engine, (0.75, 0.5, 0, 1))
    one = 4096 if profile == "r200" else None
    want = [64 / 127, -64 / 127, 128 / 255, 1.0]
    if one is not None:
        want = [np.rint(w * one) / one for w in want]
    assert np.allclose(got, want, rtol=0, atol=0 if one else 1e-7)
    assert _texel(x8, profile, engine, (0.25, 0.5, 0, 1)) == (-1.0, 1.0, 1.0, 1.0)
    vol = ps14.texture_volume(np.array([[[[-16, 15, 63]]], [[[3, -3, 21]]]], dtype=np.int8), format="L6V5U5")
    assert vol.kind == "volume"
    assert _texel(vol, profile, engine, (0.5, 0.5, 0.25, 1)) == (-1.0, 1.0, 1.0, 1.0)
    got = _texel(vol, profile, engine, (0.5, 0.5, 0.75, 1))
    want = [3 / 15, -3 / 15, 21 / 63, 1.0]
    if one is not None:
        want = [np.rint(w * one) / one for w in want]
    assert np.allclose(got, want, rtol=0, atol=0 if one else 1e-7)


def test_swiftshader_sampler_refuses_bump_luminance_formats() -> None:
    x8 = ps14.texture_2d(np.zeros((2, 2, 3), dtype=np.int16), format="X8L8V8U8")
    with pytest.raises(ShaderError, match="swiftshader model's sampler does not decode X8L8V8U8"):
        ps14.run_pixel("ps.1.4\ntexld r0, t0", profile="swiftshader", textures={0: x8}, t0=(0.5, 0.5))
