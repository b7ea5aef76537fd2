"""Textures and sampler states: what a texture stage holds and how it is set up.

A :class:`Texture` is a mip chain of decoded RGBA levels (see :mod:`ps14.textures.formats` for the
storage: raw integers at each format's bit width, or float32) plus the default
:class:`SamplerState` of the stage it is bound to. :mod:`ps14.textures.sampler` samples it.

Array layouts (level 0 first; row 0 is v = 0, the top of the image):

* ``2d``: (H, W, 4); texel (row i, column j) has its centre at (u, v) = ((j + 0.5)/W, (i + 0.5)/H).
* ``cube``: (6, N, N, 4), faces +X, -X, +Y, -Y, +Z, -Z (``D3DCUBEMAP_FACES``); face row = t,
  column = s, as :mod:`ps14.textures.cubegeom`.
* ``volume``: (D, H, W, 4); slice k has its centre at w = (k + 0.5)/D.

References
----------
docs/reference.md (texld); D3D9 ``D3DSAMPLERSTATETYPE`` (D3DSAMP_ADDRESSU/V/W, BORDERCOLOR, MAGFILTER,
MINFILTER, MIPFILTER, MIPMAPLODBIAS, MAXMIPLEVEL); D3DX ``D3DX_FILTER_BOX`` for mip generation.
"""

from __future__ import annotations

import dataclasses
import numbers
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Literal, get_args

import numpy as np
from numpy.typing import NDArray

from ps14.diagnostics import InputError, PS14Error
from ps14.textures import cubegeom
from ps14.textures.cubegeom import TieRule, ZeroSign
from ps14.textures.formats import TexelFormat, get_format, infer_format, to_rgba

AddressMode = Literal["wrap", "mirror", "clamp", "border", "mirroronce"]
FilterMode = Literal["point", "linear"]
MipFilter = Literal["none", "point", "linear"]
TextureKind = Literal["2d", "cube", "volume"]
MipSpec = bool | Literal["box"] | Sequence[NDArray[Any]]

_ADDRESS = get_args(AddressMode)
_FILTERS = get_args(FilterMode)
_MIPS = get_args(MipFilter)
_TIES = get_args(TieRule)
_ZEROS = get_args(ZeroSign)


