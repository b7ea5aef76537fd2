"""Software texture sampling by D3D9 rules, exact per number model.

:func:`sample` is the one entry point both engines call: the per-pixel reference engine per quad,
the vectorised engine per tile. Every step is elementwise per pixel (the only coupling between
pixels is the documented quad LOD rule), so results are identical bits whatever the batch size.

Pipeline
--------
1. Geometry. 2-D: (u, v) = coords[..., :2]; volume: (u, v, w); cube: ``cubegeom.select_face``
   with the state's tie rule and zero sign gives (face, s, t), and the face is then an independent
   2-D texture clamped at its edges (D3D9 has no seamless cube filtering, docs/cubemaps.md).
2. LOD (:func:`compute_lod`). When ``coords`` has image layout (h, w, 3) with h and w even, each
   2x2 quad of pixels (2i..2i+1, 2j..2j+1) shares one LOD computed from coarse derivatives:
   d/dx = top-right - top-left, d/dy = bottom-left - top-left (as SwiftShader's quad sampler and
   D3D's coarse derivatives). Otherwise (flat batches, odd sizes) the LOD is ``0 + lod_bias``.

   * r200 and float models: ``LOD = log2(max(|du/dx| W, |dv/dx| H, |du/dy| W, |dv/dy| H
     [, |dw/dx| D, |dw/dy| D])) + lod_bias`` in float64 with level-0 sizes.
   * swiftshader: ``SamplerCore::computeLod``: float32 ``L2 = max((du/dx W)^2 + (dv/dx H)^2,
     (du/dy W)^2 + (dv/dy H)^2)``, then its bit-trick ``log2(sqrt(L2)) = (float(bits(L2)) -
     0x3F800000) * 2^-24``, plus bias; cube maps subtract 0.15 ("hack to satisfy WHQL").
   * Cube maps: all four pixels of a quad are projected onto the face the quad's top-left pixel
     selects (sc/|ma|, tc/|ma| in that face's frame), so a face change inside a quad does not make
     the derivative jump (SwiftShader "project coordinates onto one face for consistent LOD").
3. Filter choice: the magnification filter where LOD <= 0 (unclamped), the minification filter
   where LOD > 0. Mip level: ``none`` -> level 0; the LOD is clamped to [max_mip_level, levels-1];
   ``point`` -> floor(LOD + 0.5) (swiftshader: round half even, its ``RoundInt``); ``linear`` ->
   levels floor(LOD) and floor(LOD)+1 (clamped) blended with the fraction.
4. Taps (r200, float): the shared steps of :mod:`ps14.textures.taps` (texel-space ``s = u n - 0.5``,
   point ``floor(u n)``, linear ``i0 = floor(s)``, ``i0 + 1`` and ``frac(s)``, addressed per axis by
   the D3D9 mode; border taps read the border colour).
5. Combine, per ``model.filter_kind``:

   * ``fixed`` (r200), integer formats: with F = ``model.subtexel_bits`` the per-axis weight
     fraction is ``f = floor(frac(s) 2^F)`` and weights ``(2^F - f, f)`` for taps (i0, i1). The exact
     integer ``S = sum(prod(w) v)`` over the 2^d taps (v the raw channel value; signed formats the
     codes of the model's ``snorm`` rule, ``formats.signed_codes``: d3d10 clamps the most negative
     code to -(2^(n-1)-1), d3d9 has codes ``v 2^(n-1)`` or ``v (2^(n-1)-1)`` over D = their
     product); 2-D: ``taps.fixed_form`` of ``taps.fixed_coefficients``) has denominator ``D 2^(dF)``
     with D the channel's 1.0 (255, 31, 63, 127, ...).
     Point: ``S = v``, denominator D. Trilinear: with B = ``getattr(model, "lod_bits", 8)`` the LOD
     fraction is ``g = floor(frac 2^B)`` and ``S = S0 (2^B - g) + S1 g`` (denominator times 2^B).
     One rounding at the end: ``q = floor(S 2^frac_bits / den + 1/2)`` (round half up, exact
     integers). For 8-bit UNORM point sampling this is ``model.expand8(v)`` of the default
     ``texel_expand="round"``. Float formats: filtered in float64 (weights ``1 - frac``, ``frac``),
     blended in float64, then ``model.from_unit_float``.
   * ``float`` (float32, ideal): texel values ``v / D`` (signed: ``formats.unit_values`` by the
     model's ``snorm`` rule) or the float value,
     in the model dtype; weights ``1 - frac`` and ``frac`` in the model dtype; lerp along u, then v,
     then w, in that order; trilinear ``a (1 - g) + b g`` in the model dtype.
   * ``unorm8`` (float models with ``texel_filter="unorm8"``, Mesa llvmpipe's AoS sampler): on 8-bit
     UNORM 2-D and cube maps, per axis ``t = floor(256 (u n) - 128)``, ``i0 = t >> 8`` and 8-bit
     weight ``t & 255`` (:class:`_Unorm8`), the model's integer lerps ``a + floor((w (b - a) + 128) /
     256)`` along u then v, the byte ``/ 255`` in the model dtype; other formats, point taps and mip
     blends as ``float``.
   * ``swiftshader``: docs/models.md as ``SamplerCore.cpp`` computes it: 0.16 unsigned coordinates,
     MulHigh weights of texels widened to 16 bits, sums modulo 2^16, the border colour after
     filtering, then s3.12 by channel class; float formats filter in float32, then ``RoundShort4``.
     The rules are the model's steps (:mod:`ps14.models.swiftshader`, ``kernel_call("tex_*")``),
     which :class:`_Short4` runs.

Fast paths
----------
Where the LOD cannot matter (one usable level, min == mag), 2-D and cube maps under fixed
filtering (integer formats; bilinear: sums that fit 32-bit lanes, e.g. every 8-bit map) and float
filtering (no linear mip filter) take :class:`_FixedFast` / :class:`_FloatFast`: per-block tables
in front of the same shared steps (see the notes above :func:`_slots`; the fixed filter's bilinear
levels use them with a LOD too). Every step after the LOD is elementwise, so :func:`sample` runs
large batches in slices of ``_CHUNK`` pixels, which keeps each numpy pass in the CPU caches.
``tests/test_sampler_fast_paths.py`` checks both against the per-tap route.

References
----------
docs/reference.md (texld); docs/models.md (texel rules); docs/cubemaps.md;
D3D11.3 7.18.8 (texel-space ``u n - 0.5``, point ``floor(u n)``); google/swiftshader
``src/Shader/SamplerCore.cpp``.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ps14.diagnostics import InputError
from ps14.models.base import NumberModel
from ps14.textures import cubegeom, taps
from ps14.textures.formats import TexelFormat, border_codes, code_divisors, signed_codes, unit_values
from ps14.textures.texture import SamplerState, Texture

I64 = np.int64
F64 = np.float64
_LIM = taps.LIM  # texel-space coordinates are limited to this magnitude (NaN -> -_LIM)
#: Default trilinear LOD-fraction bits of fixed models (D3D11_MIP_LOD_FRACTIONAL_BIT_COUNT = 8).
DEFAULT_LOD_BITS = 8
#: Pixels per internal pass of :func:`sample`. Every step after the LOD is elementwise, so a large
#: batch runs in slices of this many pixels: each numpy pass then works on temporaries that stay
#: in the CPU caches (a whole 1024x1024 frame in one pass is about 1.5-2x slower per pixel).
_CHUNK = 8192


# ---------------------------------------------------------------------------------------------
# what a call did, for traces
# ---------------------------------------------------------------------------------------------

@dataclass
class TapSet:
    """The taps one level of one :func:`sample` call read, for the pixels of that call.

    Attributes
    ----------
    level: the mip level (0 = the largest).
    sizes: the level's texel counts per axis (u, v[, w]).
    uvw: the per-axis coordinates of the pixels of this call, (n,) float64 each (cube maps: the
        face coordinates s, t); a pixel is found by its coordinates (taps depend on nothing else).
    faces: (n,) cube face numbers 0-5, or None.
    index: per tap (x fastest: (i0, j0), (i1, j0), (i0, j1), (i1, j1)) the (n,) texel numbers
        within the level (row-major, faces of a cube level consecutive).
    border: per tap an (n,) mask of pixels whose tap reads the border colour, or None.
    weights: per axis the weights of its first and second tap as fractions of 1 (float64, the
        integer weights divided by their scale in fixed filtering); empty for point sampling.
    unit: the weights' resolution: ``1/256`` (8 sub-texel bits), ``1/65536`` (SwiftShader) or
        ``float``.
    """

    level: int
    sizes: tuple[int, ...]
    uvw: list[NDArray[F64]]
    faces: NDArray[I64] | None
    index: list[NDArray[I64]]
    border: list[NDArray[np.bool_] | None]
    weights: list[tuple[NDArray[F64], NDArray[F64]]]
    unit: str


@dataclass
class SampleProbe:
    """A record of what one :func:`sample` call computed: pass ``probe=SampleProbe()``.

    It is filled by the one sampler definition as it runs (the general pipeline: a probed call
    skips the fast paths, which give the same bits), so a trace shows the addresses, texels and
    weights that produced its value; ``ps14.tracing`` reads it for texld rows.

    Attributes
    ----------
    coords: (P, 3) float64 coordinates the call received (flattened).
    faces: (P,) cube face numbers 0-5 (+X, -X, +Y, -Y, +Z, -Z), or None for 2-D and volume maps.
    uvw: per axis the (P,) texture coordinates (cube maps: face coordinates s, t in [0, 1]).
    lod: (P,) the LOD before clamping (0 where it cannot change the result).
    linear: (P,) whether the pixel was filtered bilinearly (magnification filter where LOD <= 0).
    mip: (P, 2) the mip level(s) read (the second equals the first without mip blending) and
        ``mip_weight`` (P,) the weight of the second level.
    taps: one :class:`TapSet` per level and filter group read.
    """

    coords: NDArray[F64] | None = None
    faces: NDArray[I64] | None = None
    uvw: list[NDArray[F64]] = field(default_factory=list)
    lod: NDArray[F64] | None = None
    linear: NDArray[np.bool_] | None = None
    mip: NDArray[I64] | None = None
    mip_weight: NDArray[F64] | None = None
    taps: list[TapSet] = field(default_factory=list)

    def taps_of(self, pixel: int) -> list[tuple[TapSet, int]]:
        """The tap sets that pixel ``pixel`` (its position in the flattened coordinates) read, each
        with the pixel's position within it."""
        found = []
        want = [u[pixel] for u in self.uvw]
        face = None if self.faces is None else int(self.faces[pixel])
        for ts in self.taps:
            hit = np.ones(ts.uvw[0].shape, dtype=bool)
            for a, u in enumerate(want):
                hit &= ts.uvw[a] == u
            if face is not None and ts.faces is not None:
                hit &= ts.faces == face
            where = np.flatnonzero(hit)
            if where.size and (self.mip is None or ts.level in set(int(m) for m in self.mip[pixel])):
                found.append((ts, int(where[0])))
        return found


# ---------------------------------------------------------------------------------------------
# public entry point
# ---------------------------------------------------------------------------------------------

