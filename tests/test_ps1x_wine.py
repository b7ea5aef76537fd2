"""Wine's d3d8/d3d9 visual tests of ps_1_1-1_3 reproduced through ps14.run / ps14.run_pixel.

Each test names the Wine test function it follows (``dlls/d3d9/tests/visual.c`` or
``dlls/d3d8/tests/visual.c``). Shaders given there as bytecode are decoded from the same tokens;
the pixels Wine reads are run as a batch of their interpolated inputs (a pixel centre of a quad
whose vertices carry the test's texture coordinates); the colours are compared as Wine compares
them (``color_match`` with its tolerance on r, g, b; the X channel is masked off) in the ``r200``
and ``float32`` models and the reference and numpy engines. Where a test's data could not be read
in full, the docstring says which part is Wine's and which is ours.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pytest

import ps14
from ps14.diagnostics import ShaderError

PROFILES = ("r200", "float32")
ENGINES = ("reference", "numpy")


def color_match(rgba8: Any, expected: int, max_diff: int) -> bool:
    """Wine's ``color_match`` on r, g, b (``getPixelColor`` masks the X channel off)."""
    want = np.array([(expected >> 16) & 0xFF, (expected >> 8) & 0xFF, expected & 0xFF])
    return bool(np.all(np.abs(np.asarray(rgba8, dtype=np.int64)[..., :3] - want) <= max_diff))


def shader(tokens: Sequence[int]) -> ps14.Shader:
    s = ps14.Shader.from_bytecode(list(tokens))
    assert s.valid, s.diagnostics
    return s


# -- texbem_test (d3d9 visual.c) -----------------------------------------------------------------

TEXBEM_SHADER = (
    0xffff0101,                          # ps_1_1
    0x00000042, 0xb00f0000,              # tex t0
    0x00000043, 0xb00f0001, 0xb0e40000,  # texbem t1, t0
    0x00000001, 0x800f0000, 0xb0e40001,  # mov r0, t1
    0x0000ffff)


def _texbem_textures() -> dict[int, ps14.Texture]:
    # Texture 0: a V8U8 displacement map pointing away from the centre, parallel to the closest
    # axis; texture 1: black with a white spot at texels 63-65 (both 128x128, point, clamp).
    words = np.empty((128, 128), dtype=np.int64)
    for y in range(128):
        for x in range(128):
            if abs(x - 64) > abs(y - 64):
                words[y, x] = 0xC000 if x < 64 else 0x4000
            else:
                words[y, x] = 0x0040 if y < 64 else 0x00C0
    uv = np.stack([words & 0xFF, words >> 8], axis=-1)
    uv = np.where(uv > 127, uv - 256, uv).astype(np.int8)
    spot = np.zeros((128, 128, 4), np.uint8)
    spot[..., 3] = 255
    spot[63:66, 63:66] = 255
    return {0: ps14.texture_2d(uv, format="V8U8", filter="point", address="clamp"),
            1: ps14.texture_2d(spot, filter="point", address="clamp")}


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("projected", [False, True])
def test_wine_texbem_test(profile: str, engine: str, projected: bool) -> None:
    # The 128x128-pixel quad (-+128/640, -+128/480 in NDC) is centred at (320, 240) with texture
    # coordinates 0..1 (v up, as the vertices have it); Wine reads (320 -+ 32, 240) and
    # (320, 240 -+ 32), expecting white: the displacement times BUMPENVMAT (0, 0.5, -0.5, 0) of
    # stage 1 lands on the spot. The second pass sets D3DTTFF_COUNT4 | PROJECTED on stage 1 with
    # coordinates (128 u, 128 v, 0, 128): the same.
    pixels = [(320 - 32, 240), (320 + 32, 240), (320, 240 - 32), (320, 240 + 32)]
    uv = np.array([((x + 0.5 - 256) / 128, (304 - (y + 0.5)) / 128) for x, y in pixels])
    t0 = np.concatenate([uv, np.zeros((4, 1)), np.ones((4, 1))], axis=1)
    t1 = np.concatenate([uv * 128, np.zeros((4, 1)), np.full((4, 1), 128.0)], axis=1) if projected else t0
    tex = _texbem_textures()
    run = ps14.run(shader(TEXBEM_SHADER), {"t0": t0, "t1": t1}, textures=tex, bump={1: (0.0, 0.5, -0.5, 0.0)},
                   profile=profile, engine=engine, projected={1: 4} if projected else None)  # type: ignore[arg-type]
    for k in range(4):
        assert color_match(run.rgba8[k], 0x00FFFFFF, 0), (pixels[k], run.rgba8[k])
    # (Ours:) without the bump matrix the same pixels miss the spot, so the test can fail.
    flat = ps14.run(shader(TEXBEM_SHADER), {"t0": t0, "t1": t1}, textures=tex, profile=profile,
                    engine=engine, projected={1: 4} if projected else None)  # type: ignore[arg-type]
    assert all(color_match(flat.rgba8[k], 0x00000000, 0) for k in range(4))


