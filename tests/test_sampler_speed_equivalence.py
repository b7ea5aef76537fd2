"""The optimised sampler reproduces the pre-optimisation results bit for bit.

Golden hashes (:data:`GOLDEN`) were produced by the sampler *before* the speed work (the
``sample()`` path as of the 69/126/123/222 ms-per-Mpixel benchmark table) on deterministic random
cases: 2-D, cube and volume textures in many formats, with and without mips, random sampler states
(every address mode, point / linear min and mag, mip none / point / linear, LOD bias, max mip level,
border colours, cube tie rules and zero signs) and random coordinates (quad layout for the LOD rule,
flat batches, odd shapes, out-of-range, NaN, inf, huge values, exact texel edges, axis ties, signed
zeros and zero vectors), for every number model plus r200 variants (other sub-texel and fraction
bits). Each hash is sha256 over dtype, shape and bytes of the output, so any changed bit fails.

``select_face`` is checked against a verbatim copy of the old implementation (:func:`_old_select_face`).

Regenerate (only when a semantic change is intended, never for a speed change):
``python tests/test_sampler_speed_equivalence.py > /tmp/golden.txt``.
"""

from __future__ import annotations

import hashlib
from collections.abc import Callable, Iterator
from dataclasses import replace
from typing import Any

import numpy as np
import pytest
from numpy.typing import NDArray

from ps14.models import MODELS, NumberModel, get_model
from ps14.textures import cubegeom, dds
from ps14.textures.formats import get_format
from ps14.textures.sampler import sample
from ps14.textures.texture import SamplerState, Texture, texture_2d, texture_cube, texture_volume

ADDRESS = ("wrap", "mirror", "clamp", "border", "mirroronce")
FORMATS_2D = ("A8R8G8B8", "X8R8G8B8", "L8", "V8U8", "R5G6B5", "A32B32G32R32F", "A8L8", "A8",
              "A4R4G4B4", "A1R5G5B5", "Q8W8V8U8", "L16", "G16R16", "V16U16", "R16F", "G32R32F",
              "A16B16G16R16F")
FORMATS_CUBE = ("A8R8G8B8", "X8R8G8B8", "L8", "V8U8", "R5G6B5", "A32B32G32R32F", "L16", "V16U16")


def _models() -> dict[str, NumberModel]:
    r200: Any = get_model("r200")
    out = dict(MODELS)
    out["r200-f6"] = replace(r200, name="r200-f6", subtexel_bits=6)
    out["r200-f14"] = replace(r200, name="r200-f14", subtexel_bits=14)  # the int64 path
    out["r200-q10"] = replace(r200, name="r200-q10", frac_bits=10)
    return out


def _digest(a: NDArray[Any]) -> str:
    a = np.ascontiguousarray(a)
    h = hashlib.sha256(f"{a.dtype.str}{a.shape}".encode())
    h.update(a.tobytes())
    return h.hexdigest()[:20]


def _raw_texels(rng: np.random.Generator, fmt_name: str, shape: tuple[int, ...]) -> NDArray[Any]:
    """Source channel values of a format: random, with the extreme codes over-represented."""
    info = dds.FORMATS[fmt_name]
    fmt = get_format(fmt_name)
    n = len(fmt.source)
    if fmt.is_float:
        v = rng.normal(0.0, 1.5, (*shape, n))
        v[rng.random(v.shape) < 0.05] = 1e4
        v[rng.random(v.shape) < 0.05] = -0.0
        return v.astype(np.float32)
    lo = np.array(info.min_values, dtype=np.int64)
    hi = np.array(info.max_values, dtype=np.int64)
    iv = rng.integers(lo, hi + 1, (*shape, n))
    r = rng.random(iv.shape)
    iv = np.where(r < 0.08, lo, np.where(r > 0.92, hi, iv))
    return iv.astype(fmt.dtype)


def _specials(n: int) -> NDArray[np.float64]:
    edge = [k / n for k in range(-2, 2 * n + 3)] + [(k + 0.5) / n for k in range(-2, 2 * n + 2)]
    return np.array([0.0, -0.0, 1.0, 0.5, -1.3, 2.7, 1e10, -1e10, np.nan, np.inf, -np.inf, 1e-300,
                     2.0 ** 31 / n, -(2.0 ** 31) / n, 2.0 ** 40, 65535 / 65536, 1 + 2 ** -17,
                     *edge], dtype=np.float64)


def _state(rng: np.random.Generator, cube: bool) -> SamplerState:
    pick: Callable[[tuple[str, ...]], str] = lambda xs: str(xs[rng.integers(len(xs))])  # noqa: E731
    return SamplerState(
        address_u=pick(ADDRESS), address_v=pick(ADDRESS), address_w=pick(ADDRESS),  # type: ignore[arg-type]
        border_color=tuple(float(x) for x in rng.choice([0.0, 1.0, 0.25, 0.7, 0.5], 4)),  # type: ignore[arg-type]
        mag_filter=pick(("point", "linear")), min_filter=pick(("point", "linear")),  # type: ignore[arg-type]
        mip_filter=pick(("none", "point", "linear")),  # type: ignore[arg-type]
        lod_bias=float(rng.choice([0.0, 0.0, 0.5, -0.75, 1.3, -2.0])),
        max_mip_level=int(rng.choice([0, 0, 0, 1, 2])),
        cube_tie=pick(("zyx", "xyz", "swiftshader")) if cube else "zyx",  # type: ignore[arg-type]
        cube_zero_sign=pick(("positive", "signbit")) if cube else "positive",  # type: ignore[arg-type]
    )


def _coords_plane(rng: np.random.Generator, shape: tuple[int, ...], n: int, dims: int) -> NDArray[np.float64]:
    """Coordinates of a random affine map of the pixel grid (LODs from about -3 to +5), jittered,
    with special values sprinkled in."""
    ii: NDArray[Any]
    jj: NDArray[Any]
    if len(shape) == 2:
        ii, jj = np.meshgrid(np.arange(shape[0]), np.arange(shape[1]), indexing="ij")
    else:
        ii, jj = np.zeros(shape), np.arange(int(np.prod(shape))).reshape(shape)
    out = np.zeros((*shape, 3))
    for a in range(3):
        scale = 2.0 ** rng.uniform(-3, 5) / n * rng.choice([-1, 1])
        out[..., a] = rng.uniform(-1.5, 1.5) + (jj + 0.5) * scale + (ii + 0.5) * scale * rng.uniform(-1, 1)
    jit = rng.random(shape) < 0.3
    out[jit] += rng.normal(0, 0.05, (int(jit.sum()), 3))
    sp = _specials(n)
    mask = rng.random(out.shape) < 0.06
    out[mask] = rng.choice(sp, int(mask.sum()))
    if dims == 2 and rng.random() < 0.5:
        out[..., 2] = rng.choice(sp, shape)  # 2-D textures ignore z
    return out


def _coords_cube(rng: np.random.Generator, shape: tuple[int, ...]) -> NDArray[np.float64]:
    """Lookup vectors: smooth directions (quads with face changes), random ones and adversarial ones
    (axis ties, signed zeros, the zero vector, NaN, inf)."""
    if len(shape) == 2 and rng.random() < 0.6:
        ii, jj = np.meshgrid(np.arange(shape[0]), np.arange(shape[1]), indexing="ij")
        k = 2.0 ** rng.uniform(-4, 1)
        th = rng.uniform(0, 6.3) + (jj + 0.5) * k / shape[1] * 6
        ph = rng.uniform(0.2, 2.9) + (ii + 0.5) * k / shape[0] * 3
        v = np.stack([np.sin(ph) * np.cos(th), np.cos(ph), np.sin(ph) * np.sin(th)], -1)
        v = v * rng.choice([1.0, 0.01, 37.0])
    else:
        v = rng.normal(0, 1, (*shape, 3))
    flat = v.reshape(-1, 3)
    adv = np.array([[1, 1, 0], [1, -1, 0.5], [0.5, 1, -1], [1, 1, 1], [-1, -1, -1], [-1, 1, 1],
                    [0, 0, 0], [-0.0, -0.0, -0.0], [0, -0.0, 0], [-0.0, 0, 0], [0, 0, -0.0],
                    [2, 0, -2], [-3, 3, 0], [1e-310, 0, 0], [np.nan, 1, 0], [np.inf, 1, 0],
                    [1, np.inf, -np.inf], [1e300, 1e300, 1], [0.5, -0.5, 0.5]], dtype=np.float64)
    mask = rng.random(flat.shape[0]) < 0.15
    flat[mask] = adv[rng.integers(0, len(adv), int(mask.sum()))]
    return flat.reshape(v.shape)


def _cases() -> Iterator[tuple[str, Texture, NDArray[np.float64], SamplerState]]:
    """Deterministic (name, texture, coords, state) cases."""
    rng = np.random.default_rng(20240614)
    shapes_2d = [(8, 8), (5, 7), (16, 4), (1, 9), (32, 32)]
    for c in range(70):
        fmt = FORMATS_2D[c % len(FORMATS_2D)]
        h, w = shapes_2d[c % len(shapes_2d)]
        mips = bool(rng.random() < 0.6)
        tex = texture_2d(_raw_texels(rng, fmt, (h, w)), format=fmt, mips=mips)
        st = _state(rng, False)
        layout = [(16, 16), (12, 10), (7, 5), (200,), (6, 2)][c % 5]
        co = _coords_plane(rng, layout, max(h, w), 2)
        if c % 7 == 3:
            co = co[..., :2]
        yield f"2d-{c}-{fmt}", tex, co, st
    for c in range(40):
        fmt = FORMATS_CUBE[c % len(FORMATS_CUBE)]
        n = [4, 8, 1, 16][c % 4]
        mips = bool(rng.random() < 0.6)
        tex = texture_cube(_raw_texels(rng, fmt, (6, n, n)), format=fmt, mips=mips)
        st = _state(rng, True)
        layout = [(16, 16), (10, 12), (150,), (5, 3)][c % 4]
        yield f"cube-{c}-{fmt}", tex, _coords_cube(rng, layout), st
    for c in range(12):
        fmt = ("A8R8G8B8", "L16", "V8U8", "R32F")[c % 4]
        d, h, w = [(4, 4, 4), (3, 8, 2), (8, 8, 8)][c % 3]
        tex = texture_volume(_raw_texels(rng, fmt, (d, h, w)), format=fmt, mips=bool(rng.random() < 0.6))
        st = _state(rng, False)
        layout = [(8, 8), (100,), (6, 6)][c % 3]
        yield f"vol-{c}-{fmt}", tex, _coords_plane(rng, layout, max(d, h, w), 3), st


def compute_hashes() -> dict[str, str]:
    """Hash of every case's output for every model (the golden generator)."""
    out: dict[str, str] = {}
    models = _models()
    with np.errstate(all="ignore"):
        for name, tex, co, st in _cases():
            for mname, model in models.items():
                out[f"{name}/{mname}"] = _digest(sample(tex, co, model, st))
    return out



def test_golden_hashes() -> None:
    got = compute_hashes()
    assert set(got) == set(GOLDEN)
    bad = sorted(k for k in GOLDEN if got[k] != GOLDEN[k])
    assert not bad, f"{len(bad)} case(s) changed bits, e.g. {bad[:10]}"


