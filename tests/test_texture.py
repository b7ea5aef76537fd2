"""Textures, formats and sampler states: construction, validation, decode, mip generation."""

from __future__ import annotations

import numpy as np
import pytest

from ps14.diagnostics import InputError, PS14Error
from ps14.models import get_model
from ps14.textures.formats import FORMATS, get_format, to_rgba, unit_values
from ps14.textures.sampler import sample
from ps14.textures.texture import SamplerState, Texture, generate_mips, texture_2d, texture_cube, texture_volume

R200 = get_model("r200")
IDEAL = get_model("ideal")
CENTRE = np.array([[0.5, 0.5, 0.0]])


def _point(tex: Texture, model=R200) -> np.ndarray:
    return sample(tex, CENTRE, model)[0]


# -- formats --------------------------------------------------------------------------------------

@pytest.mark.parametrize("name, src, want", [
    ("A8R8G8B8", [10, 20, 30, 40], [10, 20, 30, 40]),
    ("X8R8G8B8", [10, 20, 30], [10, 20, 30, 255]),
    ("R8G8B8", [10, 20, 30], [10, 20, 30, 255]),
    ("L8", [77], [77, 77, 77, 255]),
    ("A8L8", [77, 9], [77, 77, 77, 9]),
    ("A8", [99], [0, 0, 0, 99]),
    ("R5G6B5", [31, 63, 0], [31, 63, 0, 255]),
    ("A1R5G5B5", [1, 2, 3, 1], [1, 2, 3, 1]),
    ("A4R4G4B4", [1, 2, 3, 15], [1, 2, 3, 15]),
    ("V8U8", [-128, 127], [-128, 127, 127, 127]),
    ("Q8W8V8U8", [1, -2, 3, -4], [1, -2, 3, -4]),
])
def test_integer_formats_fill_missing_channels(name: str, src: list[int], want: list[int]) -> None:
    fmt = get_format(name)
    out = to_rgba(fmt, np.array([src], dtype=fmt.dtype))
    assert out.dtype == fmt.dtype
    assert out[0].tolist() == want


@pytest.mark.parametrize("name, src, want", [
    ("R32F", [0.25], [0.25, 1, 1, 1]),
    ("G32R32F", [0.25, -2.0], [0.25, -2.0, 1, 1]),
    ("R16F", [0.1], [float(np.float16(0.1)), 1, 1, 1]),
    ("G16R16F", [0.5, 0.75], [0.5, 0.75, 1, 1]),
    ("A32B32G32R32F", [1.5, 2, 3, 4], [1.5, 2, 3, 4]),
])
def test_float_formats_fill_missing_channels(name: str, src: list[float], want: list[float]) -> None:
    out = to_rgba(get_format(name), np.array([src], dtype=np.float32))
    assert out.dtype == np.float32
    assert np.allclose(out[0], want, rtol=0, atol=0)


def test_unit_values_follow_d3d_unorm_and_snorm() -> None:
    r565 = get_format("R5G6B5")
    assert r565.divisors == (31, 63, 31, 255)
    v = unit_values(r565, np.array([[31, 32, 1, 255]]))
    assert np.allclose(v, [[1.0, 32 / 63, 1 / 31, 1.0]])
    v8 = get_format("V8U8")
    assert unit_values(v8, np.array([[-128, -127, 0, 127]])).tolist() == [[-1.0, -1.0, 0.0, 1.0]]


