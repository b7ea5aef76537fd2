"""Brennan's dynamic diffuse cube map: clear to the ambient colour, add every light's lit hemisphere.

The builders here work on plain float arrays of faces, shape ``(6, N, N, 3)``, in the face order
and texel-centre convention of :mod:`ps14.textures.cubegeom` (0 +X, 1 -X, 2 +Y, 3 -Y, 4 +Z, 5 -Z;
``[face, row, col]`` with ``row`` along ``t`` and ``col`` along ``s``). Texture objects wrap them
elsewhere.

The method's distant-light assumption
-------------------------------------
A cube map indexed by the normal alone cannot know where on the object a point lies, so every
light is reduced to one direction and one colour *seen from the object's centre* (``center``):
a :class:`PointLight`'s direction, Direct3D attenuation and range cut-off are evaluated there
once and used for every texel. This is exactly the approximation the chapter states ("it fits
when the object can be contained in an environment map").

Accumulation models
-------------------
``accumulate="float"``
    float64 sum ``ambient + sum_k colour_k * max(0, n . l_k)`` at each texel-centre direction
    ``n``, returned as float32 and *not* clamped (values above 1 are kept, as an HDR target would).
``accumulate="hardware"``
    The chapter's hardware path: the map is an 8-bit render target, cleared to the ambient colour,
    then one additive-blend pass per light. Modelled per channel as::

        acc   = min(255, floor(255 * ambient + 0.5))           # the clear, quantised to 8 bits
        pass  = min(255, floor(255 * colour * max(0, n.l) + 0.5))  # each pass's output, rounded
        acc   = min(255, acc + pass)                           # saturating blend, once per light

    and returned as uint8. Rounding is round-half-up (``floor(x + 0.5)``), the usual float-to-UNORM
    conversion; the product is formed in float64 as ``(255 * colour) * max(0, n.l)``. Because every
    pass is >= 0, the sequence of saturating adds equals ``min(255, acc0 + sum of passes)`` (once the
    sum reaches 255 it stays there), which is how it is evaluated, vectorised over lights. The
    difference from quantising the float sum once is the accumulated per-pass rounding (up to
    0.5 LSB per light) and the saturation at 1.0.

References
----------
docs/cubemaps.md, "What a diffuse cube map holds" (clear to ambient, add max(0, N.L) per light, 8-bit
saturating blend; a light's colour is already the E/pi-style diffuse term); Brennan, "Diffuse Cube
Mapping" (ShaderX, 2002). D3DLIGHT9 for the light fields:
``Direction`` is the way the light travels; attenuation ``1 / (a0 + a1 d + a2 d^2)``; no light
beyond ``Range``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from ps14.diagnostics import InputError
from ps14.textures.cubegeom import texel_directions

Vec3 = tuple[float, float, float]
Accumulate = Literal["float", "hardware"]

#: Elements of one (texels x lights) block: bounds the working memory (2 MiB of float64) whatever
#: the number of lights; blocks this size stay in cache and measured fastest (about 2x over 8 MiB).
_BLOCK_ELEMENTS = 1 << 18
#: At most this many texels per block, so large maps still batch several lights per product.
_BLOCK_ROWS = 8192


def _vec3(value: object, what: str, *, nonnegative: bool = False) -> Vec3:
    """Validate a 3-component finite vector and return it as a tuple of floats."""
    if value is None:
        raise InputError(f"{what} is missing: give three numbers (x, y, z)")
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{what} must be three numbers, got {value!r}") from exc
    if arr.shape != (3,):
        raise InputError(f"{what} must have exactly 3 components, got shape {arr.shape} ({value!r})")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{what} has a non-finite component (NaN or inf): {value!r}")
    if nonnegative and np.any(arr < 0):
        raise InputError(f"{what} must have components >= 0, got {value!r}")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


def check_size(size: object, what: str = "size") -> int:
    """Validate a cube face size (texels per edge): an integer 1 to :data:`ps14.limits.MAX_FACE`.
    Returns it as ``int``."""
    if isinstance(size, bool) or not isinstance(size, (int, np.integer)):
        raise InputError(f"{what} must be a positive integer (texels per face edge), got {size!r}")
    from ps14.limits import check_face

    return check_face(int(size), what)


@dataclass(frozen=True)
class DirectionalLight:
    """A distant light, as ``D3DLIGHT_DIRECTIONAL``.

    Parameters
    ----------
    direction: (x, y, z) the way the light *travels* (D3DLIGHT9 ``Direction``), any non-zero length;
        the surface sees it from ``l = -normalize(direction)``.
    color: (r, g, b) >= 0, the diffuse term a white Lambertian surface facing the light shows
        (so a texel facing it gains exactly ``color``); may exceed 1 for HDR.

    Raises
    ------
    InputError: missing, zero or non-finite direction; negative or non-finite colour.
    """

    direction: Vec3
    color: Vec3 = (1.0, 1.0, 1.0)

    def __post_init__(self) -> None:
        d = _vec3(self.direction, "DirectionalLight direction")
        if math.hypot(*d) == 0.0:
            raise InputError("DirectionalLight direction is the zero vector: it must point somewhere")
        object.__setattr__(self, "direction", d)
        object.__setattr__(self, "color", _vec3(self.color, "DirectionalLight color", nonnegative=True))

    def at(self, center: Sequence[float] = (0.0, 0.0, 0.0),
           ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(l, colour)``: unit vector towards the light and its colour; ``center`` is unused."""
        d = np.asarray(self.direction, dtype=np.float64)
        return -d / np.linalg.norm(d), np.asarray(self.color, dtype=np.float64)


