"""Brute-force cosine convolution of a light probe, the reference every faster method is checked against.

Each probe texel j is a light of colour ``L_j Omega_j / pi`` in direction ``w_j`` (docs/cubemaps.md),
so the output holds **E / pi**::

    E(n) / pi = (1 / pi) * sum_j L_j * max(0, n . w_j) * Omega_j

with the exact texel solid angles ``Omega_j`` (a white furnace gives 1 to rounding). This is
CubeMapGen's "Cosine" filter with a 180 degree base angle, except that it divides by pi rather than
by the numerical sum of the weights; the two agree to the O(h^2) quadrature error.

References
----------
docs/cubemaps.md
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray
from tqdm import tqdm

from ps14.cubemaps.lights import check_size
from ps14.cubemaps.sh import Negative, check_probe, probe_samples
from ps14.diagnostics import InputError
from ps14.textures.cubegeom import texel_directions, texel_solid_angles

#: Output texels per block. Blocks are (rows x columns) tiles of the cosine matrix; both sides are
#: bounded so a large probe does not degenerate into one-row products, which numpy runs far slower.
_BLOCK_ROWS = 128
#: Input texels per block: 128 x 4096 float64 = 4 MiB, cache-sized; memory is bounded for any probe.
_BLOCK_COLS = 4096


def downsample_cube(faces: object, size: int, negative: Negative = "error") -> NDArray[np.float64]:
    """Reduce cube faces by an integer factor with a solid-angle-weighted box filter.

    Output texel = ``sum(L_j Omega_j) / sum(Omega_j)`` over its f x f input texels (f = M / size).
    Weighting by the exact solid angles keeps the total flux ``sum L Omega`` of every output texel
    equal to that of its inputs, so the white furnace stays exactly 1 and the irradiance computed
    from the smaller cube differs only by the O(h^2) quadrature error of the larger texels. (Inside a
    2x2 box the solid angles differ by < 2 % at M = 64, so an unweighted box would also do; the
    weighted one costs nothing more.)

    Parameters
    ----------
    faces: (6, M, M, 3) float radiance (validated as :func:`ps14.cubemaps.sh.check_probe`).
    size: output face size N >= 1; M must be a multiple of N.

    Returns
    -------
    (6, N, N, 3) float64.
    """
    n = check_size(size)
    arr = check_probe(faces, "faces", negative)
    if arr.ndim != 4:
        raise InputError(f"downsample_cube needs cube faces (6, M, M, 3), got shape {arr.shape}")
    m = arr.shape[1]
    if m % n:
        raise InputError(f"cannot box-filter {m}x{m} faces to {n}x{n}: {m} is not a multiple of {n}")
    f = m // n
    omega = texel_solid_angles(m)
    flux = (arr * omega[..., None]).reshape(6, n, f, n, f, 3).sum(axis=(2, 4))
    weight = omega.reshape(6, n, f, n, f).sum(axis=(2, 4))
    return flux / weight[..., None]


def diffuse_from_probe_brute(probe: object, size: int = 32, progress: bool = False,
                             negative: Negative = "error", normalize: bool = False) -> NDArray[np.float32]:
    """Diffuse (irradiance) cube map by brute-force cosine convolution with exact texel solid angles.

    Parameters
    ----------
    probe: radiance >= 0, cube faces (6, M, M, 3) or lat-long (H, 2H, 3) (every pixel is a sample;
        downsample large probes first, e.g. with :func:`downsample_cube`, as CubeMapGen advises).
    size: output face size N >= 1.
    progress: show a tqdm progress bar over the blocks of output texels.
    negative: ``"error"`` or ``"clamp"`` for negative texels.
    normalize: divide each output by its numerical ``(1/pi) sum_j max(0, n.w_j) Omega_j`` instead of
        by 1, as CubeMapGen does (its ``Sigma / Sigma weight``): the white furnace becomes exact, but
        the result is no longer the plain Riemann sum whose O(h^2) error docs/cubemaps.md
        quotes. Default False (the plain sum).

    Returns
    -------
    (6, N, N, 3) float32 E/pi at the texel-centre directions.

    Notes
    -----
    Cost: (6 N^2) x (number of input samples) taps, e.g. 64^2 faces into 32^2 = 151 M taps, done
    as blocked float64 matrix products ``max(0, D_out @ W_in^T) @ (L Omega / pi)``. Measured: 64^2 ->
    32^2 in about 0.25 s on the 2-core test machine. Quadrature error (plain sum): the white furnace
    gives 1 - 1.6e-5 at 64^2 input, the hemisphere sky 1.8e-4 max at 32^2 input (O(h^2)).

    References
    ----------
    docs/cubemaps.md
    """
    n = check_size(size)
    dirs_in, omega, rad = probe_samples(probe, negative=negative)
    weighted = rad * (omega / math.pi)[:, None]  # each input texel as a light of colour L Omega / pi
    # Drop empty texels: they add nothing, and real probes with black regions get cheaper.
    # (Not when normalising: the weight sum needs every texel.)
    keep = np.ones(len(omega), dtype=bool) if normalize else np.any(weighted > 0, axis=1)
    w_in = np.ascontiguousarray(dirs_in[keep].T)  # (3, K)
    # A 4th column carries Omega / pi, so the same product yields the weight sums for `normalize`.
    lw = np.concatenate([weighted[keep], (omega[keep] / math.pi)[:, None]], axis=1)  # (K, 4)
    d_out = texel_directions(n).reshape(-1, 3)
    p, k = d_out.shape[0], w_in.shape[1]
    out = np.zeros((p, 4), dtype=np.float64)
    if k == 0:
        return np.zeros((6, n, n, 3), dtype=np.float32)
    rows, cols = min(p, _BLOCK_ROWS), min(k, _BLOCK_COLS)
    cos = np.empty((rows, cols), dtype=np.float64)
    starts = range(0, p, rows)
    for r0 in tqdm(starts, total=len(starts), disable=not progress, desc="cosine convolution", unit="block"):
        r1 = min(p, r0 + rows)
        for k0 in range(0, k, cols):
            k1 = min(k, k0 + cols)
            block = cos[: r1 - r0, : k1 - k0]
            np.matmul(d_out[r0:r1], w_in[:, k0:k1], out=block)
            np.maximum(block, 0.0, out=block)
            out[r0:r1] += block @ lw[k0:k1]
    result = out[:, :3] / out[:, 3:] if normalize else out[:, :3]
    return result.astype(np.float32).reshape(6, n, n, 3)
