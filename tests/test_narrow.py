"""The 32-bit fused kernel (:mod:`ps14.engines.kernel_narrow`) gives the wide kernel's bits.

Each narrow twin is checked against what it replaces on the domain where the code generator uses
it (edge values first), then whole kernels against the numpy engine at the inputs where a 32-bit
rewrite could slip: t# coordinates on the float64 rounding sliver below zero, huge, NaN and
infinite ones, cube coordinates on ties, zeros and the range ends.
"""

from __future__ import annotations

import math
import os
from dataclasses import replace
from fractions import Fraction
from typing import Any

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import ps14
from ps14 import machine
from ps14.models import fixed

compiled = pytest.importorskip("ps14.engines.compiled")
if not compiled.available():  # pragma: no cover
    pytest.skip("numba is not installed", allow_module_level=True)

from ps14.engines import kernel_narrow as kn  # noqa: E402
from ps14.engines import kernel_sampling as ks  # noqa: E402
from ps14.engines.common import finite_coord  # noqa: E402
from ps14.engines.kernel_settings import KernelSettings  # noqa: E402
from tests.strategies import ProgramParts, valid_program_parts  # noqa: E402
from tests.test_engines import _used, random_constants, random_inputs  # noqa: E402

THOROUGH = os.environ.get("PS14_HYPOTHESIS") == "thorough"
PORTS = settings(max_examples=2000 if THOROUGH else 300, deadline=None)
FUSED = settings(max_examples=60 if THOROUGH else 3, deadline=None)
R200 = fixed.R200()
ONE, QMIN, QMAX = R200.one, R200.qmin, R200.qmax

edge_ints = st.sampled_from([0, 1, -1, 2 ** 15 - 1, -(2 ** 15), 2 ** 31 - 1, -(2 ** 31), 2 ** 30, -(2 ** 30),
                             4096, -4096, 2048, 2047])


@st.composite
def bounded(draw: Any) -> tuple[tuple[int, int], int]:
    """An interval within about int32 (sometimes beyond) and a value in it."""
    span = draw(st.sampled_from([2 ** 12, 2 ** 15, 2 ** 17, 2 ** 30, 2 ** 31, 2 ** 33]))
    a = draw(st.one_of(edge_ints, st.integers(-span, span)))
    b = draw(st.one_of(edge_ints, st.integers(-span, span)))
    lo, hi = min(a, b), max(a, b)
    v = draw(st.one_of(st.sampled_from([lo, hi]), st.integers(lo, hi)))
    return (lo, hi), v


def _extra(fn: Any, draw: Any) -> tuple[Any, ...]:
    if fn is fixed.fx_source:
        return draw(st.integers(0, 8)), ONE, draw(st.booleans()), QMIN, QMAX
    if fn is fixed.fx_lift:
        return (12,)
    if fn is fixed.fx_comp:
        return (ONE,)
    if fn is fixed.fx_finish:
        return (draw(st.integers(-3, 3)), draw(st.booleans()), 12, draw(st.integers(0, 2)), ONE, QMIN, QMAX)
    return ()


@PORTS
@given(st.data(), st.sampled_from(sorted(kn.TWINS, key=lambda f: f.__name__)))
def test_arithmetic_bounds_hold_and_twins_are_the_primitives(data: Any, fn: Any) -> None:
    nargs = 2 if fn in (fixed.fx_mul, fixed.fx_add, fixed.fx_sub) else 1
    drawn = [data.draw(bounded()) for _ in range(nargs)]
    ivs, vals = [d[0] for d in drawn], [d[1] for d in drawn]
    extra = _extra(fn, data.draw)
    got = kn.interval(fn, ivs, extra)
    assert got is not None
    (lo, hi), inner_ok = got
    # The int64 primitive itself where its exact product fits int64 (intervals reach 2^33, beyond
    # any register: the kernels never multiply values whose product could overflow).
    assume(fn is not fixed.fx_mul or abs(vals[0] * vals[1]) < 2 ** 63)
    wide = int(np.asarray(fn(*[np.int64(v) for v in vals], *extra)))
    assert lo <= wide <= hi  # the bound is sound
    if inner_ok and kn.fits((lo, hi)) and all(kn.fits(iv) for iv in ivs):
        got_twin = kn.twin_of(fn, ivs, extra)
        assert got_twin is not None
        twin, targs = got_twin
        assert int(compiled.scalar_kernel(twin)(*[np.int32(v) for v in vals], *targs)) == wide
        # the general twin too, where a specialised one (fx_mul16, fx_round32) was chosen
        assert int(compiled.scalar_kernel(kn.TWINS[fn])(*[np.int32(v) for v in vals], *extra)) == wide


