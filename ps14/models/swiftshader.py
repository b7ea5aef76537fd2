"""The ``swiftshader`` model: SwiftShader's legacy ps_1_x fixed-point pipeline, bit for bit.

Every step below is what google/swiftshader's ``PixelPipeline.cpp``, ``SamplerCore.cpp`` and
``PixelProcessor.cpp`` (commit 103a69bd6c82) compute, as docs/models.md summarises them. ps14
claims "bit-exact to the documented model", not to a SwiftShader binary.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ps14.diagnostics import PS14Error
from ps14.isa import OpEnv, rg_result
from ps14.models.base import Array, FilterKind, KernelCall, clip, select, source_code
from ps14.models.fixed import R200, expand_unorm8

I64 = np.int64
S16_MIN, S16_MAX = -0x8000, 0x7FFF


def sat16(x: Any) -> Any:
    """Signed 16-bit saturation (``paddsw``/``psubsw``)."""
    return clip(x, S16_MIN, S16_MAX)


def wrap16(x: Any) -> Any:
    """Plain 16-bit wrap-around (what a 16-bit negate of -0x8000 gives)."""
    return ((x + 0x8000) & 0xFFFF) - 0x8000


# -- shared primitives (arrays here, one pixel's int64 scalars in the compiled engine) ------------

def sw_source(x: Any, mod: int) -> Any:
    """SwiftShader's source modifiers (``mod`` a D3DSPSM code), 16-bit saturating or wrapping."""
    if mod == 1:
        return wrap16(-x)
    if mod == 2:
        return sat16(x - 0x0800)
    if mod == 3:
        return sat16(0x0800 - x)
    if mod == 6:
        return sat16(0x1000 - x)
    if mod == 7:
        return sat16(2 * x)
    if mod == 8:
        return wrap16(-sat16(2 * x))
    if mod == 4:
        return sat16(2 * sat16(x - 0x0800))
    if mod == 5:
        return sat16(2 * sat16(0x0800 - x))
    return x  # none, _dz, _dw


def sw_lift(a: Any) -> Any:
    return a


def sw_mul(a: Any, b: Any) -> Any:
    # MulHigh, then four AddSat doublings; saturating each doubling equals saturating x16.
    return sat16((a * b >> 16) * 16)


def sw_add(x: Any, y: Any) -> Any:
    return sat16(x + y)


def sw_sub(x: Any, y: Any) -> Any:
    return sat16(x - y)


def sw_comp(a: Any) -> Any:
    return sat16(0x1000 - a)


def sw_bem_term(x: Any, k: Any) -> Any:
    """One bem product: ``MulHigh(x, M) << 4``, saturated."""
    return sat16((x * k >> 16) << 4)


def sw_finish(e: Any, shift: int, saturate: bool) -> Any:
    d = sat16(e << shift) if shift > 0 else (e >> -shift)
    if saturate:
        return clip(d, 0, 0x1000)
    return d


# -- conversions (float64 in; the float32 steps are SwiftShader's) --------------------------------

def sw_texcoord(t: Any) -> Any:
    """texcrd [4.5]: ``RoundShort4(clamp(float32(t) 0x1000, -0x8000, 0x7FFF))`` (NaN reads 0)."""
    uw = np.float32(t) * np.float32(0x1000)
    return np.int64(np.rint(clip(select(uw != uw, 0.0, uw), S16_MIN, S16_MAX)))


def sw_color(v: Any) -> Any:
    """v# [4.1]: saturated (NaN reads 0), then ``RoundShort4(float32(v) 0x1000)``."""
    x = np.float32(v)
    x = clip(select(x != x, 0.0, x), 0.0, 1.0)
    return sat16(np.int64(np.rint(x * np.float32(0x1000))))


def sw_coord(q: Any) -> Any:
    """A register as a dependent coordinate [4.5]: ``float32(q) * float32(1 / 0x0FFE)``."""
    return np.float64(np.float32(q) * np.float32(1.0 / 0x0FFE))


def sw_output16(r: Any) -> Any:
    """r0 at the output [4.7]: clamped to [0, 0x0FFF] and shifted to 16-bit UNORM."""
    return clip(r, 0, 0x0FFF) << 4


