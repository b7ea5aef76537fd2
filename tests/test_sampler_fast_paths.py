"""The sampler's fast paths (``sampler._FixedFast``, ``sampler._FloatFast``) and its chunked batches
give the same bits as the general pipeline.

The oracle is the same ``sample()`` with the fast paths switched off and one chunk per call, so
every pixel goes through ``_run`` (per-block tables of each level, or per-tap indices and border masks),
the path the golden hashes of ``test_sampler_speed_equivalence`` pin down. Cases are drawn by
hypothesis: 2-D and cube textures of every format the fast paths take (and some they decline), sizes
that are and are not powers of two, every address mode, border colours, point and linear filters,
mip filters that leave the LOD irrelevant, the r200 variants (other sub-texel and fraction bits),
and coordinates with out-of-range, NaN, inf, huge values, exact texel edges, axis ties and signed
zeros, in batches below and above the chunk size.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from numpy.typing import NDArray

from ps14.models import NumberModel
from ps14.textures import sampler, taps
from ps14.textures.texture import SamplerState, Texture, texture_2d, texture_cube
from tests.test_sampler_speed_equivalence import (
    ADDRESS,
    FORMATS_2D,
    FORMATS_CUBE,
    _coords_cube,
    _coords_plane,
    _models,
    _raw_texels,
)

MODELS = _models()


def _general(tex: Texture, co: NDArray[Any], model: NumberModel, state: SamplerState) -> NDArray[Any]:
    """``sample()`` through the general pipeline's per-tap route only, in one chunk."""
    with pytest.MonkeyPatch.context() as m:
        m.setattr(sampler, "_fast_plan", lambda *a: None)
        m.setattr(sampler._Fixed, "_blocks", lambda self, lvl: None)
        m.setattr(sampler, "_CHUNK", 1 << 40)
        return sampler.sample(tex, co, model, state)


@st.composite
def _case(draw: Any) -> tuple[Texture, NDArray[np.float64], SamplerState]:
    seed = draw(st.integers(0, 2 ** 32 - 1))
    rng = np.random.default_rng(seed)
    cube = draw(st.booleans())
    fmt = draw(st.sampled_from(FORMATS_CUBE if cube else FORMATS_2D))
    if cube:
        n = draw(st.sampled_from([1, 2, 3, 4, 8, 32]))
        tex = texture_cube(_raw_texels(rng, fmt, (6, n, n)), format=fmt,
                           mips=draw(st.booleans()))
    else:
        h = draw(st.sampled_from([1, 2, 5, 8, 16, 256]))
        w = draw(st.sampled_from([1, 3, 4, 7, 32]))
        tex = texture_2d(_raw_texels(rng, fmt, (h, w)), format=fmt, mips=draw(st.booleans()))
    filt = draw(st.sampled_from(["point", "linear"]))
    # LOD-free states: no mips to choose between (one level or mip filter none), min == mag.
    mip = "none" if len(tex.levels) > 1 else draw(st.sampled_from(["none", "point", "linear"]))
    state = SamplerState(
        address_u=draw(st.sampled_from(ADDRESS)), address_v=draw(st.sampled_from(ADDRESS)),
        border_color=tuple(draw(st.sampled_from([0.0, 1.0, 0.25, 0.7, 0.5])) for _ in range(4)),
        mag_filter=filt, min_filter=filt, mip_filter=mip,  # type: ignore[arg-type]
        cube_tie=draw(st.sampled_from(["zyx", "xyz", "swiftshader"])),
        cube_zero_sign=draw(st.sampled_from(["positive", "signbit"])),
    )  # type: ignore[arg-type]
    shape = draw(st.sampled_from([(16, 16), (7, 5), (300,), (sampler._CHUNK + 37,)]))
    size = max(tex.levels[0].shape[-3:-1])
    co = _coords_cube(rng, shape) if cube else _coords_plane(rng, shape, size, 2)
    return tex, co, state


@given(case=_case(), model=st.sampled_from(sorted(MODELS)))
def test_fast_paths_match_general(case: tuple[Texture, NDArray[np.float64], SamplerState], model: str) -> None:
    tex, co, state = case
    m = MODELS[model]
    with np.errstate(all="ignore"):
        want = _general(tex, co, m, state)
        got = sampler.sample(tex, co, m, state)
    assert got.dtype == want.dtype and got.shape == want.shape
    assert got.tobytes() == want.tobytes()


@pytest.mark.parametrize("model", ["r200", "float32", "ideal"])
@pytest.mark.parametrize("kind", ["2d", "cube"])
@pytest.mark.parametrize("filt", ["point", "linear"])
def test_fast_path_taken(model: str, kind: str, filt: str) -> None:
    """The chapter's cases (8-bit maps, one level) do take a fast path."""
    rng = np.random.default_rng(1)
    tex: Texture = (texture_2d(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8)) if kind == "2d" else
                    texture_cube(rng.integers(0, 256, (6, 4, 4, 3), dtype=np.uint8)))
    state = tex.sampler.replace(filter=filt)
    assert sampler._fast_plan(tex, MODELS[model], state) is not None