def test_tile_split_independent() -> None:
    """A flat batch sampled in one call equals the same pixels sampled in two halves."""
    rng = np.random.default_rng(5)
    tex = texture_2d(_raw_texels(rng, "A8R8G8B8", (16, 16)), mips=True)
    st = SamplerState(mag_filter="linear", min_filter="linear", mip_filter="linear", address_u="border")
    co = _coords_plane(rng, (1000,), 16, 2)
    for model in _models().values():
        whole = sample(tex, co, model, st)
        halves = np.concatenate([sample(tex, co[:500], model, st), sample(tex, co[500:], model, st)])
        assert whole.tobytes() == halves.tobytes()


# -- select_face against the old implementation ---------------------------------------------------

_AXIS = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.float64)
_U = np.array([[0, 0, -1], [0, 0, 1], [1, 0, 0], [1, 0, 0], [1, 0, 0], [-1, 0, 0]], dtype=np.float64)
_V = np.array([[0, -1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1], [0, -1, 0], [0, -1, 0]], dtype=np.float64)


def _old_select_face(v: NDArray[np.floating], tie: str = "zyx", zero_sign: str = "positive",
                     ) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
    """Verbatim copy of ``cubegeom.select_face`` before the speed work (the oracle)."""
    v = np.asarray(v, dtype=np.float64)
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    ax, ay, az = np.abs(x), np.abs(y), np.abs(z)
    if tie == "zyx":
        zmaj = (az >= ax) & (az >= ay)
        ymaj = ~zmaj & (ay >= ax)
        xmaj = ~zmaj & ~ymaj
    elif tie == "xyz":
        xmaj = (ax >= ay) & (ax >= az)
        ymaj = ~xmaj & (ay >= az)
        zmaj = ~xmaj & ~ymaj
    elif tie == "swiftshader":
        xmaj = (ax > ay) & (ax >= az)
        ymaj = (ay > az) & (ay >= ax)
        zmaj = (az > ax) & (az >= ay)
        none = ~(xmaj | ymaj | zmaj)
        xmaj = xmaj | none
        ymaj = ymaj & ~xmaj
        zmaj = zmaj & ~xmaj & ~ymaj
    else:
        raise ValueError(tie)

    def negative(c: NDArray[np.floating]) -> NDArray[np.bool_]:
        return np.signbit(c) if zero_sign == "signbit" else c < 0

    face = np.where(xmaj, np.where(negative(x), 1, 0),
                    np.where(ymaj, np.where(negative(y), 3, 2), np.where(negative(z), 5, 4))).astype(np.int64)
    if tie == "swiftshader":
        face = np.where(none, 0, face)
    ma = np.where(xmaj, ax, np.where(ymaj, ay, az))
    u = _U[face]
    w = _V[face]
    sc = np.einsum("...i,...i->...", v, u)
    tc = np.einsum("...i,...i->...", v, w)
    safe = np.where(ma > 0, ma, 1.0)
    s = np.where(ma > 0, (sc / safe + 1.0) * 0.5, 0.5)
    t = np.where(ma > 0, (tc / safe + 1.0) * 0.5, 0.5)
    return face, s, t


def _adversarial_vectors(rng: np.random.Generator) -> NDArray[np.float64]:
    vals = np.array([0.0, -0.0, 1.0, -1.0, 0.5, -0.5, 2.0, 1e-310, -1e-310, 1e300, -1e300, np.inf,
                     -np.inf, np.nan, 3.0, -3.0, 0.1, 0.2, 0.3], dtype=np.float64)
    grid = np.stack(np.meshgrid(vals, vals, vals, indexing="ij"), -1).reshape(-1, 3)
    rnd = rng.normal(0, 1, (20000, 3)) * 10.0 ** rng.integers(-5, 5, (20000, 1))
    ties = rng.normal(0, 1, (6000, 3))
    k = np.arange(6000)
    ties[k % 3 == 0, 1] = ties[k % 3 == 0, 0] * rng.choice([-1, 1], int(np.sum(k % 3 == 0)))
    ties[k % 3 == 1, 2] = -ties[k % 3 == 1, 1]
    ties[k % 3 == 2] = np.abs(ties[k % 3 == 2, :1]) * rng.choice([-1.0, 1.0, -0.0], (2000, 3))
    return np.concatenate([grid, rnd, ties])


@pytest.mark.parametrize("tie", ["zyx", "xyz", "swiftshader"])
@pytest.mark.parametrize("zero_sign", ["positive", "signbit"])
def test_select_face_matches_old(tie: str, zero_sign: str) -> None:
    rng = np.random.default_rng(7)
    v = _adversarial_vectors(rng)
    with np.errstate(all="ignore"):
        want = _old_select_face(v, tie, zero_sign)
        got = cubegeom.select_face(v, tie, zero_sign)  # type: ignore[arg-type]
        # Also an (h, w, 3) layout and a non-contiguous, non-float64 input.
        img = v[: 64 * 100].reshape(64, 100, 3)
        want_img = _old_select_face(img[:, ::2], tie, zero_sign)
        got_img = cubegeom.select_face(img[:, ::2], tie, zero_sign)  # type: ignore[arg-type]
        v32 = v.astype(np.float32)
        want32 = _old_select_face(v32, tie, zero_sign)
        got32 = cubegeom.select_face(v32, tie, zero_sign)  # type: ignore[arg-type]
        one = [(_old_select_face(r, tie, zero_sign), cubegeom.select_face(r, tie, zero_sign))  # type: ignore[arg-type]
               for r in v[::997]]
    for w_, g_ in ((want, got), (want_img, got_img), (want32, got32), *one):
        for a, b in zip(w_, g_, strict=True):
            assert a.dtype == b.dtype and a.shape == b.shape
            assert a.tobytes() == b.tobytes()


