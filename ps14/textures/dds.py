"""Uncompressed DirectDraw Surface (DDS) files: 2-D textures with mip chains, cube maps and volumes.

This module reads and writes the legacy (D3D9) DDS header only, for the uncompressed ``D3DFMT``
formats that ps14's samplers decode. Pixel data is returned *raw*: integer formats give one integer
per channel at the channel's own bit width (no normalisation, which is the sampler's job because
D3D9 defines how each format expands to [0, 1] or [-1, 1]); float formats give float32.

File layout (Microsoft "DDS file layout for textures, cube maps and volumes")
-----------------------------------------------------------------------------
``"DDS "`` magic, a 124-byte ``DDS_HEADER`` holding a 32-byte ``DDS_PIXELFORMAT``, then the data:

* 2-D: level 0, level 1, ... each ``H x W`` rows top to bottom, rows tightly packed
  (pitch = ``ceil(W * bits / 8)`` bytes; the header's pitch field is not trusted).
* Cube (``DDSCAPS2_CUBEMAP`` with all six face bits): face +X with all its levels, then -X, +Y,
  -Y, +Z, -Z (``D3DCUBEMAP_FACES`` order, as ``ps14.textures.cubegeom.FACE_NAMES``).
* Volume (``DDSCAPS2_VOLUME``): level 0's ``D`` slices, then level 1's ``max(1, D >> 1)`` slices, ...

Channel order in the arrays
---------------------------
``R,G,B,A`` for colour formats (``X8R8G8B8``/``R5G6B5``/``R8G8B8`` give ``R,G,B``), ``L`` for L8/L16,
``L,A`` for A8L8, ``A`` for A8, ``U,V`` for V8U8/V16U16, ``U,V,W,Q`` for Q8W8V8U8, ``U,V,L`` for
X8L8V8U8/L6V5U5, ``R`` / ``R,G`` / ``R,G,B,A`` for the float formats. Unpacked integer dtypes: uint8
(channels of at most 8 bits, including the 1/4/5/6-bit fields of the 16-bit packed formats), uint16
(9-16 bits), int8 / int16 for the signed (bump) formats (int16 where an unsigned 8-bit luminance
shares the pixel: X8L8V8U8), float32 for the float formats (half values are widened exactly).

The float formats are stored with their D3DFMT value as a numeric FourCC (111 R16F, 112 G16R16F,
113 A16B16G16R16F, 114 R32F, 115 G32R32F, 116 A32B32G32R32F), as D3DX and DirectXTex write them.
Block-compressed FourCCs (DXT1-5, ATI1/2, ...) and the ``DX10`` extended header are reported as
unsupported; :func:`ps14.textures.io.read_image` falls back to OpenImageIO for 2-D compressed files.
"""

from __future__ import annotations

import os
import struct
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ps14.diagnostics import InputError

DdsKind = Literal["2d", "cube", "volume"]

MAGIC = b"DDS "
HEADER_SIZE = 124
PIXELFORMAT_SIZE = 32

# DDS_HEADER.dwFlags
DDSD_CAPS = 0x1
DDSD_HEIGHT = 0x2
DDSD_WIDTH = 0x4
DDSD_PITCH = 0x8
DDSD_PIXELFORMAT = 0x1000
DDSD_MIPMAPCOUNT = 0x20000
DDSD_DEPTH = 0x800000
# DDS_PIXELFORMAT.dwFlags
DDPF_ALPHAPIXELS = 0x1
DDPF_ALPHA = 0x2
DDPF_FOURCC = 0x4
DDPF_RGB = 0x40
DDPF_LUMINANCE = 0x20000
DDPF_BUMPLUMINANCE = 0x40000
DDPF_BUMPDUDV = 0x80000
# dwCaps / dwCaps2
DDSCAPS_COMPLEX = 0x8
DDSCAPS_TEXTURE = 0x1000
DDSCAPS_MIPMAP = 0x400000
DDSCAPS2_CUBEMAP = 0x200
DDSCAPS2_CUBEMAP_FACES = (0x400, 0x800, 0x1000, 0x2000, 0x4000, 0x8000)  # +X -X +Y -Y +Z -Z
DDSCAPS2_CUBEMAP_ALLFACES = 0xFC00
DDSCAPS2_VOLUME = 0x200000

_FACE_LABELS = ("+X", "-X", "+Y", "-Y", "+Z", "-Z")

