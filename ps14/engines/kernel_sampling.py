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
    (``sampler.has_table_form``: 2-D or cube, no LOD needed, a format the model's filter takes
    in table form)."""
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
    fixed = model.filter_kind == "fixed"
    dv = tuple((int(tabs[2][0, c]), int(tabs[2][1, c]), int(tabs[2][2, c])) for c in range(4)) if fixed else ()
    return StageSpec(tex.kind, fixed, p[4] != 0, p[0], p[1], p[2], p[3], p[5], p[6], p[7], p[8], dv,
                     int(tabs[0].shape[0]), tabs[0].dtype.name, _packable(tabs[0], fixed, p[4] != 0))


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

    def sample(self, coords: list[str]) -> list[str]:
        sp = self.spec
        if sp.kind == "cube":
            face, s, t = self.select_face(*coords[:3])
            base = self.put("base", f"{face} * {sp.n0 * sp.n0}", "int64", self._n32)
            return self.level(base, sp.n0, sp.n0, 2, 2, s, t)
        return self.level(None, sp.n0, sp.n1, sp.mode_u, sp.mode_v, coords[0], coords[1])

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

    def _index(self, base: str | None, j: str, n0: int, i: str) -> str:
        return f"{base} + {j} * {n0} + {i}" if base is not None else f"{j} * {n0} + {i}"

    def level(self, base: str | None, n0: int, n1: int, m0: int, m1: int, u: str, v: str) -> list[str]:
        sp, put, tab, bo, n32 = self.spec, self.put, self.tab, self.border, self._n32
        i64 = "int64"
        if not sp.linear:
            # the point tap per axis, then one table row (the border row / colour where outside)
            idx = []
            for ax, (x, n, mode) in enumerate(((u, n0, m0), (v, n1, m1))):
                a, b = self.call([f"pa{ax}", f"pb{ax}"], taps.point_tap, [x, str(n), str(mode)], [i64, "bool"],
                                 [n32, None])
                idx.append((a, b if mode == taps.BORDER else "False"))
            (i, bi), (j, bj) = idx
            out = "False" if bi == "False" and bj == "False" else put("po", f"{bi} or {bj}", "bool")
            k = self._index(base, j, n0, i)
            if sp.fixed:
                k = put("pk", k if out == "False" else f"{sp.rows - 1} if {out} else {k}", i64, n32)
                return [self.gather(f"r{c}", f"np.int64({tab}[{ix(k)}, {c}])", i64, n32) for c in range(4)]
            k = put("pk", k, i64, n32)
            got = [put(f"h{c}", f"np.{sp.dtype}({self.gather(f'g{c}', f'{tab}[{ix(k)}, {c}]', 'float64')})", sp.dtype)
                   for c in range(4)]
            if out == "False":
                return got
            return [put(f"r{c}", f"{bo[c]} if {out} else {got[c]}", sp.dtype) for c in range(4)]
        axes = []
        for ax, (x, n, mode) in enumerate(((u, n0, m0), (v, n1, m1))):
            results = [f"la{ax}", f"lb{ax}", f"lc{ax}", f"ld{ax}", f"lf{ax}"]
            if sp.fixed:
                got = self.call(results, taps.fixed_taps, [x, str(n), str(mode), str(sp.sub_bits)],
                                [i64, "bool", i64, "bool", i64], [n32, None, n32, None, n32])
            else:
                got = self.call(results, taps.float_taps, [x, str(n), str(mode)], [i64, "bool", i64, "bool", "float64"],
                                [n32, None, n32, None, None])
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
                (s_,) = self.call([f"S{c}"], taps.fixed_form, cs + [fu, fv], [i64])
                d, m, sh = sp.dv[c]
                num, den = self.call([f"N{c}", f"D{c}"], taps.ratio_terms, [s_, str(d), str(2 * sp.sub_bits),
                                                                             str(sp.frac_bits)], [i64, i64])
                # the division by the constant denominator, or its proved multiply-shift (TableForm.magic)
                res.append(put(f"r{c}", f"{num} // {den}" if m == 0 else f"({num} * {m}) >> {sh}", i64, n32))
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
