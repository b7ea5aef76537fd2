"""Input kinds: float32 arrays kept as they are, and Affine inputs evaluated where they are read.

Each kind must give the same bits as the float64 array of the same values, in every engine and
model (the compiled engine's fused kernel evaluates an Affine per pixel; the numpy engine per tile;
the reference engine per pixel through indexing).
"""

from __future__ import annotations

import numpy as np
import pytest

import ps14
from ps14.engines import compiled

CHAPTER_LIKE = """ps.1.4
def c0, 1, 1, 1, 1
texld r0, t0
texcrd r1.xyz, t4
texcrd r4.xyz, t1
dp3 r4.x, r4, r0_bx2
mad r2.xyz, -r1, r4.x, r0
phase
texld r2, r2
mul r1.rgb, r2, v0
mad r0.rgb, r1, r4.x, v0
+mov r0.a, c0.a
"""

ENGINES = ["numpy", "reference"] + (["compiled"] if compiled.available() else [])


def _inputs(h: int, w: int) -> dict[str, ps14.Affine]:
    return {
        "t0": ps14.Affine((0.01, 0.02, 0.0, 1.0), (1 / w, 0.003, 0, 0), (0.002, 1 / h, 0, 0), (h, w)),
        "t1": ps14.Affine((0.9, 0.1, -0.3), (-0.01, 0.02, 0.004), (0.03, -0.005, 0.01), (h, w)),
        "t4": ps14.Affine((-1.2, 0.7, 1.0), (0.1, 0.0, -0.05), (0.0, -0.11, 0.02), (h, w)),
        "v0": ps14.Affine((0.2, 0.4, 0.6, 1.0), (0.03, -0.01, 0.0, 0.0), (0.0, 0.02, -0.04, 0.0), (h, w)),
    }


def _textures() -> dict[int, object]:
    rng = np.random.default_rng(3)
    return {0: ps14.texture_2d(rng.integers(0, 256, (16, 16, 4), dtype=np.uint8), filter="linear"),
            2: ps14.texture_cube(rng.integers(0, 256, (6, 8, 8, 4), dtype=np.uint8), filter="linear")}


@pytest.mark.parametrize("profile", ps14.MODELS)
@pytest.mark.parametrize("engine", ENGINES)
def test_affine_inputs_give_the_bits_of_their_arrays(profile: str, engine: str) -> None:
    h, w = 6, 10
    affine = _inputs(h, w)
    arrays = {k: v.array() for k, v in affine.items()}
    tex = _textures()
    want = ps14.run(CHAPTER_LIKE, arrays, textures=tex, profile=profile, engine="reference")
    got = ps14.run(CHAPTER_LIKE, affine, textures=tex, profile=profile, engine=engine)  # type: ignore[arg-type]
    assert got.same_bits(want)


def test_affine_evaluation_order_and_indexing() -> None:
    a = ps14.Affine((0.1, 0.2), (0.3, 0.0, 0.5), (0.7,), (3, 4))
    assert a.at_origin.tolist() == [0.1, 0.2, 0.0, 1.0] and a.per_y.tolist() == [0.7, 0, 0, 0]
    full = a.array()
    assert full.shape == (3, 4, 4)
    y, x = np.mgrid[0:3, 0:4].astype(np.float64)
    expect = (0.1 + 0.3 * x) + 0.7 * y  # the documented order, no fused multiply-add
    assert full[..., 0].tobytes() == expect.tobytes()
    assert a[2, 3].tobytes() == full[2, 3].tobytes() and a[1:, 2].tobytes() == full[1:, 2].tobytes()
    assert a[0, 1:3].tobytes() == full[0, 1:3].tobytes()
    for c in range(4):
        assert a.component(c, slice(1, 3)).tobytes() == np.ascontiguousarray(full[1:3, :, c]).tobytes()
        assert a.component(c, slice(0, 3), slice(2, 4)).tobytes() == np.ascontiguousarray(full[:, 2:4, c]).tobytes()


def test_affine_mixed_with_arrays_and_its_errors() -> None:
    h, w = 4, 6
    uv = ps14.Affine((0, 0), (1 / w, 0), (0, 1 / h), (h, w))
    v0 = np.full((h, w, 4), 0.5)
    text = "ps.1.4\ntexcrd r1.rgb, t0\nmul r0.rgb, r1, v0\n+mov r0.a, v0"
    res = ps14.run(text, {"t0": uv, "v0": v0})
    assert res.rgba8.shape == (h, w, 4)
    with pytest.raises(ps14.ShaderError, match="must span the whole image"):
        ps14.run(text, {"t0": uv, "v0": np.zeros((2, h, w, 4))})
    with pytest.raises(ps14.ShaderError, match="do not broadcast"):
        ps14.run(text, {"t0": uv, "v0": np.zeros((h, w + 2, 4))})
    with pytest.raises(ps14.ShaderError, match="one to four finite numbers"):
        ps14.Affine((np.nan,), (0,), (0,), (2, 2))
    with pytest.raises(ps14.ShaderError, match="height, width"):
        ps14.Affine((0,), (0,), (0,), (5,))  # type: ignore[arg-type]


@pytest.mark.parametrize("engine", ENGINES)
def test_float32_inputs_are_used_as_given(engine: str) -> None:
    rng = np.random.default_rng(5)
    h, w = 4, 8
    t = rng.uniform(-2, 2, (h, w, 4)).astype(np.float32)
    v = rng.uniform(0, 1, (h, w, 4)).astype(np.float32)
    text = "ps.1.4\ntexcrd r1.rgb, t0\nmul r0.rgb, r1, v0\n+mov r0.a, v0"
    from ps14.machine import prepare

    assert prepare(text, {"t0": t, "v0": v}, None, None, None, "r200").inputs["t0"].dtype == np.float32
    for profile in ps14.MODELS:
        want = ps14.run(text, {"t0": t.astype(np.float64), "v0": v.astype(np.float64)}, profile=profile,
                        engine="reference")
        assert ps14.run(text, {"t0": t, "v0": v}, profile=profile, engine=engine).same_bits(want)


def test_color_is_derived_from_r0_and_zero_where_killed() -> None:
    text = "ps.1.4\ntexkill t0\nmov r0, v0"
    t0 = np.array([[0.5, 0.5, 0.5, 1], [-0.5, 0.5, 0.5, 1]])
    v0 = np.array([[0.25, 0.5, 0.75, 1.0]] * 2)
    res = ps14.run(text, {"t0": t0, "v0": v0})
    assert res.killed.tolist() == [False, True]
    assert res.color[1].tolist() == [0, 0, 0, 0] and res.rgba8[1].tolist() == [0, 0, 0, 0]
    assert res.color[0].tolist() == pytest.approx([0.25, 0.5, 0.75, 1.0], abs=1 / 512)