@dataclass(frozen=True)
class SamplerState:
    """The sampler state of one texture stage (D3D9 ``IDirect3DDevice9::SetSamplerState``).

    Attributes
    ----------
    address_u, address_v, address_w: D3DSAMP_ADDRESSU/V/W: ``wrap`` (D3DTADDRESS_WRAP, default),
        ``mirror``, ``clamp``, ``border`` (taps outside the texture read ``border_color``) or
        ``mirroronce`` (mirror once about 0, then clamp). Applied per axis to every tap index.
        Cube maps ignore them: each face is clamped at its edges (D3D9 has no seamless filtering,
        docs/cubemaps.md).
    border_color: D3DSAMP_BORDERCOLOR as (r, g, b, a) in [0, 1]. D3D9 holds it as a D3DCOLOR;
        the sampler quantises it to the texture's format like a texel (see ``sampler``).
    mag_filter, min_filter: D3DSAMP_MAGFILTER / MINFILTER: ``point`` (default) or ``linear``.
        The magnification filter applies where the LOD is <= 0, the minification one where > 0.
    mip_filter: D3DSAMP_MIPFILTER: ``none`` (level 0, default), ``point`` (nearest level) or
        ``linear`` (blend the two nearest levels).
    lod_bias: D3DSAMP_MIPMAPLODBIAS, added to the computed LOD (levels; float).
    max_mip_level: D3DSAMP_MAXMIPLEVEL: the most detailed level that may be used (0 = level 0).
    cube_tie, cube_zero_sign: face-selection rules for cube maps, see
        :data:`ps14.textures.cubegeom.DEFAULT_TIE` and :data:`~ps14.textures.cubegeom.DEFAULT_ZERO_SIGN`.
    """

    address_u: AddressMode = "wrap"
    address_v: AddressMode = "wrap"
    address_w: AddressMode = "wrap"
    border_color: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    mag_filter: FilterMode = "point"
    min_filter: FilterMode = "point"
    mip_filter: MipFilter = "none"
    lod_bias: float = 0.0
    max_mip_level: int = 0
    cube_tie: TieRule = cubegeom.DEFAULT_TIE
    cube_zero_sign: ZeroSign = cubegeom.DEFAULT_ZERO_SIGN

    def __post_init__(self) -> None:
        for name in ("address_u", "address_v", "address_w"):
            _check_choice(name, getattr(self, name), _ADDRESS)
        _check_choice("mag_filter", self.mag_filter, _FILTERS)
        _check_choice("min_filter", self.min_filter, _FILTERS)
        _check_choice("mip_filter", self.mip_filter, _MIPS)
        _check_choice("cube_tie", self.cube_tie, _TIES)
        _check_choice("cube_zero_sign", self.cube_zero_sign, _ZEROS)
        try:
            bc = tuple(float(c) for c in self.border_color)
        except (TypeError, ValueError):
            raise PS14Error(f"border_color must be 4 numbers (r, g, b, a), "
                            f"got {self.border_color!r}") from None
        if len(bc) != 4 or not all(np.isfinite(bc)):
            raise PS14Error(f"border_color must be 4 finite numbers (r, g, b, a), got {self.border_color!r}")
        object.__setattr__(self, "border_color", bc)
        from ps14 import arguments

        object.__setattr__(self, "lod_bias", arguments.finite_number("lod_bias", self.lod_bias))
        level = self.max_mip_level
        if isinstance(level, numbers.Real) and not isinstance(level, bool) and float(level).is_integer():
            level = int(level)  # 2.0 is level 2
        object.__setattr__(self, "max_mip_level", arguments.whole_number("max_mip_level (a mip level index)",
                                                                         level, minimum=0))

    def replace(self, **changes: Any) -> SamplerState:
        """A copy with some fields changed; also accepts the shorthands ``filter`` (min + mag),
        ``address`` (all three axes) and ``mip`` (mip_filter)."""
        return dataclasses.replace(self, **_expand(changes))

    @classmethod
    def parse(cls, text: str, base: SamplerState | None = None) -> SamplerState:
        """A sampler state from a CLI string such as ``"filter:linear,address:clamp,mip:point,
        lodbias:0.5,border:1;0;0;1"``.

        Keys: ``filter`` (min + mag), ``min``, ``mag``, ``mip``, ``address`` (all axes),
        ``address_u``/``u``, ``address_v``/``v``, ``address_w``/``w``, ``border`` (r;g;b;a),
        ``lodbias``, ``maxmip``, ``tie``, ``zerosign``; full field names work too. Unset keys keep
        the values of ``base`` (default: :class:`SamplerState` defaults).

        Raises
        ------
        PS14Error: unknown key or value, naming the valid ones.
        """
        changes: dict[str, Any] = {}
        for item in (p.strip() for p in text.split(",")):
            if not item:
                continue
            key, sep, value = item.partition(":")
            if not sep:
                key, sep, value = item.partition("=")
            key, value = key.strip().lower(), value.strip().lower()
            if not sep or not value:
                raise PS14Error(f"sampler setting {item!r} needs key:value; keys: {', '.join(_PARSE_KEYS)}")
            if key not in _PARSE_KEYS:
                raise PS14Error(f"unknown sampler setting {key!r}; valid keys: {', '.join(_PARSE_KEYS)}")
            target, kind = _PARSE_KEYS[key]
            if kind == "float":
                try:
                    changes[target] = float(value)
                except ValueError:
                    raise PS14Error(f"sampler setting {key} takes a number, got {value!r}") from None
            elif kind == "int":
                try:
                    changes[target] = int(value)
                except ValueError:
                    raise PS14Error(f"sampler setting {key} takes an integer, got {value!r}") from None
            elif kind == "color":
                parts = [p for p in value.replace(" ", ";").split(";") if p]
                try:
                    rgba = tuple(float(p) for p in parts)
                except ValueError:
                    rgba = ()
                if len(rgba) != 4:
                    raise PS14Error(f"sampler setting border takes r;g;b;a numbers, got {value!r}")
                changes[target] = rgba
            else:
                choices = kind
                if value not in choices:
                    raise PS14Error(f"sampler setting {key} must be one of {', '.join(choices)}, "
                                    f"got {value!r}")
                changes[target] = value
        return (base or cls()).replace(**changes)


