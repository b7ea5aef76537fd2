"""Analytic objects a scene shows, intersected with every pixel's ray at once.

Each object's :meth:`intersect` takes the frame's :class:`~ps14.scenes.camera.Rays` and returns a
:class:`Hit` of per-pixel arrays: no rasteriser, no vertex shader, only the values a listing reads.

Tangent frame
-------------
For every object pixel the hit gives the unit normal ``N`` (outward), the unit tangent ``T`` along
increasing ``u`` and the unit bitangent ``B`` along increasing ``v``, with ``T`` and ``B``
re-orthogonalised against ``N`` (and ``B`` against ``T``) so that ``[T B N]`` is orthonormal.
Every parametrisation is chosen so that the texture is **not mirrored** seen from outside::

    cross(T, B) = N        (the algebraic cross product)

In Direct3D's left-handed world this means: looking at the surface against ``N``, ``T`` points to
the right of the image and ``B`` down, exactly as ``u`` and ``v`` run across a texture image (row 0
at the top). A tangent-space normal ``n = (x, y, z)`` from the normal map is therefore the world
vector ``x T + y B + z N``: red along increasing u, **green along increasing v (down the image)**,
blue out of the surface -- the Direct3D ("Y-") normal-map convention that
:mod:`ps14.scenes.maps` writes.

Objects
-------
:class:`Sphere`: ``u`` from longitude (0.5 at the point facing -z, increasing eastward, seam at +z,
behind the default camera), ``v`` from latitude (0 at the north pole +y, 1 at the south pole).
:class:`Torus`: ``u`` around the ring, ``v`` around the tube; found by sphere tracing its signed
distance function and refining with Newton's method, all rays at once.
:class:`Quad`: a screen-aligned plane filling the frame, ``uv`` the screen position.

Pixels whose ray misses are background: ``mask`` False, and finite filler values (position 0,
frame = the world axes, uv 0, distance inf) so that code ignoring the mask never meets NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np
from numpy.typing import NDArray

from ps14.diagnostics import InputError
from ps14.scenes.camera import CENTRE_OFFSET, Camera, Rays

Vec3 = tuple[float, float, float]
ObjectKind = Literal["sphere", "torus", "quad"]
OBJECT_KINDS: tuple[str, ...] = ("sphere", "torus", "quad")
#: The frame ``ps14 run``, ``ps14 trace`` and ``ps14 demo`` draw without ``--size`` (width, height):
#: one size for all three, so a ``--pixel`` of ``trace`` is a pixel of the image ``run`` or ``demo``
#: just made.
FRAME_SIZE: tuple[int, int] = (256, 256)

F64 = NDArray[np.float64]


@dataclass(frozen=True)
class Hit:
    """Per-pixel intersection of the primary rays with an object.

    Attributes
    ----------
    mask: (H, W) bool, True where the ray hits the object.
    distance: (H, W) ray parameter of the hit (world units along the unit ray); inf off the object.
    position: (H, W, 3) world position of the hit.
    normal: (H, W, 3) unit outward normal ``N``.
    tangent: (H, W, 3) unit tangent ``T`` (direction of increasing u).
    bitangent: (H, W, 3) unit bitangent ``B`` (increasing v), orthogonal to N and T,
        ``cross(T, B) = N``.
    uv: (H, W, 2) surface coordinates, each in [0, 1) (the sphere's v in [0, 1]).
    """

    mask: NDArray[np.bool_]
    distance: F64
    position: F64
    normal: F64
    tangent: F64
    bitangent: F64
    uv: F64


class SceneObject(Protocol):
    """What a scene needs of an object."""

    def center_for(self, camera: Camera) -> Vec3:
        """World point where lights are evaluated (the distant-light assumption)."""
        ...

    def intersect(self, rays: Rays) -> Hit:
        """Per-pixel hits of ``rays``."""
        ...

    def implicit(self, p: F64, camera: Camera | None = None) -> F64:
        """Implicit function, 0 on the surface (world units, same sign convention: > 0 outside)."""
        ...


def _dot(a: F64, b: F64) -> F64:
    return np.einsum("...i,...i->...", a, b)


def _normalize(v: F64) -> F64:
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 0, n, 1.0)


def _check_vec(value: object, what: str) -> Vec3:
    arr = np.asarray(value, dtype=np.float64)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise InputError(f"{what} must be three finite numbers, got {value!r}")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


def _check_positive(value: object, what: str) -> float:
    v = float(value)  # type: ignore[arg-type]
    if not (0.0 < v < math.inf):
        raise InputError(f"{what} must be a finite number > 0, got {value!r}")
    return v


def frame_from_derivatives(normal: F64, dpdu: F64, dpdv: F64) -> tuple[F64, F64]:
    """Gram-Schmidt ``(T, B)`` from surface derivatives and the unit normal.

    ``T = normalize(dpdu - (dpdu.N) N)``, ``B = normalize(dpdv - (dpdv.N) N - (dpdv.T) T)``: the
    direction of increasing v is kept (no sign flip), so the handedness is the parametrisation's.
    """
    t = _normalize(dpdu - _dot(dpdu, normal)[..., None] * normal)
    b = dpdv - _dot(dpdv, normal)[..., None] * normal
    b = _normalize(b - _dot(b, t)[..., None] * t)
    return t, b


def _assemble(mask: NDArray[np.bool_], dist: F64, pos: F64, n: F64, t: F64, b: F64, uv: F64) -> Hit:
    """Full-frame arrays from values at the hit pixels, with finite filler elsewhere."""
    shape = mask.shape

    def fill(values: F64, filler: F64, k: int) -> F64:
        out = np.broadcast_to(filler, (*shape, k)).copy()
        out[mask] = values
        return out

    distance = np.full(shape, np.inf)
    distance[mask] = dist
    return Hit(mask, distance, fill(pos, np.zeros(3), 3), fill(n, np.array([0.0, 0.0, 1.0]), 3),
               fill(t, np.array([1.0, 0.0, 0.0]), 3), fill(b, np.array([0.0, 1.0, 0.0]), 3),
               fill(uv, np.zeros(2), 2))


@dataclass(frozen=True)
class Sphere:
    """A sphere of ``radius`` at ``center`` (world units).

    Parametrisation, with ``d = (p - center) / radius``::

        u = atan2(d.x, -d.z) / (2 pi) + 0.5      (longitude; 0.5 faces -z, the default camera)
        v = acos(d.y) / pi                       (0 at +y, 1 at -y)

    ``T = (cos phi, 0, sin phi)`` (east), ``B`` = south along the meridian; ``cross(T, B) = N``.
    At the poles T follows the longitude atan2 returns (the frame stays orthonormal).
    """

    center: Vec3 = (0.0, 0.0, 0.0)
    radius: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _check_vec(self.center, "Sphere center"))
        object.__setattr__(self, "radius", _check_positive(self.radius, "Sphere radius"))

    def center_for(self, camera: Camera) -> Vec3:
        """The sphere's centre (independent of the camera)."""
        return self.center

    def implicit(self, p: F64, camera: Camera | None = None) -> F64:
        """``|p - c| - r``: signed distance, world units (``camera`` unused)."""
        return np.linalg.norm(p - np.asarray(self.center), axis=-1) - self.radius

    def intersect(self, rays: Rays) -> Hit:
        """Nearest hit in front of the eye (the far one if the eye is inside)."""
        c = np.asarray(self.center)
        oc = rays.origin - c
        d = rays.directions
        b = _dot(d, np.broadcast_to(oc, d.shape))
        cc = float(oc @ oc) - self.radius ** 2
        disc = b * b - cc
        root = np.sqrt(np.maximum(disc, 0.0))
        # Numerically stable pair of roots (no cancellation in -b - root for b < 0).
        t_near = -b - root
        t_far = -b + root
        t = np.where(t_near > 0.0, t_near, t_far)
        mask = (disc >= 0.0) & (t > 0.0)
        tm = t[mask]
        pos = rays.origin + tm[:, None] * d[mask]
        n = _normalize(pos - c)
        phi = np.arctan2(n[:, 0], -n[:, 2])
        theta = np.arccos(np.clip(n[:, 1], -1.0, 1.0))
        uv = np.stack([np.mod(phi / (2.0 * math.pi) + 0.5, 1.0), theta / math.pi], axis=-1)
        sin_t, cos_t = np.sin(theta), np.cos(theta)
        dpdu = np.stack([np.cos(phi), np.zeros_like(phi), np.sin(phi)], axis=-1)
        dpdv = np.stack([cos_t * np.sin(phi), -sin_t, -cos_t * np.cos(phi)], axis=-1)
        t_vec, b_vec = frame_from_derivatives(n, dpdu, dpdv)
        return _assemble(mask, tm, pos, n, t_vec, b_vec, uv)


def _orthonormal_frame(axis: Vec3) -> F64:
    """(3, 3) rotation whose columns are (ex, ey = axis, ez = ex x ey), det +1."""
    ey = np.asarray(axis, dtype=np.float64)
    ey = ey / np.linalg.norm(ey)
    hint = np.array([1.0, 0.0, 0.0]) if abs(ey[0]) < 0.9 else np.array([0.0, 0.0, 1.0])
    ez = np.cross(hint, ey)
    ez /= np.linalg.norm(ez)
    ex = np.cross(ey, ez)
    return np.stack([ex, ey, np.cross(ex, ey)], axis=1)


@dataclass(frozen=True)
class Torus:
    """A ring torus: tube radius ``minor`` around a circle of radius ``major`` about ``axis``.

    In the local frame (y = ``axis``; x, z completing a proper rotation) a point is::

        q = ((R + r cos b) cos a, r sin b, (R + r cos b) sin a)

    with ``u = 1 - a / (2 pi)`` (mod 1) and ``v = b / (2 pi)`` (mod 1): u runs clockwise about the
    axis so that ``cross(T, B) = N``. The default axis tilts the ring 50 degrees towards the
    default camera so both the hole and the outer wall show.

    Intersection: sphere tracing of the signed distance ``sqrt((rho - R)^2 + y^2) - r`` from the
    bounding sphere of radius ``R + r``, vectorised over the rays still marching, then Newton steps
    on the same function to ~1e-12 of the tube radius. A ray counts as a hit only if Newton finds
    a root (a near miss, where marching stalls beside the surface, does not).

    Parameters
    ----------
    center: (x, y, z) world centre. major, minor: R > r > 0 (a ring torus).
    axis: (x, y, z) the symmetry axis, any non-zero length.
    max_steps: sphere-tracing iterations; eps: marching convergence, as a fraction of ``minor``.
    """

    center: Vec3 = (0.0, 0.0, 0.0)
    major: float = 0.95
    minor: float = 0.42
    axis: Vec3 = (0.0, 0.6427876, -0.7660444)
    max_steps: int = 256
    eps: float = 1e-5

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _check_vec(self.center, "Torus center"))
        object.__setattr__(self, "axis", _check_vec(self.axis, "Torus axis"))
        if not any(self.axis):
            raise InputError("Torus axis is the zero vector")
        object.__setattr__(self, "major", _check_positive(self.major, "Torus major radius"))
        object.__setattr__(self, "minor", _check_positive(self.minor, "Torus minor radius"))
        if self.minor >= self.major:
            raise InputError(f"Torus minor radius {self.minor} must be smaller than the major {self.major} "
                             "(a ring torus; horn and spindle tori have singular points)")

    @property
    def frame(self) -> F64:
        """(3, 3) local-to-world rotation; columns are the local x, y (axis), z in world space."""
        return _orthonormal_frame(self.axis)

    def _sdf_local(self, q: F64) -> F64:
        rho = np.hypot(q[..., 0], q[..., 2])
        return np.hypot(rho - self.major, q[..., 1]) - self.minor

    def center_for(self, camera: Camera) -> Vec3:
        """The torus's centre (independent of the camera)."""
        return self.center

    def implicit(self, p: F64, camera: Camera | None = None) -> F64:
        """Signed distance to the torus surface, world units (> 0 outside the tube; ``camera`` unused)."""
        return self._sdf_local((p - np.asarray(self.center)) @ self.frame)

    def _tube_vector(self, q: F64) -> F64:
        """Unit vector from the tube's centre circle to ``q`` (the outward normal, local frame)."""
        rho = np.hypot(q[..., 0], q[..., 2])
        safe = np.where(rho > 0, rho, 1.0)
        ring = q.copy()
        ring[..., 0] = q[..., 0] * (rho - self.major) / safe
        ring[..., 2] = q[..., 2] * (rho - self.major) / safe
        return _normalize(ring)

    def intersect(self, rays: Rays) -> Hit:
        """Nearest hit in front of the eye (see the class docstring for the method)."""
        frame = self.frame
        c = np.asarray(self.center)
        o = (rays.origin - c) @ frame  # local origin (3,)
        d = (rays.directions.reshape(-1, 3)) @ frame  # local unit directions (P, 3)
        bound = self.major + self.minor
        b = d @ o
        disc = b * b - (o @ o - bound * bound)
        root = np.sqrt(np.maximum(disc, 0.0))
        t_enter = np.maximum(-b - root, 0.0)
        t_exit = -b + root
        t = t_enter.copy()
        live = np.flatnonzero((disc > 0.0) & (t_exit > 0.0))
        found = np.zeros(d.shape[0], dtype=bool)
        tol = self.eps * self.minor
        for _ in range(self.max_steps):
            if live.size == 0:
                break
            dist = self._sdf_local(o + t[live, None] * d[live])
            # The SDF never overestimates the distance to the surface, so the step never passes it.
            t[live] += dist
            done = dist < tol
            found[live[done]] = True
            gone = t[live] > t_exit[live]
            live = live[~done & ~gone]
        idx = np.flatnonzero(found)
        ti = t[idx]
        di = d[idx]
        # Newton on f(t) = sdf(o + t d), f'(t) = grad . d; steps are capped (near-tangent rays
        # could jump to another root) and a hit must end on the surface.
        cap = 10.0 * tol
        for _ in range(6):
            q = o + ti[:, None] * di
            f = self._sdf_local(q)
            slope = _dot(self._tube_vector(q), di)
            step = np.where(np.abs(slope) > 1e-12, f / np.where(slope == 0, 1.0, slope), 0.0)
            ti = ti - np.clip(step, -cap, cap)
        q = o + ti[:, None] * di
        ok = np.abs(self._sdf_local(q)) <= 1e-9 * self.minor
        idx, ti, q = idx[ok], ti[ok], q[ok]
        flat_mask = np.zeros(d.shape[0], dtype=bool)
        flat_mask[idx] = True
        mask = flat_mask.reshape(rays.directions.shape[:2])
        n_local = self._tube_vector(q)
        a = np.arctan2(q[:, 2], q[:, 0])
        beta = np.arctan2(q[:, 1], np.hypot(q[:, 0], q[:, 2]) - self.major)
        uv = np.stack([np.mod(1.0 - a / (2.0 * math.pi), 1.0), np.mod(beta / (2.0 * math.pi), 1.0)], axis=-1)
        # d q / d u (u = 1 - a / 2pi) and d q / d v (v = b / 2pi), up to positive factors.
        dpdu = np.stack([np.sin(a), np.zeros_like(a), -np.cos(a)], axis=-1)
        dpdv = np.stack([-np.sin(beta) * np.cos(a), np.cos(beta), -np.sin(beta) * np.sin(a)], axis=-1)
        n = n_local @ frame.T
        t_vec, b_vec = frame_from_derivatives(n, dpdu @ frame.T, dpdv @ frame.T)
        pos = q @ frame.T + c
        # idx is ascending, the order in which _assemble's boolean mask assigns.
        return _assemble(mask, ti, pos, n, t_vec, b_vec, uv)