# -- cnd_test (d3d8 visual.c) ---------------------------------------------------------------------

_DEF_C0 = (0x00000051, 0xA00F0000, 0x3F800000, 0, 0, 0)                       # def c0, 1, 0, 0, 0
_DEF_C3 = (0x00000051, 0xA00F0003, 0x3F000000, 0x3F000000, 0x3F000000, 0)     # def c3, 0.5, 0.5, 0.5, 0
_TEXCOORD_MOV = (0x00000040, 0xB00F0000,                                      # texcoord t0
                 0x00000001, 0x800F0000, 0xB0E40000)                          # mov r0, t0
_PLAIN_BODY = (0x00000008, 0x800F0001, 0x80E40000, 0xA0E40000,                # dp3 r1, r0, c0
               0x00000001, 0x80080000, 0x80FF0001,                            # mov r0.a, r1.a
               0x00000050, 0x800F0000, 0x80FF0000, 0xA0E40001, 0xA0E40002)    # cnd r0, r0.a, c1, c2
_SCALE = (0x00000003, 0x800F0000, 0x80E40000, 0xA0E40003,                     # sub r0, r0, c3
          0x00000002, 0x800F0001, 0xA0E40000, 0xA0E40000,                     # add r1, c0, c0
          0x00000008, 0x800F0001, 0x80E40000, 0x80E40001)                     # dp3 r1, r0, r1
_COISSUE = (0x00000001, 0x80080000, 0x80FF0001,                               # mov r0.a, r1.a
            0x40000050, 0x80070000, 0x80FF0000, 0xA0E40001, 0xA0E40002)       # +cnd r0.xyz, r0.a, c1, c2
_COISSUE_2 = (0x00000001, 0x800F0000, 0x80E40001,                             # mov r0, r1
              0x00000001, 0x80070000, 0x80FF0001,                             # mov r0.xyz, r1.a
              0x40000050, 0x80080000, 0x80FF0000, 0xA0E40001, 0xA0E40002,     # +cnd r0.a, r0.a, c1, c2
              0x00000001, 0x80070000, 0x80FF0000)                             # mov r0.xyz, r0.a


def _cnd_shader(minor: int, body: tuple[int, ...]) -> ps14.Shader:
    defs = _DEF_C0 if body == _PLAIN_BODY else _DEF_C0 + _DEF_C3
    return shader((0xFFFF0100 | minor, *defs, *_TEXCOORD_MOV, *body, 0x0000FFFF))


def _cnd_inputs(xs: Sequence[int]) -> dict[str, Any]:
    # A quarter-screen quad (320 pixels wide) with u = 0 .. 1 across it (the D3DFVF_TEX1 vertices
    # of quad1-quad3: u follows x, v and w = 1 - v follow y; only u reaches the result).
    u = np.array([(x % 320 + 0.5) / 320 for x in xs])
    return {"t0": np.stack([u, np.full_like(u, 0.5), np.full_like(u, 0.5), np.ones_like(u)], axis=-1)}


@pytest.mark.parametrize("minor", [1, 2, 3])
@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("engine", ENGINES)
def test_wine_d3d8_cnd_test(minor: int, profile: str, engine: str) -> None:
    # 1.1-1.3: r0.a = t0.u; cnd r0, r0.a, c1, c2 sets all components from the .a comparison.
    # Wine reads x = 158 / 162 of the quad (478 / 482 on the right half): white, then black.
    run = ps14.run(_cnd_shader(minor, _PLAIN_BODY), _cnd_inputs([158, 162]),
                   {"c1": (0, 0, 0, 0), "c2": (1, 1, 1, 1)}, profile=profile, engine=engine)  # type: ignore[arg-type]
    assert color_match(run.rgba8[0], 0x00FFFFFF, 0)
    assert color_match(run.rgba8[1], 0x00000000, 1)
    # Co-issued on .rgb: "c1 is always selected" (the pair reads r0.a as it was before it: 1.0).
    c_coi = {"c1": (0, 1, 0, 0), "c2": (1, 0, 1, 1)}
    run = ps14.run(_cnd_shader(minor, _SCALE + _COISSUE), _cnd_inputs([158, 162]), c_coi, profile=profile,
                   engine=engine)  # type: ignore[arg-type]
    assert all(color_match(run.rgba8[k], 0x0000FF00, 1) for k in range(2))
    # Co-issued on .a: "works as expected": x = 238 white, 242 black (r0.a = 2 (u - 0.5) against 0.5).
    run = ps14.run(_cnd_shader(minor, _SCALE + _COISSUE_2), _cnd_inputs([238, 242]), c_coi, profile=profile,
                   engine=engine)  # type: ignore[arg-type]
    assert color_match(run.rgba8[0], 0x00FFFFFF, 1)
    assert color_match(run.rgba8[1], 0x00000000, 1)