def sample(texture: Texture, coords: NDArray[np.floating], model: NumberModel,
           state: SamplerState | None = None, out: NDArray[Any] | None = None,
           probe: SampleProbe | None = None) -> NDArray[Any]:
    """Sample a texture at texture coordinates, in a number model's register representation.

    Parameters
    ----------
    texture: the texture.
    coords: (..., 3) float coordinates (2-D textures use x, y and ignore z; (..., 2) is accepted for
        them); image layout (h, w, 3) with even h and w turns on the quad LOD rule, see the module
        docstring.
    model: the number model; ``model.filter_kind`` selects the filtering arithmetic.
    state: the sampler state; default ``texture.sampler``.
    out: optional (P, 4) array for the P pixels of ``coords`` in order (any layout, e.g. the
        transpose of component planes; a dtype that holds every value, see :func:`value_range`):
        the result is written there and ``out`` returned.
    probe: a :class:`SampleProbe` to fill with the faces, coordinates, LODs, texel addresses and
        weights of this call (for traces; the result is the same bits).

    Returns
    -------
    (..., 4) RGBA: int64 ``q`` (value ``q / 2**frac_bits``) for fixed models, the model dtype
    (float32 / float64) for float models.
    """
    st = texture.sampler if state is None else state
    c = np.asarray(coords, dtype=F64)
    dims = 2 if texture.kind == "2d" else 3
    if c.ndim < 1 or c.shape[-1] < dims or c.shape[-1] > 3:
        raise InputError(f"texture coordinates must have shape (..., 3), got {c.shape}")
    lead = c.shape[:-1]
    flat = c.reshape(-1, c.shape[-1])
    kind = model.filter_kind
    _pipeline_class(model)  # an unknown filter kind is an error before anything else
    if flat.shape[0] == 0:
        if out is not None:
            return out
        return np.zeros((*lead, 4), dtype=I64 if kind in ("fixed", "swiftshader") else np.dtype(model.dtype))
    given = out

    # The LOD only matters when it can change the level or the filter.
    fast: _FixedFast | _FloatFast | None = None
    if not uses_lod(texture, st):
        lod: NDArray[F64] | float = 0.0
        fast = _fast_plan(texture, model, st) if kind in ("fixed", "float") and probe is None else None
    else:
        lod = compute_lod(texture, c, st, swiftshader=(kind == "swiftshader"))
    pipe = None if fast is not None else _pipeline(texture, model, st)
    if probe is not None:
        assert pipe is not None
        probe.coords = np.array(flat, dtype=F64)
        probe.lod = np.broadcast_to(np.asarray(lod, dtype=F64), flat.shape[:1]).copy()
        try:
            pipe.probe = probe
            return _sample_probed(pipe, texture, st, flat, lod, dims, probe).reshape(*lead, 4)
        finally:
            pipe.probe = None
    # Every step from here on is elementwise per pixel, so large batches run in slices (see _CHUNK).
    p = flat.shape[0]
    if given is not None and given.shape != (p, 4):
        raise InputError(f"sample: out must have shape {(p, 4)}, got {given.shape}")
    for a in range(0, p, _CHUNK):
        part = flat[a:a + _CHUNK] if p > _CHUNK else flat
        uvw, faces = _face_coords(texture, st, part, dims)
        dest = None if out is None else out[a:a + _CHUNK]
        if fast is not None:
            r = fast.run(uvw, faces, dest)
        else:
            assert pipe is not None
            part_lod = lod if np.isscalar(lod) or p <= _CHUNK else lod[a:a + _CHUNK]  # type: ignore[index]
            r = _run(pipe, texture, st, uvw, faces, part_lod)
        if p <= _CHUNK and given is None:
            return r.reshape(*lead, 4)
        if out is None:
            out = np.empty((p, 4), dtype=r.dtype)
            out[: r.shape[0]] = r
        elif r is not dest:
            out[a:a + _CHUNK] = r
    assert out is not None
    return out if given is not None else out.reshape(*lead, 4)


def _face_coords(texture: Texture, st: SamplerState, coords: NDArray[F64],
                 dims: int) -> tuple[list[NDArray[F64]], NDArray[I64] | None]:
    """The per-axis coordinates a read addresses, and for a cube its faces: (n, 3) direction
    vectors go through :func:`ps14.textures.cubegeom.select_face` (face, s, t); 2-D and volume
    coordinates are the first ``dims`` columns as given."""
    if texture.kind == "cube":
        face, s, t = cubegeom.select_face(coords[:, :3], st.cube_tie, st.cube_zero_sign)
        return [s, t], face
    return [coords[:, i] for i in range(dims)], None


def _sample_probed(pipe: _Pipeline, texture: Texture, st: SamplerState, flat: NDArray[F64],
                   lod: NDArray[F64] | float, dims: int, probe: SampleProbe) -> NDArray[Any]:
    """:func:`sample`'s general path in one pass, with ``probe`` recording what it reads."""
    uvw, faces = _face_coords(texture, st, flat, dims)
    probe.faces = faces
    probe.uvw = [np.array(u) for u in uvw]
    return _run(pipe, texture, st, uvw, faces, lod)


def sample_many(items: list[tuple[Texture, SamplerState | None, NDArray[Any]]], coords: NDArray[np.floating],
                model: NumberModel) -> None:
    """``sample(texture, coords, model, state, out=out)`` for each item, with flat (P, 3) ``coords``:
    2-D maps on the fixed fast path whose taps depend on the same numbers (size, address modes,
    sub-texel bits, :meth:`_FixedFast.share_key`) share one computation of their block numbers and
    weights, the same integers each would compute."""
    c = np.asarray(coords, dtype=F64)
    groups: dict[Any, list[tuple[_FixedFast, NDArray[Any]]]] = {}
    for tex, state, out in items:
        st = tex.sampler if state is None else state
        fast = None
        if tex.kind == "2d" and model.filter_kind == "fixed" and not uses_lod(tex, st) and c.ndim == 2:
            plan = _fast_plan(tex, model, st)
            fast = plan if isinstance(plan, _FixedFast) else None
        key = None if fast is None else fast.share_key()
        if key is None or fast is None or out.shape != (c.shape[0], 4):
            sample(tex, c, model, st, out=out)
        else:
            groups.setdefault(key, []).append((fast, out))
    p = c.shape[0]
    for members in groups.values():
        for a in range(0, p, _CHUNK):
            part = c[a:a + _CHUNK]
            b, fu, fv = members[0][0].blocks.address([part[:, 0], part[:, 1]])  # type: ignore[union-attr]
            for fast, out in members:
                dest = out[a:a + _CHUNK]
                assert fast.blocks is not None
                r = fast.blocks.lookup(b, fu, fv).final(dest)
                if r is not dest:
                    dest[...] = r


def sample_registers(texture: Texture, q: list[NDArray[np.integer]], scale: int, model: NumberModel,
                     state: SamplerState | None = None, out: NDArray[Any] | None = None) -> NDArray[Any] | None:
    """:func:`sample` at the coordinates ``(x, y, z) = q / scale`` of three integer planes (P,)
    (fixed-point registers read as a dependent coordinate), with exact integer cube addressing; or
    None where that does not apply (the caller then samples ``q / scale`` itself). ``out``: as for
    :func:`sample` (returned when given, else a fresh (P, 4) int64 array).

    It applies to cube maps on the fixed fast path with bilinear taps and no LOD, power-of-two faces
    of n texels and a power-of-two ``scale``. Every value is then the one :func:`sample` gives. The
    face choice and its terms are :func:`cubegeom.face_terms` on the integers (the same comparisons
    as on their exact float64 values q / scale). Per axis the float path computes ``V = fl(fl(fl(r)
    + 1) / 2 * N - 2^(F-1))`` with ``r = num / ma`` (the scale cancels: both are exact), N = n 2^F a
    power of two (so the scalings are exact), then ``T = floor(V)``. With ``|num| <= ma``, ``|fl(r)
    - r| <= 2^-53`` and the sum's and the last difference's roundings bound ``|V - X| < N 2^-51``
    for the exact ``X = N a / (2 ma) - 2^(F-1)``, ``a = num + ma`` (an integer in [0, 2 ma], num the
    signed term sc or tc). X is an integer or at least ``1 / (2 ma)`` from one, more than the error
    while ``2 N ma < 2^50`` (checked), so ``floor(V) = floor(X)``; and where X is an integer, r is a
    dyadic rational, every float step is exact and V = X. ``floor(X) + 2^(F-1) = floor(N a / (2
    ma))`` is computed as the float64 quotient of the exact integers ``N a`` and ``2 ma`` (< 2^53),
    truncated: its rounding error, below ``N 2^-53``, is again smaller than the distance ``1 / (2
    ma)`` of a non-integer quotient from the integers. The zero vector (ma = 0) has s = t = 1/2 in
    :func:`cubegeom.select_face`: here ma is taken as 1 there (its numerators are 0, so a / (2 ma) =
    1/2).
    """
    st = texture.sampler if state is None else state
    if (texture.kind != "cube" or model.filter_kind != "fixed" or uses_lod(texture, st) or len(q) != 3
            or scale <= 0 or scale & (scale - 1)):
        return None
    fast = _fast_plan(texture, model, st)
    if not isinstance(fast, _FixedFast) or fast.blocks is None:
        return None
    lo = fast.blocks.lo
    n, F = fast.n[0], fast.F
    if n & (n - 1) or fast.n[1] != n:
        return None
    big_n = n << F
    planes = [np.asarray(a) for a in q]
    p = planes[0].shape[0]
    # Signed integers of 32 or 64 bits (the sums below take sign changes and 2 ma, see the check).
    if p == 0 or any(a.dtype.kind != "i" or a.dtype.itemsize < 4 or a.shape != (p,) for a in planes):
        return None
    if out is not None and out.shape != (p, 4):
        raise InputError(f"sample_registers: out must have shape {(p, 4)}, got {out.shape}")
    chunks = []
    for a in range(0, p, _CHUNK):
        x, y, z = (pl[a:a + _CHUNK] for pl in planes)
        # (zero sign rule 0: integers have no -0, so m < 0 is the sign under either rule)
        faces, sc, tc, ma = cubegeom.face_terms(x, y, z, cubegeom.tie_code(st.cube_tie), 0)
        # (A negative ma: abs overflowed. ma < 2^30 keeps a <= 2 ma within int32 planes.)
        top = int(ma.max())
        if int(ma.min()) < 0 or top >= 1 << 30 or 2 * big_n * top >= 1 << 50:
            return None
        ma1 = np.maximum(ma, 1)
        den = np.multiply(ma1, 2.0, dtype=F64)
        slots: list[tuple[NDArray[I64], NDArray[I64]]] = []
        for num in (sc, tc):
            a_int = num + ma1
            t = np.multiply(a_int, float(big_n), dtype=F64)
            t /= den
            ti = t.astype(I64)  # >= 0: truncation is the floor
            ti -= 1 << (F - 1)
            slot = taps.pair_slot(ti >> F, n, taps.MODE_CODES["clamp"])
            slot -= lo[len(slots)]
            slots.append((slot, ti & ((1 << F) - 1)))
        chunks.append((a, np.asarray(faces, dtype=I64), slots))
    if out is None:
        out = np.empty((p, 4), dtype=I64)
    for a, faces, slots in chunks:
        dest = out[a:a + _CHUNK]
        r = fast.run([], faces, dest, slots=slots)
        if r is not dest:
            dest[...] = r
    return out


def uses_lod(texture: Texture, state: SamplerState | None = None) -> bool:
    """Whether :func:`sample` computes a LOD (so that the quad layout of ``coords`` matters): not
    when there is one usable level and the min and mag filters are the same."""
    st = texture.sampler if state is None else state
    return not ((st.mip_filter == "none" or len(texture.levels) == 1) and st.min_filter == st.mag_filter)