@dataclass(frozen=True)
class Quad:
    """A screen-aligned quad filling the frame, ``distance`` world units in front of the eye.

    The plane is perpendicular to the view axis; ``N`` points to the camera (``-forward``),
    ``T`` is the camera's right and ``B`` its down axis (``cross(T, B) = N``). ``uv`` is the screen
    position of the hit: ``u = (x + 0.5) / W``, ``v = (y + 0.5) / H`` for pixel (x, y) in either
    pixel-centre convention -- the quad's corners are at screen (-0.5, -0.5) and (W - 0.5, H - 0.5)
    for D3D9 centres (the usual half-pixel shift for 1:1 texel mapping) and at (0, 0), (W, H) for
    D3D10 centres, so a W x H texture maps texel-for-pixel either way.
    """

    distance: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "distance", _check_positive(self.distance, "Quad distance"))

    def center_for(self, camera: Camera) -> Vec3:
        """The point of the quad on the view axis (the quad is placed relative to the camera)."""
        _, _, fwd = camera.axes()
        c = np.asarray(camera.eye) + self.distance * fwd
        return (float(c[0]), float(c[1]), float(c[2]))

    def implicit(self, p: F64, camera: Camera | None = None) -> F64:
        """Signed distance to the quad's plane (> 0 on the camera's side), world units.

        The plane depends on the camera (default: the default :class:`Camera`).
        """
        cam = camera or Camera()
        p0 = np.asarray(self.center_for(cam))
        n = -cam.axes()[2]
        return _dot(p - p0, np.broadcast_to(n, p.shape))

    def intersect(self, rays: Rays) -> Hit:
        """Every pixel hits: the quad fills the frame."""
        right, up, fwd = rays.camera.axes()
        d = rays.directions
        cos = d @ fwd
        mask = cos > 0.0  # always, for any field of view below 180 degrees
        t = self.distance / cos[mask]
        pos = rays.origin + t[:, None] * d[mask]
        k = int(mask.sum())
        n = np.broadcast_to(-fwd, (k, 3))
        tv = np.broadcast_to(right, (k, 3))
        bv = np.broadcast_to(-up, (k, 3))
        off = CENTRE_OFFSET[rays.camera.pixel_centres]
        s = rays.screen[mask]
        uv = np.stack([(s[:, 0] - off + 0.5) / rays.width, (s[:, 1] - off + 0.5) / rays.height], axis=-1)
        return _assemble(mask, t, pos, n, tv, bv, uv)


def make_object(kind: str) -> Sphere | Torus | Quad:
    """The default object of a kind: ``"sphere"``, ``"torus"`` or ``"quad"``."""
    key = kind.lower() if isinstance(kind, str) else kind
    if key == "sphere":
        return Sphere()
    if key == "torus":
        return Torus()
    if key == "quad":
        return Quad()
    raise InputError(f"unknown scene object {kind!r}; valid objects: {', '.join(OBJECT_KINDS)}")


__all__ = ["FRAME_SIZE", "Hit", "OBJECT_KINDS", "ObjectKind", "Quad", "SceneObject", "Sphere", "Torus",
           "frame_from_derivatives", "make_object"]