@pytest.mark.parametrize("den", [124, 252, 496, 1008, 1020, 4080])
def test_floor_ratio_without_division_is_exact_for_every_numerator(den: int) -> None:
    # NarrowSampleEmitter._floor_ratio's float32 steps, on every numerator its stages allow
    # (|num| + den < 2^24; negative ones for signed formats), against integer floor division.
    limit = kn.F32_EXACT - den
    for start in range(-limit + 1, limit, 1 << 22):
        num_i = np.arange(start, min(start + (1 << 22), limit), dtype=np.int64)
        num = num_i.astype(np.float32)
        q = np.floor(num * np.float32(1.0 / den))
        rem = num - q * np.float32(den)
        got = np.where(rem < 0, q - np.float32(1), np.where(rem >= np.float32(den), q + np.float32(1), q))
        assert np.array_equal(got.astype(np.int64), num_i // den), start


@pytest.mark.parametrize("den", [8, 9, 124, 252, 255, 496, 1008, 1020, 4080, 65535, 1 << 20])
def test_floor_ratio_of_packed_stages_needs_only_the_upward_correction(den: int) -> None:
    # _floor_ratio of a packed stage (numerators >= 0): the reciprocal rounded low
    # (low_reciprocal) and the one remainder test, on every numerator below 2^24 - den.
    r = np.float32(kn.low_reciprocal(den))
    assert Fraction(float(r)) * den <= 1 - Fraction(1, 1 << 24)
    limit = kn.F32_EXACT - den
    for start in range(0, limit, 1 << 22):
        num_i = np.arange(start, min(start + (1 << 22), limit), dtype=np.int64)
        num = num_i.astype(np.float32)
        q = np.floor(num * r)
        rem = num - q * np.float32(den)
        got = np.where(rem >= np.float32(den), q + np.float32(1), q)
        assert np.array_equal(got.astype(np.int64), num_i // den), start


specials32 = st.sampled_from([0.0, -0.0, np.nan, np.inf, -np.inf, 2.0 ** 20, -(2.0 ** 20), 2.0 ** 21, 1e38, -1e38,
                              8.0, -8.0, 7.9998779296875, 0.5 / 4096, 1.5 / 4096, -0.5 / 4096, 2.0 ** -149,
                              -(2.0 ** -149), 32767.5 / 4096, -32768.5 / 4096])


@PORTS
@given(st.one_of(specials32, st.floats(width=32, allow_nan=True, allow_infinity=True),
                 st.floats(-9, 9, width=32), st.integers(-40000, 40000).map(lambda k: (k + 0.5) / 4096)))
def test_input_and_texcrd_twins_are_the_models(x: float) -> None:
    f = np.float32(x)
    wide = finite_coord(np.float64(f))
    lim = compiled.scalar_kernel(kn.coord_limit32)(f)
    assert np.float64(lim).tobytes() == np.float64(wide).tobytes() or (np.isnan(wide) and np.isnan(lim))
    q = compiled.scalar_kernel(kn.fx_texcoord32)(lim, ONE, QMIN, QMAX)
    assert int(q) == int(fixed.fx_texcoord(wide, ONE, QMIN, QMAX, False, 1 << 16))


@PORTS
@given(st.one_of(edge_ints, st.integers(-(2 ** 24) + 1, 2 ** 24 - 1)), st.sampled_from([1, 2, 4096, 2 ** 20]))
def test_coordinate_and_output_twins_are_the_models(q: int, scale: int) -> None:
    r200 = replace(fixed.R200(), dependent_scale=scale)
    if abs(q) < 2 ** 24:
        got = compiled.scalar_kernel(kn.fx_coord32)(np.int32(q), scale)
        assert float(got) == float(r200.coord(np.array([q]))[0])
    if kn.fits((q, q)):
        b = compiled.scalar_kernel(kn.fx_output_byte32)(np.int32(q), ONE, ONE >> 1, 12)
        assert int(b) == int(r200.output(np.array([q]))[1][0])


@PORTS
@given(st.floats(-1, 1), st.integers(0, 15), st.integers(1, 2 ** 15))
def test_floor_div_is_exact(r: float, k: int, b: int) -> None:
    # as the cube addressing uses it: a = q 2^k with |q| <= b (a minor axis against the major one)
    a = int(round(r * b)) << k
    inv = np.float32(1.0) / np.float32(b)
    assert int(compiled.scalar_kernel(kn.floor_div32)(np.int32(a), np.int32(b), inv)) == a // b


# ---------------------------------------------------------------------------------------------
# whole kernels
# ---------------------------------------------------------------------------------------------

def _both(text: str, inputs: dict[str, Any], tex: dict[int, Any], wide: bool = THOROUGH, **kw: Any) -> None:
    """The listing's 32-bit kernel is used and gives the numpy engine's bits; with ``wide`` (each
    kernel compiles for seconds, so by default only under PS14_HYPOTHESIS=thorough) the wide
    kernel, which ``KernelSettings(lanes=64)`` selects, too."""
    job = machine.prepare(text, inputs, kw.get("constants"), tex, None, "r200")
    assert compiled.fusable(job) and compiled.kernel_lanes(job) == 32
    assert "32-bit lanes" in compiled.fused_source(job).splitlines()[0]
    ref = ps14.run(text, inputs, textures=tex, profile="r200", engine="numpy", **kw)
    assert ps14.run(text, inputs, textures=tex, profile="r200", engine="compiled", **kw).same_bits(ref)
    wide_settings = KernelSettings(lanes=64)
    assert compiled.kernel_lanes(job, wide_settings) == 64
    assert "64-bit lanes" in compiled.fused_source(job, settings=wide_settings).splitlines()[0]
    if wide:
        assert machine.finish_result(job, compiled.execute(job, settings=wide_settings), "compiled").same_bits(ref)


def _coords_2d(n: int) -> np.ndarray:
    """t0 values at the 32-bit rewrite's edges for an n-texel axis with 8 sub-texel bits."""
    unit = 1.0 / (n * 256)
    xs = [0.0, -0.0, np.nan, np.inf, -np.inf, 2.0 ** 20, -(2.0 ** 20), 1e30, -1e30, 0.5 * unit, -0.5 * unit,
          -(2.0 ** -46) * unit, -(2.0 ** -47) * unit, -(2.0 ** -45) * unit, -1.5 * 2.0 ** -46 * unit,
          2.0 ** -46 * unit, -(2.0 ** -30) * unit, -(2.0 ** -20) * unit, -1e-38, 1e-38, 2.0 ** -149,
          -(2.0 ** -149), 128 * unit, 127.5 * unit, -128 * unit, 1.0, -1.0, 3.999, -3.0001, 65536 * unit + 0.25]
    xs += list(np.random.default_rng(5).uniform(-3, 3, 34))
    return np.array(xs, dtype=np.float64)


@pytest.mark.parametrize("filt", ["linear", "point"])
def test_2d_reads_at_the_edges_of_the_float32_rewrite(filt: str) -> None:
    rng = np.random.default_rng(11)
    xs = _coords_2d(8)
    u, v = np.meshgrid(xs, xs[::-1])
    t0 = np.stack([u, v, np.zeros_like(u), np.ones_like(u)], -1).astype(np.float32).astype(np.float64)
    for address in ("wrap", "clamp"):
        tex = {0: ps14.texture_2d(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8), filter=filt, address=address)}
        _both("ps.1.4\ntexld r0, t0\n", {"t0": t0}, tex)


@pytest.mark.parametrize("filt", ["linear", "point"])
def test_cube_reads_at_ties_zeros_and_range_ends(filt: str) -> None:
    vals = [0, 1, -1, 2, 4096, -4096, 32767, -32768, 12345, -12345, 3, 7]
    rng = np.random.default_rng(4)
    vecs = [(a, b, c) for a in vals for b in vals[:6] for c in (vals[0], vals[3], vals[6], vals[7])]
    vecs += [(q, q, q) for q in vals] + [(q, -q, q) for q in vals] + [(q, q, 0) for q in vals]
    vecs += [tuple(rng.integers(-40000, 40000, 3)) for _ in range(100)]
    # texcrd maps t = q / 4096 to q exactly (and beyond +-8 to the range ends)
    t0 = np.array([[a / 4096, b / 4096, c / 4096, 1.0] for a, b, c in vecs])
    t0 = t0.reshape(-1, 2, 4) if len(t0) % 2 == 0 else t0[:-1].reshape(-1, 2, 4)
    tex = {2: ps14.texture_cube(rng.integers(0, 256, (6, 8, 8, 4), dtype=np.uint8), filter=filt)}
    text = "ps.1.4\ntexcrd r1.rgb, t0\nphase\ntexld r2, r1\nmov r0, r2\n"
    _both(text, {"t0": t0}, tex)


def test_the_chapter_gets_32_bit_lanes_and_the_same_bits() -> None:
    from ps14.data import chapter_listing

    rng = np.random.default_rng(8)
    shape = (6, 20)
    inputs = {f"t{i}": rng.uniform(-1.5, 1.5, shape + (4,)) for i in range(5)}
    tex = {0: ps14.texture_2d(rng.integers(0, 256, (16, 16, 4), dtype=np.uint8), filter="linear"),
           3: ps14.texture_2d(rng.integers(0, 256, (16, 16, 4), dtype=np.uint8), filter="linear"),
           2: ps14.texture_cube(rng.integers(0, 256, (6, 8, 8, 4), dtype=np.uint8), filter="linear"),
           4: ps14.texture_cube(rng.integers(0, 256, (6, 4, 4, 4), dtype=np.uint8), filter="linear")}
    _both(chapter_listing()[0], inputs, tex)


def test_uncovered_jobs_get_the_wide_kernel() -> None:
    from ps14.diagnostics import PS14Error

    rng = np.random.default_rng(2)
    t0 = {"t0": rng.uniform(-2, 2, (3, 5, 4))}
    cases = {
        "mirror addressing": ("ps.1.4\ntexld r0, t0\n",
                              {0: ps14.texture_2d(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8), filter="linear",
                                                  address="mirror")}),
        "a cube at t# coordinates": ("ps.1.4\ntexld r0, t0\n",
                                     {0: ps14.texture_cube(rng.integers(0, 256, (6, 4, 4, 4), dtype=np.uint8))}),
        "a projective divide": ("ps.1.4\ntexld r0, t0_dw.xyw\n",
                                {0: ps14.texture_2d(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8))}),
        "a size that is not a power of two": ("ps.1.4\ntexld r0, t0\n",
                                              {0: ps14.texture_2d(rng.integers(0, 256, (6, 8, 4), dtype=np.uint8),
                                                                  address="clamp")}),
    }
    for why, (text, tex) in cases.items():
        job = machine.prepare(text, t0, None, tex, None, "r200")
        assert compiled.fusable(job), why
        assert "64-bit lanes" in compiled.fused_source(job).splitlines()[0], why
        assert ps14.run(text, t0, textures=tex, engine="compiled").same_bits(
            ps14.run(text, t0, textures=tex, engine="numpy")), why
    # float models never get it
    job = machine.prepare("ps.1.4\ntexld r0, t0\n", t0, None, cases["a projective divide"][1], None, "float32")
    assert compiled.kernel_lanes(job) == 64
    with pytest.raises(PS14Error, match="lanes=16"):
        KernelSettings(lanes=16)