def test_r5g6b5_keeps_its_bit_widths_in_r200() -> None:
    tex = texture_2d(np.array([[[31, 32, 16]]], dtype=np.uint8), format="R5G6B5")
    q = _point(tex)
    assert q.tolist() == [4096, (2 * 32 * 4096 + 63) // 126, (2 * 16 * 4096 + 31) // 62, 4096]


def test_signed_formats_in_r200_and_swiftshader() -> None:
    tex = texture_2d(np.array([[[-128, 127]], [[64, -64]]], dtype=np.int8))
    assert tex.format == "V8U8"
    coords = np.array([[0.5, 0.25, 0], [0.5, 0.75, 0]])
    q = sample(tex, coords, R200)
    assert q[0].tolist() == [-4096, 4096, 4096, 4096]
    assert q[1].tolist() == [(2 * 64 * 4096 + 127) // 254, -((2 * 64 * 4096 + 127) // 254), 4096, 4096]
    sw = sample(tex, coords, get_model("swiftshader"))
    # Signed byte replicated into a short, then >> 3; missing channels 0x1000.
    assert sw[0].tolist() == [-32640 >> 3, 0x7F7F >> 3, 0x1000, 0x1000]


def test_format_inference_and_errors() -> None:
    assert texture_2d(np.zeros((2, 2, 4), np.uint8)).format == "A8R8G8B8"
    assert texture_2d(np.zeros((2, 2, 3), np.uint8)).format == "X8R8G8B8"
    assert texture_2d(np.zeros((2, 2), np.uint8)).format == "L8"
    assert texture_2d(np.zeros((2, 2, 2), np.uint8)).format == "A8L8"
    assert texture_2d(np.zeros((2, 2, 4), np.float32)).format == "A32B32G32R32F"
    assert texture_2d(np.zeros((2, 2, 4), np.int8)).format == "Q8W8V8U8"
    with pytest.raises(InputError, match="float data"):
        texture_2d(np.zeros((2, 2, 4), np.uint8), format="A32B32G32R32F")
    with pytest.raises(InputError, match="raw integer"):
        texture_2d(np.zeros((2, 2, 4), np.float32), format="A8R8G8B8")
    with pytest.raises(InputError, match=r"\[0, 31\]"):
        texture_2d(np.full((2, 2, 3), 40, np.uint8), format="R5G6B5")
    with pytest.raises(InputError, match="3-channel"):
        texture_2d(np.zeros((2, 2, 3), np.float32))
    with pytest.raises(InputError, match="unknown texture format"):
        texture_2d(np.zeros((2, 2, 4), np.uint8), format="DXT9")
    with pytest.raises(InputError, match="channel"):
        texture_2d(np.zeros((2, 2, 4), np.uint8), format="L8")
    with pytest.raises(InputError):
        texture_2d(np.zeros((2,), np.uint8))
    assert len(FORMATS) >= 20


def test_cube_validation() -> None:
    faces = np.zeros((6, 4, 4, 4), np.uint8)
    tex = texture_cube(faces)
    assert (tex.kind, tex.size, tex.width, tex.height, tex.sampler.address_u) == ("cube", 4, 4, 4, "clamp")
    assert texture_cube(list(faces)).levels[0].shape == (6, 4, 4, 4)
    with pytest.raises(InputError, match="6 faces"):
        texture_cube(list(faces[:5]))
    with pytest.raises(InputError, match="square"):
        texture_cube(np.zeros((6, 4, 2, 4), np.uint8))
    with pytest.raises(InputError, match="same shape"):
        texture_cube([np.zeros((4, 4, 4), np.uint8)] * 5 + [np.zeros((2, 2, 4), np.uint8)])


def test_levels_are_read_only_and_validated() -> None:
    tex = texture_2d(np.zeros((4, 4, 4), np.uint8), mips=True)
    assert [lv.shape for lv in tex.levels] == [(4, 4, 4), (2, 2, 4), (1, 1, 4)]
    assert not tex.levels[0].flags.writeable
    with pytest.raises(InputError, match="half of level"):
        Texture("2d", "A8R8G8B8", (np.zeros((4, 4, 4), np.uint8), np.zeros((3, 2, 4), np.uint8)))
    with pytest.raises(InputError, match="must be uint8"):
        Texture("2d", "A8R8G8B8", (np.zeros((4, 4, 4), np.int32),))


# -- mips -----------------------------------------------------------------------------------------

def test_generate_mips_box_rounds_half_up_and_handles_odd_sizes() -> None:
    a = np.zeros((3, 5, 4), np.uint8)
    a[0, 0] = [1, 2, 3, 255]
    a[0, 1] = [2, 2, 4, 255]
    a[1, 0] = [2, 3, 4, 255]
    a[1, 1] = [2, 3, 4, 255]
    levels = generate_mips(a, "2d")
    assert [lv.shape for lv in levels] == [(3, 5, 4), (1, 2, 4), (1, 1, 4)]
    # (1+2+2+2)/4 = 1.75 -> 2; (2+2+3+3)/4 = 2.5 -> 3 (half up); (3+4+4+4)/4 = 3.75 -> 4; alpha stays.
    assert levels[1][0, 0].tolist() == [2, 3, 4, 255]
    vol = generate_mips(np.arange(2 * 2 * 2 * 4, dtype=np.float32).reshape(2, 2, 2, 4), "volume")
    assert vol[1].shape == (1, 1, 1, 4)
    assert np.allclose(vol[1][0, 0, 0], np.arange(32).reshape(8, 4).mean(axis=0))
    cube = generate_mips(np.zeros((6, 8, 8, 4), np.uint8), "cube")
    assert [lv.shape for lv in cube] == [(6, 8, 8, 4), (6, 4, 4, 4), (6, 2, 2, 4), (6, 1, 1, 4)]


def test_explicit_mip_levels() -> None:
    l0 = np.zeros((4, 4, 4), np.uint8)
    tex = texture_2d(l0, mips=[np.full((2, 2, 4), 9, np.uint8), np.full((1, 1, 4), 7, np.uint8)])
    assert [int(lv[0, 0, 0]) for lv in tex.levels] == [0, 9, 7]
    with pytest.raises(InputError):
        texture_2d(l0, mips=[np.zeros((3, 3, 4), np.uint8)])


def test_volume_texture() -> None:
    vol = texture_volume(np.arange(2 * 2 * 2, dtype=np.uint8).reshape(2, 2, 2, 1) * 30)
    assert (vol.kind, vol.depth, vol.height, vol.width, vol.format) == ("volume", 2, 2, 2, "L8")
    q = sample(vol, np.array([[0.75, 0.25, 0.75]]), IDEAL)
    assert np.allclose(q[0, 0], 5 * 30 / 255)  # slice 1, row 0, column 1 -> value index 5


# -- sampler state --------------------------------------------------------------------------------

def test_sampler_state_parse_and_replace() -> None:
    st = SamplerState.parse("filter:linear,address:clamp,mip:point,lodbias:0.5,border:1;0;0;1")
    assert (st.min_filter, st.mag_filter, st.mip_filter) == ("linear", "linear", "point")
    assert (st.address_u, st.address_v, st.address_w) == ("clamp", "clamp", "clamp")
    assert st.lod_bias == 0.5 and st.border_color == (1.0, 0.0, 0.0, 1.0)
    st2 = SamplerState.parse("u:mirror, maxmip:2, tie:xyz, zerosign:signbit, mag:point", base=st)
    assert (st2.address_u, st2.address_v, st2.max_mip_level, st2.cube_tie) == ("mirror", "clamp", 2, "xyz")
    assert st2.mag_filter == "point" and st2.min_filter == "linear"
    assert st.replace(filter="point").min_filter == "point"
    assert st.replace(address="mirroronce").address_w == "mirroronce"
    with pytest.raises(PS14Error, match="valid keys"):
        SamplerState.parse("filtr:linear")
    with pytest.raises(PS14Error, match="point, linear"):
        SamplerState.parse("filter:cubic")
    with pytest.raises(PS14Error, match="r;g;b;a"):
        SamplerState.parse("border:1;0")
    with pytest.raises(PS14Error, match="unknown sampler field"):
        st.replace(colour=1)
    with pytest.raises(PS14Error):
        SamplerState(address_u="repeat")  # type: ignore[arg-type]


def test_with_sampler_and_constructor_fields() -> None:
    tex = texture_2d(np.zeros((2, 2, 4), np.uint8), filter="linear", address="border",
                     border_color=(1, 1, 1, 1), lod_bias=-1.0)
    assert tex.sampler.address_v == "border" and tex.sampler.lod_bias == -1.0
    t2 = tex.with_sampler(filter="point")
    assert t2.sampler.min_filter == "point" and tex.sampler.min_filter == "linear"
