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
    v = v.reshape(-1, 3)  # work on 1-D planes (in-place ops and masks need real arrays)
    face8, m, ma, sc, ds, tc, dt = face_terms(v[:, 0], v[:, 1], v[:, 2], tie, zero_sign)
    # (Reductions are cheaper than a mask pass: the masks are built only when needed; NaN in ma
    # fails the test, and those rows take the exact dot product below anyway.)
    all_pos = ma.size == 0 or bool(ma.min() > 0)
    with np.errstate(divide="ignore", invalid="ignore"):  # ma = 0 rows are set to 0.5 below
        s = np.divide(sc, ds, out=sc)
        t = np.divide(tc, dt, out=tc)
    s += 1.0
    s *= 0.5
    t += 1.0
    t *= 0.5
    if not all_pos:
        zero = ~(ma > 0)
        s[zero] = 0.5
        t[zero] = 0.5
    face = face8.astype(np.int64)
    if ma.size and not np.isfinite(ma.max()):  # max propagates NaN and inf
        bad = ~np.isfinite(ma)
        vb, fb, mb = v[bad], face[bad], np.abs(m[bad])
        sb = np.einsum("...i,...i->...", vb, _U[fb])
        tb = np.einsum("...i,...i->...", vb, _V[fb])
        safe_b = np.where(mb > 0, mb, 1.0)
        s[bad] = np.where(mb > 0, (sb / safe_b + 1.0) * 0.5, 0.5)
        t[bad] = np.where(mb > 0, (tb / safe_b + 1.0) * 0.5, 0.5)
    return face.reshape(lead), s.reshape(lead), t.reshape(lead)


def face_terms(
    x: NDArray[Any], y: NDArray[Any], z: NDArray[Any], tie: TieRule = DEFAULT_TIE,
    zero_sign: ZeroSign = DEFAULT_ZERO_SIGN,
) -> tuple[NDArray[np.uint8], NDArray[Any], NDArray[Any], NDArray[Any], NDArray[Any], NDArray[Any], NDArray[Any]]:
    """The face choice of :func:`select_face` and the terms of its face coordinates, in the dtype of
    the 1-D planes x, y, z (float64, or integers, which then give the same faces and terms as their
    exact float64 values): face numbers (uint8), the signed major component m, ma = max(|x|, |y|,
    |z|), and sc, ds, tc, dt with ``s = (sc / ds + 1) / 2``, ``t = (tc / dt + 1) / 2``, ``|ds| =
    |dt| = ma`` (:func:`select_face` for rows with ma = 0 or non-finite components)."""
    ax, ay, az = np.abs(x), np.abs(y), np.abs(z)
    if tie == "zyx":
        zmaj = (az >= ax) & (az >= ay)
        ymaj = ~zmaj & (ay >= ax)
        xmaj = ~(zmaj | ymaj)
    elif tie == "xyz":
        xmaj = (ax >= ay) & (ax >= az)
        ymaj = ~xmaj & (ay >= az)
        zmaj = ~(xmaj | ymaj)
    elif tie == "swiftshader":
        xmaj = (ax > ay) & (ax >= az)
        ymaj = (ay > az) & (ay >= ax)
        zmaj = (az > ax) & (az >= ay)
        none = ~(xmaj | ymaj | zmaj)
        xmaj = xmaj | none
        ymaj = ymaj & ~xmaj
        zmaj = zmaj & ~xmaj & ~ymaj
    else:
        raise ValueError(f"unknown cube tie rule {tie!r}; use 'zyx', 'xyz' or 'swiftshader'")

    # The signed major component m (masks are exclusive: z, then y and x where they are major);
    # its sign picks the face of the axis.
    m = z.copy()
    np.copyto(m, y, where=ymaj)
    np.copyto(m, x, where=xmaj)
    neg = np.signbit(m) if zero_sign == "signbit" and m.dtype.kind == "f" else m < 0  # (no -0 in integers)
    # ma = |m|: every tie rule picks a component of largest magnitude, so on rows without inf or
    # NaN this is max(|x|, |y|, |z|); maximum propagates NaN and inf, which flags the rows the
    # exact dot product of select_face redoes (with their own |m|).
    ma = np.maximum(ax, ay)
    np.maximum(ma, az, out=ma)
    # Face numbers 2 * axis + negative, built in uint8 from the boolean masks (cheap byte ops).
    face8 = ymaj.view(np.uint8) * np.uint8(2)
    face8 |= neg.view(np.uint8)
    face8 |= zmaj.view(np.uint8) * np.uint8(4)
    if tie == "swiftshader":
        # SwiftShader's x=y=z case has no major axis and lands on face bits 000 = +X.
        face8[none] = 0
    # sc = v . _U[face] and tc = v . _V[face] have one non-zero term: +-z on the X faces, else +-x;
    # +-z on the Y faces, else +-y. That term alone equals the dot product whenever all three
    # components are finite (the others only add signed zeros, and sc = +-0 both give s = 0.5
    # below); rows with an inf or NaN component (where 0 * inf = NaN matters) are redone by the
    # dot product. The term's sign goes into the divisor instead (IEEE division is exact in its
    # sign: (-a) / b == a / (-b), bit for bit): sc / ma is z / -m on the X faces (+X: -z / m,
    # -X: z / -m), x / ma on the Y faces, x / m on the Z faces (-Z: -x / -m); tc / ma is z / m
    # on the Y faces (-Y: -z / -m) and y / -ma on the others.
    sc = x.copy()
    np.copyto(sc, z, where=xmaj)
    ds = np.negative(m)
    np.copyto(ds, m, where=zmaj)
    np.copyto(ds, ma, where=ymaj)
    if tie == "swiftshader":
        # The no-major-axis case reads face +X's frame (sc = -z, tc = -y) whatever the sign of x.
        np.copyto(ds, -ma, where=none)
    tc = y.copy()
    np.copyto(tc, z, where=ymaj)
    dt = np.negative(ma)
    np.copyto(dt, m, where=ymaj)
    return face8, m, ma, sc, ds, tc, dt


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
