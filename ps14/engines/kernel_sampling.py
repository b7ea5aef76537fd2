"""Scalar ports, for the fused compiled kernel, of the per-pixel steps that are not arithmetic.

The arithmetic of a listing is compiled from the models' shared primitives (one definition for
both engines, see :mod:`ps14.engines.compiled`). The rest of a pixel's life -- input conversion,
texture coordinates, texkill, texdepth, the output conversion and texture sampling -- is written
in numpy form in :mod:`ps14.engines.common`, the models and :mod:`ps14.textures.sampler`, with
array idioms (``np.stack``, masks, ``nan_to_num``, row gathers, packed lanes) that have no scalar
meaning. Rewriting those modules around scalar helpers would touch the numpy engine's hot paths
(the lead's and the sampler's owners' code), so this module holds **scalar ports** instead, one
function per numpy step, each naming the function it ports. (The coordinate limit, the
``_dz``/``_dw`` divide and texdepth's ratio are not ported: they are shared steps of
:mod:`ps14.engines.common` that the compiled kernels call themselves.) Their bit-exactness is established by
``tests/test_compiled.py``: property tests over random values (NaN, infinities, signed zeros),
random textures of every supported format, random coordinates and random sampler states compare
each port, run as Python *and* compiled by numba, against the numpy function it ports.

Everything texture-specific that is not per-pixel maths (the raw and finished texel tables, the
border colour quantised to the format, the divisors) is *not* ported: :func:`stage_tables` takes it
from the numpy sampler's own pipeline objects, so the tables are the sampler's by construction.

Conventions: functions take plain scalars and arrays, and model parameters as arguments (not
constants), so one compilation serves every model variant. Coordinates reaching the samplers are
finite (``common.texture_coords`` maps NaN to 0 and limits them to +-2**20); the ports still keep
numpy's NaN rules where they are cheap.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ps14.engines.common import finite_coord

#: Scalars of the ports: Python, numpy or (compiled) numba integers and floats alike.
Int = Any
Float = Any

#: Address modes as integer codes (the kernel switches on them at run time, so one kernel serves
#: every sampler state).
MODE_CODES: dict[str, int] = {"wrap": 0, "mirror": 1, "clamp": 2, "mirroronce": 3, "border": 4}
#: Cube tie rules and zero-sign rules (``cubegeom.select_face``) as codes.
TIE_CODES: dict[str, int] = {"zyx": 0, "xyz": 1, "swiftshader": 2}
ZERO_CODES: dict[str, int] = {"positive": 0, "signbit": 1}
#: How :func:`ps14.engines.compiled.scalar_kernel` compiles this module's functions: no Python
#: zero-division checks (every divisor here is a texture size, a divisor D >= 1 or a tested
#: non-zero value), which lets LLVM inline the taps into the kernel.
NUMBA_OPTIONS: dict[str, Any] = {"error_model": "numpy"}
#: Texel-space coordinate limit of the sampler (``sampler._LIM``).
LIM = float(2 ** 31)


# ---------------------------------------------------------------------------------------------
# inputs, coordinates, texkill, texdepth, output
# ---------------------------------------------------------------------------------------------

def input_t(x: Float) -> Float:
    """A t# component: ``common.texcoord_input`` of one value (the float32 interpolant, widened,
    made finite by the shared ``common.finite_coord``)."""
    return finite_coord(np.float64(np.float32(x)))


def nan_zero(x: Any) -> Any:
    """``np.nan_to_num(x, nan=0.0)`` for a value that is then clipped to a finite range (the
    infinities it would map to the largest float clip to the same bound)."""
    return 0.0 if x != x else x


def clip_twin(x: Any, lo: Any, hi: Any) -> Any:
    """numpy 2's ``np.clip`` on one value (``compiled._clip_scalar``: -0.0 and NaN pass through)."""
    t = lo if x < lo else x
    return hi if t > hi else t


def expand8(v: Int, mode: Int, frac_bits: Int) -> Int:
    """``fixed.expand_unorm8`` (mode 0 ``round``, 1 ``replicate``)."""
    if mode == 0:
        return ((v << (frac_bits + 1)) + 255) // 510
    return (v * 257) >> (16 - frac_bits)


def rne(x: Float) -> Int:
    """``fixed.rne``: round half to even, to int64."""
    return np.int64(np.rint(x))


def fx_color(v: Float, bits: Int, one: Int, mode: Int, frac_bits: Int) -> Int:
    """``R200.color`` (``bits`` 0 for ``color_bits=None``, ``mode`` the texel_expand code)."""
    x = clip_twin(nan_zero(v), 0.0, 1.0)
    if bits == 0:
        return rne(x * one)
    levels = (1 << bits) - 1
    u8 = np.int64(math.floor(x * levels + 0.5))
    if bits == 8:
        return expand8(u8, mode, frac_bits)
    return rne(u8 * (one / levels))


def fx_texcoord(t: Float, one: Int, qmin: Int, qmax: Int, wrap: bool, span: Int) -> Int:
    """``R200.texcoord`` (``wrap``: ``texcrd_clamp == "wrap"`` with period ``span``, else ``saturate``)."""
    scaled = t * one
    if wrap:
        if scaled != scaled or scaled == math.inf or scaled == -math.inf:
            scaled = 0.0
        q = rne(scaled % span)
        return q - span if q > qmax else q
    if scaled != scaled:
        scaled = 0.0
    return rne(clip_twin(scaled, float(qmin), float(qmax)))


