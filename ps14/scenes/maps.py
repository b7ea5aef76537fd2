"""Procedural texture maps of the chapter scene: a riveted-panel normal map and a base map with gloss.

Both maps share one layout (:class:`PanelPattern`), so rivets and seams line up: a tile of
``panels x panels`` square painted panels, separated by shallow grooves (seams), each panel with a
ring of domed rivets near its edges. The tile is periodic, so it repeats seamlessly with wrap
addressing.

Normal-map encoding
-------------------
``rgb = floor(255 (n / 2 + 1/2) + 1/2)`` per channel (round half up), ``n`` the unit tangent-space
normal; decoding is ``value / 255 * 2 - 1`` (the ``_bx2`` of the listing, to 8-bit precision). The
flat normal (0, 0, 1) encodes as (128, 128, 255). Axes: red = +u (texture columns, to the right),
**green = +v (texture rows, down the image)**, blue = out of the surface: the Direct3D ("Y-")
convention that matches the tangent frames of :mod:`ps14.scenes.objects` (green along ``B``).
Alpha holds the height, scaled so the lowest texel is 0 and the highest 255.

The normals are analytic, from the height field ``h(x, y)`` in texel units (x = column, y = row,
sampled at texel centres ``(j + 0.5, i + 0.5)``)::

    n = normalize(-dh/dx, -dh/dy, 1)

with ``h`` the sum of

* rivets: spherical caps of rim radius ``rivet_radius`` cut from a sphere of radius
  ``rivet_sphere``, ``h = sqrt(Rs^2 - d^2) - sqrt(Rs^2 - a^2)`` inside the rim (a bump, not a
  dent: the normal leans away from the rivet's centre), and
* seams: raised-cosine grooves ``-depth (1 + cos(pi d / w)) / 2`` within ``w`` texels of each
  panel edge (x and y grooves add where they cross).

Base map
--------
RGB = paint colour of the panel (four colours cycling over the panels, with a faint brushed
streak), light metal on the rivets, dark in the seams; alpha = gloss: glossy rivets (0.95), medium
paint (0.5), dull seams (0.08), blended across the seam profile.

Files
-----
:func:`load_map` reads either map from any image :func:`ps14.textures.io.read_image` reads.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ps14.diagnostics import InputError

F64 = NDArray[np.float64]
U8 = NDArray[np.uint8]

#: Paint colours of the panels (linear RGB in [0, 1]), cycling in reading order over a tile.
PANEL_COLOURS: tuple[tuple[float, float, float], ...] = (
    (0.72, 0.22, 0.16),  # signal red
    (0.22, 0.42, 0.68),  # steel blue
    (0.80, 0.64, 0.22),  # ochre
    (0.34, 0.56, 0.36),  # green
)
RIVET_COLOUR = (0.82, 0.80, 0.74)
SEAM_COLOUR = (0.10, 0.10, 0.11)
GLOSS_PAINT, GLOSS_RIVET, GLOSS_SEAM = 0.5, 0.95, 0.08


@dataclass(frozen=True)
class PanelPattern:
    """Layout of the riveted panels, in texels.

    Parameters
    ----------
    size: map width = height in texels (default 256).
    panels: panels per tile edge (default 2, so 128-texel panels at size 256).
    rivets: rivet slots per panel edge (default 4); the outer ring of slots holds rivets
        (``4 (rivets - 1)`` per panel), the interior stays smooth.
    rivet_radius: rim radius ``a`` of a rivet (texels). rivet_sphere: radius ``Rs`` > ``a`` of the
        sphere the cap is cut from; the rim slope is ``asin(a / Rs)`` (48.6 degrees by default).
    seam_width: half-width ``w`` of a seam groove (texels). seam_depth: its depth (texels).
    """

    size: int = 256
    panels: int = 2
    rivets: int = 4
    rivet_radius: float = 9.0
    rivet_sphere: float = 12.0
    seam_width: float = 5.0
    seam_depth: float = 2.5

    def __post_init__(self) -> None:
        if isinstance(self.size, bool) or not isinstance(self.size, (int, np.integer)) or self.size < 8:
            raise InputError(f"map size must be an integer >= 8 texels, got {self.size!r}")
        if self.panels < 1 or self.rivets < 2:
            raise InputError(f"need panels >= 1 and rivets >= 2 per panel edge, got {self.panels}, {self.rivets}")
        if not 0.0 < self.rivet_radius < self.rivet_sphere:
            raise InputError(f"need 0 < rivet_radius < rivet_sphere, got {self.rivet_radius}, {self.rivet_sphere}")
        if self.seam_width <= 0 or self.seam_depth < 0:
            raise InputError(f"need seam_width > 0 and seam_depth >= 0, got {self.seam_width}, {self.seam_depth}")

    @property
    def panel_size(self) -> float:
        """Panel edge in texels."""
        return self.size / self.panels

    @property
    def pitch(self) -> float:
        """Spacing of rivet slots in texels."""
        return self.panel_size / self.rivets


@dataclass(frozen=True)
class PatternFields:
    """Per-texel fields of a :class:`PanelPattern` at the texel centres, all (size, size).

    height: texels. grad_x, grad_y: dh/dx (along columns, +u) and dh/dy (along rows, +v).
    rivet: True inside a rivet's rim. seam: groove profile in [0, 1] (1 at the seam's centre line).
    panel: panel index in reading order (row-major over the tile).
    """

    height: F64
    grad_x: F64
    grad_y: F64
    rivet: NDArray[np.bool_]
    seam: F64
    panel: NDArray[np.int64]


def _seam_axis(c: F64, pattern: PanelPattern) -> tuple[F64, F64, F64]:
    """Groove height, slope and profile along one axis; ``c`` texel-centre coordinates."""
    p, w = pattern.panel_size, pattern.seam_width
    d = np.mod(c + p / 2.0, p) - p / 2.0  # signed distance to the nearest panel edge
    inside = np.abs(d) < w
    profile = np.where(inside, 0.5 * (1.0 + np.cos(math.pi * d / w)), 0.0)
    h = -pattern.seam_depth * profile
    slope = np.where(inside, pattern.seam_depth * 0.5 * math.pi / w * np.sin(math.pi * d / w), 0.0)
    return h, slope, profile


def pattern_fields(pattern: PanelPattern | None = None) -> PatternFields:
    """Height, analytic gradient and regions of the panel pattern at every texel centre."""
    pat = pattern or PanelPattern()
    n = pat.size
    c = np.arange(n, dtype=np.float64) + 0.5
    x, y = np.meshgrid(c, c)  # x along columns (u), y along rows (v)
    hx, sx, px = _seam_axis(x, pat)
    hy, sy, py = _seam_axis(y, pat)
    height = hx + hy
    gx, gy = sx.copy(), sy.copy()
    # Rivets: the nearest slot centre; only the outer ring of slots of each panel holds a rivet.
    pitch = pat.pitch
    kx, ky = np.floor(x / pitch), np.floor(y / pitch)
    dx, dy = x - (kx + 0.5) * pitch, y - (ky + 0.5) * pitch
    ix, iy = np.mod(kx, pat.rivets), np.mod(ky, pat.rivets)
    ring = (ix == 0) | (ix == pat.rivets - 1) | (iy == 0) | (iy == pat.rivets - 1)
    d2 = dx * dx + dy * dy
    a, rs = pat.rivet_radius, pat.rivet_sphere
    rivet = ring & (d2 < a * a)
    cap = np.sqrt(np.maximum(rs * rs - d2, 0.0))
    height = height + np.where(rivet, cap - math.sqrt(rs * rs - a * a), 0.0)
    safe = np.where(rivet, cap, 1.0)
    gx = gx + np.where(rivet, -dx / safe, 0.0)
    gy = gy + np.where(rivet, -dy / safe, 0.0)
    seam = np.maximum(px, py)
    panel = (np.floor(y / pat.panel_size) * pat.panels + np.floor(x / pat.panel_size)).astype(np.int64)
    return PatternFields(height, gx, gy, rivet, seam, panel)


def encode_normals(n: F64) -> U8:
    """(..., 3) unit vectors -> uint8 ``floor(255 (n/2 + 1/2) + 1/2)``."""
    return np.clip(np.floor(255.0 * (np.asarray(n) * 0.5 + 0.5) + 0.5), 0, 255).astype(np.uint8)


def decode_normals(texels: NDArray[np.generic]) -> F64:
    """(..., >=3) 8-bit texels -> (..., 3) float64 ``v / 255 * 2 - 1`` (not renormalised)."""
    return np.asarray(texels)[..., :3].astype(np.float64) / 255.0 * 2.0 - 1.0


def normal_map(pattern: PanelPattern | None = None) -> U8:
    """The riveted-panel tangent-space normal map, (size, size, 4) uint8 RGBA.

    RGB encodes ``normalize(-dh/dx, -dh/dy, 1)`` (module docstring), A the height scaled to 0-255.
    """
    f = pattern_fields(pattern)
    n = np.stack([-f.grad_x, -f.grad_y, np.ones_like(f.height)], axis=-1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    span = float(f.height.max() - f.height.min())
    alpha = (f.height - f.height.min()) / (span if span > 0 else 1.0)
    out = np.empty((*f.height.shape, 4), dtype=np.uint8)
    out[..., :3] = encode_normals(n)
    out[..., 3] = np.floor(255.0 * alpha + 0.5).astype(np.uint8)
    return out


def base_map(pattern: PanelPattern | None = None) -> U8:
    """The painted-panel base map, (size, size, 4) uint8: RGB colour, A gloss (module docstring)."""
    pat = pattern or PanelPattern()
    f = pattern_fields(pat)
    colours = np.asarray(PANEL_COLOURS, dtype=np.float64)
    paint = colours[f.panel % len(colours)]
    # A faint brushed streak along the rows, periodic over the tile so the map still tiles.
    c = (np.arange(pat.size, dtype=np.float64) + 0.5) / pat.size
    streak = 1.0 + 0.05 * np.sin(2 * math.pi * 23 * c)[:, None] * np.sin(2 * math.pi * 3 * c)[None, :]
    paint = paint * streak[..., None]
    s = f.seam[..., None]
    rgb = paint * (1.0 - s) + np.asarray(SEAM_COLOUR) * s
    gloss = GLOSS_PAINT * (1.0 - f.seam) + GLOSS_SEAM * f.seam
    rgb = np.where(f.rivet[..., None], np.asarray(RIVET_COLOUR), rgb)
    gloss = np.where(f.rivet, GLOSS_RIVET, gloss)
    out = np.empty((pat.size, pat.size, 4), dtype=np.uint8)
    out[..., :3] = np.floor(255.0 * np.clip(rgb, 0.0, 1.0) + 0.5)
    out[..., 3] = np.floor(255.0 * np.clip(gloss, 0.0, 1.0) + 0.5)
    return out


def as_rgba8(pixels: NDArray[np.generic], what: str = "map") -> U8:
    """An (H, W, C) image as (H, W, 4) uint8 RGBA.

    uint8 is kept; floats are clamped to [0, 1] and rounded (``round(255 v)``); C = 1 is grey
    (alpha 255), 2 grey + alpha, 3 RGB (alpha 255), 4 RGBA.

    Raises
    ------
    InputError: not (H, W) or (H, W, 1-4), naming ``what``.
    """
    from ps14.textures.io import to_uint8

    arr = np.asarray(pixels)
    if arr.ndim == 2:
        arr = arr[..., None]
    if arr.ndim != 3 or min(arr.shape[:2]) < 1 or not 1 <= arr.shape[2] <= 4:
        raise InputError(f"{what}: need an (H, W) or (H, W, 1-4) image, got shape {arr.shape}")
    if arr.dtype.kind not in "uif":
        raise InputError(f"{what}: pixels must be numbers, got dtype {arr.dtype}")
    a8 = to_uint8(arr)
    c = a8.shape[2]
    out = np.full((*a8.shape[:2], 4), 255, dtype=np.uint8)
    if c in (1, 2):
        out[..., :3] = a8[..., :1]
        if c == 2:
            out[..., 3] = a8[..., 1]
    else:
        out[..., :c] = a8
    return out


def load_map(path: str | os.PathLike[str]) -> U8:
    """Read a normal or base map from an image file as (H, W, 4) uint8 RGBA (see :func:`as_rgba8`).

    A normal map's RGB must follow the encoding of the module docstring (green = +v, down).

    Raises
    ------
    InputError: ``"<path>: <reason>"`` for a missing, unreadable or unsupported file.
    """
    from ps14.textures.io import read_image

    img = read_image(path)
    return as_rgba8(img.pixels, os.fspath(path))


__all__ = ["GLOSS_PAINT", "GLOSS_RIVET", "GLOSS_SEAM", "PANEL_COLOURS", "PanelPattern", "PatternFields",
           "as_rgba8", "base_map", "decode_normals", "encode_normals", "load_map", "normal_map",
           "pattern_fields"]