def sw_output_byte(r: Any, exact: bool) -> Any:
    """The A8R8G8B8 byte [4.7]: ``(x - (x >> 8) + 0x80) >> 8`` of :func:`sw_output16` with
    ``exact_color_rounding``, else ``x >> 8``."""
    x16 = sw_output16(r)
    u8 = (x16 - (x16 >> 8) + 0x80) >> 8 if exact else x16 >> 8
    return np.uint8(clip(u8, 0, 255))


# -- the sampler [4.6] (SamplerCore.cpp: address, offsetSample, sampleFilter, sampleQuad2D,
# sample3D), run by ps14.textures.sampler through SwiftShader.kernel_call ---------------------
#
# Coordinates go to 0.16 unsigned by truncation (sw_address); linear taps are a0 = a - 0x8000 // n
# and a1 = a + 0x8000 // n (wrap: modulo 2^16; other modes: unsigned saturation), texel index
# (a n) >> 16, weight of the a1 tap f0 = (a0 n) & 0xFFFF and of the a0 tap 0xFFFF - f0 (sw_taps);
# tap weights are MulHigh products (3-D: MulHigh(MulHigh(fu, fv), fw)) of texels widened to 16 bits
# (sw_widen), summed modulo 2^16 (sw_filter). Border-mode pixels outside the texture read the
# border colour after filtering (sw_outside); the result goes to s3.12 by channel class (sw_texel).

#: Channel classes of the 16-bit texel path: signed, 16-bit UNORM, packed R5G6B5 fields, 8-bit
#: (or narrower) UNORM.
SIGNED, UNORM16, PACKED, UNORM8 = 0, 1, 2, 3


def mulhigh(x: Any, y: Any) -> Any:
    """``MulHigh``: ``(x y) >> 16`` (floor: truncation for non-negative products)."""
    return (x * y) >> 16


def sw_i32(x: Any) -> Any:
    """float -> int32 by truncation as ``cvttps2dq``: out of range and NaN give 0x80000000."""
    return np.int64(select(abs(x) < 2.0 ** 31, x, -(2.0 ** 31)))


def sw_address(u: Any, mode: int) -> Any:
    """``SamplerCore::address``: float32 coordinates -> 0.16 unsigned in [0, 0xFFFF] (``mode``: an
    address-mode code, wrap 0, mirror 1, clamp 2, mirroronce 3, border 4). Clamp
    ``int(clamp(u, 0, 65535/65536) 65536)`` (NaN -> 0, maxps order); wrap and border
    ``int32(u 65536) & 0xFFFF``; mirror ``c ^ ((c << 15) >> 31)``; mirroronce
    ``sat16(int(|u 65536|) - 0x8000) + 0x8000``."""
    u32 = np.float64(np.float32(u))  # exact: scaling by 65536 below is exact in float32
    if mode == 2:
        return np.int64(np.fmin(np.fmax(u32, 0.0), 65535.0 / 65536.0) * 65536.0)
    if mode == 1:
        conv = sw_i32(u32 * 65536.0)
        return (conv ^ -((conv >> 16) & 1)) & 0xFFFF  # (convert << 15) >> 31 broadcasts bit 16
    if mode == 3:
        conv = sw_i32(abs(u32 * 65536.0))
        conv = ((conv - 0x8000 + 2 ** 31) & 0xFFFFFFFF) - 2 ** 31  # int32 wrap of the subtraction
        return (clip(conv, -0x8000, 0x7FFF) + 0x8000) & 0xFFFF
    return sw_i32(u32 * 65536.0) & 0xFFFF


def sw_point(a: Any, n: int) -> Any:
    """The point tap of a 0.16 coordinate on an axis of ``n`` texels."""
    return (a * n) >> 16


def sw_taps(a: Any, n: int, wrap: bool) -> tuple[Any, Any, Any]:
    """``offsetSample``: the two linear taps of a 0.16 coordinate and the weight ``f0`` of the
    second: (i0, i1, f0)."""
    half = 0x8000 // n
    if wrap:
        a0, a1 = (a - half) & 0xFFFF, (a + half) & 0xFFFF
    else:
        a0, a1 = clip(a - half, 0, 0xFFFF), clip(a + half, 0, 0xFFFF)  # (one bound of each is inert)
    a0 = a0 * n
    return a0 >> 16, (a1 * n) >> 16, a0 & 0xFFFF


