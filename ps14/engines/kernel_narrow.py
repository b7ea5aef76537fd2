"""32-bit lanes for the fused kernel of a fixed-point model: narrow twins and their proofs.

Why
---
The fused kernel (:mod:`ps14.engines.compiled`) computes a fixed-point pixel in int64 (numba widens
integer arithmetic to 64 bits) and its coordinates in float64 (how the models define them), so a
512-bit vector holds 8 pixels. LLVM's loop vectorizer sizes its vectors by the widest type a loop
*loads or stores*; with every value crossing loops kept in 32-bit slots and the arithmetic itself
32-bit, a vector holds 16 pixels. numba has no 32-bit integer arithmetic, but LLVM narrows
``trunc(op(sext a, sext b))`` to ``op a, b`` for add, sub, mul, and, shifts: writing every
integer step as ``np.int32(a op b)`` on int32 operands gives 32-bit machine code, and it is exact
wherever the true result fits int32 (the truncation then drops nothing).

What is proved where
--------------------
Each function here is the *narrow twin* of one shared primitive or one step of the kernel's
sampling code, with the conditions under which it returns the same value (``tests/test_narrow.py``
checks each one against its wide original by hypothesis on those domains, edge values first):

- Fixed arithmetic (:data:`TWINS`): the twin computes what the primitive computes, each step
  truncated to int32. :func:`interval` bounds every value a primitive makes from its operands'
  bounds; a call is emitted narrow only when all of them fit int32, else as the wide primitive on
  the (sign-extended) operands. Register values are in ``[qmin, qmax]``; texels in ``[-one, one]``.
  :func:`twin_of` picks cheaper forms where the bounds allow: :func:`fx_mul16` for int16-range
  factors, :func:`fx_round32` for a finish whose clamp cannot bite.
- t# inputs: the model's t# value *is* a float32 made finite (``common.texcoord_input``), so it
  is kept as float32 and made finite where a coordinate is formed (the only use of a t# besides
  texkill's sign test, which the limit does not change; divides take the wide kernel):
  :func:`coord_limit32` and :func:`fx_texcoord32` then compute in float32 what the wide
  steps compute in float64 on the same value: the limits and the scale ``one`` (a power of two,
  ``|t| <= 2^20`` so ``t * one <= 2^32``) are exact in float32, so every step is.
  Over a frame of :class:`~ps14.inputs.Affine` inputs, :func:`affine_facts` proves for
  which components both steps are the identity (``fx_texcoord32_in_range`` then remains).
- Dependent coordinates: ``q / scale`` for an int32 register ``q`` (``|q| < 2^24``, a power of two
  ``scale``) is exact in float32 as in float64 (:func:`fx_coord32`).
- Texel addressing, the bilinear sums and the cube-face division: see :class:`NarrowSampleEmitter`.

The wide kernel stays for everything outside these conditions (:func:`model_supported`,
:func:`values_fit`, :func:`stage_supported` and the code generator's checks of coordinate
bounds); which kernel a job got is visible in its source's first line.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from fractions import Fraction
from typing import Any

import numpy as np

from ps14.engines import kernel_sampling as ks
from ps14.engines.common import COORD_LIMIT
from ps14.models import fixed
from ps14.textures import cubegeom, taps

#: numba options for this module's functions (see ``kernel_sampling.NUMBA_OPTIONS``).
NUMBA_OPTIONS: dict[str, Any] = {"error_model": "numpy"}

#: The shared primitives :func:`interval` bounds.
_MONOTONE = fixed.R200().monotone_primitives
#: The int32 range: a value in it survives ``np.int32`` unchanged.
I32 = (-(2 ** 31), 2 ** 31 - 1)
#: An integer interval (lo, hi), both inclusive.
Interval = tuple[int, int]
#: float32 holds every integer of magnitude below this exactly.
F32_EXACT = 2 ** 24


def fits(iv: Interval | None) -> bool:
    """Whether every value of ``iv`` fits int32 (None: unknown, so no)."""
    return iv is not None and I32[0] <= iv[0] and iv[1] <= I32[1]


# ---------------------------------------------------------------------------------------------
# fixed arithmetic: bounds and twins of ps14.models.fixed's shared primitives
# ---------------------------------------------------------------------------------------------

def interval(fn: Callable[..., Any], args: list[Interval], extra: tuple[Any, ...]) -> tuple[Interval, bool] | None:
    """Bounds of ``fn(*args, *extra)`` for operands in ``args``, and whether every intermediate
    value of the computation fits int32 too; None for a primitive that is not one of R200's
    monotone ones (``R200.monotone_primitives``): their values, intermediates included, lie between
    those at the corners of the operand box, which :func:`ps14.engines.planes.corner_bounds`
    evaluates exactly (the numpy engine's int32 planes rest on the same bounds)."""
    from ps14.engines.planes import corner_bounds

    if fn not in _MONOTONE or fn is fixed.fx_gt_half or fn is fixed.fx_ge_zero:
        return None
    out, every = corner_bounds(fn, [[lo, hi] for lo, hi in args], extra)
    if out is None:
        return None
    return out, fits(every)


def fx_source32(x: Any, mod: int, one: int, clamp: bool, qmin: int, qmax: int) -> Any:
    """``fixed.fx_source`` on int32, each step truncated (exact where :func:`interval` says so)."""
    half = one >> 1
    if mod == 1:
        r = np.int32(-x)
    elif mod == 6:
        r = np.int32(one - x)
    elif mod == 2:
        r = np.int32(x - half)
    elif mod == 3:
        r = np.int32(half - x)
    elif mod == 4:
        r = np.int32(2 * np.int32(x - half))
    elif mod == 5:
        r = np.int32(-2 * np.int32(x - half))
    elif mod == 7:
        r = np.int32(2 * x)
    elif mod == 8:
        r = np.int32(-2 * x)
    else:
        return x
    if clamp:
        return min(max(r, np.int32(qmin)), np.int32(qmax))
    return r


def fx_lift32(a: Any, frac_bits: int) -> Any:
    """``fixed.fx_lift`` on int32."""
    return np.int32(a << frac_bits)


def fx_mul32(a: Any, b: Any) -> Any:
    """``fixed.fx_mul`` on int32."""
    return np.int32(a * b)


def fx_mul16(a: Any, b: Any) -> Any:
    """``fixed.fx_mul`` of operands proved within int16: the same product, written so that LLVM
    sees 16-bit operands and multiplies with ``vpmaddwd`` (one cheap instruction) instead of
    ``vpmulld`` (two slow ones)."""
    return np.int32(np.int32(np.int16(a)) * np.int32(np.int16(b)))


def twin_of(fn: Callable[..., Any], args: list[Interval],
            extra: tuple[Any, ...] = ()) -> tuple[Callable[..., Any], tuple[Any, ...]] | None:
    """The narrow twin of ``fn`` for operands within ``args`` and the constants it takes
    (:data:`TWINS`; :func:`fx_mul16` for a product of two int16-range operands; :func:`fx_round32`
    for a finish whose rounded operand already lies in its clamp range)."""
    if fn is fixed.fx_mul and all(-(2 ** 15) <= lo and hi < 2 ** 15 for lo, hi in args):
        return fx_mul16, extra
    if fn is fixed.fx_finish:
        shift, saturate, frac_bits, mode, one, qmin, qmax = extra
        from ps14.engines.planes import corner_bounds

        # the rounding alone is monotone too: its corner values bound it
        rounded, _ = corner_bounds(fixed.rshift_round, [list(args[0])], (frac_bits - shift, mode))
        bound = (0, one) if saturate else (qmin, qmax)
        if rounded is not None and bound[0] <= rounded[0] and rounded[1] <= bound[1]:
            return fx_round32, (shift, frac_bits, mode)
    twin = TWINS.get(fn)
    return None if twin is None else (twin, extra)


def fx_add32(x: Any, y: Any) -> Any:
    """``fixed.fx_add`` on int32."""
    return np.int32(x + y)


def fx_sub32(x: Any, y: Any) -> Any:
    """``fixed.fx_sub`` on int32."""
    return np.int32(x - y)


def fx_comp32(a: Any, one: int) -> Any:
    """``fixed.fx_comp`` on int32."""
    return np.int32(one - a)


def fx_finish32(e: Any, shift: int, saturate: bool, frac_bits: int, mode: int, one: int, qmin: int,
                qmax: int) -> Any:
    """``fixed.fx_finish`` (``rshift_round``, then the clamp) on int32."""
    q = fx_round32(e, shift, frac_bits, mode)
    if saturate:
        return min(max(q, np.int32(0)), np.int32(one))
    return min(max(q, np.int32(qmin)), np.int32(qmax))


def fx_round32(e: Any, shift: int, frac_bits: int, mode: int) -> Any:
    """``fixed.rshift_round`` on int32: ``fixed.fx_finish`` without its clamp, for an operand whose
    rounded value is proved inside the clamp's range (:func:`twin_of`)."""
    k = frac_bits - shift
    if k <= 0:
        return np.int32(e << (-k))
    if mode == 1:
        return np.int32(e >> k)
    half = 1 << (k - 1)
    q = np.int32(np.int32(e + half) >> k)
    if mode != 0:
        tie = np.int32(e & ((1 << k) - 1)) == half
        q = np.int32(q - 1) if tie and (q & 1) == 1 else q
    return q


#: Each fixed-point shared primitive and its narrow twin (comparisons and ``where`` need none:
#: numba compares and selects int32 as int32).
TWINS: dict[Callable[..., Any], Callable[..., Any]] = {
    fixed.fx_source: fx_source32, fixed.fx_lift: fx_lift32, fixed.fx_mul: fx_mul32, fixed.fx_add: fx_add32,
    fixed.fx_sub: fx_sub32, fixed.fx_comp: fx_comp32, fixed.fx_finish: fx_finish32,
}


# ---------------------------------------------------------------------------------------------
# inputs, coordinates, output
# ---------------------------------------------------------------------------------------------

_LIMIT32 = np.float32(COORD_LIMIT)


def coord_limit32(x: Any) -> Any:
    """``common.finite_coord`` of a float32 (NaN -> 0, then +-2^20: exact in float32)."""
    x = np.float32(0.0) if x != x else x
    t = -_LIMIT32 if x < -_LIMIT32 else x
    return _LIMIT32 if t > _LIMIT32 else t


def fx_texcoord32(t: Any, one: int, qmin: int, qmax: int) -> Any:
    """``fixed.fx_texcoord`` (saturate) of a float32 ``|t| <= 2^20`` (coord_limit32):
    ``t * one`` is exact for a power-of-two ``one <= 2^12`` (at most 2^32, no overflow), the clip
    bounds are integers below 2^24, so the float64 steps of the port give the same values."""
    scaled = t * np.float32(one)
    scaled = np.float32(0.0) if scaled != scaled else scaled
    lo, hi = np.float32(qmin), np.float32(qmax)
    c = lo if scaled < lo else scaled
    c = hi if c > hi else c
    return np.int32(np.rint(c))


def fx_texcoord32_in_range(t: Any, one: int) -> Any:
    """:func:`fx_texcoord32` of a float32 ``t`` known finite with ``t * one`` inside ``[qmin, qmax]``
    (:func:`affine_facts`): the NaN test and the clip change nothing there."""
    return np.int32(np.rint(t * np.float32(one)))


def affine_facts(inputs: dict[str, Any], model: Any) -> tuple[tuple[str, int, bool, bool, int], ...]:
    """Per component of each :class:`~ps14.inputs.Affine` t# input: (name, component,
    the frame's values are finite and within the coordinate limit, they are within the texcrd range
    ``[qmin, qmax] / one``, ``k``: where they are, texcrd's integers are within ``[-2^k, 2^k]``).
    ``f32((a + dx x) + dy y)`` is monotone in x and in y (each rounding is), so its extremes over
    the image are at the four corners: checking those proves the kernel's ``coord_limit32`` (and
    texcrd's clip and NaN test) the identity on every pixel, and bounds ``rint(t one)`` by the
    rounded extremes. The bound is kept as a power of two, so that a moving scene keeps its
    kernel (these facts are part of the source's cache key) while its ranges stay in a bucket.
    Kept in each input's ``memo``."""
    from ps14.inputs import Affine

    out: list[tuple[str, int, bool, bool, int]] = []
    for name in sorted(inputs):
        a = inputs[name]
        if not (name.startswith("t") and isinstance(a, Affine)):
            continue
        key = ("affine_facts", int(model.one), int(model.qmin), int(model.qmax))
        got = a.memo.get(key)
        if got is None:
            got = a.memo[key] = _component_facts(a, model)
        out += [(name, pos, low, high, bound) for pos, low, high, bound in got]
    return tuple(out)


def _component_facts(a: Any, model: Any) -> tuple[tuple[int, bool, bool, int], ...]:
    """:func:`affine_facts` of one Affine input, without its name."""
    from ps14.inputs import affine_at

    h, w = a.shape
    coef = a.coefficients
    xs = np.array([0.0, 0.0, w - 1.0, w - 1.0])[:, None]
    ys = np.array([0.0, h - 1.0, 0.0, h - 1.0])[:, None]
    with np.errstate(all="ignore"):
        corners = affine_at(coef[0], coef[1], coef[2], xs, ys).astype(np.float32).astype(np.float64)  # (4, 4)
    finite = np.all(np.isfinite(coef), axis=0) & np.all(np.isfinite(corners), axis=0)
    inside = finite & np.all(np.abs(corners) <= COORD_LIMIT, axis=0)
    scaled = corners * model.one
    texcrd = inside & np.all(scaled >= model.qmin, axis=0) & np.all(scaled <= model.qmax, axis=0)
    out = []
    for c in range(4):
        k = 0
        if texcrd[c]:
            # rint(t one) <= ceil(max |t one|) (the float32 product rounds monotonically too)
            top = int(math.ceil(float(np.max(np.abs(scaled[:, c])))))
            k = max(0, (top - 1).bit_length()) if top > 1 else 0
        out.append((c, bool(inside[c]), bool(texcrd[c]), k))
    return tuple(out)


def fx_coord32(q: Any, scale: int) -> Any:
    """``R200.coord`` (``fixed.fx_scaled``): ``q / scale`` in float32, exact for ``|q| < 2^24`` and a
    power-of-two ``scale`` (as the float64 quotient is)."""
    return np.float32(q) * np.float32(1.0 / scale)


def fx_output_byte32(q: Any, one: int, add: int, frac_bits: int) -> Any:
    """``fixed.fx_output_byte`` of an int32 register component; ``255 * one`` fits int32 for
    ``frac_bits <= 20``."""
    c = min(max(q, np.int32(0)), np.int32(one))
    return np.uint8(np.int32(np.int32(255 * c) + add) >> frac_bits)


def floor_div32(a: Any, b: Any, inv: Any) -> Any:
    """``floor(a / b)`` for int32 ``a`` exactly a float32 (here a register times a power of two),
    ``1 <= b < 2^24``, ``|a / b| <= 2^15`` and ``|a| + b < 2^31``, given ``inv = fl32(1 / b)`` (one
    division per cube read, shared by its two face coordinates): ``fl32(a inv)`` errs by at most
    ``|a / b| 2^-23 < 1``, so its floor is within one of the true floor, and one integer test each
    way corrects it (the cube addressing has ``|a / b| <= n 2^(F-1) <= 2^15``)."""
    k = np.int32(np.floor(np.float32(a) * inv))
    r = np.int32(a - np.int32(k * b))
    if r < 0:
        return np.int32(k - 1)
    return np.int32(k + 1) if r >= b else k


# ---------------------------------------------------------------------------------------------
# which jobs and stages get the narrow kernel
# ---------------------------------------------------------------------------------------------

def _pow2(n: int) -> bool:
    return n > 0 and n & (n - 1) == 0


def model_supported(model: Any) -> bool:
    """A fixed model whose registers, constants and scales the twins above cover."""
    if model.kind != "fixed" or not isinstance(model, fixed.R200):
        return False
    return (fits((model.qmin, model.qmax)) and abs(model.qmin) < F32_EXACT and model.qmax < F32_EXACT
            and _pow2(model.one) and model.frac_bits <= 12 and model.texcrd_clamp == "saturate"
            and _pow2(int(model.dependent_scale)) and int(model.dependent_scale) <= 2 ** 20)


def stage_supported(spec: ks.StageSpec) -> bool:
    """A stage :class:`NarrowSampleEmitter` samples in 32 bits: the fixed filter, point or
    bilinear, power-of-two sizes, 2-D wrap or clamp addressing (cubes clamp), texels of at most
    32 bits whose bilinear sums and divisions fit (see the emitter)."""
    if not spec.fixed or not (_pow2(spec.n0) and _pow2(spec.n1)) or spec.n0 > 256 or spec.n1 > 256:
        return False
    if spec.kind == "2d" and not {spec.mode_u, spec.mode_v} <= {0, 2}:
        return False
    if spec.kind == "cube" and spec.zero not in (0, 1):
        return False
    if spec.linear:
        if np.dtype(spec.dtype).itemsize > 4 and not spec.packed:
            return False
        if not 1 <= spec.sub_bits <= 8:
            return False
        k = 2 * spec.sub_bits
        sh_a = spec.frac_bits - k
        if sh_a >= 0:
            return False
        for d, _m, _sh in spec.dv:
            # |S| <= d 2^k: S + d 2^(-sh_a - 1), and that plus the divisor (the remainder test of
            # _floor_ratio), below 2^24: exact in float32
            if d < 1 or (d << k) + (d << (-sh_a - 1)) + (d << -sh_a) >= F32_EXACT:
                return False
    return True


def low_reciprocal(den: int) -> float:
    """The float32 nearest below ``(1 - 2^-24) / den`` (``den >= 8``): for an integer ``0 <= num
    < 2^24`` the product ``p = fl32(num r)`` is at most ``num / den`` (the exact product is at most
    ``x (1 - 2^-24)`` with ``x = num / den``, and rounding adds at most a factor ``1 + 2^-24``) and
    more than ``x - 1`` (``r`` is within a factor ``1 - 2^-22`` of ``1 / den`` and ``x < 2^21``), so
    ``floor(p)`` is ``floor(x)`` or one less, which the remainder test corrects upward alone."""
    assert den >= 8
    limit = (1 - Fraction(1, 1 << 24)) / den
    r = np.float32(1.0 / den)
    while Fraction(float(r)) > limit:
        r = np.nextafter(r, np.float32(0.0))
    return float(r)


def uses_pairs(spec: ks.StageSpec) -> bool:
    """Whether the 32-bit kernel reads a stage's bilinear taps two at a time from a
    :func:`pair_table`: a packed, bilinear stage (2-D wrap or clamp, or a cube face, which
    clamps)."""
    return spec.packed and spec.linear and spec.mode_u in (0, 2)


def pair_row(spec: ks.StageSpec) -> int:
    """Entries per texel row of a :func:`pair_table`: one per :func:`ps14.textures.taps.pair_slot`
    of the axis (wrap: n0; clamp: n0 + 1, from i0 = -1), in a row of ``n0`` or ``2 n0``: a power of
    two, so that row offsets are shifts (with n0 + 1 the chapter's kernel measured 4% slower:
    multiplies by 33 and 1056 in the cube addressing)."""
    return spec.n0 if spec.mode_u == 0 else 2 * spec.n0


def pair_table(spec: ks.StageSpec, words: np.ndarray) -> np.ndarray:
    """The horizontal tap pairs of a packed stage table (``words``: (faces * n1 * n0,) uint32, one
    texel each) as (faces * n1 * pair_row,) uint64, the left tap in the low half: one 64-bit load
    reads both taps of a row, whatever the addressing does at the edge. Entry s of a row holds the
    texels :func:`ps14.textures.taps.address` gives the pair ``s + lo``, ``s + lo + 1`` (the
    :func:`ps14.textures.taps.slot_range` of the axis; entries past its count are never read).

    Measured on the chapter (kernel alone, one thread): 16.2 -> 14.7 ms; the gathers read half
    as many elements."""
    n0 = spec.n0
    w = np.ascontiguousarray(words, dtype=np.uint32).reshape(-1, n0).astype(np.uint64)
    slots = np.arange(pair_row(spec)) + taps.slot_range(n0, spec.mode_u)[1]
    left, right = (w[:, taps.address(slots + d, n0, spec.mode_u)[0]] for d in (0, 1))
    return np.ascontiguousarray((left | (right << np.uint64(32))).reshape(-1))


def values_fit(job: Any) -> bool:
    """Whether the frame's constants, bump entries and initial registers are in the model's
    register range (what the 32-bit kernel assumes of them; the models quantise them so)."""
    lo, hi = job.model.qmin, job.model.qmax
    vals = [np.asarray(job.constants)] + [np.asarray(v) for v in job.bump.values()] + \
        [np.asarray(v) for v in job.initial.values()]
    return all(v.size == 0 or (np.issubdtype(v.dtype, np.integer) and int(v.min()) >= lo and int(v.max()) <= hi)
               for v in vals)


class NarrowSampleEmitter(ks.SampleEmitter):
    """:class:`kernel_sampling.SampleEmitter` in 32 bits, for a :func:`stage_supported` stage.

    Coordinates arrive as float32 (t# values, or ``q / scale`` of registers), or, for a cube, as
    the int32 registers ``q`` themselves. Every integer name is int32; a point-sampled table holds
    finished texels, in ``[-one, one]``, so it is read through int32 whatever its dtype.

    Texel coordinate of a linear axis (``axis_fixed``): the wide port computes
    ``t = floor(fl64(x n 2^F - 2^(F-1)))``. With ``n`` a power of two, ``X' = x n 2^F`` is exact
    in float32 as in float64, and ``fl64(X' - 2^(F-1))`` is exact unless ``|X'| < 2^-22``, where it
    rounds to ``-2^(F-1)`` exactly when ``-2^-46 <= X' < 0`` (half an ulp of 128 in float64, the
    tie to the even -128): so ``t = floor(X') - 2^(F-1)``, with ``floor(X')`` taken as 0 on that
    sliver. The +-LIM 2^F clamp of the port is inert (``|X'| <= 2^20 n 2^F < 2^39``). ``t`` may not
    fit int32, but its uses do not need it: under wrap, ``t >> F & (n-1)``, ``t + 1 ...`` and
    ``t & (2^F - 1)`` depend only on ``t mod n 2^F``, which is ``(X mod n 2^F) - 2^(F-1)``
    (``X - P floor(X / P)``, exact in float32); under clamp, ``X`` is clipped to +-2^24 first:
    taps beyond it clamp to the same texel either side, whose weights then sum to the same.

    Bilinear result: the shared coefficients and form of the fixed filter on int32 (``|S| <= d
    2^(2F) < 2^24``, and every coefficient and term of the form below twice that in magnitude),
    then ``floor(N / den)`` of ``taps.ratio_terms``, ``N = S + d 2^(-a-1)`` and ``den = d 2^-a``,
    numerator and divisor exact in float32 (below 2^24, checked by :func:`stage_supported`),
    computed by :meth:`_floor_ratio`.

    Cube face coordinate from registers: the wide port computes ``floor(((sc/ma + 1) / 2) 2^F n -
    2^(F-1))`` in float64 on ``sc = q_s / scale``, ``ma = |q_m| / scale``. Its true value is
    ``V = P q_s / |q_m| + P - 2^(F-1)`` with ``P = n 2^(F-1)``; V is an integer exactly when
    ``q_s/|q_m|`` is a dyadic ``j / P`` (n a power of two), and then every float64 step is exact;
    otherwise V is at least ``1 / |q_m| >= 2^-24`` from an integer while the float64 steps err by
    less than 2^-36 in all. So the floor is ``floor_div32(P q_s, |q_m|, 1 / |q_m|) + P - 2^(F-1)``, with
    ``|P q_s| + |q_m| < 2^31`` (the code generator checks it from the registers' bounds, with
    ``|q| / scale`` inside the coordinate limit 2^20 so that the port's limit is inert).
    """

    def __init__(self, spec: ks.StageSpec, prefix: str, tab: str, function: Callable[[Callable[..., Any]], str]):
        super().__init__(spec, prefix, tab, [], function)
        #: The kernel module's name of :func:`floor_div32`.
        self.floor_div = function(floor_div32)

    def put32(self, name: str, src: str) -> str:
        """An int32 local: ``np.int32(src)`` (exact: each caller's bound is in the class docstring)."""
        return self.put(name, f"np.int32({src})", "int32")

    def sample_float(self, u: str, v: str) -> list[str]:
        """A 2-D texld at float32 coordinates."""
        sp = self.spec
        return self.level32(None, sp.n0, sp.n1, sp.mode_u, sp.mode_v, u, v)

    def sample_cube_ints(self, x: str, y: str, z: str) -> list[str]:
        """A cube texld at int32 register coordinates (see the class docstring)."""
        sp = self.spec
        put = self.put32
        # cubegeom.face_terms on the registers: face selection on q orders as on q / scale, and
        # the register 0 is +0.0 as a coordinate (positive under either zero-sign rule). Its
        # results are within the registers' bounds (ma = |m|, sc and tc +-q): int32.
        terms = self.call(["face_", "sc_", "tc_", "ma_"], cubegeom.face_terms, [x, y, z, str(sp.tie), "0"],
                          ["int32"] * 4)
        face, sc, tc, ma = (put(name, t) for name, t in zip(("face", "sc", "tc", "ma"), terms, strict=True))
        if sp.linear:
            pf = sp.n0 << (sp.sub_bits - 1)
            off = pf - (1 << (sp.sub_bits - 1))
        else:
            pf = sp.n0 >> 1 if sp.n0 > 1 else 0
            off = pf
        fl = self.floor_div
        if sp.n0 == 1 and not sp.linear:
            # n = 1: floor((s + 1) / 2) is 0 for every s in [-1, 1) and 1 at s = 1; clamped to 0 anyway
            ts = [put("ti0", "0"), put("ti1", "0")]
        else:
            inv = self.put("inv", f"np.float32(1.0) / np.float32({ma})", "float32")  # inf at ma = 0: unused
            ts = [put(f"ti{a}", f"({fl}(np.int32({c} * {pf}), {ma}, {inv}) + {off}) if {ma} > 0 else np.int32({off})")
                  for a, c in enumerate((sc, tc))]
        return self._taps32(face, sp.n0, sp.n0, 2, 2, ts[0], ts[1])

    def _axis_t(self, ax: int, x: str, n: int, mode: int, scale: int, sub: int) -> str:
        """int32 ``t`` (mod ``n scale`` under wrap, clipped under clamp) of ``floor(x scale n - sub)``."""
        put = self.put
        xs = put(f"xs{ax}", f"{x} * np.float32({float(n * scale)})", "float32")
        fx = put(f"fx{ax}", f"np.float32(0.0) if ({xs} < 0 and {xs} >= np.float32({-(2.0 ** -46)!r})) "
                            f"else np.floor({xs})" if sub else f"np.floor({xs})", "float32")
        p = float(n * scale)
        if mode == 0:
            w = put(f"fw{ax}", f"{fx} - np.float32({p}) * np.floor({fx} * np.float32({1.0 / p!r}))", "float32")
        else:
            w = put(f"fw{ax}", f"min(max({fx}, np.float32({-2.0 ** 24})), np.float32({2.0 ** 24}))", "float32")
        return self.put32(f"lt{ax}", f"np.int32({w}) - {sub}")

    def level32(self, face: str | None, n0: int, n1: int, m0: int, m1: int, u: str, v: str) -> list[str]:
        sp = self.spec
        scale, sub = (1 << sp.sub_bits, 1 << (sp.sub_bits - 1)) if sp.linear else (1, 0)
        ts = [self._axis_t(a, x, n, mode, scale, sub) for a, (x, n, mode) in enumerate(((u, n0, m0), (v, n1, m1)))]
        return self._taps32(face, n0, n1, m0, m1, ts[0], ts[1])

    def _taps32(self, face: str | None, n0: int, n1: int, m0: int, m1: int, t0: str, t1: str) -> list[str]:
        """The taps and filter from int32 ``t`` per axis (texel index ``t >> F`` and fraction, or
        the index itself for point sampling); ``face``: a cube's face number. Addressing, the pair
        slots, the filter's coefficients and form and the rounding's numerator are the shared steps
        (:mod:`ps14.textures.taps`) on int32 operands, each result narrowed back to int32 (exact:
        tap indices are in range, the sums' bounds are in the class docstring)."""
        sp, put, tab = self.spec, self.put32, self.tab
        pairs = uses_pairs(sp)
        row = pair_row(sp) if pairs else n0
        base = None if face is None else put("base", f"{face} * {n1 * row}")

        def step(name: str, fn: Callable[..., Any], args: list[str], k: int | None = None) -> str:
            call = f"{self.function(fn)}({', '.join(args)})"
            return put(name, call if k is None else f"{call}[{k}]")

        def index(i: str, j: str) -> str:
            return f"{base} + {j} * {row} + {i}" if base is not None else f"{j} * {row} + {i}"

        if not sp.linear:
            i = step("pa0", taps.address, [t0, str(n0), str(m0)], 0)
            j = step("pa1", taps.address, [t1, str(n1), str(m1)], 0)
            k = put("pk", index(i, j))
            return [self.gather(f"r{c}", f"np.int32({tab}[{ks.ix(k)}, {c}])", "int32") for c in range(4)]
        one = 1 << sp.sub_bits
        axes = []
        for ax, (t, n, mode) in enumerate(((t0, n0, m0), (t1, n1, m1))):
            i0 = put(f"li{ax}", f"{t} >> {sp.sub_bits}")
            fr = put(f"lf{ax}", f"{t} & {one - 1}")
            i1 = put(f"lj{ax}", f"{i0} + 1")
            axes.append((i0, step(f"la{ax}", taps.address, [i0, str(n), str(mode)], 0),
                         step(f"lc{ax}", taps.address, [i1, str(n), str(mode)], 0), fr))
        (r0, i0, i1, fu), (_, j0, j1, fv) = axes
        names = ("00", "10", "01", "11")
        if pairs:
            # One 64-bit load per row of taps (pair_table, indexed by the pair's slot).
            lo = taps.slot_range(n0, m0)[1]
            slot = step("ls0", taps.pair_slot, [r0, str(n0), str(m0)]) if lo == 0 else \
                put("ls0", f"{self.function(taps.pair_slot)}({r0}, {n0}, {m0}) - {lo}")
            kk = [put(f"kp{r}", index(slot, jr)) for r, jr in enumerate((j0, j1))]
            # Both halves of one load (LLVM reads it once): the left tap low, the right tap high.
            words = []  # 00, 10, 01, 11
            for r, k in enumerate(kk):
                words += [self.gather(f"g0{r}", f"np.int32({tab}[{ks.ix(k)}] & np.uint64(0xFFFFFFFF))", "int32"),
                          self.gather(f"g1{r}", f"np.int32({tab}[{ks.ix(k)}] >> np.uint64(32))", "int32")]
        else:
            kk = [put(f"k{nm}", index(i, j)) for nm, (i, j) in zip(names, ((i0, j0), (i1, j0), (i0, j1), (i1, j1)),
                                                                   strict=True)]
            if sp.packed:
                words = [self.gather(f"g{nm}", f"np.int32({tab}[{ks.ix(k)}])", "int32")
                         for k, nm in zip(kk, names, strict=True)]
        k2 = 2 * sp.sub_bits
        res = []
        for c in range(4):
            if sp.packed:
                texel = [put(f"x{nm}_{c}", f"({words[t_]} >> {8 * c}) & 255") for t_, nm in enumerate(names)]
            else:
                texel = [self.gather(f"g{nm}_{c}", f"np.int32({tab}[{ks.ix(kk[t_])}, {c}])", "int32")
                         for t_, nm in enumerate(names)]
            wide = self.call([f"cw{k}_{c}" for k in range(4)], taps.fixed_coefficients, texel + [str(sp.sub_bits)],
                             ["int64"] * 4)
            cs = [put(f"c{k}_{c}", w) for k, w in enumerate(wide)]  # below 2 d 2^(2F) < 2^25 in magnitude
            s_ = step(f"S{c}", taps.fixed_form, cs + [fu, fv])
            d = sp.dv[c][0]
            num = step(f"N{c}", taps.ratio_terms, [s_, str(d), str(k2), str(sp.frac_bits)], 0)
            res.append(self._floor_ratio(c, num, int(taps.ratio_terms(0, d, k2, sp.frac_bits)[1])))
        return res

    def _floor_ratio(self, c: int, num: str, den: int) -> str:
        """``floor(num / den)`` in float32 without a division (``vdivps`` is slow): the
        product with the rounded reciprocal errs by less than 1 (relative error 2^-23 of a quotient
        below 2^12), so its floor is off by at most one, and the remainder ``num - q den`` --
        exact in float32, every term an integer below 2^24 (:func:`stage_supported`) -- says which
        way to correct it. A packed stage's numerator is never negative (raw unsigned texels):
        there the reciprocal rounded low (:func:`low_reciprocal`) leaves only the upward
        correction."""
        num = self.put(f"fn{c}", f"np.float32({num})", "float32")
        if self.spec.packed and den >= 8:
            q = self.put(f"fq{c}", f"np.floor({num} * np.float32({low_reciprocal(den)!r}))", "float32")
            rem = self.put(f"fr{c}", f"{num} - {q} * np.float32({float(den)})", "float32")
            return self.put32(f"r{c}", f"({q} + np.float32(1.0)) if {rem} >= np.float32({float(den)}) else {q}")
        q = self.put(f"fq{c}", f"np.floor({num} * np.float32({1.0 / den!r}))", "float32")
        rem = self.put(f"fr{c}", f"{num} - {q} * np.float32({float(den)})", "float32")
        return self.put32(f"r{c}", f"({q} - np.float32(1.0)) if {rem} < 0 else "
                                   f"(({q} + np.float32(1.0)) if {rem} >= np.float32({float(den)}) else {q})")