@FUSED
@given(valid_program_parts(), st.integers(0, 2 ** 32 - 1))
def test_random_programs_in_32_bit_lanes_are_the_numpy_engine(parts: ProgramParts, seed: int) -> None:
    rng = np.random.default_rng(seed)
    inputs = _used(parts, random_inputs(seed, (3, 8), True))
    tex: dict[int, Any] = {}
    for s in sorted(parts.stages):
        if rng.integers(2):
            tex[s] = ps14.texture_cube(rng.integers(0, 256, (6, 4, 4, 4), dtype=np.uint8),
                                       filter=str(rng.choice(["point", "linear"])))  # type: ignore[arg-type]
        else:
            tex[s] = ps14.texture_2d(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8),
                                     filter=str(rng.choice(["point", "linear"])),  # type: ignore[arg-type]
                                     address=str(rng.choice(["wrap", "clamp"])))  # type: ignore[arg-type]
    kw = dict(constants=random_constants(seed), profile="r200", textures=tex)
    fast = ps14.run(parts.text, inputs, engine="compiled", **kw)  # type: ignore[arg-type]
    ref = ps14.run(parts.text, inputs, engine="numpy", **kw)  # type: ignore[arg-type]
    assert fast.same_bits(ref), parts.text


def test_axis_sliver_is_where_float64_rounds_to_the_tap_edge() -> None:
    # The rewrite's special case, checked on the float64 arithmetic itself: fl(X' - 128) is -128
    # for X' in [-2^-46, 0), and below it otherwise.
    for xp, want in ((-(2.0 ** -46), -128), (-(2.0 ** -47), -128), (-(2.0 ** -46) * 1.5, -129), (-(2.0 ** -45), -129),
                     (-(2.0 ** -22), -129), (-0.0, -128), (2.0 ** -40, -128)):
        assert math.floor(xp - 128.0) == want, xp