def test_large_batches_are_chunked(monkeypatch: pytest.MonkeyPatch) -> None:
    """Batches longer than a chunk give the bits of one call, also with per-pixel LODs."""
    rng = np.random.default_rng(3)
    tex = texture_2d(_raw_texels(rng, "A8R8G8B8", (16, 16)), mips=True)
    state = SamplerState(mag_filter="linear", min_filter="point", mip_filter="linear", address_u="border")
    co = _coords_plane(rng, (64, 48), 16, 2)
    monkeypatch.setattr(sampler, "_CHUNK", 500)
    for m in MODELS.values():
        with np.errstate(all="ignore"):
            got = sampler.sample(tex, co, m, state)
            want = _general(tex, co, m, state)
        assert got.tobytes() == want.tobytes()


@pytest.mark.parametrize("fmt", ["A8R8G8B8", "R5G6B5", "L8", "V8U8", "L16", "A32B32G32R32F"])
@pytest.mark.parametrize("filt", ["point", "linear"])
def test_every_address_mode_pair(fmt: str, filt: str) -> None:
    """Every (address_u, address_v) pair on power-of-two and other sizes, with coordinates over the
    whole range where the tap pairs change (several periods either side), for every model."""
    rng = np.random.default_rng(11)
    for h, w in ((4, 8), (5, 3)):
        tex = texture_2d(_raw_texels(rng, fmt, (h, w)), format=fmt)
        n = max(h, w)
        x = np.concatenate([np.linspace(-3.2, 3.2, 403), (np.arange(-3 * n, 3 * n + 1) + 0.5) / n,
                            np.arange(-3 * n, 3 * n + 1) / n, [np.nan, np.inf, -np.inf, 1e12, -1e12]])
        co = np.stack([rng.permutation(x), rng.permutation(x), np.zeros_like(x)], -1)
        for au in ADDRESS:
            for av in ADDRESS:
                state = SamplerState(address_u=au, address_v=av, border_color=(0.25, 1.0, 0.0, 0.7),
                                     mag_filter=filt, min_filter=filt)  # type: ignore[arg-type]
                for m in MODELS.values():
                    with np.errstate(all="ignore"):
                        got = sampler.sample(tex, co, m, state)
                        want = _general(tex, co, m, state)
                    assert got.tobytes() == want.tobytes(), (h, w, au, av, m.name)


@pytest.mark.parametrize("model", ["r200", "r200-f6", "r200-q10"])
def test_float32_division_route_is_exact(model: str) -> None:
    """Where the bilinear fast path divides in float32, floor(fl32(N / den)) == N // den for every
    numerator the plan can produce (exhaustive)."""
    rng = np.random.default_rng(2)
    tex = texture_2d(rng.integers(0, 256, (4, 4, 4), dtype=np.uint8))
    plan = sampler._fast_plan(tex, MODELS[model], tex.sampler.replace(filter="linear"))
    assert isinstance(plan, sampler._FixedFast) and plan.blocks is not None
    blocks = plan.blocks
    if blocks.f32_den is None:
        pytest.skip("the plan divides in integers")
    n = np.arange(blocks.n_max + 1, dtype=np.int64)
    q = (n.astype(np.float32) / np.float32(blocks.f32_den)).astype(np.int64)
    assert np.array_equal(q, n // int(blocks.f32_den))


@pytest.mark.parametrize("dtype", [np.float32, np.float64])
def test_lerp_into_buffers_is_the_expression(dtype: type) -> None:
    # taps.lerp's out= form (the float fast path's scratch buffers) performs a w0 + b w1 in the same
    # order as the expression the compiled kernel and the per-tap route run: the same bits for
    # NaN, infinities, signed zeros and overflow.
    rng = np.random.default_rng(5)
    special = np.array([np.nan, np.inf, -np.inf, -0.0, 0.0, 1.0, np.finfo(dtype).max], dtype=dtype)
    a = np.concatenate([rng.uniform(-2, 2, 57).astype(dtype), special]).reshape(-1, 4)
    b = rng.permutation(a.reshape(-1)).reshape(a.shape)
    w1 = rng.uniform(0, 1, a.shape).astype(dtype)
    w0 = dtype(1) - w1
    with np.errstate(all="ignore"):
        want = taps.lerp(a, b, w0, w1)
        out, b2 = np.empty_like(a), b.copy()
        got = taps.lerp(a, b2, w0, w1, out)
    assert got is out and got.tobytes() == want.tobytes()
