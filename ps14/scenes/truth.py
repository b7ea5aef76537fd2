"""Float64 ground truth of the chapter scene: what the listing computes, without its approximations.

Per object pixel (:func:`ground_truth`):

1. ``n_t`` = the normal map sampled **bilinearly in float64** at t0 (wrap, D3D texel centres:
   weights from ``u W - 0.5``), each channel decoded as ``v / 255 * 2 - 1``.
2. ``N = normalize(M n_t)`` with ``M = [T B N_geom]`` (the listing's three dp3 rows), ``E`` the
   unit surface-to-eye vector (``eye_scale`` does not enter: the truth is the ideal formula).
3. diffuse ``= ambient + sum_k c_k max(0, N . l_k)``: the exact sum the diffuse cube map
   tabulates at its texel centres (no 8-bit rounding, no saturation, no texel interpolation).
4. ``R = 2 N (N . E) - E``; specular ``= reflection_ambient + sum_k c_k max(0, R . l_k)^p``: the
   same analytic function :func:`ps14.cubemaps.reflection_from_lights` samples.
5. base, gloss = the base map's rgb and alpha, bilinear in float64, ``/ 255``.
6. color ``= clamp(base * diffuse + gloss * specular, 0, 1)``, as ``mul r1.rgb, r3.a, r2`` then
   ``mad r0.rgb, r3, r4, r1``.

diffuse and specular are returned unclamped; the 8-bit cube maps of the hardware path saturate
at 1, so where the exact sum exceeds 1 the listing's result is lower than this truth by design.
With an ``environment`` cube instead of lights, specular is the environment itself sampled in
float64 at R (bilinear on the face, clamped at face edges, as its texture), and diffuse the exact
cosine convolution ``(1/pi) sum_j L_j max(0, N . w_j) Omega_j`` over its texels, evaluated at N
(the quantity the diffuse map tabulates; box-filtered to 64 first when larger, like the map).

Off the object, diffuse = specular = 0 and color = the background.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ps14.scenes.chapter import ChapterScene, _reduced_environment, background, eye_vectors
from ps14.scenes.maps import decode_normals
from ps14.textures.cubegeom import select_face, texel_directions, texel_solid_angles

F64 = NDArray[np.float64]

#: Output texels x environment texels per block of the convolution (2^22 float64 = 32 MiB).
_BLOCK = 1 << 22


@dataclass(frozen=True)
class GroundTruth:
    """Float64 truth of a scene, per pixel.

    Attributes
    ----------
    diffuse, specular, color: (H, W, 3) float64 (module docstring); color in [0, 1].
    mask: (H, W) bool object pixels.
    normal: (H, W, 3) unit bumped world normal N. reflection: (H, W, 3) unit R.
    base: (H, W, 3) base colour in [0, 1]. gloss: (H, W) in [0, 1].
    """

    diffuse: F64
    specular: F64
    color: F64
    mask: NDArray[np.bool_]
    normal: F64
    reflection: F64
    base: F64
    gloss: F64


def bilinear_wrap(image: F64, uv: F64) -> F64:
    """Bilinear lookup with wrap addressing, D3D texel centres, float64.

    Parameters
    ----------
    image: (H, W, C) float texel values; row 0 at v = 0.
    uv: (..., 2) coordinates (any real values; wrap repeats the image every 1.0).

    Returns
    -------
    (..., C) float64: texel (i, j) has its centre at ((j + 0.5)/W, (i + 0.5)/H); weights come from
    ``u W - 0.5`` and ``v H - 0.5`` (docs/reference.md).
    """
    img = np.asarray(image, dtype=np.float64)
    h, w = img.shape[:2]
    x = uv[..., 0] * w - 0.5
    y = uv[..., 1] * h - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    i0 = np.mod(y0.astype(np.int64), h)
    j0 = np.mod(x0.astype(np.int64), w)
    i1, j1 = np.mod(i0 + 1, h), np.mod(j0 + 1, w)
    top = img[i0, j0] * (1 - fx) + img[i0, j1] * fx
    bottom = img[i1, j0] * (1 - fx) + img[i1, j1] * fx
    return top * (1 - fy) + bottom * fy


def bilinear_cube(faces: F64, d: F64) -> F64:
    """Bilinear cube lookup, float64: face by :func:`~ps14.textures.cubegeom.select_face`, then
    bilinear on that face with texel indices clamped to the face (no seamless filtering, D3D9).

    faces: (6, N, N, C); d: (..., 3) directions, any length. Returns (..., C).
    """
    f = np.asarray(faces, dtype=np.float64)
    n = f.shape[1]
    face, s, t = select_face(d)
    x, y = s * n - 0.5, t * n - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    j0 = np.clip(x0.astype(np.int64), 0, n - 1)
    j1 = np.clip(x0.astype(np.int64) + 1, 0, n - 1)
    i0 = np.clip(y0.astype(np.int64), 0, n - 1)
    i1 = np.clip(y0.astype(np.int64) + 1, 0, n - 1)
    top = f[face, i0, j0] * (1 - fx) + f[face, i0, j1] * fx
    bottom = f[face, i1, j0] * (1 - fx) + f[face, i1, j1] * fx
    return top * (1 - fy) + bottom * fy


def cosine_convolution(faces: F64, normals: F64) -> F64:
    """``(1/pi) sum_j L_j max(0, n . w_j) Omega_j`` over the texels of ``faces`` (6, M, M, 3),
    at every unit ``normals`` (..., 3) exactly (blocked matrix products). Returns (..., 3) E/pi."""
    m = faces.shape[1]
    w = texel_directions(m).reshape(-1, 3)
    lw = faces.reshape(-1, 3) * (texel_solid_angles(m).reshape(-1, 1) / math.pi)
    flat = normals.reshape(-1, 3)
    out = np.zeros((flat.shape[0], 3))
    rows = max(1, _BLOCK // w.shape[0])
    from ps14 import progress

    with progress.bar(flat.shape[0], "ground truth (cosine convolution)", "pixel",
                      hide=flat.shape[0] * w.shape[0] < progress.MIN_PIXELS * 4096) as bar:
        for r0 in range(0, flat.shape[0], rows):
            cos = flat[r0:r0 + rows] @ w.T
            np.maximum(cos, 0.0, out=cos)
            out[r0:r0 + rows] = cos @ lw
            bar.update(min(rows, flat.shape[0] - r0))
    return out.reshape(*normals.shape[:-1], 3)


def _lobes(v: F64, dirs: F64, cols: F64, constant: tuple[float, float, float], exponent: float) -> F64:
    """``constant + sum_k cols_k max(0, v . dirs_k)^exponent`` for (P, 3) unit v."""
    out = np.broadcast_to(np.asarray(constant, dtype=np.float64), v.shape).copy()
    if len(dirs):
        cos = np.maximum(v @ dirs.T, 0.0)
        if exponent != 1.0:
            cos = cos ** exponent
        out += cos @ cols
    return out


def ground_truth(scene: ChapterScene) -> GroundTruth:
    """The float64 truth of ``scene`` (module docstring for the formulas and conventions).

    Returns
    -------
    :class:`GroundTruth` of (H, W, ...) float64 arrays.
    """
    rays = scene.rays()
    hit = scene.hit(rays)
    mask = hit.mask
    h, w = mask.shape
    ru, rv = scene.repeat
    uv = hit.uv[mask] * np.array([ru, rv])
    n_t = bilinear_wrap(decode_normals(scene.normal_texels()), uv)
    n_world = (hit.tangent[mask] * n_t[:, 0:1] + hit.bitangent[mask] * n_t[:, 1:2]
               + hit.normal[mask] * n_t[:, 2:3])
    n_unit = n_world / np.linalg.norm(n_world, axis=-1, keepdims=True)
    e_unit = eye_vectors(scene, hit, rays)[mask]
    refl = 2.0 * n_unit * np.einsum("pi,pi->p", n_unit, e_unit)[:, None] - e_unit
    if scene.environment is None:
        dirs, cols = scene.light_vectors()
        diffuse = _lobes(n_unit, dirs, cols, scene.ambient, 1.0)
        specular = _lobes(refl, dirs, cols, scene.reflection_ambient, scene.exponent)
    else:
        env = np.asarray(scene.environment, dtype=np.float64)
        diffuse = cosine_convolution(_reduced_environment(env), n_unit)
        specular = bilinear_cube(env, refl)
    texels = bilinear_wrap(scene.base_texels().astype(np.float64) / 255.0, uv)
    base, gloss = texels[:, :3], texels[:, 3]
    color = np.clip(base * diffuse + gloss[:, None] * specular, 0.0, 1.0)

    def full(values: F64, k: int, filler: F64 | float = 0.0) -> F64:
        out = np.broadcast_to(filler, (h, w, k)).copy()
        out[mask] = values
        return out

    bg = background(w, h)[..., :3]
    gloss_full = np.zeros((h, w))
    gloss_full[mask] = gloss
    return GroundTruth(full(diffuse, 3), full(specular, 3), full(color, 3, bg), mask,
                       full(n_unit, 3), full(refl, 3), full(base, 3), gloss_full)


__all__ = ["GroundTruth", "bilinear_cube", "bilinear_wrap", "cosine_convolution", "ground_truth"]
