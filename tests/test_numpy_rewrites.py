"""Exactness of the numpy engine's cheaper forms of a computation against the straightforward one.

Each rewrite must give the same bits as the formula it replaces, on edge cases as well: float32
texcrd conversion, Affine inputs evaluated by rows with a frame-wide range check.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import ps14
from ps14.engines.common import COORD_LIMIT, Affine, texcoord_input
from ps14.engines.vector import _AffineRows
from ps14.models import R200

EDGE32 = [0.0, -0.0, 0.5 / 4096, -0.5 / 4096, 1.5 / 4096, 2.5 / 4096, 8.0, -8.0, 7.9998779296875, 8.5, -8.5,
          2.0 ** -149, 2.0 ** 117, -(2.0 ** 117), 3.4e38, np.inf, -np.inf, np.nan, 2.0 ** 20, -(2.0 ** 20)]


@pytest.mark.parametrize("frac_bits", [12, 4, 11, 20])
@given(values=hnp.arrays(np.float32, st.integers(0, 40),
                         elements=st.one_of(st.floats(width=32), st.sampled_from(EDGE32).map(np.float32))))
def test_texcoord_of_float32_is_that_of_its_widening(frac_bits: int, values: np.ndarray) -> None:
    model = replace(R200(), frac_bits=frac_bits)
    with np.errstate(all="ignore"):
        want = model.texcoord(values.astype(np.float64))
        got = model.texcoord(values)
    assert got.dtype == want.dtype
    assert np.array_equal(got, want)


finite = st.floats(-1e6, 1e6, allow_nan=False, allow_subnormal=True)
wide = st.one_of(finite, st.sampled_from([1e30, -1e30, 1e300, -1e300, 2.0 ** 20, -(2.0 ** 20), 2.0 ** -1074]))


@given(a=st.lists(wide, min_size=4, max_size=4), dx=st.lists(wide, min_size=4, max_size=4),
       dy=st.lists(wide, min_size=4, max_size=4), h=st.integers(1, 6), w=st.integers(1, 6))
def test_affine_rows_match_the_affine_and_its_range(a: list[float], dx: list[float], dy: list[float], h: int,
                                                   w: int) -> None:
    aff = Affine(a, dx, dy, (h, w))
    rows = _AffineRows(aff)
    full = aff.array()
    with np.errstate(all="ignore"):
        f32 = full.astype(np.float32)
        for c in range(4):
            out = np.empty((h, w), dtype=np.float32)
            rows.component(c, 0, h, out)
            assert np.array_equal(out, f32[..., c])
        in_range = bool(np.all(np.abs(f32) <= COORD_LIMIT))
        assert rows.in_range == in_range
        if in_range:
            assert np.array_equal(texcoord_input(f32), f32.astype(np.float64))


def test_out_of_range_affine_texcrd_agrees_with_the_reference() -> None:
    text = "ps.1.4\ndef c0, 1, 1, 1, 1\ntexcrd r0.xyz, t1\ntexcrd r1.xyz, t2\nadd r0.rgb, r0, r1\n+mov r0.a, c0.a\n"
    h, w = 4, 6
    inputs = {"t1": Affine((1e30, -0.3, 2.0 ** 20), (-1e29, 0.001, 3.0), (0.0, -0.01, 1e5), (h, w)),
              "t2": Affine((0.2, 0.4, -7.9), (0.01, -0.02, 0.003), (0.03, 0.0, -0.004), (h, w))}
    ref = ps14.run(text, inputs, engine="reference")
    for skip in (False, True):
        got = ps14.run(text, inputs, engine="numpy", skip_dead=skip)
        assert np.array_equal(got.raw["r0"], ref.raw["r0"])
