"""Exactness of the numpy engine's cheaper forms of a computation against the straightforward one.

Each rewrite must give the same bits as the formula it replaces, on edge cases as well: float32
texcrd conversion, Affine inputs evaluated by rows with a frame-wide range check.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import ps14
from ps14.engines.common import COORD_LIMIT, texcoord_input
from ps14.engines.vector import _AffineRows
from ps14.inputs import Affine
from ps14.models import MODELS, R200
from tests.strategies import ProgramParts, random_textures, valid_program_parts
from tests.test_engines import _used, random_constants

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


# -- int32 planes (planes.narrow) ----------------------------------------------------------------

FORMAT_DATA = {"A8R8G8B8": (np.uint8, 0, 255, 4), "R5G6B5": (np.uint8, 0, 31, 3), "L16": (np.uint16, 0, 65535, 1),
               "V8U8": (np.int8, -128, 127, 2), "Q8W8V8U8": (np.int8, -128, 127, 4),
               "V16U16": (np.int16, -32768, 32767, 2)}


@pytest.mark.parametrize("fmt", sorted(FORMAT_DATA))
@pytest.mark.parametrize("filt", ["point", "linear"])
@pytest.mark.parametrize("mips", [False, True])
def test_value_range_bounds_every_sample(fmt: str, filt: str, mips: bool) -> None:
    from ps14.textures.sampler import sample, value_range

    dt, lo, hi, ch = FORMAT_DATA[fmt]
    rng = np.random.default_rng(1)
    data = rng.choice(np.array([lo, hi, lo + 1, hi - 1, 0], dtype=np.int64), size=(8, 8, ch)).astype(dt)
    if fmt == "R5G6B5":
        data[..., 1] = rng.choice([0, 63], size=(8, 8))
    extra = dict(mip_filter="linear") if mips else {}
    tex = ps14.texture_2d(data, format=fmt, filter=filt, address="border", mips=mips, border_color=(1, 0, 1, 1),
                          **extra)
    coords = np.stack(np.meshgrid(np.linspace(-0.3, 1.3, 24), np.linspace(-0.2, 1.2, 24), [0.0]), -1)[..., 0, :]
    model = R200()
    bounds = value_range(tex, model)
    assert bounds is not None
    got = sample(tex, coords, model)
    assert bounds[0] <= got.min() and got.max() <= bounds[1]


EXTREMES = np.array([-9.0, -8.0, -8.0 + 2 ** -12, -1.0, -0.5, 0.0, 0.5, 1.0, 7.9998779296875, 9.0])


def _extreme_inputs(seed: int, n: int) -> dict[str, np.ndarray]:
    """t# of register extremes (saturating to -8 and 8 - 2**-12), and colours at 0 and 1."""
    rng = np.random.default_rng(seed)
    out = {f"t{i}": rng.choice(EXTREMES, size=(n, 4)) for i in range(6)}
    out.update({f"v{i}": rng.choice(np.array([0.0, 1.0, 0.5]), size=(n, 4)) for i in range(2)})
    return out


@pytest.mark.parametrize("profile", ["r200", "swiftshader"])
@settings(max_examples=80, deadline=None)
@given(parts=valid_program_parts(), seed=st.integers(0, 2 ** 32 - 1), linear=st.booleans())
def test_programs_on_register_extremes_agree_with_the_reference(profile: str, parts: ProgramParts,
                                                                seed: int, linear: bool) -> None:
    inputs = _used(parts, _extreme_inputs(seed, 64))
    kw = dict(constants=random_constants(seed), textures=random_textures(parts, seed, linear), profile=profile)
    fast = ps14.run(parts.text, inputs, engine="numpy", **kw)  # type: ignore[arg-type]
    ref = ps14.run(parts.text, inputs, engine="reference", **kw)  # type: ignore[arg-type]
    assert fast.same_bits(ref), parts.text


@pytest.mark.parametrize("model", [R200(), replace(R200(), rounding="half_even"), replace(R200(), rounding="trunc"),
                                   replace(R200(), clamp_sources=True)], ids=["half_up", "half_even", "trunc", "clamp"])
def test_sums_that_overflow_int32_stay_int64(model: R200) -> None:
    from ps14.engines import vector
    from ps14.machine import prepare

    text = """ps.1.4
texcrd r1.xyz, t1
texcrd r2.xyz, t2
dp3_x4 r3, r1, r2
dp3 r4, r1_x2, r1
mad_x4 r5.xyz, r1_bx2, r2_x2, r1
mul r5.w, r3, r4
add r0, r3, r4
add r0.xyz, r0, r5
"""
    inputs = {k: np.array([[a, b, c, 1.0] for a in EXTREMES for b in (-9.0, 9.0) for c in (-8.0, 7.99)])
              for k in ("t1", "t2")}
    inputs["t2"] = inputs["t2"][::-1].copy()
    job = prepare(text, inputs, None, None, None, model)
    prog = vector._Frame(job).program
    dtypes = {step[0].__name__: step for step in prog._steps}
    assert "_as_dtype" in dtypes  # some sums were widened
    fast = ps14.run(text, inputs, engine="numpy", profile=model)
    ref = ps14.run(text, inputs, engine="reference", profile=model)
    assert fast.same_bits(ref)


