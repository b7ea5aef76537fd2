"""Cube textures that ``ps14.run`` can sample: :func:`diffuse_cube`, :func:`diffuse_cube_from_probe`,
:func:`reflection_cube`. The builders in :mod:`.lights`, :mod:`.sh` and :mod:`.convolve` return float
faces; this module stores them in a texture format, by default 8-bit A8R8G8B8 as the chapter's
hardware did, and says what clipped on the way.
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ps14.cubemaps import probe_method
from ps14.cubemaps.lights import Light, check_size, diffuse_from_lights, reflection_from_lights
from ps14.diagnostics import InputError
from ps14.textures.texture import Texture, texture_cube


@dataclass(frozen=True)
class ClipReport:
    """What the conversion into an 8-bit texture lost.

    Attributes
    ----------
    exposure: the scale applied before quantising.
    clipped_fraction: share of texel channels outside the stored range after scaling (above 1.0,
        saturated to 255, for 8-bit UNORM; outside [-1, 1] for the signed formats).
    peak: the largest value after scaling; the largest magnitude for the signed formats (whose
        unsigned L also clips below 0, so ``clipped_fraction``, not the peak, says whether
        anything clipped).
    clipped_to: how the message names the range, ``"at 1.0"`` or e.g. ``"to [-1, 1]"``.
    """

    exposure: float
    clipped_fraction: float
    peak: float
    clipped_to: str = "at 1.0"

    def __str__(self) -> str:
        # Three decimals while they read well; a huge exposure's peak (1e308) in exponent form.
        peak = f"{self.peak:.3f}" if abs(self.peak) < 1e6 else f"{self.peak:.4g}"
        if self.clipped_fraction == 0:
            return f"exposure {self.exposure:g}: nothing clipped (peak {peak})"
        return (f"exposure {self.exposure:g}: {100 * self.clipped_fraction:.2f}% of texel channels clipped "
                f"{self.clipped_to} (peak {peak})")


def to_unorm8(faces: NDArray[Any], exposure: float = 1.0) -> tuple[NDArray[np.uint8], ClipReport]:
    """Float faces -> 8-bit: ``floor(clamp(x * exposure, 0, 1) * 255 + 0.5)``, with a clip report."""
    x = np.asarray(faces, dtype=np.float64) * exposure
    report = ClipReport(float(exposure), float(np.mean(x > 1.0)), float(x.max(initial=0.0)))
    return np.floor(np.clip(x, 0.0, 1.0) * 255 + 0.5).astype(np.uint8), report


def _texture(faces: NDArray[Any], format: str, exposure: float, filter: str,
             **sampler: Any) -> tuple[Texture, ClipReport | None]:
    if faces.dtype == np.uint8:  # hardware accumulation already wrote 8-bit texels
        return texture_cube(faces, format="X8R8G8B8", filter=filter, **sampler), None  # type: ignore[arg-type]
    if format in ("A8R8G8B8", "X8R8G8B8"):
        u8, report = to_unorm8(faces, exposure)
        return texture_cube(u8, format="X8R8G8B8", filter=filter, **sampler), report  # type: ignore[arg-type]
    f = np.asarray(faces, dtype=np.float32) * np.float32(exposure)
    f = np.concatenate([f, np.ones(f.shape[:-1] + (1,), np.float32)], axis=-1)
    return texture_cube(f, format=format, filter=filter, **sampler), None  # type: ignore[arg-type]


def diffuse_cube(lights: Light | Iterable[Light] = (), ambient: Sequence[float] = (0.0, 0.0, 0.0), size: int = 32,
                 accumulate: Any = "float", format: str = "X8R8G8B8", filter: str = "linear",
                 center: Sequence[float] = (0.0, 0.0, 0.0), **sampler: Any) -> Texture:
    """The chapter's diffuse cube map: ambient plus each light's max(0, n.l) times its colour.

    Parameters
    ----------
    lights: :class:`~ps14.DirectionalLight` / :class:`~ps14.PointLight` values (any number).
    ambient: the colour the map is cleared to.
    size: face size in texels (32 in the chapter).
    accumulate: ``float`` (exact sum, then quantised once) or ``hardware`` (each light a saturating
        8-bit additive pass, rounded at each pass).
    format: ``X8R8G8B8`` (8-bit, as the hardware) or a float format such as ``A32B32G32R32F``.
    filter: the stage's filter; addressing is per-face clamp (cube maps never wrap).
    """
    faces = diffuse_from_lights(lights, ambient=ambient, size=size, accumulate=accumulate, center=center)
    return _texture(faces, format, 1.0, filter, **sampler)[0]


def reflection_cube(lights: Light | Iterable[Light] = (), size: int = 32, exponent: float = 32.0,
                    ambient: Sequence[float] = (0.0, 0.0, 0.0), accumulate: Any = "float",
                    probe: Any = None, format: str = "X8R8G8B8", exposure: float = 1.0, filter: str = "linear",
                    center: Sequence[float] = (0.0, 0.0, 0.0), **sampler: Any) -> Texture:
    """The matching reflection map: each light a highlight lobe colour*max(0, r.l)^exponent, or a
    probe (path, texture, lat-long array or (6, M, M, C) faces) resampled to ``size`` with filtering."""
    if probe is not None:
        faces: NDArray[Any] = _probe_faces(probe, size)
    else:
        faces = reflection_from_lights(lights, size=size, exponent=exponent, ambient=ambient,
                                       accumulate=accumulate, center=center)
    return _texture(faces, format, exposure, filter, **sampler)[0]


def _probe_faces(probe: Any, size: int | None) -> NDArray[np.float64]:
    """A probe given as a path, a lat-long array or cube faces -> (6, N, N, 3) float faces.

    Non-finite radiance is an error naming the probe; negative radiance (lossy EXR storage leaves
    tiny negative values) reads as 0.
    """
    name = str(probe) if isinstance(probe, (str, os.PathLike)) else "probe"
    faces = _probe_values(probe, size)
    bad = int(np.count_nonzero(~np.isfinite(faces)))
    if bad:
        raise InputError(f"{name}: {bad} texel channel(s) are NaN or infinite; a light probe holds finite radiance")
    return np.clip(faces, 0.0, None)


def _probe_values(probe: Any, size: int | None) -> NDArray[np.float64]:
    from ps14.textures import layouts

    if isinstance(probe, (str, os.PathLike)):
        faces, _ = layouts.read_cube(probe, "auto", size)
    else:
        arr = _probe_array(probe)
        if arr.ndim == 4:
            if arr.shape[0] != 6 or arr.shape[1] != arr.shape[2] or arr.shape[1] < 1:
                raise InputError(f"probe: cube faces must be (6, N, N, C) (+X -X +Y -Y +Z -Z), got shape {arr.shape}")
            faces = arr if size is None or arr.shape[1] == size else layouts.resample_cube(arr, size)
        elif arr.ndim == 3:
            faces = layouts.cube_from_image(arr, "auto", size)
        else:
            raise InputError(f"probe: expected a file, a texture (ps14.load_cube / load_texture), an (H, W, C) map "
                             f"or (6, N, N, C) faces, got {type(probe).__name__} of shape {arr.shape}")
    raw = np.asarray(faces)
    f = raw[..., :3].astype(np.float64)
    if raw.dtype == np.uint8:
        return f / 255.0
    if raw.dtype.kind in "iu":
        raise InputError("probe: give linear radiance as float values (an 8-bit or float image or cube); "
                         f"packed integer texels of dtype {raw.dtype} are not radiance")
    return f


def _probe_array(probe: Any) -> NDArray[Any]:
    """A probe given in memory as an array: a :class:`~ps14.Texture` (a cube from
    :func:`ps14.load_cube`, a lat-long map from :func:`ps14.load_texture`) as the values its level 0
    means (floats as they are, UNORM texels in [0, 1]); anything else as ``np.asarray``."""
    if isinstance(probe, Texture):
        from ps14.textures.formats import get_format, unit_values

        if probe.kind == "volume":
            raise InputError("probe: a volume texture is no light probe; give a cube map or a lat-long image")
        return unit_values(get_format(probe.format), probe.levels[0])
    return np.asarray(probe)


def diffuse_cube_from_probe(probe: Any, size: int = 32, method: str = "sh9", exposure: float = 1.0,
                            format: str = "X8R8G8B8", filter: str = "linear", input_size: int | None = 64,
                            report: bool = False, **options: Any) -> Texture | tuple[Texture, ClipReport | None]:
    """A diffuse (irradiance / pi) cube map from a light probe.

    Parameters
    ----------
    probe: a file any cube layout loads (equirectangular, angular, cross, DDS, EXR or HDR), a texture
        :func:`ps14.load_cube` or :func:`ps14.load_texture` returned, a lat-long array or (6, M, M, C)
        faces, in linear radiance.
    size: output face size. method: ``brute``, ``sh9`` or ``sh25``.
    exposure: scale before quantising into an 8-bit format.
    input_size: the probe is resampled to faces of this size first (brute force is O(N_in^2 N_out^2));
        ``None`` keeps the file's resolution (SH methods also take lat-long arrays directly).
    report: also return the :class:`ClipReport` of the 8-bit conversion.
    options: passed to the method (``window=`` for SH, ``progress=`` for brute force).
    """
    check_size(size)
    fn = probe_method(method)
    out = fn(_probe_faces(probe, input_size), size=size, **options)
    tex, clip = _texture(np.asarray(out), format, exposure, filter)
    return (tex, clip) if report else tex
