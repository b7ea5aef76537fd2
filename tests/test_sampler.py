"""Sampling by D3D9 rules, exact per number model."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ps14.models import MODELS, get_model
from ps14.textures import cubegeom
from ps14.textures.sampler import compute_lod, sample
from ps14.textures.texture import SamplerState, texture_2d, texture_cube, texture_volume

R200 = get_model("r200")
SW = get_model("swiftshader")
IDEAL = get_model("ideal")
F32 = get_model("float32")
ADDRESS = ["wrap", "mirror", "clamp", "border", "mirroronce"]


def expand8(v: np.ndarray | int) -> np.ndarray:
    return (np.asarray(v, dtype=np.int64) * 8192 + 255) // 510


def xy(u: np.ndarray | list[float], v: np.ndarray | list[float]) -> np.ndarray:
    u, v = np.broadcast_arrays(np.asarray(u, float), np.asarray(v, float))
    return np.stack([u, v, np.zeros_like(u)], axis=-1)


def ref_address(i: int, n: int, mode: str) -> int | None:
    """Reference D3D9 addressing of one tap index (None = border)."""
    if mode == "wrap":
        return i % n
    if mode == "clamp":
        return min(max(i, 0), n - 1)
    if mode == "mirror":
        m = i % (2 * n)
        return m if m < n else 2 * n - 1 - m
    if mode == "mirroronce":
        return min(abs(i) if i >= 0 else -1 - i, n - 1)
    return i if 0 <= i < n else None


def ref_bilinear(img: np.ndarray, u: float, v: float, mode: str, border: np.ndarray, quant: int | None
                 ) -> np.ndarray:
    """Float64 D3D9 bilinear of raw/255 values; weights quantised to ``quant`` bits if given."""
    h, w = img.shape[:2]
    s, t = u * w - 0.5, v * h - 0.5
    i0, j0 = int(np.floor(s)), int(np.floor(t))
    fu, fv = s - i0, t - j0
    if quant is not None:
        fu, fv = np.floor(fu * 2 ** quant) / 2 ** quant, np.floor(fv * 2 ** quant) / 2 ** quant
    acc = np.zeros(4)
    for dj, wv in ((0, 1 - fv), (1, fv)):
        for di, wu in ((0, 1 - fu), (1, fu)):
            x, y = ref_address(i0 + di, w, mode), ref_address(j0 + dj, h, mode)
            texel = border if x is None or y is None else img[y, x] / 255.0
            acc += wu * wv * texel
    return acc


# -- cube geometry ---------------------------------------------------------------------------------

def _id_cube(n: int) -> np.ndarray:
    """Faces whose texels carry their own (face, row, col) id."""
    ids = np.arange(6 * n * n).reshape(6, n, n)
    return np.stack([ids % 256, ids // 256, np.full_like(ids, 7), np.full_like(ids, 255)], -1).astype(np.uint8)


@pytest.mark.parametrize("model", list(MODELS))
def test_cube_texel_centres_round_trip(model: str) -> None:
    n = 8
    faces = _id_cube(n)
    tex = texture_cube(faces)
    dirs = cubegeom.texel_directions(n)
    got = sample(tex, dirs.reshape(-1, 3), get_model(model)).reshape(6, n, n, 4)
    ref = sample(texture_2d(faces.reshape(6 * n, n, 4)), xy([0.5], [0.5]), get_model(model))  # dtype probe
    assert got.dtype == ref.dtype
    want = {"r200": expand8(faces), "swiftshader": (faces.astype(np.int64) * 257) >> 4}.get(model)
    if want is None:
        assert np.allclose(got, faces / 255.0, atol=1e-7)
    else:
        assert np.array_equal(got[..., :3], want[..., :3])


def _face_cube() -> np.ndarray:
    """Each face a flat colour: R = 40 * face + 10."""
    f = np.zeros((6, 4, 4, 4), np.uint8)
    for i in range(6):
        f[i] = [40 * i + 10, 0, 0, 255]
    return f


def _face_of(tex, vec, **state) -> int:  # type: ignore[no-untyped-def]
    r = sample(tex, np.array([vec], float), IDEAL, tex.sampler.replace(**state))[0, 0]
    assert np.isfinite(r)
    return int(round((r * 255 - 10) / 40))


def test_face_centres_and_ties_under_each_rule() -> None:
    tex = texture_cube(_face_cube())
    for face, axis in enumerate([(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]):
        assert _face_of(tex, axis) == face
    assert _face_of(tex, (1, 1, 0), cube_tie="zyx") == 2
    assert _face_of(tex, (1, 1, 0), cube_tie="xyz") == 0
    assert _face_of(tex, (1, 1, 0), cube_tie="swiftshader") == 2
    assert _face_of(tex, (1, 1, 1), cube_tie="zyx") == 4
    assert _face_of(tex, (1, 1, 1), cube_tie="xyz") == 0
    assert _face_of(tex, (-1, -1, -1), cube_tie="swiftshader") == 0  # no major axis -> +X
    assert _face_of(tex, (0, 1, 1), cube_tie="swiftshader") == 4
    assert _face_of(tex, (1, 0, -1), cube_tie="swiftshader") == 0


def test_signed_zero_and_zero_vector() -> None:
    tex = texture_cube(_face_cube(), filter="linear")
    assert _face_of(tex, (0.0, 0.0, -0.0), cube_zero_sign="positive") == 4
    assert _face_of(tex, (0.0, 0.0, -0.0), cube_zero_sign="signbit") == 5
    for model in MODELS.values():
        r = sample(tex, np.zeros((4, 3)), model)
        assert np.all(np.isfinite(np.asarray(r, dtype=float)))
    # The documented texel: the centre of face +Z (faces are flat, so the filter cannot matter).
    assert _face_of(tex, (0.0, 0.0, 0.0)) == 4
    assert sample(tex, np.zeros((1, 3)), R200)[0, 0] == expand8(170)


def test_cube_faces_clamp_at_edges_no_seams() -> None:
    tex = texture_cube(_face_cube(), filter="linear")
    # Just inside +X near its edge with +Z: bilinear must not fetch from +Z.
    d = cubegeom.face_direction(0, 0.001, 0.5)
    assert _face_of(tex, tuple(d)) == 0
    q = sample(tex, d[None], R200)[0, 0]
    assert q == expand8(10)


# -- 2-D addressing and filtering -------------------------------------------------------------------

def _img4() -> np.ndarray:
    rng = np.random.default_rng(7)
    return rng.integers(0, 256, (4, 4, 4), dtype=np.uint8)


def test_d3d9_red_texel_example() -> None:
    img = np.zeros((4, 4, 4), np.uint8)
    img[1, 1] = [255, 0, 0, 255]
    for filt in ("point", "linear"):
        tex = texture_2d(img, filter=filt)
        assert sample(tex, xy([0.375], [0.375]), R200)[0].tolist() == [4096, 0, 0, 4096]
        assert sample(tex, xy([0.375], [0.375]), SW)[0].tolist()[:3] == [0x0FFF, 0, 0]


@pytest.mark.parametrize("mode", ADDRESS)
def test_point_addressing(mode: str) -> None:
    img = _img4()
    border = np.array([0.2, 0.4, 0.6, 1.0])
    tex = texture_2d(img, address=mode, border_color=tuple(border))
    us = np.array([-1.3, -0.6, -0.1, 0.05, 0.3, 0.62, 0.99, 1.1, 1.7, 2.3, 3.6])
    grid = xy(*np.meshgrid(us, us))
    got = sample(tex, grid.reshape(-1, 3), IDEAL).reshape(len(us), len(us), 4)
    bq = np.round(border * 255) / 255
    for a, v in enumerate(us):
        for b, u in enumerate(us):
            x = ref_address(int(np.floor(u * 4)), 4, mode)
            y = ref_address(int(np.floor(v * 4)), 4, mode)
            want = bq if x is None or y is None else img[y, x] / 255
            assert np.allclose(got[a, b], want), (mode, u, v)


@pytest.mark.parametrize("mode", ADDRESS)
def test_linear_addressing_against_float64_reference(mode: str) -> None:
    img = _img4()
    border = np.array([1.0, 0.0, 0.5, 1.0])
    tex = texture_2d(img, filter="linear", address=mode, border_color=tuple(border))
    rng = np.random.default_rng(3)
    uv = rng.uniform(-1.5, 2.5, (300, 2))
    coords = xy(uv[:, 0], uv[:, 1])
    q = sample(tex, coords, R200)
    f64 = sample(tex, coords, IDEAL)
    f32 = sample(tex, coords, F32)
    bq = np.round(border * 255) / 255
    for k, (u, v) in enumerate(uv):
        exact = ref_bilinear(img, u, v, mode, bq, None)
        assert np.allclose(f64[k], exact, atol=1e-12)
        assert np.allclose(f32[k], exact, atol=2e-6)
        exact8 = ref_bilinear(img, u, v, mode, bq, R200.subtexel_bits)  # type: ignore[attr-defined]
        assert np.max(np.abs(q[k] - np.round(exact8 * 4096))) <= 1
        # Against the unquantised value the error is the documented 8-bit weight snap.
        assert np.max(np.abs(q[k] / 4096 - exact)) <= 2 / 256 + 1 / 4096


def test_swiftshader_linear_error_bound() -> None:
    img = _img4()
    rng = np.random.default_rng(5)
    uv = rng.uniform(0, 1, (200, 2))
    for mode in ("wrap", "clamp"):
        tex = texture_2d(img, filter="linear", address=mode)
        q = sample(tex, xy(uv[:, 0], uv[:, 1]), SW)
        for k, (u, v) in enumerate(uv):
            exact = ref_bilinear(img, u, v, mode, np.zeros(4), None)
            # 0.16 truncation, 16 - log2(4) = 14 weight bits, truncating MulHigh, >> 4.
            assert np.max(np.abs(q[k] / 4096 - exact)) <= 4 / 4096 + 2 * 4 / 65536, (mode, u, v)


def test_r200_texel_identity_all_256_values() -> None:
    v = np.arange(256, dtype=np.uint8)
    tex = texture_2d(np.stack([v, v, v, v], -1)[None])
    coords = xy((np.arange(256) + 0.5) / 256, 0.5)
    q = sample(tex, coords, R200)
    assert np.array_equal(q, expand8(np.stack([v] * 4, -1)))
    _, u8 = R200.output(q)
    assert np.array_equal(u8[:, 0], v)


def test_swiftshader_known_point_results() -> None:
    v = np.array([0, 1, 128, 254, 255], np.uint8)
    tex = texture_2d(np.stack([v, v, v], -1)[None])  # X8R8G8B8: alpha missing
    q = sample(tex, xy((np.arange(5) + 0.5) / 5, 0.5), SW)
    assert q[:, 0].tolist() == [0, 0x0010, 0x0808, 0x0FEF, 0x0FFF]
    assert q[:, 3].tolist() == [0x1000] * 5
    a8 = texture_2d(np.array([[[200]]], np.uint8), format="A8")
    assert sample(a8, xy([0.5], [0.5]), SW)[0].tolist() == [0, 0, 0, (200 * 257) >> 4]


def test_swiftshader_bilinear_midpoint() -> None:
    # 2x1 texture [0, 255] sampled half-way: f0u = 0x8000, f1u = 0x7FFF; on the 1-texel v axis the
    # taps clamp to 0 and 0xFFFF, so f0v = 0, f1v = 0xFFFF; (65535 * MulHigh(0x8000, 0xFFFF)) >> 16
    # = 32766 -> >> 4 = 2047.
    tex = texture_2d(np.array([[[0], [255]]], np.uint8), filter="linear", address="clamp")
    assert sample(tex, xy([0.5], [0.5]), SW)[0, 0] == 2047
    assert sample(tex, xy([0.5], [0.5]), R200)[0, 0] == 2048


def test_border_colour_per_model() -> None:
    tex = texture_2d(_img4(), address="border", border_color=(1.0, 0.5, 0.0, 0.25))
    out = xy([1.5], [0.5])
    assert sample(tex, out, R200)[0].tolist() == expand8([255, 128, 0, 64]).tolist()
    assert np.allclose(sample(tex, out, IDEAL)[0], np.array([255, 128, 0, 64]) / 255)
    sw = sample(tex, out, SW)[0].tolist()
    assert sw == [0xFFFF >> 4, 32768 >> 4, 0, 16384 >> 4]


def test_float_texture_in_fixed_models() -> None:
    img = np.array([[[0.25, -0.5, 2.0, 9.0]]], np.float32)
    tex = texture_2d(img)
    assert sample(tex, xy([0.5], [0.5]), R200)[0].tolist() == [1024, -2048, 8192, 32767]
    assert sample(tex, xy([0.5], [0.5]), SW)[0].tolist() == [1024, -2048, 8192, 32767]
    r = texture_2d(np.array([[[0.5]]], np.float32))
    assert sample(r, xy([0.5], [0.5]), R200)[0].tolist() == [2048, 4096, 4096, 4096]


# -- LOD and mips --------------------------------------------------------------------------------------

def _checker(n: int = 64) -> np.ndarray:
    y, x = np.mgrid[0:n, 0:n]
    c = (((x + y) % 2) * 255).astype(np.uint8)
    return np.stack([c, 255 - c, np.full_like(c, 40), np.full_like(c, 255)], -1)


def _frame(step: float, size: int = 8, origin: float = 0.1) -> np.ndarray:
    """An image-layout coordinate frame advancing ``step`` in u per pixel column and v per row."""
    j, i = np.meshgrid(np.arange(size), np.arange(size))
    return xy(origin + j * step, origin + i * step)


def test_lod_selection_on_magnified_and_minified_checkers() -> None:
    tex = texture_2d(_checker(), mips=True, filter="linear", mip="point")
    st = tex.sampler
    mag = compute_lod(tex, _frame(1 / 256), st)  # 4 pixels per texel
    minified = compute_lod(tex, _frame(4 / 64), st)  # 4 texels per pixel
    assert isinstance(mag, np.ndarray) and np.allclose(mag, -2.0)
    assert isinstance(minified, np.ndarray) and np.allclose(minified, 2.0)
    assert compute_lod(tex, _frame(4 / 64).reshape(-1, 3), st) == 0.0  # flat batch: bias only
    assert compute_lod(tex, _frame(4 / 64).reshape(-1, 3), st.replace(lod_bias=1.5)) == 1.5
    # Minified by 4 with point mips: level 2 exactly, as sampling level 2 on its own.
    frame = _frame(4 / 64)
    got = sample(tex, frame, R200)
    lvl2 = texture_2d(tex.levels[2], filter="linear")
    assert np.array_equal(got, sample(lvl2, frame, R200))
    # Magnified: level 0 with the mag filter; point mag gives the texels themselves.
    pt = tex.with_sampler(mag_filter="point")
    f = _frame(1 / 256)
    want = sample(texture_2d(_checker()), f.reshape(-1, 3), R200).reshape(f.shape[:2] + (4,))
    assert np.array_equal(sample(pt, f, R200), want)
    # max_mip_level clamps the most detailed level; lod_bias shifts the LOD.
    assert np.array_equal(sample(tex.with_sampler(max_mip_level=3), frame, R200),
                          sample(texture_2d(tex.levels[3], filter="linear"), frame, R200))
    assert np.array_equal(sample(tex.with_sampler(lod_bias=1.0), frame, R200),
                          sample(texture_2d(tex.levels[3], filter="linear"), frame, R200))


def test_mip_linear_blends_two_levels() -> None:
    tex = texture_2d(_checker(), mips=True, filter="point", mip="linear")
    frame = _frame(2 ** 2.5 / 64)
    lod = compute_lod(tex, frame, tex.sampler)
    assert isinstance(lod, np.ndarray) and np.allclose(lod, 2.5)
    g = float(lod[0]) - 2
    a = sample(texture_2d(tex.levels[2]), frame.reshape(-1, 3), IDEAL)
    b = sample(texture_2d(tex.levels[3]), frame.reshape(-1, 3), IDEAL)
    got = sample(tex, frame, IDEAL).reshape(-1, 4)
    assert np.allclose(got, a * (1 - g) + b * g)
    # r200: integer LOD fraction of 8 bits, one rounding.
    q = sample(tex, frame, R200).reshape(-1, 4)
    gi = int(np.floor(g * 256))
    ia = np.round(a * 255).astype(np.int64)
    ib = np.round(b * 255).astype(np.int64)
    s = ia * (256 - gi) + ib * gi  # units of 1 / (255 * 256)
    assert np.array_equal(q, (2 * s * 4096 + 255 * 256) // (2 * 255 * 256))


def test_cube_lod_from_face_coordinates() -> None:
    faces = np.zeros((6, 32, 32, 4), np.uint8)
    tex = texture_cube(faces, mips=True, filter="linear", mip="point")
    # A quad on face +Z stepping 4 texels of the 32-texel face per pixel: LOD 2.
    step = 4 / 32
    frame = _frame(step, size=2, origin=0.3)
    dirs = cubegeom.face_direction(np.full(frame.shape[:2], 4), frame[..., 0], frame[..., 1])
    lod = compute_lod(tex, dirs, tex.sampler)
    assert isinstance(lod, np.ndarray) and np.allclose(lod, 2.0)


# -- batch independence -----------------------------------------------------------------------------

STATES = st.builds(
    SamplerState,
    address_u=st.sampled_from(ADDRESS), address_v=st.sampled_from(ADDRESS), address_w=st.sampled_from(ADDRESS),
    border_color=st.tuples(*[st.sampled_from([0.0, 0.3, 1.0])] * 4),
    mag_filter=st.sampled_from(["point", "linear"]), min_filter=st.sampled_from(["point", "linear"]),
    mip_filter=st.sampled_from(["none", "point", "linear"]),
    lod_bias=st.sampled_from([-1.0, 0.0, 0.7, 2.0]), max_mip_level=st.integers(0, 2),
    cube_tie=st.sampled_from(["zyx", "xyz", "swiftshader"]),
)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(kind=st.sampled_from(["2d", "cube", "volume"]), fmt=st.sampled_from(["u8", "s8", "f32", "565"]),
       state=STATES, seed=st.integers(0, 2 ** 31 - 1), scale=st.sampled_from([0.05, 1.0, 5.0]))
def test_batch_independence(kind: str, fmt: str, state: SamplerState, seed: int, scale: float) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.choice([4, 6, 8]))
    shape = {"2d": (n, n), "cube": (6, n, n), "volume": (n // 2, n, n)}[kind]
    if fmt == "u8":
        data, name = rng.integers(0, 256, (*shape, 4), dtype=np.uint8), None
    elif fmt == "s8":
        data, name = rng.integers(-128, 128, (*shape, 2), dtype=np.int8), None
    elif fmt == "565":
        data = np.stack([rng.integers(0, 32, shape), rng.integers(0, 64, shape), rng.integers(0, 32, shape)],
                        -1).astype(np.uint8)
        name = "R5G6B5"
    else:
        data, name = rng.normal(0.5, 1.0, (*shape, 4)).astype(np.float32), None
    make = {"2d": texture_2d, "cube": texture_cube, "volume": texture_volume}[kind]
    tex = make(data, format=name, mips=True)
    # A smooth frame (so quads have meaningful derivatives) plus noise.
    j, i = np.meshgrid(np.arange(4), np.arange(4))
    base = np.stack([j, i, i + j], -1) * scale * rng.uniform(0.01, 0.3) + rng.uniform(-1, 1, 3)
    frame = base + rng.normal(0, 0.01, base.shape)
    if kind == "cube":
        frame[0, 0] = [0.0, 0.0, 0.0]
        frame[1, 1] = [1.0, 1.0, 1.0]
    for model in MODELS.values():
        whole = sample(tex, frame, model, state)
        quads = np.empty_like(whole)
        for a in range(0, 4, 2):
            for b in range(0, 4, 2):
                quads[a:a + 2, b:b + 2] = sample(tex, frame[a:a + 2, b:b + 2], model, state)
        assert np.array_equal(whole, quads), model.name
        flat = frame.reshape(-1, 3)
        batch = sample(tex, flat, model, state)
        single = np.concatenate([sample(tex, flat[k:k + 1], model, state) for k in range(len(flat))])
        assert np.array_equal(batch, single), model.name
        assert whole.dtype == (np.int64 if model.kind == "fixed" else model.dtype)


def test_coords_validation_and_shapes() -> None:
    tex = texture_2d(_img4())
    assert sample(tex, np.zeros((0, 3)), R200).shape == (0, 4)
    assert sample(tex, np.zeros((3, 5, 3)), R200).shape == (3, 5, 4)
    assert sample(tex, np.zeros((7, 2)), R200).shape == (7, 4)
    with pytest.raises(Exception, match=r"\(\.\.\., 3\)"):
        sample(texture_cube(np.zeros((6, 2, 2, 4), np.uint8)), np.zeros((4, 2)), R200)
    huge = xy([1e300, -np.inf, np.nan], [np.inf, 1e-300, -5e20])
    for model in MODELS.values():
        for mode in ADDRESS:
            r = sample(tex.with_sampler(address=mode, filter="linear"), huge, model)
            assert np.all(np.isfinite(np.asarray(r, dtype=float)))


def test_unknown_filter_kind_is_an_error() -> None:
    # A model whose filter kind the sampler does not have gets a clear error, never another
    # model's filter (every entry point: general, fast-path and kernel-table requests alike).
    from ps14.diagnostics import InputError
    from ps14.engines import kernel_sampling

    class Odd(type(R200)):  # type: ignore[misc]
        @property
        def filter_kind(self) -> str:  # type: ignore[override]
            return "bogus"

    tex = texture_2d(_img4())
    for entry in (lambda: sample(tex, xy([0.5], [0.5]), Odd()),
                  lambda: sample(tex.with_sampler(filter="linear"), np.zeros((2, 2, 3)), Odd()),
                  lambda: kernel_sampling.stage_tables(tex, None, Odd())):
        with pytest.raises(InputError, match="unknown filter_kind 'bogus'"):
            entry()


def test_swiftshader_texel_rules_are_the_models_own() -> None:
    # The sampler runs the steps SwiftShader's model gives it (kernel_call("tex_*")), so a model
    # derived from it that changes one rule gets that rule and nothing else changes.
    from dataclasses import dataclass

    from ps14.models.swiftshader import SwiftShader, sw_address

    def clamp_everything(u: np.ndarray, mode: int) -> np.ndarray:
        return np.asarray(sw_address(u, 2))

    @dataclass(frozen=True)
    class Clamping(SwiftShader):
        name: str = "swiftshader-clamping"

        def kernel_call(self, name: str, *static: object) -> tuple:  # type: ignore[override]
            return (clamp_everything, ()) if name == "tex_address" else super().kernel_call(name, *static)

    tex = texture_2d(_img4(), filter="point", address="wrap")
    uv = xy([0.02, 0.5, 0.98, 1.3], [0.5, 0.02, 0.98, -0.4])
    ours, base = sample(tex, uv, Clamping()), sample(tex, uv, get_model("swiftshader"))
    assert np.array_equal(ours, sample(tex.with_sampler(address="clamp"), uv, get_model("swiftshader")))
    assert not np.array_equal(ours, base)
