"""Spherical-harmonic irradiance (Ramamoorthi & Hanrahan 2001) up to band l = 4, and probe sampling.

Conventions
-----------
Basis
    Real SH ``Y_lm``, orthonormal on the sphere, in **Ramamoorthi & Hanrahan's sign convention:
    no Condon-Shortley phase**, so every function is a polynomial in (x, y, z) with a positive
    leading constant (``Y_1,-1 = +0.488603 y``, ``Y_21 = +1.092548 xz``; ``m < 0`` is the
    ``sin(|m| phi)`` family, ``m > 0`` the ``cos(m phi)`` one, with phi measured from +X towards +Y
    and z the polar axis). The same :func:`sh_basis` is used for projection and evaluation, so
    results are independent of the choice; coefficients exchanged with Sloan/D3DX/cmft/Filament
    need odd-m coefficients negated (docs/cubemaps.md, filament #744).
Ordering
    Flat index ``k = l^2 + l + m``: (0,0), (1,-1), (1,0), (1,1), (2,-2), ..., (4,4); ``order`` is
    the number of bands, 3 -> 9 coefficients ("sh9"), 5 -> 25 ("sh25").
Stored value
    :func:`irradiance_sh` returns **E / pi** (a radiance-like value; white furnace -> 1), as
    CubeMapGen, cmft, MaterialX and Filament store: band l is multiplied by ``A_l / pi`` =
    1, 2/3, 1/4, 0, -1/24.
Lat-long probes
    ``(H, W, C)`` arrays with ``W == 2 H``, in the convention of :mod:`ps14.textures.layouts`
    (whose ``latlong_directions(W, H)`` / ``latlong_solid_angles(W, H)`` are used): top row = +Y;
    column centre ``u = (x + 0.5) / W``, ``phi = 2 pi u - pi`` (the centre column looks along +Z,
    ``u = 3/4`` along +X), latitude ``lat = pi/2 - pi (y + 0.5) / H``, direction
    ``(sin(phi) cos(lat), sin(lat), cos(phi) cos(lat))``; exact pixel solid angle
    ``(cos(y pi / H) - cos((y + 1) pi / H)) * 2 pi / W`` (MaterialX Harmonics.cpp).

References
----------
docs/cubemaps.md.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from ps14.cubemaps.lights import Light, check_size, light_arrays
from ps14.diagnostics import InputError
from ps14.textures.cubegeom import texel_directions, texel_solid_angles
from ps14.textures.layouts import latlong_directions, latlong_solid_angles

Window = Literal["hann", "lanczos", "sinc4"]
Negative = Literal["error", "clamp"]

#: Highest band the basis implements; ``order`` (bands) may be 1..MAX_ORDER.
MAX_ORDER = 5

#: Clamped-cosine convolution factors A_l for l = 0..4 (R&H 2001): pi, 2pi/3, pi/4, 0, -pi/24.
SH_COSINE_FACTORS: tuple[float, ...] = (math.pi, 2.0 * math.pi / 3.0, math.pi / 4.0, 0.0, -math.pi / 24.0)

# Normalisation constants of the real basis (Wikipedia's table of real SH, no Condon-Shortley phase).
_K00 = 0.5 * math.sqrt(1.0 / math.pi)
_K1 = math.sqrt(3.0 / (4.0 * math.pi))
_K2a = 0.5 * math.sqrt(15.0 / math.pi)      # xy, yz, xz
_K20 = 0.25 * math.sqrt(5.0 / math.pi)      # 3z^2 - 1
_K22 = 0.25 * math.sqrt(15.0 / math.pi)     # x^2 - y^2
_K33 = 0.25 * math.sqrt(35.0 / (2.0 * math.pi))
_K32a = 0.5 * math.sqrt(105.0 / math.pi)
_K31 = 0.25 * math.sqrt(21.0 / (2.0 * math.pi))
_K30 = 0.25 * math.sqrt(7.0 / math.pi)
_K32b = 0.25 * math.sqrt(105.0 / math.pi)
_K44a = 0.75 * math.sqrt(35.0 / math.pi)
_K43 = 0.75 * math.sqrt(35.0 / (2.0 * math.pi))
_K42a = 0.75 * math.sqrt(5.0 / math.pi)
_K41 = 0.75 * math.sqrt(5.0 / (2.0 * math.pi))
_K40 = 3.0 / 16.0 * math.sqrt(1.0 / math.pi)
_K42b = 3.0 / 8.0 * math.sqrt(5.0 / math.pi)
_K44b = 3.0 / 16.0 * math.sqrt(35.0 / math.pi)

#: Samples per block when projecting, so a 1024x512 probe never needs a (524288, 25) basis at once.
_PROJECT_BLOCK = 1 << 16


def _check_order(order: object) -> int:
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or not 1 <= order <= MAX_ORDER:
        raise InputError(f"SH order (number of bands) must be an integer 1..{MAX_ORDER} "
                         f"(3 = sh9, 5 = sh25), got {order!r}")
    return int(order)


def sh_index(l: int, m: int) -> int:  # noqa: E741 - l is the standard band symbol
    """Flat coefficient index ``l^2 + l + m`` of band ``l``, ``-l <= m <= l``."""
    return l * l + l + m


def sh_basis(directions: NDArray[np.floating], order: int = 3) -> NDArray[np.float64]:
    """Real orthonormal SH basis (R&H signs, no Condon-Shortley phase) at unit directions.

    Parameters
    ----------
    directions: (..., 3) **unit** vectors (not normalised here).
    order: number of bands 1..5 (1, 4, 9, 16 or 25 functions).

    Returns
    -------
    (..., order^2) float64, index ``l^2 + l + m``.
    """
    d = np.asarray(directions, dtype=np.float64)
    return np.moveaxis(_sh_rows(d[..., 0], d[..., 1], d[..., 2], order), 0, -1)


def _sh_rows(x: NDArray[np.float64], y: NDArray[np.float64], z: NDArray[np.float64], order: int,
             ) -> NDArray[np.float64]:
    """(order^2, ...) basis with the function index first, so each row is written contiguously."""
    order = _check_order(order)
    out = np.empty((order * order,) + x.shape, dtype=np.float64)
    out[0] = _K00
    if order > 1:
        out[1] = _K1 * y
        out[2] = _K1 * z
        out[3] = _K1 * x
    if order > 2:
        xx, yy, zz = x * x, y * y, z * z
        out[4] = _K2a * x * y
        out[5] = _K2a * y * z
        out[6] = _K20 * (3.0 * zz - 1.0)
        out[7] = _K2a * x * z
        out[8] = _K22 * (xx - yy)
    if order > 3:
        out[9] = _K33 * y * (3.0 * xx - yy)
        out[10] = _K32a * x * y * z
        out[11] = _K31 * y * (5.0 * zz - 1.0)
        out[12] = _K30 * z * (5.0 * zz - 3.0)
        out[13] = _K31 * x * (5.0 * zz - 1.0)
        out[14] = _K32b * z * (xx - yy)
        out[15] = _K33 * x * (xx - 3.0 * yy)
    if order > 4:
        out[16] = _K44a * x * y * (xx - yy)
        out[17] = _K43 * y * z * (3.0 * xx - yy)
        out[18] = _K42a * x * y * (7.0 * zz - 1.0)
        out[19] = _K41 * y * z * (7.0 * zz - 3.0)
        out[20] = _K40 * (35.0 * zz * zz - 30.0 * zz + 3.0)
        out[21] = _K41 * x * z * (7.0 * zz - 3.0)
        out[22] = _K42b * (xx - yy) * (7.0 * zz - 1.0)
        out[23] = _K43 * x * z * (xx - 3.0 * yy)
        out[24] = _K44b * (xx * (xx - 3.0 * yy) - yy * (3.0 * xx - yy))
    return out


# --------------------------------------------------------------------------------------------------
# Probes: cube faces or lat-long arrays, reduced to (directions, solid angles, radiance) samples.


def check_probe(probe: object, what: str = "probe", negative: Negative = "error") -> NDArray[np.float64]:
    """Validate a probe and return its RGB as float64: cube faces (6, M, M, C) or lat-long (H, 2H, C).

    ``C`` is 3 or 4 (a fourth, alpha, channel is dropped). Raises :class:`InputError` naming the
    problem: wrong shape, non-finite texels (with their count), negative texels (with their count
    and the minimum) unless ``negative="clamp"``, which sets them to 0. Lossy EXR compression
    (DWAB, as in the shared probes) leaves tiny negatives, hence the option.
    """
    if negative not in ("error", "clamp"):
        raise InputError(f"negative must be 'error' or 'clamp', got {negative!r}")
    try:
        arr = np.asarray(probe, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{what} must be a numeric array, got {type(probe).__name__}") from exc
    cube = arr.ndim == 4 and arr.shape[0] == 6 and arr.shape[1] == arr.shape[2] and arr.shape[1] >= 1
    latlong = arr.ndim == 3 and arr.shape[0] >= 1 and arr.shape[1] == 2 * arr.shape[0]
    if not (cube or latlong) or arr.shape[-1] not in (3, 4):
        raise InputError(f"{what} has shape {arr.shape}: expected cube faces (6, M, M, 3) or a lat-long "
                         "image (H, 2H, 3) (a 4th, alpha, channel is allowed and ignored)")
    arr = arr[..., :3]
    if not np.isfinite(arr.sum()):  # fast path: a finite sum means every value is finite
        bad = ~np.isfinite(arr).all(axis=-1)
        if bad.any():
            raise InputError(f"{what} has {int(bad.sum())} texel(s) with NaN or infinite values")
    if arr.min() < 0:
        neg = (arr < 0).any(axis=-1)
        if negative == "error":
            raise InputError(f"{what} has {int(neg.sum())} texel(s) with negative values "
                             f"(min {arr.min():.3g}); "
                             "radiance must be >= 0 (pass negative='clamp' to clamp them to 0, e.g. for "
                             "the small negatives of lossy DWAB EXR files)")
        arr = np.maximum(arr, 0.0)
    return arr


def probe_samples(probe: object, what: str = "probe", negative: Negative = "error",
                  ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """A probe as quadrature samples ``(directions (K, 3), solid angles (K,), radiance (K, 3))``.

    Cube faces use :func:`ps14.textures.cubegeom.texel_directions` / ``texel_solid_angles``;
    lat-long arrays ``ps14.textures.layouts.latlong_directions`` / ``latlong_solid_angles``. Both
    sets of solid angles are exact and sum to 4 pi. Validation as :func:`check_probe`.
    """
    arr = check_probe(probe, what, negative)
    if arr.ndim == 4:
        m = arr.shape[1]
        dirs, omega = texel_directions(m), texel_solid_angles(m)
    else:
        h, w = arr.shape[:2]
        dirs, omega = latlong_directions(w, h), latlong_solid_angles(w, h)
    return dirs.reshape(-1, 3), omega.reshape(-1), arr.reshape(-1, 3)


# --------------------------------------------------------------------------------------------------
# Projection and evaluation.


def project_sh(probe: object, order: int = 3, renormalise: bool = True, negative: Negative = "error",
               ) -> NDArray[np.float64]:
    """Project a radiance probe onto SH: ``L_lm = sum_j L_j Y_lm(w_j) Omega_j``.

    Parameters
    ----------
    probe: cube faces (6, M, M, 3) or lat-long (H, 2H, 3) radiance, >= 0 (see :func:`check_probe`).
    order: number of bands, 3 (9 coefficients) or 5 (25); 1..5 accepted.
    renormalise: multiply by ``4 pi / sum(Omega)`` as CubeMapGen and cmft do (a no-op to ~1e-14 with
        the exact solid angles used here, kept for parity).
    negative: ``"error"`` or ``"clamp"`` for negative texels.

    Returns
    -------
    (order^2, 3) float64 radiance coefficients (R&H normalisation: a white furnace gives
    ``L_00 = 2 sqrt(pi)``, all others 0).

    References
    ----------
    docs/cubemaps.md
    """
    order = _check_order(order)
    dirs, omega, rad = probe_samples(probe, negative=negative)
    weighted = rad * omega[:, None]
    xyz = np.ascontiguousarray(dirs.T)  # (3, K): contiguous components for the basis polynomials
    coeffs = np.zeros((order * order, 3))
    for j in range(0, dirs.shape[0], _PROJECT_BLOCK):
        sl = slice(j, j + _PROJECT_BLOCK)
        coeffs += _sh_rows(xyz[0, sl], xyz[1, sl], xyz[2, sl], order) @ weighted[sl]
    if renormalise:
        coeffs *= 4.0 * math.pi / omega.sum()
    return coeffs


def sh_window(order: int, window: Window | None = None, window_width: float | None = None,
              ) -> NDArray[np.float64]:
    """(order,) per-band window factors ``h_l`` (1 everywhere for ``window=None``).

    With ``w = window_width`` (default ``order + 1``, so the top band is attenuated but kept), and
    ``h_l = 0`` for ``l >= w``:

    - ``"hann"``: ``(1 + cos(pi l / w)) / 2``;
    - ``"lanczos"``: ``sinc(l / w) = sin(pi l / w) / (pi l / w)``;
    - ``"sinc4"``: ``sinc(l / w)^4`` (Filament's ``windowSH``).

    References
    ----------
    docs/cubemaps.md.
    """
    order = _check_order(order)
    if window is None:
        return np.ones(order)
    if window not in ("hann", "lanczos", "sinc4"):
        raise InputError(f"window must be None, 'hann', 'lanczos' or 'sinc4', got {window!r}")
    w = float(order + 1) if window_width is None else float(window_width)
    if not math.isfinite(w) or w <= 0:
        raise InputError(f"window_width must be a finite number > 0 (in bands), got {window_width!r}")
    lv = np.arange(order, dtype=np.float64)
    t = lv / w
    if window == "hann":
        h = 0.5 * (1.0 + np.cos(math.pi * t))
    else:
        h = np.sinc(t)  # numpy's sinc is sin(pi t)/(pi t)
        if window == "sinc4":
            h = h ** 4
    return np.where(lv < w, h, 0.0)


def irradiance_sh(coeffs: NDArray[np.floating], directions: NDArray[np.floating],
                  window: Window | None = None, window_width: float | None = None) -> NDArray[np.float64]:
    """Evaluate SH irradiance as **E / pi**: ``sum_lm (A_l / pi) h_l L_lm Y_lm(n)``.

    Parameters
    ----------
    coeffs: (K, C) radiance coefficients from :func:`project_sh` (K = 1, 4, 9, 16 or 25).
    directions: (..., 3) normals, any non-zero length (normalised here; lookups need not be).
    window, window_width: band window against ringing, see :func:`sh_window`.

    Returns
    -------
    (..., C) float64 E/pi (1 for a white furnace). For order 3 this is R&H's quadratic form
    (equation 13) divided by pi.

    References
    ----------
    docs/cubemaps.md
    """
    c = np.asarray(coeffs, dtype=np.float64)
    if c.ndim != 2:
        raise InputError(f"SH coefficients must be a (K, channels) array, got shape {c.shape}")
    order = math.isqrt(c.shape[0])
    if order * order != c.shape[0] or not 1 <= order <= MAX_ORDER:
        raise InputError(f"SH coefficients must have 1, 4, 9, 16 or 25 rows (bands 1..{MAX_ORDER}), "
                         f"got {c.shape[0]}")
    d = np.asarray(directions, dtype=np.float64)
    if d.shape[-1:] != (3,):
        raise InputError(f"directions must have shape (..., 3), got {d.shape}")
    norm = np.linalg.norm(d, axis=-1, keepdims=True)
    if np.any(norm == 0) or not np.all(np.isfinite(norm)):
        raise InputError("directions contain a zero-length or non-finite vector")
    band_scale = np.asarray(SH_COSINE_FACTORS[:order]) / math.pi * sh_window(order, window, window_width)
    per_coeff = np.repeat(band_scale, 2 * np.arange(order) + 1)
    return sh_basis(d / norm, order) @ (c * per_coeff[:, None])


def diffuse_from_probe_sh(probe: object, size: int = 32, order: int = 3, window: Window | None = None,
                          window_width: float | None = None, negative: Negative = "error",
                          ) -> NDArray[np.float32]:
    """Diffuse (irradiance) cube map of a probe by SH projection: sh9 (``order=3``) or sh25 (``order=5``).

    Parameters
    ----------
    probe: cube faces (6, M, M, 3) or lat-long (H, 2H, 3) radiance >= 0.
    size: output face size N >= 1.
    order: bands, 3 or 5 (1..5 accepted).
    window, window_width: optional deringing window (:func:`sh_window`).
    negative: ``"error"`` or ``"clamp"`` for negative texels.

    Returns
    -------
    (6, N, N, 3) float32 E/pi at the texel-centre directions.

    Notes
    -----
    Errors against the exact cosine convolution: for a single directional light, sh9 is off by up
    to 0.094 of the peak (at the terminator; +6.25 % at the peak, -0.040 behind); sh25 by 0.059.
    Real probes are far smoother (docs/cubemaps.md).
    """
    n = check_size(size)
    coeffs = project_sh(probe, order, negative=negative)
    return irradiance_sh(coeffs, texel_directions(n), window, window_width).astype(np.float32)


def sh_from_lights(lights: Light | Iterable[Light], ambient: Sequence[float] = (0.0, 0.0, 0.0),
                   order: int = 3, center: Sequence[float] = (0.0, 0.0, 0.0)) -> NDArray[np.float64]:
    """SH radiance coefficients of Brennan's lights, exact (no sampling).

    A light of colour c gives ``c max(0, n.l)`` as E/pi, i.e. radiance ``pi c delta(w - l)``, so
    ``L_lm = pi c Y_lm(l)``; a uniform ambient a (E/pi = a) adds ``L_00 = 2 sqrt(pi) a``. Evaluate with
    :func:`irradiance_sh`.

    Returns
    -------
    (order^2, 3) float64.
    """
    order = _check_order(order)
    dirs, cols = light_arrays(lights, center)
    amb = np.asarray(ambient, dtype=np.float64)
    if amb.shape != (3,) or not np.all(np.isfinite(amb)) or np.any(amb < 0):
        raise InputError(f"ambient must be three finite numbers >= 0, got {ambient!r}")
    coeffs = math.pi * (sh_basis(dirs, order).T @ cols)
    coeffs[0] += 2.0 * math.sqrt(math.pi) * amb
    return coeffs
