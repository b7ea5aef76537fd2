"""Cube maps from and to image layouts: six files, crosses, strips, DDS cubes, lat-long and angular maps.

All cube arrays are ``(6, N, N, C)`` in ``D3DCUBEMAP_FACES`` order (+X, -X, +Y, -Y, +Z, -Z), each face
stored as Direct3D stores it (row 0 is ``t`` near 0, column 0 is ``s`` near 0); the face geometry is
:mod:`ps14.textures.cubegeom`'s and is not repeated here.

World frame and map conventions
-------------------------------
Direct3D's left-handed, y-up world: +X right, +Y up, +Z forward (into the screen).

Lat-long (equirectangular, width = 2 x height). Pixel ``(row, col)`` has its centre at
``u = (col + 0.5) / W``, ``v = (row + 0.5) / H``; ``theta = pi v`` from +Y, ``phi = 2 pi (u - 1/2)``,
and ``direction = (sin theta sin phi, cos theta, sin theta cos phi)``. So the top row is +Y, the
bottom row -Y, the centre column +Z, ``u = 3/4`` is +X, ``u = 1/4`` is -X and the left/right seam
is -Z; longitude grows clockwise seen from above (from +Z towards +X). Reason: a viewer inside the
sphere facing +Z sees +X on the right, so the panorama reads unmirrored, left to right, as in every
viewer; it is also the USC/Debevec lat-long convention ("the image centre is forward", spec
docs/cubemaps.md) with its right-handed forward -Z carried to D3D's forward +Z, so Poly Haven
and USC probes load the right way round.

Angular map (Debevec "light probe", square). With ``a = 2 (col + 0.5)/W - 1`` (right) and
``b = 1 - 2 (row + 0.5)/H`` (up), ``r = sqrt(a^2 + b^2)`` <= 1 and ``angle = pi r`` from forward:
``direction = (sin(pi r) a / r, sin(pi r) b / r, cos(pi r))``. The centre is forward (+Z), image
right is +X and image up is +Y, the rim is -Z (backwards). Debevec's page prints a forward formula
with the centre at -z but an inverse with ``acos(Dz)`` (centre at +z) (docs/cubemaps.md); we take
the printed inverse ``(a, b) = (Dx, Dy) acos(Dz) / (pi sqrt(Dx^2 + Dy^2))`` read in D3D's frame, which
is also "the centre is straight forward". The centre region then looks the same as the centre of a
lat-long map. Pixels outside the unit circle are unused.

Orientation options (all layouts): ``rotate_y_degrees`` turns the environment about +Y from +Z
towards +X (with 90, what the map shows at its centre lands on the +X face); ``flip_u`` mirrors the
map left-right first (x -> -x), for maps authored with longitude growing the other way (e.g. for a
right-handed renderer). Rotation and mirroring of cube layouts (crosses, strips, DDS) resample.

Cross layouts (the CubeMapGen / HDRShop / cmft convention; cmft ``src/cmft/image.cpp``
``imageCrossFromCubemap`` draws the same diagrams)::

    horizontal cross 4:3      vertical cross 3:4
         [+Y]                      [+Y]
    [-X] [+Z] [+X] [-Z]       [-X] [+Z] [+X]
         [-Y]                      [-Y]
                                   [-Z]  (rotated 180 degrees)

Faces in the horizontal cross and all but -Z in the vertical cross are copied unrotated, which
makes every shared edge of the cross an edge of the cube (checked in the tests with
``cubegeom.texel_directions``). Strips are 6:1 / 1:6 in face order, unrotated.

Resampling
----------
Lat-long, angular and cube sources are resampled by integrating over each target texel: ``k x k``
sub-texel directions, bilinear source lookups (lat-long: wrap in longitude, clamp at the poles;
angular: clamp; cube: per face, clamped at face edges), weighted by the sub-texel solid angle
``(1 + sc^2 + tc^2)^(-3/2)``. A source more than twice as fine as the target is first halved by 2x2
box averaging (which keeps its integral), then ``k = ceil(2 ratio) + 1`` (at least 2) puts the
sub-samples at most half a source pixel apart. Measured: a smooth closed-form field is reproduced
to 5e-4 at 32x32 from 512-pixel maps; the mean radiance of the real probes (whose clipped suns
are one or two pixels, the worst case) is kept to 0.5 % at 256x256 and 2 % at 16x16. Integer
(8-bit) sources give results rounded back to their dtype; float sources give float32.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ps14.diagnostics import InputError
from ps14.textures import cubegeom, dds
from ps14.textures.io import read_image, write_image

Layout = Literal["auto", "hcross", "vcross", "hstrip", "vstrip", "latlong", "angular"]
CubeLayout = Literal["hcross", "vcross", "hstrip", "vstrip", "latlong", "angular", "dds", "faces"]

#: Placeholders of a six-file pattern, per face in +X -X +Y -Y +Z -Z order; e.g. "sky_{face}.png".
FACE_TOKENS: dict[str, tuple[str, ...]] = {
    "face": ("posx", "negx", "posy", "negy", "posz", "negz"),
    "short": ("px", "nx", "py", "ny", "pz", "nz"),
    "name": cubegeom.FACE_NAMES,
    "index": ("0", "1", "2", "3", "4", "5"),
}

#: (row, column) of each face in units of the face size; -Z of the vertical cross is also rotated 180.
HCROSS_CELLS: tuple[tuple[int, int], ...] = ((1, 2), (1, 0), (0, 1), (2, 1), (1, 1), (1, 3))
VCROSS_CELLS: tuple[tuple[int, int], ...] = ((1, 2), (1, 0), (0, 1), (2, 1), (1, 1), (3, 1))
_GRID = {"hcross": (3, 4), "vcross": (4, 3), "hstrip": (1, 6), "vstrip": (6, 1)}
_CELLS = {"hcross": HCROSS_CELLS, "vcross": VCROSS_CELLS,
          "hstrip": tuple((0, f) for f in range(6)), "vstrip": tuple((f, 0) for f in range(6))}

_MAX_RATIO = 2.0  # halve the source (2x2 box) until it is at most this many times finer than the target
_CHUNK = 1 << 20  # sub-samples per vectorised batch, bounds memory (~100 MB peak for 4 channels)

Lookup = Callable[[NDArray[np.float64]], NDArray[np.float64]]


# ----------------------------------------------------------------------------------------------
# Map <-> direction
# ----------------------------------------------------------------------------------------------

def _to_map_frame(d: NDArray[np.floating], rotate_y_degrees: float, flip_u: bool) -> NDArray[np.float64]:
    """World directions to the map's own frame: undo the rotation, then the mirror."""
    m: NDArray[np.float64] = np.asarray(d, dtype=np.float64)
    if rotate_y_degrees:
        a = math.radians(rotate_y_degrees)
        c, s = math.cos(a), math.sin(a)
        x, z = m[..., 0], m[..., 2]
        # R(-a): the inverse of turning +Z towards +X by a.
        m = np.stack([c * x - s * z, m[..., 1], s * x + c * z], axis=-1)
    if flip_u:
        m = m * np.array([-1.0, 1.0, 1.0])
    return m