def fx_coord(q: Int, scale: Int) -> Float:
    """``R200.coord``: a register as a dependent-read coordinate."""
    return np.float64(q) / scale


def fx_to_float(q: Int, one: Int) -> Float:
    """``R200.to_float``."""
    return np.float64(q) / one


def negative(x: Any) -> bool:
    """``NumberModel.negative`` and t#'s test in ``common.kill_mask``: strictly below zero."""
    return x < 0


def fx_output(q: Int, one: Int, add: Int, frac_bits: Int) -> tuple[Float, Int]:
    """``R200.output`` of one component: (colour, byte)."""
    c = clip_twin(q, 0, one)
    return np.float64(c) / one, np.uint8((255 * c + add) >> frac_bits)


def fl_output(r: Float) -> tuple[Float, Int]:
    """``FloatModel.output`` of one component: (colour, byte)."""
    x = clip_twin(nan_zero(np.float64(r)), 0.0, 1.0)
    return x, np.uint8(math.floor(x * 255 + 0.5))


# ---------------------------------------------------------------------------------------------
# sampling (ports of sampler.address, sampler._Axis, cubegeom.select_face and the level filters)
# ---------------------------------------------------------------------------------------------

def address(i: Int, n: Int, mode: Int) -> tuple[Int, bool]:
    """``sampler.address`` of one tap index: (in-range index, outside the texture under border)."""
    if mode == 0:
        return (i & (n - 1)) if n & (n - 1) == 0 else i % n, False
    if mode == 2:
        return min(max(i, 0), n - 1), False
    if mode == 1:
        m = i % (2 * n)
        return (m if m < n else 2 * n - 1 - m), False
    if mode == 3:
        return min(max(i if i >= 0 else -1 - i, 0), n - 1), False
    return min(max(i, 0), n - 1), (i < 0) or (i >= n)


def _fmax_fmin(s: Float, lim: Float) -> Float:
    """``np.fmin(np.fmax(s, -lim), lim)``: NaN becomes ``-lim``."""
    s = s if s >= -lim else -lim
    return lim if s > lim else s


def axis_point(x: Float, n: Int, mode: Int) -> tuple[Int, bool]:
    """``sampler._Axis`` for a point tap: index ``floor(x n)``, addressed."""
    s = _fmax_fmin(x * n, LIM)
    return address(np.int64(math.floor(s)), n, mode)


