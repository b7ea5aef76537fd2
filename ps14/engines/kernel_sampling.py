"""The fused compiled kernel's texture reads.

The per-pixel steps are written once, in :mod:`ps14.textures.taps` (addressing, the taps and
weights of an axis) and :mod:`ps14.textures.cubegeom` (face selection), and run on arrays in the
numpy sampler; :class:`SampleEmitter` writes a texld as calls of those same functions (numba
compiles them with ``clip``/``select`` bound to scalar twins and inlines them), the texel-table
reads (the lines the kernel runs in gather loops of their own) and the filter arithmetic, every
branch on a per-stage constant taken at generation time. The tables and constants come from the
sampler's public table form (``sampler.table_form``), so they are its tables by construction;
``tests/test_compiled.py`` checks the written-out texld against ``sampler.sample`` for random
textures, formats and sampler states. (The conversions around a texld are the models' own
primitives, ``NumberModel.kernel_call``; the kernel calls them compiled.)

Coordinates reaching the samplers are finite (``common.texture_coords`` maps NaN to 0 and limits
them to +-2**20).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from ps14.textures import cubegeom, sampler, taps

#: Address modes as integer codes (the kernel switches on them at run time, so one kernel serves
#: every sampler state).
MODE_CODES: dict[str, int] = taps.MODE_CODES
#: Cube tie rules and zero-sign rules as codes (the shared face selection's, :mod:`ps14.textures.cubegeom`).
TIE_CODES: dict[str, int] = cubegeom.TIE_CODES
ZERO_CODES: dict[str, int] = cubegeom.ZERO_CODES
#: How :func:`ps14.engines.compiled.scalar_kernel` compiles this module's functions: no Python
#: zero-division checks (every divisor here is a texture size, a divisor D >= 1 or a tested
#: non-zero value), which lets LLVM inline the taps into the kernel.
NUMBA_OPTIONS: dict[str, Any] = {"error_model": "numpy"}


# ---------------------------------------------------------------------------------------------
# what a stage hands the kernel (the sampler's table form)
# ---------------------------------------------------------------------------------------------

def effective_state(tex: Any, state: Any) -> Any:
    """The sampler state ``sampler.sample`` uses: the stage's, else the texture's default."""
    return tex.sampler if state is None else state


def stage_supported(tex: Any, state: Any, model: Any) -> bool:
    """Whether the fused kernel samples this stage: where the sampler has a table form
    (``sampler.has_table_form``: 2-D or cube, any mip chain and LOD state, a format the model's
    filter takes in table form)."""
    return sampler.has_table_form(tex, model, effective_state(tex, state))


def stage_params(tex: Any, state: Any, model: Any) -> np.ndarray:
    """The int64 parameter vector of a stage: n_u, n_v, mode_u, mode_v, linear, F, frac_bits, tie,
    zero sign (the kernel reads them at run time)."""
    st = effective_state(tex, state)
    form = sampler.table_form(tex, model, st)
    return np.array([*form.sizes, *form.modes, int(form.linear), form.sub_bits, form.frac_bits,
                     TIE_CODES[st.cube_tie], ZERO_CODES[st.cube_zero_sign]], dtype=np.int64)


def stage_tables(tex: Any, state: Any, model: Any) -> tuple[np.ndarray, ...]:
    """The arrays of a stage, the sampler's own (``sampler.table_form``): fixed: (table, raw
    border, (3, 4) divisors and division magic); float: (texel values in the model dtype, border)."""
    form = sampler.table_form(tex, model, effective_state(tex, state))
    if form.kind == "fixed":
        return form.table, form.border, np.ascontiguousarray(np.concatenate([form.divisors[None, :], form.magic]))
    return form.table, form.border


__all__ = ["MODE_CODES", "TIE_CODES", "ZERO_CODES", "stage_supported", "stage_params", "stage_tables",
           "StageSpec", "stage_spec", "kernel_tables", "SampleEmitter"]


# ---------------------------------------------------------------------------------------------
# a texld in the fused kernel, specialised per stage
# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class StageSpec:
    """What is fixed per bound stage in a frame, as compile-time constants of the fused kernel:
    the parameters of :func:`stage_params` and the divisors and division magic of
    :func:`stage_tables` (``dv``: per channel ``(D, m, sh)``), the table's row count and dtype.
    Texel data and the border colour stay run-time arguments.

    ``packed``: the kernel reads the table as one uint32 per texel (:func:`kernel_tables`; raw
    8-bit channels, little-endian, so channel c is bits 8c..8c+7): one load per bilinear tap
    instead of four."""

    kind: str
    fixed: bool
    linear: bool
    n0: int
    n1: int
    mode_u: int
    mode_v: int
    sub_bits: int
    frac_bits: int
    tie: int
    zero: int
    dv: tuple[tuple[int, int, int], ...]
    rows: int
    dtype: str
    packed: bool = False
    #: The LOD state (``sampler.MipChain``, the table form's): with ``mips.lod`` the texld
    #: computes a LOD per pixel and reads the level(s) it picks. ``dvk``: per denominator exponent
    #: k the shift e and per channel ``(D, m, sh)`` of the fixed filter's rounding: its
    #: denominator is ``D 2^e``, divided as ``(num >> e) // D`` or ``((num >> e) m) >> sh``
    #: (``sampler.TableForm.ratios``).
    mips: sampler.MipChain = sampler.MipChain()
    dvk: tuple[tuple[int, int, tuple[tuple[int, int, int], ...]], ...] = ()
    #: A fixed model's float format (``sampler.TableForm.unit_float``): ``fixed`` is False (the
    #: float filter, in float64) and the kernel converts the result by the model's
    #: ``from_unit_float``.
    unit_float: bool = False


def _packable(tab: np.ndarray, fixed: bool, linear: bool) -> bool:
    """Whether the kernel reads ``tab`` packed (see :attr:`StageSpec.packed`): the raw 8-bit
    unsigned texels of the fixed bilinear filter."""
    return fixed and linear and tab.dtype == np.uint8 and tab.ndim == 2 and tab.shape[1] == 4


def stage_spec(tex: Any, state: Any, model: Any, tables: tuple[np.ndarray, ...] | None = None) -> StageSpec:
    """The :class:`StageSpec` of a stage (``tables``: :func:`stage_tables`, computed if not given),
    kept in the texture's cache."""
    key = ("kernel_stage_spec", model, effective_state(tex, state))
    got: StageSpec = sampler.memo(tex, key, lambda: _stage_spec(tex, state, model, tables))
    return got