#: Output hashes of the pre-optimisation sampler (see the module docstring).
GOLDEN: dict[str, str] = {
    '2d-0-A8R8G8B8/r200': '7352cbb385620dfefb2c',
    '2d-0-A8R8G8B8/swiftshader': '2ec29fc4d88a657a928c',
    '2d-0-A8R8G8B8/float32': '4ffdea3b377b287c3e05',
    '2d-0-A8R8G8B8/ideal': '95274ce96f18ca97ba40',
    '2d-0-A8R8G8B8/r200-f6': '7352cbb385620dfefb2c',
    '2d-0-A8R8G8B8/r200-f14': '57d0e104aac6580d9ef6',
    '2d-0-A8R8G8B8/r200-q10': '52b4547bad46287f09d8',
    '2d-1-X8R8G8B8/r200': 'bb652cc5176be2321a59',
    '2d-1-X8R8G8B8/swiftshader': '4d058c380b6286cfbe65',
    '2d-1-X8R8G8B8/float32': '5a397353a20e1775b2e9',
    '2d-1-X8R8G8B8/ideal': 'e0b8b454df84bc230d11',
    '2d-1-X8R8G8B8/r200-f6': 'c770c01b968a06d6502e',
    '2d-1-X8R8G8B8/r200-f14': 'd7b548267e61c7f090d7',
    '2d-1-X8R8G8B8/r200-q10': 'a4a99b52e26c073b1ea1',
    '2d-2-L8/r200': '54e9cf2092858cd934bf',
    '2d-2-L8/swiftshader': 'c1ff60211a0dab3b171a',
    '2d-2-L8/float32': '6c80dfca194f6805c420',
    '2d-2-L8/ideal': 'eb598eb8e251cf01fb99',
    '2d-2-L8/r200-f6': '54e9cf2092858cd934bf',
    '2d-2-L8/r200-f14': '54e9cf2092858cd934bf',
    '2d-2-L8/r200-q10': '4c113e3c4396048988ea',
    '2d-3-V8U8/r200': 'b29589f23b0bfc75bec5',
    '2d-3-V8U8/swiftshader': '6d192f11ee44af2351f7',
    '2d-3-V8U8/float32': '29a0d674977f68331926',
    '2d-3-V8U8/ideal': '1bc40b8ee7061f353fd3',
    '2d-3-V8U8/r200-f6': 'b29589f23b0bfc75bec5',
    '2d-3-V8U8/r200-f14': 'b29589f23b0bfc75bec5',
    '2d-3-V8U8/r200-q10': '5dbe8a5d48cda85dfa2c',
    '2d-4-R5G6B5/r200': '21ffa09ea0271c352b91',
    '2d-4-R5G6B5/swiftshader': '9f8b9d00d7310271cf18',
    '2d-4-R5G6B5/float32': '6ff448e0da8c4c1963da',
    '2d-4-R5G6B5/ideal': '52cc207b3ebc8a40b97f',
    '2d-4-R5G6B5/r200-f6': 'ae34a8f21a0f4a6a0d1e',
    '2d-4-R5G6B5/r200-f14': '30302caf787f06bcb654',
    '2d-4-R5G6B5/r200-q10': '63d848d94955a5620fad',
    '2d-5-A32B32G32R32F/r200': '8e012441122bf58e4ac5',
    '2d-5-A32B32G32R32F/swiftshader': 'fd8dd2fb27c5237e43cc',
    '2d-5-A32B32G32R32F/float32': 'cc0d2bfcaaf1a47615ed',
    '2d-5-A32B32G32R32F/ideal': 'da05007c89caee6bc360',
    '2d-5-A32B32G32R32F/r200-f6': '8e012441122bf58e4ac5',
    '2d-5-A32B32G32R32F/r200-f14': '8e012441122bf58e4ac5',
    '2d-5-A32B32G32R32F/r200-q10': 'eb1101f85d4f8402bffd',
    '2d-6-A8L8/r200': '2bf3a27ede0a28255920',
    '2d-6-A8L8/swiftshader': 'c138abeef31ceeaeb491',
    '2d-6-A8L8/float32': '5d045f4ccf0a58cd1711',
    '2d-6-A8L8/ideal': '9e4ac86e325ab0063fce',
    '2d-6-A8L8/r200-f6': '20d551c6d9d33e5a95cb',
    '2d-6-A8L8/r200-f14': '6a4ef77f153df64a4656',
    '2d-6-A8L8/r200-q10': '75e2224603c665eb443f',
    '2d-7-A8/r200': 'd250f1dd381e4c5de9f6',
    '2d-7-A8/swiftshader': 'df756df1fbca8aaf7a31',
    '2d-7-A8/float32': 'd98aa1b86f219165a40b',
    '2d-7-A8/ideal': '64b4c11fc782c2ad02bf',
    '2d-7-A8/r200-f6': 'd250f1dd381e4c5de9f6',
    '2d-7-A8/r200-f14': 'd250f1dd381e4c5de9f6',
    '2d-7-A8/r200-q10': '4d1a6f5de689a2339459',
    '2d-8-A4R4G4B4/r200': 'e2449a931a8e952a110c',
    '2d-8-A4R4G4B4/swiftshader': '0461c363318ba5aa6cc8',
    '2d-8-A4R4G4B4/float32': '0cbba79dda57484d1cd8',
    '2d-8-A4R4G4B4/ideal': '6f99030894b27b21a246',
    '2d-8-A4R4G4B4/r200-f6': '7b3b47d1545978ec4016',
    '2d-8-A4R4G4B4/r200-f14': '7a1206365c24cd2c9c68',
    '2d-8-A4R4G4B4/r200-q10': 'd0741b8b474e9aaf8e68',
    '2d-9-A1R5G5B5/r200': 'e7fea75d3350751a4b30',
    '2d-9-A1R5G5B5/swiftshader': '725a3ed7c993f11bcf59',
    '2d-9-A1R5G5B5/float32': '8a54d65373050877900a',
    '2d-9-A1R5G5B5/ideal': '777fe627e84bed102115',
    '2d-9-A1R5G5B5/r200-f6': '1e9905da69569c03ee54',
    '2d-9-A1R5G5B5/r200-f14': '1d59bd67c60846200944',
    '2d-9-A1R5G5B5/r200-q10': '64b21ed2979baf31ed51',
    '2d-10-Q8W8V8U8/r200': 'e4f8a2906a310e2aea07',
    '2d-10-Q8W8V8U8/swiftshader': '461d4ba4c34f9c7fc197',
    '2d-10-Q8W8V8U8/float32': '3ec04e76dab99674415f',
    '2d-10-Q8W8V8U8/ideal': 'ea6bb7ffe526bb989314',
    '2d-10-Q8W8V8U8/r200-f6': 'e4f8a2906a310e2aea07',
    '2d-10-Q8W8V8U8/r200-f14': 'e4f8a2906a310e2aea07',
    '2d-10-Q8W8V8U8/r200-q10': 'fe24fbb631f6c16b5c83',
    '2d-11-L16/r200': 'ae019b0d871e3caa8941',
    '2d-11-L16/swiftshader': '5ac5a931a28b607ebc28',
    '2d-11-L16/float32': '794c2d7ebb31e9fcd682',
    '2d-11-L16/ideal': 'c0dce19bf2836410ac9a',
    '2d-11-L16/r200-f6': 'ae019b0d871e3caa8941',
    '2d-11-L16/r200-f14': 'ae019b0d871e3caa8941',
    '2d-11-L16/r200-q10': 'd035b18bff76fffd5808',
    '2d-12-G16R16/r200': '34747d77e49ecd785438',
    '2d-12-G16R16/swiftshader': 'dc456dfc4332b0d82bf1',
    '2d-12-G16R16/float32': '673bfdf12f3df534f47f',
    '2d-12-G16R16/ideal': '370ff31114d62890dcb8',
    '2d-12-G16R16/r200-f6': '34747d77e49ecd785438',
    '2d-12-G16R16/r200-f14': '34747d77e49ecd785438',
    '2d-12-G16R16/r200-q10': '18af1bf39618fd770f0d',
    '2d-13-V16U16/r200': '60e3da030681c44f5eac',
    '2d-13-V16U16/swiftshader': 'fa98ce0b31310678635f',
    '2d-13-V16U16/float32': 'a4d63a3e1807b033792c',
    '2d-13-V16U16/ideal': 'ec173fbb031ebadea85c',
    '2d-13-V16U16/r200-f6': '60e3da030681c44f5eac',
    '2d-13-V16U16/r200-f14': '60e3da030681c44f5eac',
    '2d-13-V16U16/r200-q10': 'ae71bf9f79347caf07e2',
    '2d-14-R16F/r200': 'e22808ddb0affda70770',
    '2d-14-R16F/swiftshader': 'e22808ddb0affda70770',
    '2d-14-R16F/float32': '882ba595ffa7eb6eb96e',
    '2d-14-R16F/ideal': 'ffe8c5490063398fbc51',
    '2d-14-R16F/r200-f6': 'e22808ddb0affda70770',
    '2d-14-R16F/r200-f14': 'e22808ddb0affda70770',
    '2d-14-R16F/r200-q10': 'a0804c060aebd1ec76ae',
    '2d-15-G32R32F/r200': '1ed5ae4cb6d5a908abaa',
    '2d-15-G32R32F/swiftshader': 'b5c9ddf5fa9480d66386',
    '2d-15-G32R32F/float32': '97615b0bd61f8e8b9a5a',
    '2d-15-G32R32F/ideal': '879b2d72d8898b7cc94a',
    '2d-15-G32R32F/r200-f6': '1ed5ae4cb6d5a908abaa',
    '2d-15-G32R32F/r200-f14': '1ed5ae4cb6d5a908abaa',
    '2d-15-G32R32F/r200-q10': '23b98e498270872672bc',
    '2d-16-A16B16G16R16F/r200': '68b7d65064c7688eb47b',
    '2d-16-A16B16G16R16F/swiftshader': '68b7d65064c7688eb47b',
    '2d-16-A16B16G16R16F/float32': '9ff10967a54cdf33e30f',
    '2d-16-A16B16G16R16F/ideal': '4078b977feeb2a58391d',
    '2d-16-A16B16G16R16F/r200-f6': '68b7d65064c7688eb47b',
    '2d-16-A16B16G16R16F/r200-f14': '68b7d65064c7688eb47b',
    '2d-16-A16B16G16R16F/r200-q10': '487617a33ef666c99c50',
    '2d-17-A8R8G8B8/r200': '5c94aa21f22d0b0f8ae6',
    '2d-17-A8R8G8B8/swiftshader': '5b77d79d71a60d444263',
    '2d-17-A8R8G8B8/float32': '64632cceb1eb0cbbe688',
    '2d-17-A8R8G8B8/ideal': '315b6585f80185c437b1',
    '2d-17-A8R8G8B8/r200-f6': '5c94aa21f22d0b0f8ae6',
    '2d-17-A8R8G8B8/r200-f14': '5c94aa21f22d0b0f8ae6',
    '2d-17-A8R8G8B8/r200-q10': 'e55688302e6dbedf52f3',
    '2d-18-X8R8G8B8/r200': '12c1903991e6233a5316',
    '2d-18-X8R8G8B8/swiftshader': '9bef1d9c5b1fad6eaa71',
    '2d-18-X8R8G8B8/float32': '0eaf1f38116bd3aee491',
    '2d-18-X8R8G8B8/ideal': '36ebcf65d9d06a1844b4',
    '2d-18-X8R8G8B8/r200-f6': '12c1903991e6233a5316',
    '2d-18-X8R8G8B8/r200-f14': '12c1903991e6233a5316',
    '2d-18-X8R8G8B8/r200-q10': '0849e96f680971d332de',
    '2d-19-L8/r200': 'ee14860f473d3ff03a94',
    '2d-19-L8/swiftshader': '46c911b9bf49ce69ba92',
    '2d-19-L8/float32': '42061315b005b61d472e',
    '2d-19-L8/ideal': '5f047ba4ef219712d3a3',
    '2d-19-L8/r200-f6': '3e69364d8983656891f7',
    '2d-19-L8/r200-f14': 'f68bc1f6f90d71812777',
    '2d-19-L8/r200-q10': 'cb782466d2b70b6342bb',
    '2d-20-V8U8/r200': '706c2ba0dec3e941207c',
    '2d-20-V8U8/swiftshader': '2279e7ec5671c53f6836',
    '2d-20-V8U8/float32': '5a6310caad1a581f9a89',
    '2d-20-V8U8/ideal': '138e3f1dcf84701f488a',
    '2d-20-V8U8/r200-f6': '008ca3977ee07000c693',
    '2d-20-V8U8/r200-f14': '3316bd3e395aa5bcb286',
    '2d-20-V8U8/r200-q10': '11e8b83c7b143da7b795',
    '2d-21-R5G6B5/r200': '9878d150852f8dfded79',
    '2d-21-R5G6B5/swiftshader': '0074b133dc3d6216574f',
    '2d-21-R5G6B5/float32': '677ce12526a8f8a345b8',
    '2d-21-R5G6B5/ideal': '2079d447a2437f2a0f38',
    '2d-21-R5G6B5/r200-f6': '6280fa43a99d64d7a6e0',
    '2d-21-R5G6B5/r200-f14': '28383131718c597a9000',
    '2d-21-R5G6B5/r200-q10': 'dbf328c91ebb14e7723f',
    '2d-22-A32B32G32R32F/r200': 'd4083ee36ff5ee6e1335',
    '2d-22-A32B32G32R32F/swiftshader': 'd4083ee36ff5ee6e1335',
    '2d-22-A32B32G32R32F/float32': 'af75af072613541e1bfc',
    '2d-22-A32B32G32R32F/ideal': '539141e5e60165a1c85a',
    '2d-22-A32B32G32R32F/r200-f6': 'd4083ee36ff5ee6e1335',
    '2d-22-A32B32G32R32F/r200-f14': 'd4083ee36ff5ee6e1335',
    '2d-22-A32B32G32R32F/r200-q10': '0d65f679dae48f45a3ee',
    '2d-23-A8L8/r200': '9d6c625902f909f73bf0',
    '2d-23-A8L8/swiftshader': '756707e19a235113a8c2',
    '2d-23-A8L8/float32': 'a09903e014ac3305b356',
    '2d-23-A8L8/ideal': 'e33e0ee8b1429cd90b8f',
    '2d-23-A8L8/r200-f6': '9d6c625902f909f73bf0',
    '2d-23-A8L8/r200-f14': '9d6c625902f909f73bf0',
    '2d-23-A8L8/r200-q10': 'ba62c7a7bd5c63991550',
    '2d-24-A8/r200': '6f6a1f48699ef6056a9e',
    '2d-24-A8/swiftshader': 'f9be38b962c6093275c0',
    '2d-24-A8/float32': '571f7e5c2d4ec4e93163',
    '2d-24-A8/ideal': 'a5e443fd1a42cefaf010',
    '2d-24-A8/r200-f6': '9547a887aedb4fc988f3',
    '2d-24-A8/r200-f14': '57b050b968d1a1483385',
    '2d-24-A8/r200-q10': '90df6cefd91e49bc52c4',
    '2d-25-A4R4G4B4/r200': '8f039e6750ace8b1cde9',
    '2d-25-A4R4G4B4/swiftshader': '10f5fb05c1117737c5a0',
    '2d-25-A4R4G4B4/float32': 'bb345fd3b6d2357ee041',
    '2d-25-A4R4G4B4/ideal': '3cffe7b739951a441031',
    '2d-25-A4R4G4B4/r200-f6': '1fd7072db36db5a9dde9',
    '2d-25-A4R4G4B4/r200-f14': '1459782bbb78b50a8623',
    '2d-25-A4R4G4B4/r200-q10': 'baefabec2e1c631cbcca',
    '2d-26-A1R5G5B5/r200': 'c1c5abb7de8c6dede1a7',
    '2d-26-A1R5G5B5/swiftshader': 'bcd34d5bae58f1cb53b4',
    '2d-26-A1R5G5B5/float32': 'b72130f1d93a520fd608',
    '2d-26-A1R5G5B5/ideal': '456bc61a55bdc6296ff5',
    '2d-26-A1R5G5B5/r200-f6': '0d10ef3f67ecc294d8f3',
    '2d-26-A1R5G5B5/r200-f14': '25b1818f34d8a3ea1bf4',
    '2d-26-A1R5G5B5/r200-q10': 'e6371fd471cb657d23d7',
    '2d-27-Q8W8V8U8/r200': '6469a332a081d3cf4683',
    '2d-27-Q8W8V8U8/swiftshader': 'acd2e4ea13e4ac8b3a70',
    '2d-27-Q8W8V8U8/float32': '3724a6f8982248de433b',
    '2d-27-Q8W8V8U8/ideal': '412dea384e643ddc8eca',
    '2d-27-Q8W8V8U8/r200-f6': '6469a332a081d3cf4683',
    '2d-27-Q8W8V8U8/r200-f14': '6469a332a081d3cf4683',
    '2d-27-Q8W8V8U8/r200-q10': '99c809ee2618cbac4510',
    '2d-28-L16/r200': '837dfae6229b9e6e851e',
    '2d-28-L16/swiftshader': '86cc82a5cc89d3cc214b',
    '2d-28-L16/float32': 'a09f9a88e3d8dd7dde6c',
    '2d-28-L16/ideal': '1ecea1ef03676ea054dc',
    '2d-28-L16/r200-f6': '837dfae6229b9e6e851e',
    '2d-28-L16/r200-f14': '837dfae6229b9e6e851e',
    '2d-28-L16/r200-q10': '5fb366578be89d7011d7',
    '2d-29-G16R16/r200': '33076246ff60171d758e',
    '2d-29-G16R16/swiftshader': '93eb5860669fa5c99690',
    '2d-29-G16R16/float32': '318e0b5810fd6812523c',
    '2d-29-G16R16/ideal': '7184b442dbd5d1a59005',
    '2d-29-G16R16/r200-f6': '33076246ff60171d758e',
    '2d-29-G16R16/r200-f14': '33076246ff60171d758e',
    '2d-29-G16R16/r200-q10': '14347067b47aa922cefe',
    '2d-30-V16U16/r200': 'b65af1831dcfbfe04676',
    '2d-30-V16U16/swiftshader': 'f3a72bb3e745a0f2dbcb',
    '2d-30-V16U16/float32': '567b1b856acab4f3a475',
    '2d-30-V16U16/ideal': '5ec72f0c48fd4c93a6b0',
    '2d-30-V16U16/r200-f6': 'b65af1831dcfbfe04676',
    '2d-30-V16U16/r200-f14': 'b65af1831dcfbfe04676',
    '2d-30-V16U16/r200-q10': '34ed8917b9151d23a323',
    '2d-31-R16F/r200': '4e33a1073beb7d168df3',
    '2d-31-R16F/swiftshader': '4e33a1073beb7d168df3',
    '2d-31-R16F/float32': '5a927b1a54cab454876d',
    '2d-31-R16F/ideal': 'be08faf992511926185b',
    '2d-31-R16F/r200-f6': '4e33a1073beb7d168df3',
    '2d-31-R16F/r200-f14': '4e33a1073beb7d168df3',
    '2d-31-R16F/r200-q10': 'bb0e55856dca9608620f',
    '2d-32-G32R32F/r200': '7643f1798e4fe105c022',
    '2d-32-G32R32F/swiftshader': '524be34f930a2039286f',
    '2d-32-G32R32F/float32': 'cbffb47d6aae603febe3',
    '2d-32-G32R32F/ideal': '49c288ca500c0816bf8a',
    '2d-32-G32R32F/r200-f6': '7643f1798e4fe105c022',
    '2d-32-G32R32F/r200-f14': '7643f1798e4fe105c022',
    '2d-32-G32R32F/r200-q10': 'c2408c285297ee46cfad',
    '2d-33-A16B16G16R16F/r200': 'd86150140b30fd3fb772',
    '2d-33-A16B16G16R16F/swiftshader': 'd86150140b30fd3fb772',
    '2d-33-A16B16G16R16F/float32': '0239fd8739e9bf50c8db',
    '2d-33-A16B16G16R16F/ideal': 'de0f490483d81d363ad1',
    '2d-33-A16B16G16R16F/r200-f6': 'd86150140b30fd3fb772',
    '2d-33-A16B16G16R16F/r200-f14': 'd86150140b30fd3fb772',
    '2d-33-A16B16G16R16F/r200-q10': '95df5fe14e3d325fee6d',
    '2d-34-A8R8G8B8/r200': 'f5f2a5db0021af806ecc',
    '2d-34-A8R8G8B8/swiftshader': '4d8dbed225ddc13dfac2',
    '2d-34-A8R8G8B8/float32': '6ac656238443878af755',
    '2d-34-A8R8G8B8/ideal': 'ec5b9b33b1cb54b465bf',
    '2d-34-A8R8G8B8/r200-f6': 'b87e3d4853a621674652',
    '2d-34-A8R8G8B8/r200-f14': '6670b585d10cc20daa39',
    '2d-34-A8R8G8B8/r200-q10': '8a4be1bb8bd5008d0b41',
    '2d-35-X8R8G8B8/r200': '74645a9fe41e0145d59f',
    '2d-35-X8R8G8B8/swiftshader': '6f5d8d0c36f4af0590bc',
    '2d-35-X8R8G8B8/float32': '6b24e9bcbdb4b1a9d316',
    '2d-35-X8R8G8B8/ideal': 'f2390f999df5fc226731',
    '2d-35-X8R8G8B8/r200-f6': 'd2cd1850327d02952284',
    '2d-35-X8R8G8B8/r200-f14': '9b4bfaab96e5ffc8a53f',
    '2d-35-X8R8G8B8/r200-q10': '7e5b23b34ff11b16021f',
    '2d-36-L8/r200': 'cc715b93ef5e196eb0d2',
    '2d-36-L8/swiftshader': 'aa8718cb2f3a9c28a5a2',
    '2d-36-L8/float32': 'f298e74196edeb5e3d69',
    '2d-36-L8/ideal': '752060161498fd4a204c',
    '2d-36-L8/r200-f6': 'cc715b93ef5e196eb0d2',
    '2d-36-L8/r200-f14': 'cc715b93ef5e196eb0d2',
    '2d-36-L8/r200-q10': '641819dbcf8e4cd1ddff',
    '2d-37-V8U8/r200': 'd5805a66b311dcd5bd3f',
    '2d-37-V8U8/swiftshader': '5a54eeaca08c15fb2106',
    '2d-37-V8U8/float32': '3e0726dbe7c6b4db54a7',
    '2d-37-V8U8/ideal': 'fa2d1c9bafa6b290ef25',
    '2d-37-V8U8/r200-f6': 'e9346e3a3b0a902dba02',
    '2d-37-V8U8/r200-f14': 'c05fa1194f59c24b4fda',
    '2d-37-V8U8/r200-q10': '9ea4130f81d090c1f112',
    '2d-38-R5G6B5/r200': 'a854aada86155dc79081',
    '2d-38-R5G6B5/swiftshader': '75a509a85b104c90ba9a',
    '2d-38-R5G6B5/float32': '1d90f4fefeb779091d93',
    '2d-38-R5G6B5/ideal': '1476d37a1ccd268db875',
    '2d-38-R5G6B5/r200-f6': 'a854aada86155dc79081',
    '2d-38-R5G6B5/r200-f14': 'a854aada86155dc79081',
    '2d-38-R5G6B5/r200-q10': '8d36883504e542fce70d',
    '2d-39-A32B32G32R32F/r200': '9b6c5a301810db60cb3c',
    '2d-39-A32B32G32R32F/swiftshader': '9b6c5a301810db60cb3c',
    '2d-39-A32B32G32R32F/float32': '8494d7f94b923434786e',
    '2d-39-A32B32G32R32F/ideal': '1c401572fdedfd89209a',
    '2d-39-A32B32G32R32F/r200-f6': '9b6c5a301810db60cb3c',
    '2d-39-A32B32G32R32F/r200-f14': '9b6c5a301810db60cb3c',
    '2d-39-A32B32G32R32F/r200-q10': '3a4caf5831e9d05acf47',
    '2d-40-A8L8/r200': '0ca706eae482b26d70f3',
    '2d-40-A8L8/swiftshader': 'a49a4b1f523b23825e30',
    '2d-40-A8L8/float32': '7eb50a2f323b3b6591ff',
    '2d-40-A8L8/ideal': 'afd89757e76608b06da4',
    '2d-40-A8L8/r200-f6': '0ca706eae482b26d70f3',
    '2d-40-A8L8/r200-f14': '0ca706eae482b26d70f3',
    '2d-40-A8L8/r200-q10': 'd80e9eab75c940a2dea1',
    '2d-41-A8/r200': 'cea91ae66e1a2583d72a',
    '2d-41-A8/swiftshader': '2005122faca3301b57c1',
    '2d-41-A8/float32': 'e44853385bf1f9053eae',
    '2d-41-A8/ideal': 'f6263d9861403549f6a6',
    '2d-41-A8/r200-f6': '99b833db88cc932afaa1',
    '2d-41-A8/r200-f14': '62d38d4b33ecbaae0c2f',
    '2d-41-A8/r200-q10': '12391d562391e3ce8651',
    '2d-42-A4R4G4B4/r200': '297f51ab13c76db9ba2a',
    '2d-42-A4R4G4B4/swiftshader': '6b04c9fcfdc6738610eb',
    '2d-42-A4R4G4B4/float32': '025041be95e975398f05',
    '2d-42-A4R4G4B4/ideal': '125692b4ace393dc4d89',
    '2d-42-A4R4G4B4/r200-f6': '674641778f7d6e165081',
    '2d-42-A4R4G4B4/r200-f14': 'f4efd50cd6cbea818eca',
    '2d-42-A4R4G4B4/r200-q10': 'b38772648e0b28619853',
    '2d-43-A1R5G5B5/r200': '8d1f43c00072eee186a9',
    '2d-43-A1R5G5B5/swiftshader': '0e390d11a4e3ddc7df70',
    '2d-43-A1R5G5B5/float32': '890553e8f1465d53522a',
    '2d-43-A1R5G5B5/ideal': 'dc669466f2b13757a882',
    '2d-43-A1R5G5B5/r200-f6': '3d1c5f83541afc63e4fb',
    '2d-43-A1R5G5B5/r200-f14': '47efbb18794c6a0c5c97',
    '2d-43-A1R5G5B5/r200-q10': '5948fc6b831dfb3b1d94',
    '2d-44-Q8W8V8U8/r200': 'cba8c9c47746ac4757c4',
    '2d-44-Q8W8V8U8/swiftshader': 'a6e32ed90b06f7f45c76',
    '2d-44-Q8W8V8U8/float32': '69bfd070cc62754df9ae',
    '2d-44-Q8W8V8U8/ideal': '92615313a7426598abf1',
    '2d-44-Q8W8V8U8/r200-f6': 'cba8c9c47746ac4757c4',
    '2d-44-Q8W8V8U8/r200-f14': 'cba8c9c47746ac4757c4',
    '2d-44-Q8W8V8U8/r200-q10': 'ac3f35a685f6747abdb1',
    '2d-45-L16/r200': '7fa1150c70876a5091c9',
    '2d-45-L16/swiftshader': '40c11a5e682038033aa7',
    '2d-45-L16/float32': '75c15b452757ec87112d',
    '2d-45-L16/ideal': 'ff6b39913440e2273791',
    '2d-45-L16/r200-f6': '7fa1150c70876a5091c9',
    '2d-45-L16/r200-f14': '7fa1150c70876a5091c9',
    '2d-45-L16/r200-q10': '2cf46312d54c5845665b',
    '2d-46-G16R16/r200': '4e8348faa86da05f6f0b',
    '2d-46-G16R16/swiftshader': '1041d82453b6ed3ec682',
    '2d-46-G16R16/float32': 'b84dd2dd79cb115a1498',
    '2d-46-G16R16/ideal': 'fb9903054d66501f9c76',
    '2d-46-G16R16/r200-f6': 'd8b617aa4d1876d15f59',
    '2d-46-G16R16/r200-f14': 'c5c15ed9b0b1dca8bc19',
    '2d-46-G16R16/r200-q10': '3df7293c6b76cf63d63e',
    '2d-47-V16U16/r200': 'dce62a898f5b9f9b30e1',
    '2d-47-V16U16/swiftshader': '75a78caf8f76a59f994e',
    '2d-47-V16U16/float32': '1d07f0651989a9d95d91',
    '2d-47-V16U16/ideal': '82c9030291cd100def3d',
    '2d-47-V16U16/r200-f6': 'dce62a898f5b9f9b30e1',
    '2d-47-V16U16/r200-f14': 'dce62a898f5b9f9b30e1',
    '2d-47-V16U16/r200-q10': '3d02f702f60a16ad7afc',
    '2d-48-R16F/r200': '62e3f510ff5e30d74612',
    '2d-48-R16F/swiftshader': '7e4a6c8561c741402c6c',
    '2d-48-R16F/float32': '28061736f9d192c681ba',
    '2d-48-R16F/ideal': '3d964af017e7a04479b5',
    '2d-48-R16F/r200-f6': '62e3f510ff5e30d74612',
    '2d-48-R16F/r200-f14': '62e3f510ff5e30d74612',
    '2d-48-R16F/r200-q10': 'b288ae78a4de3cdbb2f3',
    '2d-49-G32R32F/r200': '4c7daa2735773a6364c9',
    '2d-49-G32R32F/swiftshader': '4c7daa2735773a6364c9',
    '2d-49-G32R32F/float32': 'd55d151a8f53a4d96ee1',
    '2d-49-G32R32F/ideal': '6249d61218a6f413c928',
    '2d-49-G32R32F/r200-f6': '4c7daa2735773a6364c9',
    '2d-49-G32R32F/r200-f14': '4c7daa2735773a6364c9',
    '2d-49-G32R32F/r200-q10': 'd87e62b13a023b4fd0e4',
    '2d-50-A16B16G16R16F/r200': 'fc156ab3565d1717924b',
    '2d-50-A16B16G16R16F/swiftshader': 'c30b654aab49e7208f94',
    '2d-50-A16B16G16R16F/float32': '3f4033b70fdb58d9256c',
    '2d-50-A16B16G16R16F/ideal': '6def6cbeeaba088a06ed',
    '2d-50-A16B16G16R16F/r200-f6': 'fc156ab3565d1717924b',
    '2d-50-A16B16G16R16F/r200-f14': 'fc156ab3565d1717924b',
    '2d-50-A16B16G16R16F/r200-q10': 'adf558bdf6f0fdc3a4da',
    '2d-51-A8R8G8B8/r200': 'a9aadc618af529df5062',
    '2d-51-A8R8G8B8/swiftshader': '3d6e0b881426aec625de',
    '2d-51-A8R8G8B8/float32': 'ce418f7ba82b88f53e18',
    '2d-51-A8R8G8B8/ideal': '9645288c0993aa3ba46a',
    '2d-51-A8R8G8B8/r200-f6': 'f481814318164fe963e9',
    '2d-51-A8R8G8B8/r200-f14': '7d98d0a225c12002db10',
    '2d-51-A8R8G8B8/r200-q10': '709cdbdf95f29dd8abfb',
    '2d-52-X8R8G8B8/r200': '569f50cf2f6329241509',
    '2d-52-X8R8G8B8/swiftshader': 'd54fda979f70767da771',
    '2d-52-X8R8G8B8/float32': '52bf2176b54bf660d2f7',
    '2d-52-X8R8G8B8/ideal': '58cfe93f21dae0275e09',
    '2d-52-X8R8G8B8/r200-f6': '569f50cf2f6329241509',
    '2d-52-X8R8G8B8/r200-f14': '569f50cf2f6329241509',
    '2d-52-X8R8G8B8/r200-q10': 'bea3d6dc3d6b9f73e1b4',
    '2d-53-L8/r200': 'b96b85b272399eefa0ee',
    '2d-53-L8/swiftshader': '95aa783f330fe1f68b0b',
    '2d-53-L8/float32': '155dd2c89aa004e400f8',
    '2d-53-L8/ideal': '4733110d2bfca3085c01',
    '2d-53-L8/r200-f6': 'b96b85b272399eefa0ee',
    '2d-53-L8/r200-f14': 'b96b85b272399eefa0ee',
    '2d-53-L8/r200-q10': 'cc3ac8bbd3ade4662cc6',
    '2d-54-V8U8/r200': '8e6f305ba1db40ff135c',
    '2d-54-V8U8/swiftshader': '3f00b074473fcae12e8c',
    '2d-54-V8U8/float32': '5b3eba743c6d6842b126',
    '2d-54-V8U8/ideal': 'e520c55957fde4c0cdf2',
    '2d-54-V8U8/r200-f6': 'c84ccae6aac1b71034f8',
    '2d-54-V8U8/r200-f14': 'ce8eaae5b09c2571f54c',
    '2d-54-V8U8/r200-q10': '54c91399832d9158a9a2',
    '2d-55-R5G6B5/r200': '9e378734ad0d165e5c95',
    '2d-55-R5G6B5/swiftshader': '41a49f6aa4b1688f7c3a',
    '2d-55-R5G6B5/float32': '80161bb576e84b0ceca6',
    '2d-55-R5G6B5/ideal': '27ddd3c2bf3a86dbffea',
    '2d-55-R5G6B5/r200-f6': '2d665497fb836e8c4f43',
    '2d-55-R5G6B5/r200-f14': '901aa701e7cfa5bb4932',
    '2d-55-R5G6B5/r200-q10': '51cb12f48ff12ae828e7',
    '2d-56-A32B32G32R32F/r200': '582905495e03034becd6',
    '2d-56-A32B32G32R32F/swiftshader': '582905495e03034becd6',
    '2d-56-A32B32G32R32F/float32': '9967952017cb20278d07',
    '2d-56-A32B32G32R32F/ideal': '6497896a200bc0ce6169',
    '2d-56-A32B32G32R32F/r200-f6': '582905495e03034becd6',
    '2d-56-A32B32G32R32F/r200-f14': '582905495e03034becd6',
    '2d-56-A32B32G32R32F/r200-q10': 'e2183dcc4d2d3d60000d',
    '2d-57-A8L8/r200': '844529497e065fd6cbd8',
    '2d-57-A8L8/swiftshader': '5ef9b9da9a8fe5403bce',
    '2d-57-A8L8/float32': '795185f968ced79ba773',
    '2d-57-A8L8/ideal': '1b27ebb5dcfb806b1e5b',
    '2d-57-A8L8/r200-f6': '5b98bf3d6344e5374c5a',
    '2d-57-A8L8/r200-f14': 'd209d903a5cb4b0e1cac',
    '2d-57-A8L8/r200-q10': '0c8a2233e5af0c2d06a8',
    '2d-58-A8/r200': '38c80d17a3f51bc9b175',
    '2d-58-A8/swiftshader': '650696d4a3eb2ebe044e',
    '2d-58-A8/float32': 'b2abaa2f6570180628b0',
    '2d-58-A8/ideal': 'c881261532360c6a0de9',
    '2d-58-A8/r200-f6': '38c80d17a3f51bc9b175',
    '2d-58-A8/r200-f14': '38c80d17a3f51bc9b175',
    '2d-58-A8/r200-q10': 'c71fba7b787b03ffc69b',
    '2d-59-A4R4G4B4/r200': '936ac979a118c7ed29a8',
    '2d-59-A4R4G4B4/swiftshader': 'dd39daa7c4c0a41f5fb9',
    '2d-59-A4R4G4B4/float32': '9a11bd87992eed6a8c8e',
    '2d-59-A4R4G4B4/ideal': '539d5db91c29be5afcea',
    '2d-59-A4R4G4B4/r200-f6': '936ac979a118c7ed29a8',
    '2d-59-A4R4G4B4/r200-f14': '936ac979a118c7ed29a8',
    '2d-59-A4R4G4B4/r200-q10': '126cde3cab2878b074e0',
    '2d-60-A1R5G5B5/r200': '60adc6df7cdda73a59a6',
    '2d-60-A1R5G5B5/swiftshader': 'cf130a605eb032cc0704',
    '2d-60-A1R5G5B5/float32': '5e4cf811e092e0b093dd',
    '2d-60-A1R5G5B5/ideal': '95445f28d63bb8c13d77',
    '2d-60-A1R5G5B5/r200-f6': '07538ff72468200d9e48',
    '2d-60-A1R5G5B5/r200-f14': 'dda6c825a79752d7d825',
    '2d-60-A1R5G5B5/r200-q10': '744a134d2bfaa062067c',
    '2d-61-Q8W8V8U8/r200': '6056e6d030b95b9d9c55',
    '2d-61-Q8W8V8U8/swiftshader': 'a29d494c32a91ca01600',
    '2d-61-Q8W8V8U8/float32': '851dc69eb21b487b7083',
    '2d-61-Q8W8V8U8/ideal': '34e600768336036f861b',
    '2d-61-Q8W8V8U8/r200-f6': '7e3a7038bedbd1c83d44',
    '2d-61-Q8W8V8U8/r200-f14': '97ea267ce3b9fcf4af68',
    '2d-61-Q8W8V8U8/r200-q10': 'e2f4a38d90574730bcc8',
    '2d-62-L16/r200': 'aa2807a4058e9fb76df4',
    '2d-62-L16/swiftshader': '5106ce46d0815e3d4a35',
    '2d-62-L16/float32': '0e16c1fd60a4f5d4700f',
    '2d-62-L16/ideal': 'c5e6bcd298cf25ce8296',
    '2d-62-L16/r200-f6': '40d184794106b7653ff7',
    '2d-62-L16/r200-f14': 'ef301df446f72a241f51',
    '2d-62-L16/r200-q10': 'e5ca982e879897c50aa6',
    '2d-63-G16R16/r200': '477ec845fabaa6744df0',
    '2d-63-G16R16/swiftshader': 'f1982bbba5fb28f91002',
    '2d-63-G16R16/float32': '240b590ff8803386052a',
    '2d-63-G16R16/ideal': 'fcca275e6361bee58306',
    '2d-63-G16R16/r200-f6': '477ec845fabaa6744df0',
    '2d-63-G16R16/r200-f14': '477ec845fabaa6744df0',
    '2d-63-G16R16/r200-q10': 'c3777419b46286ca5b73',
    '2d-64-V16U16/r200': '9f2b3cf23043fb14b80a',
    '2d-64-V16U16/swiftshader': '44eda57b37d8cb5467bf',
    '2d-64-V16U16/float32': 'e44dc2f52472f0a27cf4',
    '2d-64-V16U16/ideal': '51e62249d57fbca12737',
    '2d-64-V16U16/r200-f6': '9f2b3cf23043fb14b80a',
    '2d-64-V16U16/r200-f14': '9f2b3cf23043fb14b80a',
    '2d-64-V16U16/r200-q10': '95095d209197fd1dacc4',
    '2d-65-R16F/r200': 'f605ac1b3cc70f1b734f',
    '2d-65-R16F/swiftshader': 'ffa090d89cdfb85965e7',
    '2d-65-R16F/float32': 'a239ea202eda7f72d150',
    '2d-65-R16F/ideal': '367bfe75f8b443792d31',
    '2d-65-R16F/r200-f6': 'f605ac1b3cc70f1b734f',
    '2d-65-R16F/r200-f14': 'f605ac1b3cc70f1b734f',
    '2d-65-R16F/r200-q10': '21c0b14ce10703a516ec',
    '2d-66-G32R32F/r200': 'd730e9ef06e3c36faef0',
    '2d-66-G32R32F/swiftshader': '5c0ca135b8b11dd25622',
    '2d-66-G32R32F/float32': '94a253cab8d95de6d6cc',
    '2d-66-G32R32F/ideal': '9f08d89c328bd66eaf71',
    '2d-66-G32R32F/r200-f6': 'd730e9ef06e3c36faef0',
    '2d-66-G32R32F/r200-f14': 'd730e9ef06e3c36faef0',
    '2d-66-G32R32F/r200-q10': '3a236afa0129ba3d64dc',
    '2d-67-A16B16G16R16F/r200': 'cc4e223076424987ed3e',
    '2d-67-A16B16G16R16F/swiftshader': 'cc4e223076424987ed3e',
    '2d-67-A16B16G16R16F/float32': 'f65e0ac049b3c15b6a9a',
    '2d-67-A16B16G16R16F/ideal': 'ae127845389085564656',
    '2d-67-A16B16G16R16F/r200-f6': 'cc4e223076424987ed3e',
    '2d-67-A16B16G16R16F/r200-f14': 'cc4e223076424987ed3e',
    '2d-67-A16B16G16R16F/r200-q10': '295019d9ea03f03f082a',
    '2d-68-A8R8G8B8/r200': 'af31d63dc215a3a5632d',
    '2d-68-A8R8G8B8/swiftshader': '50814617720db77ffa26',
    '2d-68-A8R8G8B8/float32': 'ec5df47d8b087ba22e9b',
    '2d-68-A8R8G8B8/ideal': '950b60464b3caaee3a1f',
    '2d-68-A8R8G8B8/r200-f6': 'd13c1f0d85ac7267d228',
    '2d-68-A8R8G8B8/r200-f14': '8a96a9ef1651477557ae',
    '2d-68-A8R8G8B8/r200-q10': '2555245266d4982e44c7',
    '2d-69-X8R8G8B8/r200': '9f5c4b7c5e04dcc198fa',
    '2d-69-X8R8G8B8/swiftshader': 'adbc633a8bff9ed0346d',
    '2d-69-X8R8G8B8/float32': '1ddab69efd008f7b6537',
    '2d-69-X8R8G8B8/ideal': 'b76f5a443c357dfb5c6e',
    '2d-69-X8R8G8B8/r200-f6': '34432e65b1795480828f',
    '2d-69-X8R8G8B8/r200-f14': '6c69fb6ee4fd463be46c',
    '2d-69-X8R8G8B8/r200-q10': '95f6e26a024bda74b291',
    'cube-0-A8R8G8B8/r200': 'f39365d48d2302723477',
    'cube-0-A8R8G8B8/swiftshader': '7fc47bcedd3aaacadd1d',
    'cube-0-A8R8G8B8/float32': '3f558ae9c538b8a454b3',
    'cube-0-A8R8G8B8/ideal': 'c6574851e2909de1e6bc',
    'cube-0-A8R8G8B8/r200-f6': 'ac2963c398e8842f9b4d',
    'cube-0-A8R8G8B8/r200-f14': '60ca4126cc61ed3961fb',
    'cube-0-A8R8G8B8/r200-q10': '6eaa063e1c6a4ae1ba52',
    'cube-1-X8R8G8B8/r200': 'b7930085db56e57f7c95',
    'cube-1-X8R8G8B8/swiftshader': '76d113e1aacdd4a02b14',
    'cube-1-X8R8G8B8/float32': '1e2dbe887a47490dcc66',
    'cube-1-X8R8G8B8/ideal': 'e3091e9b5fe3b8684aeb',
    'cube-1-X8R8G8B8/r200-f6': '0dfa8eb3c10e6f7af0e0',
    'cube-1-X8R8G8B8/r200-f14': 'b399dda827b157a45ab0',
    'cube-1-X8R8G8B8/r200-q10': '9d86fb06ac1f9a1138c5',
    'cube-2-L8/r200': '7e1b7d4e2ac454646826',
    'cube-2-L8/swiftshader': '3526e8a3b3040ee5a7a4',
    'cube-2-L8/float32': '5e0528cae2fe542b07f1',
    'cube-2-L8/ideal': '1d374d6c53b56d15464b',
    'cube-2-L8/r200-f6': '7e1b7d4e2ac454646826',
    'cube-2-L8/r200-f14': '7e1b7d4e2ac454646826',
    'cube-2-L8/r200-q10': '5fafa59546ac0967f54f',
    'cube-3-V8U8/r200': '3e138d7d26c2e986ddab',
    'cube-3-V8U8/swiftshader': '9d7d7a7b0f5697d2361b',
    'cube-3-V8U8/float32': 'd38791f9ba5aef269a3c',
    'cube-3-V8U8/ideal': '215ccb20064e13c84e76',
    'cube-3-V8U8/r200-f6': '3e138d7d26c2e986ddab',
    'cube-3-V8U8/r200-f14': '3e138d7d26c2e986ddab',
    'cube-3-V8U8/r200-q10': '10631ec855f58edd865f',
    'cube-4-R5G6B5/r200': 'd21a9823f734e7d3530f',
    'cube-4-R5G6B5/swiftshader': '3b2323663477a7bd8d41',
    'cube-4-R5G6B5/float32': '0d7d2a760f797bff1686',
    'cube-4-R5G6B5/ideal': 'd7917f356f31c32b2e1f',
    'cube-4-R5G6B5/r200-f6': '7a330f36b28422ff17d5',
    'cube-4-R5G6B5/r200-f14': 'f5a8696adfee2d4645e9',
    'cube-4-R5G6B5/r200-q10': 'be547c4a4ba18eb69dfc',
    'cube-5-A32B32G32R32F/r200': '129c6e1a94205fea9174',
    'cube-5-A32B32G32R32F/swiftshader': '129c6e1a94205fea9174',
    'cube-5-A32B32G32R32F/float32': 'be6c6a3d6948eaebe1a4',
    'cube-5-A32B32G32R32F/ideal': '95a94f4ff3cdbca9ddbd',
    'cube-5-A32B32G32R32F/r200-f6': '129c6e1a94205fea9174',
    'cube-5-A32B32G32R32F/r200-f14': '129c6e1a94205fea9174',
    'cube-5-A32B32G32R32F/r200-q10': '711f6fce807f95e0f82d',
    'cube-6-L16/r200': '5833afdfe32c3cd12de5',
    'cube-6-L16/swiftshader': '06b125b4a932f2b6ed32',
    'cube-6-L16/float32': '5556618079c360e7325d',
    'cube-6-L16/ideal': '0a02d459d9abf61effec',
    'cube-6-L16/r200-f6': '5833afdfe32c3cd12de5',
    'cube-6-L16/r200-f14': '5833afdfe32c3cd12de5',
    'cube-6-L16/r200-q10': '1ecf728961798ef3907d',
    'cube-7-V16U16/r200': 'b1fe987514c1cf8890e9',
    'cube-7-V16U16/swiftshader': '7a84ebee15fa7f1cc9b5',
    'cube-7-V16U16/float32': 'd09c60e794a9225234d9',
    'cube-7-V16U16/ideal': '557440e4f7fdbe8b8184',
    'cube-7-V16U16/r200-f6': 'ae57b9e55589e0113dc2',
    'cube-7-V16U16/r200-f14': 'dd676b72d2e0f78ec2db',
    'cube-7-V16U16/r200-q10': '53ddfa381d2a9f869eaf',
    'cube-8-A8R8G8B8/r200': '29146d112f2e39725d91',
    'cube-8-A8R8G8B8/swiftshader': '1bb90dba3d3fecb147a8',
    'cube-8-A8R8G8B8/float32': 'a2d932bef45c1d2f46a4',
    'cube-8-A8R8G8B8/ideal': 'ed999978d261fff77a2e',
    'cube-8-A8R8G8B8/r200-f6': '98fbcff2385e4383125e',
    'cube-8-A8R8G8B8/r200-f14': '5f33e98478aadc176800',
    'cube-8-A8R8G8B8/r200-q10': '2a96ed5a55a3f1a01ac5',
    'cube-9-X8R8G8B8/r200': 'b67377f20d327cc9dfb2',
    'cube-9-X8R8G8B8/swiftshader': '1a4aaa0c065953954541',
    'cube-9-X8R8G8B8/float32': 'f176d52a0d8a355339f1',
    'cube-9-X8R8G8B8/ideal': '3f94faf4dcccf69265bd',
    'cube-9-X8R8G8B8/r200-f6': 'aa24286ecaa8f2ce6e14',
    'cube-9-X8R8G8B8/r200-f14': '76eb4221c04a490270cd',
    'cube-9-X8R8G8B8/r200-q10': 'e183a7193a65735b985c',
    'cube-10-L8/r200': 'ddb3734df6a6a24d699d',
    'cube-10-L8/swiftshader': '2f4397de853f454985de',
    'cube-10-L8/float32': '534b8d6f742392b52a65',
    'cube-10-L8/ideal': '15c38c24dfea6188fb5d',
    'cube-10-L8/r200-f6': 'ddb3734df6a6a24d699d',
    'cube-10-L8/r200-f14': 'ddb3734df6a6a24d699d',
    'cube-10-L8/r200-q10': '448dd60f767e45ba7a83',
    'cube-11-V8U8/r200': 'c67582e18add7bef2dd2',
    'cube-11-V8U8/swiftshader': '7ad6fac98eb6373f7308',
    'cube-11-V8U8/float32': '94accb2421c18934b438',
    'cube-11-V8U8/ideal': '767dddaf12b3e65d7354',
    'cube-11-V8U8/r200-f6': 'c67582e18add7bef2dd2',
    'cube-11-V8U8/r200-f14': 'c67582e18add7bef2dd2',
    'cube-11-V8U8/r200-q10': '1a5ffe7d750f8cd9bdf9',
    'cube-12-R5G6B5/r200': '4b35d622e4e36f42a84c',
    'cube-12-R5G6B5/swiftshader': 'dce5999115032279fa41',
    'cube-12-R5G6B5/float32': 'fc9d514fc3c9cf10146c',
    'cube-12-R5G6B5/ideal': '0cc782eff9385e7aefe6',
    'cube-12-R5G6B5/r200-f6': 'a4a977d73237c54c08b4',
    'cube-12-R5G6B5/r200-f14': '9541e46a20dbc5d24b89',
    'cube-12-R5G6B5/r200-q10': 'ff64e30276c038095abe',
    'cube-13-A32B32G32R32F/r200': '23eed0d60dfe01ae8f6d',
    'cube-13-A32B32G32R32F/swiftshader': '23eed0d60dfe01ae8f6d',
    'cube-13-A32B32G32R32F/float32': 'e3a583ef886a165d73b1',
    'cube-13-A32B32G32R32F/ideal': '572474f73503fb0b030d',
    'cube-13-A32B32G32R32F/r200-f6': '23eed0d60dfe01ae8f6d',
    'cube-13-A32B32G32R32F/r200-f14': '23eed0d60dfe01ae8f6d',
    'cube-13-A32B32G32R32F/r200-q10': '7c88b07265e1071bc255',
    'cube-14-L16/r200': '29cb181d88ed6af63cd5',
    'cube-14-L16/swiftshader': '29cb181d88ed6af63cd5',
    'cube-14-L16/float32': '95a0b927ce52d70bc040',
    'cube-14-L16/ideal': '8f4938c064de4c8f3697',
    'cube-14-L16/r200-f6': '29cb181d88ed6af63cd5',
    'cube-14-L16/r200-f14': '29cb181d88ed6af63cd5',
    'cube-14-L16/r200-q10': '33ed61442ef9176e57b9',
    'cube-15-V16U16/r200': '9fe03135cca3f1265971',
    'cube-15-V16U16/swiftshader': '852cf33eea1ade1c2e74',
    'cube-15-V16U16/float32': 'b790243f8854146ea310',
    'cube-15-V16U16/ideal': '166d9eeaa7f72e9ba841',
    'cube-15-V16U16/r200-f6': 'fcbb011ad71434ed1dd7',
    'cube-15-V16U16/r200-f14': 'cbc74d9fb1d29d753975',
    'cube-15-V16U16/r200-q10': 'f7fb56a777ac49131a54',
    'cube-16-A8R8G8B8/r200': 'a79b043d4359b5b6981f',
    'cube-16-A8R8G8B8/swiftshader': '48a326ba72d3e3c22bb1',
    'cube-16-A8R8G8B8/float32': '10d0d1251318aff93098',
    'cube-16-A8R8G8B8/ideal': '86949751034c5642c033',
    'cube-16-A8R8G8B8/r200-f6': '9e2dd1f6f192dcc07160',
    'cube-16-A8R8G8B8/r200-f14': '845c5f4b34a3e1697cb0',
    'cube-16-A8R8G8B8/r200-q10': '265eadc94d17f647a9c1',
    'cube-17-X8R8G8B8/r200': 'e8afcc0bd727c77caa02',
    'cube-17-X8R8G8B8/swiftshader': 'e9af35f6ffec68b59029',
    'cube-17-X8R8G8B8/float32': '1cba18380a1f6753a9ea',
    'cube-17-X8R8G8B8/ideal': 'a8d0eeaf94515c9e13f8',
    'cube-17-X8R8G8B8/r200-f6': '16abede428a7333da309',
    'cube-17-X8R8G8B8/r200-f14': 'd2716df2306895feab34',
    'cube-17-X8R8G8B8/r200-q10': 'cfc83b505ff129f3c336',
    'cube-18-L8/r200': 'e0a94f254b56edc81394',
    'cube-18-L8/swiftshader': 'f1bc91cc8488ab6db860',
    'cube-18-L8/float32': '103033cd3f3bf587f9ce',
    'cube-18-L8/ideal': '37aaf7e79689e1c15aa1',
    'cube-18-L8/r200-f6': 'e0a94f254b56edc81394',
    'cube-18-L8/r200-f14': 'e0a94f254b56edc81394',
    'cube-18-L8/r200-q10': '186bc18782e7cdd10cbe',
    'cube-19-V8U8/r200': '45a3d9d733eccb97d289',
    'cube-19-V8U8/swiftshader': '8c2a048132a16d2180a3',
    'cube-19-V8U8/float32': 'd9a7ad5393455022c2e3',
    'cube-19-V8U8/ideal': '39b39fff45bcaa9375d2',
    'cube-19-V8U8/r200-f6': '45a3d9d733eccb97d289',
    'cube-19-V8U8/r200-f14': '45a3d9d733eccb97d289',
    'cube-19-V8U8/r200-q10': '06d2ce6e18ae3e0343de',
    'cube-20-R5G6B5/r200': '51b5d185f461d53d745d',
    'cube-20-R5G6B5/swiftshader': 'f1ce17eff84c82a6e830',
    'cube-20-R5G6B5/float32': '051e8c1fa2e0bde0bdf2',
    'cube-20-R5G6B5/ideal': '507013beeb2d6ce9509e',
    'cube-20-R5G6B5/r200-f6': '3e0af03a4793029063a0',
    'cube-20-R5G6B5/r200-f14': 'b6ade9a1868f1247d974',
    'cube-20-R5G6B5/r200-q10': '0006130beb28d0698c96',
    'cube-21-A32B32G32R32F/r200': '5577af9f6ab38e5ba44f',
    'cube-21-A32B32G32R32F/swiftshader': '5577af9f6ab38e5ba44f',
    'cube-21-A32B32G32R32F/float32': '5f5c7dde11880634c034',
    'cube-21-A32B32G32R32F/ideal': '382688bf6ce50685841b',
    'cube-21-A32B32G32R32F/r200-f6': '5577af9f6ab38e5ba44f',
    'cube-21-A32B32G32R32F/r200-f14': '5577af9f6ab38e5ba44f',
    'cube-21-A32B32G32R32F/r200-q10': 'fa3e912cbe8ca2040597',
    'cube-22-L16/r200': 'bfdfbfbc3578b28c0232',
    'cube-22-L16/swiftshader': '557179ef7c9d550abd29',
    'cube-22-L16/float32': 'db40a3ec8f69227134a1',
    'cube-22-L16/ideal': '656154071dda09381063',
    'cube-22-L16/r200-f6': 'bfdfbfbc3578b28c0232',
    'cube-22-L16/r200-f14': 'bfdfbfbc3578b28c0232',
    'cube-22-L16/r200-q10': 'bf7b4fcabf942d6b64e8',
    'cube-23-V16U16/r200': '52a84242f905a0757e09',
    'cube-23-V16U16/swiftshader': '5cbd0df74d594d210aae',
    'cube-23-V16U16/float32': '1bad6857d530e918a827',
    'cube-23-V16U16/ideal': '4bef3a7e4c4a928261f3',
    'cube-23-V16U16/r200-f6': '52a84242f905a0757e09',
    'cube-23-V16U16/r200-f14': '52a84242f905a0757e09',
    'cube-23-V16U16/r200-q10': 'ee94f7e3121feac33531',
    'cube-24-A8R8G8B8/r200': 'fbdef72e065c066ffb1a',
    'cube-24-A8R8G8B8/swiftshader': 'da269b97ed6e5b6b2504',
    'cube-24-A8R8G8B8/float32': '568033489197ba8638ff',
    'cube-24-A8R8G8B8/ideal': '0c92a901491e9a7151f5',
    'cube-24-A8R8G8B8/r200-f6': 'bab79b4e798a2a6fe0f1',
    'cube-24-A8R8G8B8/r200-f14': 'e947cf9d93f9c4d82813',
    'cube-24-A8R8G8B8/r200-q10': '1cfb569bdab3ccdc5412',
    'cube-25-X8R8G8B8/r200': 'edd272c9bae3842a7c3e',
    'cube-25-X8R8G8B8/swiftshader': '2b9c597402df34caccff',
    'cube-25-X8R8G8B8/float32': 'e530c0c34a367d043e6a',
    'cube-25-X8R8G8B8/ideal': '96a30bb2c1e2b8276d60',
    'cube-25-X8R8G8B8/r200-f6': '44c5bf0c6046703f5060',
    'cube-25-X8R8G8B8/r200-f14': '31117f5996f2b2663c06',
    'cube-25-X8R8G8B8/r200-q10': '4f8f309ce6a30db2426c',
    'cube-26-L8/r200': '2aa3a2f0b449ff7ee7df',
    'cube-26-L8/swiftshader': '676f22b60aae484f9cfa',
    'cube-26-L8/float32': '3e0ea5df7e703436b1cb',
    'cube-26-L8/ideal': '1b813fbbc0f6d2be554c',
    'cube-26-L8/r200-f6': '2aa3a2f0b449ff7ee7df',
    'cube-26-L8/r200-f14': '2aa3a2f0b449ff7ee7df',
    'cube-26-L8/r200-q10': '5548e073edd3aaf593a6',
    'cube-27-V8U8/r200': 'f5669fde2d892f8a6d1a',
    'cube-27-V8U8/swiftshader': '0c0e54ae420ac98a8d8e',
    'cube-27-V8U8/float32': 'c8c4f011c23f8bba5e5c',
    'cube-27-V8U8/ideal': '207a95be9d9153bcd283',
    'cube-27-V8U8/r200-f6': '13a9c2ace1c50e6e6081',
    'cube-27-V8U8/r200-f14': '845959ab41a0e1ee3784',
    'cube-27-V8U8/r200-q10': 'decbf002ebed1c780035',
    'cube-28-R5G6B5/r200': '2c001e02d80980216da7',
    'cube-28-R5G6B5/swiftshader': 'c79b557cba970de25734',
    'cube-28-R5G6B5/float32': '2dd8e5643fa140312181',
    'cube-28-R5G6B5/ideal': '690fce4b7d042eab77d2',
    'cube-28-R5G6B5/r200-f6': '74a0510407105b9a7121',
    'cube-28-R5G6B5/r200-f14': '6beb2244fd780f3d2dd6',
    'cube-28-R5G6B5/r200-q10': 'd872042fcbbd808d80c6',
    'cube-29-A32B32G32R32F/r200': '47edcd7e67c7227236b6',
    'cube-29-A32B32G32R32F/swiftshader': '47edcd7e67c7227236b6',
    'cube-29-A32B32G32R32F/float32': '3705164f31455324afaa',
    'cube-29-A32B32G32R32F/ideal': '764dc3db41a55330e4a3',
    'cube-29-A32B32G32R32F/r200-f6': '47edcd7e67c7227236b6',
    'cube-29-A32B32G32R32F/r200-f14': '47edcd7e67c7227236b6',
    'cube-29-A32B32G32R32F/r200-q10': 'c96f735929db2a0264df',
    'cube-30-L16/r200': 'b14f80b0a1839ffcfd48',
    'cube-30-L16/swiftshader': 'b90e1f3b3dcc5329ecb4',
    'cube-30-L16/float32': '7ad0fb4cde8f6a1274a7',
    'cube-30-L16/ideal': '0aa2e308017ecf81ee07',
    'cube-30-L16/r200-f6': 'b14f80b0a1839ffcfd48',
    'cube-30-L16/r200-f14': 'b14f80b0a1839ffcfd48',
    'cube-30-L16/r200-q10': 'a2cdc454c110be10fab3',
    'cube-31-V16U16/r200': 'b5f04554e33ef8926610',
    'cube-31-V16U16/swiftshader': '529650757876c101c68e',
    'cube-31-V16U16/float32': 'cd1c1e3244eec1f55ae2',
    'cube-31-V16U16/ideal': '263241005316bc0d42e5',
    'cube-31-V16U16/r200-f6': '61a191502f4a03f56066',
    'cube-31-V16U16/r200-f14': '569eee13a1f60456ed33',
    'cube-31-V16U16/r200-q10': '7615c7d9feb52adf0f04',
    'cube-32-A8R8G8B8/r200': '90a4189407fec15519a8',
    'cube-32-A8R8G8B8/swiftshader': '3f3331afe6d99d4a9986',
    'cube-32-A8R8G8B8/float32': '69c3d1a6cae03ea70f4c',
    'cube-32-A8R8G8B8/ideal': 'f8df79381d462fe6cd3d',
    'cube-32-A8R8G8B8/r200-f6': '6f617ee5e40161e24c86',
    'cube-32-A8R8G8B8/r200-f14': 'b8d68a400c3aec9eb380',
    'cube-32-A8R8G8B8/r200-q10': 'fbf9873d5d51692620f4',
    'cube-33-X8R8G8B8/r200': 'd3787191c1375851e2e8',
    'cube-33-X8R8G8B8/swiftshader': 'c084f5dd82880383e2c3',
    'cube-33-X8R8G8B8/float32': '77a4fa4431c8f24feae0',
    'cube-33-X8R8G8B8/ideal': '73ae73a74641414f65c3',
    'cube-33-X8R8G8B8/r200-f6': 'f41053c0102e8a3f5dfc',
    'cube-33-X8R8G8B8/r200-f14': '4f1214185f883ad30a07',
    'cube-33-X8R8G8B8/r200-q10': '83a368f698e2801a58b3',
    'cube-34-L8/r200': 'e86e32c9e7c74ab55067',
    'cube-34-L8/swiftshader': 'ba7a8e98d25b3e307653',
    'cube-34-L8/float32': '170299886872c1cc4e6b',
    'cube-34-L8/ideal': '8780e78dc889356f75b2',
    'cube-34-L8/r200-f6': 'e86e32c9e7c74ab55067',
    'cube-34-L8/r200-f14': 'e86e32c9e7c74ab55067',
    'cube-34-L8/r200-q10': '75f618c556db681f6d07',
    'cube-35-V8U8/r200': '7ff65364ea0e94e46339',
    'cube-35-V8U8/swiftshader': '0ee78db93494d1bc9e6e',
    'cube-35-V8U8/float32': 'e596c9763354771b9a80',
    'cube-35-V8U8/ideal': '5b846675cb4ce2592cbb',
    'cube-35-V8U8/r200-f6': '7ff65364ea0e94e46339',
    'cube-35-V8U8/r200-f14': '7ff65364ea0e94e46339',
    'cube-35-V8U8/r200-q10': 'e4af1fecb82379da86ee',
    'cube-36-R5G6B5/r200': '122b9a6d32dd094f33fc',
    'cube-36-R5G6B5/swiftshader': '94c95a5b19a3a3a23740',
    'cube-36-R5G6B5/float32': '9f6239b964e2f2678e08',
    'cube-36-R5G6B5/ideal': 'dd10b7eb642a6362d155',
    'cube-36-R5G6B5/r200-f6': '72b67b288d1e8a4a09d8',
    'cube-36-R5G6B5/r200-f14': '33cc98083ab8a076ab7f',
    'cube-36-R5G6B5/r200-q10': 'b15cbe2eae20a4e26a5c',
    'cube-37-A32B32G32R32F/r200': 'fa20bdcafa5d6eb35558',
    'cube-37-A32B32G32R32F/swiftshader': '159fcd73d1c6d49f1ca6',
    'cube-37-A32B32G32R32F/float32': '9cd870f8b929955e5d8a',
    'cube-37-A32B32G32R32F/ideal': '5a741efbd1dc1650fc15',
    'cube-37-A32B32G32R32F/r200-f6': 'fa20bdcafa5d6eb35558',
    'cube-37-A32B32G32R32F/r200-f14': 'fa20bdcafa5d6eb35558',
    'cube-37-A32B32G32R32F/r200-q10': 'fcb9f898e5494c6a4041',
    'cube-38-L16/r200': '07d62d52504f4e1452d2',
    'cube-38-L16/swiftshader': '568f051f3f8b4ade905d',
    'cube-38-L16/float32': '80a4254f9a9e15e1c927',
    'cube-38-L16/ideal': '0b89c57e40bd9f38b0b4',
    'cube-38-L16/r200-f6': '07d62d52504f4e1452d2',
    'cube-38-L16/r200-f14': '07d62d52504f4e1452d2',
    'cube-38-L16/r200-q10': '9344f95164b63daa4aa3',
    'cube-39-V16U16/r200': 'e3cf056703d1b1fb786b',
    'cube-39-V16U16/swiftshader': '610c2655e18953037a0d',
    'cube-39-V16U16/float32': '25842c55050f36f1ed05',
    'cube-39-V16U16/ideal': '7f693f3d2fd31ce46b7f',
    'cube-39-V16U16/r200-f6': 'e3cf056703d1b1fb786b',
    'cube-39-V16U16/r200-f14': 'e3cf056703d1b1fb786b',
    'cube-39-V16U16/r200-q10': '08aaf34f5f10d2eac2c9',
    'vol-0-A8R8G8B8/r200': '7909e1b74c68e769de07',
    'vol-0-A8R8G8B8/swiftshader': '709f9d5b1cc7dfb0362a',
    'vol-0-A8R8G8B8/float32': '220f03260343efd0b952',
    'vol-0-A8R8G8B8/ideal': '9e03f22e9ae996235da0',
    'vol-0-A8R8G8B8/r200-f6': '7909e1b74c68e769de07',
    'vol-0-A8R8G8B8/r200-f14': '7909e1b74c68e769de07',
    'vol-0-A8R8G8B8/r200-q10': '82f0b0d647f2daefc83a',
    'vol-1-L16/r200': '7ffecf8d9c311ad4af3d',
    'vol-1-L16/swiftshader': '045d9efde860610a2469',
    'vol-1-L16/float32': '1417382934e52ce2bb51',
    'vol-1-L16/ideal': '410462822542ffb75b71',
    'vol-1-L16/r200-f6': '7ffecf8d9c311ad4af3d',
    'vol-1-L16/r200-f14': '7ffecf8d9c311ad4af3d',
    'vol-1-L16/r200-q10': '7cfa2be16cd4d4c3888f',
    'vol-2-V8U8/r200': '9c66b01cb58d5db39843',
    'vol-2-V8U8/swiftshader': '920d68bb326202683dc9',
    'vol-2-V8U8/float32': 'd4a6e9fa34c473ca52a4',
    'vol-2-V8U8/ideal': '0ff6466e0e75a824401a',
    'vol-2-V8U8/r200-f6': 'afbd29b49f0d2efee49a',
    'vol-2-V8U8/r200-f14': '2455278717acefde1288',
    'vol-2-V8U8/r200-q10': '56d8c32cb8be943e7897',
    'vol-3-R32F/r200': '24c94d6f53b9e5a21201',
    'vol-3-R32F/swiftshader': '24c94d6f53b9e5a21201',
    'vol-3-R32F/float32': '3c733dbc502d0154b61b',
    'vol-3-R32F/ideal': 'b8f24be4f81d6568e7fc',
    'vol-3-R32F/r200-f6': '24c94d6f53b9e5a21201',
    'vol-3-R32F/r200-f14': '24c94d6f53b9e5a21201',
    'vol-3-R32F/r200-q10': '9d3305a4acbbb0024d17',
    'vol-4-A8R8G8B8/r200': '7a8d8f913a22c46ba91d',
    'vol-4-A8R8G8B8/swiftshader': 'b177f412eed026eba919',
    'vol-4-A8R8G8B8/float32': '1fdfa9d32f1c6f0bd65b',
    'vol-4-A8R8G8B8/ideal': '76865960c3292e7a33c1',
    'vol-4-A8R8G8B8/r200-f6': '7a8d8f913a22c46ba91d',
    'vol-4-A8R8G8B8/r200-f14': '7a8d8f913a22c46ba91d',
    'vol-4-A8R8G8B8/r200-q10': 'f9606533bde52b1c7428',
    'vol-5-L16/r200': '898ba0a8bda7344af378',
    'vol-5-L16/swiftshader': '88b3427309ef3d4beb19',
    'vol-5-L16/float32': '4d52a0e2c710b45b4c42',
    'vol-5-L16/ideal': '05f1296292bba554cbb1',
    'vol-5-L16/r200-f6': '898ba0a8bda7344af378',
    'vol-5-L16/r200-f14': '898ba0a8bda7344af378',
    'vol-5-L16/r200-q10': 'f56a15d46e03da6fde0f',
    'vol-6-V8U8/r200': 'eaee998978673b195476',
    'vol-6-V8U8/swiftshader': 'be1916fc52e0a4edd543',
    'vol-6-V8U8/float32': '1ad2c0c46d7a71080b98',
    'vol-6-V8U8/ideal': 'c05d8231e31faaab2970',
    'vol-6-V8U8/r200-f6': 'eaee998978673b195476',
    'vol-6-V8U8/r200-f14': 'eaee998978673b195476',
    'vol-6-V8U8/r200-q10': 'd4384f34cc6b9427d1ab',
    'vol-7-R32F/r200': '9dc35ca8d406b9a3d59a',
    'vol-7-R32F/swiftshader': '5c8970198a5a928b1c41',
    'vol-7-R32F/float32': '30e0a93e78809fa628c7',
    'vol-7-R32F/ideal': '6ad0abd14bb9a13fafb3',
    'vol-7-R32F/r200-f6': '9dc35ca8d406b9a3d59a',
    'vol-7-R32F/r200-f14': '9dc35ca8d406b9a3d59a',
    'vol-7-R32F/r200-q10': 'ca724bb1143ad46af20c',
    'vol-8-A8R8G8B8/r200': '14c358a6f911559b8711',
    'vol-8-A8R8G8B8/swiftshader': 'e1b74074553872228a45',
    'vol-8-A8R8G8B8/float32': '4d33515b5f471e875bfa',
    'vol-8-A8R8G8B8/ideal': '30e5efc795d17f7f372f',
    'vol-8-A8R8G8B8/r200-f6': '14c358a6f911559b8711',
    'vol-8-A8R8G8B8/r200-f14': '14c358a6f911559b8711',
    'vol-8-A8R8G8B8/r200-q10': 'f5d098bb0eac8eff7019',
    'vol-9-L16/r200': '2ca176656cfaec872732',
    'vol-9-L16/swiftshader': 'a2e688281c0a4a20424c',
    'vol-9-L16/float32': 'e4e633558a8b7b95e8e6',
    'vol-9-L16/ideal': '0eed3bb292ea8f595066',
    'vol-9-L16/r200-f6': '2ca176656cfaec872732',
    'vol-9-L16/r200-f14': '2ca176656cfaec872732',
    'vol-9-L16/r200-q10': '38792700b50c9314e8af',
    'vol-10-V8U8/r200': 'ee4f94c937bc2c011da2',
    'vol-10-V8U8/swiftshader': '9ba0d193919323563991',
    'vol-10-V8U8/float32': 'd0f4a06f2e3b0a6cb428',
    'vol-10-V8U8/ideal': 'e96fa27c261783de72b5',
    'vol-10-V8U8/r200-f6': 'ee4f94c937bc2c011da2',
    'vol-10-V8U8/r200-f14': 'ee4f94c937bc2c011da2',
    'vol-10-V8U8/r200-q10': '4dd259440e5a40ddcb92',
    'vol-11-R32F/r200': '4d3cbbd0a7e64a5e41a5',
    'vol-11-R32F/swiftshader': '67325eb616c1db3ac50c',
    'vol-11-R32F/float32': 'd06dfb1e6be5cc19bb5d',
    'vol-11-R32F/ideal': '2b1d44c6b610b849e064',
    'vol-11-R32F/r200-f6': '4d3cbbd0a7e64a5e41a5',
    'vol-11-R32F/r200-f14': '4d3cbbd0a7e64a5e41a5',
    'vol-11-R32F/r200-q10': '84d325b4529e64388b47',
}


if __name__ == "__main__":
    for key, value in compute_hashes().items():
        print(f"    {key!r}: {value!r},")