def axis_fixed(x: Float, n: Int, mode: Int, sub_bits: Int) -> tuple[Int, bool, Int, bool, Int]:
    """``sampler._Axis`` for linear taps with ``sub_bits`` F: (i0, border0, i1, border1, weight
    fraction ``floor(frac(x n - 1/2) 2^F)``), from one ``t = floor(x (n 2^F) - 2^(F-1))``."""
    one = 1 << sub_bits
    s = x * float(n * one)
    s -= float(one // 2) if sub_bits else 0.5
    t = np.int64(math.floor(_fmax_fmin(s, LIM * one)))
    i0 = t >> sub_bits
    a0, b0 = address(i0, n, mode)
    a1, b1 = address(i0 + 1, n, mode)
    return a0, b0, a1, b1, t & (one - 1)


def axis_float(x: Float, n: Int, mode: Int) -> tuple[Int, bool, Int, bool, Float]:
    """``sampler._Axis`` for linear taps of the float filter: (i0, border0, i1, border1, frac)."""
    s = _fmax_fmin(x * n - 0.5, LIM)
    f = math.floor(s)
    i0 = np.int64(f)
    a0, b0 = address(i0, n, mode)
    a1, b1 = address(i0 + 1, n, mode)
    return a0, b0, a1, b1, s - f


def select_face(x: Float, y: Float, z: Float, tie: Int, zero_sign: Int) -> tuple[Int, Float, Float]:
    """``cubegeom.select_face`` of one finite vector: (face, s, t); ``tie`` and ``zero_sign`` codes."""
    ax, ay, az = abs(x), abs(y), abs(z)
    none = False
    if tie == 0:
        zmaj = az >= ax and az >= ay
        ymaj = (not zmaj) and ay >= ax
        xmaj = not zmaj and not ymaj
    elif tie == 1:
        xmaj = ax >= ay and ax >= az
        ymaj = (not xmaj) and ay >= az
        zmaj = not xmaj and not ymaj
    else:
        xmaj = ax > ay and ax >= az
        ymaj = ay > az and ay >= ax
        zmaj = az > ax and az >= ay
        none = not (xmaj or ymaj or zmaj)
        xmaj = xmaj or none
        ymaj = ymaj and not xmaj
        zmaj = zmaj and not xmaj and not ymaj
    m = x if xmaj else (y if ymaj else z)
    ma = abs(m)
    neg = (math.copysign(1.0, m) < 0) if zero_sign == 1 else m < 0
    face = (1 if neg else 0) | (2 if ymaj else 0) | (4 if zmaj else 0)
    if none:
        face = 0
    sc = z if xmaj else x
    if (xmaj and not neg) or (zmaj and neg):
        sc = -sc
    tc = z if ymaj else y
    if not (ymaj and not neg):
        tc = -tc
    if none and neg:
        sc = -sc
    if not ma > 0:
        return face, 0.5, 0.5
    s = sc / ma
    t = tc / ma
    return face, (s + 1.0) * 0.5, (t + 1.0) * 0.5


def round_ratio(s: Int, d: Int, k: Int, frac_bits: Int) -> Int:
    """``sampler.round_ratio`` of one channel: ``floor(s 2^frac_bits / (d 2^k) + 1/2)`` exactly."""
    a = frac_bits - k
    if a >= 0:
        return ((s << (a + 1)) + d) // (2 * d)
    return (2 * s + (d << (-a))) // (d << (1 - a))


def round_magic(s: Int, d: Int, k: Int, frac_bits: Int, m: Int, sh: Int) -> Int:
    """:func:`round_ratio` with the floor division done as ``(num m) >> sh`` when ``m`` is non-zero
    (:func:`stage_tables` gives ``m, sh`` only where ``sampler._magic`` proves them exact for every
    numerator the texture can produce); a 64-bit division costs more than the rest of a tap."""
    if m == 0:
        return round_ratio(s, d, k, frac_bits)
    a = frac_bits - k
    num = ((s << (a + 1)) + d) if a >= 0 else (2 * s + (d << (-a)))
    return (num * m) >> sh


def fixed_level(tab: Any, border: Any, dv: Any, base: Int, n0: Int, n1: Int, m0: Int, m1: Int,
                linear: bool, sub_bits: Int, frac_bits: Int, u: Float, v: Float) -> tuple[Int, Int, Int, Int]:
    """``sampler._Fixed`` on one 2-D level (or cube face at texel offset ``base``), finished.

    Point: ``tab`` is the sampler's finished q table (``_Fixed._point_table``, border colour in its
    last row). Linear: ``tab`` holds the raw texels (``_Fixed._texels``), ``border`` the raw border
    colour and ``dv`` (3, 4): the divisors and each channel's division magic (:func:`round_magic`);
    ``S = sum(w_u w_v v)`` exactly, then one ``round_ratio``.
    """
    if not linear:
        i, bi = axis_point(u, n0, m0)
        j, bj = axis_point(v, n1, m1)
        k = tab.shape[0] - 1 if (bi or bj) else base + j * n0 + i
        return np.int64(tab[k, 0]), np.int64(tab[k, 1]), np.int64(tab[k, 2]), np.int64(tab[k, 3])
    i0, bi0, i1, bi1, fu = axis_fixed(u, n0, m0, sub_bits)
    j0, bj0, j1, bj1, fv = axis_fixed(v, n1, m1, sub_bits)
    one = np.int64(1) << sub_bits
    wu0, wv0 = one - fu, one - fv
    s0 = s1 = s2 = s3 = np.int64(0)
    for tap in range(4):
        ii = i1 if tap & 1 else i0
        jj = j1 if tap & 2 else j0
        out = (bi1 if tap & 1 else bi0) or (bj1 if tap & 2 else bj0)
        w = (fu if tap & 1 else wu0) * (fv if tap & 2 else wv0)
        if out:
            s0 += w * np.int64(border[0])
            s1 += w * np.int64(border[1])
            s2 += w * np.int64(border[2])
            s3 += w * np.int64(border[3])
        else:
            k = base + jj * n0 + ii
            s0 += w * np.int64(tab[k, 0])
            s1 += w * np.int64(tab[k, 1])
            s2 += w * np.int64(tab[k, 2])
            s3 += w * np.int64(tab[k, 3])
    kk = 2 * sub_bits
    return (round_magic(s0, dv[0, 0], kk, frac_bits, dv[1, 0], dv[2, 0]),
            round_magic(s1, dv[0, 1], kk, frac_bits, dv[1, 1], dv[2, 1]),
            round_magic(s2, dv[0, 2], kk, frac_bits, dv[1, 2], dv[2, 2]),
            round_magic(s3, dv[0, 3], kk, frac_bits, dv[1, 3], dv[2, 3]))


def float_level(tab: Any, border: Any, base: Int, n0: Int, n1: Int, m0: Int, m1: Int, linear: bool,
                u: Float, v: Float) -> tuple[Any, Any, Any, Any]:
    """``sampler._Float`` on one 2-D level (or cube face at ``base``): texel values and weights in
    the table's dtype (the model's), lerp along u, then v (``_lerp_reduce``)."""
    if not linear:
        i, bi = axis_point(u, n0, m0)
        j, bj = axis_point(v, n1, m1)
        if bi or bj:
            return border[0], border[1], border[2], border[3]
        k = base + j * n0 + i
        return tab[k, 0], tab[k, 1], tab[k, 2], tab[k, 3]
    i0, bi0, i1, bi1, fu = axis_float(u, n0, m0)
    j0, bj0, j1, bj1, fv = axis_float(v, n1, m1)
    one = tab.dtype.type(1.0)
    wu1 = tab.dtype.type(fu)
    wv1 = tab.dtype.type(fv)
    wu0 = one - wu1
    wv0 = one - wv1
    k00, k10, k01, k11 = base + j0 * n0 + i0, base + j0 * n0 + i1, base + j1 * n0 + i0, base + j1 * n0 + i1
    o00, o10, o01, o11 = bi0 or bj0, bi1 or bj0, bi0 or bj1, bi1 or bj1
    return (_bilerp(tab, border, 0, k00, k10, k01, k11, o00, o10, o01, o11, wu0, wu1, wv0, wv1),
            _bilerp(tab, border, 1, k00, k10, k01, k11, o00, o10, o01, o11, wu0, wu1, wv0, wv1),
            _bilerp(tab, border, 2, k00, k10, k01, k11, o00, o10, o01, o11, wu0, wu1, wv0, wv1),
            _bilerp(tab, border, 3, k00, k10, k01, k11, o00, o10, o01, o11, wu0, wu1, wv0, wv1))


def _bilerp(tab: Any, border: Any, c: Int, k00: Int, k10: Int, k01: Int, k11: Int, o00: bool, o10: bool,
            o01: bool, o11: bool, wu0: Any, wu1: Any, wv0: Any, wv1: Any) -> Any:
    """One channel of ``_lerp_reduce`` over the taps (x fastest), border taps replaced."""
    t00 = border[c] if o00 else tab[k00, c]
    t10 = border[c] if o10 else tab[k10, c]
    t01 = border[c] if o01 else tab[k01, c]
    t11 = border[c] if o11 else tab[k11, c]
    r0 = t00 * wu0 + t10 * wu1
    r1 = t01 * wu0 + t11 * wu1
    return r0 * wv0 + r1 * wv1


def fixed_2d(tab: Any, border: Any, dv: Any, p: Any, u: Float, v: Float) -> tuple[Int, Int, Int, Int]:
    """A 2-D texld of the fixed filter; ``p`` = :func:`stage_params`."""
    return fixed_level(tab, border, dv, 0, p[0], p[1], p[2], p[3], p[4] != 0, p[5], p[6], u, v)


def fixed_cube(tab: Any, border: Any, dv: Any, p: Any, x: Float, y: Float, z: Float) -> tuple[Int, Int, Int, Int]:
    """A cube texld of the fixed filter: face selection, then the face clamped at its edges."""
    face, s, t = select_face(x, y, z, p[7], p[8])
    n = p[0]
    return fixed_level(tab, border, dv, face * n * n, n, n, 2, 2, p[4] != 0, p[5], p[6], s, t)


def float_2d(tab: Any, border: Any, p: Any, u: Float, v: Float) -> tuple[Any, Any, Any, Any]:
    """A 2-D texld of the float filter."""
    return float_level(tab, border, 0, p[0], p[1], p[2], p[3], p[4] != 0, u, v)


def float_cube(tab: Any, border: Any, p: Any, x: Float, y: Float, z: Float) -> tuple[Any, Any, Any, Any]:
    """A cube texld of the float filter."""
    face, s, t = select_face(x, y, z, p[7], p[8])
    n = p[0]
    return float_level(tab, border, face * n * n, n, n, 2, 2, p[4] != 0, s, t)


# ---------------------------------------------------------------------------------------------
# what a stage hands the kernel (taken from the numpy sampler's own pipeline objects)
# ---------------------------------------------------------------------------------------------

def effective_state(tex: Any, state: Any) -> Any:
    """The sampler state ``sampler.sample`` uses: the stage's, else the texture's default."""
    return tex.sampler if state is None else state


def stage_supported(tex: Any, state: Any, model: Any) -> bool:
    """Whether the fused kernel samples this stage: 2-D or cube, no LOD needed (one level or no
    mip filter, and min == mag, exactly ``sampler.sample``'s ``lod = 0.0`` case), and a format the
    model's in-kernel filter handles (fixed: integer formats; float: every format)."""
    st = effective_state(tex, state)
    if tex.kind not in ("2d", "cube"):
        return False
    if not ((st.mip_filter == "none" or len(tex.levels) == 1) and st.min_filter == st.mag_filter):
        return False
    if model.filter_kind == "fixed":
        return not tex.info.is_float
    return model.filter_kind == "float"


def stage_params(tex: Any, state: Any, model: Any) -> np.ndarray:
    """The int64 parameter vector of a stage: n_u, n_v, mode_u, mode_v, linear, F, frac_bits, tie,
    zero sign (the kernel reads them at run time)."""
    st = effective_state(tex, state)
    shp = tex.levels[0].shape
    modes = ("clamp", "clamp") if tex.kind == "cube" else (st.address_u, st.address_v)
    return np.array([shp[-2], shp[-3], MODE_CODES[modes[0]], MODE_CODES[modes[1]],
                     int(st.mag_filter == "linear"), int(getattr(model, "subtexel_bits", 8)),
                     int(getattr(model, "frac_bits", 12)), TIE_CODES[st.cube_tie],
                     ZERO_CODES[st.cube_zero_sign]], dtype=np.int64)


def stage_tables(tex: Any, state: Any, model: Any) -> tuple[np.ndarray, ...]:
    """The arrays of a stage, from the numpy sampler's pipeline (so they are its tables):
    fixed: (table, raw border, divisors); float: (texel values in the model dtype, border).
    Kept in the texture's cache, as the sampler keeps its own tables (a frame asks several times)."""
    st = effective_state(tex, state)
    key = ("kernel_stage_tables", model, st)
    got = tex._cache.get(key)
    if got is None:
        got = tex._cache[key] = _stage_tables(tex, st, model)
    return got


def _stage_tables(tex: Any, st: Any, model: Any) -> tuple[np.ndarray, ...]:
    from ps14.textures import sampler

    linear = st.mag_filter == "linear"
    if model.filter_kind == "fixed":
        pipe = sampler._Fixed(tex, model, st)
        tab = pipe._texels(0) if linear else pipe._point_table(0)
        dv = np.zeros((3, 4), dtype=np.int64)
        dv[0] = pipe.D
        if not tex.info.signed:
            # Unsigned sums: 0 <= S <= D 2^k (raw texels and the border are at most D, the weights
            # sum to 2^k), so the numerator of round_ratio is bounded and sampler._magic applies.
            k = 2 * pipe.F
            a = pipe.frac_bits - k
            for c in range(4):
                d = int(pipe.D[c])
                num_max, den = ((d << k << (a + 1)) + d, 2 * d) if a >= 0 else \
                    (2 * (d << k) + (d << (-a)), d << (1 - a))
                magic = sampler._magic(num_max, den)
                if magic is not None and num_max * magic[0] < 2 ** 63:  # int64 products in the kernel
                    dv[1, c], dv[2, c] = magic
        return np.ascontiguousarray(tab), np.ascontiguousarray(pipe.border, dtype=np.int64), dv
    fpipe = sampler._Float(tex, model, st)
    return np.ascontiguousarray(fpipe._texels(0)), np.ascontiguousarray(fpipe.border)


__all__ = ["MODE_CODES", "TIE_CODES", "ZERO_CODES", "stage_supported", "stage_params", "stage_tables",
           "select_face", "address", "fixed_2d", "fixed_cube", "float_2d", "float_cube"]


# ---------------------------------------------------------------------------------------------
# the ports above as straight-line source, specialised per stage (what the fused kernel inlines)
# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class StageSpec:
    """What is fixed per bound stage in a frame, as compile-time constants of the fused kernel:
    the parameters of :func:`stage_params` and the divisors and division magic of
    :func:`stage_tables` (``dv``: per channel ``(D, m, sh)``), the table's row count and dtype.
    Texel data and the border colour stay run-time arguments.

    ``packed``: the kernel reads the table as one uint32 per texel (:func:`kernel_tables`; raw
    8-bit channels, little-endian, so channel c is bits 8c..8c+7): one load per bilinear tap
    instead of four."""

    kind: str
    fixed: bool
    linear: bool
    n0: int
    n1: int
    mode_u: int
    mode_v: int
    sub_bits: int
    frac_bits: int
    tie: int
    zero: int
    dv: tuple[tuple[int, int, int], ...]
    rows: int
    dtype: str
    packed: bool = False


def _packable(tab: np.ndarray, fixed: bool, linear: bool) -> bool:
    """Whether the kernel reads ``tab`` packed (see :attr:`StageSpec.packed`): the raw 8-bit
    unsigned texels of the fixed bilinear filter."""
    return fixed and linear and tab.dtype == np.uint8 and tab.ndim == 2 and tab.shape[1] == 4


def stage_spec(tex: Any, state: Any, model: Any, tables: tuple[np.ndarray, ...] | None = None) -> StageSpec:
    """The :class:`StageSpec` of a stage (``tables``: :func:`stage_tables`, computed if not given),
    kept in the texture's cache."""
    key = ("kernel_stage_spec", model, effective_state(tex, state))
    got = tex._cache.get(key)
    if got is None:
        got = tex._cache[key] = _stage_spec(tex, state, model, tables)
    return got


def _stage_spec(tex: Any, state: Any, model: Any, tables: tuple[np.ndarray, ...] | None) -> StageSpec:
    p = [int(v) for v in stage_params(tex, state, model)]
    tabs = stage_tables(tex, state, model) if tables is None else tables
    fixed = model.filter_kind == "fixed"
    dv = tuple((int(tabs[2][0, c]), int(tabs[2][1, c]), int(tabs[2][2, c])) for c in range(4)) if fixed else ()
    return StageSpec(tex.kind, fixed, p[4] != 0, p[0], p[1], p[2], p[3], p[5], p[6], p[7], p[8], dv,
                     int(tabs[0].shape[0]), tabs[0].dtype.name, _packable(tabs[0], fixed, p[4] != 0))


def kernel_tables(spec: StageSpec, tables: tuple[np.ndarray, ...]) -> tuple[np.ndarray, np.ndarray]:
    """The (texel table, border) arguments of a stage as the fused kernel reads them: the
    :func:`stage_tables` arrays, the table as (rows,) uint32 when ``spec.packed`` (a view when
    the data is 4-byte aligned, else an aligned copy), a float32 table widened to float64."""
    tab = tables[0]
    if not spec.fixed and tab.dtype == np.float32:
        # Widened exactly: the kernel keeps gathered texels in float64 scratch until the
        # arithmetic rounds them back (exactly), so a float64 table saves a conversion per load.
        tab = tab.astype(np.float64)
    if spec.packed:
        tab = np.ascontiguousarray(tab)
        if tab.ctypes.data % 4:
            tab = tab.copy()  # numpy's allocations are aligned; a view into a byte buffer may not be
        tab = tab.view("<u4").reshape(tab.shape[0])
    return tab, tables[1]


def _address_src(i: str, n: int, mode: int) -> tuple[str, str]:
    """:func:`address` of index expression ``i`` (a name) as (index, border) source expressions."""
    if mode == 0:
        return (f"({i} & {n - 1})" if n & (n - 1) == 0 else f"({i} % {n})"), "False"
    if mode == 2:
        return f"min(max({i}, 0), {n - 1})", "False"
    if mode == 1:
        m = f"({i} % {2 * n})"
        return f"({m} if {m} < {n} else {2 * n - 1} - {m})", "False"
    if mode == 3:
        return f"min(max({i} if {i} >= 0 else -1 - {i}, 0), {n - 1})", "False"
    return f"min(max({i}, 0), {n - 1})", f"(({i} < 0) or ({i} >= {n}))"


def ix(k: str) -> str:
    """A table index as the kernel writes it: unsigned, so numba adds no negative-index
    wraparound (the indices are in [0, rows) by construction, see :class:`SampleEmitter`)."""
    return f"np.uint64({k})"


def _flt(x: float) -> str:
    """A float64 literal that reads back exactly."""
    return repr(float(x)) if float(x).is_integer() and abs(x) < 2 ** 53 else f"float.fromhex({float(x).hex()!r})"


class SampleEmitter:
    """Source lines of one texld of a :class:`StageSpec` (the ports :func:`fixed_2d`,
    :func:`fixed_cube`, :func:`float_2d`, :func:`float_cube` written out, every branch on a
    per-stage constant taken at generation time). Names start with ``prefix``; ``tab`` is the
    table argument (:func:`kernel_tables`), ``border`` the names of the four border values
    (hoisted out of the loop: int64 for the fixed filter, the model dtype for the float one).

    Every name gets its numpy dtype in ``types``, and the lines that read the texel table
    (``name = tab[k]`` and nothing else: the *gathers*) are listed in ``gathers``: the fused
    kernel runs gathers in loops of their own, so that the arithmetic around them vectorizes.
    Indices reaching a gather are in range by construction (addressing clamps, wraps or
    mirrors them, and a border tap reads a clamped texel whose value is then replaced)."""

    def __init__(self, spec: StageSpec, prefix: str, tab: str, border: list[str]):
        self.spec, self.p, self.tab, self.border = spec, prefix, tab, border
        self.lines: list[str] = []
        self.types: dict[str, str] = {}
        self.gathers: set[str] = set()
        #: int64 names whose values fit 32 bits (``compiled.Emitter.narrow``), bound by bound:
        #: tap addresses and table indices lie in [0, rows) and face numbers in [0, 6); fixed
        #: weight fractions in [0, 2^F), weights in [0, 2^(2F)]; a fixed result
        #: round(S 2^b / (D 2^(2F))) with |S| <= D 2^(2F) (|texel| <= D, the weights sum to
        #: 2^(2F)) lies in [-2^b, 2^b]; texels are the table's own integer dtype.
        self.narrow: dict[str, str] = {}
        small = spec.rows < 2 ** 31 and 2 * spec.sub_bits <= 30 and spec.frac_bits <= 29
        self._n32 = "int32" if small else None

    def put(self, name: str, src: str, dtype: str, narrow: str | None = None) -> str:
        full = f"{self.p}{name}"
        self.lines.append(f"{full} = {src}")
        self.types[full] = dtype
        if narrow is not None:
            self.narrow[full] = narrow
        return full

    def gather(self, name: str, src: str, dtype: str, narrow: str | None = None) -> str:
        full = self.put(name, src, dtype, narrow)
        self.gathers.add(full)
        return full

    def _texel_narrow(self) -> str | None:
        """How a texel of the (unpacked) fixed table fits 32 bits, by its dtype."""
        dt = np.dtype(self.spec.dtype)
        if dt.kind == "u" and dt.itemsize == 4:
            return "uint32"
        return "int32" if dt.kind in "iu" and dt.itemsize <= 4 else None

    def sample(self, coords: list[str]) -> list[str]:
        sp = self.spec
        if sp.kind == "cube":
            face, s, t = self.select_face(*coords[:3])
            base = self.put("base", f"{face} * {sp.n0 * sp.n0}", "int64", self._n32)
            return self.level(base, sp.n0, sp.n0, 2, 2, s, t)
        return self.level(None, sp.n0, sp.n1, sp.mode_u, sp.mode_v, coords[0], coords[1])

    def select_face(self, x: str, y: str, z: str) -> tuple[str, str, str]:
        sp = self.spec

        def put(name: str, src: str) -> str:  # booleans and float64 coordinates
            return self.put(name, src, "float64" if name in ("ax", "ay", "az", "m", "ma") else "bool")

        ax, ay, az = put("ax", f"abs({x})"), put("ay", f"abs({y})"), put("az", f"abs({z})")
        xmaj, ymaj, zmaj, none = self.major_axis(ax, ay, az)
        m = put("m", f"{x} if {xmaj} else ({y} if {ymaj} else {z})")
        ma = put("ma", f"abs({m})")
        neg = put("neg", f"math.copysign(1.0, {m}) < 0" if sp.zero == 1 else f"{m} < 0")
        f64 = "float64"
        face = self.put("face", f"(1 if {neg} else 0) | (2 if {ymaj} else 0) | (4 if {zmaj} else 0)", "int64", "int32")
        if none != "False":
            face = self.put("face0", f"0 if {none} else {face}", "int64", "int32")
        sc = self.put("sc0", f"{z} if {xmaj} else {x}", f64)
        sc = self.put("sc1", f"-{sc} if ({xmaj} and not {neg}) or ({zmaj} and {neg}) else {sc}", f64)
        tc = self.put("tc0", f"{z} if {ymaj} else {y}", f64)
        tc = self.put("tc1", f"{tc} if ({ymaj} and not {neg}) else -{tc}", f64)
        if none != "False":
            sc = self.put("sc2", f"-{sc} if {none} and {neg} else {sc}", f64)
        s = self.put("fs", f"(({sc} / {ma}) + 1.0) * 0.5 if {ma} > 0 else 0.5", f64)
        t = self.put("ft", f"(({tc} / {ma}) + 1.0) * 0.5 if {ma} > 0 else 0.5", f64)
        return face, s, t

    def major_axis(self, ax: str, ay: str, az: str) -> tuple[str, str, str, str]:
        """``cubegeom.select_face``'s choice of major axis under the stage's tie rule, from the names
        of |x|, |y|, |z|: the names of the booleans (xmaj, ymaj, zmaj, none), ``none`` being the
        SwiftShader rule's no-strict-maximum case ("False" under the other rules)."""

        def put(name: str, src: str) -> str:
            return self.put(name, src, "bool")

        none = "False"
        if self.spec.tie == 0:
            zmaj = put("zmaj", f"{az} >= {ax} and {az} >= {ay}")
            ymaj = put("ymaj", f"(not {zmaj}) and {ay} >= {ax}")
            xmaj = put("xmaj", f"not {zmaj} and not {ymaj}")
        elif self.spec.tie == 1:
            xmaj = put("xmaj", f"{ax} >= {ay} and {ax} >= {az}")
            ymaj = put("ymaj", f"(not {xmaj}) and {ay} >= {az}")
            zmaj = put("zmaj", f"not {xmaj} and not {ymaj}")
        else:
            xm = put("xm", f"{ax} > {ay} and {ax} >= {az}")
            ym = put("ym", f"{ay} > {az} and {ay} >= {ax}")
            zm = put("zm", f"{az} > {ax} and {az} >= {ay}")
            none = put("none", f"not ({xm} or {ym} or {zm})")
            xmaj = put("xmaj", f"{xm} or {none}")
            ymaj = put("ymaj", f"{ym} and not {xmaj}")
            zmaj = put("zmaj", f"{zm} and not {xmaj} and not {ymaj}")
        return xmaj, ymaj, zmaj, none

    def _clamp_lim(self, name: str, src: str, lim: float) -> str:
        """``_fmax_fmin(src, lim)``."""
        s = self.put(name, src, "float64")
        s = self.put(name + "a", f"{s} if {s} >= {_flt(-lim)} else {_flt(-lim)}", "float64")
        return self.put(name + "b", f"{_flt(lim)} if {s} > {_flt(lim)} else {s}", "float64")

    def _index(self, base: str | None, j: str, n0: int, i: str) -> str:
        return f"{base} + {j} * {n0} + {i}" if base is not None else f"{j} * {n0} + {i}"

    def level(self, base: str | None, n0: int, n1: int, m0: int, m1: int, u: str, v: str) -> list[str]:
        sp, put, tab, bo, n32 = self.spec, self.put, self.tab, self.border, self._n32
        i64 = "int64"
        if not sp.linear:
            # axis_point per axis, then one table row (the border row / colour where outside)
            idx = []
            for ax, (x, n, mode) in enumerate(((u, n0, m0), (v, n1, m1))):
                s = self._clamp_lim(f"ps{ax}", f"{x} * {n}", LIM)
                i = put(f"pi{ax}", f"np.int64(math.floor({s}))", i64)
                a, b = _address_src(i, n, mode)
                idx.append((put(f"pa{ax}", a, i64, n32), put(f"pb{ax}", b, "bool") if b != "False" else "False"))
            (i, bi), (j, bj) = idx
            out = "False" if bi == "False" and bj == "False" else put("po", f"{bi} or {bj}", "bool")
            k = self._index(base, j, n0, i)
            if sp.fixed:
                k = put("pk", k if out == "False" else f"{sp.rows - 1} if {out} else {k}", i64, n32)
                return [self.gather(f"r{c}", f"np.int64({tab}[{ix(k)}, {c}])", i64, n32) for c in range(4)]
            k = put("pk", k, i64, n32)
            got = [put(f"h{c}", f"np.{sp.dtype}({self.gather(f'g{c}', f'{tab}[{ix(k)}, {c}]', 'float64')})", sp.dtype)
                   for c in range(4)]
            if out == "False":
                return got
            return [put(f"r{c}", f"{bo[c]} if {out} else {got[c]}", sp.dtype) for c in range(4)]
        taps = []
        for ax, (x, n, mode) in enumerate(((u, n0, m0), (v, n1, m1))):
            if sp.fixed:
                one = 1 << sp.sub_bits
                sub = float(one // 2) if sp.sub_bits else 0.5
                s = self._clamp_lim(f"ls{ax}", f"{x} * {_flt(float(n * one))} - {_flt(sub)}", LIM * one)
                t = put(f"lt{ax}", f"np.int64(math.floor({s}))", i64)
                i0 = put(f"li{ax}", f"{t} >> {sp.sub_bits}", i64)
                fr = put(f"lf{ax}", f"{t} & {one - 1}", i64, n32)
            else:
                s = self._clamp_lim(f"ls{ax}", f"{x} * {n} - 0.5", LIM)
                f = put(f"lfl{ax}", f"math.floor({s})", "float64")
                i0 = put(f"li{ax}", f"np.int64({f})", i64)
                fr = put(f"lf{ax}", f"{s} - {f}", "float64")
            i1 = put(f"lj{ax}", f"{i0} + 1", i64)
            a0, b0 = _address_src(i0, n, mode)
            a1, b1 = _address_src(i1, n, mode)
            taps.append((put(f"la{ax}", a0, i64, n32), put(f"lb{ax}", b0, "bool") if b0 != "False" else "False",
                         put(f"lc{ax}", a1, i64, n32), put(f"ld{ax}", b1, "bool") if b1 != "False" else "False", fr))
        (i0, bi0, i1, bi1, fu), (j0, bj0, j1, bj1, fv) = taps

        def either(a: str, b: str, name: str) -> str:
            if a == "False" and b == "False":
                return "False"
            if a == "False" or b == "False":
                return a if b == "False" else b
            return put(name, f"{a} or {b}", "bool")

        outs = [either(bi0, bj0, "o00"), either(bi1, bj0, "o10"), either(bi0, bj1, "o01"), either(bi1, bj1, "o11")]
        ks = [put(f"k{nm}", self._index(base, j, n0, i), i64, n32)
              for nm, (i, j) in zip(("00", "10", "01", "11"), ((i0, j0), (i1, j0), (i0, j1), (i1, j1)), strict=True)]
        names = ("00", "10", "01", "11")
        res = []
        if sp.fixed:
            one = 1 << sp.sub_bits
            wu0, wv0 = put("wu0", f"{one} - {fu}", i64, n32), put("wv0", f"{one} - {fv}", i64, n32)
            ws = [put("w00", f"{wu0} * {wv0}", i64, n32), put("w10", f"{fu} * {wv0}", i64, n32),
                  put("w01", f"{wu0} * {fv}", i64, n32), put("w11", f"{fu} * {fv}", i64, n32)]
            if sp.packed:
                words = [self.gather(f"g{nm}", f"np.int64({tab}[{ix(k)}])", i64, "uint32")
                         for k, nm in zip(ks, names, strict=True)]
            kk = 2 * sp.sub_bits
            sh_a = sp.frac_bits - kk
            for c in range(4):
                terms = []
                for t_, (w, k, o) in enumerate(zip(ws, ks, outs, strict=True)):
                    if sp.packed:
                        tx = f"(({words[t_]} >> {8 * c}) & 255)"
                    else:
                        tx = self.gather(f"g{names[t_]}_{c}", f"np.int64({tab}[{ix(k)}, {c}])", i64,
                                         self._texel_narrow())
                    terms.append(f"{w} * ({bo[c]} if {o} else {tx})" if o != "False" else f"{w} * {tx}")
                s_ = put(f"S{c}", " + ".join(terms), i64)
                d, m, sh = sp.dv[c]
                num = put(f"N{c}", f"({s_} << {sh_a + 1}) + {d}" if sh_a >= 0 else f"2 * {s_} + {d << (-sh_a)}", i64)
                if m == 0:
                    den = 2 * d if sh_a >= 0 else d << (1 - sh_a)
                    res.append(put(f"r{c}", f"{num} // {den}", i64, n32))
                else:
                    res.append(put(f"r{c}", f"({num} * {m}) >> {sh}", i64, n32))
            return res
        dt = f"np.{sp.dtype}"
        wu1, wv1 = put("wu1", f"{dt}({fu})", sp.dtype), put("wv1", f"{dt}({fv})", sp.dtype)
        wu0, wv0 = put("wu0", f"{dt}(1.0) - {wu1}", sp.dtype), put("wv0", f"{dt}(1.0) - {wv1}", sp.dtype)
        for c in range(4):
            tv: list[str] = []
            for k, o, nm in zip(ks, outs, names, strict=True):
                g = self.gather(f"g{nm}_{c}", f"{tab}[{ix(k)}, {c}]", "float64")
                g = put(f"h{nm}_{c}", f"{dt}({g})", sp.dtype)
                tv.append(put(f"t{nm}_{c}", f"{bo[c]} if {o} else {g}", sp.dtype) if o != "False" else g)
            r0 = put(f"u{c}", f"{tv[0]} * {wu0} + {tv[1]} * {wu1}", sp.dtype)
            r1 = put(f"v{c}", f"{tv[2]} * {wu0} + {tv[3]} * {wu1}", sp.dtype)
            res.append(put(f"r{c}", f"{r0} * {wv0} + {r1} * {wv1}", sp.dtype))
        return res
