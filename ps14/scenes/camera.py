"""A Direct3D camera: left-handed, y up, look-at and perspective as D3DX, rays through pixel centres.

Conventions
-----------
World space is left-handed with y up, as Direct3D 9: with the default camera at ``(0, 0, -z)``
looking at the origin, +x is to the right of the image, +y up and +z into the screen.

View matrix (``D3DXMatrixLookAtLH``)::

    zaxis = normalize(target - eye)         # forward
    xaxis = normalize(cross(up, zaxis))     # right
    yaxis = cross(zaxis, xaxis)             # up, re-orthogonalised
    V = [[xaxis.x, yaxis.x, zaxis.x, 0],
         [xaxis.y, yaxis.y, zaxis.y, 0],
         [xaxis.z, yaxis.z, zaxis.z, 0],
         [-xaxis.eye, -yaxis.eye, -zaxis.eye, 1]]

Projection (``D3DXMatrixPerspectiveFovLH``), ``ys = cot(fov_y / 2)``, ``xs = ys / aspect``::

    P = [[xs, 0, 0, 0], [0, ys, 0, 0], [0, 0, zf/(zf-zn), 1], [0, 0, -zn*zf/(zf-zn), 0]]

Both use D3DX's row-vector convention: a point transforms as ``[x y z 1] @ V @ P``.

Pixel centres
-------------
``pixel_centres="d3d9"`` (default): pixel ``(x, y)`` (column x, row y, row 0 at the top) is
sampled at screen position ``(x, y)`` exactly, so its NDC is::

    ndc_x = 2 x / W - 1        ndc_y = 1 - 2 y / H

Pixel (0, 0) lies at NDC (-1, 1), the top-left corner of the viewport, and the last pixel at
``(1 - 2/W, -1 + 2/H)``: the image is offset half a pixel up and left of the frustum's centre
line, as a D3D9 rasteriser draws it (docs/reference.md: "pixel centers were at integer
locations"; 1:1 texturing needs vertices shifted by -0.5). Pixel ``(W/2, H/2)`` (even sizes) is
exactly on the view axis.

``pixel_centres="d3d10"``: pixel ``(x, y)`` is sampled at ``(x + 0.5, y + 0.5)`` (D3D10 and
later, D3D11.3 section 3.3.1), the frame symmetric about the axis.

References
----------
docs/reference.md; D3DX9 documentation of D3DXMatrixLookAtLH and D3DXMatrixPerspectiveFovLH
(the published formulas above).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from ps14.diagnostics import InputError

Vec3 = tuple[float, float, float]
PixelCentres = Literal["d3d9", "d3d10"]

#: Screen-space offset of the sample point of pixel (x, y) from (x, y), per convention.
CENTRE_OFFSET: dict[str, float] = {"d3d9": 0.0, "d3d10": 0.5}


def _vec3(value: object, what: str) -> Vec3:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{what} must be three numbers, got {value!r}") from exc
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise InputError(f"{what} must be three finite numbers (x, y, z), got {value!r}")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


def _normalize(v: NDArray[np.float64]) -> NDArray[np.float64]:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


@dataclass(frozen=True)
class Rays:
    """Primary rays of one frame, one per pixel.

    Attributes
    ----------
    origin: (3,) the eye, world units.
    directions: (H, W, 3) unit world directions from the eye through each pixel's sample point.
    screen: (H, W, 2) the sample points in screen pixels (x right, y down): ``(x, y)`` or
        ``(x + 0.5, y + 0.5)`` by the pixel-centre convention.
    ndc: (H, W, 2) the same points in normalised device coordinates (x right, y up, [-1, 1]).
    camera: the camera; width, height: the frame in pixels.
    """

    origin: NDArray[np.float64]
    directions: NDArray[np.float64]
    screen: NDArray[np.float64]
    ndc: NDArray[np.float64]
    camera: Camera
    width: int
    height: int


@dataclass(frozen=True)
class Camera:
    """A pinhole camera, left-handed and y up (Direct3D 9).

    Parameters
    ----------
    eye: (x, y, z) world position of the eye.
    target: (x, y, z) the point looked at (must differ from ``eye``).
    up: (x, y, z) world up hint, not parallel to the view direction.
    fov_y: vertical field of view in degrees, in (0, 180).
    near, far: clip distances (> 0, near < far); used only by :meth:`projection`.
    pixel_centres: ``"d3d9"`` (integer screen coordinates, default) or ``"d3d10"`` (+0.5), see the
        module docstring.

    Raises
    ------
    InputError: non-finite vectors, eye == target, up parallel to the view, bad fov or clip planes.
    """

    eye: Vec3 = (0.0, 0.0, -3.2)
    target: Vec3 = (0.0, 0.0, 0.0)
    up: Vec3 = (0.0, 1.0, 0.0)
    fov_y: float = 40.0
    near: float = 0.1
    far: float = 100.0
    pixel_centres: PixelCentres = "d3d9"

    def __post_init__(self) -> None:
        for name in ("eye", "target", "up"):
            object.__setattr__(self, name, _vec3(getattr(self, name), f"Camera {name}"))
        forward = np.subtract(self.target, self.eye)
        if not np.any(forward):
            raise InputError(f"Camera eye and target are the same point {self.eye}: no view direction")
        side = np.cross(self.up, forward)
        scale = float(np.linalg.norm(forward)) * float(np.linalg.norm(self.up))
        if float(np.linalg.norm(side)) <= 1e-12 * scale or scale == 0.0:
            raise InputError(f"Camera up {self.up} is zero or parallel to the view direction {tuple(forward)}")
        if not (0.0 < float(self.fov_y) < 180.0):
            raise InputError(f"Camera fov_y must be in (0, 180) degrees, got {self.fov_y!r}")
        if not (0.0 < float(self.near) < float(self.far) < math.inf):
            raise InputError(f"Camera clip planes need 0 < near < far, got near={self.near!r} far={self.far!r}")
        if self.pixel_centres not in CENTRE_OFFSET:
            raise InputError(f"pixel_centres must be 'd3d9' or 'd3d10', got {self.pixel_centres!r}")
        object.__setattr__(self, "fov_y", float(self.fov_y))

    def axes(self) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
        """``(right, up, forward)``: the unit x, y, z axes of view space in world coordinates."""
        z = _normalize(np.subtract(self.target, self.eye).astype(np.float64))
        x = _normalize(np.cross(np.asarray(self.up, dtype=np.float64), z))
        y = np.cross(z, x)
        return x, y, z

    def view(self) -> NDArray[np.float64]:
        """(4, 4) view matrix as ``D3DXMatrixLookAtLH`` (row vectors: ``p_view = [p 1] @ V``)."""
        x, y, z = self.axes()
        e = np.asarray(self.eye)
        m = np.eye(4)
        m[:3, 0], m[:3, 1], m[:3, 2] = x, y, z
        m[3, :3] = (-x @ e, -y @ e, -z @ e)
        return m

    def projection(self, aspect: float) -> NDArray[np.float64]:
        """(4, 4) projection as ``D3DXMatrixPerspectiveFovLH(fov_y, aspect, near, far)``.

        ``aspect`` is width / height. Row vectors: ``clip = [p_view 1] @ P``; NDC = clip.xyz / clip.w.
        """
        ys = 1.0 / math.tan(math.radians(self.fov_y) / 2.0)
        xs = ys / aspect
        zn, zf = self.near, self.far
        return np.array([[xs, 0, 0, 0], [0, ys, 0, 0], [0, 0, zf / (zf - zn), 1],
                         [0, 0, -zn * zf / (zf - zn), 0]], dtype=np.float64)

    def screen_points(self, width: int, height: int, rows: tuple[int, int] | None = None) -> NDArray[np.float64]:
        """(H, W, 2) screen positions (pixels, y down) at which each pixel is sampled; with
        ``rows=(y0, y1)`` only the rows y0 .. y1 - 1 of the frame, ((y1 - y0), W, 2)."""
        w, h = _frame(width, height)
        y0, y1 = _rows(rows, h)
        off = CENTRE_OFFSET[self.pixel_centres]
        xs = np.arange(w, dtype=np.float64) + off
        ys = np.arange(y0, y1, dtype=np.float64) + off
        return np.stack(np.broadcast_arrays(xs[None, :], ys[:, None]), axis=-1)

    def rays(self, width: int, height: int, rows: tuple[int, int] | None = None) -> Rays:
        """Per-pixel primary rays of a ``width`` x ``height`` frame, or of its rows ``y0 .. y1 - 1``
        with ``rows=(y0, y1)`` (each ray the same bits as in the whole frame's).

        The NDC of each sample point (module docstring) is unprojected with the inverse of the
        projection's x and y scales: the view-space direction is ``(ndc_x / xs, ndc_y / ys, 1)``.

        Returns
        -------
        :class:`Rays`: (H, W, 3) unit directions and the screen and NDC sample points.
        """
        w, h = _frame(width, height)
        screen = self.screen_points(w, h, rows)
        ndc = np.empty_like(screen)
        ndc[..., 0] = 2.0 * screen[..., 0] / w - 1.0
        ndc[..., 1] = 1.0 - 2.0 * screen[..., 1] / h
        p = self.projection(w / h)
        x, y, z = self.axes()
        vx = ndc[..., 0:1] / p[0, 0]
        vy = ndc[..., 1:2] / p[1, 1]
        d = _normalize(vx * x + vy * y + z)
        return Rays(np.asarray(self.eye, dtype=np.float64), d, screen, ndc, self, w, h)


def _rows(rows: tuple[int, int] | None, height: int) -> tuple[int, int]:
    """``(y0, y1)`` checked against a frame of ``height`` rows (default every row)."""
    if rows is None:
        return 0, height
    y0, y1 = (int(r) for r in rows)
    if not 0 <= y0 < y1 <= height:
        raise InputError(f"rows {y0}..{y1} are not a band of a frame of {height} rows")
    return y0, y1


def _frame(width: int, height: int) -> tuple[int, int]:
    for name, v in (("width", width), ("height", height)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
            raise InputError(f"frame {name} must be a positive integer number of pixels, got {v!r}")
    return int(width), int(height)


__all__ = ["CENTRE_OFFSET", "Camera", "PixelCentres", "Rays"]