def _stage_spec(tex: Any, state: Any, model: Any, tables: tuple[np.ndarray, ...] | None) -> StageSpec:
    p = [int(v) for v in stage_params(tex, state, model)]
    tabs = stage_tables(tex, state, model) if tables is None else tables
    form = sampler.table_form(tex, model, effective_state(tex, state))
    fixed = form.kind == "fixed"
    dv = tuple((int(tabs[2][0, c]), int(tabs[2][1, c]), int(tabs[2][2, c])) for c in range(4)) if fixed else ()
    dvk = tuple((k, e, tuple((int(form.divisors[c]), int(mg[0, c]), int(mg[1, c])) for c in range(4)))
                for k, e, mg in form.ratios)
    # one table word per texel only where every tap reads four bytes of it (both filters bilinear)
    linear = p[4] != 0
    packed = _packable(tabs[0], fixed, linear) and (not form.mips.lod or form.mips.min_linear)
    return StageSpec(tex.kind, fixed, linear, p[0], p[1], p[2], p[3], p[5], p[6], p[7], p[8], dv,
                     int(tabs[0].shape[0]), tabs[0].dtype.name, packed, form.mips, dvk, form.unit_float)


def kernel_tables(spec: StageSpec, tables: tuple[np.ndarray, ...]) -> tuple[np.ndarray, np.ndarray]:
    """The (texel table, border) arguments of a stage as the fused kernel reads them: the
    :func:`stage_tables` arrays, the table as (rows,) uint32 when ``spec.packed`` (a view when
    the data is 4-byte aligned, else an aligned copy), a float32 table widened to float64."""
    tab = tables[0]
    if not spec.fixed and tab.dtype == np.float32:
        # Widened exactly: the kernel keeps gathered texels in float64 scratch until the
        # arithmetic rounds them back (exactly), so a float64 table saves a conversion per load.
        tab = tab.astype(np.float64)
    if spec.packed:
        tab = np.ascontiguousarray(tab)
        if tab.ctypes.data % 4:
            tab = tab.copy()  # numpy's allocations are aligned; a view into a byte buffer may not be
        tab = tab.view("<u4").reshape(tab.shape[0])
    return tab, tables[1]