def sw_filter(texels: list[Any], f0s: list[Any], cls: int) -> Any:
    """``sampleFilter``: the 2^d taps (x fastest, widened to 16 bits) with the per-axis weights
    ``f0`` of the second taps. Unsigned: ``sum(MulHigh(t, w)) mod 2^16``; 16-bit UNORM in 2-D
    SwiftShader's lerp form ``c0 - MulHigh(c0, f0) + MulHigh(c1, f0)``, along u then v; signed:
    weights ``w >> 1``, signed MulHigh, then a saturating doubling."""
    if cls == UNORM16 and len(f0s) == 2:
        fu, fv = f0s
        t = texels
        r0 = (t[0] - mulhigh(t[0], fu) + mulhigh(t[1], fu)) & 0xFFFF
        r1 = (t[2] - mulhigh(t[2], fu) + mulhigh(t[3], fu)) & 0xFFFF
        return (r0 - mulhigh(r0, fv) + mulhigh(r1, fv)) & 0xFFFF
    acc: Any = 0
    for k, v in enumerate(texels):
        w: Any = None
        for a, f0 in enumerate(f0s):
            fa = f0 if (k >> a) & 1 else 0xFFFF - f0
            w = fa if w is None else mulhigh(w, fa)
        acc = acc + mulhigh(v, w >> 1 if cls == SIGNED else w)
    if cls == SIGNED:
        return clip(2 * wrap16(acc), S16_MIN, S16_MAX)
    return acc & 0xFFFF


def sw_blend(a: Any, b: Any, g: Any, cls: int) -> Any:
    """Trilinear: ``MulHigh(c, ~t) + MulHigh(cc, t)`` with ``t = int(frac(LOD) 65536)`` (signed:
    ``t >> 1``, ``0x7FFF - (t >> 1)``, then doubled, wrapping)."""
    t = np.int64(np.floor(g * 65536.0)) & 0xFFFF
    if cls == SIGNED:
        return wrap16(2 * (mulhigh(a, 0x7FFF - (t >> 1)) + mulhigh(b, t >> 1)))
    return (mulhigh(a, 0xFFFF - t) + mulhigh(b, t)) & 0xFFFF


def sw_outside(u: Any) -> Any:
    """Whether a border-mode coordinate reads the border colour: ``not |u - 0.5| < 0.5`` in float32."""
    x = np.float32(u)
    return (abs(x - np.float32(0.5)) < np.float32(0.5)) ^ True


def sw_texel(c: Any, cls: int, k: Any) -> Any:
    """A filtered 16-bit channel to s3.12: unsigned ``c >> 4`` (so point is ``(v 257) >> 4``),
    signed ``c >> 3``, R5G6B5 ``MulHigh(c, k)`` with ``k = 0x10000000 // (D << (16 - bits))``."""
    if cls == SIGNED:
        return c >> 3
    if cls == PACKED:
        return mulhigh(c, k)
    return c >> 4