# FourCCs we recognise only to name them in the error (block-compressed or DX10 files).
_COMPRESSED_FOURCCS = {b"DXT1", b"DXT2", b"DXT3", b"DXT4", b"DXT5", b"ATI1", b"ATI2", b"BC4U", b"BC4S",
                       b"BC5U", b"BC5S", b"RGBG", b"GRGB", b"UYVY", b"YUY2"}


@dataclass(frozen=True)
class FormatInfo:
    """One uncompressed D3DFMT format: how a pixel's bytes split into channels.

    Attributes
    ----------
    name: D3DFMT name without the prefix, e.g. ``"A8R8G8B8"``.
    d3dfmt: the ``D3DFORMAT`` enum value (also the numeric FourCC of the float formats).
    bits: bits per pixel (8, 16, 24, 32, 64 or 128).
    channels: channel names in array order, e.g. ``("R", "G", "B", "A")``.
    masks: integer formats: each channel's bit mask within the little-endian pixel word, in
        ``channels`` order (empty for float formats).
    signed: integer channels are two's complement (the bump-map formats V8U8, Q8W8V8U8, V16U16,
        and the U, V of X8L8V8U8 and L6V5U5).
    unsigned: the channels of a signed format that are unsigned nevertheless: the luminance ``L``
        of the mixed bump-luminance formats X8L8V8U8 and L6V5U5 (D3DFORMAT: "luminance ... unsigned";
        DirectXTex ``DDSPF_X8L8V8U8``/``DDSPF_L6V5U5``).
    float_bits: 0 for integer formats, 16 (half) or 32 (float) for the float formats.
    pf_flags: ``DDS_PIXELFORMAT.dwFlags`` written for this format (``DDPF_FOURCC`` for floats).
    unused_mask: bits present in the pixel but in no channel (the X of ``X8R8G8B8``); the writer
        fills them with ones, as D3DX does.
    """

    name: str
    d3dfmt: int
    bits: int
    channels: tuple[str, ...]
    masks: tuple[int, ...] = ()
    signed: bool = False
    float_bits: int = 0
    pf_flags: int = 0
    unused_mask: int = 0
    unsigned: tuple[str, ...] = ()
    _shifts: tuple[int, ...] = field(init=False, repr=False, compare=False)
    _widths: tuple[int, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        shifts = tuple((m & -m).bit_length() - 1 for m in self.masks)
        widths = tuple(bin(m).count("1") for m in self.masks)
        object.__setattr__(self, "_shifts", shifts)
        object.__setattr__(self, "_widths", widths)

    @property
    def bytes_per_pixel(self) -> int:
        """Bytes per pixel (all supported formats are whole bytes)."""
        return self.bits // 8

    @property
    def is_float(self) -> bool:
        """True for the half/float formats."""
        return self.float_bits > 0

    @property
    def bit_widths(self) -> tuple[int, ...]:
        """Bits of each channel, in ``channels`` order (``float_bits`` each for float formats)."""
        return self._widths if self.masks else (self.float_bits,) * len(self.channels)

    @property
    def shifts(self) -> tuple[int, ...]:
        """Bit position of each integer channel's lowest bit in the pixel word."""
        return self._shifts

    @property
    def dtype(self) -> np.dtype:
        """numpy dtype of unpacked channel values (see the module docstring)."""
        if self.is_float:
            return np.dtype(np.float32)
        widest = max(self._widths)
        if self.signed:
            # An unsigned channel of n bits needs n + 1 bits of a signed integer.
            need = max(w + (ch in self.unsigned) for ch, w in zip(self.channels, self._widths, strict=True))
            return np.dtype(np.int8 if need <= 8 else np.int16)
        return np.dtype(np.uint8 if widest <= 8 else np.uint16)

    @property
    def max_values(self) -> tuple[int, ...]:
        """Largest raw value of each integer channel (``2**w - 1``, or ``2**(w-1) - 1`` if signed)."""
        if self.is_float:
            raise ValueError(f"{self.name} is a float format; it has no integer range")
        return tuple((1 << (w - 1)) - 1 if s else (1 << w) - 1
                     for w, s in zip(self._widths, self.channel_signed, strict=True))

    @property
    def min_values(self) -> tuple[int, ...]:
        """Smallest raw value of each integer channel (0, or ``-2**(w-1)`` if signed)."""
        if self.is_float:
            raise ValueError(f"{self.name} is a float format; it has no integer range")
        return tuple(-(1 << (w - 1)) if s else 0 for w, s in zip(self._widths, self.channel_signed, strict=True))

    @property
    def channel_signed(self) -> tuple[bool, ...]:
        """Whether each channel, in :attr:`channels` order, is two's complement."""
        return tuple(self.signed and ch not in self.unsigned for ch in self.channels)

    def unpack(self, raw: NDArray[np.uint8]) -> NDArray[Any]:
        """Split raw pixel bytes into channels.

        Parameters
        ----------
        raw: (..., bytes_per_pixel) uint8, each pixel's bytes in file (little-endian) order.

        Returns
        -------
        (..., len(channels)) array of :attr:`dtype`: raw integers at each channel's bit width
        (e.g. 0-31 for the R of R5G6B5, -128..127 for the U of V8U8), or float32 values.
        """
        raw = np.ascontiguousarray(raw, dtype=np.uint8)
        if raw.shape[-1:] != (self.bytes_per_pixel,):
            raise ValueError(f"{self.name}: raw pixels need a last axis of {self.bytes_per_pixel} bytes, "
                             f"got shape {raw.shape}")
        lead = raw.shape[:-1]
        if self.is_float:
            ftype = "<f2" if self.float_bits == 16 else "<f4"
            vals = raw.reshape(-1).view(ftype).reshape(*lead, len(self.channels)).astype(np.float32)
            # Signalling NaNs in the file are quieted (the quiet bit set, sign and payload kept), as
            # a hardware half/float load does (IEEE 754-2008 6.2); left signalling, every later
            # widening of the texel would raise the invalid flag.
            nan = np.isnan(vals)
            if nan.any():
                vals.view(np.uint32)[nan] |= np.uint32(0x00400000)
            return vals
        word = np.zeros(lead, dtype=np.uint32)
        for i in range(self.bytes_per_pixel):
            word |= raw[..., i].astype(np.uint32) << np.uint32(8 * i)
        out = np.empty((*lead, len(self.channels)), dtype=self.dtype)
        signs = self.channel_signed
        for c, (mask, shift, width) in enumerate(zip(self.masks, self._shifts, self._widths, strict=True)):
            v = ((word & np.uint32(mask)) >> np.uint32(shift)).astype(np.int64)
            if signs[c]:
                # Two's complement of a ``width``-bit field.
                v = np.where(v >= (1 << (width - 1)), v - (1 << width), v)
            out[..., c] = v
        return out

    def pack(self, values: NDArray[Any]) -> NDArray[np.uint8]:
        """Inverse of :meth:`unpack`.

        Parameters
        ----------
        values: (..., len(channels)) raw channel values: integers within
            [:attr:`min_values`, :attr:`max_values`] per channel, or floats for float formats
            (half formats round to nearest half).

        Returns
        -------
        (..., bytes_per_pixel) uint8 pixel bytes in file order.

        Raises
        ------
        ValueError: wrong channel count, non-integer or out-of-range values.
        """
        values = np.asarray(values)
        if values.shape[-1:] != (len(self.channels),):
            raise ValueError(f"{self.name} has {len(self.channels)} channels "
                             f"({','.join(self.channels)}), got values of shape {values.shape}")
        lead = values.shape[:-1]
        if self.is_float:
            ftype = "<f2" if self.float_bits == 16 else "<f4"
            flat = np.ascontiguousarray(values.astype(ftype)).reshape(-1).view(np.uint8)
            return flat.reshape(*lead, self.bytes_per_pixel)
        if values.dtype.kind not in "iu":
            fvals = values.astype(np.float64)
            if not np.all(np.isfinite(fvals)) or not np.array_equal(fvals, np.round(fvals)):
                raise ValueError(f"{self.name} takes raw integer channel values, got non-integers")
        v = values.astype(np.int64)
        lo = np.array(self.min_values, dtype=np.int64)
        hi = np.array(self.max_values, dtype=np.int64)
        bad = (v < lo) | (v > hi)
        if np.any(bad):
            c = int(np.argwhere(bad)[0][-1])
            raise ValueError(f"{self.name}: channel {self.channels[c]} must be in [{lo[c]}, {hi[c]}] "
                             f"(raw {self._widths[c]}-bit values)")
        word = np.full(lead, self.unused_mask, dtype=np.uint32)
        for c, (shift, width) in enumerate(zip(self._shifts, self._widths, strict=True)):
            field_bits = v[..., c] & ((1 << width) - 1)  # two's complement for signed fields
            word |= (field_bits.astype(np.uint32) << np.uint32(shift))
        out = np.empty((*lead, self.bytes_per_pixel), dtype=np.uint8)
        for i in range(self.bytes_per_pixel):
            out[..., i] = (word >> np.uint32(8 * i)) & np.uint32(0xFF)
        return out


def _fmt(name: str, d3dfmt: int, bits: int, channels: str, masks: tuple[int, ...] = (), *,
         signed: bool = False, float_bits: int = 0, pf_flags: int = 0, unused: int = 0,
         unsigned: str = "") -> FormatInfo:
    return FormatInfo(name, d3dfmt, bits, tuple(channels.split(",")), masks, signed, float_bits,
                      pf_flags, unused, tuple(unsigned.split(",")) if unsigned else ())


_RGBA = DDPF_RGB | DDPF_ALPHAPIXELS
_LUMA = DDPF_LUMINANCE

#: The supported formats by D3DFMT name. Masks are in channel order (R,G,B,A / L / L,A / A / U,V,W,Q).
FORMATS: dict[str, FormatInfo] = {f.name: f for f in (
    _fmt("A8R8G8B8", 21, 32, "R,G,B,A", (0x00FF0000, 0x0000FF00, 0x000000FF, 0xFF000000), pf_flags=_RGBA),
    _fmt("X8R8G8B8", 22, 32, "R,G,B", (0x00FF0000, 0x0000FF00, 0x000000FF), pf_flags=DDPF_RGB,
         unused=0xFF000000),
    _fmt("A8B8G8R8", 32, 32, "R,G,B,A", (0x000000FF, 0x0000FF00, 0x00FF0000, 0xFF000000), pf_flags=_RGBA),
    _fmt("X8B8G8R8", 33, 32, "R,G,B", (0x000000FF, 0x0000FF00, 0x00FF0000), pf_flags=DDPF_RGB,
         unused=0xFF000000),
    _fmt("R8G8B8", 20, 24, "R,G,B", (0xFF0000, 0x00FF00, 0x0000FF), pf_flags=DDPF_RGB),
    _fmt("R5G6B5", 23, 16, "R,G,B", (0xF800, 0x07E0, 0x001F), pf_flags=DDPF_RGB),
    _fmt("A1R5G5B5", 25, 16, "R,G,B,A", (0x7C00, 0x03E0, 0x001F, 0x8000), pf_flags=_RGBA),
    _fmt("A4R4G4B4", 26, 16, "R,G,B,A", (0x0F00, 0x00F0, 0x000F, 0xF000), pf_flags=_RGBA),
    _fmt("G16R16", 34, 32, "R,G", (0x0000FFFF, 0xFFFF0000), pf_flags=DDPF_RGB),
    _fmt("L8", 50, 8, "L", (0xFF,), pf_flags=_LUMA),
    _fmt("A8L8", 51, 16, "L,A", (0x00FF, 0xFF00), pf_flags=_LUMA | DDPF_ALPHAPIXELS),
    _fmt("L16", 81, 16, "L", (0xFFFF,), pf_flags=_LUMA),
    _fmt("A8", 28, 8, "A", (0xFF,), pf_flags=DDPF_ALPHA),
    _fmt("V8U8", 60, 16, "U,V", (0x00FF, 0xFF00), signed=True, pf_flags=DDPF_BUMPDUDV),
    _fmt("Q8W8V8U8", 63, 32, "U,V,W,Q", (0x000000FF, 0x0000FF00, 0x00FF0000, 0xFF000000), signed=True,
         pf_flags=DDPF_BUMPDUDV),
    _fmt("V16U16", 64, 32, "U,V", (0x0000FFFF, 0xFFFF0000), signed=True, pf_flags=DDPF_BUMPDUDV),
    # The bump-luminance formats: signed U, V and an unsigned L (D3DFORMAT; the masks and the
    # DDPF_BUMPLUMINANCE flag as DirectXTex's DDS.h writes them, L in the B mask field).
    _fmt("L6V5U5", 61, 16, "U,V,L", (0x001F, 0x03E0, 0xFC00), signed=True, unsigned="L",
         pf_flags=DDPF_BUMPLUMINANCE),
    _fmt("X8L8V8U8", 62, 32, "U,V,L", (0x000000FF, 0x0000FF00, 0x00FF0000), signed=True, unsigned="L",
         pf_flags=DDPF_BUMPLUMINANCE, unused=0xFF000000),
    _fmt("R16F", 111, 16, "R", float_bits=16, pf_flags=DDPF_FOURCC),
    _fmt("G16R16F", 112, 32, "R,G", float_bits=16, pf_flags=DDPF_FOURCC),
    _fmt("A16B16G16R16F", 113, 64, "R,G,B,A", float_bits=16, pf_flags=DDPF_FOURCC),
    _fmt("R32F", 114, 32, "R", float_bits=32, pf_flags=DDPF_FOURCC),
    _fmt("G32R32F", 115, 64, "R,G", float_bits=32, pf_flags=DDPF_FOURCC),
    _fmt("A32B32G32R32F", 116, 128, "R,G,B,A", float_bits=32, pf_flags=DDPF_FOURCC),
)}

_BY_FOURCC = {f.d3dfmt: f for f in FORMATS.values() if f.is_float}


@dataclass(frozen=True)
class DdsData:
    """The contents of a DDS file.

    Attributes
    ----------
    kind: ``"2d"``, ``"cube"`` or ``"volume"``.
    format: the D3DFMT name without prefix, a key of :data:`FORMATS`.
    levels: mip levels, largest first; each (H, W, C) for 2-D, (6, H, W, C) for a cube (faces
        +X -X +Y -Y +Z -Z), (D, H, W, C) for a volume; raw values of :attr:`FormatInfo.dtype`.
    """

    kind: DdsKind
    format: str
    levels: list[NDArray[Any]]

    @property
    def info(self) -> FormatInfo:
        """The :class:`FormatInfo` of :attr:`format`."""
        return FORMATS[self.format]

    @property
    def width(self) -> int:
        """Width of level 0 in texels."""
        return int(self.levels[0].shape[-2])

    @property
    def height(self) -> int:
        """Height of level 0 in texels."""
        return int(self.levels[0].shape[-3])

    @property
    def depth(self) -> int:
        """Slices of level 0 (volumes), else 1."""
        return int(self.levels[0].shape[0]) if self.kind == "volume" else 1


def _describe_pixelformat(flags: int, fourcc: bytes, bits: int, masks: tuple[int, int, int, int]) -> str:
    if flags & DDPF_FOURCC:
        code = struct.unpack("<I", fourcc)[0]
        text = fourcc.decode("latin-1") if all(32 <= b < 127 for b in fourcc) else str(code)
        return f"FourCC {text!r}"
    return (f"{bits}-bit pixel format flags 0x{flags:x} masks R 0x{masks[0]:08x} G 0x{masks[1]:08x} "
            f"B 0x{masks[2]:08x} A 0x{masks[3]:08x}")


class CompressedDdsError(InputError):
    """A DDS file in a block-compressed or DX10-header format that this reader does not decode."""


_MASK_FIELD = {"R": 0, "G": 1, "B": 2, "A": 3, "L": 0, "U": 0, "V": 1, "W": 2, "Q": 3}
#: Where the bump-luminance formats keep L: the B field (DirectXTex ``DDSPF_L6V5U5``, ``DDSPF_X8L8V8U8``).
_BUMP_LUMINANCE_FIELD = 2


def _mask_fields(f: FormatInfo) -> tuple[int, int, int, int]:
    """The (R, G, B, A) mask fields of ``DDS_PIXELFORMAT`` for an integer format.

    L goes in the R field (in B for the bump-luminance formats) and the bump channels U, V, W, Q in
    R, G, B, A, as D3DX writes them.
    """
    fields = [0, 0, 0, 0]
    for ch, mask in zip(f.channels, f.masks, strict=True):
        bump_l = ch == "L" and f.pf_flags & DDPF_BUMPLUMINANCE
        fields[_BUMP_LUMINANCE_FIELD if bump_l else _MASK_FIELD[ch]] = mask
    return fields[0], fields[1], fields[2], fields[3]


def _pf_class(flags: int) -> int:
    """The pixel-format family bit of ``dwFlags``: BUMPDUDV, BUMPLUMINANCE, LUMINANCE, RGB, or ALPHA-only."""
    for bit in (DDPF_BUMPDUDV, DDPF_BUMPLUMINANCE, DDPF_LUMINANCE, DDPF_RGB, DDPF_ALPHA):
        if flags & bit:
            return bit
    return 0


def _match_format(path: str, flags: int, fourcc: bytes, bits: int,
                  masks: tuple[int, int, int, int]) -> FormatInfo:
    """Find the :data:`FORMATS` entry for a ``DDS_PIXELFORMAT``, or raise InputError naming it."""
    what = _describe_pixelformat(flags, fourcc, bits, masks)
    if flags & DDPF_FOURCC:
        code = struct.unpack("<I", fourcc)[0]
        if code in _BY_FOURCC:
            return _BY_FOURCC[code]
        # Some writers put another D3DFMT number in the FourCC (e.g. 63 for Q8W8V8U8).
        for f in FORMATS.values():
            if f.d3dfmt == code:
                return f
        if fourcc in _COMPRESSED_FOURCCS or fourcc == b"DX10":
            raise CompressedDdsError(f"{path}: unsupported DDS format {what} (block-compressed or DX10 "
                                     f"header; only uncompressed D3D9 formats are read here)")
        raise InputError(f"{path}: unsupported DDS format {what}")
    family = _pf_class(flags)
    r, g, b, a = masks
    # The alpha mask only counts when the flags say there is alpha (old writers leave junk in it).
    if family in (DDPF_RGB, DDPF_LUMINANCE) and not flags & DDPF_ALPHAPIXELS:
        a = 0
    for f in FORMATS.values():
        if f.is_float or f.bits != bits or _pf_class(f.pf_flags) != family:
            continue
        if _mask_fields(f) == (r, g, b, a):
            return f
    raise InputError(f"{path}: unsupported DDS format {what}; supported: {', '.join(FORMATS)}")


def _level_dims(width: int, height: int, depth: int, level: int) -> tuple[int, int, int]:
    return max(1, width >> level), max(1, height >> level), max(1, depth >> level)


def decode_dds(data: bytes, path: str = "<bytes>") -> DdsData:
    """Parse DDS file bytes; ``path`` only names the file in errors. See :func:`read_dds`."""
    if len(data) < 4 or data[:4] != MAGIC:
        raise InputError(f"{path}: not a DDS file (bad magic {data[:4]!r}, expected b'DDS ')")
    if len(data) < 4 + HEADER_SIZE:
        raise InputError(f"{path}: truncated DDS header ({len(data)} bytes, the header needs "
                         f"{4 + HEADER_SIZE})")
    (size, flags, height, width, _pitch, depth, mip_count) = struct.unpack_from("<7I", data, 4)
    pf_size, pf_flags = struct.unpack_from("<2I", data, 76)
    fourcc = data[84:88]
    bits, rmask, gmask, bmask, amask = struct.unpack_from("<5I", data, 88)
    caps, caps2 = struct.unpack_from("<2I", data, 108)
    if size != HEADER_SIZE or pf_size != PIXELFORMAT_SIZE:
        raise InputError(f"{path}: bad DDS header (dwSize {size}, pixel format size {pf_size}; "
                         f"expected {HEADER_SIZE} and {PIXELFORMAT_SIZE})")
    if width == 0 or height == 0:
        raise InputError(f"{path}: DDS image has zero size ({width}x{height})")
    fmt = _match_format(path, pf_flags, fourcc, bits, (rmask, gmask, bmask, amask))

    kind: DdsKind = "2d"
    if caps2 & DDSCAPS2_CUBEMAP:
        kind = "cube"
        missing = [lab for lab, bit in zip(_FACE_LABELS, DDSCAPS2_CUBEMAP_FACES, strict=True)
                   if not caps2 & bit]
        if missing:
            raise InputError(f"{path}: partial cube map (faces {' '.join(missing)} missing); only cube maps "
                             f"with all six faces are supported")
        if width != height:
            raise InputError(f"{path}: cube map faces are {width}x{height}, not square")
    elif caps2 & DDSCAPS2_VOLUME:
        kind = "volume"
    depth = max(1, depth) if kind == "volume" else 1

    levels_n = mip_count if (flags & DDSD_MIPMAPCOUNT and mip_count > 0) else 1
    full_chain = max(width, height, depth).bit_length()
    if levels_n > full_chain:
        raise InputError(f"{path}: DDS header claims {levels_n} mip levels; a {width}x{height} image has at "
                         f"most {full_chain}")

    bpp = fmt.bytes_per_pixel
    sizes = []
    for lv in range(levels_n):
        w, h, d = _level_dims(width, height, depth, lv)
        sizes.append((w, h, d, w * h * d * bpp))
    per_face = sum(s[3] for s in sizes)
    total = per_face * (6 if kind == "cube" else 1)
    offset = 4 + HEADER_SIZE
    avail = len(data) - offset
    if avail < total:
        raise InputError(f"{path}: truncated DDS data ({avail} bytes of pixel data, {kind} {fmt.name} "
                         f"{width}x{height} with {levels_n} levels needs {total})")

    buf = np.frombuffer(data, dtype=np.uint8, count=total, offset=offset)
    levels: list[NDArray[Any]] = []
    if kind == "cube":
        # File order is face-major (each face with its whole chain); arrays are level-major.
        per_level: list[list[NDArray[Any]]] = [[] for _ in range(levels_n)]
        pos = 0
        for _face in range(6):
            for lv, (w, h, _d, nbytes) in enumerate(sizes):
                raw = buf[pos:pos + nbytes].reshape(h, w, bpp)
                per_level[lv].append(fmt.unpack(raw))
                pos += nbytes
        levels = [np.stack(faces) for faces in per_level]
    else:
        pos = 0
        for w, h, d, nbytes in sizes:
            raw = buf[pos:pos + nbytes]
            shape = (d, h, w, bpp) if kind == "volume" else (h, w, bpp)
            levels.append(fmt.unpack(raw.reshape(shape)))
            pos += nbytes
    return DdsData(kind, fmt.name, levels)


def read_dds(path: str | os.PathLike[str]) -> DdsData:
    """Read an uncompressed DDS file.

    Parameters
    ----------
    path: the file.

    Returns
    -------
    :class:`DdsData` with every mip level stored in the file.

    Raises
    ------
    InputError: missing file, bad magic or header, truncated data, unsupported FourCC or pixel
        format (named), partial or non-square cube map. Block-compressed files raise the subclass
        :class:`CompressedDdsError`.
    """
    name = os.fspath(path)
    try:
        data = Path(name).read_bytes()
    except FileNotFoundError:
        raise InputError(f"{name}: no such file") from None
    except OSError as err:
        raise InputError(f"{name}: cannot read ({err.strerror or err})") from None
    return decode_dds(data, name)


def _validate(data: DdsData) -> FormatInfo:
    if data.format not in FORMATS:
        raise ValueError(f"unknown DDS format {data.format!r}; supported: {', '.join(FORMATS)}")
    fmt = FORMATS[data.format]
    if data.kind not in ("2d", "cube", "volume"):
        raise ValueError(f"unknown DDS kind {data.kind!r}; use '2d', 'cube' or 'volume'")
    if not data.levels:
        raise ValueError("a DDS file needs at least one level")
    nd = 3 if data.kind == "2d" else 4
    first = np.asarray(data.levels[0])
    if first.ndim != nd:
        raise ValueError(f"{data.kind} levels must have {nd} axes, level 0 has shape {first.shape}")
    if data.kind == "cube" and (first.shape[0] != 6 or first.shape[1] != first.shape[2]):
        raise ValueError(f"cube levels must be (6, N, N, C) with square faces, level 0 is {first.shape}")
    h, w = first.shape[-3], first.shape[-2]
    d = first.shape[0] if data.kind == "volume" else 1
    if len(data.levels) > max(w, h, d).bit_length():
        raise ValueError(f"{len(data.levels)} levels is more than a full mip chain of {w}x{h}")
    for lv, level in enumerate(data.levels):
        lw, lh, ld = _level_dims(w, h, d, lv)
        want: tuple[int, ...] = (lh, lw, len(fmt.channels))
        if data.kind == "cube":
            want = (6, *want)
        elif data.kind == "volume":
            want = (ld, *want)
        if np.shape(level) != want:
            raise ValueError(f"level {lv} must have shape {want} for {data.kind} {fmt.name}, "
                             f"got {np.shape(level)}")
    return fmt


def encode_dds(data: DdsData) -> bytes:
    """Serialise :class:`DdsData` to DDS file bytes (legacy header, no DX10 extension).

    Raises
    ------
    ValueError: unknown format or kind, level shapes that are not a mip chain, or channel values
        out of the format's range (see :meth:`FormatInfo.pack`).
    """
    fmt = _validate(data)
    first = np.asarray(data.levels[0])
    h, w = first.shape[-3], first.shape[-2]
    d = first.shape[0] if data.kind == "volume" else 1
    n = len(data.levels)
    flags = DDSD_CAPS | DDSD_HEIGHT | DDSD_WIDTH | DDSD_PIXELFORMAT | DDSD_PITCH
    caps = DDSCAPS_TEXTURE
    caps2 = 0
    if n > 1:
        flags |= DDSD_MIPMAPCOUNT
        caps |= DDSCAPS_COMPLEX | DDSCAPS_MIPMAP
    if data.kind == "cube":
        caps |= DDSCAPS_COMPLEX
        caps2 |= DDSCAPS2_CUBEMAP | DDSCAPS2_CUBEMAP_ALLFACES
    elif data.kind == "volume":
        flags |= DDSD_DEPTH
        caps |= DDSCAPS_COMPLEX
        caps2 |= DDSCAPS2_VOLUME
    pitch = (w * fmt.bits + 7) // 8
    masks = (0, 0, 0, 0) if fmt.is_float else _mask_fields(fmt)
    fourcc = struct.pack("<I", fmt.d3dfmt) if fmt.is_float else b"\0\0\0\0"
    header = struct.pack("<7I", HEADER_SIZE, flags, h, w, pitch, d if data.kind == "volume" else 0,
                         n if n > 1 else 0)
    header += b"\0" * 44
    header += struct.pack("<2I", PIXELFORMAT_SIZE, fmt.pf_flags) + fourcc
    header += struct.pack("<5I", 0 if fmt.is_float else fmt.bits, *masks)
    header += struct.pack("<4I", caps, caps2, 0, 0) + b"\0" * 4
    assert len(header) == HEADER_SIZE
    chunks = [MAGIC, header]
    if data.kind == "cube":
        for face in range(6):
            for level in data.levels:
                chunks.append(fmt.pack(np.asarray(level)[face]).tobytes())
    else:
        for level in data.levels:
            chunks.append(fmt.pack(np.asarray(level)).tobytes())
    return b"".join(chunks)


def atomic_write_bytes(path: str | os.PathLike[str], payload: bytes) -> None:
    """Write ``payload`` to ``path`` as part of the active :class:`ps14.outputs.OutputSet` (or a
    set of its own): checked and renamed into place only when every output succeeded.

    Raises InputError naming ``path`` if the folder is not writable or the write fails.
    """
    from ps14.outputs import OutputSet

    with OutputSet.join() as outs:
        outs.write_bytes(path, payload)


def write_dds(path: str | os.PathLike[str], data: DdsData) -> None:
    """Write :class:`DdsData` as an uncompressed DDS file, atomically (temporary file + rename).

    Raises
    ------
    InputError: the file cannot be written (names the path), or the data does not fit its format
        or kind (the ValueError of :func:`encode_dds`, with the path).
    """
    name = os.fspath(path)
    try:
        payload = encode_dds(data)
    except ValueError as err:
        raise InputError(f"{name}: {err}") from None
    atomic_write_bytes(name, payload)


def default_format(dtype: np.dtype, channels: int) -> str:
    """A natural format for writing arrays of this dtype and channel count.

    uint8: 1 -> L8, 2 -> A8L8 (L,A), 3 -> X8R8G8B8, 4 -> A8R8G8B8; int8: 2 -> V8U8, 4 -> Q8W8V8U8;
    uint16: 1 -> L16, 2 -> G16R16; float16: 1/2/4 -> R16F/G16R16F/A16B16G16R16F; other floats:
    1/2/4 -> R32F/G32R32F/A32B32G32R32F (3 float channels need an added alpha: no 3-channel float
    format exists in D3D9).
    """
    dt = np.dtype(dtype)
    table: dict[tuple[str, int], str] = {
        ("u1", 1): "L8", ("u1", 2): "A8L8", ("u1", 3): "X8R8G8B8", ("u1", 4): "A8R8G8B8",
        ("i1", 2): "V8U8", ("i1", 4): "Q8W8V8U8", ("u2", 1): "L16", ("u2", 2): "G16R16",
        ("i2", 2): "V16U16",
        ("f2", 1): "R16F", ("f2", 2): "G16R16F", ("f2", 4): "A16B16G16R16F",
        ("f4", 1): "R32F", ("f4", 2): "G32R32F", ("f4", 4): "A32B32G32R32F",
    }
    key = (f"{dt.kind}{dt.itemsize}" if dt.kind != "f" or dt.itemsize == 2 else "f4", channels)
    if key not in table:
        raise ValueError(f"no DDS format for {channels}-channel {dt} data; "
                         f"choose one of {', '.join(FORMATS)}")
    return table[key]