def _check_choice(name: str, value: Any, choices: tuple[str, ...]) -> None:
    if value not in choices:
        raise PS14Error(f"sampler {name} must be one of {', '.join(choices)}, got {value!r}")


_PARSE_KEYS: dict[str, tuple[str, Any]] = {
    "filter": ("filter", _FILTERS), "min": ("min_filter", _FILTERS), "mag": ("mag_filter", _FILTERS),
    "min_filter": ("min_filter", _FILTERS), "mag_filter": ("mag_filter", _FILTERS),
    "mip": ("mip_filter", _MIPS), "mip_filter": ("mip_filter", _MIPS),
    "address": ("address", _ADDRESS), "u": ("address_u", _ADDRESS), "v": ("address_v", _ADDRESS),
    "w": ("address_w", _ADDRESS), "address_u": ("address_u", _ADDRESS),
    "address_v": ("address_v", _ADDRESS), "address_w": ("address_w", _ADDRESS),
    "border": ("border_color", "color"), "border_color": ("border_color", "color"),
    "lodbias": ("lod_bias", "float"), "lod_bias": ("lod_bias", "float"),
    "maxmip": ("max_mip_level", "int"), "max_mip_level": ("max_mip_level", "int"),
    "tie": ("cube_tie", _TIES), "cube_tie": ("cube_tie", _TIES),
    "zerosign": ("cube_zero_sign", _ZEROS), "cube_zero_sign": ("cube_zero_sign", _ZEROS),
}


def _expand(changes: dict[str, Any]) -> dict[str, Any]:
    """Resolve the ``filter`` and ``address`` shorthands into fields; reject unknown names."""
    out = dict(changes)
    if "mip" in out:
        out.setdefault("mip_filter", out.pop("mip"))
    if "filter" in out:
        f = out.pop("filter")
        out.setdefault("min_filter", f)
        out.setdefault("mag_filter", f)
    if "address" in out:
        a = out.pop("address")
        for axis in ("address_u", "address_v", "address_w"):
            out.setdefault(axis, a)
    valid = {f.name for f in dataclasses.fields(SamplerState)}
    bad = sorted(set(out) - valid)
    if bad:
        raise PS14Error(f"unknown sampler field(s) {', '.join(bad)}; valid: filter, address, "
                        f"{', '.join(sorted(valid))}")
    return out


