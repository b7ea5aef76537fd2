"""Cube-map geometry by Direct3D 9 rules: face selection, the (sc, tc, ma) table, texel directions
and exact texel solid angles. The one place these conventions live; samplers, image layouts and
diffuse-map builders all read it.

Conventions
-----------
Faces are numbered as ``D3DCUBEMAP_FACES``: 0 +X, 1 -X, 2 +Y, 3 -Y, 4 +Z, 5 -Z. On a face, ``s``
runs left to right and ``t`` top to bottom, both in [0, 1]; row 0 of a face image is ``t`` near 0.
Texel ``i`` of a face of size ``n`` has its centre at ``(i + 0.5) / n``.

References
----------
The D3D9 face diagram and ARB_texture_cube_map (the face table); docs/cubemaps.md (the conventions,
and why tie rules differ between implementations).
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ps14.models.base import select

FACE_NAMES: tuple[str, ...] = ("+X", "-X", "+Y", "-Y", "+Z", "-Z")

TieRule = Literal["zyx", "xyz", "swiftshader"]
ZeroSign = Literal["positive", "signbit"]

#: Tie rule when two components have equal magnitude (D3D9 states none, spec 9.3 UNCONFIRMED).
#: ``"zyx"`` (default): Z wins over Y over X, as D3D10/11 (D3D11.3 section 7.18.7) and llvmpipe.
#: ``"xyz"``: X over Y over Z (Mesa softpipe, CubeMapGen, cmft). ``"swiftshader"``: SwiftShader's
#: cyclic rule (x=y -> Y, y=z -> Z, x=z -> X; x=y=z -> +X whatever the signs).
DEFAULT_TIE: TieRule = "zyx"
#: Which face -0.0 selects on its axis. ``"positive"`` (default): ``>= 0`` picks the positive face
#: (softpipe, SwiftShader, CubeMapGen); ``"signbit"``: the sign bit picks (llvmpipe).
DEFAULT_ZERO_SIGN: ZeroSign = "positive"

# For each face: the major axis direction, and the world directions of +s (sc) and +t (tc).
_AXIS = np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], dtype=np.float64)
_U = np.array([[0, 0, -1], [0, 0, 1], [1, 0, 0], [1, 0, 0], [1, 0, 0], [-1, 0, 0]], dtype=np.float64)
_V = np.array([[0, -1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1], [0, -1, 0], [0, -1, 0]], dtype=np.float64)


#: The tie rules and zero-sign rules as the integer codes the shared steps below take (compiled
#: code switches on integers; the numpy entry points take the names).
TIE_CODES: dict[str, int] = {"zyx": 0, "xyz": 1, "swiftshader": 2}
ZERO_CODES: dict[str, int] = {"positive": 0, "signbit": 1}
#: How ``ps14.engines.compiled.scalar_kernel`` compiles this module's shared steps: no Python
#: zero-division checks (a zero ``ma`` divides to inf or NaN, which the step then replaces), and
#: inlined into the caller in numba's IR, so that the kernel's loops around a step vectorize.
NUMBA_OPTIONS: dict[str, Any] = {"error_model": "numpy", "inline": "always"}


def select_face(
    v: NDArray[np.floating], tie: TieRule = DEFAULT_TIE, zero_sign: ZeroSign = DEFAULT_ZERO_SIGN,
) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
    """Choose the face and the face coordinates of lookup vectors.

    Parameters
    ----------
    v: (..., 3) lookup vectors, any length (they need not be normalised).
    tie: the rule for equal magnitudes, see :data:`DEFAULT_TIE`.
    zero_sign: which face a signed zero selects, see :data:`DEFAULT_ZERO_SIGN`.

    Returns
    -------
    face: (...) int64 face numbers 0-5.
    s, t: (...) float64 face coordinates in [0, 1]: ``s = (sc/|ma| + 1)/2``, ``t = (tc/|ma| + 1)/2``.
        The zero vector gives the centre of the face its signs select (face +Z under the defaults),
        ``s = t = 0.5``, never NaN.
    """
    v = np.asarray(v, dtype=np.float64)
    lead = v.shape[:-1]
    v = v.reshape(-1, 3)
    with np.errstate(divide="ignore", invalid="ignore"):  # ma = 0 rows divide, then read 0.5
        face, s, t = face_coords(v[:, 0], v[:, 1], v[:, 2], tie_code(tie), zero_code(zero_sign))
    face = np.asarray(face, dtype=np.int64)
    if v.size and not (np.isfinite(v.max()) and np.isfinite(v.min())):  # max and min propagate NaN
        # With an inf or NaN component the face's exact dot products differ from the one term
        # face_terms keeps (0 * inf = NaN): those rows take the dot products.
        bad = ~np.isfinite(v).all(axis=1)
        vb, fb = v[bad], face[bad]
        mb = np.abs(vb[np.arange(vb.shape[0]), fb >> 1])  # |m|, the component on the face's axis
        sb = np.einsum("...i,...i->...", vb, _U[fb])
        tb = np.einsum("...i,...i->...", vb, _V[fb])
        safe_b = np.where(mb > 0, mb, 1.0)
        s[bad] = np.where(mb > 0, (sb / safe_b + 1.0) * 0.5, 0.5)
        t[bad] = np.where(mb > 0, (tb / safe_b + 1.0) * 0.5, 0.5)
    return face.reshape(lead), s.reshape(lead), t.reshape(lead)


def tie_code(tie: str) -> int:
    """:data:`TIE_CODES` of a tie rule, or a clear error."""
    if tie not in TIE_CODES:
        raise ValueError(f"unknown cube tie rule {tie!r}; use 'zyx', 'xyz' or 'swiftshader'")
    return TIE_CODES[tie]


def zero_code(zero_sign: str) -> int:
    """:data:`ZERO_CODES` of a zero-sign rule, or a clear error."""
    if zero_sign not in ZERO_CODES:
        raise ValueError(f"unknown cube zero-sign rule {zero_sign!r}; use 'positive' or 'signbit'")
    return ZERO_CODES[zero_sign]


# -- the shared steps: operators and select only, so that one body runs on numpy arrays (the
# numpy sampler) and, compiled by numba, on one pixel's scalars (the fused kernel) ------------

def face_terms(x: Any, y: Any, z: Any, tie: int, signbit: int) -> tuple[Any, Any, Any, Any]:
    """The face a lookup vector selects and the terms of its face coordinates: (face 0-5, sc, tc,
    ma) with ``s = (sc / ma + 1) / 2``, ``t = (tc / ma + 1) / 2`` (:func:`face_coords`).

    ``x, y, z``: finite components (arrays or scalars, float or integer: integers give the faces
    and terms of their exact float values); ``tie``, ``signbit``: :data:`TIE_CODES` and
    :data:`ZERO_CODES` of the rules. ``sc`` and ``tc`` are the one non-zero term of the dot
    products with the face's +s and +t directions (``_U``, ``_V``), ``ma = |m|`` for the signed
    major component m, whose sign picks the face of its axis.
    """
    ax, ay, az = abs(x), abs(y), abs(z)
    if tie == 0:  # zyx: Z over Y over X
        zmaj = (az >= ax) & (az >= ay)
        ymaj = (zmaj ^ True) & (ay >= ax)
        xmaj = (zmaj | ymaj) ^ True
    elif tie == 1:  # xyz: X over Y over Z
        xmaj = (ax >= ay) & (ax >= az)
        ymaj = (xmaj ^ True) & (ay >= az)
        zmaj = (xmaj | ymaj) ^ True
    else:  # SwiftShader's cyclic rule; no strict maximum (x = y = z) reads face +X's frame
        xs = (ax > ay) & (ax >= az)
        ys = (ay > az) & (ay >= ax)
        zs = (az > ax) & (az >= ay)
        none = (xs | ys | zs) ^ True
        xmaj = xs | none
        ymaj = ys & (xmaj ^ True)
        zmaj = zs & ((xmaj | ymaj) ^ True)
    m = select(xmaj, x, select(ymaj, y, z))
    ma = abs(m)
    neg = np.signbit(m) if signbit else m < 0
    face = neg + 2 * ymaj + 4 * zmaj
    sc = select(xmaj, z, x)
    sc = select((xmaj & (neg ^ True)) | (zmaj & neg), -sc, sc)
    tc = select(ymaj, z, y)
    tc = select(ymaj & (neg ^ True), tc, -tc)
    if tie == 2:
        face = select(none, 0, face)
        sc = select(none & neg, -sc, sc)
    return face, sc, tc, ma


def face_coords(x: Any, y: Any, z: Any, tie: int, signbit: int) -> tuple[Any, Any, Any]:
    """(face, s, t) of finite float lookup vectors (:func:`face_terms`); the zero vector gives the
    face centre s = t = 1/2 (its division by zero is discarded)."""
    face, sc, tc, ma = face_terms(x, y, z, tie, signbit)
    inside = ma > 0
    s = select(inside, (sc / ma + 1.0) * 0.5, 0.5)
    t = select(inside, (tc / ma + 1.0) * 0.5, 0.5)
    return face, s, t


def face_project(face: Any, x: Any, y: Any, z: Any) -> tuple[Any, Any]:
    """Face coordinates (s, t) of a lookup vector in the frame of a given face (not necessarily
    the one it selects): with the face's major axis A and its +s, +t directions U, V (``_AXIS``,
    ``_U``, ``_V``), ``ma = |v.A|`` (1 where 0), ``s = (v.U / ma + 1) / 2``, ``t = (v.V / ma + 1) / 2``.
    The quad LOD rule projects a quad's pixels onto its top-left pixel's face with it (SwiftShader
    "project coordinates onto one face for consistent LOD"). The dot products take every
    component (``0 * inf`` is NaN, as a dot product gives)."""
    k = face >> 1
    sg = 1.0 - 2.0 * (face & 1)  # +1 on the positive face of an axis, -1 on the negative one
    ma = abs(x * select(k == 0, sg, 0.0) + y * select(k == 1, sg, 0.0) + z * select(k == 2, sg, 0.0))
    ma = select(ma > 0, ma, 1.0)
    # U: +X (0, 0, -1), -X (0, 0, 1), +Y, -Y, +Z (1, 0, 0), -Z (-1, 0, 0); V: +Y (0, 0, 1),
    # -Y (0, 0, -1), the others (0, -1, 0)
    sc = x * select(k == 0, 0.0, select(face == 5, -1.0, 1.0)) + y * 0.0 + z * select(k == 0, -sg, 0.0)
    tc = x * 0.0 + y * select(k == 1, 0.0, -1.0) + z * select(k == 1, sg, 0.0)
    return (sc / ma + 1.0) * 0.5, (tc / ma + 1.0) * 0.5


def face_direction(face: NDArray[np.integer] | int, s: NDArray[np.floating] | float,
                   t: NDArray[np.floating] | float) -> NDArray[np.float64]:
    """Unnormalised direction of face coordinates: ``axis + sc*U + tc*V`` with ``sc = 2s - 1``."""
    f = np.asarray(face)
    sc = 2.0 * np.asarray(s, dtype=np.float64) - 1.0
    tc = 2.0 * np.asarray(t, dtype=np.float64) - 1.0
    return _AXIS[f] + sc[..., None] * _U[f] + tc[..., None] * _V[f]


def texel_centres(n: int) -> NDArray[np.float64]:
    """(n,) texel-centre face coordinates ``(i + 0.5) / n``."""
    return (np.arange(n, dtype=np.float64) + 0.5) / n


def texel_directions(n: int, normalise: bool = True) -> NDArray[np.float64]:
    """(6, n, n, 3) directions of the texel centres; ``[f, row, col]`` is t index ``row``, s index ``col``."""
    c = texel_centres(n)
    s = np.broadcast_to(c[None, None, :], (6, n, n))
    t = np.broadcast_to(c[None, :, None], (6, n, n))
    f = np.broadcast_to(np.arange(6)[:, None, None], (6, n, n))
    d = face_direction(f, s, t)
    if normalise:
        d = d / np.linalg.norm(d, axis=-1, keepdims=True)
    return d


def _area(x: NDArray[np.float64], y: NDArray[np.float64]) -> NDArray[np.float64]:
    return np.arctan2(x * y, np.sqrt(x * x + y * y + 1.0))


def texel_solid_angles(n: int) -> NDArray[np.float64]:
    """(6, n, n) exact solid angle of every texel, in steradians; they sum to 4 pi.

    Uses the area element ``A(x, y) = atan2(xy, sqrt(x^2 + y^2 + 1))`` over the texel's corners
    (docs/cubemaps.md).
    """
    edges = 2.0 * np.arange(n + 1, dtype=np.float64) / n - 1.0
    x0, x1 = edges[None, :-1], edges[None, 1:]
    y0, y1 = edges[:-1, None], edges[1:, None]
    omega = _area(x0, y0) - _area(x0, y1) - _area(x1, y0) + _area(x1, y1)
    return np.broadcast_to(np.abs(omega), (6, n, n)).copy()