@dataclass(frozen=True)
class PointLight:
    """A point light, as ``D3DLIGHT_POINT``, reduced to a distant light at the object's centre.

    Parameters
    ----------
    position: (x, y, z) world position.
    color: (r, g, b) >= 0, the diffuse term at unit attenuation.
    attenuation: (a0, a1, a2) >= 0, not all zero: colour is scaled by ``1 / (a0 + a1 d + a2 d^2)``
        with ``d`` the distance from the centre (D3D's formula; default (1, 0, 0) = none).
    range: the light contributes nothing when ``d > range`` (D3D's cut-off); > 0, default infinite.

    Raises
    ------
    InputError: missing or non-finite position, negative colour or attenuation, all-zero
        attenuation, non-positive range. :meth:`at` raises when the light sits at the centre.
    """

    position: Vec3
    color: Vec3 = (1.0, 1.0, 1.0)
    attenuation: Vec3 = (1.0, 0.0, 0.0)
    range: float = math.inf

    def __post_init__(self) -> None:
        object.__setattr__(self, "position", _vec3(self.position, "PointLight position"))
        object.__setattr__(self, "color", _vec3(self.color, "PointLight color", nonnegative=True))
        att = _vec3(self.attenuation, "PointLight attenuation", nonnegative=True)
        if att == (0.0, 0.0, 0.0):
            raise InputError("PointLight attenuation (a0, a1, a2) is all zero: 1/(a0 + a1 d + a2 d^2) "
                             "would divide by zero; use (1, 0, 0) for no attenuation")
        object.__setattr__(self, "attenuation", att)
        try:
            rng = float(self.range)
        except (TypeError, ValueError) as exc:
            raise InputError(f"PointLight range must be a number, got {self.range!r}") from exc
        if math.isnan(rng) or rng <= 0:
            raise InputError(f"PointLight range must be > 0, got {self.range!r}")
        object.__setattr__(self, "range", rng)

    def at(self, center: Sequence[float] = (0.0, 0.0, 0.0),
           ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """``(l, colour)`` seen from ``center``: unit vector towards the light, attenuated colour.

        Outside ``range`` the colour is zero (the direction is still returned).
        """
        c = np.asarray(_vec3(center, "center"), dtype=np.float64)
        v = np.asarray(self.position, dtype=np.float64) - c
        d = float(np.linalg.norm(v))
        if d == 0.0:
            raise InputError(f"PointLight at {self.position} sits at the centre {tuple(c)}: its direction "
                             "is undefined; move it or the centre")
        a0, a1, a2 = self.attenuation
        scale = 0.0 if d > self.range else 1.0 / (a0 + a1 * d + a2 * d * d)
        return v / d, np.asarray(self.color, dtype=np.float64) * scale


Light = DirectionalLight | PointLight


def light_arrays(lights: Light | Iterable[Light], center: Sequence[float] = (0.0, 0.0, 0.0),
                 ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Reduce lights to ``(L, C)``: (K, 3) unit vectors towards the lights, (K, 3) colours at ``center``."""
    if isinstance(lights, (DirectionalLight, PointLight)):
        lights = [lights]
    try:
        items = list(lights)
    except TypeError as exc:
        raise InputError("lights must be a light or an iterable of lights, "
                         f"got {type(lights).__name__}") from exc
    centre = _vec3(center, "center")
    dirs = np.zeros((len(items), 3))
    cols = np.zeros((len(items), 3))
    for k, light in enumerate(items):
        if not isinstance(light, (DirectionalLight, PointLight)):
            raise InputError(f"lights[{k}] is a {type(light).__name__}, not a DirectionalLight or PointLight")
        dirs[k], cols[k] = light.at(centre)
    return dirs, cols


def _check_accumulate(accumulate: str) -> None:
    if accumulate not in ("float", "hardware"):
        raise InputError(f"accumulate must be 'float' or 'hardware', got {accumulate!r}")


def quantise_unorm8(x: NDArray[np.float64] | float) -> NDArray[np.float64]:
    """The float-to-8-bit step of the hardware model: ``min(255, max(0, floor(255 x + 0.5)))`` (as float)."""
    return np.clip(np.floor(np.asarray(x, dtype=np.float64) * 255.0 + 0.5), 0.0, 255.0)


def accumulate_lobes(directions: NDArray[np.float64], dirs: NDArray[np.float64], cols: NDArray[np.float64],
                     ambient: Sequence[float], accumulate: Accumulate = "float", exponent: float = 1.0,
                     ) -> NDArray[np.float32] | NDArray[np.uint8]:
    """``ambient + sum_k cols_k * max(0, n . dirs_k)^exponent`` at every direction, in either model.

    Parameters
    ----------
    directions: (..., 3) unit lookup directions ``n``.
    dirs, cols: (K, 3) unit light vectors and colours (from :func:`light_arrays`).
    ambient: (r, g, b) >= 0, the clear colour.
    accumulate: ``"float"`` (float32 result, unclamped) or ``"hardware"`` (uint8, module docstring).
    exponent: > 0; 1 gives the diffuse hemisphere, larger values a highlight lobe.

    Returns
    -------
    (..., 3) float32 or uint8.
    """
    _check_accumulate(accumulate)
    amb = np.asarray(_vec3(ambient, "ambient", nonnegative=True), dtype=np.float64)
    shape = directions.shape[:-1]
    n = np.ascontiguousarray(directions.reshape(-1, 3), dtype=np.float64)
    p = n.shape[0]
    hardware = accumulate == "hardware"
    acc = np.empty((p, 3), dtype=np.float64)
    acc[:] = quantise_unorm8(amb) if hardware else amb
    k = dirs.shape[0]
    # Chunk the lights (and, for huge maps, the texels) so one block holds <= _BLOCK_ELEMENTS values.
    rows = max(1, min(p, _BLOCK_ROWS))
    step = max(1, _BLOCK_ELEMENTS // rows)
    scaled = cols * 255.0
    for r0 in range(0, p, rows):
        nr = n[r0:r0 + rows]
        for k0 in range(0, k, step):
            cosines = nr @ dirs[k0:k0 + step].T  # (rows, chunk) n . l
            np.maximum(cosines, 0.0, out=cosines)
            if exponent != 1.0:
                np.power(cosines, exponent, out=cosines)
            if not hardware:
                acc[r0:r0 + rows] += cosines @ cols[k0:k0 + step]
                continue
            # One rounded, saturated 8-bit pass per light and channel; the passes are summed exactly
            # (integers in float64) and saturated once at the end, equal to saturating each add.
            passes = np.empty_like(cosines)
            for c in range(3):
                np.multiply(cosines, scaled[k0:k0 + step, c], out=passes)
                np.add(passes, 0.5, out=passes)
                np.floor(passes, out=passes)
                np.minimum(passes, 255.0, out=passes)
                acc[r0:r0 + rows, c] += passes.sum(axis=1)
    if hardware:
        return np.minimum(acc, 255.0).astype(np.uint8).reshape(*shape, 3)
    return acc.astype(np.float32).reshape(*shape, 3)


def diffuse_from_lights(lights: Light | Iterable[Light], ambient: Sequence[float] = (0.0, 0.0, 0.0),
                        size: int = 32, accumulate: Accumulate = "float",
                        center: Sequence[float] = (0.0, 0.0, 0.0)) -> NDArray[np.float32] | NDArray[np.uint8]:
    """Brennan's diffuse cube map of a set of lights: ``ambient + sum_k colour_k max(0, n . l_k)``.

    Parameters
    ----------
    lights: a light or an iterable of :class:`DirectionalLight` / :class:`PointLight` (may be empty).
    ambient: (r, g, b) >= 0, the colour the map is cleared to.
    size: face size N >= 1 (texels per edge); the chapter uses 32.
    accumulate: ``"float"`` (float32, unclamped float64 sum) or ``"hardware"`` (uint8, the 8-bit
        saturating, per-pass-rounded blend of the module docstring).
    center: (x, y, z), where point lights are evaluated (the distant-light assumption).

    Returns
    -------
    (6, N, N, 3) float32 or uint8, values at the texel-centre directions of
    :func:`ps14.textures.cubegeom.texel_directions`. Exact for each light at texel centres
    (docs/cubemaps.md).

    Notes
    -----
    Cost is 6 N^2 K dot products (6144 K at N = 32), evaluated as a (texels x lights) matrix product
    in blocks of 2^18 values (2 MiB), so memory stays bounded for any number of lights. Measured:
    1,000 lights into 32x32 in about 17 ms (float) and 60 ms (hardware) on the 2-core test machine.

    References
    ----------
    docs/cubemaps.md ("What a diffuse cube map holds").
    """
    n = check_size(size)
    dirs, cols = light_arrays(lights, center)
    return accumulate_lobes(texel_directions(n), dirs, cols, ambient, accumulate)


def reflection_from_lights(lights: Light | Iterable[Light], size: int = 32, exponent: float = 32.0,
                           ambient: Sequence[float] = (0.0, 0.0, 0.0), accumulate: Accumulate = "float",
                           center: Sequence[float] = (0.0, 0.0, 0.0),
                           ) -> NDArray[np.float32] | NDArray[np.uint8]:
    """The matching reflection (specular) cube map: each light a highlight lobe around its direction.

    Texel value ``ambient + sum_k colour_k * max(0, r . l_k)^exponent``, where ``r`` is the texel's
    direction (the map is looked up with the reflection vector) and ``l_k`` points to light k from
    ``center`` (a Phong lobe, as the chapter's figure 1 shows a light as a highlight).

    Parameters
    ----------
    lights, ambient, accumulate, center: as :func:`diffuse_from_lights`.
    size: face size N >= 1.
    exponent: Phong exponent > 0 (finite); 1 reproduces the diffuse map.

    Returns
    -------
    (6, N, N, 3) float32 or uint8.

    References
    ----------
    docs/cubemaps.md; Brennan's figures 1 and 2; cmft's cos^p lobes.
    """
    n = check_size(size)
    try:
        p = float(exponent)
    except (TypeError, ValueError) as exc:
        raise InputError(f"exponent must be a number > 0, got {exponent!r}") from exc
    if not math.isfinite(p) or p <= 0:
        raise InputError(f"exponent must be a finite number > 0, got {exponent!r}")
    dirs, cols = light_arrays(lights, center)
    return accumulate_lobes(texel_directions(n), dirs, cols, ambient, accumulate, exponent=p)
