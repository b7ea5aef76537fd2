"""Textures from and to files: :func:`load_texture`, :func:`load_cube`, :func:`save_texture`,
:func:`save_cube`. The file formats and layouts are :mod:`ps14.textures.io`, ``dds`` and ``layouts``;
this module turns what they read into :class:`~ps14.textures.texture.Texture` values and back.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ps14.diagnostics import InputError
from ps14.textures import dds, io, layouts
from ps14.textures.texture import Texture, texture_2d, texture_cube, texture_volume

PathLike = str | os.PathLike[str]


def _float_format(channels: int) -> str:
    return {1: "R32F", 2: "G32R32F", 3: "A32B32G32R32F", 4: "A32B32G32R32F"}[channels]


def _rgba_float(pixels: NDArray[Any]) -> NDArray[np.float32]:
    """Float pixels as 1, 2 or 4 channels (RGB gets alpha 1), the shapes float formats take."""
    p = np.asarray(pixels, dtype=np.float32)
    if p.shape[-1] == 3:
        p = np.concatenate([p, np.ones(p.shape[:-1] + (1,), dtype=np.float32)], axis=-1)
    return p


def load_texture(path: PathLike, filter: Any = "linear", address: Any = "wrap", mips: bool = False,
                 **sampler_fields: Any) -> Texture:
    """A texture from an image file (PNG, TGA, BMP, JPEG, EXR, HDR) or a DDS file (2D, cube or volume).

    8-bit images become A8R8G8B8 (X8R8G8B8 for RGB, L8 / A8L8 for grey); float images the matching
    32-bit float format. A DDS file keeps its format and its mip chain.

    Raises
    ------
    InputError: missing, unreadable, truncated or unsupported file, naming it.
    """
    from ps14.arguments import path as path_argument

    p = Path(path_argument("load_texture", path, "ps14.load_texture('bricks.png')"))
    if p.suffix.lower() == ".dds":
        data = dds.read_dds(p)
        makers: dict[str, Any] = {"2d": texture_2d, "cube": texture_cube, "volume": texture_volume}
        make = makers[data.kind]
        extra = list(data.levels[1:]) or mips
        return make(data.levels[0], format=data.format, filter=filter, address=address,
                    mips=extra, **sampler_fields)
    img = io.read_image(p)
    pixels = _rgba_float(img.pixels) if img.is_float else img.pixels
    fmt = _float_format(img.channels) if img.is_float else None
    return texture_2d(pixels, format=fmt, filter=filter, address=address, mips=mips, **sampler_fields)


def load_cube(path: PathLike | Sequence[PathLike], layout: Any = "auto", size: int | None = None,
              filter: Any = "linear", **options: Any) -> Texture:
    """A cube texture from a DDS cube, six files, a cross, a strip, a lat-long or an angular map.

    Parameters
    ----------
    path: the file, or six face files in the order +X -X +Y -Y +Z -Z, or a pattern such as
        ``"sky_{face}.png"``.
    layout: ``auto`` (by aspect ratio), ``hcross``, ``vcross``, ``hstrip``, ``vstrip``, ``latlong``,
        ``angular``.
    size: face size; maps are resampled with filtering (not point lookups).
    options: ``rotate_y_degrees`` and ``flip_u`` orient lat-long and angular maps; other keywords
        are sampler-state fields.
    """
    from ps14.arguments import path as path_argument

    if not isinstance(path, (list, tuple)):
        path_argument("load_cube", path, "ps14.load_cube('sky.exr') or six face files")
    orient = {k: options.pop(k) for k in ("rotate_y_degrees", "flip_u", "supersample") if k in options}
    faces, info = layouts.read_cube(path, layout, size, **orient)
    if info.is_float:
        return texture_cube(_rgba_float(faces), format=_float_format(faces.shape[-1]), filter=filter, **options)
    if info.dds is not None and size is None:
        return texture_cube(info.dds.levels[0], format=info.dds.format, filter=filter,
                            mips=list(info.dds.levels[1:]) or False, **options)
    return texture_cube(faces, filter=filter, **options)


def texture_pixels(tex: Texture, level: int = 0) -> NDArray[Any]:
    """A texture level as image pixels: uint8 RGBA for 8-bit UNORM formats, float32 values otherwise
    (narrower UNORM fields such as R5G6B5's are divided by their own 2**n - 1)."""
    from ps14.textures.formats import unit_values

    raw = np.asarray(tex.levels[level])
    if raw.dtype == np.uint8 and not tex.info.signed and all(d == 255 for d in tex.info.divisors):
        return raw  # 8-bit UNORM channels are image bytes as they are
    return np.asarray(unit_values(tex.info, raw), dtype=np.float32)


def save_texture(tex: Texture, path: PathLike) -> None:
    """Write a 2D texture's level 0 as an image (PNG, EXR, ...), or the texture with its mips as DDS.

    DDS output is A8R8G8B8 for 8-bit unsigned textures and A32B32G32R32F otherwise (the RGBA values
    the texture samples, missing channels filled).
    """
    from ps14.arguments import path as path_argument

    if not isinstance(tex, Texture):
        from ps14.diagnostics import ArgumentError

        hint = ("save_texture(texture, path): the texture first, then the path" if isinstance(tex, (str, os.PathLike))
                else "save_texture(ps14.texture_2d(array), path), or save_cube(faces, path) for (6, N, N, C) faces")
        raise ArgumentError(f"save_texture takes a ps14.Texture, not {type(tex).__name__}; {hint}")
    p = Path(path_argument("save_texture", path, "ps14.save_texture(texture, 'out.png')"))
    if p.suffix.lower() == ".dds":
        levels = [texture_pixels(tex, i) for i in range(len(tex.levels))]
        fmt = "A8R8G8B8" if levels[0].dtype == np.uint8 else "A32B32G32R32F"
        dds.write_dds(p, dds.DdsData(tex.kind, fmt, levels))
        return
    if tex.kind != "2d":
        raise InputError(f"{p}: a {tex.kind} texture is written with save_cube or as .dds")
    io.write_image(p, texture_pixels(tex))


def save_cube(cube: Texture | NDArray[Any], path: PathLike, layout: Any = "hcross") -> None:
    """Write a cube texture (or (6, N, N, C) faces) as a PNG/EXR cross, strip, lat-long or DDS cube."""
    if isinstance(cube, Texture):
        if cube.kind != "cube":
            raise InputError(f"{path}: save_cube needs a cube texture, not a {cube.kind} one")
        if Path(path).suffix.lower() == ".dds":
            save_texture(cube, path)
            return
        faces = texture_pixels(cube)
    else:
        faces = np.asarray(cube)
    layouts.write_cube(path, faces, layout)
