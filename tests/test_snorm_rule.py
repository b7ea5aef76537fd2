"""The decoding rule of signed texel codes as a model option (``NumberModel.snorm``,
docs/choices.md "signed texels"): ``d3d10`` (default) ``max(v, -d) / d`` and ``d3d9`` ``v / d`` for
``v > 0``, ``v / h`` else, with ``d = 2^(n-1) - 1`` and ``h = 2^(n-1)`` for a channel of n bits
(Microsoft Learn "Data Conversion Rules"; Wine's d3d9 ``test_signed_formats``, dlls/d3d9/tests/
visual.c, which expects L6V5U5's -15 near -15/16: "-15 does not represent -1.0").

The expected values here are computed from the written rule in Python fractions, independently of
``ps14.textures.formats``; the engines are compared with each other (same bits) and with the rule.
"""

from __future__ import annotations

from dataclasses import replace
from fractions import Fraction

import numpy as np
import pytest

import ps14
from ps14.diagnostics import PS14Error
from ps14.textures import dds
from ps14.textures.formats import get_format, to_rgba, unit_values

SIGNED = ("V8U8", "Q8W8V8U8", "V16U16", "X8L8V8U8", "L6V5U5")


def _codes(name: str) -> np.ndarray:
    """Every code of each source channel (5-, 6-, 8-bit: exhaustive; 16-bit: the ends, zero and
    2,000 spread codes), padded by repetition to one (N, C) array."""
    info = dds.FORMATS[name]
    spans = []
    for lo, hi in zip(info.min_values, info.max_values, strict=True):
        v = np.arange(lo, hi + 1)
        if len(v) > 4096:
            v = np.unique(np.concatenate([v[:40], v[-40:], [-1, 0, 1],
                                          np.random.default_rng(7).integers(lo, hi + 1, 2000)]))
        spans.append(v)
    n = max(len(v) for v in spans)
    return np.stack([np.resize(v, n) for v in spans], axis=-1).astype(info.dtype)


def _rule(v: int, bits: int, signed: bool, snorm: str) -> Fraction:
    if not signed:
        return Fraction(v, (1 << bits) - 1)
    d, h = (1 << (bits - 1)) - 1, 1 << (bits - 1)
    if snorm == "d3d9":
        return Fraction(v, d if v > 0 else h)
    return Fraction(max(v, -d), d)


@pytest.mark.parametrize("snorm", ["d3d10", "d3d9"])
@pytest.mark.parametrize("name", SIGNED)
def test_decoding_follows_the_written_rule(name: str, snorm: str) -> None:
    info, fmt = dds.FORMATS[name], get_format(name)
    codes = _codes(name)
    got = unit_values(fmt, to_rgba(fmt, codes), snorm)  # type: ignore[arg-type]
    where = {"U": 0, "V": 1, "W": 2, "Q": 3, "L": 2}
    for c, (ch, bits, signed) in enumerate(zip(info.channels, info.bit_widths, info.channel_signed, strict=True)):
        col = got[:, where[ch]]
        want = np.array([float(_rule(int(v), bits, signed, snorm)) for v in codes[:, c]])
        np.testing.assert_array_equal(col, want, err_msg=f"{name} {ch} {snorm}")
    # channels the format lacks read 1 under both rules
    for c in range(4):
        if not fmt.present[c]:
            assert np.all(got[:, c] == 1.0)


def test_the_rules_differ_where_they_should() -> None:
    fmt = get_format("V8U8")
    rgba = to_rgba(fmt, np.array([[-128, -127], [127, 0]], dtype=np.int8))
    assert unit_values(fmt, rgba, "d3d10")[:, :2].tolist() == [[-1.0, -1.0], [1.0, 0.0]]
    assert unit_values(fmt, rgba, "d3d9")[:, :2].tolist() == [[-1.0, -127 / 128], [1.0, 0.0]]
    l6 = get_format("L6V5U5")
    got = unit_values(l6, to_rgba(l6, np.array([[-15, -16, 63]], dtype=np.int8)), "d3d9")
    assert got[0, :3].tolist() == [-15 / 16, -1.0, 1.0]


def _signed_texture(name: str, seed: int, n: int = 4) -> ps14.Texture:
    info = dds.FORMATS[name]
    rng = np.random.default_rng(seed)
    cols = [rng.integers(lo, hi + 1, (n, n)) for lo, hi in zip(info.min_values, info.max_values, strict=True)]
    data = np.stack(cols, axis=-1).astype(info.dtype)
    data[0, 0] = info.min_values  # the most negative codes, where the rules differ most
    return ps14.texture_2d(data, format=name, filter="linear", address="wrap")