@dataclass(frozen=True)
class Texture:
    """A mip chain of decoded RGBA levels and the default sampler state of its stage.

    Attributes
    ----------
    kind: ``2d``, ``cube`` or ``volume``.
    format: D3DFMT name (a key of :data:`ps14.textures.formats.FORMATS`), e.g. ``"A8R8G8B8"``.
    levels: the mip chain, level 0 first: (H, W, 4), (6, N, N, 4) or (D, H, W, 4) arrays of the
        format's storage dtype (raw integers at the channel's bit width: uint8 for formats of at
        most 8 bits per channel, uint16 for 16-bit UNORM, int8/int16 raw two's complement for the
        signed formats, float32 for float formats), missing channels filled (formats.to_rgba).
        Arrays are made read-only.
    sampler: the stage's default :class:`SamplerState`.
    """

    kind: TextureKind
    format: str
    levels: tuple[NDArray[Any], ...]
    sampler: SamplerState = field(default_factory=SamplerState)
    #: Per-texture cache of sampler-ready level arrays (filled by ps14.textures.sampler).
    _cache: dict[Any, Any] = field(default_factory=dict, init=False, repr=False, compare=False, hash=False)

    def __post_init__(self) -> None:
        if self.kind not in ("2d", "cube", "volume"):
            raise PS14Error(f"texture kind must be 2d, cube or volume, got {self.kind!r}")
        fmt = get_format(self.format)
        object.__setattr__(self, "format", fmt.name)
        if not self.levels:
            raise InputError("a texture needs at least one level")
        levels: list[NDArray[Any]] = []
        nd = 3 if self.kind == "2d" else 4
        for i, lv in enumerate(self.levels):
            a = np.asarray(lv)
            if a.ndim != nd or a.shape[-1] != 4:
                raise InputError(f"texture level {i} must have shape {_layout(self.kind)}, got {a.shape}")
            if a.dtype != fmt.dtype:
                raise InputError(f"texture level {i} of format {fmt.name} must be {fmt.dtype}, got {a.dtype}")
            if self.kind == "cube" and (a.shape[0] != 6 or a.shape[1] != a.shape[2]):
                raise InputError(f"cube level {i} must be (6, N, N, 4), got {a.shape}")
            if min(a.shape[:-1]) < 1:
                raise InputError(f"texture level {i} is empty: {a.shape}")
            if i > 0:
                want = _half_shape(levels[-1].shape, self.kind)
                if a.shape != want:
                    raise InputError(f"texture level {i} must have shape {want} (half of level {i - 1}, "
                                     f"at least 1), got {a.shape}")
            # A read-only contiguous view: no copy of a fresh array, and nobody can edit it through us.
            a = np.ascontiguousarray(a).view()
            a.flags.writeable = False
            levels.append(a)
        object.__setattr__(self, "levels", tuple(levels))

    @property
    def info(self) -> TexelFormat:
        """The format's decode description."""
        return get_format(self.format)

    @property
    def width(self) -> int:
        """Level-0 width in texels (the face size N for cube maps)."""
        return int(self.levels[0].shape[-2])

    @property
    def height(self) -> int:
        """Level-0 height in texels (N for cube maps)."""
        return int(self.levels[0].shape[-3])

    @property
    def depth(self) -> int:
        """Level-0 depth in slices for volumes; 1 for 2-D textures; 6 (faces) for cube maps."""
        return int(self.levels[0].shape[0]) if self.kind != "2d" else 1

    @property
    def size(self) -> int:
        """The face size N of a cube map, else the width."""
        return self.width

    @property
    def mip_count(self) -> int:
        return len(self.levels)

    def with_sampler(self, **changes: Any) -> Texture:
        """The same texture with sampler fields changed (shorthands ``filter`` and ``address`` work)."""
        return dataclasses.replace(self, sampler=self.sampler.replace(**changes))


def _layout(kind: str) -> str:
    return {"2d": "(H, W, 4)", "cube": "(6, N, N, 4)", "volume": "(D, H, W, 4)"}[kind]


