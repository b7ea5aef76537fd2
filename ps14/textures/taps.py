"""The sampler's per-pixel steps: texel addressing, the taps and weights of an axis, the filters' sums.

Each step is written once, with operators, numpy ufuncs that numba also compiles for scalars
(``np.floor``, ``np.fmax``, ``np.fmin``, ``np.int64``) and the models' ``clip`` and ``select``
(:mod:`ps14.models.base`), so that the same body runs on whole arrays in the numpy sampler
(:mod:`ps14.textures.sampler`) and, compiled by numba with those two bound to their scalar twins
(``ps14.engines.compiled.scalar_kernel``), on one pixel's scalars in the fused kernel, which calls
it and lets numba inline it. Arguments that pick a branch (address mode, sizes, sub-texel bits) are
plain integers, the same for every pixel of a call.

Conventions (docs/reference.md, texld; D3D11.3 7.18.8): texel-space ``s = x n - 1/2`` per axis for
linear taps, ``x n`` for a point tap; coordinates are limited to ``|s| <= 2**31`` (NaN -> -2**31)
so that no input gives an undefined index.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ps14.models.base import clip, select

#: Address modes as the integer codes the steps take (D3DTADDRESS names).
MODE_CODES: dict[str, int] = {"wrap": 0, "mirror": 1, "clamp": 2, "mirroronce": 3, "border": 4}
BORDER = MODE_CODES["border"]
#: Texel-space coordinates are limited to this magnitude (NaN -> -LIM).
LIM = float(2 ** 31)
#: How ``ps14.engines.compiled.scalar_kernel`` compiles this module: no Python zero-division
#: checks (every divisor is a texture size n >= 1), and inlined into the caller in numba's IR, so
#: that the kernel's loops around a step vectorize.
NUMBA_OPTIONS: dict[str, Any] = {"error_model": "numpy", "inline": "always"}


def address(i: Any, n: int, mode: int, pow2: int = 0) -> tuple[Any, Any]:
    """Tap indices -> (in-range indices, outside the texture) per D3D9 address mode (a code of
    :data:`MODE_CODES`) for a texture of ``n`` texels along the axis.

    wrap: ``i mod n``; mirror: period 2n, reflected; clamp: ``clip(i, 0, n-1)``; mirroronce:
    ``|i + 1/2| - 1/2`` then clamp; border: indices outside [0, n) are flagged (their index is
    clamped so that a gather stays valid; the caller substitutes the border colour). Only border
    flags any index: the other modes return the constant False.

    ``pow2``: 1 when ``n`` is known to be a power of two (a mip level's size read at run time in
    compiled code, of a power-of-two texture): the modulo is then the mask it equals, without a
    test of ``n`` per pixel.
    """
    if mode == 0:
        if pow2 or n & (n - 1) == 0:
            return i & (n - 1), False
        return i % n, False
    if mode == 2:
        return clip(i, 0, n - 1), False
    if mode == 1:
        m = i & (2 * n - 1) if pow2 else i % (2 * n)
        return select(m < n, m, 2 * n - 1 - m), False
    if mode == 3:
        return clip(select(i >= 0, i, -1 - i), 0, n - 1), False
    return clip(i, 0, n - 1), (i < 0) | (i >= n)


def limited(s: Any, lim: float) -> Any:
    """``s`` limited to [-lim, lim], NaN to -lim."""
    return np.fmin(np.fmax(s, -lim), lim)


def point_index(x: Any, n: int) -> Any:
    """The point tap of coordinates ``x`` on an axis of ``n`` texels, before addressing: ``floor(x n)``."""
    return np.int64(np.floor(limited(x * n, LIM)))


def point_tap(x: Any, n: int, mode: int, pow2: int = 0) -> tuple[Any, Any]:
    """The addressed point tap: (index, outside), see :func:`address`."""
    return address(point_index(x, n), n, mode, pow2)


def fixed_t(x: Any, n: int, sub_bits: int) -> Any:
    """``t = floor(s 2^F)`` of the texel-space ``s = x n - 1/2`` with F = ``sub_bits``: the first
    linear tap is ``t >> F`` and its weight fraction ``t & (2^F - 1)`` (fixed-point filters).

    ``s 2^F`` is computed as ``x (n 2^F) - 2^(F-1)`` limited to ``2^(31+F)``: scaling by a power of
    two commutes with every rounding here, so this is the same as scaling the limited ``x n - 1/2``.
    """
    one = 1 << sub_bits
    s = x * float(n * one) - (float(one // 2) if sub_bits else 0.5)
    return np.int64(np.floor(limited(s, LIM * one)))


def fixed_taps(x: Any, n: int, mode: int, sub_bits: int, pow2: int = 0) -> tuple[Any, Any, Any, Any, Any]:
    """The two linear taps of a fixed-point filter on one axis: (i0, outside0, i1, outside1, f),
    addressed (``pow2``: see :func:`address`), with the second tap's integer weight ``f`` in
    [0, 2^F) (:func:`fixed_t`)."""
    t = fixed_t(x, n, sub_bits)
    i0 = t >> sub_bits
    a0, b0 = address(i0, n, mode, pow2)
    a1, b1 = address(i0 + 1, n, mode, pow2)
    return a0, b0, a1, b1, t & ((1 << sub_bits) - 1)


def float_t(x: Any, n: int) -> tuple[Any, Any]:
    """The first linear tap ``floor(s)`` of the texel-space ``s = x n - 1/2`` (limited) and the
    exact fraction ``s - floor(s)`` (float filters)."""
    s = limited(x * n - 0.5, LIM)
    f = np.floor(s)
    return np.int64(f), s - f


def float_taps(x: Any, n: int, mode: int, pow2: int = 0) -> tuple[Any, Any, Any, Any, Any]:
    """The two linear taps of a float filter on one axis: (i0, outside0, i1, outside1, frac)
    (``pow2``: see :func:`address`)."""
    i0, frac = float_t(x, n)
    a0, b0 = address(i0, n, mode, pow2)
    a1, b1 = address(i0 + 1, n, mode, pow2)
    return a0, b0, a1, b1, frac


# -- the filters' arithmetic ----------------------------------------------------------------

def lerp(a: Any, b: Any, w0: Any, w1: Any, out: Any = None) -> Any:
    """One lerp of the float filter, ``a w0 + b w1`` (weights ``1 - frac`` and ``frac`` in the
    model dtype): taps are reduced pairwise along u, then v, then w.

    ``out`` (numpy arrays only; compiled callers leave it out): the caller's own buffers, the
    same three operations in the same order with no fresh arrays: ``a w0`` goes to ``out``,
    ``b w1`` to ``b`` (overwritten), their sum to ``out``, which is returned.
    """
    if out is None:
        return a * w0 + b * w1
    np.multiply(a, w0, out=out)
    np.multiply(b, w1, out=b)
    return np.add(out, b, out=out)


def fixed_coefficients(v00: Any, v10: Any, v01: Any, v11: Any, sub_bits: int) -> tuple[Any, Any, Any, Any]:
    """The fixed filter's exact bilinear sum as a form in the second taps' weights: with F =
    ``sub_bits`` and weights ``(2^F - f, f)`` per axis, ``sum(prod(w) v)`` over the four taps (x
    fastest: (i0, j0), (i1, j0), (i0, j1), (i1, j1)) is :func:`fixed_form` of ``(c0, c1, c2, c3) =
    (2^(2F) v00, 2^F (v10 - v00), 2^F (v01 - v00), v11 - v10 - v01 + v00)``. They depend on the taps
    alone: a table of them per 2x2 block of texels serves every pixel that reads the block."""
    one = 1 << sub_bits
    return v00 * (one * one), (v10 - v00) * one, (v01 - v00) * one, v11 - v10 - v01 + v00


def fixed_form(c0: Any, c1: Any, c2: Any, c3: Any, fu: Any, fv: Any) -> Any:
    """The exact bilinear sum ``S = c0 + fu (c1 + fv c3) + fv c2`` of the fixed filter from its
    :func:`fixed_coefficients` and the weights ``fu``, ``fv`` in [0, 2^F) of the second taps; in
    [0, D 2^(2F)] for taps in [0, D]. Ring operations alone, so it holds modulo 2^64 too (two
    channels packed in one int64 word give the two sums, as long as each fits its lane)."""
    return c0 + fu * (c1 + fv * c3) + fv * c2


def ratio_terms(s: Any, d: Any, k: int, frac_bits: int) -> tuple[Any, Any]:
    """(numerator, denominator) of ``floor(s 2^frac_bits / (d 2^k) + 1/2)``, the fixed filter's one
    rounding (round half up, exact integers): ``(2 s 2^a + d) / (2 d)`` for ``a = frac_bits - k >= 0``,
    else ``(s + d 2^(-a-1)) / (d 2^-a)`` (the common powers of two cancelled, so intermediates stay
    small). The numerator is affine in ``s``: ``d = 0`` gives its linear part."""
    a = frac_bits - k
    if a >= 0:
        return (s << (a + 1)) + d, 2 * d
    return s + (d << (-a - 1)), d << (-a)


def pair_slot(i0: Any, n: int, mode: int) -> Any:
    """The first tap ``i0`` of a linear tap pair reduced to the smallest range that still gives every
    pair: :func:`address` of ``slot`` and ``slot + 1`` are those of ``i0`` and ``i0 + 1`` (wrap: ``i0
    mod n``; mirror: ``i0 mod 2n``; clamp, mirroronce, border: ``i0`` clipped to :func:`slot_range`,
    beyond which both taps read the same edge texel, or the border). What a per-block table is
    indexed by."""
    if mode == 0:
        return i0 & (n - 1) if n & (n - 1) == 0 else i0 % n
    if mode == 1:
        return i0 & (2 * n - 1) if n & (n - 1) == 0 else i0 % (2 * n)
    count, lo = slot_range(n, mode)
    return clip(i0, lo, lo + count - 1)


def slot_range(n: int, mode: int) -> tuple[int, int]:
    """(count, lo): the values of :func:`pair_slot` on an axis of ``n`` texels are lo..lo+count-1."""
    if mode == 0:
        return n, 0
    if mode == 1:
        return 2 * n, 0
    if mode == 2:
        return n + 1, -1
    if mode == 3:
        return 2 * n + 1, -(n + 1)
    return n + 3, -2


# -- the LOD of a quad, the mip levels and their blend ------------------------------------------

def quad_lod(tl_u: Any, tl_v: Any, tl_w: Any, tr_u: Any, tr_v: Any, tr_w: Any, bl_u: Any, bl_v: Any, bl_w: Any,
             n_u: Any, n_v: Any, n_w: Any, bias: Any) -> Any:
    """The LOD of a 2x2 quad (r200 and float models) from the coordinates of its top-left,
    top-right and bottom-left pixels and level 0's texels per axis (2-D and cube maps pass 0 for
    the third axis and its size): ``log2(max(|du/dx| n_u, |dv/dx| n_v, |dw/dx| n_w, |du/dy| n_u,
    |dv/dy| n_v, |dw/dy| n_w)) + bias`` in float64, with d/dx = top-right - top-left and d/dy =
    bottom-left - top-left (coarse derivatives). A NaN LOD (NaN coordinates) reads as ``bias``;
    zero derivatives give -inf (magnification). The maximum propagates NaN (``np.maximum``)."""
    ax = np.maximum(np.maximum(abs((tr_u - tl_u) * n_u), abs((tr_v - tl_v) * n_v)), abs((tr_w - tl_w) * n_w))
    ay = np.maximum(np.maximum(abs((bl_u - tl_u) * n_u), abs((bl_v - tl_v) * n_v)), abs((bl_w - tl_w) * n_w))
    lod = np.log2(np.maximum(ax, ay)) + bias
    return select(lod != lod, bias, lod)


def minified(lod: Any) -> Any:
    """Whether the minification filter applies (LOD > 0, unclamped), else the magnification one."""
    return lod > 0


def clamp_lod(lod: Any, lo: Any, hi: Any) -> Any:
    """The LOD clamped to the usable levels ``[lo, hi]`` (``lo`` = min(max_mip_level, levels - 1),
    ``hi`` = levels - 1), float64."""
    return clip(lod, float(lo), float(hi))


def mip_nearest(clamped: Any, round_even: int) -> Any:
    """The level of the point mip filter: ``floor(LOD + 1/2)``, or with ``round_even`` round half
    to even (SwiftShader's ``RoundInt``); int64."""
    if round_even:
        return np.int64(np.rint(clamped))
    return np.int64(np.floor(clamped + 0.5))


def mip_pair(clamped: Any, hi: Any) -> tuple[Any, Any, Any]:
    """The two levels of the linear mip filter and the weight of the second: (floor(LOD),
    min(floor(LOD) + 1, hi), frac(LOD)) as int64, int64, float64."""
    fl = np.floor(clamped)
    l0 = np.int64(fl)
    return l0, np.minimum(l0 + 1, hi), clamped - fl


def mip_weight(g: Any, lod_bits: int) -> Any:
    """The fixed filter's integer weight ``floor(g 2^B)`` of the second level (B = ``lod_bits``)."""
    return np.int64(np.floor(g * float(1 << lod_bits)))


def fixed_blend(a: Any, b: Any, gi: Any, lod_bits: int) -> Any:
    """The fixed filter's exact blend of two levels' sums, ``a (2^B - gi) + b gi`` (its
    denominator is the levels' times 2^B)."""
    return a * ((1 << lod_bits) - gi) + b * gi


__all__ = ["MODE_CODES", "BORDER", "LIM", "address", "limited", "point_index", "point_tap", "fixed_t", "fixed_taps",
           "float_t", "float_taps", "lerp", "fixed_coefficients", "fixed_form", "ratio_terms", "pair_slot",
           "slot_range", "quad_lod", "minified", "clamp_lod", "mip_nearest", "mip_pair", "mip_weight", "fixed_blend"]