def sw_format(fmt: Any) -> tuple[int, Any, Any]:
    """A texel format's channel class, R5G6B5's per-channel ``k`` of :func:`sw_texel` and the
    channel bits (``fmt``: a :class:`ps14.textures.formats.TexelFormat`)."""
    bits = np.array(fmt.bits)
    cls = SIGNED if fmt.signed else UNORM16 if max(fmt.bits) > 8 else PACKED if fmt.name == "R5G6B5" else UNORM8
    k = np.array([0x10000000 // (((1 << int(b)) - 1) << (16 - int(b))) if b else 0 for b in bits], dtype=I64)
    return cls, k, bits


def sw_border(color: Any, cls: int) -> Any:
    """The border colour as filtered 16-bit channels: ``floor(c 65535 + 0.5)`` (signed ``>> 1``)."""
    bc = np.floor(np.asarray(color, dtype=np.float64) * 65535 + 0.5).astype(I64)
    return bc >> 1 if cls == SIGNED else bc


def sw_defaults(q: Any, fmt: Any) -> Any:
    """Channels the format lacks read 0x1000 (A8's RGB: 0), in place of the (P, 4) ``q``."""
    for ch in range(4):
        if not fmt.present[ch]:
            q[:, ch] = 0 if (tuple(fmt.source) == ("A",) and ch < 3) else 0x1000
    return q


def sw_widen(v: Any, cls: int, bits: Any, signed16: bool) -> Any:
    """Raw texel channels widened to 16 bits (a table step, per texture): 8-bit (and narrower,
    their bits replicated to 8 first, as a conversion to A8R8G8B8) ``v 257``; signed 8-bit the
    byte in both halves of a signed short; R5G6B5 ``v << (16 - bits)``; 16-bit as they are."""
    v = np.asarray(v, dtype=I64)
    if cls == SIGNED:
        return v if signed16 else v * 256 + (v & 0xFF)
    if cls == UNORM16:
        return v
    if cls == PACKED:
        return v << (16 - bits)
    wide = v.copy()
    for c in np.flatnonzero(bits < 8):
        n, out, have = int(bits[c]), np.zeros_like(v[:, c]), 0
        while have < 8:
            out, have = (out << n) | v[:, c], have + n
        wide[:, c] = out >> (have - 8)
    return wide * 257


@dataclass(frozen=True)
class SwiftShader(R200):
    """SwiftShader's Short4 pipeline: 0x1000 = 1.0, saturating 16-bit adds at every step.

    Attributes (anchors in SwiftShader's sources, the brackets naming the part: [4.1] input
    conversion in ``PixelProcessor.cpp``/``PixelPipeline.cpp``, [4.3] arithmetic and [4.4] modifiers
    in ``PixelPipeline.cpp``, [4.5] coordinates, [4.6] texels in ``SamplerCore.cpp``, [4.7] output)
    ----------
    constants: ``iround(4095 * clamp(c, -1, 1))`` with ``iround(x) = floor(x + 0.5)``, so 1.0 is
        0x0FFF [4.1]. Bump matrix ``iround(4095 * m)``, no clamp but 16-bit [4.1].
    colours: ``RoundShort4(v * 0x1000)``: RNE and saturation [4.1]; v# are saturated first (D3D).
    texels: ``(v * 257) >> 4`` [4.6]; signed components ``>> 3`` of the 16-bit replicated value.
    snorm: ``d3d10`` only: the model's sampler widens signed codes by its own rule (:func:`sw_widen`),
        which decodes neither of :class:`~ps14.models.base.NumberModel`'s rules; ``d3d9`` is an error.
    mul: ``MulHigh(a, b)`` (``floor(a*b / 2**16)``) then four saturating doublings [4.3].
    lrp: ``SubSat(b, c)``, ``MulHigh`` with a, four doublings, ``AddSat(+c)`` [4.3].
    bem: ``MulHigh(src1.x, M00) << 4`` + ``MulHigh(src1.y, M10) << 4``, then ``+ src0.x`` [4.3].
    shift: ``_xN`` by saturating doublings, ``_dN`` by arithmetic shift (floor); ``_sat`` to
        [0, 0x1000] [4.4].
    texcrd: ``RoundShort4(clamp(t * 0x1000, -0x8000, 0x7FFF))`` [4.5].
    dependent reads: coordinate = ``float32(q) * float32(1 / 0x0FFE)`` [4.5].
    phase: nothing happens at the marker (alpha kept) [4.4].
    output: r0 clamped to [0, 0x0FFF], shifted to 16-bit unorm; with ``exact_color_rounding``
        (the D3D build's effective default) 8-bit = ``(x - (x >> 8) + 0x80) >> 8``, else ``x >> 8``
        [4.7].
    """

    name: str = "swiftshader"
    kind: Literal["fixed", "float"] = "fixed"
    phase_alpha: Literal["zero", "keep"] = "keep"
    texel_expand: Literal["round", "replicate"] = "replicate"
    exact_color_rounding: bool = True

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.snorm != "d3d10":
            raise PS14Error(f"model {self.name!r}: snorm={self.snorm!r} is not modelled for SwiftShader, whose "
                            f"sampler widens signed texels by its own rule (sw_widen); use r200 or float32")

    @property
    def filter_kind(self) -> FilterKind:
        return "swiftshader"

    # -- inputs ---------------------------------------------------------------------------------
    def texcoord(self, t: NDArray[np.float64]) -> Array:
        with np.errstate(over="ignore"):  # beyond float32 is +-inf, which saturates
            return np.asarray(self._call("texcoord", np.asarray(t)))

    def color(self, v: NDArray[np.float64]) -> Array:
        with np.errstate(over="ignore"):
            return np.asarray(self._call("color", np.asarray(v)))

    def constant(self, c: NDArray[np.float64]) -> Array:
        """``floor(4095 clamp(c, -1, 1) + 0.5)`` in float32 (1.0 is code 4095); with
        ``constants="exact12"`` (exact inputs, :func:`ps14.run_pixel`) R200's ``RNE(c 4096)``."""
        if self.constants == "exact12":
            return R200.constant(self, c)
        x = np.clip(np.nan_to_num(np.asarray(c, dtype=np.float32), nan=0.0), -1.0, 1.0)
        return np.floor(np.float32(4095) * x + np.float32(0.5)).astype(I64)

    def bump(self, m: NDArray[np.float64]) -> Array:
        x = np.nan_to_num(np.asarray(m, dtype=np.float32), nan=0.0)
        return sat16(np.floor(np.float32(4095) * np.clip(x, -8, 8) + np.float32(0.5)).astype(I64))

    def expand8(self, v: Array) -> Array:
        return expand_unorm8(v, "replicate", 12)

    def coord(self, x: Array) -> NDArray[np.float64]:
        return np.asarray(self._call("coord", np.asarray(x)))

    # -- arithmetic (each method calls its shared primitive through kernel_call) ---------------
    def kernel_call(self, name: str, *static: Any) -> KernelCall:
        if name == "source":
            return sw_source, (source_code(static[0]),)
        if name == "finish":
            return sw_finish, (int(static[0]), bool(static[1]))
        table: dict[str, KernelCall] = {
            "lift": (sw_lift, ()), "mul": (sw_mul, ()), "add": (sw_add, ()), "sub": (sw_sub, ()),
            "comp": (sw_comp, ()), "bem_term": (sw_bem_term, ()),
            "color": (sw_color, ()), "texcoord": (sw_texcoord, ()), "coord": (sw_coord, ()),
            "output_byte": (sw_output_byte, (self.exact_color_rounding,)),
            # the sampler's steps (above); float formats filter in float32, then RoundShort4
            "tex_address": (sw_address, ()), "tex_point": (sw_point, ()), "tex_taps": (sw_taps, ()),
            "tex_widen": (sw_widen, ()), "tex_filter": (sw_filter, ()), "tex_blend": (sw_blend, ()),
            "tex_outside": (sw_outside, ()), "tex_texel": (sw_texel, ()), "tex_float": (sw_texcoord, ()),
            "tex_format": (sw_format, ()), "tex_border": (sw_border, ()), "tex_defaults": (sw_defaults, ()),
        }
        return table[name] if name in table else super().kernel_call(name, *static)

    def bem_term(self, x: Array, k: Array) -> Array:
        fn, extra = self.kernel_call("bem_term")
        return fn(np.asarray(x, dtype=I64), k, *extra)

    def override(self, opcode: str) -> Any:
        return {"lrp": _sw_lrp, "bem": _sw_bem}.get(opcode)

    def output(self, r0: Array) -> tuple[NDArray[np.float64], NDArray[np.uint8]]:
        return sw_output16(r0).astype(np.float64) / 0xFFFF, self.output_bytes(r0)

    def output_bytes(self, r0: Array) -> NDArray[np.uint8]:
        return np.asarray(self._call("output_byte", r0))


def _sw_lrp(m: SwiftShader, s: list[Array], env: OpEnv) -> Array:
    a, b, c = s
    return m.add(m.mul(m.sub(b, c), a), c)


def _sw_bem(m: SwiftShader, s: list[Array], env: OpEnv) -> Array:
    a, b = s
    assert env.bump is not None
    m00, m01, m10, m11 = env.bump

    r = m.add(m.add(m.bem_term(b[..., 0], m00), m.bem_term(b[..., 1], m10)), a[..., 0])
    g = m.add(m.add(m.bem_term(b[..., 0], m01), m.bem_term(b[..., 1], m11)), a[..., 1])
    return rg_result(r, g)