def test_corner_bounds_see_intermediates() -> None:
    from ps14.engines.planes import corner_bounds
    from ps14.models.fixed import fx_finish

    # finish of e = 2**31 - 1: the result (after >> 12 and the clamp) is small, but e + 2048 is not.
    out, every = corner_bounds(fx_finish, [[0, 2 ** 31 - 1]], (0, False, 12, 0, 4096, -32768, 32767))
    assert out == (0, 32767)
    assert every is not None and every[1] >= 2 ** 31


@pytest.mark.parametrize("fmt", sorted(FORMAT_DATA))
@pytest.mark.parametrize("filt", ["point", "linear"])
@pytest.mark.parametrize("cube", [False, True])
def test_sample_into_int32_planes_is_sample(fmt: str, filt: str, cube: bool) -> None:
    from ps14.textures.sampler import sample

    dt, lo, hi, ch = FORMAT_DATA[fmt]
    rng = np.random.default_rng(2)
    shape = (6, 8, 8, ch) if cube else (8, 8, ch)
    data = rng.integers(lo, hi + 1, size=shape).astype(dt)
    if fmt == "R5G6B5":
        data[..., 1] = rng.integers(0, 64, size=shape[:-1])
    tex = (ps14.texture_cube(data, format=fmt, filter=filt) if cube else
           ps14.texture_2d(data, format=fmt, filter=filt, address="wrap"))
    coords = rng.uniform(-1.5, 1.5, (10000, 3))  # more than one of sample's internal slices
    model = R200()
    want = sample(tex, coords, model)
    planes = np.empty((4, len(coords)), dtype=np.int32)
    got = sample(tex, coords, model, out=planes.T)
    assert got is not None and np.array_equal(planes.T, want)
    flat = np.empty((len(coords), 4), dtype=np.int32)
    sample(tex, coords, model, out=flat)
    assert np.array_equal(flat, want)


@pytest.mark.parametrize("profile", sorted(MODELS))
def test_output_bytes_are_those_of_output(profile: str) -> None:
    model = MODELS[profile]
    if model.kind == "fixed":
        q = np.arange(-40000, 40000, 7, dtype=np.int64)
        variants = [q, q.astype(np.int32)] if type(model) is R200 else [q]
    else:
        q = np.linspace(-2, 2, 1001).astype(model.dtype)
        variants = [q]
    want = model.output(q)[1]
    for v in variants:
        assert np.array_equal(model.output_bytes(v), want)


# -- integer cube addressing (sampler.sample_registers) ------------------------------------------

EDGE_Q = [0, 1, -1, 2, -2, 4095, 4096, -4096, 4097, 32767, -32768, -32767, 12345, -12345, 2048, -2048]
q_values = st.one_of(st.sampled_from(EDGE_Q), st.integers(-32768, 32767))


@pytest.mark.parametrize("tie", ["zyx", "xyz", "swiftshader"])
@pytest.mark.parametrize("zero_sign", ["positive", "signbit"])
@pytest.mark.parametrize("n", [1, 2, 4, 32])
@settings(max_examples=40, deadline=None)
@given(q=st.lists(st.tuples(q_values, q_values, q_values), min_size=1, max_size=60),
       same=st.sampled_from([None, (0, 1), (1, 2), (0, 2), (0, 1, 2)]))
def test_integer_cube_addressing_is_sample_of_q_over_scale(tie: str, zero_sign: str, n: int,
                                                           q: list[tuple[int, int, int]],
                                                           same: tuple[int, ...] | None) -> None:
    from ps14.textures.sampler import sample, sample_registers

    a = np.array(q, dtype=np.int64)
    if same is not None:  # magnitude ties between components, both signs
        for k in same[1:]:
            a[:, k] = np.where(np.arange(len(a)) % 2 == 0, a[:, same[0]], -a[:, same[0]])
    rng = np.random.default_rng(n)
    tex = ps14.texture_cube(rng.integers(0, 256, (6, n, n, 4), dtype=np.uint8), filter="linear", cube_tie=tie,
                            cube_zero_sign=zero_sign)
    model = R200()
    want = sample(tex, a / 4096.0, model)
    for dt in (np.int64, np.int32):
        got = sample_registers(tex, [a[:, k].astype(dt) for k in range(3)], 4096, model)
        assert got is not None and np.array_equal(got, want)


