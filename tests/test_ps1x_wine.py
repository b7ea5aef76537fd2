"""Wine's d3d8/d3d9 visual tests of ps_1_1-1_3 reproduced through ps14.run / ps14.run_pixel.

Each test names the Wine test function it follows (``dlls/d3d9/tests/visual.c`` at commit
2d5d34951bf40bbdc6076c1d6e329adc9f36c058, or ``dlls/d3d8/tests/visual.c``). Shaders given there as
bytecode are decoded from the same tokens; the pixels Wine reads are run as a batch of their
interpolated inputs (a pixel centre of a quad whose vertices carry the test's texture
coordinates); the colours are compared as Wine compares
them (``color_match`` with its tolerance on r, g, b; the X channel is masked off) in the ``r200``
and ``float32`` models and the reference and numpy engines. Where ps14 departs from Wine's
expectation, or Wine has no ps_1_x test of a rule, the docstring says so and why.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any

import numpy as np
import pytest

import ps14
from ps14.diagnostics import ShaderError
from ps14.models.fixed import R200
from ps14.textures import dds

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
DOUBLE_TEXBEM_SHADER = (
    0xffff0103,                                      # ps_1_3
    0x00000042, 0xb00f0000,                          # tex t0
    0x00000043, 0xb00f0001, 0xb0e40000,              # texbem t1, t0
    0x00000042, 0xb00f0002,                          # tex t2
    0x00000043, 0xb00f0003, 0xb0e40002,              # texbem t3, t2
    0x00000002, 0x800f0000, 0xb0e40001, 0xb0e40003,  # add r0, t1, t3
    0x0000ffff)


def _texbem_textures() -> dict[int, ps14.Texture]:
    # generate_bumpmap_textures: stage 0 a 128x128 V8U8 displacement map pointing away from the
    # centre, parallel to the closest axis; stage 1 a 128x128 A8R8G8B8 ramp (R = 2 x, G = 2 y);
    # both point-filtered and clamped. Row 0 is v = 0.
    y, x = np.mgrid[0:128, 0:128]
    horiz = np.abs(x - 64) > np.abs(y - 64)
    words = np.where(horiz, np.where(x < 64, 0xC000, 0x4000), np.where(y < 64, 0x0040, 0x00C0))
    uv = np.stack([words & 0xFF, words >> 8], axis=-1)
    uv = np.where(uv > 127, uv - 256, uv).astype(np.int8)
    ramp = np.stack([2 * x, 2 * y, np.zeros_like(x), np.full_like(x, 255)], axis=-1).astype(np.uint8)
    return {0: ps14.texture_2d(uv, format="V8U8", filter="point", address="clamp"),
            1: ps14.texture_2d(ramp, filter="point", address="clamp")}


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("engine", ENGINES)
@pytest.mark.parametrize("projected", [False, True])
def test_wine_texbem_test(profile: str, engine: str, projected: bool) -> None:
    """Wine ``texbem_test`` (dlls/d3d9/tests/visual.c, commit 2d5d34951bf40bbdc6076c1d6e329adc9f36c058),
    its ps_1_1 ``tex t0; texbem t1, t0; mov r0, t1`` passes: a full-screen quad with t0 = t1 = (u, v)
    = 0..1 (v up), BUMPENVMAT (0, 0.5, -0.5, 0) on stage 1; the second pass sets D3DTTFF_COUNT4 |
    PROJECTED on stage 1 with t1 = (128 u, 128 v, 0, 128). At (160, 240), (480, 240), (320, 120) and
    (320, 360) the displacement lands on the middle of the ramp: 0x007e8000 within 4 (WARP's
    transposed-matrix results are Wine's ``broken``)."""
    pixels = [(160, 240), (480, 240), (320, 120), (320, 360)]
    uv = np.array([((x + 0.5) / 640, 1 - (y + 0.5) / 480) for x, y in pixels])
    t0 = np.concatenate([uv, np.zeros((4, 1)), np.ones((4, 1))], axis=1)
    t1 = np.concatenate([uv * 128, np.zeros((4, 1)), np.full((4, 1), 128.0)], axis=1) if projected else t0
    tex = _texbem_textures()
    proj = {1: 4} if projected else None
    run = ps14.run(shader(TEXBEM_SHADER), {"t0": t0, "t1": t1}, textures=tex, bump={1: (0.0, 0.5, -0.5, 0.0)},
                   profile=profile, engine=engine, projected=proj)  # type: ignore[arg-type]
    for k in range(4):
        assert color_match(run.rgba8[k], 0x007E8000, 4), (pixels[k], run.rgba8[k])
    # (Ours:) without the bump matrix the same pixels read the ramp at their own (u, v), 0x40 or
    # 0xc0 away in one channel, so the test can fail.
    flat = ps14.run(shader(TEXBEM_SHADER), {"t0": t0, "t1": t1}, textures=tex, profile=profile,
                    engine=engine, projected=proj)  # type: ignore[arg-type]
    assert not any(color_match(flat.rgba8[k], 0x007E8000, 4) for k in range(4))


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("engine", ENGINES)
def test_wine_texbem_test_double(profile: str, engine: str) -> None:
    """Wine ``texbem_test`` (dlls/d3d9/tests/visual.c, commit 2d5d34951bf40bbdc6076c1d6e329adc9f36c058),
    its "double texbem" ps_1_3 pass: 1x1 V8U8 maps (-1/8, 1/8) * 127 on stage 0 and (-2/8, -4/8) * 127
    on stage 2 (C truncation: (-15, 15), (-31, -63)), an 8x8 A8R8G8B8 texture on stages 1 and 3 with
    red at texel (6, 4) and green at (1, 2) on blue, BUMPENVMAT (-1, 0, 2, 0) on stage 1 and (1.5, 0,
    0, 0.5) on stage 3, t1 = t3 = (0.5, 0.5), all clamped: red + green, 0x00ffff00 within 1 at
    (320, 240) (WARP's transposed matrix gives 0x0000ffff, Wine's ``broken``)."""
    grid = np.zeros((8, 8, 4), np.uint8)
    grid[..., 2] = 255
    grid[4, 6] = (255, 0, 0, 0)
    grid[2, 1] = (0, 255, 0, 0)
    tex = {0: ps14.texture_2d(np.array([[[-15, 15]]], np.int8), format="V8U8", filter="point", address="clamp"),
           1: ps14.texture_2d(grid, format="A8R8G8B8", filter="point", address="clamp"),
           2: ps14.texture_2d(np.array([[[-31, -63]]], np.int8), format="V8U8", filter="point", address="clamp"),
           3: ps14.texture_2d(grid, format="A8R8G8B8", filter="point", address="clamp")}
    half = (0.5, 0.5, 0.0, 1.0)
    zero = (0.0, 0.0, 0.0, 1.0)
    got = ps14.run_pixel(shader(DOUBLE_TEXBEM_SHADER), textures=tex, profile=profile, engine=engine,  # type: ignore[arg-type]
                         bump={1: (-1.0, 0.0, 2.0, 0.0), 3: (1.5, 0.0, 0.0, 0.5)},
                         t0=zero, t1=half, t2=zero, t3=half)
    assert color_match(got.rgba8, 0x00FFFF00, 1), got.rgba8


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
    """Wine ``cnd_test``, its ps_1_1, ps_1_2 and ps_1_3 shaders, plain and both co-issue variants
    (dlls/d3d8/tests/visual.c; checked against dlls/d3d9/tests/visual.c at commit
    2d5d34951bf40bbdc6076c1d6e329adc9f36c058, whose cnd_test has the same tokens, quads, constants
    and probes: x = 158 / 162 of each 320-pixel quad, 238 / 242 for the .a co-issue pass). The
    .rgb co-issue pass also accepts 0x00ff00ff (the Win7 Nvidia driver always selecting c2) and the
    .a pass black at 238 (WARP) as ``broken``; ps14 gives Wine's main results."""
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

_CLAMP_BODY = (0x00000001, 0x800f0001, 0xa0e40001,              # mov r1, c1
               0x00000002, 0x800f0000, 0x80e40001, 0xa0e40002,  # add r0, r1, c2
               0x0000ffff)
_CLAMP_DEF_C2 = (0x00000051, 0xa00f0002, 0xbf000000, 0x3fa00000, 0x40000000, 0x3f800000)  # def c2, -0.5, 1.25, 2, 1
CLAMP_C1 = (1.25, -0.5, -1.5, 1.0)
CLAMP_C2 = (-0.5, 1.25, 2.0, 1.0)


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("engine", ENGINES)
def test_wine_constant_clamp_ps_test(profile: str, engine: str) -> None:
    """Wine ``constant_clamp_ps_test`` (dlls/d3d9/tests/visual.c, commit
    2d5d34951bf40bbdc6076c1d6e329adc9f36c058): ``mov r1, c1; add r0, r1, c2`` with c1 = (1.25, -0.5,
    -1.5, 1) and c2 = (-0.5, 1.25, 2, 1) set by SetPixelShaderConstantF for its ps_1_1 and ps_1_2
    shaders, and c2 a ``def`` in its ps_1_4 one: ps_1_x constants, def ones included, are clamped to
    [-1, 1], so all give 0x00808000 (slop 1); the unclamped ps_2_0 result is 0x00bfbf80. Wine skips
    ps_1_3 ("1.2 and 1.4 shaders behave the same"); the ps_1_3 runs and the def form in ps.1.1-1.3
    are ours."""
    for minor, defs, consts in ((1, (), {"c1": CLAMP_C1, "c2": CLAMP_C2}), (2, (), {"c1": CLAMP_C1, "c2": CLAMP_C2}),
                                (4, _CLAMP_DEF_C2, {"c1": CLAMP_C1}),
                                (1, _CLAMP_DEF_C2, {"c1": CLAMP_C1}), (3, _CLAMP_DEF_C2, {"c1": CLAMP_C1}),
                                (3, (), {"c1": CLAMP_C1, "c2": CLAMP_C2})):
        got = ps14.run_pixel(shader((0xFFFF0100 | minor, *defs, *_CLAMP_BODY)), profile=profile,  # type: ignore[arg-type]
                             engine=engine, **consts)
        assert color_match(got.rgba8, 0x00808000, 1), (minor, defs, got.rgba8)
        assert not color_match(got.rgba8, 0x00BFBF80, 1)


# -- texkill_test (d3d9 visual.c) -------------------------------------------------------------------

TEXKILL_SHADER_11 = (
    0xffff0101,                                                             # ps_1_1
    0x00000051, 0xa00f0000, 0x3f800000, 0x00000000, 0x00000000, 0x3f800000, # def c0, 1.0, 0.0, 0.0, 1.0
    0x00000041, 0xb00f0000,                                                 # texkill t0
    0x00000001, 0x800f0000, 0xa0e40000,                                     # mov r0, c0
    0x0000ffff)

#: Wine's probes of the ps_1_1 pass: (x, y) -> drawn (red 0x00ff0000) or killed (the clear colour
#: 0x0000ff00 shows).
TEXKILL_PROBES = {
    (63, 46): False, (66, 46): False, (63, 49): False, (66, 49): True,
    (578, 46): False, (575, 46): False, (578, 49): False, (575, 49): True,
    (63, 430): False, (63, 433): False, (66, 433): True, (66, 430): True,
    (578, 430): False, (578, 433): False, (575, 433): True, (575, 430): True,
}


def _texkill_t0(x: int, y: int) -> tuple[float, float, float, float]:
    # The full-screen quad's D3DFVF_TEXCOORDSIZE4 coordinates (vertex order (-1,-1), (-1,1), (1,-1),
    # (1,1) in NDC): x = -0.1 -> 0.9 left to right, y = 0.9 -> -0.1 left to right, z = 0.9 -> -0.1
    # bottom to top, w = -0.1 -> 0.9 bottom to top; each is linear in the position, so its value at a
    # pixel centre (NDC X = (x + 0.5) / 320 - 1, Y = 1 - (y + 0.5) / 240) is exact.
    ndc_x, ndc_y = (x + 0.5) / 320 - 1, 1 - (y + 0.5) / 240
    return (0.4 + 0.5 * ndc_x, 0.4 - 0.5 * ndc_x, 0.4 - 0.5 * ndc_y, 0.4 + 0.5 * ndc_y)


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("engine", ENGINES)
def test_wine_texkill_test(profile: str, engine: str) -> None:
    """Wine ``texkill_test`` (dlls/d3d9/tests/visual.c, commit 2d5d34951bf40bbdc6076c1d6e329adc9f36c058),
    its ps_1_1 pass: ``texkill t0`` discards a pixel when t0's x, y or z is negative, not w — the pixels
    near the bottom corners (66, 433) and (575, 433), where only w < 0, still draw red (the ps_2_0
    pass of the same test, which also tests w, expects them killed). Wine compares with ``==``."""
    pts = list(TEXKILL_PROBES)
    t0 = np.array([_texkill_t0(x, y) for x, y in pts])
    run = ps14.run(shader(TEXKILL_SHADER_11), {"t0": t0}, profile=profile, engine=engine)  # type: ignore[arg-type]
    for k, p in enumerate(pts):
        drawn = TEXKILL_PROBES[p]
        assert bool(run.killed[k]) is not drawn, (p, t0[k])
        if drawn:
            assert color_match(run.rgba8[k], 0x00FF0000, 0), (p, run.rgba8[k])


# -- projected_textures_test (d3d9 visual.c, texture_transform_flags_test) ---------------------------

#: The ps_1_3 shader of Wine's ``projected_textures_test``.
PROJECTED_SHADER = (
    0xffff0103,                          # ps_1_3
    0x00000042, 0xb00f0000,              # tex t0
    0x00000001, 0x800f0000, 0xb0e40000,  # mov r0, t0
    0x0000ffff)
#: The commit of dlls/d3d9/tests/visual.c that still has ``projected_textures_test`` (later commits
#: replace texture_transform_flags_test by test_texture_transform_flags).
PROJECTED_COMMIT = "009765bb630916a74295f165827833d4aa11a316"
#: Wine's pixel-shader runs (``ps`` TRUE, ``vs`` FALSE) of ``projected_tests_1`` and ``_2``: its
#: message, the D3DTSS_TEXTURETRANSFORMFLAGS word it sets, ps14's ``projected=`` value for it (a
#: count, ``"last"`` for D3DTTFF_PROJECTED alone and the invalid 0xffffffff, None without
#: D3DTTFF_PROJECTED), the components of the vertex declaration's texture coordinate (decl3:
#: FLOAT4, decl: FLOAT3, decl4: FLOAT2), the quad drawn (0 bottom left, 1 bottom right, 2 top left,
#: 3 top right) and the RECT (left, top, right, bottom) ``check_rect`` probes.
PROJECTED_RUNS: tuple[tuple[str, int, int | str | None, int, int, tuple[int, int, int, int]], ...] = (
    ("D3DTTFF_COUNT4 | D3DTTFF_PROJECTED - bottom left", 0x104, 4, 4, 0, (120, 300, 240, 390)),
    ("D3DTTFF_COUNT3 | D3DTTFF_PROJECTED - bottom right", 0x103, 3, 4, 1, (400, 360, 480, 420)),
    ("0xffffffff (draws like COUNT4 | PROJECTED) - top left", 0xFFFFFFFF, "last", 4, 2, (120, 60, 240, 150)),
    ("D3DTTFF_COUNT3 | D3DTTFF_PROJECTED (draws non-projected) - top right", 0x103, 3, 2, 3, (340, 210, 360, 225)),
    ("D3DTTFF_PROJECTED (like COUNT4 | PROJECTED, texcoord has 4 components) - bottom left", 0x100, "last", 4, 0,
     (120, 300, 240, 390)),
    ("D3DTTFF_PROJECTED (like COUNT3 | PROJECTED, texcoord has only 3 components) - bottom right", 0x100, "last", 3,
     1, (400, 360, 480, 420)),
    ("0xffffffff (like COUNT3 | PROJECTED, texcoord has only 3 components) - top left", 0xFFFFFFFF, "last", 3, 2,
     (80, 120, 160, 180)),
    ("D3DTTFF_COUNT1 (draws non-projected) - top right", 0x001, None, 2, 3, (340, 210, 360, 225)),
)


def _check_rect_points(rect: tuple[int, int, int, int]) -> list[tuple[int, int, bool]]:
    # Wine's check_rect: one pixel outside and one inside each edge; the inside pair is white, the
    # other 12 black. Each (x, y, inside) once.
    left, top, right, bottom = rect
    xs = ((left - 1, False), (left + 1, True), (right + 1, False), (right - 1, True))
    ys = ((top - 1, False), (top + 1, True), (bottom + 1, False), (bottom - 1, True))
    return [(x, y, xin and yin) for x, xin in xs for y, yin in ys]


def _projected_t0(quad: int, points: Sequence[tuple[int, int, bool]], components: int) -> Any:
    # proj_quads: each quarter-screen quad maps (u, v) = (0, 0) at its bottom left to (4, 4) at its
    # top right, z = 4, w = 6, interpolated linearly (flat quads, D3DFVF positions at w = 1); the
    # vertex declaration passes the first `components` of (u, v, z, w).
    qx, qy = (0 if quad in (0, 2) else 320), (240 if quad in (0, 1) else 0)
    rows = [(4 * (x + 0.5 - qx) / 320, 4 * (qy + 240 - (y + 0.5)) / 240, 4.0, 6.0) for x, y, _ in points]
    return np.array(rows)[:, :components]


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("engine", ENGINES)
def test_wine_projected_textures_test(profile: str, engine: str) -> None:
    """Wine ``projected_textures_test``, called from ``texture_transform_flags_test``
    (dlls/d3d9/tests/visual.c, commit 009765bb630916a74295f165827833d4aa11a316): its ps_1_3 ``tex t0;
    mov r0, t0`` over a 4x4 D3DFMT_L8 texture whose texel (1, 1) alone is 0xff, point-filtered and
    clamped, identity texture matrix, a fixed-function vertex stage. Each run draws one quarter-screen
    quad with t0 = (0..4, 0..4, 4, 6) and ``check_rect`` compares with ``==`` one pixel on each side
    of the RECT where the white texel must land: D3DTTFF_COUNT4 | PROJECTED divides by w (6),
    COUNT3 | PROJECTED by z (4); D3DTTFF_PROJECTED alone and the invalid 0xffffffff divide by the
    coordinate's last component (w of a FLOAT4, z of a FLOAT3 declaration: ``projected="last"``);
    COUNT3 | PROJECTED over a FLOAT2 coordinate and COUNT1 draw unprojected.

    Not reproduced, because ps14 runs pixel shaders only: ``projected_tests_3`` (its bottom-right and
    top-left runs pair the ps_1_3 shader with a vs_1_1 ``mov oT0, v1``, where D3D9 divides by w
    whatever the count, "like COUNT4 | PROJECTED": the vertex shader, not the pixel shader, decides
    what reaches t0 and ps14 is given t0 itself; its other two runs have no pixel shader), and the
    fixed-function texture-matrix and volume-texture parts of texture_transform_flags_test."""
    tex = {0: ps14.texture_2d(np.array([[0, 0, 0, 0], [0, 255, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]], np.uint8),
                              format="L8", filter="point", address="clamp")}
    for message, _word, projected, components, quad, rect in PROJECTED_RUNS:
        points = _check_rect_points(rect)
        t0 = _projected_t0(quad, points, components)
        run = ps14.run(shader(PROJECTED_SHADER), {"t0": t0}, textures=tex, profile=profile,  # type: ignore[arg-type]
                       engine=engine, projected=None if projected is None else {0: projected})
        for k, (x, y, inside) in enumerate(points):
            assert color_match(run.rgba8[k], 0x00FFFFFF if inside else 0, 0), (message, (x, y), run.rgba8[k])
        if projected is not None and components > 2:
            # (Ours:) the other divisor, or none, puts the white texel elsewhere: the probes see it.
            for other in ({0: 7 - projected} if isinstance(projected, int) else {0: 3 if components == 4 else 4}, None):
                wrong = ps14.run(shader(PROJECTED_SHADER), {"t0": _projected_t0(quad, points, 4)}, textures=tex,
                                 profile=profile, engine=engine, projected=other)  # type: ignore[arg-type]
                assert not all(color_match(wrong.rgba8[k], 0x00FFFFFF if inside else 0, 0)
                               for k, (_x, _y, inside) in enumerate(points)), (message, other)


def test_projected_last_needs_three_components() -> None:
    """``projected="last"`` (D3DTTFF_PROJECTED without a count) over a coordinate of fewer than
    three components is refused: Wine records no ps_1_x result for it."""
    tex = {0: ps14.texture_2d(np.zeros((2, 2, 4), np.uint8))}
    with pytest.raises(ShaderError, match="t0 has 2 components"):
        ps14.run_pixel("ps.1.1\ntex t0\nmov r0, t0", textures=tex, projected={0: "last"}, t0=(0.5, 0.5))
    with pytest.raises(ShaderError, match="'last'"):
        ps14.run_pixel("ps.1.1\ntex t0\nmov r0, t0", textures=tex, projected={0: "first"}, t0=(0.5, 0.5, 1))


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("engine", ENGINES)
def test_wine_projected_tex(profile: str, engine: str) -> None:
    """The D3DTTFF_PROJECTED rule for a plain ps.1.1 ``tex``, on data of our own (each quadrant of a
    2x2 texture at its centre): COUNT3 | PROJECTED divides (x, y) by z, COUNT4 | PROJECTED by w before
    the lookup (D3D9 "D3DTEXTURETRANSFORMFLAGS"); Wine's own runs of the rule are
    ``test_wine_projected_textures_test`` above and ``texbem_test``'s second pass
    (``test_wine_texbem_test`` with ``projected=True``)."""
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

SIGNED_SHADER = (
    0xffff0101,                                                             # ps_1_1
    0x00000051, 0xa00f0000, 0x3f000000, 0x3f000000, 0x3f000000, 0x3f000000, # def c0, 0.5, 0.5, 0.5, 0.5
    0x00000042, 0xb00f0000,                                                 # tex t0
    0x00000004, 0x800f0000, 0xb0e40000, 0xa0e40000, 0xa0e40000,             # mad r0, t0, c0, c0
    0x0000ffff)
SIGNED_SHADER_ALPHA = (
    0xffff0101,                                                             # ps_1_1
    0x00000051, 0xa00f0000, 0x3f000000, 0x3f000000, 0x3f000000, 0x3f000000, # def c0, 0.5, 0.5, 0.5, 0.5
    0x00000051, 0xa00f0001, 0x3f800000, 0x3f800000, 0x00000000, 0x3f800000, # def c1, 1.0, 1.0, 0.0, 1.0
    0x00000051, 0xa00f0002, 0x00000000, 0x00000000, 0x3f800000, 0x00000000, # def c2, 0.0, 0.0, 1.0, 0.0
    0x00000042, 0xb00f0000,                                                 # tex t0
    0x00000004, 0x80070000, 0xb0ff0000, 0xa0e40000, 0xa0e40000,             # mad r0.rgb, t0.a, c0, c0
    0x00000003, 0x80080000, 0xb1ff0000, 0xa0e40000,                         # sub r0.a, -t0.a, c0
    0x00000050, 0x80080000, 0x80ff0000, 0xa0ff0001, 0xa0ff0002,             # cnd r0.a, r0.a, c1.a, c2.a
    0x00000005, 0x80070001, 0xa0e40001, 0x80e40000,                         # mul r1.rgb, c1, r0
    0x00000004, 0x80070000, 0x80ff0000, 0xa0e40002, 0x80e40001,             # mad r0.rgb, r0.a, c2, r1
    0x0000ffff)

#: Wine's 4x4 texel words per format (row y, column x), its ``blue`` flag (False: the format has no
#: B and reads 1, the expected colour gets 0xff) and its slop.
SIGNED_CONTENT: dict[str, tuple[tuple[tuple[int, ...], ...], bool, int]] = {
    "V8U8": (((0x0000, 0x7f7f, 0x8880, 0x0000), (0x0080, 0x8000, 0x7f00, 0x007f),
              (0x193b, 0xe8c8, 0x0808, 0xf8f8), (0x4444, 0xc0c0, 0xa066, 0x22e0)), False, 1),
    "V16U16": (((0x00000000, 0x7fff7fff, 0x88008000, 0x00000000), (0x00008000, 0x80000000, 0x7fff0000, 0x00007fff),
                (0x19993bbb, 0xe800c800, 0x08880888, 0xf800f800), (0x44444444, 0xc000c000, 0xa0006666, 0x2222e000)),
               False, 1),
    "Q8W8V8U8": (((0x00000000, 0xff7f7f7f, 0x7f008880, 0x817f0000), (0x10000080, 0x20008000, 0x30007f00, 0x4000007f),
                  (0x5020193b, 0x6028e8c8, 0x70020808, 0x807ff8f8), (0x90414444, 0xa000c0c0, 0x8261a066, 0x834922e0)),
                 True, 1),
    "X8L8V8U8": (((0x00000000, 0x00ff7f7f, 0x00008880, 0x00ff0000), (0x00000080, 0x00008000, 0x00007f00, 0x0000007f),
                  (0x0041193b, 0x0051e8c8, 0x00040808, 0x00fff8f8), (0x00824444, 0x0000c0c0, 0x00c2a066, 0x009222e0)),
                 True, 1),
    "L6V5U5": (((0x0000, 0xfdef, 0x0230, 0xfc00), (0x0010, 0x0200, 0x01e0, 0x000f),
                (0x4067, 0x53b9, 0x0421, 0xffff), (0x8108, 0x0318, 0xc28c, 0x909c)), True, 4),
}
SIGNED_EXPECTED = ((0x00808080, 0x00fefeff, 0x00010780, 0x008080ff),
                   (0x00018080, 0x00800180, 0x0080fe80, 0x00fe8080),
                   (0x00ba98a0, 0x004767a8, 0x00888881, 0x007878ff),
                   (0x00c3c3c0, 0x003f3f80, 0x00e51fe1, 0x005fa2c8))
SIGNED_EXPECTED_ALPHA = ((0x00808000, 0x007f7f00, 0x00ffff00, 0x00000000),
                         (0x00909000, 0x00a0a000, 0x00b0b000, 0x00c0c000),
                         (0x00d0d000, 0x00e0e000, 0x00f0f000, 0x00000000),
                         (0x00101000, 0x00202000, 0x00010100, 0x00020200))


def _signed_texture(name: str) -> ps14.Texture:
    # Wine writes the words into the locked rect; the format's own unpacker (the DDS reader's)
    # splits them into channels, little-endian as in memory.
    words = np.array(SIGNED_CONTENT[name][0], dtype=np.int64)
    info = dds.FORMATS[name]
    raw = words.astype("<u4").view(np.uint8).reshape(4, 4, 4)[..., :info.bytes_per_pixel]
    return ps14.texture_2d(info.unpack(raw), format=name, filter="point", address="wrap")


def _signed_t0() -> tuple[list[tuple[int, int]], Any]:
    # The full-screen quad maps u = 0..1 left to right and v = 0..1 top to bottom ("flip the y
    # coordinate"); Wine reads (80 + 160 x, 60 + 120 y), the middle of texel (x, y) (D3D9's default
    # point filter).
    cells = [(x, y) for y in range(4) for x in range(4)]
    uv = np.array([((80 + 160 * x + 0.5) / 640, (60 + 120 * y + 0.5) / 480) for x, y in cells])
    return cells, uv


@pytest.mark.parametrize("name", list(SIGNED_CONTENT))
@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("engine", ENGINES)
def test_wine_signed_formats(name: str, profile: str, engine: str) -> None:
    """Wine ``test_signed_formats`` (dlls/d3d9/tests/visual.c, commit
    2d5d34951bf40bbdc6076c1d6e329adc9f36c058): its two ps_1_1 shaders on its 4x4 V8U8, V16U16,
    Q8W8V8U8, X8L8V8U8 and L6V5U5 textures (the D3DPOOL_MANAGED, width-4 draw), every texel probed.
    ``mad r0, t0, c0, c0`` shows each signed channel as ``0.5 v + 0.5`` within the format's slop (1;
    4 for L6V5U5); the alpha shader replicates Q8W8V8U8's signed Q into .rg and sets blue when it is
    below -1, formats without alpha read 1 (0x00ffff00, slop 1). Wine also accepts, as ``broken``, an
    r200 reading Q = -128 as below -1 (blue at texel (3, 2)); ps14 decodes every format's most
    negative code as -1 under both of its signed rules (``NumberModel.snorm``,
    ps14.textures.formats) in every model, Wine's main expectation. The UpdateSurface re-draws of
    the test check texture uploads, not the shader. r200 is held to one 8-bit step more than Wine's
    slop (its 8-bit constants, see below), and r200 with exact 12-bit constants to Wine's slop
    itself. With ``snorm="d3d9"`` (negative codes over 2^(n-1), what Wine's L6V5U5 data expects)
    every texel, L6V5U5's included, meets Wine's slop."""
    cells, uv = _signed_t0()
    tex = {0: _signed_texture(name)}
    _, blue, slop = SIGNED_CONTENT[name]
    # r200: its constants are 8-bit (R200.constants "signed8", docs/choices.md "constants and def":
    # R200 constant registers hold 8 bits, docs/models.md), so c0 = 0.5 is 128/255 = 0.50196 and
    # 0.5 v + 0.5 comes out 0.00196 (v + 1) high, up to two 8-bit codes above Wine's expectation
    # (V8U8 0x4444: 197 against 0xc3 = 195). Wine's values are those of float hardware, where 0.5 is
    # exact; the r200 model with constants="exact12" (below) meets Wine's slop, so the difference is
    # the constants' 8-bit path alone, and the default r200 is held to one step more.
    models: list[tuple[Any, int]] = [(profile, slop + (profile == "r200"))]
    if profile == "r200":
        models.append((R200(constants="exact12"), slop))
    # The D3D9-era signed rule (float hardware's: the r200 model with exact constants, see above).
    d3d9 = replace(R200(constants="exact12") if profile == "r200" else ps14.get_model(profile), snorm="d3d9")
    models.append((d3d9, slop))
    for model, tol_all in models:
        run = ps14.run(shader(SIGNED_SHADER), {"t0": uv}, textures=tex, profile=model, engine=engine)
        for k, (x, y) in enumerate(cells):
            want = SIGNED_EXPECTED[y][x] | (0 if blue else 0x0000FF)
            # L6V5U5 texels (2, 0) (V = -15) and (2, 3) (V = -12): Wine's data decodes negative 5-bit
            # codes as about v / 16 ("-15 ... does not represent -1.0"), ps14 by the D3D10 SNORM rule
            # v / 15 (docs/choices.md, "signed texels"): 0x00 / 0x1a against 0x07 / 0x1f. Those two are
            # held to Wine's broken slop of 7 (what it accepts from a GeForce 7's L6V5U5).
            # Under snorm="d3d9" they meet Wine's slop like every other texel; under the default the
            # first of them does not (checked below), so the exception is the rule's alone.
            d3d10_v = name == "L6V5U5" and (x, y) in ((2, 0), (2, 3)) and ps14.get_model(model).snorm == "d3d10"
            tol = 7 if d3d10_v else tol_all
            assert color_match(run.rgba8[k], want, tol), (name, model, (x, y), run.rgba8[k], hex(want))
            if d3d10_v and (x, y) == (2, 0):
                assert not color_match(run.rgba8[k], want, slop), (model, run.rgba8[k], hex(want))
    if profile == "r200" and name == "V8U8":
        # (Ours:) the default r200 does miss Wine's slop of 1 there, so the extra step is needed.
        run = ps14.run(shader(SIGNED_SHADER), {"t0": uv}, textures=tex, profile="r200", engine=engine)  # type: ignore[arg-type]
        assert not color_match(run.rgba8[12], SIGNED_EXPECTED[3][0] | 0x0000FF, 1)
    for model in (profile, d3d9):
        run = ps14.run(shader(SIGNED_SHADER_ALPHA), {"t0": uv}, textures=tex, profile=model,
                       engine=engine)  # type: ignore[arg-type]
        for k, (x, y) in enumerate(cells):
            want = SIGNED_EXPECTED_ALPHA[y][x] if name == "Q8W8V8U8" else 0x00FFFF00
            assert color_match(run.rgba8[k], want, 1), (name, model, (x, y), run.rgba8[k], hex(want))



# -- test_color_clamping (d3d9 visual.c) --------------------------------------------------------------

COLOR_CLAMP_PS1 = (
    0xffff0101,                                                             # ps_1_1
    0x00000051, 0xa00f0000, 0x3e800000, 0x3e800000, 0x3e800000, 0x3e800000, # def c0, 0.25, 0.25, 0.25, 0.25
    0x00000002, 0x800f0000, 0x90e40000, 0x90e40001,                         # add r0, v0, v1
    0x00000005, 0x800f0000, 0x80e40000, 0xa0e40000,                         # mul r0, r0, c0
    0x0000ffff)


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("engine", ENGINES)
def test_wine_color_clamping(profile: str, engine: str) -> None:
    """Wine ``test_color_clamping`` (dlls/d3d9/tests/visual.c, commit
    2d5d34951bf40bbdc6076c1d6e329adc9f36c058), its two ps_1_1 cases, pixel (320, 240), slop 1.
    With the vs_1_1 shader ``add oD0, c0, c0`` / ``add oD1, c0, c0`` (c0 = 1) both colours leave the
    vertex stage as 2.0 and reach the pixel shader clamped to 1.0; ``add r0, v0, v1`` keeps 2.0 (the
    ps_1_x range is beyond [0, 1]) and ``mul r0, r0, c0`` (0.25) gives 0.5: 0x007f7f7f. Without a
    vertex shader, D3DFVF_XYZ vertices have the default white diffuse and black specular: 0x00404040
    (Wine accepts 0x00808080 as ``broken``; the fixed-function vertex path is not ps14's)."""
    got = ps14.run_pixel(shader(COLOR_CLAMP_PS1), profile=profile, engine=engine,  # type: ignore[arg-type]
                         v0=(2.0, 2.0, 2.0, 2.0), v1=(2.0, 2.0, 2.0, 2.0))
    assert color_match(got.rgba8, 0x007F7F7F, 1), got.rgba8
    got = ps14.run_pixel(shader(COLOR_CLAMP_PS1), profile=profile, engine=engine,  # type: ignore[arg-type]
                         v0=(1.0, 1.0, 1.0, 1.0), v1=(0.0, 0.0, 0.0, 0.0))
    assert color_match(got.rgba8, 0x00404040, 1), got.rgba8