# -- constant_clamp_ps_test (d3d9 visual.c) ---------------------------------------------------------

@pytest.mark.parametrize("minor", [1, 2, 3, 4])
@pytest.mark.parametrize("profile", PROFILES)
def test_wine_constant_clamp_ps_test(minor: int, profile: str) -> None:
    # Wine's ps_1_4 shader: def c2, -0.5, 1.25, 2, 1; mov r1, c1; add r0, r1, c2, with
    # c1 = (1.25, -0.5, -1.5, 1) set at run time; ps_1_x constants, def ones included, are
    # clamped to [-1, 1]: 0x00808000 (unclamped, ps_2_0: 0x00bfbf80). The same instructions in
    # ps.1.1-1.3 (ours: the test's ps_1_1-1_3 shaders were not read).
    tokens = (0xFFFF0100 | minor, 0x00000051, 0xA00F0002, 0xBF000000, 0x3FA00000, 0x40000000, 0x3F800000,
              0x00000001, 0x800F0001, 0xA0E40001, 0x00000002, 0x800F0000, 0x80E40001, 0xA0E40002, 0x0000FFFF)
    for engine in ENGINES:
        got = ps14.run_pixel(shader(tokens), profile=profile, engine=engine,  # type: ignore[arg-type]
                             c1=(1.25, -0.5, -1.5, 1.0))
        assert color_match(got.rgba8, 0x00808000, 1), got.rgba8
        assert not color_match(got.rgba8, 0x00BFBF80, 1)


# -- texkill_test (d3d9 visual.c) -------------------------------------------------------------------

@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("engine", ENGINES)
def test_wine_texkill_test(profile: str, engine: str) -> None:
    # What Wine's texkill_test checks of ps_1_1 "texkill t0": a pixel is discarded when any of its
    # texture coordinates' x, y, z is negative (not w), the others draw. Coordinates are ours.
    text = "ps.1.1\ntexkill t0\nmov r0, c0\n"
    t0 = np.array([[0.1, 0.2, 0.3, -1.0], [-0.1, 0.2, 0.3, 1.0], [0.1, -1e-6, 0.3, 1.0], [0.1, 0.2, -5.0, 1.0],
                   [0.0, 0.0, 0.0, 0.0]])
    run = ps14.run(text, {"t0": t0}, {"c0": (0, 1, 0, 1)}, profile=profile, engine=engine)  # type: ignore[arg-type]
    assert run.killed.tolist() == [False, True, True, True, False]
    assert color_match(run.rgba8[0], 0x0000FF00, 0) and color_match(run.rgba8[1], 0x00000000, 0)


# -- texture_transform_flags_test (d3d9 visual.c): projected tex --------------------------------------

@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("engine", ENGINES)
def test_wine_projected_tex(profile: str, engine: str) -> None:
    # D3DTTFF_COUNT3 | PROJECTED divides (x, y) by z, COUNT4 | PROJECTED by w before the lookup
    # (D3D9 "D3DTEXTURETRANSFORMFLAGS"; Wine's texture_transform_flags_test draws the same image
    # with coordinates (x z, y z, z) projected as with (x, y)). Texture: four coloured quadrants.
    quads = np.zeros((2, 2, 4), np.uint8)
    quads[0, 0], quads[0, 1], quads[1, 0], quads[1, 1] = (255, 0, 0, 255), (0, 255, 0, 255), (0, 0, 255, 255), \
        (255, 255, 255, 255)
    tex = {0: ps14.texture_2d(quads, filter="point", address="clamp")}
    text = "ps.1.1\ntex t0\nmov r0, t0\n"
    uv = np.array([[0.25, 0.25], [0.75, 0.25], [0.25, 0.75], [0.75, 0.75]])
    want = [0x00FF0000, 0x0000FF00, 0x000000FF, 0x00FFFFFF]
    for count, scale in ((3, 4.0), (4, 0.5)):
        t0 = np.concatenate([uv * scale, np.full((4, 1), scale if count == 3 else 7.0),
                             np.full((4, 1), scale if count == 4 else 7.0)], axis=1)
        run = ps14.run(text, {"t0": t0}, textures=tex, profile=profile, engine=engine,  # type: ignore[arg-type]
                       projected={0: count})
        assert all(color_match(run.rgba8[k], want[k], 0) for k in range(4)), (count, run.rgba8)
        plain = ps14.run(text, {"t0": t0}, textures=tex, profile=profile, engine=engine)  # type: ignore[arg-type]
        assert not all(color_match(plain.rgba8[k], want[k], 0) for k in range(4))