def _to_world_frame(d: NDArray[np.float64], rotate_y_degrees: float, flip_u: bool) -> NDArray[np.float64]:
    """Map-frame directions to the world: mirror, then rotate (inverse of :func:`_to_map_frame`)."""
    d = np.asarray(d, dtype=np.float64)
    if flip_u:
        d = d * np.array([-1.0, 1.0, 1.0])
    if rotate_y_degrees:
        a = math.radians(rotate_y_degrees)
        c, s = math.cos(a), math.sin(a)
        x, z = d[..., 0], d[..., 2]
        d = np.stack([c * x + s * z, d[..., 1], -s * x + c * z], axis=-1)
    return d


def latlong_to_direction(u: NDArray[np.floating] | float, v: NDArray[np.floating] | float, *,
                         rotate_y_degrees: float = 0.0, flip_u: bool = False) -> NDArray[np.float64]:
    """Unit directions of lat-long coordinates.

    Parameters
    ----------
    u, v: lat-long coordinates in [0, 1] (u left to right, v top to bottom), broadcastable.
    rotate_y_degrees, flip_u: orientation of the map in the world, see the module docstring.

    Returns
    -------
    (..., 3) unit world directions: ``v = 0`` is +Y, ``u = 1/2`` is +Z, ``u = 3/4`` is +X.
    """
    theta = np.pi * np.asarray(v, dtype=np.float64)
    phi = 2.0 * np.pi * (np.asarray(u, dtype=np.float64) - 0.5)
    st = np.sin(theta)
    d = np.stack(np.broadcast_arrays(st * np.sin(phi), np.cos(theta), st * np.cos(phi)), axis=-1)
    return _to_world_frame(d, rotate_y_degrees, flip_u)


def direction_to_latlong(d: NDArray[np.floating], *, rotate_y_degrees: float = 0.0,
                         flip_u: bool = False) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Lat-long coordinates ``(u, v)`` in [0, 1] of (..., 3) directions (any length > 0)."""
    m = _to_map_frame(d, rotate_y_degrees, flip_u)
    x, y, z = m[..., 0], m[..., 1], m[..., 2]
    length = np.sqrt(x * x + y * y + z * z)
    safe = np.where(length > 0, length, 1.0)
    u = np.arctan2(x, z) / (2.0 * np.pi) + 0.5
    v = np.arccos(np.clip(y / safe, -1.0, 1.0)) / np.pi
    return u, v


def angular_to_direction(a: NDArray[np.floating] | float, b: NDArray[np.floating] | float, *,
                         rotate_y_degrees: float = 0.0, flip_u: bool = False) -> NDArray[np.float64]:
    """Unit directions of angular-map coordinates.

    Parameters
    ----------
    a, b: coordinates in [-1, 1], ``a`` to the right and ``b`` up; radius ``r`` <= 1 is the angle
        from forward (+Z) in units of pi. Points with r > 1 continue the formula (past the back).
    rotate_y_degrees, flip_u: orientation, see the module docstring.

    Returns
    -------
    (..., 3) unit world directions; (0, 0) is +Z, (1/2, 0) is +X, (0, 1/2) is +Y.
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    r = np.hypot(a, b)
    # sin(pi r) / r -> pi as r -> 0; avoid 0/0 at the centre.
    k = np.where(r > 1e-12, np.sin(np.pi * r) / np.where(r > 1e-12, r, 1.0), np.pi)
    d = np.stack(np.broadcast_arrays(k * a, k * b, np.cos(np.pi * r)), axis=-1)
    return _to_world_frame(d, rotate_y_degrees, flip_u)


