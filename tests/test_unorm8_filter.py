"""llvmpipe's 8-bit bilinear filter as a float-model option (FloatModel texel_filter="unorm8").

The model (:class:`ps14.textures.sampler._Unorm8`): per axis ``t = floor(256 (x n) - 128)``, taps
``t >> 8`` and ``+1``, weight ``t & 255``; bytes lerped as ``a + floor((w (b - a) + 128) / 256)``
along u then v; the byte over 255 in the model dtype. benchmarks/bench_peers.py compares it with
llvmpipe's images.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ps14
from ps14 import machine
from ps14.diagnostics import PS14Error
from ps14.engines import compiled
from ps14.models.float import FLOAT32, FLOAT32_UNORM8, FloatModel
from ps14.textures.sampler import sample
from ps14.textures.texture import texture_2d, texture_cube


def _lerp(a: int, b: int, w: int) -> int:
    return a + (w * (b - a) + 128) // 256


def test_model_option_is_checked_and_named() -> None:
    assert FLOAT32_UNORM8.filter_kind == "unorm8" and FLOAT32.filter_kind == "float"
    assert FLOAT32_UNORM8.dtype == np.float32
    with pytest.raises(PS14Error, match="texel_filter"):
        FloatModel(name="bad", texel_filter="unorm4")  # type: ignore[arg-type]


@given(st.lists(st.integers(0, 255), min_size=16, max_size=16), st.integers(0, 511), st.integers(0, 511))
@settings(max_examples=60, deadline=None)
def test_bilinear_is_two_rounded_byte_lerps(texels: list[int], su: int, sv: int) -> None:
    # A 2x2 RGBA8 clamp texture; u = (su + 128) / 512 puts t = floor(256 * 2u - 128) = su exactly
    # (powers of two), so the taps and weights are known: i0 = su >> 8, w = su & 255.
    arr = np.array(texels, dtype=np.uint8).reshape(2, 2, 4)
    tex = texture_2d(arr, filter="linear", address="clamp")
    u, v = (su + 128) / 512, (sv + 128) / 512
    got = sample(tex, np.array([[u, v, 0.0]]), FLOAT32_UNORM8)[0]
    iu, wu, iv, wv = su >> 8, su & 255, sv >> 8, sv & 255
    x0, x1 = min(iu, 1), min(iu + 1, 1)
    y0, y1 = min(iv, 1), min(iv + 1, 1)
    for c in range(4):
        top = _lerp(int(arr[y0, x0, c]), int(arr[y0, x1, c]), wu)
        bottom = _lerp(int(arr[y1, x0, c]), int(arr[y1, x1, c]), wu)
        want = np.float32(_lerp(top, bottom, wv)) / np.float32(255)
        assert got[c] == want, (c, su, sv)
    assert got.dtype == np.float32


def test_close_to_the_float_filter_and_equal_where_it_cannot_round() -> None:
    rng = np.random.default_rng(3)
    tex = texture_cube(rng.integers(0, 256, (6, 8, 8, 4), dtype=np.uint8), filter="linear")
    c = rng.uniform(-1, 1, (4000, 3))
    a, b = sample(tex, c, FLOAT32), sample(tex, c, FLOAT32_UNORM8)
    assert np.abs(a - b).max() * 255 < 2.01  # two roundings of at most one step each
    # point sampling and formats that are not 8-bit UNORM: the float filter itself
    point = texture_cube(rng.integers(0, 256, (6, 8, 8, 4), dtype=np.uint8), filter="point")
    assert sample(point, c, FLOAT32).tobytes() == sample(point, c, FLOAT32_UNORM8).tobytes()
    wide = texture_2d(rng.integers(0, 65536, (8, 8, 2), dtype=np.uint16), filter="linear")  # G16R16
    assert sample(wide, c, FLOAT32).tobytes() == sample(wide, c, FLOAT32_UNORM8).tobytes()


def test_every_engine_gives_the_same_bits() -> None:
    # The fused kernel has no port of this filter: the compiled engine runs it segment by segment
    # (texture steps through the numpy sampler), with the same bits as the other engines.
    rng = np.random.default_rng(4)
    text = "ps.1.4\ntexld r0, t0\ntexld r1, t1\nmad r0, r0, r1, r0\n"
    textures = {0: texture_2d(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8), filter="linear"),
                1: texture_cube(rng.integers(0, 256, (6, 4, 4, 4), dtype=np.uint8), filter="linear")}
    inputs = {"t0": rng.uniform(-1, 2, (6, 8, 3)), "t1": rng.uniform(-1, 1, (6, 8, 3))}
    job = machine.prepare(text, inputs, None, textures, None, FLOAT32_UNORM8)
    assert not compiled.fusable(job)
    runs = {e: ps14.run(text, inputs, textures=textures, profile=FLOAT32_UNORM8, engine=e)  # type: ignore[arg-type]
            for e in ("reference", "numpy", "compiled")}
    assert runs["numpy"].same_bits(runs["reference"]) and runs["compiled"].same_bits(runs["reference"])
    plain = ps14.run(text, inputs, textures=textures, profile=replace(FLOAT32_UNORM8, texel_filter="float"))
    assert not plain.same_bits(runs["numpy"])  # the option changes the filter