def test_integer_cube_addressing_declines_what_it_cannot_do_exactly() -> None:
    from ps14.textures.sampler import sample_registers

    rng = np.random.default_rng(0)
    q = [np.array([1, -2, 3]), np.array([0, 5, -7]), np.array([9, 9, 9])]
    cube3 = ps14.texture_cube(rng.integers(0, 256, (6, 3, 3, 4), dtype=np.uint8), filter="linear")
    cube4 = ps14.texture_cube(rng.integers(0, 256, (6, 4, 4, 4), dtype=np.uint8), filter="linear")
    assert sample_registers(cube3, q, 4096, R200()) is None  # faces not a power of two
    assert sample_registers(cube4, q, 4094, R200()) is None  # scale not a power of two
    assert sample_registers(cube4, [np.array([2 ** 40])] * 3, 4096, R200()) is None  # too large for the proof
    big = [np.array([2 ** 31 - 1, -(2 ** 31)], dtype=np.int32)] * 3
    assert sample_registers(cube4, big, 4096, R200()) is None  # 2 ma would overflow int32
    assert sample_registers(cube4, [a.astype(np.int16) for a in q], 4096, R200()) is None
    assert sample_registers(cube4, [a.astype(np.uint32) ** 2 for a in q], 4096, R200()) is None
    point = ps14.texture_cube(rng.integers(0, 256, (6, 4, 4, 4), dtype=np.uint8), filter="point")
    assert sample_registers(point, q, 4096, R200()) is None
    assert replace(R200(), dependent_scale=4094).coord_scale is None
    assert R200().coord_scale == 4096


# -- texld of one t# by several stages (planes._group_texlds, sampler.sample_many) -----------------

def test_sample_many_is_sample_of_each() -> None:
    from ps14.textures.sampler import sample, sample_many

    rng = np.random.default_rng(5)
    texs = [ps14.texture_2d(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8), filter="linear", address="wrap"),
            ps14.texture_2d(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8), filter="linear", address="wrap"),
            ps14.texture_2d(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8), filter="linear", address="clamp"),
            ps14.texture_2d(rng.integers(0, 256, (4, 8, 4), dtype=np.uint8), filter="point", address="mirror"),
            ps14.texture_cube(rng.integers(0, 256, (6, 4, 4, 4), dtype=np.uint8), filter="linear")]
    coords = rng.uniform(-2, 2, (9000, 3))
    model = R200()
    outs = [np.empty((4, len(coords)), dtype=np.int32) for _ in texs]
    sample_many([(t, None, o.T) for t, o in zip(texs, outs, strict=True)], coords, model)
    for t, o in zip(texs, outs, strict=True):
        assert np.array_equal(o.T, sample(t, coords, model))


@pytest.mark.parametrize("profile", ["r200", "swiftshader", "float32"])
def test_stages_sampling_one_texcoord_agree_with_the_reference(profile: str) -> None:
    text = """ps.1.4
texld r0, t0
texld r1, t0
texld r2, t1_dw.xyw
phase
texld r3, t0
texld r4, t0
texld r5, t1.xyw
add r0.rgb, r0, r1
add r0.rgb, r0, r2
mad r0.rgb, r3, r4, r0
add_sat r0.rgb, r0, r5
mul r0.a, r3.a, r4.a
"""
    rng = np.random.default_rng(6)
    textures = {0: ps14.texture_2d(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8), filter="linear", address="wrap"),
                1: ps14.texture_2d(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8), filter="linear", address="wrap"),
                2: ps14.texture_2d(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8), filter="linear", address="clamp"),
                3: ps14.texture_2d(rng.integers(0, 256, (4, 4, 4), dtype=np.uint8), filter="point"),
                4: ps14.texture_cube(rng.integers(0, 256, (6, 4, 4, 4), dtype=np.uint8), filter="linear"),
                5: ps14.texture_2d(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8), filter="linear", address="wrap",
                                   mips=True, mip_filter="linear")}
    inputs = {"t0": rng.uniform(-1.5, 1.5, (6, 8, 4)), "t1": rng.uniform(-1.5, 1.5, (6, 8, 4))}
    ref = ps14.run(text, inputs, textures=textures, profile=profile, engine="reference")
    for skip in (False, True):
        got = ps14.run(text, inputs, textures=textures, profile=profile, engine="numpy", skip_dead=skip)
        assert got.same_bits(ref)


@pytest.mark.parametrize("model", [R200(), replace(R200(), texcrd_clamp="wrap"), replace(R200(), frac_bits=22)],
                         ids=["saturate", "wrap", "wide"])
@given(values=hnp.arrays(np.float32, st.integers(0, 40),
                         elements=st.one_of(st.floats(width=32), st.sampled_from(EDGE32).map(np.float32))))
def test_texcoord_as_int32_is_texcoord(model: R200, values: np.ndarray) -> None:
    with np.errstate(all="ignore"):
        want = model.texcoord(values.astype(np.float64))
        got = model.texcoord_as(values, np.int32)
    assert got.dtype == np.int32 and np.array_equal(got, want)


def test_texcoord_as_keeps_a_subclass_rule() -> None:
    sw = MODELS["swiftshader"]
    t = np.array([0.1, -0.7, 3.3, 9.0, -9.0, 1 / 3], dtype=np.float32)
    assert np.array_equal(sw.texcoord_as(t, np.int32), sw.texcoord(t.astype(np.float64)))  # type: ignore[attr-defined]