def ix(k: str) -> str:
    """A table index as the kernel writes it: unsigned, so numba adds no negative-index
    wraparound (the indices are in [0, rows) by construction, see :class:`SampleEmitter`)."""
    return f"np.uint64({k})"


class SampleEmitter:
    """Source lines of one texld of a :class:`StageSpec`: calls of the sampler's shared steps
    (``function`` names them in the kernel module), the table reads and the filter, every branch
    on a per-stage constant taken at generation time. Names start with ``prefix``; ``tab`` is the
    table argument (:func:`kernel_tables`), ``border`` the names of the four border values
    (hoisted out of the loop: int64 for the fixed filter, the model dtype for the float one).

    Every name gets its numpy dtype in ``types``, and the lines that read the texel table
    (``name = tab[k]`` and nothing else: the *gathers*) are listed in ``gathers``: the fused
    kernel runs gathers in loops of their own, so that the arithmetic around them vectorizes.
    Indices reaching a gather are in range by construction (addressing clamps, wraps or
    mirrors them, and a border tap reads a clamped texel whose value is then replaced)."""

    def __init__(self, spec: StageSpec, prefix: str, tab: str, border: list[str],
                 function: Callable[[Callable[..., Any]], str]):
        self.spec, self.p, self.tab, self.border = spec, prefix, tab, border
        #: The kernel module's name of a shared step (``compiled.Emitter.function``).
        self.function = function
        self.lines: list[str] = []
        self.types: dict[str, str] = {}
        self.gathers: set[str] = set()
        #: int64 names whose values fit 32 bits (``compiled.Emitter.narrow``), bound by bound:
        #: tap addresses and table indices lie in [0, rows) and face numbers in [0, 6); fixed
        #: weight fractions in [0, 2^F); a fixed result
        #: round(S 2^b / (D 2^(2F))) with |S| <= D 2^(2F) (|texel| <= D, the weights sum to
        #: 2^(2F)) lies in [-2^b, 2^b]; texels are the table's own integer dtype.
        self.narrow: dict[str, str] = {}
        small = spec.rows < 2 ** 31 and 2 * spec.sub_bits <= 30 and spec.frac_bits <= 29
        self._n32 = "int32" if small else None

    def put(self, name: str, src: str, dtype: str, narrow: str | None = None) -> str:
        full = f"{self.p}{name}"
        self.lines.append(f"{full} = {src}")
        self.types[full] = dtype
        if narrow is not None:
            self.narrow[full] = narrow
        return full

    def gather(self, name: str, src: str, dtype: str, narrow: str | None = None) -> str:
        full = self.put(name, src, dtype, narrow)
        self.gathers.add(full)
        return full

    def _texel_narrow(self) -> str | None:
        """How a texel of the (unpacked) fixed table fits 32 bits, by its dtype."""
        dt = np.dtype(self.spec.dtype)
        if dt.kind == "u" and dt.itemsize == 4:
            return "uint32"
        return "int32" if dt.kind in "iu" and dt.itemsize <= 4 else None

    def sample(self, coords: list[str], lod: str | None = None) -> list[str]:
        """The four results of a texld at ``coords`` (three names); a stage with a LOD
        (``spec.mips.lod``) reads the level(s) that ``lod`` (a float64 name or literal, the
        :meth:`quad_lod` of its quad) picks, see :meth:`sample_lod`."""
        sp = self.spec
        if sp.mips.lod:
            assert lod is not None
            return self.sample_lod(coords, lod)
        if sp.kind == "cube":
            face, s, t = self.select_face(*coords[:3])
            base = self.put("base", f"{face} * {sp.n0 * sp.n0}", "int64", self._n32)
            return self.level(base, sp.n0, sp.n0, 2, 2, s, t)
        return self.level(None, sp.n0, sp.n1, sp.mode_u, sp.mode_v, coords[0], coords[1])

    # -- the LOD and the mip levels ----------------------------------------------------------------
    def quad_lod(self, tl: list[str], tr: list[str], bl: list[str]) -> str:
        """The LOD of a pixel's quad from the coordinates (two for a 2-D map, three for a cube) of
        its top-left, top-right and bottom-left pixels: :func:`ps14.textures.taps.quad_lod`, a
        cube's three projected onto the top-left pixel's face first
        (:func:`ps14.textures.cubegeom.face_project`), as ``sampler.compute_lod``."""
        sp = self.spec
        f64 = "float64"
        if sp.kind == "cube":
            face = self.call(["qface", "qsc", "qtc", "qma"], cubegeom.face_terms, [*tl[:3], str(sp.tie), str(sp.zero)],
                             ["int64", f64, f64, f64], ["int32", None, None, None])[0]
            pts = [self.call([f"q{k}s", f"q{k}t"], cubegeom.face_project, [face, *p[:3]], [f64, f64])
                   for k, p in enumerate((tl, tr, bl))]
            n_u = n_v = float(sp.n0)
        else:
            pts = [p[:2] for p in (tl, tr, bl)]
            n_u, n_v = float(sp.n0), float(sp.n1)
        args = [x for p in pts for x in (*p, "0.0")] + [repr(n_u), repr(n_v), "0.0", repr(float(sp.mips.bias))]
        return self.call(["lod"], taps.quad_lod, args, [f64])[0]

    def sample_lod(self, coords: list[str], lod: str) -> list[str]:
        """A texld at the float64 LOD ``lod``: the filter by ``taps.minified`` (both filters and a
        select where min and mag differ), the level(s) by the mip filter (``taps.clamp_lod``,
        ``mip_nearest``, ``mip_pair``), each level's taps at its run-time sizes and first row
        (``level_at``), the mip blend (``taps.fixed_blend`` of the fixed sums, ``taps.lerp`` of
        float values) and the fixed filter's one rounding -- ``sampler._run``'s steps."""
        sp = self.spec
        i64, f64 = "int64", "float64"
        face = s = t = None
        if sp.kind == "cube":
            face, s, t = self.select_face(*coords[:3])
            u, v = s, t
        else:
            u, v = coords[0], coords[1]
        (clamped,) = self.call(["lc"], taps.clamp_lod, [lod, str(sp.mips.lo), str(sp.mips.hi)], [f64])
        g = None
        if sp.mips.mip == 0:
            lv = ["0"]
        elif sp.mips.mip == 1:
            lv = self.call(["l0"], taps.mip_nearest, [clamped, "0"], [i64], [self._n32])
        else:
            l0, l1, g = self.call(["l0", "l1", "lg"], taps.mip_pair, [clamped, str(sp.mips.hi)], [i64, i64, f64],
                                  [self._n32, self._n32, None])
            lv = [l0, l1]
        filters = [sp.linear] if sp.linear == sp.mips.min_linear else [False, True]
        results: dict[bool, list[str]] = {}
        prefix = self.p
        for lin in filters:
            per_level = []
            for k, lvl in enumerate(lv):
                self.p = f"{prefix}{'b' if lin else 'p'}{k}"
                per_level.append(self.level_at(lvl, lin, face, u, v))
            self.p = f"{prefix}{'b' if lin else 'p'}"
            results[lin] = self._blend(per_level, g, lin)
        self.p = prefix
        if len(filters) == 1:
            return results[filters[0]]
        (mn,) = self.call(["mn"], taps.minified, [lod], ["bool"])
        lin_where = mn if sp.mips.min_linear else f"not {mn}"
        dt = i64 if sp.fixed else sp.dtype
        return [self.put(f"r{c}", f"{results[True][c]} if {lin_where} else {results[False][c]}", dt,
                         self._n32 if sp.fixed else None) for c in range(4)]

    def level_at(self, lvl: str, linear: bool, face: str | None, u: str, v: str) -> list[str]:
        """The unfinished filter result at the level ``lvl`` (a name or literal, in range): its
        sizes ``max(1, n >> lvl)`` (``Texture``'s chain) and first row as run-time values, then
        the taps of :meth:`point` or :meth:`bilinear`."""
        sp, put, n32 = self.spec, self.put, self._n32
        i64 = "int64"
        levels = sp.mips.levels
        if lvl.isdigit():
            nu, nv, first = (str(x) for x in levels[int(lvl)])
        else:
            nu = put("nu", f"max({sp.n0} >> {lvl}, 1)", i64, n32)
            nv = nu if sp.kind == "cube" else put("nv", f"max({sp.n1} >> {lvl}, 1)", i64, n32)
            chain = "0"
            for k in range(len(levels) - 1, 0, -1):
                chain = f"({levels[k][2]} if {lvl} == {k} else {chain})"
            first = put("first", chain, i64, n32)
        if face is None:
            base = first
            m0, m1 = sp.mode_u, sp.mode_v
        else:
            base = put("base", f"{first} + {face} * ({nu} * {nu})", i64, n32)
            m0 = m1 = 2
        if linear:
            return self.bilinear(base, nu, nv, m0, m1, u, v)
        return self.point(base, nu, nv, m0, m1, u, v, finished=False)

    def _blend(self, per_level: list[list[str]], g: str | None, linear: bool) -> list[str]:
        """The mip blend of two levels' unfinished results (or the one level's), then the fixed
        filter's rounding with the denominator exponent k of the filter and blend."""
        sp = self.spec
        res = per_level[0]
        if g is not None:
            a, b = per_level
            if sp.fixed:
                (gi,) = self.call(["gi"], taps.mip_weight, [g, str(sp.mips.lod_bits)], ["int64"], [self._n32])
                res = [self.call([f"m{c}"], taps.fixed_blend, [a[c], b[c], gi, str(sp.mips.lod_bits)], ["int64"])[0]
                       for c in range(4)]
            else:
                dt = f"np.{sp.dtype}"
                w1 = self.put("mw1", f"{dt}({g})", sp.dtype)
                w0 = self.put("mw0", f"{dt}(1.0) - {w1}", sp.dtype)
                res = [self.call([f"m{c}"], taps.lerp, [a[c], b[c], w0, w1], [sp.dtype])[0] for c in range(4)]
        if not sp.fixed:
            return res
        k = (2 * sp.sub_bits if linear else 0) + (sp.mips.lod_bits if g is not None else 0)
        e, dv = next((e, dv) for kk, e, dv in sp.dvk if kk == k)
        return [self.ratio(res[c], c, k, dv[c], e) for c in range(4)]

    def ratio(self, s_: str, c: int, k: int, dv: tuple[int, int, int], shift: int | None = None) -> str:
        """The fixed filter's one rounding of channel ``c``'s exact sum ``s_`` with denominator
        ``D 2^k``: :func:`ps14.textures.taps.ratio_terms`, then the division by its constant
        denominator or its proved multiply-shift (``sampler.TableForm.magic``); with ``shift``
        e (``sampler.TableForm.ratios``) the denominator's power of two ``2^e`` goes first, as a
        shift (floor division in two exact steps), and ``m, sh`` are for the rest."""
        d, m, sh = dv
        num, den = self.call([f"N{c}", f"D{c}"], taps.ratio_terms, [s_, str(d), str(k), str(self.spec.frac_bits)],
                             ["int64", "int64"])
        if shift is not None:
            num = self.put(f"Q{c}", f"{num} >> {shift}", "int64")
            den = str(d)
        return self.put(f"r{c}", f"{num} // {den}" if m == 0 else f"({num} * {m}) >> {sh}", "int64", self._n32)

    def call(self, names: list[str], fn: Callable[..., Any], args: list[str], dtypes: list[str],
             narrow: list[str | None] | None = None) -> list[str]:
        """One line calling the shared step ``fn`` (compiled by numba, which inlines it) on
        ``args``, its results bound to the new locals ``names`` of ``dtypes``."""
        full = [f"{self.p}{n}" for n in names]
        self.lines.append(f"{', '.join(full)} = {self.function(fn)}({', '.join(args)})")
        for k, (name, dtype) in enumerate(zip(full, dtypes, strict=True)):
            self.types[name] = dtype
            if narrow is not None and narrow[k] is not None:
                self.narrow[name] = narrow[k]  # type: ignore[assignment]
        return full

    def select_face(self, x: str, y: str, z: str) -> tuple[str, str, str]:
        """:func:`ps14.textures.cubegeom.face_coords` under the stage's rules: (face, s, t)."""
        sp = self.spec
        face, s, t = self.call(["face", "fs", "ft"], cubegeom.face_coords, [x, y, z, str(sp.tie), str(sp.zero)],
                               ["int64", "float64", "float64"], ["int32", None, None])
        return face, s, t

    def level(self, base: str | None, n0: int, n1: int, m0: int, m1: int, u: str, v: str) -> list[str]:
        """The finished result of a stage without a LOD at level 0 (``base``: a cube face's first
        row): a point tap of the finished table, or the bilinear filter and its rounding."""
        sp = self.spec
        if not sp.linear:
            return self.point(base, n0, n1, m0, m1, u, v, finished=True)
        res = self.bilinear(base, n0, n1, m0, m1, u, v)
        if not sp.fixed:
            return res
        return [self.ratio(res[c], c, 2 * sp.sub_bits, sp.dv[c]) for c in range(4)]

    def _pow2(self, ax: int, n: Any) -> list[str]:
        """The ``pow2`` argument of an addressing step at a run-time size ``n`` (a level's) of axis
        ``ax``: "1" where level 0's size is a power of two (then every level's is), else none."""
        n0 = self.spec.n0 if ax == 0 or self.spec.kind == "cube" else self.spec.n1
        return ["1"] if isinstance(n, str) and not n.isdigit() and n0 & (n0 - 1) == 0 else []

    def _index(self, base: str | None, j: str, n0: Any, i: str) -> str:
        return f"{base} + {j} * {n0} + {i}" if base is not None else f"{j} * {n0} + {i}"

    def point(self, base: str | None, n0: Any, n1: Any, m0: int, m1: int, u: str, v: str,
              finished: bool) -> list[str]:
        """The point tap per axis, then one table row. Fixed: ``finished`` reads the finished q
        of the table without a LOD (the border row where outside), else the raw texel (the raw
        border where outside), whose rounding follows; float: the value (the border where outside)."""
        sp, put, tab, bo, n32 = self.spec, self.put, self.tab, self.border, self._n32
        i64 = "int64"
        idx = []
        for ax, (x, n, mode) in enumerate(((u, n0, m0), (v, n1, m1))):
            a, b = self.call([f"pa{ax}", f"pb{ax}"], taps.point_tap, [x, str(n), str(mode), *self._pow2(ax, n)],
                             [i64, "bool"], [n32, None])
            idx.append((a, b if mode == taps.BORDER else "False"))
        (i, bi), (j, bj) = idx
        out = "False" if bi == "False" and bj == "False" else put("po", f"{bi} or {bj}", "bool")
        k = self._index(base, j, n0, i)
        if sp.fixed and finished:
            k = put("pk", k if out == "False" else f"{sp.rows - 1} if {out} else {k}", i64, n32)
            return [self.gather(f"r{c}", f"np.int64({tab}[{ix(k)}, {c}])", i64, n32) for c in range(4)]
        k = put("pk", k, i64, n32)
        if sp.fixed:
            got = [self.gather(f"g{c}", f"np.int64({tab}[{ix(k)}, {c}])", i64, self._texel_narrow()) for c in range(4)]
            if out == "False":
                return got
            return [put(f"h{c}", f"{bo[c]} if {out} else {got[c]}", i64, n32) for c in range(4)]
        got = [put(f"h{c}", f"np.{sp.dtype}({self.gather(f'g{c}', f'{tab}[{ix(k)}, {c}]', 'float64')})", sp.dtype)
               for c in range(4)]
        if out == "False":
            return got
        return [put(f"r{c}", f"{bo[c]} if {out} else {got[c]}", sp.dtype) for c in range(4)]

    def bilinear(self, base: str | None, n0: Any, n1: Any, m0: int, m1: int, u: str, v: str) -> list[str]:
        """The four bilinear taps and their sum: fixed, the exact integer ``S`` per channel
        (denominator ``D 2^(2F)``, rounded by the caller); float, the lerped values."""
        sp, put, tab, bo, n32 = self.spec, self.put, self.tab, self.border, self._n32
        i64 = "int64"
        axes = []
        for ax, (x, n, mode) in enumerate(((u, n0, m0), (v, n1, m1))):
            results = [f"la{ax}", f"lb{ax}", f"lc{ax}", f"ld{ax}", f"lf{ax}"]
            if sp.fixed:
                got = self.call(results, taps.fixed_taps, [x, str(n), str(mode), str(sp.sub_bits), *self._pow2(ax, n)],
                                [i64, "bool", i64, "bool", i64], [n32, None, n32, None, n32])
            else:
                got = self.call(results, taps.float_taps, [x, str(n), str(mode), *self._pow2(ax, n)],
                                [i64, "bool", i64, "bool", "float64"], [n32, None, n32, None, None])
            if mode != taps.BORDER:  # no tap is outside (the step's flags are the constant False)
                got[1] = got[3] = "False"
            axes.append(got)
        (i0, bi0, i1, bi1, fu), (j0, bj0, j1, bj1, fv) = axes

        def either(a: str, b: str, name: str) -> str:
            if a == "False" and b == "False":
                return "False"
            if a == "False" or b == "False":
                return a if b == "False" else b
            return put(name, f"{a} or {b}", "bool")

        outs = [either(bi0, bj0, "o00"), either(bi1, bj0, "o10"), either(bi0, bj1, "o01"), either(bi1, bj1, "o11")]
        ks = [put(f"k{nm}", self._index(base, j, n0, i), i64, n32)
              for nm, (i, j) in zip(("00", "10", "01", "11"), ((i0, j0), (i1, j0), (i0, j1), (i1, j1)), strict=True)]
        names = ("00", "10", "01", "11")
        res = []
        if sp.fixed:
            if sp.packed:
                words = [self.gather(f"g{nm}", f"np.int64({tab}[{ix(k)}])", i64, "uint32")
                         for k, nm in zip(ks, names, strict=True)]
            for c in range(4):
                texel: list[str] = []
                for t_, (k, o) in enumerate(zip(ks, outs, strict=True)):
                    if sp.packed:
                        tx = f"(({words[t_]} >> {8 * c}) & 255)"
                    else:
                        tx = self.gather(f"g{names[t_]}_{c}", f"np.int64({tab}[{ix(k)}, {c}])", i64,
                                         self._texel_narrow())
                    texel.append(f"({bo[c]} if {o} else {tx})" if o != "False" else tx)
                cs = self.call([f"c0_{c}", f"c1_{c}", f"c2_{c}", f"c3_{c}"], taps.fixed_coefficients,
                               texel + [str(sp.sub_bits)], [i64] * 4)
                res += self.call([f"S{c}"], taps.fixed_form, cs + [fu, fv], [i64])
            return res
        dt = f"np.{sp.dtype}"
        wu1, wv1 = put("wu1", f"{dt}({fu})", sp.dtype), put("wv1", f"{dt}({fv})", sp.dtype)
        wu0, wv0 = put("wu0", f"{dt}(1.0) - {wu1}", sp.dtype), put("wv0", f"{dt}(1.0) - {wv1}", sp.dtype)
        for c in range(4):
            tv: list[str] = []
            for k, o, nm in zip(ks, outs, names, strict=True):
                g = self.gather(f"g{nm}_{c}", f"{tab}[{ix(k)}, {c}]", "float64")
                g = put(f"h{nm}_{c}", f"{dt}({g})", sp.dtype)
                tv.append(put(f"t{nm}_{c}", f"{bo[c]} if {o} else {g}", sp.dtype) if o != "False" else g)
            (r0,) = self.call([f"u{c}"], taps.lerp, [tv[0], tv[1], wu0, wu1], [sp.dtype])
            (r1,) = self.call([f"v{c}"], taps.lerp, [tv[2], tv[3], wu0, wu1], [sp.dtype])
            res += self.call([f"r{c}"], taps.lerp, [r0, r1, wv0, wv1], [sp.dtype])
        return res