@pytest.mark.parametrize("case", ["inside", "texcrd clips", "beyond the limit", "infinite"])
def test_affine_frame_facts_drop_only_clamps_that_cannot_act(case: str) -> None:
    # t0 drives a 2-D read, t1 a texcrd; the frame's corner values decide which clamps the kernel
    # keeps (kernel_narrow.affine_facts), and every case gives the numpy engine's bits.
    h, w = 6, 40
    # (Affine takes finite coefficients only; float32 rounding makes 1e300 infinite)
    slope = {"inside": 0.01, "texcrd clips": 0.5, "beyond the limit": 2.0 ** 16, "infinite": 1e300}[case]
    origin = [-0.3, 0.2, -(2.0 ** -60), 1.0]
    t0 = ps14.Affine([0.1, -0.2, 0.0, 1.0], [1 / 64, 0.0, 0.0, 0.0], [0.0, 1 / 48, 0.0, 0.0], (h, w))
    t1 = ps14.Affine(origin, [slope, -slope, slope / 3, 0.0], [slope / 7, slope, 0.0, 0.0], (h, w))
    tex = {0: ps14.texture_2d(np.random.default_rng(3).integers(0, 256, (8, 8, 4), dtype=np.uint8), filter="linear")}
    text = "ps.1.4\ntexld r0, t0\ntexcrd r1.rgb, t1\nmad r0.rgb, r0, r1, r1\n"
    inputs = {"t0": t0, "t1": t1}
    job = machine.prepare(text, inputs, None, tex, None, "r200")
    got = kn.affine_facts(job.inputs, job.model)
    facts = {(n, c): (inside, texcrd) for n, c, inside, texcrd, _ in got}
    assert facts[("t0", 0)] == (True, True)
    # where texcrd cannot clip, 2^k is the least power of two at or above its largest integer
    corners = np.array([[t1[y, x][c] for c in range(4)] for y in (0, h - 1) for x in (0, w - 1)])
    for n, c, _, texcrd, k in got:
        if n == "t1" and texcrd:
            top = int(np.ceil(np.abs(corners[:, c].astype(np.float32).astype(np.float64) * job.model.one).max()))
            assert top <= 2 ** k and (k == 0 or 2 ** (k - 1) < top), (c, top, k)
    want = {"inside": (True, True), "texcrd clips": (True, False), "beyond the limit": (False, False),
            "infinite": (False, False)}[case]
    assert facts[("t1", 1)] == want
    src = compiled.fused_source(job)
    # the clamping texcrd stays exactly where a read component's frame fails the check
    assert ("'fx_texcoord32'" in src) == (case != "inside")
    assert ("fx_texcoord32_in_range" in src) == (case in ("inside", "texcrd clips"))
    _both(text, inputs, tex, wide=THOROUGH or case == "inside")