def _half_shape(shape: tuple[int, ...], kind: str) -> tuple[int, ...]:
    """The next level's shape: every spatial size floor(n/2), at least 1 (cube faces stay 6)."""
    if kind == "cube":
        n = max(1, shape[1] // 2)
        return (6, n, n, 4)
    return tuple(max(1, s // 2) for s in shape[:-1]) + (4,)


# -- mip generation -------------------------------------------------------------------------------

def _box_axis(a: NDArray[Any], axis: int) -> NDArray[Any]:
    """Sum of texel pairs (2i, 2i+1) along an axis; a size-1 axis pairs the texel with itself."""
    n = a.shape[axis]
    if n == 1:
        return a + a
    m = n // 2
    even = np.take(a, np.arange(0, 2 * m, 2), axis=axis)
    odd = np.take(a, np.arange(1, 2 * m, 2), axis=axis)
    return even + odd


def generate_mips(level0: NDArray[Any], kind: TextureKind) -> tuple[NDArray[Any], ...]:
    """The full mip chain of a level by the box filter, down to 1 texel.

    Each texel of level k+1 is the average of the 2x2 (volumes: 2x2x2) block (2i..2i+1, 2j..2j+1)
    of level k; sizes are ``floor(n/2)``, at least 1 (an odd last row/column is dropped, a size-1
    axis averages the texel with itself), as D3DX_FILTER_BOX. Integer formats round half up
    (``floor(sum/count + 1/2)``, exact integers), float formats average in float64 and store float32.
    Missing channels stay at their default (the average of a constant).

    Parameters
    ----------
    level0: decoded RGBA level, (H, W, 4), (6, N, N, 4) or (D, H, W, 4).
    kind: ``2d``, ``cube`` or ``volume``.

    Returns
    -------
    The levels, ``level0`` first, same dtype.
    """
    a = np.asarray(level0)
    axes = {"2d": (0, 1), "cube": (1, 2), "volume": (0, 1, 2)}[kind]
    levels = [a]
    cur = a
    while any(cur.shape[ax] > 1 for ax in axes):
        acc = cur.astype(np.float64 if cur.dtype.kind == "f" else np.int64)
        for ax in axes:
            acc = _box_axis(acc, ax)
        count = 2 ** len(axes)
        if cur.dtype.kind == "f":
            nxt = (acc / count).astype(cur.dtype)
        else:
            nxt = ((acc + count // 2) // count).astype(cur.dtype)
        levels.append(np.ascontiguousarray(nxt))
        cur = nxt
    return tuple(levels)


# -- constructors ---------------------------------------------------------------------------------

def _source_array(array: Any, what: str, spatial: int) -> NDArray[Any]:
    a = np.asarray(array)
    if a.ndim == spatial:
        a = a[..., None]
    if a.ndim != spatial + 1:
        raise InputError(f"{what} must be an array of {spatial} spatial axes plus channels, "
                         f"got shape {a.shape}")
    if a.shape[-1] not in (1, 2, 3, 4):
        raise InputError(f"{what} must have 1-4 channels in its last axis, got shape {a.shape}")
    if min(a.shape[:-1]) < 1:
        raise InputError(f"{what} is empty: shape {a.shape}")
    return a


def _make(kind: TextureKind, src: NDArray[Any], format: str | None, filter: FilterMode,
          address: AddressMode, mips: MipSpec, sampler_fields: dict[str, Any], what: str) -> Texture:
    fmt = get_format(format if format is not None else infer_format(src.dtype, src.shape[-1]))
    level0 = to_rgba(fmt, src, what)
    if mips is True or mips == "box":
        levels = generate_mips(level0, kind)
    elif mips is False or mips is None:
        levels = (level0,)
    elif isinstance(mips, str):
        raise InputError(f"{what}: mips must be False, True, 'box' or a sequence of levels, got {mips!r}")
    else:
        extra = []
        for i, m in enumerate(mips):
            lv = np.asarray(m)
            if kind == "cube" and lv.ndim == 3:
                lv = lv[..., None]
            spatial = 3 if kind != "2d" else 2
            lv = _source_array(lv, f"{what} mip level {i + 1}", spatial)
            extra.append(to_rgba(fmt, lv, f"{what} mip level {i + 1}"))
        # A sequence may repeat level 0 first; accept both forms.
        if extra and extra[0].shape == level0.shape:
            extra = extra[1:]
        levels = (level0, *extra)
    state = SamplerState().replace(filter=filter, address=address, **sampler_fields)
    return Texture(kind, fmt.name, tuple(levels), state)


def texture_2d(array: NDArray[Any], format: str | None = None, filter: FilterMode = "point",
               address: AddressMode = "wrap", mips: MipSpec = False, **sampler_fields: Any) -> Texture:
    """A 2-D texture from raw channel values.

    Parameters
    ----------
    array: (H, W, C) (or (H, W) for one channel) raw values in the format's channel order
        (:mod:`ps14.textures.formats`): uint8 0-255 for 8-bit formats (C = 4 -> A8R8G8B8 as R,G,B,A;
        3 -> X8R8G8B8; 1 -> L8; 2 -> A8L8 as L,A), float for float formats (4 -> A32B32G32R32F,
        2 -> G32R32F, 1 -> R32F), int8 for V8U8 (U,V) / Q8W8V8U8 (U,V,W,Q); other formats (R5G6B5
        as raw 0-31/0-63/0-31, A4R4G4B4, ...) by name.
    format: D3DFMT name; inferred from dtype and C when omitted.
    filter: min and mag filter; address: all axes; further :class:`SamplerState` fields by name.
    mips: False (level 0 only), True or ``"box"`` (:func:`generate_mips`), or the further levels
        as arrays like ``array`` (level 0 may be repeated first).

    Raises
    ------
    InputError: bad shape, dtype, value range or level sizes, naming what is wrong.
    """
    src = _source_array(array, "2-D texture", 2)
    return _make("2d", src, format, filter, address, mips, sampler_fields, "2-D texture")


def texture_cube(faces: NDArray[Any] | Sequence[NDArray[Any]], format: str | None = None,
                 filter: FilterMode = "point", address: AddressMode = "clamp", mips: MipSpec = False,
                 **sampler_fields: Any) -> Texture:
    """A cube map from six square faces in the order +X, -X, +Y, -Y, +Z, -Z.

    Parameters
    ----------
    faces: (6, N, N, C) array, or a sequence of six (N, N, C) arrays (row = t, column = s, see
        :mod:`ps14.textures.cubegeom`); raw values as :func:`texture_2d`.
    format, filter, mips, sampler_fields: as :func:`texture_2d`. ``address`` is stored in the state
        but cube sampling always clamps at face edges (D3D9, no seamless filtering).

    Raises
    ------
    InputError: not six faces, faces not square or not all the same size, bad dtype or range.
    """
    if isinstance(faces, np.ndarray):
        arr = faces
        if arr.ndim == 3:
            arr = arr[..., None]
    else:
        seq = [np.asarray(f) for f in faces]
        if len(seq) != 6:
            raise InputError(f"a cube map needs 6 faces (+X, -X, +Y, -Y, +Z, -Z), got {len(seq)}")
        seq = [f[..., None] if f.ndim == 2 else f for f in seq]
        shapes = {f.shape for f in seq}
        if len(shapes) != 1:
            raise InputError(f"cube faces must all have the same shape, got {sorted(shapes)}")
        arr = np.stack(seq)
    if arr.ndim != 4 or arr.shape[0] != 6:
        raise InputError(f"cube faces must be (6, N, N, C), got shape {arr.shape}")
    if arr.shape[1] != arr.shape[2]:
        raise InputError(f"cube faces must be square, got {arr.shape[1]}x{arr.shape[2]}")
    src = _source_array(arr, "cube map", 3)
    return _make("cube", src, format, filter, address, mips, sampler_fields, "cube map")


def texture_volume(array: NDArray[Any], format: str | None = None, filter: FilterMode = "point",
                   address: AddressMode = "wrap", mips: MipSpec = False, **sampler_fields: Any) -> Texture:
    """A volume texture from (D, H, W, C) raw values (slice 0 at w = 0); as :func:`texture_2d`."""
    src = _source_array(array, "volume texture", 3)
    return _make("volume", src, format, filter, address, mips, sampler_fields, "volume texture")


def stage_binding(stage: int, value: Any) -> tuple[Texture, SamplerState | None]:
    """A ``textures={stage: ...}`` entry -> ``(texture, sampler_state or None)``.

    Takes a :class:`~ps14.Texture` (what ``texture_2d``/``texture_cube``/``texture_volume``,
    ``load_texture`` and ``load_cube`` return) or a ``(texture, sampler_state)`` pair.
    """
    from ps14.arguments import describe
    from ps14.diagnostics import ArgumentError

    if isinstance(value, Texture):
        return value, value.sampler
    if isinstance(value, tuple) and len(value) == 2 and isinstance(value[0], Texture):
        if value[1] is not None and not isinstance(value[1], SamplerState):
            raise ArgumentError(f"textures={{{stage}: (texture, state)}}: the state must be a ps14.SamplerState, "
                                f"not {describe(value[1])}")
        return value[0], value[1]
    if type(value).__module__.startswith("numpy") or isinstance(value, list):
        hint = f"use textures={{{stage}: ps14.texture_2d(array)}} (or texture_cube / texture_volume)"
    elif isinstance(value, (str, os.PathLike)):
        hint = f"load the file first: textures={{{stage}: ps14.load_texture({os.fspath(value)!r})}} (or load_cube)"
    else:
        hint = f"give a ps14.Texture or a (texture, ps14.SamplerState) pair, e.g. {{{stage}: ps14.texture_2d(array)}}"
    raise ArgumentError(f"textures={{{stage}: ...}}: got {describe(value)}; {hint}")


__all__ = ["SamplerState", "Texture", "stage_binding", "AddressMode", "FilterMode", "MipFilter", "TextureKind",
           "texture_2d", "texture_cube", "texture_volume", "generate_mips"]
