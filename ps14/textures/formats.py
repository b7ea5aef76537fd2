"""Texel formats: D3DFMT channels -> RGBA with the D3D9 missing-channel defaults, and unit values.

A texture's levels are stored *decoded to RGBA but not normalised*: every channel keeps the raw
integer of its format at its own bit width (0-31 for the R of R5G6B5, -128..127 for the U of V8U8),
float formats keep float32. Channels the format lacks are filled with the D3D default, written as
the raw value that means it (1.0 = ``2**n - 1`` for UNORM, ``2**(n-1) - 1`` for SNORM, ``1.0f``),
and flagged in :attr:`TexelFormat.present` so a sampler that treats defaults specially (SwiftShader
writes 0x1000 for a missing alpha, not its 0x0FFF for 255) can do so.

Keeping bit widths (instead of replicating 5 bits to 8) makes every format's value exactly the D3D
definition: UNORM ``v / (2**n - 1)``, SNORM ``v / (2**(n-1) - 1)`` with the most negative code
clamped to -1 (D3D10 SNORM rule; the model's ``snorm="d3d9"`` reads negative codes over
``2**(n-1)`` instead, :func:`signed_codes`), and lets the fixed-point bilinear filter stay one exact
integer sum with one rounding (the divisor is per channel).

Channel conventions of the *source* arrays (what :func:`to_rgba` takes) are those of
:mod:`ps14.textures.dds`: ``R,G,B[,A]``, ``L``, ``L,A``, ``A``, ``U,V``, ``U,V,W,Q``, ``U,V,L``,
``R[,G]``.

The bump-luminance formats X8L8V8U8 and L6V5U5 hold signed U, V and an unsigned L: U, V -> R, G and
L -> B, A = 1 (D3DFORMAT; the texbeml luminance is the blue channel, Microsoft Learn "texbeml - ps").
Their L is stored as SNORM of one more bit with the raw value unchanged: an n-bit unsigned L is the
(n+1)-bit SNORM code with divisor ``2**n - 1``, so it means ``L / (2**n - 1)``, its UNORM value,
exactly; every channel of these formats then decodes by the one SNORM rule below.

References
----------
docs/reference.md (missing components: R5G6B5/R8G8B8/L8 -> A = 1; V8U8/V16U16/G16R16/G16R16F/
G32R32F -> B = A = 1; A8 -> RGB = 0; R16F/R32F -> G = B = A = 1); docs/models.md (UNORM = v/255).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ps14.diagnostics import InputError
from ps14.models.base import SnormRule
from ps14.textures import dds

TexelKind = Literal["unorm", "snorm", "float"]


@dataclass(frozen=True)
class TexelFormat:
    """How one D3DFMT format decodes to RGBA.

    Attributes
    ----------
    name: D3DFMT name without prefix, e.g. ``"R5G6B5"``.
    kind: ``unorm`` (value ``v / (2**n - 1)``), ``snorm`` (``max(v, -(2**(n-1)-1)) / (2**(n-1)-1)``)
        or ``float``.
    bits: bit width of each decoded R, G, B, A channel (default-filled channels get the storage
        dtype's width: 8 for uint8/int8, 16 for uint16/int16); 32 for float formats.
    present: whether each RGBA channel comes from the format (False: a D3D default).
    source: the channel names of the source arrays, in order (``("L", "A")`` for A8L8).
    dtype: storage dtype of decoded levels (uint8 / uint16 / int8 / int16 / float32).
    float_bits: 16 for half formats (values are rounded through float16 on input), 32 for float,
        0 for integer formats.
    """

    name: str
    kind: TexelKind
    bits: tuple[int, int, int, int]
    present: tuple[bool, bool, bool, bool]
    source: tuple[str, ...]
    dtype: np.dtype[Any]
    float_bits: int = 0

    @property
    def divisors(self) -> tuple[int, int, int, int]:
        """The raw value of 1.0 per RGBA channel: ``2**n - 1`` (UNORM), ``2**(n-1) - 1`` (SNORM), 1."""
        if self.kind == "float":
            return (1, 1, 1, 1)
        if self.kind == "snorm":
            return tuple((1 << (b - 1)) - 1 for b in self.bits)  # type: ignore[return-value]
        return tuple((1 << b) - 1 for b in self.bits)  # type: ignore[return-value]

    @property
    def is_float(self) -> bool:
        return self.kind == "float"

    @property
    def signed(self) -> bool:
        return self.kind == "snorm"


def _build(info: dds.FormatInfo) -> TexelFormat:
    src = info.channels
    widths = info.bit_widths
    kind: TexelKind = "float" if info.is_float else ("snorm" if info.signed else "unorm")
    # Default-filled channels get the storage width (8 for uint8/int8 storage, 16, or 32 for floats).
    wide = 32 if info.is_float else 8 * info.dtype.itemsize
    bits = [wide] * 4
    present = [False] * 4
    # Where each source channel lands in RGBA.
    targets: dict[str, tuple[int, ...]] = {"R": (0,), "G": (1,), "B": (2,), "A": (3,), "U": (0,), "V": (1,),
                                           "W": (2,), "Q": (3,), "L": (0, 1, 2)}
    if info.signed:
        targets["L"] = (2,)  # the luminance of a bump-luminance format is its B (module docstring)
    for name, width, chan_signed in zip(src, widths, info.channel_signed, strict=True):
        for c in targets[name]:
            # An unsigned channel of a signed format: SNORM of one more bit (module docstring).
            bits[c] = width + (info.signed and not chan_signed)
            present[c] = True
    return TexelFormat(info.name, kind, (bits[0], bits[1], bits[2], bits[3]),
                       (present[0], present[1], present[2], present[3]), src, info.dtype,
                       info.float_bits)


#: Every format the samplers decode, by D3DFMT name (the uncompressed formats of :mod:`dds`).
FORMATS: dict[str, TexelFormat] = {name: _build(info) for name, info in dds.FORMATS.items()}


def get_format(name: str) -> TexelFormat:
    """The :class:`TexelFormat` of a D3DFMT name (``D3DFMT_`` prefix and case ignored)."""
    key = name.upper().removeprefix("D3DFMT_")
    try:
        return FORMATS[key]
    except KeyError:
        raise InputError(f"unknown texture format {name!r}; supported: {', '.join(FORMATS)}") from None


def infer_format(dtype: np.dtype[Any], channels: int) -> str:
    """The natural format of source arrays: uint8 1/2/3/4 -> L8/A8L8/X8R8G8B8/A8R8G8B8, int8 2/4 ->
    V8U8/Q8W8V8U8, uint16 1/2 -> L16/G16R16, int16 2 -> V16U16, float16 1/2/4 -> R16F/G16R16F/
    A16B16G16R16F, other floats 1/2/4 -> R32F/G32R32F/A32B32G32R32F."""
    try:
        return dds.default_format(np.dtype(dtype), channels)
    except ValueError as err:
        raise InputError(f"cannot infer a texture format for {channels}-channel {np.dtype(dtype)} data "
                         f"({err}); pass format=...") from None


def to_rgba(fmt: TexelFormat, data: NDArray[Any], what: str = "texture") -> NDArray[Any]:
    """Source channel arrays -> decoded RGBA levels with the missing channels filled.

    Parameters
    ----------
    fmt: the format.
    data: (..., C) raw channel values in ``fmt.source`` order (C = ``len(fmt.source)``; a lone
        channel may also come without the last axis when the caller says so): integers within each
        channel's raw range for integer formats, floats for float formats.
    what: names the input in error messages.

    Returns
    -------
    (..., 4) array of ``fmt.dtype``: R, G, B, A raw values (float32 for float formats).

    Raises
    ------
    InputError: wrong channel count, float data for an integer format (or the reverse), values
        outside a channel's raw range, NaN-free requirement not applicable (floats may be anything).
    """
    a = np.asarray(data)
    n = len(fmt.source)
    if a.shape[-1:] != (n,):
        raise InputError(f"{what}: format {fmt.name} has {n} channel(s) ({','.join(fmt.source)}), "
                         f"got an array of shape {a.shape}")
    lead = a.shape[:-1]
    out = np.empty((*lead, 4), dtype=fmt.dtype)
    if fmt.is_float:
        if a.dtype.kind != "f":
            raise InputError(f"{what}: format {fmt.name} takes float data, got {a.dtype}")
        with np.errstate(over="ignore"):  # beyond the format's range is +-inf, as the format stores it
            vals: NDArray[Any] = a.astype(np.float16 if fmt.float_bits == 16 else np.float32).astype(np.float32)
        one: float | int = 1.0
    else:
        if a.dtype.kind not in "iub":
            raise InputError(f"{what}: format {fmt.name} takes raw integer channel values "
                             f"(e.g. 0-255 uint8), got {a.dtype}; quantise first, e.g. "
                             f"np.round(x * 255).astype(np.uint8)")
        info = dds.FORMATS[fmt.name]
        v64 = a.astype(np.int64)
        for c, (lo, hi) in enumerate(zip(info.min_values, info.max_values, strict=True)):
            if v64.size and (v64[..., c].min() < lo or v64[..., c].max() > hi):
                raise InputError(f"{what}: channel {fmt.source[c]} of {fmt.name} must be in [{lo}, {hi}] "
                                 f"(raw {info.bit_widths[c]}-bit values), got "
                                 f"[{v64[..., c].min()}, {v64[..., c].max()}]")
        vals = v64
        one = 0
    divs = fmt.divisors
    names = fmt.source
    filled = [False] * 4
    for i, name in enumerate(names):
        if name == "L" and fmt.signed:
            out[..., 2] = vals[..., i]  # bump luminance -> B (module docstring)
            filled[2] = True
        elif name == "L":
            for c in (0, 1, 2):
                out[..., c] = vals[..., i]
                filled[c] = True
        else:
            c = "RGBA".index(name) if name in "RGBA" else "UVWQ".index(name)
            out[..., c] = vals[..., i]
            filled[c] = True
    for c in range(4):
        if not filled[c]:
            # A8 -> RGB = 0; every other missing channel reads 1 (spec 9.1).
            default_one = not (names == ("A",) and c < 3)
            out[..., c] = (one if fmt.is_float else divs[c]) if default_one else 0
    return out


def code_divisors(fmt: TexelFormat, snorm: SnormRule = "d3d10") -> tuple[int, int, int, int]:
    """The divisor per RGBA channel of the codes :func:`signed_codes` gives: ``fmt.divisors``
    (``d = 2**(n-1) - 1`` for a signed channel), and under ``snorm="d3d9"`` for a signed format
    ``d h`` with ``h = 2**(n-1)`` (every channel, default-filled ones too)."""
    if snorm == "d3d9" and fmt.signed:
        return tuple(d * (d + 1) for d in fmt.divisors)  # type: ignore[return-value]
    return fmt.divisors


def signed_codes(fmt: TexelFormat, rgba: NDArray[Any], snorm: SnormRule = "d3d10") -> NDArray[Any]:
    """Decoded RGBA raw values of a signed format -> the codes samplers read, which mean
    ``code / code_divisors(fmt, snorm)``: the one definition of the signed decoding rules
    (:attr:`ps14.models.base.NumberModel.snorm`).

    With ``d = 2**(n-1) - 1`` and ``h = 2**(n-1)`` for a channel of n bits:

    * ``d3d10``: ``max(v, -d)`` over ``d``, in the storage dtype (-128 and -127 of an 8-bit
      channel are both -1; Microsoft Learn "Data Conversion Rules", SNORM -> FLOAT).
    * ``d3d9``: ``v h`` for ``v > 0`` and ``v d`` for ``v <= 0``, over ``d h``: exactly ``v / d``
      and ``v / h`` (-128 is -1, -127 is -127/128; Wine's d3d9 ``test_signed_formats``), one
      divisor per channel so the fixed filter's one exact sum and rounding hold as they are. The
      codes are int16 where every ``d h`` fits (channels of at most 8 bits), else int32 (``d h <
      2**30``); the L of a bump-luminance format is never negative and keeps ``v / d``.
    """
    d = np.array(fmt.divisors, dtype=np.int64)
    if snorm == "d3d10":
        return np.maximum(rgba, -d).astype(rgba.dtype)
    v = np.asarray(rgba, dtype=np.int64)
    dt = np.int16 if max(code_divisors(fmt, snorm)) < 1 << 15 else np.int32
    return np.where(v > 0, v * (d + 1), v * d).astype(dt)


def border_codes(fmt: TexelFormat, color: Any, snorm: SnormRule = "d3d10") -> NDArray[np.int64]:
    """A border colour (RGBA values) -> int64 codes over :func:`code_divisors` of an integer
    format: the nearest code ``clip(round(c d), -d or 0, d)`` of the format's divisor ``d``, with
    the value that code has under ``d3d10`` whatever the rule (a border colour is a colour, not a
    stored texel: ``d3d9`` scales it by ``h`` to its divisor ``d h``)."""
    d = np.array(fmt.divisors, dtype=np.float64)
    bc = np.clip(np.round(np.array(color, dtype=np.float64) * d), -d if fmt.signed else 0, d).astype(np.int64)
    scale = np.array(code_divisors(fmt, snorm), dtype=np.int64) // np.array(fmt.divisors, dtype=np.int64)
    return bc * scale


def unit_values(fmt: TexelFormat, rgba: NDArray[Any], snorm: SnormRule = "d3d10") -> NDArray[np.float64]:
    """Decoded RGBA raw values -> the D3D values they mean, float64.

    UNORM ``v / (2**n - 1)``; SNORM by ``snorm`` (:func:`signed_codes`): ``d3d10``
    ``max(v, -(2**(n-1) - 1)) / (2**(n-1) - 1)`` (so -128 of an 8-bit channel is -1), ``d3d9``
    ``v / (2**(n-1) - 1)`` for ``v > 0``, ``v / 2**(n-1)`` else; floats unchanged.
    """
    x = np.asarray(rgba, dtype=np.float64)
    if fmt.is_float:
        return x
    if fmt.signed:
        codes = signed_codes(fmt, np.asarray(rgba), snorm).astype(np.float64)
        return codes / np.array(code_divisors(fmt, snorm), dtype=np.float64)
    return x / np.array(fmt.divisors, dtype=np.float64)


def unit_to_codes(name: str, values: NDArray[Any]) -> NDArray[Any]:
    """D3D values -> the raw channel codes of an integer format, the inverse of :func:`unit_values`.

    A signed channel of ``n`` bits stores ``rint(clamp(x, -1, 1) * (2**(n-1) - 1))``: -1 is the
    code ``-(2**(n-1) - 1)`` (-127 for 8 bits), 1 is ``2**(n-1) - 1``, 0 is 0; the most negative
    code ``-2**(n-1)``, which also means -1 (D3D10 SNORM rule), is never written. An unsigned
    channel (the L of X8L8V8U8 / L6V5U5, every channel of a UNORM format) stores
    ``rint(clamp(x, 0, 1) * (2**n - 1))``. Values out of range are clamped to it (the caller
    reports how many), NaN stores 0; ``rint`` rounds halves to even as :func:`ps14.textures.io.to_uint8`
    does (Microsoft Learn "Data Conversion Rules": FLOAT -> SNORM/UNORM clamp, scale, round to
    nearest). Every code a reader decodes (:func:`unit_values`) comes back unchanged except
    ``-2**(n-1)``, which comes back as ``-(2**(n-1) - 1)`` (the same value, -1).

    Parameters
    ----------
    name: D3DFMT name of an integer format.
    values: (..., C) D3D values in the format's source channel order (:mod:`ps14.textures.dds`:
        ``U,V`` for V8U8, ``U,V,L`` for X8L8V8U8, ...), unitless: [-1, 1] signed, [0, 1] unsigned.

    Returns
    -------
    (..., C) array of the format's raw dtype (``dds.FORMATS[name].dtype``), for ``dds.write_dds``.
    """
    info = dds.FORMATS[name]
    x = np.nan_to_num(np.asarray(values, dtype=np.float64), nan=0.0)
    out = np.empty(x.shape, dtype=info.dtype)
    for c, (width, signed) in enumerate(zip(info.bit_widths, info.channel_signed, strict=True)):
        top = (1 << (width - 1)) - 1 if signed else (1 << width) - 1
        out[..., c] = np.rint(np.clip(x[..., c], -1.0 if signed else 0.0, 1.0) * top)
    return out


__all__ = ["TexelFormat", "TexelKind", "FORMATS", "get_format", "infer_format", "to_rgba", "unit_to_codes",
           "unit_values", "signed_codes", "code_divisors", "border_codes"]