def direction_to_angular(d: NDArray[np.floating], *, rotate_y_degrees: float = 0.0,
                         flip_u: bool = False) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Angular-map coordinates ``(a, b)`` (right, up; radius <= 1) of (..., 3) directions.

    The exact backward direction (-Z) has no unique point on the rim; it gets ``(0, -1)``.
    """
    m = _to_map_frame(d, rotate_y_degrees, flip_u)
    x, y, z = m[..., 0], m[..., 1], m[..., 2]
    length = np.sqrt(x * x + y * y + z * z)
    safe = np.where(length > 0, length, 1.0)
    r = np.arccos(np.clip(z / safe, -1.0, 1.0)) / np.pi
    side = np.hypot(x, y)
    ok = side > 1e-15
    a = np.where(ok, x / np.where(ok, side, 1.0) * r, 0.0)
    b = np.where(ok, y / np.where(ok, side, 1.0) * r, -r)
    return a, b


def latlong_directions(width: int, height: int | None = None, *, rotate_y_degrees: float = 0.0,
                       flip_u: bool = False) -> NDArray[np.float64]:
    """(H, W, 3) unit directions of lat-long pixel centres (``H = width // 2`` by default)."""
    h = width // 2 if height is None else height
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(h) + 0.5) / h
    return latlong_to_direction(u[None, :], v[:, None], rotate_y_degrees=rotate_y_degrees, flip_u=flip_u)


def latlong_solid_angles(width: int, height: int | None = None) -> NDArray[np.float64]:
    """(H, W) exact solid angle of every lat-long pixel in steradians (``H = width // 2`` by default).

    Row ``y`` spans polar angles ``[y pi / H, (y + 1) pi / H]``, so its pixels subtend
    ``(cos(y pi / H) - cos((y + 1) pi / H)) 2 pi / W``; they sum to 4 pi.
    """
    h = width // 2 if height is None else height
    edges = np.cos(np.pi * np.arange(h + 1) / h)
    row = (edges[:-1] - edges[1:]) * (2.0 * np.pi / width)
    return np.broadcast_to(row[:, None], (h, width)).copy()


def angular_directions(size: int, *, rotate_y_degrees: float = 0.0,
                       flip_u: bool = False) -> tuple[NDArray[np.float64], NDArray[np.bool_]]:
    """(S, S, 3) unit directions of angular-map pixel centres, and the (S, S) mask of r <= 1."""
    c = 2.0 * (np.arange(size) + 0.5) / size - 1.0
    a = c[None, :]
    b = -c[:, None]
    inside = np.hypot(a, b) <= 1.0
    return angular_to_direction(a, b, rotate_y_degrees=rotate_y_degrees, flip_u=flip_u), inside


# ----------------------------------------------------------------------------------------------
# Bilinear lookups and filtering
# ----------------------------------------------------------------------------------------------

def _bilinear(img: NDArray[np.float64], x: NDArray[np.float64], y: NDArray[np.float64],
              wrap_x: bool) -> NDArray[np.float64]:
    """Bilinear samples of an (H, W, C) image at continuous pixel coordinates (centre of pixel i at i).

    x wraps around (lat-long longitude) or clamps; y always clamps (the poles, the angular rim).
    """
    h, w = img.shape[:2]
    x0f = np.floor(x)
    y0f = np.floor(y)
    fx = (x - x0f)[..., None]
    fy = (y - y0f)[..., None]
    x0 = x0f.astype(np.int64)
    y0 = y0f.astype(np.int64)
    if wrap_x:
        x0, x1 = np.mod(x0, w), np.mod(x0 + 1, w)
    else:
        x0, x1 = np.clip(x0, 0, w - 1), np.clip(x0 + 1, 0, w - 1)
    y0, y1 = np.clip(y0, 0, h - 1), np.clip(y0 + 1, 0, h - 1)
    top = img[y0, x0] * (1.0 - fx) + img[y0, x1] * fx
    bottom = img[y1, x0] * (1.0 - fx) + img[y1, x1] * fx
    return top * (1.0 - fy) + bottom * fy


