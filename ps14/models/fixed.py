"""The ``r200`` model: s3.12 fixed point, exact integer arithmetic, one rounding per instruction.

References
----------
docs/models.md (the r200 model, step by step, with worked examples); docs/choices.md (each open
choice and its anchor).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ps14.models.base import Array, KernelCall, NumberModel, clip, select, source_code

I64 = np.int64
#: How ``ps14.engines.compiled.scalar_kernel`` compiles this module's primitives: no Python
#: zero-division checks (every divisor is a non-zero constant, or replaced where zero, as in
#: :func:`fx_quotient`), which would keep LLVM from inlining them into the kernel's loops.
NUMBA_OPTIONS: dict[str, Any] = {"error_model": "numpy"}


ROUNDING_CODES: dict[str, int] = {"half_up": 0, "trunc": 1, "half_even": 2}


def round_shift(x: Array, k: int, mode: str) -> Array:
    """Divide integers by ``2**k`` with the given rounding (``k >= 0``).

    ``half_up``: ``(x + 2**(k-1)) >> k``, round half toward +inf (docs/models.md, "Rounding").
    ``trunc``: ``x >> k``, toward -inf (what an arithmetic shift does).
    ``half_even``: round half to even.
    """
    if mode not in ROUNDING_CODES:
        raise ValueError(f"unknown rounding mode {mode!r}; use 'half_up', 'trunc' or 'half_even'")
    return rshift_round(np.asarray(x, dtype=I64), k, ROUNDING_CODES[mode])


# -- shared primitives (arrays here, one pixel's int64 scalars in the compiled engine) ------------

def rshift_round(x: Any, k: int, mode: int) -> Any:
    """:func:`round_shift` on int64 values with the mode as its :data:`ROUNDING_CODES` code."""
    if k <= 0:
        return x << (-k)
    if mode == 1:
        return x >> k
    half = 1 << (k - 1)
    q = (x + half) >> k
    if mode == 0:
        return q
    tie = (x & ((1 << k) - 1)) == half
    return select(tie & ((q & 1) == 1), q - 1, q)


def fx_source(x: Any, mod: int, one: int, clamp: bool, qmin: int, qmax: int) -> Any:
    """R200 source modifiers (``mod`` a D3DSPSM code): exact, optionally clamped to the range."""
    half = one >> 1
    if mod == 1:
        r = -x
    elif mod == 6:
        r = one - x
    elif mod == 2:
        r = x - half
    elif mod == 3:
        r = half - x
    elif mod == 4:
        r = 2 * (x - half)
    elif mod == 5:
        r = -2 * (x - half)
    elif mod == 7:
        r = 2 * x
    elif mod == 8:
        r = -2 * x
    else:  # none, _dz, _dw: the register value itself
        return x
    if clamp:
        return clip(r, qmin, qmax)
    return r


def fx_lift(a: Any, frac_bits: int) -> Any:
    return a << frac_bits


def fx_mul(a: Any, b: Any) -> Any:
    return a * b


def fx_add(x: Any, y: Any) -> Any:
    return x + y


def fx_sub(x: Any, y: Any) -> Any:
    return x - y


def fx_comp(a: Any, one: int) -> Any:
    return one - a


def fx_quotient(x: Any, y: Any, frac_bits: int, qmin: int, qmax: int) -> Any:
    """round(x * 2**frac_bits / y), ties away from zero, 0 where y is 0, clamped to [qmin, qmax]:
    the ratio of two values of one scale as a source value (exact integers: |x| of a dp3 of s3.12
    values stays below 2**33, so x << frac_bits fits int64)."""
    zero = y == 0
    d = select(zero, 1, y)
    n = x << frac_bits
    an = select(n < 0, -n, n)
    ad = select(d < 0, -d, d)
    q = (an + an + ad) // (ad + ad)
    q = select((n < 0) != (d < 0), -q, q)
    return clip(select(zero, 0, q), qmin, qmax)


def fx_gt_half(a: Any, one: int) -> Any:
    return a > (one >> 1)


def fx_ge_zero(a: Any) -> Any:
    return a >= 0


def fx_finish(e: Any, shift: int, saturate: bool, frac_bits: int, mode: int, one: int, qmin: int,
              qmax: int) -> Any:
    """Instruction shift with one rounding, then ``_sat`` to [0, 1] or the storage clamp."""
    q = rshift_round(e, frac_bits - shift, mode)
    if saturate:
        return clip(q, 0, one)
    return clip(q, qmin, qmax)


def fx_texcoord(t: Any, one: int, qmin: int, qmax: int, wrap: bool, span: int) -> Any:
    """Texture coordinates -> register codes (``R200.texcoord``): ``RNE(t 2^frac_bits)`` with
    ``one = 2^frac_bits``, saturated to [qmin, qmax] (infinities too; NaN reads as 0, so no input
    makes the fixed path undefined), or with ``wrap`` taken modulo ``span`` into (qmax - span,
    qmax] (NaN and infinities read as 0).

    In the dtype of ``t``: float64, or float32 where ``|qmin|, qmax < 2^24`` (``t one`` is exact
    in float32 as in float64 -- a power of two scales the significand alone, and beyond 2^(128 -
    frac_bits) float32 overflows to +-inf where float64 stays finite, both past the bounds --,
    and the bounds are exact, so the clipped values and their ``rint`` are the same)."""
    scaled = t * one
    if wrap:
        q = np.int64(np.rint(select(np.isfinite(scaled), scaled, 0.0) % span))
        return select(q > qmax, q - span, q)
    c = clip(scaled, qmin, qmax)
    return np.int64(np.rint(select(c != c, 0.0, c)))


def rne(x: NDArray[np.floating]) -> NDArray[np.int64]:
    """Float -> integer, round to nearest even (D3D10 float -> fixed conversion)."""
    return np.rint(x).astype(I64)


#: Texel expansion rules (``R200.texel_expand``) as the codes :func:`fx_expand8` takes.
EXPAND_CODES: dict[str, int] = {"round": 0, "replicate": 1}


def expand_unorm8(v: Array, mode: str = "round", frac_bits: int = 12) -> Array:
    """8-bit UNORM ``v`` (0-255) -> fixed ``q``.

    ``round``: ``q = (2**(frac_bits+1) v + 255) div 510`` = round(v * 4096 / 255); exact ties cannot
    occur, and the output rule of :class:`R200` inverts it for all 256 values.
    ``replicate``: ``(v * 257) >> 4`` (SwiftShader), 1 LSB lower than ``round`` for half the values.
    """
    if mode not in EXPAND_CODES:
        raise ValueError(f"unknown texel expansion {mode!r}; use 'round' or 'replicate'")
    return fx_expand8(np.asarray(v, dtype=I64), EXPAND_CODES[mode], frac_bits)


def fx_expand8(v: Any, mode: int, frac_bits: int) -> Any:
    """:func:`expand_unorm8` of int64 codes with the rule as its :data:`EXPAND_CODES` code."""
    if mode == 0:
        return ((v << (frac_bits + 1)) + 255) // 510
    return (v * 257) >> (16 - frac_bits)


def fx_color(v: Any, bits: int, one: int, mode: int, frac_bits: int) -> Any:
    """``R200.color`` of float64 colours: NaN reads 0, saturated to [0, 1], then quantised to
    ``bits`` (0: ``color_bits=None``, kept at full precision: ``RNE(x one)``) and expanded (8 bits:
    :func:`fx_expand8` by rule ``mode``; other widths: ``RNE(u one / (2^bits - 1))``)."""
    x = clip(select(v != v, 0.0, v), 0.0, 1.0)
    if bits == 0:
        return np.int64(np.rint(x * one))
    levels = (1 << bits) - 1
    u8 = np.int64(np.floor(x * levels + 0.5))
    if bits == 8:
        return fx_expand8(u8, mode, frac_bits)
    return np.int64(np.rint(u8 * (one / levels)))


def fx_scaled(q: Any, scale: int) -> Any:
    """``q / scale`` in float64 (``R200.to_float`` with ``one``, ``R200.coord`` with
    ``dependent_scale``): exact for register codes and a power-of-two scale."""
    return q / scale


def fx_output_byte(q: Any, one: int, add: int, frac_bits: int) -> Any:
    """The A8R8G8B8 byte of ``R200.output``: ``(255 clip(q, 0, one) + add) >> frac_bits`` (``add``
    ``one / 2`` to round, 0 to truncate); int32 ``q`` stays int32 for ``frac_bits <= 23``."""
    return np.uint8((255 * clip(q, 0, one) + add) >> frac_bits)


@dataclass(frozen=True)
class R200(NumberModel):
    """s3.12 fixed point as on the ATI Radeon 8500 (R200): the default model.

    A register component is an integer ``q`` with value ``q / 4096``, held in [-32768, 32767]
    ([-8, 8 - 2**-12]). Nothing overflows: intermediates are int64 (a dp4 of four s3.12 products of
    modified sources needs about 37 bits).

    Attributes (each an open choice; default, then anchor and alternatives)
    -----------------------------------------------------------------------
    frac_bits: 12. R200 register format "12 bits fractional precision (plus 1 sign bit, 3 range
        bits)" (xf86-video-ati, docs/models.md); SwiftShader also uses 0x1000 = 1.0.
    rounding: ``half_up``: one round-to-nearest per instruction after the output scale (D3D:
        "Multiplication should be supported with a round-to-nearest precision"; the tie rule is a
        choice, docs/models.md). Alternatives ``trunc`` and ``half_even``.
    texel_expand: ``round`` = round(v*4096/255) (D3D UNORM = v/255 plus round-to-nearest;
        docs/models.md shows it round-trips with the output rule). Alternative ``replicate``:
        SwiftShader's (v*257)>>4.
    constants: ``signed8``: clamp to [-1, 1], then ``sign(c) * expand8(round(|c| * 255))`` (R200
        constants are 8-bit, docs/models.md; the sign handling is an inference).
        ``biased8``: ``2 * expand8(round((c+1)/2 * 255)) - 4096`` (how xf86-video-ati and Wine's
        set_bumpmat encode signed values in [0, 1] constants). ``exact12``: RNE(c * 4096).
    bump_range: 8.0: the bem matrix is quantised like constants but clamped to [-8, 8) instead of
        [-1, 1] (docs/models.md, an inference).
    color_bits: 8: v0/v1 are saturated, quantised to UNORM8 (round(x*255)), then expanded (R200
        colour interpolators are "8 bit only", docs/models.md). ``None`` keeps full precision.
    texcrd_clamp: ``saturate``: q = clampS(RNE(t*4096)) (D3D10 float->fixed saturates; SwiftShader).
        ``wrap``: two's-complement wrap into 16 bits, one reading of the "special clamp" of the first
        1.4 hardware (texcrd docs; R200 CLAMP_WRAP, UNCONFIRMED).
    clamp_sources: False: source modifiers are exact (no clamp), as Mesa swrast; True clamps to the
        register range after the modifier (SwiftShader-like).
    dependent_scale: 4096: a phase-1 register used as a phase-2 coordinate is q / 4096 exactly
        (R200 routes registers into the texcoord path, docs/models.md; not SwiftShader's 4094).
    output_rounding: ``round``: r0 is clamped to [0, 1] after the last instruction (fglrx "does clamp
        the last instructions to 0_1"), then UNORM8 = (255 q + 2048) >> 12 (D3D10 float->UNORM:
        +0.5 and truncate). Alternative ``trunc``: (255 q) >> 12.
    subtexel_bits: 8: bilinear weights ``floor(frac(u*W - 0.5) * 2**F)`` (D3D11's 8 sub-texel bits;
        D3D10 has 6; the R200 figure is unknown, docs/models.md). Bilinear results are
        ``round(S * 4096 / (255 * 2**(2F)))`` from the raw 8-bit texels whatever ``texel_expand`` says;
        ``texel_expand`` governs point sampling and colours.
    lod_bits: 8: fraction bits of the LOD that blends two mip levels (D3D11_MIP_LOD_FRACTIONAL_BIT_COUNT
        = 8; ATI's R3xx used 5 for trilinear, docs/models.md; the R200 figure is unknown).
    phase_alpha: ``zero`` (see :class:`NumberModel`).
    """

    name: str = "r200"
    kind: Literal["fixed", "float"] = "fixed"
    frac_bits: int = 12
    rounding: Literal["half_up", "trunc", "half_even"] = "half_up"
    texel_expand: Literal["round", "replicate"] = "round"
    constants: Literal["signed8", "biased8", "exact12"] = "signed8"
    bump_range: float = 8.0
    color_bits: int | None = 8
    texcrd_clamp: Literal["saturate", "wrap"] = "saturate"
    clamp_sources: bool = False
    dependent_scale: int = 4096
    output_rounding: Literal["round", "trunc"] = "round"
    subtexel_bits: int = 8
    lod_bits: int = 8

    # -- representation -------------------------------------------------------------------------
    @property
    def one(self) -> int:
        return 1 << self.frac_bits

    @property
    def qmin(self) -> int:
        return -(1 << (self.frac_bits + 3))

    @property
    def qmax(self) -> int:
        return (1 << (self.frac_bits + 3)) - 1

    @property
    def dtype(self) -> np.dtype[Any]:
        return np.dtype(I64)

    def clamp_s(self, q: Array) -> Array:
        """The storage clamp to [-8, 8 - 2**-12] (R200 CLAMP_8_8)."""
        return np.clip(q, self.qmin, self.qmax)

    def to_float(self, x: Array) -> NDArray[np.float64]:
        """Codes -> values ``q / 2**frac_bits`` (s3.12: ``q / 4096``), float64."""
        return self._call("to_float", np.asarray(x))

    def encode(self, values: Any) -> Array:
        """Values -> codes ``clamp(RNE(x * 2**frac_bits), qmin, qmax)`` (see :meth:`NumberModel.encode`)."""
        x = np.nan_to_num(np.asarray(values, dtype=np.float64), nan=0.0)
        return self.clamp_s(rne(np.clip(x * self.one, self.qmin, self.qmax)))

    # -- inputs ---------------------------------------------------------------------------------
    def expand8(self, v: Array) -> Array:
        return expand_unorm8(v, self.texel_expand, self.frac_bits)

    def texcoord(self, t: NDArray[np.float64]) -> Array:
        return self._texcoord(t, I64)

    def texcoord_as(self, t: NDArray[Any], dtype: Any) -> Array:
        """``texcoord(t)`` in the integer ``dtype`` (one that holds [qmin, qmax], e.g. int32 for the
        numpy engine's narrowed planes): :func:`fx_texcoord`, on float32 values in float32 (half
        the memory traffic of widening them first, the same integers) when the range allows."""
        if type(self).texcoord is not R200.texcoord:  # a subclass's own rule, e.g. SwiftShader's
            return np.asarray(self.texcoord(t), dtype=dtype)
        return self._texcoord(t, dtype)

    def _texcoord(self, t: NDArray[Any], dtype: Any) -> Array:
        narrow = (self.texcrd_clamp != "wrap" and isinstance(t, np.ndarray) and t.dtype == np.float32
                  and -self.qmin < 1 << 24 and self.qmax < 1 << 24)
        x = t if narrow else np.asarray(t, dtype=np.float64)
        return np.asarray(self._call("texcoord", x), dtype=dtype)

    def color(self, v: NDArray[np.float64]) -> Array:
        return self._call("color", np.asarray(v, dtype=np.float64))

    def _quantise_signed(self, c: NDArray[np.float64], limit: float) -> Array:
        c = np.clip(np.nan_to_num(np.asarray(c, dtype=np.float64), nan=0.0), -limit, limit)
        if self.constants == "exact12":
            return self.clamp_s(rne(c * self.one))
        if self.constants == "biased8":
            # Only [-1, 1] is representable this way; larger bump entries saturate there.
            u8 = np.floor((np.clip(c, -1, 1) + 1.0) * 0.5 * 255 + 0.5).astype(I64)
            return 2 * self.expand8(u8) - self.one
        # signed8: magnitude through the 8-bit constant path, the integer part kept for |c| > 1.
        mag = np.abs(c)
        whole = np.floor(mag)
        frac8 = np.floor((mag - whole) * 255 + 0.5).astype(I64)
        q = whole.astype(I64) * self.one + self.expand8(frac8)
        return self.clamp_s(np.where(c < 0, -q, q))

    def constant(self, c: NDArray[np.float64]) -> Array:
        return self._quantise_signed(c, 1.0)

    def bump(self, m: NDArray[np.float64]) -> Array:
        return self._quantise_signed(m, self.bump_range)

    def coord(self, x: Array) -> NDArray[np.float64]:
        return self._call("coord", np.asarray(x))

    @property
    def coord_scale(self) -> int | None:
        """The power of two that :meth:`coord` divides by (exactly), or None: a sampler may then
        address with the integers themselves (:func:`ps14.textures.sampler.sample_registers`)."""
        s = int(self.dependent_scale) if float(self.dependent_scale).is_integer() else 0
        return s if s > 0 and s & (s - 1) == 0 and type(self).coord is R200.coord else None

    def from_unit_float(self, x: NDArray[np.float64]) -> Array:
        return self.texcoord(x)

    # -- arithmetic (each method calls its shared primitive through kernel_call) ---------------
    @property
    def monotone_primitives(self) -> frozenset[Any]:
        """The shared primitives each of whose computed values, intermediates included, is monotone
        in each integer operand separately (modifiers and ``finish``'s shift, rounding and clamps
        are monotone maps, ``mul`` is bilinear, ``where`` picks one of its operands; the tie test of
        ``half_even`` masks to its own small range): the numpy engine bounds a call by its corner
        values to run it in int32 where that is exact (:func:`ps14.engines.planes.narrow`).
        Models that replace a primitive name their own set."""
        if type(self) is not R200:
            return frozenset()
        return frozenset({fx_source, fx_lift, fx_mul, fx_add, fx_sub, fx_comp, fx_gt_half, fx_ge_zero,
                          fx_finish, select})

    def kernel_call(self, name: str, *static: Any) -> KernelCall:
        one = self.one
        if name == "source":
            return fx_source, (source_code(static[0]), one, self.clamp_sources, self.qmin, self.qmax)
        if name == "finish":
            shift, saturate = static
            return fx_finish, (int(shift), bool(saturate), self.frac_bits, ROUNDING_CODES[self.rounding], one,
                               self.qmin, self.qmax)
        table: dict[str, KernelCall] = {
            "lift": (fx_lift, (self.frac_bits,)), "mul": (fx_mul, ()), "add": (fx_add, ()),
            "sub": (fx_sub, ()), "comp": (fx_comp, (one,)), "gt_half": (fx_gt_half, (one,)),
            "ge_zero": (fx_ge_zero, ()), "quotient": (fx_quotient, (self.frac_bits, self.qmin, self.qmax)),
            # conversions: colours, coordinates (texture and dependent), values, output bytes
            "color": (fx_color, (0 if self.color_bits is None else int(self.color_bits), one,
                                 EXPAND_CODES[self.texel_expand], self.frac_bits)),
            "texcoord": (fx_texcoord, (one, self.qmin, self.qmax, self.texcrd_clamp == "wrap",
                                       1 << (self.frac_bits + 4))),
            "coord": (fx_scaled, (self.dependent_scale,)), "to_float": (fx_scaled, (one,)),
            "output_byte": (fx_output_byte, (one, (one >> 1) if self.output_rounding == "round" else 0,
                                             self.frac_bits)),
        }
        return table[name] if name in table else super().kernel_call(name, *static)

    def output(self, r0: Array) -> tuple[NDArray[np.float64], NDArray[np.uint8]]:
        q = clip(r0, 0, self.one)  # (np.clip's wrapper checks integer bounds first: the ufunc alone)
        return q.astype(np.float64) / self.one, self._bytes(q)

    def output_bytes(self, r0: Array) -> NDArray[np.uint8]:
        """``output(r0)[1]``; r0 may also be int32 (the numpy engine's narrowed planes)."""
        if type(self).output is not R200.output:  # a subclass's own output rule (SwiftShader)
            return self.output(r0)[1]
        return self._bytes(r0)

    def _bytes(self, q: Array) -> NDArray[np.uint8]:
        # 255 q + 2**(frac_bits - 1) with q <= 2**frac_bits fits int32 up to frac_bits = 23.
        if np.asarray(q).dtype.itemsize < 8 and self.frac_bits > 23:
            q = np.asarray(q, dtype=I64)
        return np.asarray(self._call("output_byte", q))