def test_projected_needs_a_ps1x_listing() -> None:
    with pytest.raises(ShaderError, match="projected= applies to ps.1.1-1.3"):
        ps14.run_pixel("ps.1.4\ntexld r0, t0", textures={0: ps14.texture_2d(np.zeros((2, 2, 4), np.uint8))},
                       projected={0: 4}, t0=(0.5, 0.5))
    with pytest.raises(ShaderError, match="D3DTTFF_COUNTn"):
        ps14.run_pixel("ps.1.1\ntex t0\nmov r0, t0", textures={0: ps14.texture_2d(np.zeros((2, 2, 4), np.uint8))},
                       projected={0: 2}, t0=(0.5, 0.5))


# -- test_signed_formats (d3d9 visual.c) --------------------------------------------------------------

@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("engine", ENGINES)
def test_wine_signed_formats(profile: str, engine: str) -> None:
    # What Wine's test_signed_formats checks with a ps_1_1 "tex t0": signed texels reach the
    # shader in [-1, 1] (a negative component is written as 0 by the framebuffer, so the test
    # reads them through _bx2-free arithmetic: here r0 = t0 * 0.5 + 0.5), V8U8's missing B and A
    # read 1. Texel values are ours: 0x80 -> -1, 0x7f -> +1, 0 -> 0.
    text = "ps.1.1\ndef c0, 0.5, 0.5, 0.5, 0.5\ntex t0\nmad r0, t0, c0, c0\n"
    texel = np.array([[[-128, 127], [0, 64]]], dtype=np.int8)
    tex = {0: ps14.texture_2d(texel, format="V8U8", filter="point")}
    run = ps14.run(text, {"t0": np.array([[0.25, 0.5], [0.75, 0.5]])}, textures=tex, profile=profile,
                   engine=engine)  # type: ignore[arg-type]
    assert color_match(run.rgba8[0], 0x0000FFFF, 1)
    assert color_match(run.rgba8[1], 0x0080C0FF, 1)
    x8 = np.array([[[-128, 127, 255]]], dtype=np.int16)
    run = ps14.run(text, {"t0": np.array([[0.5, 0.5]])},
                   textures={0: ps14.texture_2d(x8, format="X8L8V8U8", filter="point")}, profile=profile,
                   engine=engine)  # type: ignore[arg-type]
    assert color_match(run.rgba8[0], 0x0000FFFF, 1)  # U -1, V +1, L 1.0 (unsigned: 1 * 0.5 + 0.5)


# -- test_color_clamping (d3d9 visual.c) --------------------------------------------------------------

@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("engine", ENGINES)
def test_wine_color_clamping(profile: str, engine: str) -> None:
    # What Wine's test_color_clamping checks of ps_1_x: the colour inputs are clamped to [0, 1]
    # before the shader, intermediates keep values beyond 1 (range [-8, 8] on r200; float32 clamps
    # there too), and the output is clamped to [0, 1]. Values are ours.
    text = "ps.1.1\nmov_x4 r1, v0\nsub r0, r1, c0\n"
    got = ps14.run_pixel(text, profile=profile, engine=engine,  # type: ignore[arg-type]
                         v0=(2.0, 1.0, -1.0, 1.0), c0=(1.0, 1.0, 0.0, 0.0))
    # v0 -> (1, 1, 0, 1); x4 -> (4, 4, 0, 4), kept; minus c0 -> (3, 3, 0, 4) -> clamped output.
    assert got.registers["r1"] == (4.0, 4.0, 0.0, 4.0)
    assert got.registers["r0"] == (3.0, 3.0, 0.0, 4.0)
    assert color_match(got.rgba8, 0x00FFFF00, 0) and got.rgba8[3] == 255