def _halve(img: NDArray[np.float64], axes: tuple[int, int]) -> NDArray[np.float64]:
    """2x2 box average over two even-length axes."""
    a0, a1 = axes
    shape = list(img.shape)
    new = shape[:a0] + [shape[a0] // 2, 2] + shape[a0 + 1:a1] + [shape[a1] // 2, 2] + shape[a1 + 1:]
    return img.reshape(new).mean(axis=(a0 + 1, a1 + 2))


def _latlong_lookup(img: NDArray[np.float64], rotate_y_degrees: float, flip_u: bool) -> Lookup:
    h, w = img.shape[:2]

    def lookup(d: NDArray[np.float64]) -> NDArray[np.float64]:
        u, v = direction_to_latlong(d, rotate_y_degrees=rotate_y_degrees, flip_u=flip_u)
        return _bilinear(img, u * w - 0.5, v * h - 0.5, wrap_x=True)

    return lookup


def _angular_lookup(img: NDArray[np.float64], rotate_y_degrees: float, flip_u: bool) -> Lookup:
    h, w = img.shape[:2]

    def lookup(d: NDArray[np.float64]) -> NDArray[np.float64]:
        a, b = direction_to_angular(d, rotate_y_degrees=rotate_y_degrees, flip_u=flip_u)
        return _bilinear(img, (a + 1.0) * 0.5 * w - 0.5, (1.0 - b) * 0.5 * h - 0.5, wrap_x=False)

    return lookup


def _cube_lookup(faces: NDArray[np.float64], rotate_y_degrees: float = 0.0, flip_u: bool = False) -> Lookup:
    """Per-face bilinear cube lookups, clamped at face edges (D3D9 has no seamless filtering)."""
    n = faces.shape[1]

    def lookup(d: NDArray[np.float64]) -> NDArray[np.float64]:
        face, s, t = cubegeom.select_face(_to_map_frame(d, rotate_y_degrees, flip_u))
        x = np.clip(s * n - 0.5, 0.0, n - 1.0)
        y = np.clip(t * n - 0.5, 0.0, n - 1.0)
        x0 = np.minimum(np.floor(x).astype(np.int64), n - 1)
        y0 = np.minimum(np.floor(y).astype(np.int64), n - 1)
        x1 = np.minimum(x0 + 1, n - 1)
        y1 = np.minimum(y0 + 1, n - 1)
        fx = (x - x0)[..., None]
        fy = (y - y0)[..., None]
        top = faces[face, y0, x0] * (1.0 - fx) + faces[face, y0, x1] * fx
        bottom = faces[face, y1, x0] * (1.0 - fx) + faces[face, y1, x1] * fx
        return top * (1.0 - fy) + bottom * fy

    return lookup


def _supersample(ratio: float, override: int | None) -> int:
    """Sub-samples per axis: enough that their spacing is at most one source pixel, at least 2."""
    if override is not None:
        if override < 1:
            raise ValueError(f"supersample must be >= 1, got {override}")
        return int(override)
    return int(max(2, math.ceil(2.0 * ratio - 1e-9) + 1))


def _cube_from_lookup(n: int, channels: int, lookup: Lookup, k: int) -> NDArray[np.float64]:
    """(6, n, n, C) solid-angle-weighted means of ``lookup`` over k x k sub-texels of every texel."""
    out = np.empty((6, n, n, channels), dtype=np.float64)
    sub = (np.arange(n)[:, None] * k + np.arange(k)[None, :] + 0.5).reshape(-1) / (n * k)  # (n k,)
    rows_per_batch = max(1, _CHUNK // (n * k * k))
    for face in range(6):
        for r0 in range(0, n, rows_per_batch):
            r1 = min(n, r0 + rows_per_batch)
            t = sub[r0 * k:r1 * k]
            s_grid, t_grid = np.meshgrid(sub, t)
            d = cubegeom.face_direction(face, s_grid, t_grid)
            # Solid angle of a sub-texel on the unit cube face: dA / |d|^3.
            w = np.sum(d * d, axis=-1) ** -1.5
            vals = lookup(d / np.linalg.norm(d, axis=-1, keepdims=True)) * w[..., None]
            rows = r1 - r0
            num = vals.reshape(rows, k, n, k, channels).sum(axis=(1, 3))
            den = w.reshape(rows, k, n, k).sum(axis=(1, 3))
            out[face, r0:r1] = num / den[..., None]
    return out


def _finish(values: NDArray[np.float64], like: np.dtype) -> NDArray[Any]:
    """Filtered values in the source's dtype: integers rounded and clipped to its range; else float32."""
    if like.kind in "iu":
        info = np.iinfo(like)
        return np.clip(np.rint(values), info.min, info.max).astype(like)
    return values.astype(np.float32)


def _as_float(img: NDArray[Any]) -> NDArray[np.float64]:
    return np.asarray(img, dtype=np.float64)


def latlong_to_cube(pixels: NDArray[Any], size: int, *, rotate_y_degrees: float = 0.0,
                    flip_u: bool = False, supersample: int | None = None) -> NDArray[Any]:
    """Resample a lat-long (H, W, C) map (W = 2H) to (6, size, size, C) cube faces (see the module)."""
    img = _as_float(pixels)
    # Source pixel pi/H rad vs target texel ~ (pi/2)/size rad at a face centre.
    while img.shape[0] / (2.0 * size) > _MAX_RATIO and img.shape[0] % 2 == 0 and img.shape[1] % 2 == 0:
        img = _halve(img, (0, 1))
    k = _supersample(img.shape[0] / (2.0 * size), supersample)
    faces = _cube_from_lookup(size, img.shape[2], _latlong_lookup(img, rotate_y_degrees, flip_u), k)
    return _finish(faces, np.asarray(pixels).dtype)


def angular_to_cube(pixels: NDArray[Any], size: int, *, rotate_y_degrees: float = 0.0,
                    flip_u: bool = False, supersample: int | None = None) -> NDArray[Any]:
    """Resample a square angular map (S, S, C) to (6, size, size, C) cube faces (see the module)."""
    img = _as_float(pixels)
    # Source pixel 2 pi / S rad along the radius vs target texel ~ (pi/2)/size rad.
    while img.shape[1] / (4.0 * size) > _MAX_RATIO and img.shape[0] % 2 == 0 and img.shape[1] % 2 == 0:
        img = _halve(img, (0, 1))
    k = _supersample(img.shape[1] / (4.0 * size), supersample)
    faces = _cube_from_lookup(size, img.shape[2], _angular_lookup(img, rotate_y_degrees, flip_u), k)
    return _finish(faces, np.asarray(pixels).dtype)


def resample_cube(faces: NDArray[Any], size: int, *, rotate_y_degrees: float = 0.0,
                  flip_u: bool = False, supersample: int | None = None) -> NDArray[Any]:
    """Filter (6, N, N, C) faces to (6, size, size, C), optionally re-oriented (see the module)."""
    src = _as_float(faces)
    while src.shape[1] / size > _MAX_RATIO and src.shape[1] % 2 == 0:
        src = _halve(src, (1, 2))
    k = _supersample(src.shape[1] / size, supersample)
    out = _cube_from_lookup(size, src.shape[3], _cube_lookup(src, rotate_y_degrees, flip_u), k)
    return _finish(out, np.asarray(faces).dtype)


def cube_to_latlong(faces: NDArray[Any], width: int, *, rotate_y_degrees: float = 0.0,
                    flip_u: bool = False, supersample: int | None = None) -> NDArray[Any]:
    """Render (6, N, N, C) faces as a (width // 2, width, C) lat-long map.

    Each pixel is the mean of k x k sub-pixel bilinear cube lookups weighted by ``sin(theta)``
    (the lat-long solid-angle element). ``rotate_y_degrees``/``flip_u`` describe the orientation
    of the output map, as for the reading functions, so a round trip with the same options
    preserves directions.
    """
    f = _check_faces(faces, "<faces>")
    if width < 2 or width % 2:
        raise ValueError(f"lat-long width must be even and >= 2, got {width}")
    src = _as_float(f)
    h = width // 2
    # Lat-long pixel 2 pi / W rad vs cube texel ~ (pi/2) / N rad.
    while 4.0 * src.shape[1] / width > _MAX_RATIO and src.shape[1] % 2 == 0:
        src = _halve(src, (1, 2))
    k = _supersample(4.0 * src.shape[1] / width, supersample)
    lookup = _cube_lookup(src)
    out = np.empty((h, width, src.shape[3]), dtype=np.float64)
    us = (np.arange(width * k) + 0.5) / (width * k)
    rows_per_batch = max(1, _CHUNK // (width * k * k))
    for r0 in range(0, h, rows_per_batch):
        r1 = min(h, r0 + rows_per_batch)
        vs = (np.arange(r0 * k, r1 * k) + 0.5) / (h * k)
        d = latlong_to_direction(us[None, :], vs[:, None], rotate_y_degrees=rotate_y_degrees, flip_u=flip_u)
        w = np.broadcast_to(np.sin(np.pi * vs)[:, None], d.shape[:2])
        vals = lookup(d) * w[..., None]
        rows = r1 - r0
        num = vals.reshape(rows, k, width, k, -1).sum(axis=(1, 3))
        den = w.reshape(rows, k, width, k).sum(axis=(1, 3))
        out[r0:r1] = num / den[..., None]
    return _finish(out, f.dtype)


def cube_to_angular(faces: NDArray[Any], size: int, *, rotate_y_degrees: float = 0.0,
                    flip_u: bool = False, supersample: int | None = None) -> NDArray[Any]:
    """Render (6, N, N, C) faces as a (size, size, C) angular map; pixels outside the circle are 0.

    Pixels on the rim average only their sub-samples inside the unit circle.
    """
    f = _check_faces(faces, "<faces>")
    src = _as_float(f)
    while 4.0 * src.shape[1] / size > _MAX_RATIO and src.shape[1] % 2 == 0:
        src = _halve(src, (1, 2))
    k = _supersample(4.0 * src.shape[1] / size, supersample)
    c = (np.arange(size * k) + 0.5) / (size * k) * 2.0 - 1.0
    a, b = np.meshgrid(c, -c)
    inside = (np.hypot(a, b) <= 1.0).astype(np.float64)
    d = angular_to_direction(a, b, rotate_y_degrees=rotate_y_degrees, flip_u=flip_u)
    vals = _cube_lookup(src)(d.reshape(-1, 3)).reshape(size * k, size * k, -1) * inside[..., None]
    num = vals.reshape(size, k, size, k, -1).sum(axis=(1, 3))
    den = inside.reshape(size, k, size, k).sum(axis=(1, 3))
    out = np.where(den[..., None] > 0, num / np.maximum(den, 1.0)[..., None], 0.0)
    return _finish(out, f.dtype)


# ----------------------------------------------------------------------------------------------
# Layout detection, crosses and strips
# ----------------------------------------------------------------------------------------------

def detect_layout(width: int, height: int) -> str:
    """The layout a ``width x height`` image has by aspect ratio, or ``""`` if none fits.

    2:1 latlong, 4:3 hcross, 3:4 vcross, 6:1 hstrip, 1:6 vstrip, 1:1 angular (exact ratios; a
    ratio that holds exactly also makes the face size a whole number).
    """
    if width == 2 * height:
        return "latlong"
    if 3 * width == 4 * height:
        return "hcross"
    if 4 * width == 3 * height:
        return "vcross"
    if width == 6 * height:
        return "hstrip"
    if height == 6 * width:
        return "vstrip"
    if width == height:
        return "angular"
    return ""


_ASPECT = {"latlong": "2:1", "hcross": "4:3", "vcross": "3:4", "hstrip": "6:1", "vstrip": "1:6",
           "angular": "1:1"}


def _as_hwc(pixels: NDArray[Any], name: str) -> NDArray[Any]:
    arr = np.asarray(pixels)
    if arr.ndim == 2:
        arr = arr[:, :, None]
    if arr.ndim != 3 or arr.shape[0] == 0 or arr.shape[1] == 0:
        raise InputError(f"{name}: expected an (H, W) or (H, W, C) image, got shape {arr.shape}")
    return arr


def _check_faces(faces: NDArray[Any], name: str) -> NDArray[Any]:
    """(6, N, N, C) faces (a missing channel axis is added), else InputError naming ``name``."""
    f = np.asarray(faces)
    if f.ndim == 3:
        f = f[..., None]
    if f.ndim != 4 or f.shape[0] != 6:
        raise InputError(f"{name}: cube faces must be an array (6, N, N, C), got shape {f.shape}")
    if f.shape[1] != f.shape[2] or f.shape[1] == 0:
        raise InputError(f"{name}: cube faces are {f.shape[2]}x{f.shape[1]}, not square")
    return f


def _split_grid(img: NDArray[Any], layout: str, name: str) -> NDArray[Any]:
    rows, cols = _GRID[layout]
    h, w = img.shape[:2]
    if h * cols != w * rows or h % rows or w % cols:
        raise InputError(f"{name}: a {layout} layout is {cols}x{rows} faces ({_ASPECT[layout]}), "
                         f"but the image is {w}x{h}")
    n = h // rows
    faces = np.stack([img[r * n:(r + 1) * n, c * n:(c + 1) * n] for r, c in _CELLS[layout]])
    if layout == "vcross":
        faces[5] = faces[5][::-1, ::-1]  # -Z hangs below -Y upside down
    return np.ascontiguousarray(faces)


def cube_to_cross(faces: NDArray[Any], layout: str = "hcross") -> NDArray[Any]:
    """Lay (6, N, N, C) faces out as an ``"hcross"``, ``"vcross"``, ``"hstrip"`` or ``"vstrip"`` image.

    Cells without a face are 0. Returns (rows N, cols N, C) in the faces' dtype.
    """
    f = _check_faces(faces, "<faces>")
    if layout not in _GRID:
        raise ValueError(f"unknown cross/strip layout {layout!r}; use one of {', '.join(_GRID)}")
    rows, cols = _GRID[layout]
    n = f.shape[1]
    out = np.zeros((rows * n, cols * n, f.shape[3]), dtype=f.dtype)
    for face, (r, c) in enumerate(_CELLS[layout]):
        tile = f[face][::-1, ::-1] if (layout == "vcross" and face == 5) else f[face]
        out[r * n:(r + 1) * n, c * n:(c + 1) * n] = tile
    return out


def cube_from_image(pixels: NDArray[Any], layout: Layout = "auto", size: int | None = None, *,
                    rotate_y_degrees: float = 0.0, flip_u: bool = False, supersample: int | None = None,
                    name: str = "<image>") -> NDArray[Any]:
    """Cube faces from one image in a cross, strip, lat-long or angular layout.

    Parameters
    ----------
    pixels: (H, W) or (H, W, C) image, any dtype.
    layout: ``"auto"`` (by aspect ratio, :func:`detect_layout`), ``"hcross"``, ``"vcross"``,
        ``"hstrip"``, ``"vstrip"``, ``"latlong"`` or ``"angular"``.
    size: face size N of the result; default: the cross/strip face size, ``W // 4`` for lat-long
        and angular maps (90 degrees of the map's equator). Crosses and strips are resampled when
        ``size`` differs.
    rotate_y_degrees, flip_u: orientation of the map in the world, see the module docstring.
    supersample: sub-samples per axis per texel, overriding the automatic choice.
    name: what to call the image in errors (the file name when reading a file).

    Returns
    -------
    (6, N, N, C) faces in +X -X +Y -Y +Z -Z order. Crosses and strips at their own size are exact
    copies in the input dtype; resampled results are float32 for float input and rounded to the
    input dtype for integer input.

    Raises
    ------
    InputError: the image fits no layout (or not the one asked for), naming ``name``.
    """
    img = _as_hwc(pixels, name)
    h, w = img.shape[:2]
    kind: str = layout
    if layout == "auto":
        kind = detect_layout(w, h)
        if not kind:
            raise InputError(f"{name}: cannot tell the cube layout of a {w}x{h} image; expected an aspect "
                             f"of 4:3 (horizontal cross), 3:4 (vertical cross), 2:1 (lat-long), "
                             f"1:1 (angular map), 6:1 or 1:6 (strip)")
    if size is not None and size < 1:
        raise ValueError(f"cube face size must be >= 1, got {size}")
    opts: dict[str, Any] = dict(rotate_y_degrees=rotate_y_degrees, flip_u=flip_u, supersample=supersample)
    if kind == "latlong":
        if w != 2 * h:
            raise InputError(f"{name}: a lat-long map is 2:1, but the image is {w}x{h}")
        return latlong_to_cube(img, size or max(1, w // 4), **opts)
    if kind == "angular":
        if w != h:
            raise InputError(f"{name}: an angular map is square, but the image is {w}x{h}")
        return angular_to_cube(img, size or max(1, w // 4), **opts)
    if kind not in _GRID:
        raise ValueError(f"unknown cube layout {layout!r}; use auto, hcross, vcross, hstrip, vstrip, "
                         f"latlong or angular")
    faces = _split_grid(img, kind, name)
    if (size is not None and size != faces.shape[1]) or rotate_y_degrees or flip_u:
        return resample_cube(faces, size or faces.shape[1], **opts)
    return faces


# ----------------------------------------------------------------------------------------------
# Files
# ----------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class CubeInfo:
    """Where a cube map came from.

    Attributes
    ----------
    layout: ``"dds"``, ``"faces"`` (six files) or the image layout used (``"hcross"``, ...).
    sources: the file(s) read, in face order for six files.
    size: face size N of the returned faces.
    channel_names: names of the C channels.
    is_float: the faces are float32.
    dds: for DDS cubes, the whole file (``dds.levels`` are the mip levels, each (6, N, N, C), raw
        values of ``dds.format``); None otherwise.
    """

    layout: str
    sources: tuple[str, ...]
    size: int
    channel_names: tuple[str, ...]
    is_float: bool
    dds: dds.DdsData | None = None

    @property
    def format(self) -> str | None:
        """The DDS D3DFMT name, or None for other files."""
        return self.dds.format if self.dds is not None else None

    @property
    def mips(self) -> list[NDArray[Any]] | None:
        """The DDS mip levels (level 0 first), or None for other files."""
        return self.dds.levels if self.dds is not None else None


def face_paths(pattern: str) -> list[str]:
    """The six file names of a pattern, in +X -X +Y -Y +Z -Z order.

    The pattern uses :data:`FACE_TOKENS` placeholders: ``{face}`` (posx, negx, ...), ``{short}``
    (px, nx, ...), ``{name}`` (+X, -X, ...) or ``{index}`` (0-5); e.g. ``"sky_{face}.png"``.
    """
    try:
        paths = [pattern.format(**{k: v[i] for k, v in FACE_TOKENS.items()}) for i in range(6)]
    except (KeyError, IndexError, ValueError) as err:
        raise InputError(f"{pattern}: bad face pattern ({err}); use {{face}}, {{short}}, {{name}} or "
                         f"{{index}}") from None
    if len(set(paths)) != 6:
        raise InputError(f"{pattern}: a face pattern needs a placeholder ({{face}}, {{short}}, {{name}} or "
                         f"{{index}}) so that the six faces get different files")
    return paths


def _read_six(paths: Sequence[str]) -> tuple[NDArray[Any], tuple[str, ...], bool]:
    images = [read_image(p) for p in paths]
    first = images[0]
    for label, im in zip(cubegeom.FACE_NAMES, images, strict=True):
        if im.width != im.height:
            raise InputError(f"{im.path}: cube face {label} is {im.width}x{im.height}, not square")
        if im.pixels.shape != first.pixels.shape or im.pixels.dtype != first.pixels.dtype:
            raise InputError(f"{im.path}: cube face {label} is {im.width}x{im.height}x{im.channels} "
                             f"{im.pixels.dtype}, but face +X ({first.path}) is "
                             f"{first.width}x{first.height}x{first.channels} {first.pixels.dtype}; "
                             f"all six faces must match")
    return np.stack([im.pixels for im in images]), first.channel_names, first.is_float


def read_cube(source: str | os.PathLike[str] | Sequence[str | os.PathLike[str]], layout: Layout = "auto",
              size: int | None = None, *, rotate_y_degrees: float = 0.0, flip_u: bool = False,
              supersample: int | None = None) -> tuple[NDArray[Any], CubeInfo]:
    """Read a cube map from a DDS cube, one image in any :func:`cube_from_image` layout, or six files.

    Parameters
    ----------
    source: a ``.dds`` cube file; an image file; a sequence of six face files (+X -X +Y -Y +Z -Z);
        or a pattern string with a ``{face}``-style placeholder (:func:`face_paths`).
    layout: for a single image, as :func:`cube_from_image` (ignored for DDS and six files).
    size: face size of the result; DDS cubes return the mip level of that size if the file has
        one, other sources (or sizes) are resampled.
    rotate_y_degrees, flip_u, supersample: as :func:`cube_from_image`.

    Returns
    -------
    faces: (6, N, N, C), dtype as the source (DDS: raw texel values of its format).
    info: :class:`CubeInfo` (with the DDS mip chain for DDS files).

    Raises
    ------
    InputError: a missing, damaged or unsupported file; a DDS that is not a cube map; faces that
        are not square or not all equal; an image whose shape fits no cube layout. The message
        names the file.
    """
    opts: dict[str, Any] = dict(rotate_y_degrees=rotate_y_degrees, flip_u=flip_u, supersample=supersample)
    reorient = bool(rotate_y_degrees or flip_u)
    if not isinstance(source, str | os.PathLike):
        paths = [os.fspath(p) for p in source]
        if len(paths) != 6:
            raise InputError(f"{', '.join(paths) or '(no files)'}: a cube map needs six face files "
                             f"(+X -X +Y -Y +Z -Z), got {len(paths)}")
        return _finish_six(paths, size, reorient, opts)
    name = os.fspath(source)
    if "{" in name:
        return _finish_six(face_paths(name), size, reorient, opts)
    if name.lower().endswith(".dds"):
        data = dds.read_dds(name)
        if data.kind != "cube":
            raise InputError(f"{name}: is a DDS {data.kind} texture, not a cube map")
        faces = data.levels[0]
        if size is not None:
            match = [lv for lv in data.levels if lv.shape[1] == size]
            faces = match[0] if match else faces
        if (size is not None and faces.shape[1] != size) or reorient:
            faces = resample_cube(faces, size or faces.shape[1], **opts)
        info = CubeInfo("dds", (name,), int(faces.shape[1]), data.info.channels, data.info.is_float, data)
        return faces, info
    image = read_image(name)
    h, w = image.height, image.width
    kind = detect_layout(w, h) if layout == "auto" else layout
    faces = cube_from_image(image.pixels, layout, size, name=name, **opts)
    return faces, CubeInfo(kind, (name,), int(faces.shape[1]), image.channel_names, image.is_float)


def _finish_six(paths: list[str], size: int | None, reorient: bool,
                opts: dict[str, Any]) -> tuple[NDArray[Any], CubeInfo]:
    faces, names, is_float = _read_six(paths)
    if (size is not None and size != faces.shape[1]) or reorient:
        faces = resample_cube(faces, size or faces.shape[1], **opts)
    return faces, CubeInfo("faces", tuple(paths), int(faces.shape[1]), names, is_float)


def write_cube(path: str | os.PathLike[str], faces: NDArray[Any], layout: CubeLayout = "hcross", *,
               mips: Sequence[NDArray[Any]] | None = None, dds_format: str | None = None,
               width: int | None = None, rotate_y_degrees: float = 0.0, flip_u: bool = False,
               half: bool | None = None) -> None:
    """Write (6, N, N, C) faces as a cross/strip image, a lat-long or angular map, a DDS cube or six files.

    Parameters
    ----------
    path: the file; a ``.dds`` path always writes a DDS cube. For ``layout="faces"`` a pattern
        with a placeholder (:func:`face_paths`), one file per face.
    faces: (6, N, N, C) in +X -X +Y -Y +Z -Z order.
    layout: ``"hcross"`` (default), ``"vcross"``, ``"hstrip"``, ``"vstrip"``, ``"latlong"``,
        ``"angular"``, ``"dds"`` or ``"faces"``.
    mips: DDS only: the levels below ``faces`` (each (6, N >> i, N >> i, C)), written as its mip
        chain.
    dds_format: DDS only: the D3DFMT name (default from dtype and channels,
        :func:`ps14.textures.dds.default_format`); the values are raw texels of that format.
    width: lat-long width (default 4 N) or angular size (default 4 N).
    rotate_y_degrees, flip_u: orientation of a lat-long/angular output (as when reading it).
    half: EXR outputs: store half floats.

    Raises
    ------
    InputError: faces that are not (6, N, N, C) with square faces, or anything
        :func:`ps14.textures.io.write_image` refuses; the message names the file. Every output is
        written to a temporary file and renamed, so a failure leaves no partial file.
    """
    name = os.fspath(path)
    f = _check_faces(faces, name)
    n = f.shape[1]
    if name.lower().endswith(".dds") or layout == "dds":
        levels = [f] + [np.asarray(m) for m in (mips or [])]
        fmt = dds_format
        if fmt is None:
            try:
                fmt = dds.default_format(f.dtype, f.shape[3])
            except ValueError as err:
                raise InputError(f"{name}: {err}") from None
        dds.write_dds(name, dds.DdsData("cube", fmt, levels))
        return
    if layout == "faces":
        from ps14.outputs import OutputSet

        with OutputSet.join():  # the six files, or none
            for p, face in zip(face_paths(name), f, strict=True):
                write_image(p, face, half=half)
        return
    if layout == "latlong":
        image = cube_to_latlong(f, width or 4 * n, rotate_y_degrees=rotate_y_degrees, flip_u=flip_u)
    elif layout == "angular":
        image = cube_to_angular(f, width or 4 * n, rotate_y_degrees=rotate_y_degrees, flip_u=flip_u)
    elif layout in _GRID:
        image = cube_to_cross(f, layout)
    else:
        raise InputError(f"{name}: unknown cube layout {layout!r}; use hcross, vcross, hstrip, vstrip, "
                         f"latlong, angular, dds or faces")
    write_image(name, image, half=half)