def value_range(texture: Texture, model: NumberModel, state: SamplerState | None = None) -> tuple[int, int] | None:
    """Bounds of every value :func:`sample` returns under fixed filtering (``model.filter_kind``
    "fixed") of an integer format: [0, 1.0] as q (unsigned) or [-1.0, 1.0] (signed), else None.

    Each result is ``round_ratio`` of a weighted sum ``S`` (point: the texel) whose weights are
    non-negative and sum to the denominator's power of two, of texels and a border colour in
    [0, D] or [-D, D] (SNORM clamped): ``S / (D 2^k)`` is in [0, 1] or [-1, 1], and rounding
    ``2^frac_bits`` times it half up stays within [0, 2^frac_bits] or [-2^frac_bits, 2^frac_bits].
    A mip blend is a weighted mean of two such sums.
    """
    if model.filter_kind != "fixed" or texture.info.is_float:
        return None
    one = 1 << int(getattr(model, "frac_bits", 12))
    return (-one if texture.info.signed else 0), one


# ---------------------------------------------------------------------------------------------
# LOD
# ---------------------------------------------------------------------------------------------

def is_quad_layout(coords: NDArray[Any]) -> bool:
    """True when ``coords`` is an image (h, w, 3) with even h, w > 0: the quad LOD rule applies."""
    return coords.ndim == 3 and coords.shape[0] > 0 and coords.shape[1] > 0 and \
        coords.shape[0] % 2 == 0 and coords.shape[1] % 2 == 0