@pytest.mark.parametrize(("kind", "address"), [("2d", "wrap"), ("2d", "clamp"), ("cube", "clamp")])
def test_pair_tables_hold_the_two_taps_of_every_row_index(address: str, kind: str) -> None:
    # The 32-bit kernel reads a row's two bilinear taps with one 64-bit load (pair_table) at the
    # slot its emitter computes; for every raw index (well beyond the edges) the halves are the
    # texels the four-tap addressing reads: la0 and lc0 wrapped or clamped.
    rng = np.random.default_rng(11)
    n = 8
    if kind == "cube":  # (faces always clamp)
        tex = ps14.texture_cube(rng.integers(0, 256, (6, n, n, 4), dtype=np.uint8), filter="linear")
    else:
        tex = ps14.texture_2d(rng.integers(0, 256, (n, n, 4), dtype=np.uint8), filter="linear", address=address)
    model = ps14.MODELS["r200"]
    tables = ks.stage_tables(tex, None, model)
    spec = ks.stage_spec(tex, None, model, tables)
    assert kn.uses_pairs(spec) and spec.mode_u == ks.MODE_CODES[address]
    words, _ = ks.kernel_tables(spec, tables)
    pairs = kn.pair_table(spec, words)
    rows = words.reshape(-1, n)
    row = kn.pair_row(spec)
    assert row & (row - 1) == 0 and pairs.shape == (rows.shape[0] * row,)
    for li0 in range(-3 * n, 3 * n):
        if address == "wrap":
            la, lc, slot = li0 & (n - 1), (li0 + 1) & (n - 1), li0 & (n - 1)
        else:
            la, lc, slot = min(max(li0, 0), n - 1), min(max(li0 + 1, 0), n - 1), min(max(li0 + 1, 0), n)
        got = pairs.reshape(-1, row)[:, slot]
        assert np.array_equal(got & np.uint64(0xFFFFFFFF), rows[:, la].astype(np.uint64)), li0
        assert np.array_equal(got >> np.uint64(32), rows[:, lc].astype(np.uint64)), li0