def _coords(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    t = rng.uniform(-0.5, 1.5, (4, 4, 4))
    t[0, 0, :2] = 1 / 8  # texel (0, 0)'s centre on a 4x4 map
    return t


@pytest.mark.parametrize("profile", ["r200", "float32"])
@pytest.mark.parametrize("filt", ["point", "linear"])
@pytest.mark.parametrize("name", SIGNED)
def test_reference_and_numpy_agree_and_meet_the_rule(name: str, filt: str, profile: str) -> None:
    model = replace(ps14.get_model(profile), snorm="d3d9")
    tex = _signed_texture(name, 1)
    tex = replace(tex, sampler=replace(tex.sampler, min_filter=filt, mag_filter=filt))
    t0 = _coords(2)
    runs = {e: ps14.run("ps.1.4\ntexld r0, t0", {"t0": t0}, textures={0: tex}, profile=model, engine=e)
            for e in ("reference", "numpy")}
    assert runs["numpy"].same_bits(runs["reference"])
    default = ps14.run("ps.1.4\ntexld r0, t0", {"t0": t0}, textures={0: tex}, profile=profile, engine="numpy")
    # texel (0, 0) holds the most negative codes: -1 under both rules
    r0 = runs["numpy"].registers["r0"][0, 0]
    info = dds.FORMATS[name]
    if filt == "point":
        assert r0[0] == r0[1] == -1.0 == default.registers["r0"][0, 0][0]
        # every point result is the rule's value of its texel (fixed: rounded to 1/4096)
        fmt, lvl = tex.info, tex.levels[0]
        ij = np.floor(t0[..., :2] * 4).astype(int) % 4  # point taps floor(u n), wrapped
        # U, V land in R, G and are signed in every one of these formats
        want = np.array([[[float(_rule(int(lvl[j, i, c]), fmt.bits[c], True, "d3d9")) for c in range(2)]
                          for i, j in row] for row in ij])
        got = runs["numpy"].registers["r0"][..., :2]
        want = np.floor(want * 4096 + 0.5) / 4096 if profile == "r200" else want.astype(np.float32)
        np.testing.assert_array_equal(got, want.astype(got.dtype))
    else:
        # every bilinear result is the D3D bilinear mean of the rule's texel values (taps at
        # x = u n - 1/2, wrapped): float32 within its rounding, r200 within its 8-bit weights
        # (2^-8 of a texel difference of at most 2) and its 1/4096 step
        fmt, lvl = tex.info, tex.levels[0]
        vals = np.array([[[float(_rule(int(lvl[j, i, c]), fmt.bits[c], True, "d3d9")) for c in range(2)]
                          for i in range(4)] for j in range(4)])
        x, y = t0[..., 0] * 4 - 0.5, t0[..., 1] * 4 - 0.5
        i0, j0 = np.floor(x).astype(int), np.floor(y).astype(int)
        fx, fy = (x - i0)[..., None], (y - j0)[..., None]
        i1, j1, i0, j0 = (i0 + 1) % 4, (j0 + 1) % 4, i0 % 4, j0 % 4
        want = ((1 - fy) * ((1 - fx) * vals[j0, i0] + fx * vals[j0, i1])
                + fy * ((1 - fx) * vals[j1, i0] + fx * vals[j1, i1]))
        got = runs["numpy"].registers["r0"][..., :2].astype(np.float64)
        tol = 2.0 ** -7 + 2.0 ** -12 if profile == "r200" else 1e-6
        np.testing.assert_allclose(got, want, rtol=0, atol=tol)
        if profile == "float32" and name in ("V8U8", "L6V5U5"):
            # the d3d10 decoding misses that mean (so the comparison can fail)
            off = default.registers["r0"][..., :2].astype(np.float64)
            assert np.max(np.abs(off - want)) > tol
    # the option changes the result where negative codes are read (not at -2^(n-1) alone); for
    # 16-bit channels v/32767 and v/32768 differ by less than r200's 1/4096 step
    if not (profile == "r200" and name == "V16U16"):
        assert not runs["numpy"].same_bits(default), (name, filt, profile, info.name)


def test_swiftshader_rejects_the_d3d9_rule_and_unknown_rules_are_errors() -> None:
    with pytest.raises(PS14Error, match=r"swiftshader\(snorm=d3d9\).*not modelled"):
        replace(ps14.get_model("swiftshader"), snorm="d3d9")
    with pytest.raises(PS14Error, match="snorm must be one of d3d10, d3d9"):
        replace(ps14.get_model("r200"), snorm="d3d11")  # type: ignore[arg-type]
    assert replace(ps14.get_model("float32"), snorm="d3d9").name == "float32(snorm=d3d9)"


def test_compiled_engine_gives_the_same_bits() -> None:
    compiled = pytest.importorskip("ps14.engines.compiled")
    if not compiled.available():  # pragma: no cover
        pytest.skip("numba is not installed")
    # Few compiles (each costs seconds): one fused program reading a bilinear V8U8 and a point
    # L6V5U5 map, in r200 and float32.
    tex = {0: _signed_texture("V8U8", 3), 1: _signed_texture("L6V5U5", 4)}
    tex[1] = replace(tex[1], sampler=replace(tex[1].sampler, min_filter="point", mag_filter="point"))
    text = "ps.1.4\ntexld r0, t0\ntexld r1, t1\nadd r0, r0, r1"
    inputs = {"t0": _coords(5), "t1": _coords(6)}
    for profile in ("r200", "float32"):
        model = replace(ps14.get_model(profile), snorm="d3d9")
        fast = ps14.run(text, inputs, textures=tex, profile=model, engine="compiled")
        ref = ps14.run(text, inputs, textures=tex, profile=model, engine="reference")
        assert fast.engine == "compiled"
        assert fast.same_bits(ref), profile
        assert not fast.same_bits(ps14.run(text, inputs, textures=tex, profile=profile, engine="reference"))