def compute_lod(texture: Texture, coords: NDArray[F64], state: SamplerState,
                swiftshader: bool = False) -> NDArray[F64] | float:
    """The LOD of every pixel (flattened), or a scalar for flat batches (``lod_bias``).

    See the module docstring for the formulas: the r200 and float models' LOD is the shared step
    :func:`ps14.textures.taps.quad_lod` (a cube's quads projected by
    :func:`ps14.textures.cubegeom.face_project`), which the fused compiled kernel runs too.
    Returns float64 LODs, biased, not yet clamped. Non-finite results (NaN coordinates) read as
    0 + bias; a zero derivative gives -inf (mag).
    """
    if not is_quad_layout(coords):
        return float(state.lod_bias)
    h, w = coords.shape[:2]
    tl = coords[0::2, 0::2]
    tr = coords[0::2, 1::2]
    bl = coords[1::2, 0::2]
    n0 = texture.levels[0].shape
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        if texture.kind == "cube":
            face = cubegeom.face_terms(tl[..., 0], tl[..., 1], tl[..., 2], cubegeom.tie_code(state.cube_tie),
                                       cubegeom.zero_code(state.cube_zero_sign))[0]
            tl, tr, bl = (np.stack(cubegeom.face_project(face, p[..., 0], p[..., 1], p[..., 2]), axis=-1)
                          for p in (tl, tr, bl))
            sizes = [n0[2], n0[1]]
        elif texture.kind == "volume":
            sizes = [n0[2], n0[1], n0[0]]
        else:
            sizes = [n0[1], n0[0]]
        d = len(sizes)
        if swiftshader:
            scale = np.array(sizes, dtype=F64)
            ddx = (tr[..., :d] - tl[..., :d]) * scale
            ddy = (bl[..., :d] - tl[..., :d]) * scale
            f32 = np.float32
            ddx32, ddy32 = ddx.astype(f32), ddy.astype(f32)
            l2 = np.maximum(np.sum(ddx32 * ddx32, axis=-1, dtype=f32),
                            np.sum(ddy32 * ddy32, axis=-1, dtype=f32))
            bits = np.ascontiguousarray(l2.astype(f32)).view(np.int32)
            lod32 = (bits.astype(f32) - f32(0x3F800000)) * f32(2.0 ** -24)
            lod32 = lod32 + f32(state.lod_bias)
            if texture.kind == "cube":
                lod32 = lod32 + f32(-0.15)
            lod = np.where(np.isnan(lod32), state.lod_bias, lod32.astype(F64))
        else:
            def axes(p: NDArray[F64]) -> list[Any]:
                return [p[..., a] for a in range(d)] + [0.0] * (3 - d)

            args = [*axes(tl), *axes(tr), *axes(bl), *[float(n) for n in sizes], *[0.0] * (3 - d),
                    float(state.lod_bias)]
            lod = np.asarray(taps.quad_lod(*args), dtype=F64)
    full = np.broadcast_to(lod[:, None, :, None], (h // 2, 2, w // 2, 2))
    return full.reshape(-1)


# ---------------------------------------------------------------------------------------------
# addressing (shared by the r200 and float pipelines)
# ---------------------------------------------------------------------------------------------

def address(i: NDArray[I64], n: int, mode: str) -> tuple[NDArray[I64], NDArray[np.bool_] | None]:
    """Tap indices -> in-range indices per D3D9 address mode, and the border mask (or None):
    :func:`ps14.textures.taps.address` (the one definition) of the mode's name."""
    code = taps.MODE_CODES.get(mode)
    if code is None:
        raise InputError(f"unknown address mode {mode!r}")
    idx, outside = taps.address(i, n, code)
    return idx, (outside if code == taps.BORDER else None)


class _Axis:
    """Taps along one axis of one level: indices (1 or 2 taps), border masks, fraction
    (:mod:`ps14.textures.taps`).

    With ``sub_bits`` F (fixed-point filtering) the fraction is delivered as the integer weight
    ``wfrac = floor(frac(s) 2^F)`` instead of ``frac`` (:func:`ps14.textures.taps.fixed_taps`).
    """

    __slots__ = ("idx", "border", "frac", "wfrac")

    def __init__(self, x: NDArray[F64], n: int, mode: str, linear: bool, sub_bits: int | None = None):
        self.frac: NDArray[F64] | None = None
        self.wfrac: NDArray[I64] | None = None
        code = taps.MODE_CODES[mode]
        if linear:
            if sub_bits is not None:
                i0, b0, i1, b1, self.wfrac = taps.fixed_taps(x, n, code, sub_bits)
            else:
                i0, b0, i1, b1, self.frac = taps.float_taps(x, n, code)
            self.idx = [i0, i1]
            self.border = [b0, b1] if code == taps.BORDER else [None, None]
        else:
            i, b = taps.point_tap(x, n, code)
            self.idx = [i]
            self.border = [b if code == taps.BORDER else None]


# ---------------------------------------------------------------------------------------------
# plan: which level(s) and filter each pixel uses
# ---------------------------------------------------------------------------------------------

def _run(pipe: _Pipeline, tex: Texture, st: SamplerState, uvw: list[NDArray[F64]],
         faces: NDArray[I64] | None, lod: NDArray[F64] | float) -> NDArray[Any]:
    n_levels = len(tex.levels)
    lo, hi = min(st.max_mip_level, n_levels - 1), n_levels - 1
    p = uvw[0].shape[0]
    min_lin, mag_lin = st.min_filter == "linear", st.mag_filter == "linear"
    scalar = np.isscalar(lod)
    lod_arr = np.asarray(lod, dtype=F64)
    # Filter choice from the unclamped LOD: mag where LOD <= 0.
    # (the shared steps of ps14.textures.taps, which the fused compiled kernel runs too)
    linear = np.where(taps.minified(lod_arr), min_lin, mag_lin)
    clamped = taps.clamp_lod(lod_arr, lo, hi)
    if st.mip_filter == "none":
        l0 = np.zeros_like(clamped, dtype=I64)
        l1, g = None, None
    elif st.mip_filter == "point":
        l0 = np.asarray(taps.mip_nearest(clamped, int(pipe.round_even_mip)), dtype=I64)
        l1, g = None, None
    else:
        l0, l1, g = taps.mip_pair(clamped, hi)
    probe: SampleProbe | None = pipe.probe
    if probe is not None:
        first = np.broadcast_to(l0, (p,))
        probe.linear = np.broadcast_to(linear, (p,)).copy()
        probe.mip = np.stack([first, np.broadcast_to(first if l1 is None else l1, (p,))], axis=-1).astype(I64)
        probe.mip_weight = np.broadcast_to(np.zeros(()) if g is None else g, (p,)).astype(F64)
    if scalar:
        # One plan for the whole batch: no subsetting.
        lin = bool(linear)
        raw = _levels(pipe, tex, uvw, faces, int(l0), None if l1 is None else int(l1),
                      None if g is None else float(g), lin)
        return pipe.finish(raw, lin, uvw)
    out = np.empty((p, 4), dtype=pipe.out_dtype)
    for lin in (False, True):
        sel = np.flatnonzero(linear == lin)
        if sel.size == 0:
            continue
        whole = sel.size == p
        su = uvw if whole else [x[sel] for x in uvw]
        sf = faces if (whole or faces is None) else faces[sel]
        s0 = l0 if whole else l0[sel]
        s1 = None if l1 is None else (l1 if whole else l1[sel])
        sg = None if g is None else (g if whole else g[sel])
        r = pipe.finish(_levels(pipe, tex, su, sf, s0, s1, sg, lin), lin, su)
        if whole:
            return r
        out[sel] = r
    return out


def _levels(pipe: _Pipeline, tex: Texture, uvw: list[NDArray[F64]], faces: NDArray[I64] | None,
            l0: NDArray[I64] | int, l1: NDArray[I64] | int | None, g: NDArray[F64] | float | None,
            linear: bool) -> Any:
    """Sample the level(s) of every pixel and blend two levels for mip-linear pixels."""
    a = _at_levels(pipe, tex, uvw, faces, l0, linear)
    if l1 is None or g is None:
        return a
    b = _at_levels(pipe, tex, uvw, faces, l1, linear)
    return pipe.blend(a, b, np.asarray(g, dtype=F64), linear)


def _at_levels(pipe: _Pipeline, tex: Texture, uvw: list[NDArray[F64]], faces: NDArray[I64] | None,
               lvl: NDArray[I64] | int, linear: bool) -> Any:
    """The unfinished filter result at a per-pixel level (grouped by level, elementwise inside)."""
    if np.isscalar(lvl) or np.ndim(lvl) == 0:
        return pipe.level(int(lvl), uvw, faces, linear)
    lv = np.asarray(lvl)
    first = int(lv[0])
    if np.all(lv == first):
        return pipe.level(first, uvw, faces, linear)
    out: Any = None
    finished = False
    for level in np.unique(lv):
        sel = np.flatnonzero(lv == level)
        r = pipe.level(int(level), [x[sel] for x in uvw], None if faces is None else faces[sel], linear)
        if isinstance(r, _Deferred):
            # Groups are assembled as arrays: finished values unless a mip blend follows.
            finished = pipe.st.mip_filter != "linear"
            r = r.final() if finished else r.dense()
        if out is None:
            out = np.empty((lv.shape[0], *r.shape[1:]), dtype=r.dtype)
        out[sel] = r
    return _Final(out) if finished else out


# ---------------------------------------------------------------------------------------------
# pipelines
# ---------------------------------------------------------------------------------------------

class _Pipeline:
    """The per-model arithmetic: the raw result of one level, the mip blend, the conversion."""

    out_dtype: np.dtype[Any]
    round_even_mip = False
    #: Set by :func:`sample` for the duration of a probed call (pipelines are cached per texture).
    probe: SampleProbe | None = None

    def __init__(self, tex: Texture, model: NumberModel, st: SamplerState):
        self.tex, self.model, self.st = tex, model, st
        self.fmt: TexelFormat = tex.info
        self.dims = 2 if tex.kind in ("2d", "cube") else 3
        self.modes: list[str]
        if tex.kind == "cube":
            self.modes = ["clamp", "clamp"]
        else:
            self.modes = [str(m) for m in (st.address_u, st.address_v, st.address_w)][: self.dims]

    def level(self, lvl: int, uvw: list[NDArray[F64]], faces: NDArray[I64] | None, linear: bool) -> Any:
        raise NotImplementedError

    def blend(self, a: Any, b: Any, g: NDArray[F64], linear: bool) -> Any:
        raise NotImplementedError

    def finish(self, r: Any, linear: bool, uvw: list[NDArray[F64]]) -> NDArray[Any]:
        """The blended raw result -> register values (``uvw``: the pixels' coordinates)."""
        raise NotImplementedError

    # helpers ---------------------------------------------------------------------------------
    def sizes(self, lvl: int) -> list[int]:
        """(n_u, n_v[, n_w]) of a level."""
        shp = self.tex.levels[lvl].shape
        if self.tex.kind == "volume":
            return [shp[2], shp[1], shp[0]]
        return [shp[-2], shp[-3]]

    def flat_index(self, lvl: int, idx: list[NDArray[I64]], faces: NDArray[I64] | None) -> NDArray[I64]:
        """Row-major texel index into the level array (faces of a cube level are consecutive)."""
        n = self.sizes(lvl)
        flat = idx[1] * n[0] + idx[0]
        if self.dims == 3:
            flat = flat + idx[2] * (n[0] * n[1])
        if faces is not None:
            flat = flat + faces * (n[0] * n[1])
        return flat

    def cached(self, key: str, lvl: int, make: Any) -> NDArray[Any]:
        """A sampler-ready copy of a level, flattened to (texels, 4), cached on the texture."""
        k = (key, lvl)
        arr = self.tex._cache.get(k)
        if arr is None:
            arr = np.ascontiguousarray(make(self.tex.levels[lvl].reshape(-1, 4)))
            self.tex._cache[k] = arr
        return arr

    def taps(self, lvl: int, uvw: list[NDArray[F64]], faces: NDArray[I64] | None, linear: bool,
             sub_bits: int | None = None,
             ) -> tuple[list[NDArray[I64]], list[NDArray[np.bool_] | None], list[Any]]:
        """Flat indices and border masks of the 2^d (linear) or 1 (point) taps, x fastest, and the
        per-axis fractions (with ``sub_bits``: the integer weights, see :class:`_Axis`)."""
        n = self.sizes(lvl)
        axes = [_Axis(uvw[a], n[a], self.modes[a], linear, sub_bits) for a in range(self.dims)]
        ntap = 2 if linear else 1
        # Row-major flat index, built axis by axis from the outermost so that the partial sums
        # (row offsets, plus the face offset of cube maps) are shared by the taps that use them.
        strides = [1, n[0], n[0] * n[1]]
        base: list[tuple[tuple[int, ...], NDArray[I64] | None]] = [((), None)]
        if faces is not None:
            base = [((), faces * (n[0] * n[1]))]
        for a in reversed(range(self.dims)):
            nxt: list[tuple[tuple[int, ...], NDArray[I64] | None]] = []
            for combo, off in base:
                for k in range(ntap):
                    term = axes[a].idx[k] if strides[a] == 1 else axes[a].idx[k] * strides[a]
                    nxt.append(((k, *combo), term if off is None else off + term))
            base = nxt
        # x fastest: sort the combos (i, j[, k]) by (k, j, i).
        base.sort(key=lambda item: item[0][::-1])
        idxs: list[NDArray[I64]] = []
        borders: list[NDArray[np.bool_] | None] = []
        for combo, flat in base:
            assert flat is not None
            idxs.append(flat)
            mask: NDArray[np.bool_] | None = None
            for a in range(self.dims):
                m = axes[a].border[combo[a]]
                if m is not None:
                    mask = m if mask is None else (mask | m)
            borders.append(mask)
        fracs = [ax.frac if ax.wfrac is None else ax.wfrac for ax in axes if ax.frac is not None or
                 ax.wfrac is not None]
        if self.probe is not None:
            scale = 1.0 if sub_bits is None else float(1 << sub_bits)
            pairs = [(1.0 - np.asarray(f, dtype=F64) / scale, np.asarray(f, dtype=F64) / scale) for f in fracs]
            self.probe.taps.append(TapSet(lvl, tuple(n), [np.array(u) for u in uvw], faces, idxs, borders, pairs,
                                          "float" if sub_bits is None else f"1/{1 << sub_bits}"))
        return idxs, borders, fracs


#: One dtype per whole (4-channel) texel row of 4, 8 or 16 bytes: ``take`` then moves rows, not elements.
_ROW_VIEWS: dict[int, Any] = {4: np.uint32, 8: np.uint64, 16: np.complex128}


def gather(table: NDArray[Any], idx: NDArray[I64]) -> NDArray[Any]:
    """Rows ``table[idx]`` of a contiguous (texels, 4) table, fast for 4-, 8- and 16-byte rows.

    Fancy indexing of (M, 4) arrays copies element by element; viewing each row as one uint32,
    uint64 or complex128 lets ``take`` move whole rows (10x faster for RGBA8); other rows (32-byte
    float64 / int64 RGBA) are moved by ``take`` along axis 0.
    """
    view = _ROW_VIEWS.get(table.dtype.itemsize * 4)
    if view is None:
        return table.take(idx, axis=0)  # whole-row copies (fancy indexing goes element by element)
    rows: NDArray[Any] = table.view(view).reshape(-1)
    return rows.take(idx).view(table.dtype).reshape(-1, 4)


def _take_rows(table: NDArray[Any], idx: NDArray[I64], out: NDArray[Any]) -> None:
    """``out[:] = table[idx]`` for a contiguous (M, 4) table, moving whole rows (see :func:`gather`)."""
    view = _ROW_VIEWS.get(table.itemsize * 4)
    # mode="clip" (a no-op: every index is in range) lets take write to ``out`` unbuffered.
    if view is None:
        np.take(table, idx, axis=0, out=out, mode="clip")
    else:
        np.take(table.view(view).reshape(-1), idx, out=out.view(view).reshape(-1), mode="clip")


def _lerp_taps(vals: list[NDArray[Any]], fracs: list[NDArray[F64]], dtype: np.dtype[Any],
               owned: bool = False) -> NDArray[Any]:
    """The float filter: the 2^d taps (x fastest, (P, 4) each) reduced pairwise by
    :func:`ps14.textures.taps.lerp` along u, then v, then w, with weights ``1 - f`` and ``f`` in
    ``dtype``, expanded to contiguous (P, 4) rows (a (P, 1) broadcast is an inner loop of length 4).
    ``owned``: the taps are the caller's scratch buffers in ``dtype``, which the lerps overwrite
    (``taps.lerp``'s ``out``) instead of making fresh arrays."""
    p = vals[0].shape[0]
    for f in fracs:
        w1 = np.repeat(f.astype(dtype, copy=False), 4).reshape(p, 4)
        w0 = np.subtract(dtype.type(1), w1)  # 1 - f, elementwise: the same values as before the repeat
        vals = [taps.lerp(vals[2 * i], vals[2 * i + 1], w0, w1, vals[2 * i] if owned else None)
                for i in range(len(vals) // 2)]
    return vals[0]


class _Fixed(_Pipeline):
    """r200: exact integer weighted sums, one rounding (float formats: float64, from_unit_float)."""

    def __init__(self, tex: Texture, model: NumberModel, st: SamplerState):
        super().__init__(tex, model, st)
        self.out_dtype = np.dtype(I64)
        self.frac_bits = int(getattr(model, "frac_bits", 12))
        self.F = int(getattr(model, "subtexel_bits", 8))
        self.B = int(getattr(model, "lod_bits", DEFAULT_LOD_BITS))
        self.snorm = model.snorm
        self.D = np.array(code_divisors(self.fmt, self.snorm), dtype=I64)
        self.border: NDArray[Any] = (np.array(st.border_color, dtype=F64) if self.fmt.is_float
                                     else border_codes(self.fmt, st.border_color, self.snorm))

    def _texels(self, lvl: int) -> NDArray[Any]:
        """Sampler-ready raw texels: 8-bit formats stay 8-bit (fast row gathers), wider ones int32;
        signed formats the codes of the model's ``snorm`` rule over ``D`` (:func:`signed_codes`:
        ``d3d10`` the most negative code clamped to -(2^(n-1)-1) (= -1.0) in the storage dtype)."""
        fmt = self.fmt
        if fmt.is_float:
            return self.cached("f64", lvl, lambda a: a.astype(F64))
        if fmt.signed:
            return self.cached(f"raw-{self.snorm}", lvl, lambda a: signed_codes(fmt, a, self.snorm))
        if fmt.dtype.itemsize == 1:
            return self.tex.levels[lvl].reshape(-1, 4)
        return self.cached("i32", lvl, lambda a: a.astype(np.int32))

    def _point_lut(self) -> NDArray[I64] | None:
        """q of every 8-bit UNORM code when all channels share the divisor 255 (else None)."""
        if self.fmt.kind != "unorm" or self.fmt.dtype.itemsize != 1 or not np.all(self.D == self.D[0]):
            return None
        key = ("lut", self.frac_bits, int(self.D[0]))
        lut = self.tex._cache.get(key)
        if lut is None:
            lut = round_ratio(np.arange(256, dtype=I64), self.D[:1], 0, self.frac_bits)
            self.tex._cache[key] = lut
        return lut

    def _point_table(self, lvl: int) -> NDArray[I64]:
        """The finished q of every texel of a level, plus the border colour as the last row: point
        sampling without a mip blend is then one row gather (q depends on the texel alone)."""
        key = ("qtab", self.frac_bits, lvl, self.snorm, tuple(int(b) for b in self.border))
        tab = self.tex._cache.get(key)
        if tab is None:
            raw = np.concatenate([self._texels(lvl).astype(I64), self.border[None, :]])
            tab = np.ascontiguousarray(round_ratio(raw, self.D, 0, self.frac_bits))
            self.tex._cache[key] = tab
        return tab

    def _blocks(self, lvl: int, folded: bool = False) -> _FixedBlocks | None:
        """The per-block tables of a level (:class:`_FixedBlocks`), where they apply."""
        key = ("fixedblocks", lvl, folded, self.F, self.frac_bits, tuple(self.modes),
               tuple(int(b) for b in self.border))
        blocks: _FixedBlocks = memo(self.tex, key, lambda: _FixedBlocks(self, lvl, folded))
        return blocks if blocks.ok else None

    def level(self, lvl: int, uvw: list[NDArray[F64]], faces: NDArray[I64] | None, linear: bool) -> Any:
        if self.fmt.is_float:
            return self._level_float(lvl, uvw, faces, linear)
        if not linear:
            idxs, borders, _ = self.taps(lvl, uvw, faces, False)
            if self.st.mip_filter != "linear":
                tab = self._point_table(lvl)
                idx = idxs[0] if borders[0] is None else np.where(borders[0], len(tab) - 1, idxs[0])
                return _Final(tab.take(idx, axis=0))
            return self._tap(self._texels(lvl), idxs[0], borders[0])
        blocks = self._blocks(lvl) if self.dims == 2 and self.probe is None else None
        if blocks is not None:
            return blocks.sums(uvw, faces)
        idxs, borders, fracs = self.taps(lvl, uvw, faces, True, sub_bits=self.F)
        # S = sum over taps of (product of axis weights) * v, exact. int32 when it fits (|S| <= D 2^(dF);
        # intermediates of the 2-D form may wrap, the ring arithmetic still ends at S).
        texels = self._texels(lvl)
        wide = int(np.max(self.D)) << (self.dims * self.F) >= 2 ** 31
        it = I64 if wide else np.int32
        vals: list[NDArray[Any]] = [self._tap(texels, idx, bmask).astype(it)
                                    for idx, bmask in zip(idxs, borders, strict=True)]
        if self.dims == 2:  # the shared steps the fused kernel runs too
            fu, fv = (f.astype(it)[:, None] for f in fracs)
            v00, v10, v01, v11 = vals
            return taps.fixed_form(*taps.fixed_coefficients(v00, v10, v01, v11, self.F), fu, fv)
        one = 1 << self.F
        axis_w = [(one - f.astype(it), f.astype(it)) for f in fracs]
        acc: NDArray[Any] | None = None
        for t, v in enumerate(vals):
            w: NDArray[Any] | None = None
            for a in range(self.dims):
                wa = axis_w[a][(t >> a) & 1]
                w = wa if w is None else w * wa
            assert w is not None
            v *= w[:, None]
            acc = v if acc is None else acc + v
        return acc

    def _level_float(self, lvl: int, uvw: list[NDArray[F64]], faces: NDArray[I64] | None, linear: bool) -> Any:
        """Float formats: float64 taps and weights ``1 - frac``, ``frac``."""
        texels = self._texels(lvl)
        idxs, borders, fracs = self.taps(lvl, uvw, faces, linear)
        vals = [self._tap(texels, i, b) for i, b in zip(idxs, borders, strict=True)]
        return vals[0] if not linear else _lerp_taps(vals, fracs, np.dtype(F64))

    def _tap(self, texels: NDArray[Any], idx: NDArray[I64], bmask: NDArray[np.bool_] | None) -> NDArray[Any]:
        v = gather(texels, idx)
        if bmask is not None:
            border = self.border if self.fmt.is_float else self.border.astype(v.dtype)
            v = np.where(bmask[:, None], border, v)
        return v

    def blend(self, a: Any, b: Any, g: NDArray[F64], linear: bool) -> Any:
        a, b = _dense(a), _dense(b)
        if self.fmt.is_float:
            gg = np.asarray(g, dtype=F64)[..., None]
            return taps.lerp(a, b, 1.0 - gg, gg)
        gi = np.asarray(taps.mip_weight(np.asarray(g, dtype=F64), self.B), dtype=I64)[..., None]
        return taps.fixed_blend(a.astype(I64), b.astype(I64), gi, self.B)

    def finish(self, r: Any, linear: bool, uvw: list[NDArray[F64]]) -> NDArray[Any]:
        if isinstance(r, _Deferred):
            return r.final()
        if self.fmt.is_float:
            return np.asarray(self.model.from_unit_float(np.asarray(r, dtype=F64)), dtype=I64)
        # Denominator: D * 2^k, k = d*F for linear taps, plus B after a trilinear blend.
        blended = self.st.mip_filter == "linear"
        k = (self.dims * self.F if linear else 0) + (self.B if blended else 0)
        if k == 0:
            lut = self._point_lut()
            if lut is not None:
                return lut.take(np.asarray(r).astype(np.intp))
        return round_ratio(np.asarray(r, dtype=I64), self.D, k, self.frac_bits)


_LOW32 = 0xFFFFFFFF


class _Deferred:
    """A level result kept in a cheaper form than (P, 4) until it is needed: ``dense()`` gives the
    raw sum a mip blend takes, ``final()`` the finished register values."""

    def dense(self) -> NDArray[I64]:
        raise NotImplementedError

    def final(self) -> NDArray[I64]:
        raise NotImplementedError


class _Final(_Deferred):
    """Already finished values (point sampling through a per-texel q table)."""

    def __init__(self, q: NDArray[I64]):
        self.q = q

    def dense(self) -> NDArray[I64]:
        raise AssertionError("finished values cannot be blended")  # only made without a mip blend

    def final(self) -> NDArray[I64]:
        return self.q


class _Lanes(_Deferred):
    """Exact bilinear sums S of four channels in two int64 words of two 32-bit lanes each, as
    :class:`_FixedBlocks` makes them: ``even`` holds channels 0 (bits 0-31) and 2 (bits 32-63),
    ``odd`` channels 1 and 3. ``final`` rounds them as :func:`round_ratio`: the numerator of
    :func:`ps14.textures.taps.ratio_terms` is affine, so it runs on the words (each lane's value
    stays below 2^31, checked by the blocks), then the division by each channel's denominator takes
    the fastest route the blocks proved exact."""

    def __init__(self, even: NDArray[I64], odd: NDArray[I64], blocks: _FixedBlocks):
        self.even, self.odd, self.blocks = even, odd, blocks

    def dense(self) -> NDArray[I64]:
        assert not self.blocks.folded  # a mip blend takes the sums themselves
        out = np.empty((self.even.shape[0], 4), dtype=I64)
        for c in range(4):
            word = self.even if c % 2 == 0 else self.odd
            out[:, c] = (word >> 32) & _LOW32 if c >= 2 else word & _LOW32
        return out

    def final(self, out: NDArray[Any] | None = None) -> NDArray[I64]:
        """The finished (P, 4) values, written to ``out`` when given (any integer dtype) and returned."""
        bl = self.blocks
        if out is not None and out.dtype != I64 and bl.f32_den is None:
            np.copyto(out, self.final(), casting="unsafe")  # the routes below work in int64
            return out
        even, odd = self.even, self.odd
        if not bl.folded:
            even, odd = (taps.ratio_terms(w, dw, bl.k, bl.frac_bits)[0] for w, dw in zip((even, odd), bl.dwords,
                                                                                          strict=True))
        p = even.shape[0]
        if bl.f32_den is not None and out is not None and out.T.flags.c_contiguous:
            # Component planes (``out`` the transpose of a (4, P) array): the lanes go to float32
            # rows and the quotients to the planes, each pass over contiguous memory.
            rows = np.empty((4, p), dtype=np.float32)
            for c, word in enumerate((even, odd, even, odd)):
                rows[c] = word.view(np.uint32)[c // 2::2]  # channel c: lane c // 2 of its word
            rows /= np.float32(bl.f32_den)
            np.copyto(out.T, rows, casting="unsafe")  # q >= 0: truncation is the floor
            return out
        if bl.f32_den is not None:
            q = np.empty((p, 4), dtype=np.float32)
            q[:, 0::2] = even.view(np.uint32).reshape(p, 2)  # channels 0, 2 (exact: N < 2^24)
            q[:, 1::2] = odd.view(np.uint32).reshape(p, 2)  # channels 1, 3
            q /= np.float32(bl.f32_den)
            if out is None:
                return q.astype(I64)  # q >= 0: truncation is the floor
            np.copyto(out, q, casting="unsafe")
            return out
        if out is None:
            out = np.empty((p, 4), dtype=I64)
        if bl.shared_magic is not None:
            # All channels divide alike: spread the lanes into the (P, 4) int64 result and divide
            # the whole array at once. A word's uint32 halves are its lanes (little-endian).
            out[:, 0::2] = even.view(np.uint32).reshape(p, 2)  # channels 0, 2
            out[:, 1::2] = odd.view(np.uint32).reshape(p, 2)  # channels 1, 3
            m, sh = bl.shared_magic
            out *= m  # < 2^63 (checked by the blocks)
            out >>= sh
            return out
        view = out.view(np.uint64)
        for acc, (c_lo, c_hi) in ((even, (0, 2)), (odd, (1, 3))):
            for c, lane in ((c_lo, acc & _LOW32), (c_hi, acc >> 32)):
                m, sh = bl.magic[c]
                x = lane.view(np.uint64)
                x *= np.uint64(m)
                np.right_shift(x, np.uint64(sh), out=view[:, c])
        return out


def _magic(num_max: int, den: int) -> tuple[int, int] | None:
    """(m, sh) with ``floor(n / den) = (n m) >> sh`` for all 0 <= n <= num_max, products < 2^64.

    Granlund-Montgomery: with N = bits(num_max), l = ceil(log2 den), sh = N + l and
    m = ceil(2^sh / den): n m / 2^sh = n/den + n e/(den 2^sh) with 0 <= e < den, and the error
    term is below 2^N den / (den 2^(N+l)) = 2^-l <= 1/den, too small to reach the next integer.
    """
    n_bits = int(num_max).bit_length()
    if n_bits > 31:
        return None
    sh = n_bits + (den - 1).bit_length()
    m = -(-(1 << sh) // den)
    if num_max * m >= 1 << 64:
        return None
    return m, sh


def _dense(r: Any) -> Any:
    """A level result as an array (deferred forms expanded)."""
    return r.dense() if isinstance(r, _Deferred) else r


def round_ratio(s: NDArray[I64], d: NDArray[I64], k: int, frac_bits: int) -> NDArray[I64]:
    """``floor(s * 2**frac_bits / (d * 2**k) + 1/2)`` exactly, in integers (round half up).

    ``d`` is the per-channel (last axis) divisor; the terms are :func:`ps14.textures.taps.ratio_terms`.
    """
    num, den = taps.ratio_terms(s, d, k, frac_bits)
    if np.all(d == d.flat[0]):
        return num // int(den.flat[0])
    return num // den


class _Float(_Pipeline):
    """float32 / ideal: values and weights in the model dtype."""

    def __init__(self, tex: Texture, model: NumberModel, st: SamplerState):
        super().__init__(tex, model, st)
        self.out_dtype = np.dtype(model.dtype)
        dt = self.out_dtype
        fmt = self.fmt
        self.snorm = model.snorm
        if fmt.is_float:
            self.border = np.array(st.border_color, dtype=dt)
        else:
            d = np.array(code_divisors(fmt, self.snorm), dtype=F64)
            self.border = (border_codes(fmt, st.border_color, self.snorm) / d).astype(dt)

    def _texels(self, lvl: int) -> NDArray[Any]:
        dt = self.out_dtype
        return self.cached(f"unit-{dt}-{self.snorm}", lvl, lambda a: unit_values(self.fmt, a, self.snorm).astype(dt))

    def level(self, lvl: int, uvw: list[NDArray[F64]], faces: NDArray[I64] | None, linear: bool) -> Any:
        texels = self._texels(lvl)
        idxs, borders, fracs = self.taps(lvl, uvw, faces, linear)
        vals = []
        for idx, bmask in zip(idxs, borders, strict=True):
            v = gather(texels, idx)
            vals.append(v if bmask is None else np.where(bmask[:, None], self.border, v))
        return vals[0] if not linear else _lerp_taps(vals, fracs, self.out_dtype)

    def blend(self, a: Any, b: Any, g: NDArray[F64], linear: bool) -> Any:
        dt = self.out_dtype.type
        gg = np.asarray(g).astype(self.out_dtype)[..., None]
        return taps.lerp(a, b, dt(1) - gg, gg)

    def finish(self, r: Any, linear: bool, uvw: list[NDArray[F64]]) -> NDArray[Any]:
        return np.asarray(r, dtype=self.out_dtype)


class _Unorm8(_Float):
    """Float models with ``texel_filter="unorm8"``: llvmpipe's 8-bit bilinear filter on 8-bit
    UNORM 2-D and cube maps (:class:`ps14.models.float.FloatModel`); anything else as :class:`_Float`.

    Per axis the taps and weight come from :func:`ps14.textures.taps.fixed_taps` with 8 sub-texel
    bits (``t = floor(256 (x n) - 128)``, ``i0 = t >> 8``, ``w = t & 255``); the raw bytes are lerped
    by the model's ``tex_lerp8`` along u and then v, the result byte ``/ 255`` in the model dtype.
    Against llvmpipe's images of the chapter (bench_peers) this leaves at most 2 steps, mean 0.006;
    the float filter leaves a mean of 0.4.
    """

    def __init__(self, tex: Texture, model: NumberModel, st: SamplerState):
        super().__init__(tex, model, st)
        fmt = self.fmt
        self.bytes = (fmt.kind == "unorm" and fmt.dtype.itemsize == 1 and all(d == 255 for d in fmt.divisors)
                      and self.dims == 2)
        bc = np.clip(np.round(np.array(st.border_color, dtype=F64) * 255), 0, 255)
        self.border8 = bc.astype(I64)
        self.lerp8 = model.kernel_call("tex_lerp8")[0]

    def level(self, lvl: int, uvw: list[NDArray[F64]], faces: NDArray[I64] | None, linear: bool) -> Any:
        if not (linear and self.bytes):
            return super().level(lvl, uvw, faces, linear)
        idxs, borders, weights = self.taps(lvl, uvw, faces, linear, sub_bits=8)
        texels = self.tex.levels[lvl].reshape(-1, 4)
        vals = []
        for idx, bmask in zip(idxs, borders, strict=True):
            v = gather(texels, idx).astype(I64)
            if bmask is not None:
                v[bmask] = self.border8
            vals.append(v)
        for w in weights:  # u, then v; taps are x fastest
            vals = [self.lerp8(a, b, w[:, None]) for a, b in zip(vals[0::2], vals[1::2], strict=True)]
        dt = self.out_dtype.type
        return vals[0].astype(self.out_dtype) / dt(255)


class _Short4(_Pipeline):
    """SwiftShader's Short4 sampler: its rules are the model's own steps (``kernel_call("tex_*")``,
    :mod:`ps14.models.swiftshader`); this class gathers the taps they address. Float formats take
    the float32 filter, then the model's ``RoundShort4``."""

    round_even_mip = True

    def __init__(self, tex: Texture, model: NumberModel, st: SamplerState):
        super().__init__(tex, model, st)
        self.out_dtype = np.dtype(I64)
        self.step: dict[str, Any] = {name: model.kernel_call(f"tex_{name}")[0] for name in (
            "address", "point", "taps", "widen", "filter", "blend", "outside", "texel", "float", "format",
            "border", "defaults")}
        self.float_path = self.fmt.is_float
        if self.float_path:
            self.inner = _Float(tex, _F32, st)
            return
        self.cls, self.k, self.bits = self.step["format"](self.fmt)
        self.border16 = self.step["border"](st.border_color, self.cls)

    def _texels16(self, lvl: int) -> NDArray[Any]:
        """The level's texels widened to 16 bits (``tex_widen``), kept as 16-bit integers: 8-byte
        rows, which :func:`gather` moves whole."""
        dt = np.int16 if self.fmt.signed else np.uint16
        signed16 = max(self.fmt.bits) > 8
        return self.cached("sw16", lvl, lambda a: self.step["widen"](a, self.cls, self.bits, signed16).astype(dt))

    def level(self, lvl: int, uvw: list[NDArray[F64]], faces: NDArray[I64] | None, linear: bool) -> Any:
        if self.float_path:
            self.inner.probe = self.probe
            return self.inner.level(lvl, uvw, faces, linear)
        texels, n, step = self._texels16(lvl), self.sizes(lvl), self.step
        per_axis: list[tuple[list[NDArray[I64]], NDArray[I64] | None]] = []
        for ax in range(self.dims):
            with np.errstate(over="ignore", invalid="ignore"):  # beyond float32: +-inf, as SwiftShader's
                a = step["address"](uvw[ax], taps.MODE_CODES[self.modes[ax]])
            if linear:
                i0, i1, f0 = step["taps"](a, n[ax], self.modes[ax] == "wrap")
                per_axis.append(([i0, i1], f0))
            else:
                per_axis.append(([step["point"](a, n[ax])], None))
        combos: list[tuple[int, ...]] = [(0,) * self.dims]
        if linear:
            combos = [(i, j) for j in range(2) for i in range(2)] if self.dims == 2 else \
                [(i, j, k) for k in range(2) for j in range(2) for i in range(2)]
        idxs = [self.flat_index(lvl, [per_axis[a][0][cb[a]] for a in range(self.dims)], faces) for cb in combos]
        if self.probe is not None:  # tap weights 0xFFFF - f0 (first) and f0 (second), in 1/65536
            weights = [((0xFFFF - f0) / 65536.0, f0 / 65536.0) for _, f0 in per_axis if f0 is not None]
            self.probe.taps.append(TapSet(lvl, tuple(n), [np.array(u) for u in uvw], faces, idxs,
                                          [None] * len(idxs), weights, "1/65536"))
        # 32-bit lanes for unsigned channels: the products of 16-bit texels and weights fit
        # uint32, so the model's steps run on half the bytes (the weights' products too)
        dt = np.int64 if self.fmt.signed else np.uint32
        vals = [gather(texels, idx).astype(dt) for idx in idxs]
        if not linear:
            return vals[0]
        # the weights repeated to contiguous (P, 4) rows: against (P, 1) every product would be an
        # inner loop of length 4 (the same values: the steps are elementwise)
        return step["filter"](vals, [np.repeat(f0.astype(np.uint32), 4).reshape(-1, 4)
                                     for _, f0 in per_axis if f0 is not None], self.cls)

    def blend(self, a: Any, b: Any, g: NDArray[F64], linear: bool) -> Any:
        if self.float_path:
            return self.inner.blend(a, b, g, linear)
        return self.step["blend"](a, b, np.asarray(g, dtype=F64)[..., None], self.cls)

    def finish(self, r: Any, linear: bool, uvw: list[NDArray[F64]]) -> NDArray[Any]:
        if self.float_path:
            with np.errstate(over="ignore", invalid="ignore"):
                q = np.asarray(self.step["float"](np.asarray(r, dtype=np.float32)), dtype=I64)
        else:
            c = np.asarray(r, dtype=I64)
            with np.errstate(over="ignore", invalid="ignore"):
                outs = [self.step["outside"](uvw[ax]) for ax in range(self.dims) if self.modes[ax] == "border"]
            if outs:
                c = np.where(np.logical_or.reduce(outs)[:, None], self.border16, c)
            q = self.step["texel"](c, self.cls, self.k)
        return self.step["defaults"](q, self.fmt)


# ---------------------------------------------------------------------------------------------
# per-block tables: the fast paths, and the fixed filter's bilinear levels
# ---------------------------------------------------------------------------------------------
#
# Along a linear axis the tap pair (i0, i0 + 1) with its addressing is a function of one small
# integer, taps.pair_slot; per-block tables hold, for every (face,) slot_v, slot_u, what the 2x2
# block of taps contributes (borders substituted), so that a pixel reads one table row instead of
# computing four tap indices and border masks and gathering four texels. What follows the tables is
# the shared steps: taps.fixed_form on taps.fixed_coefficients (fixed filter), taps.lerp (float).

#: Most blocks the tables of one level and state may hold (64 bytes each under fixed filtering,
#: 4 taps in the model dtype under float filtering): 8 MB, a 256x256 map under wrap, clamp or
#: border (about 30 ms to build once); larger ones take the per-tap path.
_MAX_BLOCKS = 1 << 17


def _slots(x: NDArray[F64], n: int, code: int, lo: int, sub_bits: int | None) -> tuple[NDArray[I64], Any]:
    """The table slot (``taps.pair_slot - lo``) of the linear taps along one axis, and the weight:
    with ``sub_bits`` the fixed filter's integer weight (:func:`ps14.textures.taps.fixed_t`), else
    the float filter's fraction (:func:`ps14.textures.taps.float_t`)."""
    if sub_bits is None:
        i0, f = taps.float_t(x, n)
    else:
        f = taps.fixed_t(x, n, sub_bits)
        i0 = f >> sub_bits
        f &= (1 << sub_bits) - 1
    slot = taps.pair_slot(i0, n, code)
    if lo:
        slot -= lo
    return slot, f


def _block_numbers(su: NDArray[I64], sv: NDArray[I64], ku: int, faces: NDArray[I64] | None,
                   face_stride: int) -> NDArray[I64]:
    """The table row per pixel: ``sv ku + su (+ face face_stride)``, built in ``sv``."""
    b = sv
    b *= ku
    b += su
    if faces is not None:
        b += faces * face_stride
    return b


def _block_tables(texels: NDArray[Any], n: list[int], modes: list[str], border: NDArray[Any]
                  ) -> tuple[list[NDArray[Any]], int, int, tuple[int, int]] | None:
    """The four taps (x fastest) of every block of a level's (texels, 4) table, each (faces, kv,
    ku, 4), with the first-row stride ``ku``, the rows of a face ``ku kv`` and the slots' ``lo`` per
    axis; None where the blocks would exceed :data:`_MAX_BLOCKS`."""
    codes = [taps.MODE_CODES[m] for m in modes]
    (ku, lou), (kv, lov) = (taps.slot_range(n[a], codes[a]) for a in range(2))
    lvl = texels.reshape(-1, n[1], n[0], 4)
    if ku * kv * lvl.shape[0] > _MAX_BLOCKS:
        return None
    pairs = [[taps.address(np.arange(k, dtype=I64) + lo + d, size, code) for d in (0, 1)]
             for k, lo, size, code in ((ku, lou, n[0], codes[0]), (kv, lov, n[1], codes[1]))]
    out = []
    for j, i in ((0, 0), (0, 1), (1, 0), (1, 1)):
        (iu, bu), (iv, bv) = pairs[0][i], pairs[1][j]
        v = lvl.take(iv, axis=1).take(iu, axis=2)
        if codes[1] == taps.BORDER:
            v[:, bv] = border
        if codes[0] == taps.BORDER:
            v[:, :, bu] = border
        out.append(v)
    return out, ku, ku * kv, (lou, lov)


class _FixedBlocks:
    """One level of a 2-D or cube map under the fixed bilinear filter as per-block tables of
    :func:`ps14.textures.taps.fixed_coefficients`, two channels per int64 word in 32-bit lanes
    (channels 0 and 2 in ``even``, 1 and 3 in ``odd``): a pixel's sums are one row of each and
    :func:`ps14.textures.taps.fixed_form`, ring arithmetic, so the words hold both lanes exactly
    modulo 2^64 whatever the signs of the intermediate terms, as long as each lane's value ends in
    [0, 2^31): unsigned texels, the rounding's numerator included (``ok`` says whether they apply).
    ``folded``: the tables hold the numerator of :func:`ps14.textures.taps.ratio_terms` instead of
    the sums (it is affine: the coefficient of 1 takes it with ``d``, the others with 0), so
    :meth:`_Lanes.final` only divides (a level whose sums are blended holds the sums)."""

    def __init__(self, pipe: _Fixed, lvl: int, folded: bool = False):
        self.F, self.k, self.frac_bits, self.folded = pipe.F, 2 * pipe.F, pipe.frac_bits, folded
        self.n, self.codes = pipe.sizes(lvl), [taps.MODE_CODES[m] for m in pipe.modes]
        texels, border = pipe._texels(lvl), pipe.border
        self.ok = (self.F >= 1 and not pipe.fmt.signed and texels.size > 0 and int(texels.min()) >= 0
                   and int(border.min()) >= 0)
        if not self.ok:
            return
        vmax = max(int(texels.max()), int(border.max()))
        self.d = [int(d) for d in pipe.D]
        n_max = [int(taps.ratio_terms(vmax << self.k, d, self.k, self.frac_bits)[0]) for d in self.d]
        den = [int(taps.ratio_terms(0, d, self.k, self.frac_bits)[1]) for d in self.d]
        magic = [_magic(nm, dn) for nm, dn in zip(n_max, den, strict=True)]
        got = _block_tables(texels, self.n, pipe.modes, border.astype(texels.dtype))
        self.ok = got is not None and max(n_max) < 2 ** 31 and all(m is not None for m in magic)
        if got is None or not self.ok:
            return
        self.magic: list[tuple[int, int]] = [m for m in magic if m is not None]
        vals, self.ku, self.face_stride, self.lo = got
        # (The shared-divisor routes read lanes through uint32 views: little-endian only.)
        little = sys.byteorder == "little"
        self.shared_magic = self.magic[0] if (len(set(self.magic)) == 1 and max(n_max) * self.magic[0][0] < 2 ** 63
                                              and little) else None
        # Cheaper still when every channel has one divisor and float32 division is exact on the
        # whole range: N < 2^24 converts exactly, and for N / den = k + r / den (0 < r < den) the
        # rounded quotient stays below k + 1 when half an ulp of the largest quotient is less
        # than 1 / den, i.e. den 2^(e - 24) < 1 with 2^e <= max N / den (an exact quotient or
        # k itself is representable, so rounding never falls below k). For r200's 8-bit maps
        # N <= 16713720 < 2^24 and den = 4080, e = 12: 4080 / 4096 < 1.
        self.n_max = max(n_max)
        e = (self.n_max // den[0]).bit_length() - 1
        self.f32_den = float(den[0]) if (little and len(set(den)) == 1 and max(n_max) < 2 ** 24
                                         and den[0] * 2.0 ** (e - 24) < 1) else None
        self.dwords = [self.d[lo] + (self.d[hi] << 32) for lo, hi in ((0, 2), (1, 3))]  # the lanes' d
        v00, v10, v01, v11 = (v.astype(I64) for v in vals)
        coef = list(taps.fixed_coefficients(v00, v10, v01, v11, self.F))
        if folded:
            coef = [taps.ratio_terms(c, pipe.D if j == 0 else 0, self.k, self.frac_bits)[0] for j, c in enumerate(coef)]
        self.even, self.odd = (np.ascontiguousarray(np.stack(
            [(c[..., lo].astype(np.uint64) + (c[..., hi].astype(np.uint64) << np.uint64(32))).reshape(-1)
             for c in coef], axis=-1).view(I64)) for lo, hi in ((0, 2), (1, 3)))  # modulo 2^64

    def address(self, uvw: list[NDArray[F64]], faces: NDArray[I64] | None = None
                ) -> tuple[NDArray[I64], NDArray[I64], NDArray[I64]]:
        """Block numbers and weights (fu, fv) of the pixels' linear taps."""
        (su, fu), (sv, fv) = (_slots(uvw[a], self.n[a], self.codes[a], self.lo[a], self.F) for a in range(2))
        return _block_numbers(su, sv, self.ku, faces, self.face_stride), fu, fv

    def lookup(self, b: NDArray[I64], fu: NDArray[I64], fv: NDArray[I64]) -> _Lanes:
        """The sums at block numbers ``b`` with weights ``fu``, ``fv``."""
        words = []
        for table in (self.even, self.odd):
            blk = table.take(b, axis=0)
            words.append(taps.fixed_form(blk[:, 0], blk[:, 1], blk[:, 2], blk[:, 3], fu, fv))
        return _Lanes(words[0], words[1], self)

    def sums(self, uvw: list[NDArray[F64]], faces: NDArray[I64] | None) -> _Lanes:
        return self.lookup(*self.address(uvw, faces))


def _point_rows(uvw: list[NDArray[F64]], n: Any, modes: Any, faces: NDArray[I64] | None,
                border_row: int) -> NDArray[I64]:
    """The point tap's row of a (faces x) n1 x n0 texel table for each pixel; ``border_row``
    (the table's extra last row, the border colour) where either axis addresses the border."""
    (iu, bu), (iv, bv) = (address(taps.point_index(uvw[a], n[a]), n[a], modes[a]) for a in range(2))
    idx = iv
    idx *= n[0]
    idx += iu
    if faces is not None:
        idx += faces * (n[0] * n[1])
    if bu is not None or bv is not None:
        bm = bu if bv is None else (bv if bu is None else bu | bv)
        np.copyto(idx, border_row, where=bm)
    return idx


class _FixedFast:
    """The no-LOD fast path of :class:`_Fixed` on 2-D and cube maps: point taps from the per-texel
    q table, bilinear ones from level 0's :class:`_FixedBlocks`."""

    def __init__(self, tex: Texture, model: NumberModel, st: SamplerState, pipe: _Fixed):
        self.pipe = pipe
        self.linear = st.mag_filter == "linear"
        self.modes, self.n, self.F, self.cube = pipe.modes, pipe.sizes(0), pipe.F, tex.kind == "cube"
        self.blocks = pipe._blocks(0, folded=True) if self.linear else None
        self.ok = not self.linear or self.blocks is not None

    def run(self, uvw: list[NDArray[F64]], faces: NDArray[I64] | None,
            out: NDArray[I64] | None = None, slots: Any = None) -> NDArray[I64]:
        """The finished (P, 4) int64 values (written to ``out`` when given and returned; ``out`` of
        another integer dtype gets the same values). ``slots``: the linear taps' (slot, weight) per
        axis, when the caller has them (:func:`sample_registers`; ``uvw`` is then not read)."""
        if self.blocks is None:
            if out is not None and out.dtype != I64:
                np.copyto(out, self.run(uvw, faces), casting="unsafe")
                return out
            tab = self.pipe._point_table(0)
            idx = _point_rows(uvw, self.n, self.modes, faces, len(tab) - 1)
            return tab.take(idx, axis=0) if out is None else np.take(tab, idx, axis=0, out=out, mode="clip")
        bl = self.blocks
        if slots is None:
            return bl.sums(uvw, faces).final(out)
        (su, fu), (sv, fv) = slots
        return bl.lookup(_block_numbers(su, sv, bl.ku, faces, bl.face_stride), fu, fv).final(out)

    def share_key(self) -> tuple[Any, ...] | None:
        """What the linear taps' block numbers and weights of a 2-D map depend on besides the
        coordinates (texels aside): maps with equal keys get equal integers (:func:`sample_many`)."""
        if self.blocks is None or self.cube:
            return None
        return (tuple(self.n), tuple(self.modes), self.F, self.blocks.ku)


class _FloatFast:
    """The no-LOD fast path of :class:`_Float` (float32, ideal) on 2-D and cube maps: the taps of a
    pixel's 2x2 block from per-block tables (borders substituted) and :func:`_lerp_taps`, as the
    per-tap path computes them; point taps from the texel table with the border as its last row."""

    def __init__(self, tex: Texture, st: SamplerState, pipe: _Float):
        self.linear = st.mag_filter == "linear"
        self.modes, self.n, self.dtype = pipe.modes, pipe.sizes(0), pipe.out_dtype
        self.codes = [taps.MODE_CODES[m] for m in self.modes]
        texels, border = pipe._texels(0), pipe.border
        key = ("fastflt", self.linear, str(self.dtype), pipe.snorm, tuple(self.modes), tuple(border.tolist()))
        if not self.linear:
            self.point_tab = memo(tex, key, lambda: np.ascontiguousarray(np.concatenate([texels, border[None, :]])))
            self.ok = True
            return
        got = memo(tex, key, lambda: _block_tables(texels, self.n, self.modes, border))
        self.ok = got is not None
        if got is not None:
            vals, self.ku, self.face_stride, self.lo = got
            self.tabs = [np.ascontiguousarray(v.astype(self.dtype, copy=False).reshape(-1, 4)) for v in vals]

    def run(self, uvw: list[NDArray[F64]], faces: NDArray[I64] | None,
            out: NDArray[Any] | None = None) -> NDArray[Any]:
        """The (P, 4) values in the model dtype (``out`` is not used: the result is a fresh array)."""
        if not self.linear:
            idx = _point_rows(uvw, self.n, self.modes, faces, len(self.point_tab) - 1)
            res = np.empty((idx.shape[0], 4), dtype=self.dtype)
            _take_rows(self.point_tab, idx, res)
            return res
        (su, fu), (sv, fv) = (_slots(uvw[a], self.n[a], self.codes[a], self.lo[a], None) for a in range(2))
        b = _block_numbers(su, sv, self.ku, faces, self.face_stride)
        g = np.empty((4, b.shape[0], 4), dtype=self.dtype)
        for slot, tab in enumerate(self.tabs):
            _take_rows(tab, b, g[slot])
        return _lerp_taps(list(g), [fu, fv], self.dtype, owned=True)


def _cached_per_state(tex: Texture, what: str, model: NumberModel, st: SamplerState, make: Any) -> Any:
    """``make()`` cached on the texture per (what, model, state) object (pipelines hold no per-call
    state). Keyed by identity: holding model and state in the entry keeps their ids from being
    reused; the cache is emptied when it grows past 64 entries."""
    cache = tex._cache.setdefault("perstate", {})
    key = (what, id(model), id(st))
    got = cache.get(key)
    if got is not None and got[0] is model and got[1] is st:
        return got[2]
    value = make()
    if len(cache) > 64:
        cache.clear()
    cache[key] = (model, st, value)
    return value


def _pipeline_class(model: NumberModel) -> type[_Pipeline]:
    """The pipeline of a model's ``filter_kind``; an unknown kind is an error, never a fallback."""
    kind = model.filter_kind
    cls = _PIPELINES.get(kind)
    if cls is None:
        raise InputError(f"model {model.name!r} has unknown filter_kind {kind!r}; "
                         f"the sampler has {', '.join(sorted(_PIPELINES))}")
    return cls


def _pipeline(tex: Texture, model: NumberModel, st: SamplerState) -> _Pipeline:
    """The (cached) pipeline of a model's filter kind."""
    cls = _pipeline_class(model)
    pipe: _Pipeline = _cached_per_state(tex, "pipe", model, st, lambda: cls(tex, model, st))
    return pipe


#: The filtering arithmetic of each ``NumberModel.filter_kind`` (module docstring, step 5).
_PIPELINES: dict[str, type[_Pipeline]] = {"fixed": _Fixed, "float": _Float, "unorm8": _Unorm8,
                                          "swiftshader": _Short4}


def _fast_plan(tex: Texture, model: NumberModel, st: SamplerState) -> _FixedFast | _FloatFast | None:
    """The cached fast path of a texture, model and state, or None where it does not apply, see
    :func:`_make_fast_plan`."""
    plan: _FixedFast | _FloatFast | None = _cached_per_state(tex, "fast", model, st,
                                                             lambda: _make_fast_plan(tex, model, st))
    return plan


def _make_fast_plan(tex: Texture, model: NumberModel, st: SamplerState) -> _FixedFast | _FloatFast | None:
    """The fast path of a texture, model and state, or None where it does not apply. It applies to
    2-D and cube textures under fixed filtering of integer formats (linear: unsigned formats whose
    sums fit the 32-bit lanes, see _FixedFast) and under float filtering without a linear mip
    filter; the caller checks that the LOD cannot matter."""
    plan: _FixedFast | _FloatFast | None = None
    fmt = tex.info
    if model.filter_kind == "fixed" and tex.kind in ("2d", "cube") and not fmt.is_float:
        fixed = _FixedFast(tex, model, st, _Fixed(tex, model, st))
        plan = fixed if fixed.ok else None
    elif model.filter_kind == "float" and tex.kind in ("2d", "cube") and st.mip_filter != "linear":
        # (With one level a linear mip filter blends level 0 with itself at weight 0, which is
        # not the identity in floating point for -0 and non-finite texels: left to _run.)
        flt = _FloatFast(tex, st, _Float(tex, model, st))
        plan = flt if flt.ok else None
    return plan


# ---------------------------------------------------------------------------------------------
# table form: what a compiled sampler reads (ps14.engines.kernel_sampling)
# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class MipChain:
    """A stage's LOD state, what a compiled texld needs beside its tables (:attr:`TableForm.mips`,
    ``kernel_sampling.StageSpec.mips``).

    Attributes
    ----------
    lod: whether the LOD matters (:func:`uses_lod`); the fields below are then the state's.
    levels: per level in the table (n_u, n_v, first row): level 0 alone without ``lod``.
    mip: the mip filter as 0 none, 1 point, 2 linear; ``min_linear``: the minification filter.
    lo, hi: the LOD clamp (``min(max_mip_level, levels - 1)``, ``levels - 1``).
    bias: the state's ``lod_bias`` (levels; the LOD of a flat batch).
    lod_bits: the fixed model's LOD-fraction bits B of a mip blend.
    """

    lod: bool = False
    levels: tuple[tuple[int, int, int], ...] = ()
    mip: int = 0
    min_linear: bool = False
    lo: int = 0
    hi: int = 0
    bias: float = 0.0
    lod_bits: int = DEFAULT_LOD_BITS


@dataclass(frozen=True)
class TableForm:
    """One texture's sampling under a model and state as tables and constants, for a compiled
    sampler that runs the shared steps (:mod:`ps14.textures.taps`, :mod:`ps14.textures.cubegeom`)
    per pixel: the same tables the numpy pipeline reads, so they are its tables by construction.

    Attributes
    ----------
    kind: the filter's arithmetic, "fixed" (integer formats under the fixed filter) or "float"
        (the float filter; with ``unit_float`` a fixed model's float format, filtered in float64).
    linear: bilinear taps (else one point tap); with a LOD (``mips.lod``), the magnification filter's.
    sizes: level 0's texels per axis (n_u, n_v); a cube's faces are n x n.
    modes: the address-mode codes per axis (:data:`ps14.textures.taps.MODE_CODES`; a cube face
        clamps).
    table: (rows, 4) C-contiguous. Fixed, linear or with a LOD: the raw texels (8-bit formats
        stay 8-bit, wider ones int32, signed ones ``formats.signed_codes`` of the model's
        ``snorm``); fixed, point, without a LOD: the finished q of every texel and, as the last
        row, of the border colour;
        float: the texel values in the model dtype. Rows are row-major per level (faces of a cube
        consecutive), the levels of ``mips.levels`` one after another.
    border: (4,) the border colour: raw channel values (int64, fixed) or values (float).
    divisors: (4,) int64 each channel's 1.0 (fixed; empty for float).
    magic: (2, 4) int64 per channel ``(m, sh)`` with ``floor(num / den) = (num m) >> sh`` for every
        numerator of a fixed bilinear result (:func:`round_ratio` with ``k = 2 F``; products below
        2^63), or (0, 0) where none is proved (signed formats, wide sums).
    sub_bits, frac_bits: the model's sub-texel bits F and register fraction bits (fixed).
    mips: the LOD state (:class:`MipChain`; its ``levels`` index ``table``).
    ratios: fixed: per denominator exponent k a result can have (``2F`` bilinear, 0 point,
        plus B after a mip blend) ``(k, e, magic)``: :func:`round_ratio`'s denominator is
        ``D 2^e``, and ``floor(num / (D 2^e)) = floor((num >> e) / D) = ((num >> e) m) >> sh`` with
        the (2, 4) ``magic`` (m, sh) per channel for every ``num >> e`` (unsigned formats), else 0.
    unit_float: the float filter's float64 result is the model's ``from_unit_float`` (the fixed
        filter of a float format: :meth:`_Fixed._level_float`, :meth:`_Fixed.finish`).
    """

    kind: str
    linear: bool
    sizes: tuple[int, int]
    modes: tuple[int, int]
    table: NDArray[Any]
    border: NDArray[Any]
    divisors: NDArray[I64]
    magic: NDArray[I64]
    sub_bits: int
    frac_bits: int
    mips: MipChain = MipChain()
    ratios: tuple[tuple[int, int, NDArray[I64]], ...] = ()
    unit_float: bool = False


#: The mip filters as :attr:`MipChain.mip` codes.
MIP_CODES: dict[str, int] = {"none": 0, "point": 1, "linear": 2}


def memo(texture: Texture, key: Any, make: Any) -> Any:
    """``make()`` kept with the texture under the hashable ``key`` (tables derived from its texels
    and a state, as the sampler keeps its own): computed once per texture and key."""
    got = texture._cache.get(key)
    if got is None:
        got = texture._cache[key] = make()
    return got


def has_table_form(texture: Texture, model: NumberModel, state: SamplerState | None = None) -> bool:
    """Whether :func:`table_form` applies: a 2-D or cube map under fixed or float filtering (any
    format, mip chain and LOD state). An unknown filter kind is an error. (``state``: any; the
    form depends on it, whether it applies does not.)"""
    kind = model.filter_kind
    _pipeline_class(model)
    return texture.kind in ("2d", "cube") and kind in ("fixed", "float")


def table_form(texture: Texture, model: NumberModel, state: SamplerState | None = None) -> TableForm:
    """The :class:`TableForm` of a texture, model and state where :func:`has_table_form` holds
    (else an InputError), kept in the texture's cache."""
    st = texture.sampler if state is None else state
    if not has_table_form(texture, model, st):
        raise InputError(f"model {model.name!r}: this {texture.kind} texture's sampling has no table form")
    form: TableForm = _cached_per_state(texture, "table_form", model, st, lambda: _make_table_form(texture, model, st))
    return form


def _ratio_magic(pipe: _Fixed, k: int, shift: int = 0) -> NDArray[I64]:
    """Per channel the ``(m, sh)`` of :func:`_magic` for every numerator of :func:`round_ratio`
    with denominator exponent ``k`` of unsigned sums (0 <= S <= D 2^k: raw texels and the border
    are at most D and the weights sum to 2^k), shifted right by ``shift`` and divided by
    ``den >> shift`` (see :attr:`TableForm.ratios`), or (0, 0) where none is proved (signed
    formats, wide numerators)."""
    magic = np.zeros((2, 4), dtype=I64)
    if pipe.fmt.signed:
        return magic
    for c in range(4):
        d = int(pipe.D[c])
        num_max, den = taps.ratio_terms(d << k, d, k, pipe.frac_bits)  # the largest numerator
        got = _magic(int(num_max) >> shift, int(den) >> shift)
        if got is not None and (int(num_max) >> shift) * got[0] < 2 ** 63:  # int64 products
            magic[:, c] = got
    return magic


def _ratio_shift(pipe: _Fixed, k: int) -> int:
    """e with :func:`round_ratio`'s denominator ``D 2^e`` for exponent ``k``: read from
    :func:`taps.ratio_terms` (its denominator for D = 1)."""
    return int(taps.ratio_terms(0, 1, k, pipe.frac_bits)[1]).bit_length() - 1


def _make_table_form(tex: Texture, model: NumberModel, st: SamplerState) -> TableForm:
    linear = st.mag_filter == "linear"
    lod = uses_lod(tex, st)
    modes = ("clamp", "clamp") if tex.kind == "cube" else (st.address_u, st.address_v)
    codes = (taps.MODE_CODES[modes[0]], taps.MODE_CODES[modes[1]])
    shp = tex.levels[0].shape
    sizes = (int(shp[-2]), int(shp[-3]))
    n_levels = len(tex.levels) if lod else 1
    levels, first = [], 0
    for lvl in tex.levels[:n_levels]:
        levels.append((int(lvl.shape[-2]), int(lvl.shape[-3]), first))
        first += int(np.prod(lvl.shape[:-1]))
    mip = MIP_CODES[st.mip_filter]
    chain = MipChain(lod, tuple(levels), mip, st.min_filter == "linear", min(st.max_mip_level, len(tex.levels) - 1),
                     len(tex.levels) - 1, float(st.lod_bias))
    if model.filter_kind == "fixed" and tex.info.is_float:
        # float64 texels and border, the float filter's steps, then model.from_unit_float
        xpipe = _Fixed(tex, model, st)
        tab = np.concatenate([xpipe._texels(lv) for lv in range(n_levels)])
        return TableForm("float", linear, sizes, codes, np.ascontiguousarray(tab),
                         np.ascontiguousarray(xpipe.border, dtype=F64), np.zeros(0, dtype=I64),
                         np.zeros((2, 4), dtype=I64), xpipe.F, xpipe.frac_bits, chain, unit_float=True)
    if model.filter_kind == "fixed":
        pipe = _Fixed(tex, model, st)
        if lod:
            tab = np.concatenate([pipe._texels(lv) for lv in range(n_levels)])
        else:
            tab = pipe._texels(0) if linear else pipe._point_table(0)
        ks = sorted({(2 * pipe.F if lin else 0) + (pipe.B if mip == 2 else 0)
                     for lin in {linear, chain.min_linear if lod else linear}})
        return TableForm("fixed", linear, sizes, codes, np.ascontiguousarray(tab),
                         np.ascontiguousarray(pipe.border, dtype=I64), np.array(pipe.D, dtype=I64),
                         _ratio_magic(pipe, 2 * pipe.F), pipe.F, pipe.frac_bits,
                         replace(chain, lod_bits=pipe.B),
                         ratios=tuple((k, _ratio_shift(pipe, k), _ratio_magic(pipe, k, _ratio_shift(pipe, k)))
                                      for k in ks))
    fpipe = _Float(tex, model, st)
    tab = np.concatenate([fpipe._texels(lv) for lv in range(n_levels)])
    return TableForm("float", linear, sizes, codes, np.ascontiguousarray(tab),
                     np.ascontiguousarray(fpipe.border), np.zeros(0, dtype=I64), np.zeros((2, 4), dtype=I64),
                     int(getattr(model, "subtexel_bits", 8)), int(getattr(model, "frac_bits", 12)), chain)


_F32: NumberModel
from ps14.models.float import FLOAT32 as _F32  # noqa: E402  (float32 filter of SwiftShader's float path)

__all__ = ["sample", "compute_lod", "address", "round_ratio", "is_quad_layout",
           "DEFAULT_LOD_BITS", "MipChain", "TableForm", "MIP_CODES", "has_table_form", "table_form", "memo"]
