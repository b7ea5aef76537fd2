"""The compiled engine: each run of arithmetic steps becomes one fused numba kernel, run over row
bands on every core (:func:`run_bands`).

How a kernel is made
--------------------
Nothing here restates a semantic. The code generator runs the *same* step code as the numpy
engine (:func:`ps14.engines.common.arith_value`, :func:`~ps14.engines.common.write_dest`, the
opcode bodies of :mod:`ps14.isa`, the model's ``override`` bodies and ``at_phase``) on one symbolic
pixel: the registers are numpy object arrays of :class:`Expr` and the "model" is a :class:`Tracer`
whose primitives (``lift``, ``mul``, ``add``, ``finish``, ``source`` ...) emit one line of Python
each: a call of the model's *shared primitive* (``NumberModel.kernel_call``: the module-level
function that the model's numpy methods call too, e.g. :func:`ps14.models.fixed.fx_finish`) with
the constants the model binds it with. The lines form the body of a loop over a band of pixels;
numba compiles the shared primitives themselves with ``clip``/``select`` bound to scalar twins of
``np.clip``/``np.where`` (:data:`SCALAR_TWINS`, tested equal on NaN and signed zeros).

Float models: ``fastmath=False`` (numba then never contracts ``a*b + c`` into an FMA, LLVM's
default without fast-math flags) and every constant arrives typed in the model dtype, so a float32
kernel rounds to float32 after each operation exactly as numpy does.

What runs where
---------------
A plan is cut at its texture steps into *segments*: maximal runs of arithmetic steps and the phase
marker, each one kernel. Texture steps (texld, texcrd, texkill, texdepth) between them run through
the numpy engine's :func:`ps14.engines.vector.run_step` on the same tile state (so sampling is the
numpy sampler, bit for bit). Tiles are large (:data:`MIN_TILE` pixels) because a kernel uses every
core on a tile.

With ``job.skip_dead`` a kernel stores only the components live after its segment
(:mod:`ps14.analysis`); LLVM then drops every computation that feeds nothing else, and dead texld/
texcrd are skipped. Otherwise every written component is stored (``Result.raw`` complete).

The fused kernel
----------------
When the model and every live texture stage allow it (:func:`fusable`), the whole plan -- inputs,
texture steps sampled in-kernel by :mod:`ps14.engines.kernel_sampling`, arithmetic, output -- is one
kernel over the frame (:func:`fused_source`). A stage with a mip chain reads the level(s) its LOD
picks; the LOD of a frame with 2x2 quads (``Job.quads``) comes from the coordinates of the quad's
top-left, top-right and bottom-left pixels (``sampler.compute_lod``'s shared steps), which the
pixel reads as *neighbour reads* (:attr:`Emitter.neighbours`): the kernel then runs row pairs, each
loop over a block of pixels in the even row and then in the odd one, the scratch slab holding both
rows' values, so a neighbour read in a later loop finds its quad's values there (bands start on
even rows, :func:`run_bands` ``align=2``). The neighbour reads and what is computed from them
alone (the LOD and the levels: the same for a quad's four pixels) run in *quad loops*, once per
quad (:func:`_blocked_body`). Level sizes and first rows are run-time values of the one table of
all levels (``sampler.TableForm``); the taps' addressing takes them with a power-of-two hint
(``taps.address``), and a mip-blended fixed result divides by its denominator's power of two
first, so that the rest has a proved multiply-shift (``TableForm.ratios``).

The kernel's body is cut into loops that LLVM vectorizes (:func:`_blocked_body`): per row and
block of :data:`BLOCK` pixels, an arithmetic loop, then a loop of the texel-table reads whose
indices it computed (a table read at a computed
index keeps the loop around it from vectorizing unless it is alone with the slab), then the
arithmetic using those texels, and so on; the output arrays are written by loops of their own.
Values crossing loops live in a scratch slab on the stack (one per kernel call,
:func:`ps14.engines.kernel_hints.stack_slab`), each in a slot at a constant offset. What makes the
loops vectorize (each found with LLVM's ``-pass-remarks-missed=loop-vectorize``):

- the slab is stack memory, which LLVM knows no texel table aliases: a gather loop then needs no
  run-time alias checks, which it cannot make for reads at computed indices ("cannot identify
  array bounds"), and vectorizes with ``vpgatherdd`` (1.13x on the chapter);

- per-pixel arrays are read and written through flat views at ``4 (y W + x) + c`` with an unsigned
  ``x``: no negative-index wraparound (whose select hides the stride), and a constant component
  stride (with the arrays' run-time strides LLVM versions the loop on a unit stride, which never
  holds, and runs the scalar copy; nor can it tell a pixel's four stores apart);
- one scratch allocation, slots ordered so that a loop stores only below the slots it loads
  (constant, "forward" distances: no run-time alias checks, no "backward dependence");
- ``error_model="numpy"``: no ZeroDivisionError branches (every division is guarded or by a
  non-zero constant);
- integers with a proved 32-bit range (:attr:`Emitter.narrow`: weights, indices, texel results,
  coordinates) are re-narrowed when read from scratch, so LLVM multiplies them with one vpmuldq.

For a fixed-point model the twins of :mod:`ps14.engines.kernel_narrow` cover (r200), the kernel
runs in 32-bit lanes: each integer call goes to its int32 twin where the bounds of its operands
(:attr:`Emitter.ranges`) prove every value it makes fits, t# values and coordinates stay float32,
sampling goes through :class:`~ps14.engines.kernel_narrow.NarrowSampleEmitter`, and the scratch
slab holds 4-byte slots: LLVM sizes a loop's vectors by the widest type it loads or stores, so a
512-bit vector then holds 16 pixels instead of 8 (1.4x on the chapter; 1.2x more from proving
over the frame that Affine t# components need no coordinate limit or texcrd clip,
``kernel_narrow.affine_facts``, part of the source cache key). A step the twins do not
cover (a projective divide, mirror addressing, a cube at t# coordinates, a stage with a LOD ...)
makes the whole job use the wide kernel (:class:`_Wide`); ``KernelSettings(lanes=64)`` asks for it.

The kernel also asks LLVM for 512-bit vectors on AVX-512 CPUs (a per-function attribute,
:mod:`ps14.engines.kernel_hints`; numba's process-wide target stays as it is): 1.3x on the chapter.

Caching
-------
Kernels are cached in-process by (model, generated source) and on disk in ``$PS14_KERNEL_CACHE``
(default ``~/.cache/ps14/kernels``): the generated source is written there as a module named by its
hash. A fused kernel's machine code is kept there as an object file of its own, which a later
process links with llvmlite in milliseconds (:mod:`ps14.engines.native`: numba's own cache would
cost its seconds-long first-use set-up); segment kernels use numba's ``cache=True``.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.util
import os
import re
import sys
import tempfile
import threading
import types
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ps14 import isa
from ps14.analysis import slot_instructions
from ps14.engines import common
from ps14.engines.common import (
    COORD_LIMIT,
    EngineOutput,
    MachineState,
    SymbolicModel,
    arith_value,
    output_registers,
    run_slot,
    write_dest,
)
from ps14.engines.kernel_settings import DEFAULT as DEFAULT_SETTINGS
from ps14.engines.kernel_settings import KernelSettings
from ps14.inputs import Affine, affine_at
from ps14.job import Job
from ps14.models import base as model_base
from ps14.models.base import NumberModel
from ps14.program import ArithStep, PhaseStep, Step, TexStep
from ps14.textures import sampler

#: Whether numba (the optional ``compiled`` extra) is installed, found without importing it:
#: numba is imported only to compile a kernel or run a segment kernel; a fused kernel whose object
#: file is in the kernel cache runs without it (importing numba alone takes most of a second).
HAVE_NUMBA = importlib.util.find_spec("numba") is not None


def _numba() -> Any:
    """numba, imported on first need."""
    import numba

    return numba

#: Smallest tile of the compiled engine: a kernel call over bands costs thread starts, so tiles are
#: much larger than the numpy engine's cache-sized ones (the tile never changes a result).
MIN_TILE = 1 << 16
#: Bumped when generated modules change meaning, so stale disk-cache entries are never loaded.
KERNEL_FORMAT = 10
#: A segment kernel's signature: its registers, constants, colours, bump matrices and pixel band.
SEGMENT_SIGNATURE = "kernel(R, C, V0, V1, B, P0, P1)"
#: Frames of fewer pixels run on the calling thread (:func:`run_bands`): a thread's start costs
#: more than such a frame's share.
PARALLEL_PIXELS = 1 << 14


def _sources_digest() -> str:
    """A digest of the modules whose functions generated kernels call: numba's disk cache keeps
    the callees' machine code inside a kernel's, so a change to them must change the kernel source
    (its cache key) too."""
    here = Path(__file__).resolve().parent
    textures = here.parent / "textures"
    files = [here / "kernel_sampling.py", here / "kernel_narrow.py", here / "kernel_hints.py", here / "common.py",
             textures / "cubegeom.py", textures / "taps.py", *sorted((here.parent / "models").glob("*.py"))]
    h = hashlib.sha256()
    for f in files:
        try:
            h.update(f.read_bytes())
        except OSError:  # pragma: no cover - an installed package without sources
            h.update(f.name.encode())
    return h.hexdigest()[:16]


SOURCES_DIGEST = _sources_digest()


def available() -> bool:
    """True when numba is installed (the compiled engine can run)."""
    return HAVE_NUMBA


# ---------------------------------------------------------------------------------------------
# scalar twins of the elementwise helpers, and the shared primitives compiled for one pixel
# ---------------------------------------------------------------------------------------------

def _clip_scalar(x: Any, lo: Any, hi: Any) -> Any:
    # numpy 2's np.clip: the lower bound replaces only x < lo, the upper only x > hi, so NaN and an
    # in-range -0.0 pass through unchanged (tests/test_compiled.py checks it against np.clip).
    t = lo if x < lo else x
    return hi if t > hi else t


def _select_scalar(c: Any, a: Any, b: Any) -> Any:
    return a if c else b


#: The helpers of ps14.models.base and what replaces them in compiled code.
SCALAR_TWINS: dict[Callable[..., Any], Callable[..., Any]] = {
    model_base.clip: _clip_scalar,
    model_base.select: _select_scalar,
}
_JITTED: dict[Callable[..., Any], Any] = {}
_LOCK = threading.RLock()


def _scalar_namespace(module: str) -> dict[str, Any]:
    """The globals of the scalar clones of ``module``'s functions: a real (synthetic) module, so
    that numba's disk cache can find it again by name in a later process."""
    name = "ps14_scalar__" + module.replace(".", "__")
    mod = sys.modules.get(name)
    if mod is None:
        mod = types.ModuleType(name, f"scalar clones of {module}'s shared primitives (ps14.engines.compiled)")
        sys.modules[name] = mod
        src = sys.modules[module].__dict__
        mod.__dict__.update({k: v for k, v in src.items() if not k.startswith("__")})
    return mod.__dict__


def scalar_kernel(fn: Callable[..., Any]) -> Any:
    """A shared primitive compiled by numba for scalars: the same code object, with the helpers it
    (or any plain function it calls) names bound to their scalar twins."""
    with _LOCK:
        got = _JITTED.get(fn)
        if got is not None:
            return got
        twin = SCALAR_TWINS.get(fn)
        if twin is not None:
            # Inlined in numba's IR, before LLVM sees the caller: a call left for LLVM's inliner
            # keeps the loop around it from vectorizing (the float32 chapter's cube face selection,
            # written with select: 1.9x slower as a call).
            jitted = _numba().njit(inline="always")(twin)
        else:
            env = _scalar_namespace(fn.__module__)
            for name in fn.__code__.co_names:
                value = env.get(name)
                if isinstance(value, types.FunctionType) and (value in SCALAR_TWINS
                                                              or value.__module__.startswith("ps14.")):
                    env[name] = scalar_kernel(value)
            clone = types.FunctionType(fn.__code__, env, fn.__name__, fn.__defaults__, fn.__closure__)
            # A module may ask for numba options (kernel_sampling: error_model="numpy", since its
            # divisors are never zero and Python's zero-division checks keep LLVM from inlining).
            jitted = _numba().njit(**getattr(sys.modules[fn.__module__], "NUMBA_OPTIONS", {}))(clone)
        _JITTED[fn] = jitted
        return jitted


def shared(module: str, name: str) -> Any:
    """``scalar_kernel`` of ``module.name`` (what a generated kernel module imports)."""
    __import__(module)
    return scalar_kernel(getattr(sys.modules[module], name))


# ---------------------------------------------------------------------------------------------
# symbolic pixel: expressions, the emitter, the tracing model
# ---------------------------------------------------------------------------------------------

class Expr:
    """A per-pixel value in generated code: a local variable name or a constant's name."""

    __slots__ = ("code",)

    def __init__(self, code: str):
        self.code = code

    def __repr__(self) -> str:
        return self.code


class Load(Expr):
    """A register component read from an array the first time it is used (its load line is
    emitted then, so a kernel reads only what its segment uses). ``dtype``: the value's numpy
    dtype name (:attr:`Emitter.types`); ``hoist``: a per-frame value, loaded in the prologue."""

    __slots__ = ("_em", "_src", "_name", "_hoist")

    def __init__(self, em: Emitter, name: str, src: str, dtype: str | None = None, hoist: bool = False,
                 bounds: tuple[int, int] | None = None):
        super().__init__("")
        self._em, self._src = em, src
        self._name, self._hoist = name, hoist
        if dtype is not None:
            em.types[name] = dtype
        if bounds is not None:
            em.ranges[name] = bounds

    def __getattribute__(self, attr: str) -> Any:
        if attr == "code":
            if not object.__getattribute__(self, "_src"):
                return object.__getattribute__(self, "_name")
            em, src, name = (object.__getattribute__(self, k) for k in ("_em", "_src", "_name"))
            (em.prologue if object.__getattribute__(self, "_hoist") else em.lines).append(f"{name} = {src}")
            self._src = ""
            return name
        return object.__getattribute__(self, attr)


class Emitter:
    """Collects the lines of a loop body and the module-level names they use."""

    def __init__(self, model: NumberModel):
        self.model = model
        self.lines: list[str] = []
        self.imports: dict[tuple[str, str], str] = {}
        self.consts: dict[str, str] = {}
        #: Lines run once per kernel call, before the pixel loop (per-frame values).
        self.prologue: list[str] = []
        #: The numpy dtype name of each local a line defines, where known (what a value that
        #: crosses between the blocked loops of a fused kernel is kept in, see _blocked_body).
        self.types: dict[str, str] = {}
        #: Locals defined by texel-table reads (the lines the fused kernel runs in gather loops).
        self.gathers: set[str] = set()
        #: Integer locals whose values provably fit a narrower type ("int32" or "uint32"), each
        #: with the bound proved where it is recorded: read back from the fused kernel's scratch
        #: through that type, so LLVM knows the range again (_emit_blocked).
        self.narrow: dict[str, str] = {}
        #: 32-bit lanes (:mod:`ps14.engines.kernel_narrow`): integer calls go to their narrow
        #: twins where :attr:`ranges` proves them exact, and crossing values live in 32-bit slots.
        self.lanes32 = False
        #: Proved bounds (lo, hi) of integer locals (what decides narrow twins in lanes32 mode).
        self.ranges: dict[str, tuple[int, int]] = {}
        #: Locals that read another pixel's value of a local: name -> (which, local) with which
        #: 0, 1, 2 the top-left, top-right and bottom-left pixel of the pixel's 2x2 quad (the
        #: coordinates a LOD is computed from; the fused kernel then runs row pairs, _blocked_body).
        self.neighbours: dict[str, tuple[int, str]] = {}
        self._n = 0

    def fresh(self, prefix: str = "v") -> str:
        self._n += 1
        return f"{prefix}{self._n}"

    def function(self, fn: Callable[..., Any]) -> str:
        key = (fn.__module__, fn.__qualname__)
        if key not in self.imports:
            self.imports[key] = f"F{len(self.imports)}"
        return self.imports[key]

    def literal(self, value: Any) -> str:
        """Source text of a constant argument: ints and bools as literals, floats as typed globals."""
        if isinstance(value, (bool, np.bool_)):
            return repr(bool(value))
        if isinstance(value, (int, np.integer)):
            return repr(int(value))
        if isinstance(value, (float, np.floating)):
            dtype = np.asarray(value).dtype if isinstance(value, np.floating) else np.dtype(np.float64)
            text = f"np.{dtype.name}(float.fromhex({float(value).hex()!r}))"
            for name, existing in self.consts.items():
                if existing == text:
                    return name
            name = f"K{len(self.consts)}"
            self.consts[name] = text
            return name
        raise TypeError(f"cannot emit constant {value!r}")

    def value(self, x: Any) -> str:
        """An operand: an expression, or a number in the model's dtype (e.g. at_phase's zero)."""
        if isinstance(x, Expr):
            return x.code
        return self.literal(self.model.dtype.type(x))

    def value_type(self, x: Any) -> str | None:
        """The dtype name of an operand (None when unknown)."""
        if isinstance(x, Expr):
            return self.types.get(x.code)
        return self.model.dtype.name

    def bounds(self, x: Any) -> tuple[int, int] | None:
        """The proved bounds of an integer operand (a literal's own value), None if unknown."""
        if isinstance(x, Expr):
            return self.ranges.get(x.code)
        if isinstance(x, (bool, np.bool_)) or not float(x).is_integer():
            return None
        return int(x), int(x)

    def call(self, fn: Callable[..., Any], args: Sequence[Any], extra: Sequence[Any]) -> Expr:
        if self.lanes32:
            return self._call32(fn, args, extra)
        name = self.fresh()
        text = ", ".join([self.value(a) for a in args] + [self.literal(e) for e in extra])
        self.lines.append(f"{name} = {self.function(fn)}({text})")
        dtype = _result_type(fn, [self.value_type(a) for a in args], extra)
        if dtype is not None:
            self.types[name] = dtype
        return Expr(name)


    def _call32(self, fn: Callable[..., Any], args: Sequence[Any], extra: Sequence[Any]) -> Expr:
        """:meth:`call` with 32-bit lanes: the narrow twin when every value the call makes is proved
        to fit int32 (``kernel_narrow.interval``), else the primitive itself on the sign-extended
        operands (exact in int64 as ever), its result narrowed again when its bounds allow."""
        from ps14.engines import kernel_narrow as kn

        name = self.fresh()
        text = ", ".join([self.value(a) for a in args] + [self.literal(e) for e in extra])
        ivs = [self.bounds(a) for a in args]
        known = all(iv is not None for iv in ivs)
        got = kn.interval(fn, ivs, tuple(extra)) if known else None  # type: ignore[arg-type]
        if got is None and fn is kn.fixed.fx_finish:  # clamped whatever its operand
            got = kn.interval(fn, [(0, 0)], tuple(extra))
            got = None if got is None else (got[0], False)
        twin = kn.twin_of(fn, ivs, tuple(extra)) if known else None  # type: ignore[arg-type]
        if got is not None and twin is not None and got[1] and all(kn.fits(iv) for iv in ivs) and kn.fits(got[0]):
            targs = ", ".join([self.value(a) for a in args] + [self.literal(e) for e in twin[1]])
            self.lines.append(f"{name} = {self.function(twin[0])}({targs})")
            self.types[name], self.ranges[name] = "int32", got[0]
            return Expr(name)
        if fn is model_base.select and len(args) == 3 and ivs[1] is not None and ivs[2] is not None:
            lo, hi = min(ivs[1][0], ivs[2][0]), max(ivs[1][1], ivs[2][1])
            wide = any(self.value_type(a) not in ("int32", None) for a in args[1:])
            self.lines.append(f"{name} = {'np.int32(' if not wide else '('}{self.function(fn)}({text}))")
            self.types[name], self.ranges[name] = ("int64" if wide else "int32"), (lo, hi)
            return Expr(name)
        types = [("int64" if t == "int32" else t) for t in (self.value_type(a) for a in args)]
        dtype = _result_type(fn, types, extra)
        bound = got[0] if got is not None else None
        if dtype is not None and np.issubdtype(np.dtype(dtype), np.integer) and bound is not None and kn.fits(bound):
            self.lines.append(f"{name} = np.int32({self.function(fn)}({text}))")
            self.types[name], self.ranges[name] = "int32", bound
            return Expr(name)
        self.lines.append(f"{name} = {self.function(fn)}({text})")
        if dtype is not None:
            self.types[name] = dtype
        if bound is not None:
            self.ranges[name] = bound
        return Expr(name)


def _result_type(fn: Callable[..., Any], types: Sequence[str | None], extra: Sequence[Any]) -> str | None:
    """The dtype of a shared primitive's result for operands of ``types``, found by running the
    primitive on one-element arrays (its numpy form: array promotion is numba's scalar promotion
    for these bodies, which the engines' bit-exactness tests depend on anyway); None if unknown."""
    if any(t is None for t in types):
        return None
    try:
        with np.errstate(all="ignore"):
            got = fn(*[np.ones(1, dtype=t) for t in types], *extra)
    except Exception:  # noqa: BLE001 - a primitive that does not run on arrays: type unknown
        return None
    return got.dtype.name if isinstance(got, np.ndarray) else None


class Tracer(SymbolicModel):
    """A stand-in number model whose primitives emit code instead of computing.

    Every primitive maps elementwise over object arrays (numpy broadcasting does the shapes, as
    for real values) and emits ``fn(args, *extra)`` with ``fn, extra = model.kernel_call(...)``.
    """

    def __init__(self, model: NumberModel, em: Emitter):
        self.model, self.em = model, em

    def _apply(self, name: str, values: Sequence[Any], static: tuple[Any, ...] = ()) -> Any:
        fn, extra = self.model.kernel_call(name, *static)
        ufunc = np.frompyfunc(lambda *a: self.em.call(fn, a, extra), len(values), 1)
        return ufunc(*values)



# ---------------------------------------------------------------------------------------------
# segments and kernel source
# ---------------------------------------------------------------------------------------------

@dataclass(frozen=True)
class Segment:
    """Steps ``start`` to ``stop`` of a plan: arithmetic and phase steps (one kernel) or one texture step."""

    start: int
    stop: int
    kernel: bool


def segments(steps: Sequence[Step]) -> list[Segment]:
    out: list[Segment] = []
    i = 0
    while i < len(steps):
        if isinstance(steps[i], TexStep):
            out.append(Segment(i, i + 1, False))
            i += 1
            continue
        j = i
        while j < len(steps) and not isinstance(steps[j], TexStep):
            j += 1
        out.append(Segment(i, j, True))
        i = j
    return out


def kernel_source(job: Job, seg: Segment) -> str:
    """The Python source of one segment's kernel module (deterministic: the cache key)."""
    model = job.model
    em = Emitter(model)
    tracer: Any = Tracer(model, em)
    r = np.empty((6, 4), dtype=object)
    for i in range(6):
        for c in range(4):
            r[i, c] = Load(em, f"r{i}_{c}", f"R[{i}, p, {c}]")
    consts = np.empty((8, 4), dtype=object)
    for i in range(8):
        for c in range(4):
            consts[i, c] = Load(em, f"c{i}_{c}", f"C[{i}, {c}]")
    colors: list[Any] = []
    for j in range(2):
        v = np.empty(4, dtype=object)
        for c in range(4):
            v[c] = Load(em, f"u{j}_{c}", f"V{j}[p, {c}]")
        colors.append(v)
    bump: dict[int, tuple[Any, Any, Any, Any]] = {
        s: (Load(em, f"b{s}_0", f"B[{s}, 0]"), Load(em, f"b{s}_1", f"B[{s}, 1]"), Load(em, f"b{s}_2", f"B[{s}, 2]"),
            Load(em, f"b{s}_3", f"B[{s}, 3]")) for s in range(6)}
    state = MachineState(r=r, t=[None] * 6, v=colors, c=consts, killed=np.zeros((), dtype=bool), bump=bump)
    live = job.analysis if job.skip_dead else None
    written: set[tuple[int, int]] = set()
    for step in job.plan.steps[seg.start:seg.stop]:
        if isinstance(step, ArithStep):
            instrs = slot_instructions(step, live)
            values = [arith_value(tracer, ins, state) for ins in instrs]
            for ins, value in zip(instrs, values, strict=True):
                assert ins.dest is not None
                write_dest(state.r[ins.dest.reg.index], ins.dest, value)
                written |= {(ins.dest.reg.index, c) for c in ins.dest.components}
        elif isinstance(step, PhaseStep):
            before = list(state.r[:, 3])
            state.r[:, 3] = tracer.at_phase(state.r[:, 3])
            written |= {(i, 3) for i in range(6) if state.r[i, 3] is not before[i]}
    keep = written if live is None else written & live.live_after[seg.stop - 1]
    stores = [f"R[{i}, p, {c}] = {em.value(state.r[i, c])}" for i, c in sorted(keep)]
    body = em.lines + stores
    head = [f"# ps14 compiled kernel, format {KERNEL_FORMAT}, sources {SOURCES_DIGEST}, model {model!r}",
            "import numpy as np",
            "import numba", "from ps14.engines.compiled import shared", ""]
    head += [f"{alias} = shared({mod!r}, {qual!r})" for (mod, qual), alias in em.imports.items()]
    head += [f"{name} = {text}" for name, text in em.consts.items()]
    loop = ["", "", "@numba.njit(fastmath=False, cache=True, nogil=True)",
            f"def {SEGMENT_SIGNATURE}:", "    for p in range(P0, P1):"]
    loop += [f"        {line}" for line in body] or ["        pass"]
    return "\n".join(head + loop) + "\n"


# ---------------------------------------------------------------------------------------------
# the fused kernel: one kernel over the frame's row bands, every step of the plan in one loop body
# ---------------------------------------------------------------------------------------------

#: The model methods the fused kernel takes to be R200's or FloatModel's own. It reaches their
#: primitives through ``NumberModel.kernel_call`` (:data:`FUSED_PRIMITIVES`), so a subclass that
#: overrides one of these methods and not its primitive computes on numpy what the kernel does not;
#: ``from_unit_float`` it writes as ``texcoord`` (R200's rule) and ``output_bytes`` as the byte of
#: ``output``.
FUSED_CONVERSIONS = ("texcoord", "color", "coord", "to_float", "from_unit_float", "output", "output_bytes",
                     "negative")
#: The conversion primitives (``kernel_call`` names) the fused kernel calls on 64-bit lanes and
#: whose 32-bit twins (:mod:`ps14.engines.kernel_narrow`) are R200's rules: a model keeps the kernel
#: while these are its base class's functions (their constants are the model's own fields).
FUSED_PRIMITIVES = ("texcoord", "color", "coord", "to_float", "output_byte", "negative")


def model_fusable(model: NumberModel) -> bool:
    """Whether the fused kernel runs ``model``: an :class:`~ps14.models.fixed.R200` or
    :class:`~ps14.models.float.FloatModel`, or a subclass whose :data:`FUSED_CONVERSIONS` and
    :data:`FUSED_PRIMITIVES` are that class's (its arithmetic, constants, bump matrix and phase
    rule may be its own: the kernel traces those through the model). SwiftShader's model has
    conversions and texel rules of its own."""
    from ps14.models.fixed import R200
    from ps14.models.float import FloatModel

    for base in (R200, FloatModel):
        if isinstance(model, base):
            own: Any = base.kernel_call  # the base class's table of primitives, on this model's fields
            return (all(getattr(type(model), name) is getattr(base, name) for name in FUSED_CONVERSIONS)
                    and all(model.kernel_call(name)[0] is own(model, name)[0] for name in FUSED_PRIMITIVES))
    return False


def fusable(job: Job) -> bool:
    """Whether the whole plan runs as one fused kernel (:func:`fused_source`).

    The model must be one the kernel's conversions are right for (:func:`model_fusable`), and
    every live texld stage one the in-kernel sampler handles
    (:func:`kernel_sampling.stage_supported`: the model's filter in table form). Everything else
    runs segment by segment.
    """
    from ps14.engines import kernel_sampling as ks

    model = job.model
    if not model_fusable(model):
        return False
    live = job.analysis if job.skip_dead else None
    for step in job.plan.steps:
        if isinstance(step, TexStep) and step.op == "texld":
            ins = step.instr
            assert ins.dest is not None
            if live is not None and live.dead(ins):
                continue
            tex, state = job.textures[ins.dest.reg.index]
            if not ks.stage_supported(tex, state, model):
                return False
    return True


def _live_stages(job: Job) -> list[int]:
    """Texture stages a live texld samples, in stage order (the fused kernel's texture arguments)."""
    live = job.analysis if job.skip_dead else None
    out: set[int] = set()
    for step in job.plan.steps:
        if isinstance(step, TexStep) and step.op == "texld":
            ins = step.instr
            assert ins.dest is not None
            if live is None or not live.dead(ins):
                out.add(ins.dest.reg.index)
    return sorted(out)


class _FusedTracer:
    """Emits the non-arithmetic steps of the fused kernel: calls of the shared steps of the
    sampler and of the models' conversions (``NumberModel.kernel_call``; the arithmetic goes
    through :class:`Tracer`)."""

    def __init__(self, job: Job, em: Emitter):
        from ps14.engines import kernel_narrow as kn
        from ps14.engines import kernel_sampling as ks

        self.job, self.em, self.ks, self.kn = job, em, ks, kn
        self.model: Any = job.model
        self.fixed = self.model.kind == "fixed"
        self.dt = self.model.dtype.name
        #: 32-bit lanes (``em.lanes32``): t# and coordinates float32, integers int32; a step the
        #: narrow kernel does not cover raises :class:`_Wide` (the caller makes the wide kernel).
        self.lanes32 = em.lanes32
        m = self.model
        #: t# components proved finite and inside the coordinate limit over the frame, and those
        #: also inside the texcrd range (``kernel_narrow.affine_facts``, lanes32), by local name.
        #: And for the latter the bound 2^k of their texcrd integers.
        self.inside: set[str] = set()
        self.texcrd_inside: dict[str, int] = {}
        if self.lanes32:
            for name, c, inside, texcrd, k in kn.affine_facts(job.inputs, m):
                if inside:
                    self.inside.add(f"{name}_{c}")
                if texcrd:
                    self.texcrd_inside[f"{name}_{c}"] = 1 << k
        #: Locals that are such a t# component passed through (coords of them, lanes32), with
        #: the bound of their texcrd integers.
        self.texcrd_ok: dict[str, int] = {}
        #: Bounds of a register component and of a texel result (lanes32).
        self.reg_bounds = (int(getattr(m, "qmin", 0)), int(getattr(m, "qmax", 0)))
        self.texel_bounds = (-int(getattr(m, "one", 0)), int(getattr(m, "one", 0)))
        self.hoisted: set[int] = set()
        #: The pixel's texkill and texdepth results so far (source text: a local or a constant).
        self.kill, self.dep = "False", "1.0"

    def call(self, fn: Callable[..., Any], args: Sequence[Any], extra: Sequence[Any] = (),
             dtype: str = "float64", bounds: tuple[int, int] | None = None) -> Expr:
        """``fn(args, extra)`` as a new local of ``dtype`` (args are expressions or numbers, extra
        constants); ``bounds``: its proved integer bounds."""
        name = self.em.fresh()
        text = ", ".join([self.em.value(a) for a in args] + [self.em.literal(e) for e in extra])
        self.em.lines.append(f"{name} = {self.em.function(fn)}({text})")
        self.em.types[name] = dtype
        if bounds is not None:
            self.em.ranges[name] = bounds
        return Expr(name)

    def model_call(self, name: str, args: Sequence[Any], dtype: str,
                   bounds: tuple[int, int] | None = None) -> Expr:
        """The model's own primitive for step ``name`` (``kernel_call``: a conversion or test) on
        ``args``, as a new local of ``dtype``."""
        fn, extra = self.model.kernel_call(name)
        return self.call(fn, args, extra, dtype, bounds)

    def cast(self, x: Expr, dtype: str) -> Expr:
        name = self.em.fresh()
        self.em.lines.append(f"{name} = np.{dtype}({x.code})")
        self.em.types[name] = dtype
        return Expr(name)

    # inputs ------------------------------------------------------------------------------------
    def flat(self, arg: str) -> str:
        """A flat view of a per-pixel (h, w, 4) argument (C-contiguous, see _fused_arrays), read at
        ``q4 + c``: with run-time strides LLVM versions a vectorized loop on the stride being 1,
        which it never is here, and runs the scalar copy."""
        if f"{arg}F = " not in "\n".join(self.em.prologue):
            self.em.prologue.append(f"{arg}F = {arg}.reshape({arg}.size)")
        return f"{arg}F"

    def t_input(self, i: int, c: int) -> Load:
        em = self.em
        if isinstance(self.job.inputs[f"t{i}"], Affine):
            # The coefficients are per-frame values (prologue); common.affine_at fixes the order
            # of the float64 operations, the same as the numpy engine's evaluation of the tile.
            # (A per-frame column table of affine_columns, one float64 add per pixel, measured
            # 0.71x: LLVM then vectorised the main loop 8 pixels wide instead of 16.)
            em.prologue += [f"A{i}_{c}_{k} = T{i}[{k}, {c}]" for k in range(3)]
            value = f"{em.function(affine_at)}(A{i}_{c}_0, A{i}_{c}_1, A{i}_{c}_2, xf, yf)"
        else:
            value = f"{self.flat(f'T{i}')}[q4 + np.uint64({c})]"
        # common.texcoord_input: the float32 interpolant (with 32-bit lanes kept so, made finite
        # where it becomes a coordinate), widened and made finite
        if self.lanes32:
            return Load(em, f"t{i}_{c}", f"np.float32({value})", "float32")
        return Load(em, f"t{i}_{c}", f"{em.function(common.finite_coord)}(np.float64(np.float32({value})))", "float64")

    def v_input(self, j: int, c: int) -> Load:
        em, m = self.em, self.model
        if isinstance(self.job.inputs[f"v{j}"], Affine):
            raw = f"{em.function(affine_at)}(V{j}[0, {c}], V{j}[1, {c}], V{j}[2, {c}], xf, yf)"
        else:
            raw = f"np.float64({self.flat(f'V{j}')}[q4 + np.uint64({c})])"
        fn, extra = m.kernel_call("color")
        if not self.fixed:
            raw = f"np.{self.dt}({raw})"  # a float model's colours arrive in its dtype
        call = f"{em.function(fn)}({', '.join([raw] + [em.literal(e) for e in extra])})"
        if not self.fixed:
            return Load(em, f"u{j}_{c}", call, self.dt)
        if self.lanes32:  # a colour is in [0, one]
            return Load(em, f"u{j}_{c}", f"np.int32({call})", "int32", bounds=(0, int(m.one)))
        if m.frac_bits <= 30:
            em.narrow[f"u{j}_{c}"] = "int32"
        return Load(em, f"u{j}_{c}", call, "int64")

    # texture coordinates, texcrd, texkill, texdepth -------------------------------------------
    def coords(self, state: MachineState, src: Any) -> list[Expr]:
        """``common.texture_coords`` of one pixel: three float64 expressions."""
        raw = state.file(src.reg.file)[src.reg.index]
        third = 3 if src.swizzle == isa.SEL_XYW else 2
        need = [0, 1, third] + ([2] if src.modifier == "dz" else [3] if src.modifier == "dw" else [])
        xs: dict[int, Expr] = {}
        for c in dict.fromkeys(need):
            if src.reg.file == "t":
                xs[c] = raw[c]
            elif self.lanes32:
                xs[c] = self._coord32(raw[c])
            elif self.fixed:
                xs[c] = self.model_call("coord", [raw[c]], "float64")
            else:
                xs[c] = self.cast(raw[c], "float64")
        xyz = [xs[0], xs[1], xs[third]]
        if self.lanes32:
            if src.modifier in ("dz", "dw"):
                raise _Wide("a projective divide (_dz, _dw) is float64 by the model")
            out = []
            for e in xyz:
                # t# components whose frame is inside the limit need no limit (affine_facts)
                name = object.__getattribute__(e, "_name") if isinstance(e, Load) else None
                if name in self.inside:
                    if name in self.texcrd_inside:
                        self.texcrd_ok[e.code] = self.texcrd_inside[name]
                    out.append(e)
                else:
                    out.append(self.call(self.kn.coord_limit32, [e], (), "float32"))
            return out
        # common.texture_coords: t# (finite at input, t_input) and fixed-point registers need no
        # limit, except after a divide (only a fixed-point register's quotient stays small).
        finite = src.reg.file == "t" or self.fixed
        if src.modifier in ("dz", "dw"):
            d = xs[2] if src.modifier == "dz" else xs[3]
            xyz = [self.call(common.divide, [xyz[0], d]), self.call(common.divide, [xyz[1], d]),
                   Expr(self.em.literal(1.0))]
            finite = src.reg.file == "r" and self.fixed
        return xyz if finite else [self.call(common.finite_coord, [e]) for e in xyz]

    def _coord32(self, q: Any) -> Expr:
        """``fx_coord32`` of a register component, after checking its bounds allow it."""
        m, kn = self.model, self.kn
        iv = self.em.bounds(q)
        scale = int(m.dependent_scale)
        if iv is None or max(-iv[0], iv[1]) >= kn.F32_EXACT or max(-iv[0], iv[1]) > COORD_LIMIT * scale:
            raise _Wide("a dependent coordinate beyond the float32-exact range")
        return self.call(kn.fx_coord32, [q], [scale], "float32")

    def texcoord(self, e: Expr) -> Expr:
        """``model.texcoord`` of one coordinate."""
        m = self.model
        if self.lanes32:
            if e.code in self.texcrd_ok:
                top = self.texcrd_ok[e.code]
                return self.call(self.kn.fx_texcoord32_in_range, [e], [m.one], "int32",
                                 (max(int(m.qmin), -top), min(int(m.qmax), top)))
            return self.call(self.kn.fx_texcoord32, [e], [m.one, m.qmin, m.qmax], "int32", (m.qmin, m.qmax))
        if self.fixed:
            q = self.model_call("texcoord", [e], "int64")
            if m.frac_bits + 4 <= 30:  # saturated to [qmin, qmax] or wrapped into (-2^(b+4), 2^(b+4))
                self.em.narrow[q.code] = "int32"
            return q
        return self.model_call("texcoord", [self.cast(e, self.dt)], self.dt)  # in the model dtype

    def to_float(self, x: Any) -> Expr:
        return self.model_call("to_float", [x], "float64")

    def sample(self, stage: int, xyz: list[Expr]) -> list[Expr]:
        """A texld written out in the loop body (:class:`kernel_sampling.SampleEmitter`, the
        stage's sizes, modes, filter and divisors as constants): calls of the sampler's shared
        steps on scalars (no array arguments, so no reference counting per pixel; numba inlines
        them) and the table reads themselves."""
        spec = stage_spec_of(self.job, stage)
        border = [f"XB{stage}_{c}" for c in range(4)]
        if self.lanes32:
            raise _Wide("sample32 samples with 32-bit lanes")
        if stage not in self.hoisted:
            self.hoisted.add(stage)
            cast = "np.int64" if spec.fixed else ""
            self.em.prologue += [f"{b} = {cast}(XB{stage}[{c}])" for c, b in enumerate(border)]
        se = self.ks.SampleEmitter(spec, self.em.fresh("s") + "_", f"X{stage}", border, self.em.function)
        codes = [e.code for e in xyz]
        lod = None
        if spec.mips.lod:
            # The quad LOD rule where the frame has 2x2 quads (Job.quads), else lod_bias: the LOD
            # of sampler.compute_lod, from the quad neighbours' coordinates (neighbour reads).
            if self.job.quads:
                used = codes[:3] if spec.kind == "cube" else codes[:2]
                tl, tr, bl = ([self.neighbour(k, c) for c in used] for k in range(3))
                lod = se.quad_lod(tl, tr, bl)
            else:
                lod = repr(float(spec.mips.bias))
        out = se.sample(codes, lod)
        self.em.lines += se.lines
        self.em.types.update(se.types)
        self.em.gathers |= se.gathers
        self.em.narrow.update(se.narrow)
        if spec.unit_float:  # a fixed model's float format: R200.from_unit_float is its texcoord
            return [self.texcoord(Expr(x)) for x in out]
        return [Expr(x) for x in out]

    def neighbour(self, which: int, code: str) -> str:
        """A local holding the value of the local (or constant) ``code`` at the top-left (0),
        top-right (1) or bottom-left (2) pixel of this pixel's quad (see :attr:`Emitter.neighbours`)."""
        name = self.em.fresh("nb")
        self.em.lines.append(f"{name} = QUAD{which}({code})")
        self.em.neighbours[name] = (which, code)
        self.em.types[name] = self.em.types.get(code, "float64")
        return name

    def sample32(self, stage: int, state: MachineState, src: Any) -> list[Expr]:
        """A texld with 32-bit lanes (:class:`kernel_narrow.NarrowSampleEmitter`): a 2-D stage at
        float32 coordinates, a cube at its int32 register coordinates."""
        kn = self.kn
        spec = stage_spec_of(self.job, stage)
        if spec.mips.lod:
            raise _Wide(f"stage {stage} computes a LOD (the 32-bit sampler reads level 0 only)")
        if not kn.stage_supported(spec):
            raise _Wide(f"stage {stage} is outside the 32-bit sampler")
        se = kn.NarrowSampleEmitter(spec, self.em.fresh("s") + "_", f"X{stage}", self.em.function)
        if spec.kind == "cube":
            if src.reg.file != "r" or src.modifier in ("dz", "dw"):
                raise _Wide("a cube read at float coordinates")
            raw = state.r[src.reg.index]
            third = 3 if src.swizzle == isa.SEL_XYW else 2
            qs = [raw[0], raw[1], raw[third]]
            pf = spec.n0 << max(spec.sub_bits - 1, 0) if spec.linear else spec.n0 >> 1
            for q in qs:
                iv = self.em.bounds(q)
                big = None if iv is None else max(-iv[0], iv[1])
                if big is None or big * pf + big >= 2 ** 31 or big >= kn.F32_EXACT \
                        or big > COORD_LIMIT * int(self.model.dependent_scale):
                    raise _Wide("cube coordinates beyond the 32-bit face division")
            out = se.sample_cube_ints(*[self.em.value(q) for q in qs])
        else:
            u, v = self.coords(state, src)[:2]
            out = se.sample_float(u.code, v.code)
        self.em.lines += se.lines
        self.em.types.update(se.types)
        self.em.gathers |= se.gathers
        for x in out:
            self.em.ranges[x] = self.texel_bounds
        return [Expr(x) for x in out]

    def texkill(self, negs: str) -> None:
        name = self.em.fresh("kill")
        self.em.lines.append(f"{name} = {negs}" if self.kill == "False" else f"{name} = {self.kill} | {negs}")
        self.em.types[name] = "bool"
        self.kill = name

    def texdepth(self, a: Expr, b: Expr) -> None:
        if self.lanes32:
            raise _Wide("texdepth divides in float64")
        self.dep = self.call(common.depth_ratio, [a, b]).code

    def output(self, r0: Sequence[Any]) -> list[str]:
        m, em = self.model, self.em
        fn, extra = m.kernel_call("output_byte")
        if self.lanes32:
            fn = self.kn.fx_output_byte32
        lines = []
        for c in range(4):
            args = ", ".join([em.value(r0[c])] + [em.literal(e) for e in extra])
            lines += [f"ob_{c} = {em.function(fn)}({args})", f"O8F[q4 + np.uint64({c})] = ob_{c}"]
            em.types[f"ob_{c}"] = "uint8"
        return lines


class _Wide(Exception):
    """A step the 32-bit kernel does not cover (the reason): the job gets the wide kernel."""


def fused_args(job: Job) -> list[str]:
    """The fused kernel's parameters, in order (what :func:`_fused_arrays` binds)."""
    ins = [n.upper() for n in sorted(job.plan.inputs)]
    stages: list[str] = []
    for s in _live_stages(job):
        stages += [f"X{s}", f"XB{s}"]
    return ins + ["C", "B", "INIT"] + stages + ["OR", "O8", "OK", "OD"]


#: Pixels per block of the fused kernel's x loop (see :func:`_blocked_body`): scratch of a few
#: dozen values per pixel stays in L1, and the loops are long enough to amortize their setup.
BLOCK = 64
#: Statements that read only the pixel position, per-frame values and at most this many levels of
#: such statements (e.g. ``xf = float(x)``, then an input at ``xf``) are recomputed in each loop
#: of the fused kernel that uses them, instead of kept in scratch.
RECOMPUTE_DEPTH = 2
#: Locals every loop of the fused kernel has (the pixel's column and row).
_BUILTINS = frozenset({"x", "y"})
_NAME = re.compile(r"[A-Za-z_]\w*")
_STRING = re.compile(r"'[^']*'")


@dataclass
class _Line:
    """One statement of the fused loop body: ``defs = rhs``, or a store (``defs`` empty).
    ``quad``: a neighbour read (:attr:`Emitter.neighbours`), 0-2, else -1."""

    text: str
    defs: tuple[str, ...]
    uses: frozenset[str]
    gather: bool
    quad: int = -1


def _parse(lines: Sequence[str], gathers: set[str],
           neighbours: dict[str, tuple[int, str]] | None = None) -> list[_Line] | None:
    """The statements with the locals they define and use (None if a local is defined twice)."""
    out: list[_Line] = []
    defined: set[str] = set()
    nbs = neighbours or {}
    for text in lines:
        lhs, rhs = text.split(" = ", 1)
        names = set(_NAME.findall(_STRING.sub("", rhs)))
        if "[" in lhs:  # a store into an output array
            defs: tuple[str, ...] = ()
            names |= set(_NAME.findall(lhs))
        else:
            defs = tuple(d.strip() for d in lhs.split(","))
            if defined & set(defs):
                return None
        quad = nbs[defs[0]][0] if defs and defs[0] in nbs else -1
        out.append(_Line(text, defs, frozenset(names & (defined | _BUILTINS)),
                         bool(defs) and defs[0] in gathers, quad))
        defined |= set(defs)
    return out


def _blocked_body(lines: Sequence[str], types: dict[str, str], gathers: set[str], block: int,
                  narrow: dict[str, str] | None = None, lanes32: bool = False,
                  neighbours: dict[str, tuple[int, str]] | None = None) -> tuple[list[str], list[str]] | None:
    """The loop body of a fused kernel cut into loops over a block of pixels (``x0 .. x0 + n``)
    that LLVM can vectorize: (per-row setup lines, lines of the block loop).

    LLVM vectorizes no loop that reads a table at a computed index (it emits no gathers for this
    CPU family), so the statements are split at the table reads (:attr:`Emitter.gathers`): each
    statement goes into the earliest loop its operands allow, arithmetic loops A0, A1, ... and
    gather loops G0, G1, ... alternating (a gather after the arithmetic of its index, the
    arithmetic using a texel after its gather); the stores of each output array (each register
    plane) come last, in a loop per array. A value used by a later loop than its own is kept in a
    per-row scratch slab (:func:`_emit_blocked`); statements that only read the pixel position or
    per-frame values (:data:`RECOMPUTE_DEPTH`) are recomputed where used.
    Returns None when a value that would cross loops has no known dtype (the caller then keeps
    one loop per pixel).

    With ``neighbours`` (:attr:`Emitter.neighbours`, a LOD from 2x2 quads) the loops run over
    *row pairs*: each loop runs its block of pixels in the even row, then in the odd row below, and
    the slab holds both rows' values. The neighbour reads and every statement computed from them
    alone (the LOD, the levels it picks: values shared by the four pixels of a quad) run in *quad
    loops*, once per quad, after the loop that computed what they read (a quad loop Q_k after
    G_k); a quad loop stores each value it makes for the quad's four pixels, where the later loops
    read it as their own. (The LOD's ``log2`` is a library call that no loop around it
    vectorizes: once per quad costs a quarter of once per pixel.) The values neighbours read are
    never recomputed (they must be in the slab).
    """
    parsed = _parse(lines, gathers, neighbours)
    if parsed is None:
        return None
    read_across = {src for _, src in (neighbours or {}).values()}
    producer: dict[str, int] = {}
    depth: dict[int, int] = {}  # statements recomputed where used: their depth over x and y
    stage: dict[int, int] = {}  # the others' loop: A0 = 0, G0 = 1, A1 = 2, ...
    qstage: dict[int, int] = {}  # statements of quad loops: Q_k = 2k + 1, after G_k
    outputs: dict[str, list[int]] = {}

    def ready(p: int) -> int:
        """The first loop that may read statement p's values."""
        if p in qstage:
            return qstage[p] + 1
        return stage.get(p, 0) + (1 if parsed[p].gather else 0)

    for n, ln in enumerate(parsed):
        for d in ln.defs:
            producer[d] = n
        deps = [producer[d] for d in ln.uses if d not in _BUILTINS]
        if ln.quad >= 0:
            at = max((ready(p) for p in deps), default=0)
            qstage[n] = at + 1 if at % 2 == 0 else at + 2  # the quad loop after that loop
            continue
        if ln.defs and not ln.gather and deps and all(p in qstage for p in deps) and not ln.uses & _BUILTINS:
            qstage[n] = max(qstage[p] for p in deps)  # the same for a quad's four pixels
            continue
        if ln.defs and not ln.gather and all(p in depth for p in deps) and not read_across & set(ln.defs):
            dep_depth = 1 + max((depth[p] for p in deps), default=0)
            if dep_depth <= RECOMPUTE_DEPTH:
                depth[n] = dep_depth
                continue
        if not ln.defs:
            # A store: in a loop per output array (and register plane) after the arithmetic, so
            # that each loop touches few arrays (LLVM's vectorizer allows only a few run-time
            # alias checks between the arrays a loop writes and the others it touches).
            key = ln.text.split("]", 1)[0].split(" + ", 1)[0]  # the array, and OR's plane
            outputs.setdefault(key, []).append(n)
            continue
        # After every operand's loop: A_k's value is there in A_k and G_k, G_k's and Q_k's from
        # A_k+1 on.
        at = max((ready(p) for p in deps), default=0)
        stage[n] = at + 1 if ln.gather else at
    # Then each one-operand statement (a source modifier, a conversion) sinks to the loop of its
    # first consumer: its operand crosses loops instead of its result, which costs the same, but
    # the operand is more often a value with a known narrow range (Emitter.narrow).
    consumers: dict[int, list[int]] = {}
    for n, ln in enumerate(parsed):
        for d in ln.uses:
            if d not in _BUILTINS:
                consumers.setdefault(producer[d], []).append(n)
    for n in reversed(range(len(parsed))):
        ln = parsed[n]
        if n not in stage or ln.gather or not ln.defs:
            continue
        if len({producer[d] for d in ln.uses if d not in _BUILTINS} - depth.keys()) > 1:
            continue
        cs = consumers.get(n, [])
        if cs and all(c in stage for c in cs):
            stage[n] = max(stage[n], min(stage[c] - (1 if parsed[c].gather else 0) for c in cs))
    _sink_chains(parsed, stage, producer, consumers, depth, qstage)
    top = max([*stage.values(), *qstage.values()], default=0) + 1
    by_stage: list[list[int]] = [[] for _ in range(top)]
    by_quad: list[list[int]] = [[] for _ in range(top)]
    for n, at in stage.items():
        by_stage[at].append(n)
    for n, at in qstage.items():
        by_quad[at].append(n)
    groups: list[list[int]] = []
    quad_loops: set[int] = set()
    for k in range(top):
        for members, quad in ((by_stage[k], False), (sorted(by_quad[k]), True)):
            if members:
                if quad:
                    quad_loops.add(len(groups))
                groups.append(members)
    groups += list(outputs.values())
    return _emit_blocked(parsed, groups, producer, types, block, narrow or {}, lanes32, bool(neighbours),
                         quad_loops)


def _sink_chains(parsed: list[_Line], stage: dict[int, int], producer: dict[str, int],
                 consumers: dict[int, list[int]], depth: dict[int, int],
                 qstage: dict[int, int] | None = None) -> None:
    """Move arithmetic to the last loop before its first use where that makes no new value cross
    loops: a statement moves with the statements it reads from its own loop, to the same loop (a
    texture filter whose texels and weights are in the slab already, its result read only after
    the next gathers: the chapter's base map, 1.04x). Fewer values are live in the loop it leaves.
    (A value a quad loop Q_k reads stays before it, in A_k at the latest.)"""
    qstage = qstage or {}
    last = max((at for n, at in stage.items() if not parsed[n].gather), default=0)
    latest: dict[int, int] = {}
    for n in reversed(range(len(parsed))):
        if n not in stage or parsed[n].gather or not parsed[n].defs:
            continue
        cs = consumers.get(n, [])
        if not cs:
            continue
        at = last
        for c in cs:
            if c in stage:
                at = min(at, stage[c] - 1 if parsed[c].gather else latest.get(c, stage[c]))
            elif c in qstage:
                at = min(at, qstage[c] - 1)
            elif c in depth:
                at = stage[n]  # a recomputed consumer: keep
        if at > stage[n]:
            latest[n] = at
    moving = set(latest)
    changed = True
    while changed:
        changed = False
        for n in list(moving):
            for d in parsed[n].uses:
                p = producer.get(d, -1)
                if p in stage and stage[p] == stage[n] and (p not in moving or latest[p] != latest[n]):
                    moving.discard(n)
                    changed = True
                    break
            else:
                # every consumer must still be at or after the new place
                if any(c in stage and c not in moving and stage[c] < latest[n] for c in consumers.get(n, [])):
                    moving.discard(n)
                    changed = True
    for n in moving:
        stage[n] = latest[n]


#: The slab a value crossing loops is kept in (all slots are 8 bytes; float32 and narrower
#: integers and booleans widen exactly), and how it is read back as its own dtype.
_SLAB_LOAD = {"float64": "SF[{}]", "float32": "np.float32(SF[{}])", "bool": "SC[{}] != 0", "int64": "SC[{}]"}
#: The same with 32-bit lanes: 4-byte slots (int32 slab, float32 view); nothing wider crosses loops.
_SLAB_LOAD_32 = {"float32": "SF[{}]", "bool": "SC[{}] != 0", "int32": "SC[{}]"}



def _emit_blocked(parsed: list[_Line], groups: list[list[int]], producer: dict[str, int],
                  types: dict[str, str], block: int, narrow: dict[str, str],
                  lanes32: bool = False, quads: bool = False,
                  quad_loops: set[int] | None = None) -> tuple[list[str], list[str]] | None:
    """The loops of :func:`_blocked_body`, one per group of statements (in program order within a
    loop); statements in no group are recomputed in every loop that uses them.

    The crossing values live in one int64 slab per row, with a float64 view of it: slot ``k``
    at elements ``k B .. k B + B``; one allocation, so LLVM sees constant distances between the
    slots and needs no alias checks among them. Every slot is 8 bytes (float32, booleans and
    narrower integers widen exactly); a value in :attr:`Emitter.narrow` is read back through its
    narrow type (``int64(int32(slot))``, exact by its proved bound), so that LLVM knows its range
    again. (Narrow views of the slab would save the widening, but LLVM then no longer sees one
    object and asks for run-time alias checks it does not allow.)

    With ``lanes32`` the slab is int32 with a float32 view, and only 4-byte values may cross
    (int32, float32, booleans, bytes): LLVM sizes a loop's vectors by the widest type it loads or
    stores, so 16 pixels then share a 512-bit vector. None if a wider value would cross.

    With ``quads`` (row pairs, see :func:`_blocked_body`) a slot holds ``2 B`` values, the even
    row's block then the odd row's. A quad loop (``quad_loops``: group numbers) runs once per quad,
    ``i`` its top-left pixel's column in the block: its neighbour reads read the slots at ``i``
    (top-left), ``i + 1`` (top-right) and ``B + i`` (bottom-left), and it stores each value at the
    quad's four places (blocks and rows of an even-sided frame hold whole quads)."""
    quad_loops = quad_loops or set()
    slab_load = _SLAB_LOAD_32 if lanes32 else _SLAB_LOAD
    where = {n: g for g, members in enumerate(groups) for n in members}
    slots: dict[str, int] = {}
    needs: list[list[str]] = [[] for _ in groups]
    for g, members in enumerate(groups):
        seen: set[str] = set()
        for n in members:
            for d in sorted(parsed[n].uses):
                p = producer.get(d)
                if p is None or p not in where or (where[p] == g and parsed[n].quad < 0) or d in seen:
                    continue
                if parsed[n].quad < 0:
                    seen.add(d)
                    needs[g].append(d)
                if d not in slots:
                    dt = types.get(d)
                    if dt is None or (dt not in slab_load and not np.issubdtype(np.dtype(dt), np.integer)):
                        return None
                    if lanes32 and dt not in slab_load and np.dtype(dt).itemsize > 4:
                        return None
                    slots[d] = len(slots)
    # Slots in decreasing order of the defining loop: a loop then stores only below the slots it
    # loads, so each store lands where a later iteration never reads (LLVM would otherwise see a
    # "backward" dependence, not knowing that n <= B, and not vectorize).
    order = sorted(slots, key=lambda d: (-where[producer[d]], slots[d]))
    slots = {d: k for k, d in enumerate(order)}
    wide, flt = ("int32", "float32") if lanes32 else ("int64", "float64")
    # The slab is on the stack (kernel_hints.stack_slab, allocated once per kernel call, so each
    # thread's band has its own): LLVM then knows that no texel table aliases it, so the gather loops need no run-time
    # alias checks (impossible at computed indices) and vectorize with gathers.
    span = 2 * block if quads else block  # a slot's values
    size = max(len(slots), 1) * span
    # (The first line is module-level: the generator moves it to the kernel module's head.)
    setup = [f"SLAB = stack_slab({wide!r}, {size})", f"SC = numba.carray(SLAB(), ({size},))",
             f"SF = SC.view(np.{flt})"]
    body = [f"n = min({block}, O8.shape[1] - xb)"]
    pos = "j" if quads else "i"  # a pixel's place in its slots
    nb_pos = ("i", "i + 1", f"{block} + i")
    quad_places = ("i", "i + 1", f"{block} + i", f"{block + 1} + i")

    def slab(d: str, at: str) -> str:
        """The slab read of the local ``d`` at index ``at`` (as its own dtype)."""
        dt = types[d]
        if d in narrow and not lanes32:
            return f"np.{dt}(np.{narrow[d]}(SC[{at}]))"
        return slab_load[dt].format(at) if dt in slab_load else f"np.{dt}(SC[{at}])"

    for g, members in enumerate(groups):
        # the recomputed statements this loop needs, in program order
        want: set[int] = set()
        todo = [d for n in members if parsed[n].quad < 0 for d in parsed[n].uses]
        while todo:
            d = todo.pop()
            p = producer.get(d)
            if p is not None and p not in where and p not in want:
                want.add(p)
                todo += list(parsed[p].uses)
        stored = [d for n in members for d in parsed[n].defs if d in slots]
        quad = g in quad_loops
        # x unsigned: numba then adds no negative-index wraparound to x's subscripts, whose
        # select would hide the stride from LLVM's vectorizer ("cannot identify array bounds").
        inner = [] if quad else ["x = x0 + np.uint64(i)"] + (["j = o + i"] if quads else [])
        here = "i" if quad else pos
        for d in needs[g]:
            inner.append(f"{d} = {slab(d, f'{slots[d] * span} + {here}')}")
        for n in sorted(want | set(members)):
            ln = parsed[n]
            if ln.quad < 0:
                inner.append(ln.text)
                continue
            src = next(iter(ln.uses), "")
            if src in slots:  # the neighbour's value from the slab
                inner.append(f"{ln.defs[0]} = {slab(src, f'{slots[src] * span} + {nb_pos[ln.quad]}')}")
            else:  # a per-frame value or a constant: the same at every pixel
                inner.append(f"{ln.defs[0]} = {ln.text.split('(', 1)[1].rsplit(')', 1)[0]}")
        for d in stored:
            view = "SF" if types[d].startswith("float") else "SC"
            for at in (quad_places if quad else (pos,)):
                inner.append(f"{view}[{slots[d] * span} + {at}] = {d}")
        if quad:
            body += ["for i in range(0, n, 2):"] + [f"    {t}" for t in inner]
        elif quads:
            body += ["for dy in range(2):", "    y = y2 + dy", f"    o = dy * {block}", "    for i in range(n):"]
            body += [f"        {t}" for t in inner]
        else:
            body += ["for i in range(n):"] + [f"    {t}" for t in inner]
    return setup, body


_SOURCES: dict[tuple[Any, ...], str] = {}
_SOURCES_SIZE = 64


def kernel_lanes(job: Job, settings: KernelSettings = DEFAULT_SETTINGS) -> int:
    """32 when the job may get the 32-bit kernel (``settings.lanes`` 32, a model the narrow twins
    cover and the frame's registers, constants and bump entries in its range), else 64."""
    from ps14.engines import kernel_narrow as kn

    return 32 if settings.lanes == 32 and kn.model_supported(job.model) and kn.values_fit(job) else 64


def fused_source(job: Job, block: int | None = BLOCK, settings: KernelSettings = DEFAULT_SETTINGS) -> str:
    """:func:`generate_fused_source`, cached in-process: generating the chapter's source takes about
    10 ms, half a frame of its kernel. The source depends only on what the key holds: the plan's
    steps, the model, ``skip_dead``, which inputs are :class:`Affine`, the live stages' specs
    (sizes, formats, sampler states) and the block; constants, bump matrices, initial registers,
    input values and texels are run-time arguments; and for stages with a LOD whether the frame
    has 2x2 quads."""
    specs = tuple((s, stage_spec_of(job, s)) for s in _live_stages(job))
    kinds = tuple((name, isinstance(job.inputs[name], Affine)) for name in sorted(job.plan.inputs))
    width = settings.vector_width
    lanes = kernel_lanes(job, settings)
    from ps14.engines import kernel_narrow as kn

    facts = kn.affine_facts(job.inputs, job.model) if lanes == 32 else ()
    quads = job.quads and any(spec.mips.lod for _, spec in specs)  # (a LOD from quads: neighbour reads)
    key = (job.plan.key, job.model, job.skip_dead, kinds, specs, block, width, lanes, facts, quads)
    with _LOCK:
        got = _SOURCES.get(key)
    if got is None:
        got = generate_fused_source(job, block, width, lanes)
        with _LOCK:
            _SOURCES[key] = got
            while len(_SOURCES) > _SOURCES_SIZE:
                del _SOURCES[next(iter(_SOURCES))]
    return got


def generate_fused_source(job: Job, block: int | None = BLOCK, width: int = 512, lanes: int = 64) -> str:
    """The Python source of the fused kernel of a job (deterministic: the cache key): with
    ``lanes=32`` the 32-bit kernel (:mod:`ps14.engines.kernel_narrow`) where it covers the job,
    else (and with 64) the int64/float64 one; see :func:`_generate_fused_source`."""
    if lanes == 32:
        try:
            return _generate_fused_source(job, block, width, True)
        except _Wide:
            pass
    return _generate_fused_source(job, block, width, False)


def _generate_fused_source(job: Job, block: int | None, width: int, lanes32: bool) -> str:
    """The Python source of the fused kernel of a job (deterministic: the cache key).

    The symbolic pixel of :func:`kernel_source` runs every step of the plan: arithmetic and the
    phase through the shared step code and :class:`Tracer`; the texture steps, the inputs and the
    output conversion through :class:`_FusedTracer`'s calls of the shared steps. The loop body then
    reads a pixel's inputs, keeps its registers in locals and writes its outputs; with ``block``
    it is cut into vectorizable loops over blocks of pixels (:func:`_blocked_body`), else (or if
    that is impossible) it runs once per pixel.
    """
    model = job.model
    em = Emitter(model)
    em.lanes32 = lanes32
    tracer: Any = Tracer(model, em)
    ft = _FusedTracer(job, em)
    dt = model.dtype.name

    def per_frame(name: str, src: str) -> Load:
        # With 32-bit lanes a register, constant or bump entry is int32 in [qmin, qmax] (the caller
        # checks the frame's values, kernel_narrow.values_fit).
        if lanes32:
            return Load(em, name, f"np.int32({src})", "int32", hoist=True, bounds=ft.reg_bounds)
        return Load(em, name, src, dt, hoist=True)

    r = np.empty((6, 4), dtype=object)
    for i in range(6):
        for c in range(4):
            r[i, c] = per_frame(f"r{i}_{c}", f"INIT[{i}, {c}]")
    consts = np.empty((8, 4), dtype=object)
    for i in range(8):
        for c in range(4):
            consts[i, c] = per_frame(f"c{i}_{c}", f"C[{i}, {c}]")
    t: list[Any] = [None] * 6
    v: list[Any] = [None] * 2
    for name in sorted(job.plan.inputs):
        k = int(name[1])
        arr = np.empty(4, dtype=object)
        for c in range(4):
            arr[c] = ft.t_input(k, c) if name[0] == "t" else ft.v_input(k, c)
        if name[0] == "t":
            t[k] = arr
        else:
            v[k] = arr
    bump: dict[int, tuple[Any, Any, Any, Any]] = {
        s: tuple(per_frame(f"b{s}_{c}", f"B[{s}, {c}]") for c in range(4))
        for s in range(6)}
    state = MachineState(r=r, t=t, v=v, c=consts, killed=np.zeros((), dtype=bool), bump=bump)
    live = job.analysis if job.skip_dead else None
    for step in job.plan.steps:
        if isinstance(step, ArithStep):
            instrs = slot_instructions(step, live)
            run_slot(tracer, state, instrs)
        elif isinstance(step, PhaseStep):
            state.r[:, 3] = tracer.at_phase(state.r[:, 3])
        elif isinstance(step, TexStep):
            ins = step.instr
            assert ins.dest is not None
            if live is not None and step.op in ("texld", "texcrd") and live.dead(ins):
                continue
            if step.op == "texcrd":
                xyz = ft.coords(state, ins.sources[0])
                val = np.array([ft.texcoord(e) for e in xyz] + [0], dtype=object)
                write_dest(state.r[ins.dest.reg.index], ins.dest, val)
            elif step.op == "texld":
                stage = ins.dest.reg.index
                got = ft.sample32(stage, state, ins.sources[0]) if lanes32 else \
                    ft.sample(stage, ft.coords(state, ins.sources[0]))
                val = np.array(got, dtype=object)
                write_dest(state.r[stage], ins.dest, val)
            elif step.op == "texkill":
                x = state.file(ins.dest.reg.file)[ins.dest.reg.index]
                negative = em.function(job.model.kernel_call("negative")[0])
                ft.texkill(" | ".join(f"{negative}({em.value(x[c])})" for c in range(3)))
            elif step.op == "texdepth":
                ft.texdepth(ft.to_float(state.r[5, 0]), ft.to_float(state.r[5, 1]))
    # Outputs through flat views at q4 = 4 (y W + x) + c: with the component stride a constant,
    # LLVM vectorizes the four stores of a pixel as one interleaved store (with the arrays'
    # run-time strides it cannot tell that they do not overlap).
    nout = output_registers(job)
    em.prologue += ["ORF = OR.reshape(OR.size)", "O8F = O8.reshape(O8.size)"]
    em.prologue += [f"PL{i} = np.uint64({i}) * np.uint64(OR.shape[1] * OR.shape[2] * 4)" for i in range(nout)]
    stores = [f"ORF[PL{i} + q4 + np.uint64({c})] = {em.value(state.r[i, c])}" for i in range(nout) for c in range(4)]
    stores += ft.output(state.r[0])
    stores.append(f"OK[y, x] = {ft.kill}")
    if job.plan.uses_texdepth:
        stores.append(f"OD[y, x] = {ft.dep}")
    body = ["xf = np.float64(x)", "yf = np.float64(y)", "q = np.uint64(y) * np.uint64(O8.shape[1]) + np.uint64(x)",
            "q4 = q * np.uint64(4)"] + em.lines + stores
    em.types |= {"xf": "float64", "yf": "float64", "q": "uint64", "q4": "uint64"}
    quads = bool(em.neighbours)
    head = [f"# ps14 fused kernel, format {KERNEL_FORMAT}, sources {SOURCES_DIGEST}, "
            f"{32 if lanes32 else 64}-bit lanes{', row pairs' if quads else ''}, model {model!r}",
            "import math", "import numpy as np", "import numba", "from ps14.engines.compiled import shared",
            f"from ps14.engines.kernel_hints import prefer_{width} as VECTOR_WIDTH, stack_slab", ""]
    head += [f"{alias} = shared({mod!r}, {qual!r})" for (mod, qual), alias in em.imports.items()]
    head += [f"{name} = {text}" for name, text in em.consts.items()]
    # error_model="numpy": no ZeroDivisionError paths (every division of the body is guarded or by
    # a constant), which would keep LLVM from vectorizing the loops.
    loop = ["", "", "@numba.njit(fastmath=False, cache=True, nogil=True, error_model='numpy')",
            f"def kernel({', '.join(fused_args(job))}, Y0, Y1):", "    VECTOR_WIDTH()"]
    loop += [f"    {line}" for line in em.prologue]
    if quads:
        # A quad's LOD reads its neighbours' coordinates from the blocked loops' slab: always
        # blocked, half as wide (an even number of pixels), so that the slab of two rows stays
        # the size of one row's (1.15x on the trilinear chapter against full blocks).
        block = max(2, ((block or BLOCK) // 2) & ~1)
    blocked = _blocked_body(body, em.types, em.gathers, block, em.narrow, lanes32, em.neighbours) if block else None
    if blocked is None and block and lanes32:
        raise _Wide("a value wider than 32 bits crosses the kernel's loops")
    if blocked is None and quads:
        raise AssertionError("a value read by a quad neighbour has no known dtype")
    if blocked is None:
        loop += ["    for y in range(Y0, Y1):", "        for x in range(O8.shape[1]):"]
        loop += [f"            {line}" for line in body]
    else:
        setup, inner = blocked
        loop[:0] = [line for line in setup if line.startswith("SLAB = ")]
        setup = [line for line in setup if not line.startswith("SLAB = ")]
        # row pairs (Y0 and Y1 even, run_bands(align=2)) when a quad's pixels are read together
        loop += ["    for y2 in range(Y0, Y1, 2):" if quads else "    for y in range(Y0, Y1):"]
        loop += [f"        {line}" for line in setup]
        loop += [f"        for xb in range(0, O8.shape[1], {block}):", "            x0 = np.uint64(xb)"]
        loop += [f"            {line}" for line in inner]
    return "\n".join(head + loop) + "\n"


def stage_spec_of(job: Job, stage: int) -> Any:
    """The :class:`kernel_sampling.StageSpec` of a bound stage (the fused kernel's constants)."""
    from ps14.engines import kernel_sampling as ks

    tex, state = job.textures[stage]
    return ks.stage_spec(tex, state, job.model)


def _grid(shape: tuple[int, ...]) -> tuple[int, int]:
    """The (rows, columns) the fused kernel walks: an image as it is, anything else one column."""
    if len(shape) == 2:
        return shape[0], shape[1]
    return int(np.prod(shape, dtype=np.int64)), 1


def source_lanes(source: str) -> int:
    """The lane width (32 or 64) a fused source was generated with, from its header line."""
    return 32 if "32-bit lanes" in source.split("\n", 1)[0] else 64


def source_row_pairs(source: str) -> bool:
    """Whether a fused source runs row pairs (a LOD from 2x2 quads): its bands start on even rows."""
    return "row pairs" in source.split("\n", 1)[0]


def _fused_arrays(job: Job, out: EngineOutput, source: str) -> list[Any]:
    """The fused kernel's arguments (see :func:`fused_args`) for the kernel of ``source`` (a
    32-bit kernel reads bilinear taps in pairs: ``kernel_narrow.pair_table``)."""
    lanes = source_lanes(source)
    from ps14.engines import kernel_narrow as kn
    from ps14.engines import kernel_sampling as ks

    model = job.model
    dtype = model.dtype
    h, w = _grid(job.shape)
    args: list[Any] = []
    for name in sorted(job.plan.inputs):
        a = job.inputs[name]
        if isinstance(a, Affine):
            args.append(np.ascontiguousarray(a.coefficients))
        else:
            # C-contiguous: the kernel's wrapper rebuilds each array from its data pointer and shape.
            args.append(np.ascontiguousarray(a if a.shape == (h, w, 4) else np.reshape(a, (h, w, 4))))
    bump = np.zeros((6, 4), dtype=dtype)
    for s, m in job.bump.items():
        bump[s] = np.asarray(m, dtype=dtype)
    init = model.zeros((6, 4))
    for i, value in job.initial.items():
        init[i] = value
    args += [np.ascontiguousarray(job.constants, dtype=dtype), bump, init]
    for s in _live_stages(job):
        tex, state = job.textures[s]
        tables = ks.stage_tables(tex, state, model)
        spec = ks.stage_spec(tex, state, model, tables)
        tab, border = ks.kernel_tables(spec, tables)
        if lanes == 32 and kn.uses_pairs(spec):
            key = ("kernel_pair_table", model, ks.effective_state(tex, state))
            tab = sampler.memo(tex, key, lambda: kn.pair_table(spec, tab))  # noqa: B023 - called at once
        args += [np.ascontiguousarray(tab), np.ascontiguousarray(border)]
    depth = out.depth.reshape(h, w) if out.depth is not None else np.ones((1, 1))
    args += [out.r.reshape(out.r.shape[0], h, w, 4), out.rgba8.reshape(h, w, 4), out.killed.reshape(h, w), depth]
    return args


def execute_fused(job: Job, settings: KernelSettings = DEFAULT_SETTINGS) -> EngineOutput:
    """Run a :func:`fusable` job as one kernel call over the whole frame."""
    source = fused_source(job, settings=settings)
    out = EngineOutput.empty(job)
    rows, cols = _grid(job.shape)
    run_bands(native_kernel(job.model, source, _fused_arrays(job, out, source)), (), rows, cols, settings.threads,
              align=2 if source_row_pairs(source) else 1)
    return out


#: Fused kernels linked into this process, by (generated source, argument layout).
_NATIVE: dict[tuple[str, tuple[Any, ...]], Any] = {}


def native_path(source: str, layout: Sequence[Any]) -> Path:
    """The object file of a fused kernel's machine code for an argument layout
    (:mod:`ps14.engines.native`)."""
    from ps14.engines import native

    return cache_dir() / f"{_module_name(source)}.{native.file_key(source, layout)}.kernel"


def native_kernel(model: NumberModel, source: str, arrays: Sequence[Any]) -> Any:
    """A fused kernel bound to its arguments, as a function of a row band: linked from its object
    file when the kernel cache holds it, else compiled by numba (and its object file kept)."""
    from ps14.engines import native

    layout = native.layout_of(arrays)
    key = (source, layout)
    with _LOCK:
        kernel = _NATIVE.get(key)
        if kernel is None:
            path = native_path(source, layout)
            kernel = native.load(path, layout)
            if kernel is None:
                impl = load_kernel(model, source)  # says that it compiles, the first time
                _COLD.discard(source)
                from ps14 import progress

                with progress.ticking("compiling the kernel (one-time)"):
                    kernel, data = native.compile_kernel(impl, layout)
                if data is not None:
                    native.save(path, data)
            _NATIVE[key] = kernel
    return kernel.bind(arrays)


def run_bands(kernel: Any, args: Sequence[Any], rows: int, per_row: int, threads: int | None,
              align: int = 1) -> None:
    """Call ``kernel(*args, start, stop)`` over row bands covering ``range(rows)``, each band
    starting on a multiple of ``align`` rows (2: a kernel of row pairs; ``rows`` is then even).

    Kernels are plain ``nogil`` functions of a band, not numba ``parallel`` ones: numba's parfor
    passes made a cold compile of the chapter kernel several times slower (BENCHMARKS.md, "Kernel
    compile time"), and a band never changes a result (each row is computed alone). ``threads``
    (None: every core this process may run on) Python threads take bands of about a quarter of
    their share each, so a thread slowed by other work on its core takes fewer; a frame of fewer
    than :data:`PARALLEL_PIXELS` pixels runs on the calling thread.
    """
    n = threads if threads is not None else _cores()
    if n <= 1 or rows <= 1 or rows * per_row < PARALLEL_PIXELS:
        kernel(*args, 0, rows)
        return
    units = rows // align
    bands = min(units, 4 * n)
    edges = [align * (units * k // bands) for k in range(bands)] + [rows]
    lock = threading.Lock()
    todo = iter(range(bands))
    failed: list[BaseException] = []

    def work() -> None:
        while not failed:
            with lock:
                k = next(todo, None)
            if k is None:
                return
            try:
                kernel(*args, edges[k], edges[k + 1])
            except BaseException as exc:  # re-raised by the caller
                failed.append(exc)

    helpers = [threading.Thread(target=work, daemon=True) for _ in range(min(n, bands) - 1)]
    for t in helpers:
        t.start()
    work()
    for t in helpers:
        t.join()
    if failed:
        raise failed[0]


def _cores() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - platforms without affinity masks
        return os.cpu_count() or 1


# ---------------------------------------------------------------------------------------------
# loading and caching kernels
# ---------------------------------------------------------------------------------------------

_KERNELS: dict[tuple[Any, str], Any] = {}


def cache_dir() -> Path:
    """Where generated kernel modules (and numba's cache beside them) live."""
    env = os.environ.get("PS14_KERNEL_CACHE")
    path = Path(env) if env else Path.home() / ".cache" / "ps14" / "kernels"
    try:
        path.mkdir(parents=True, exist_ok=True)
        probe = path / ".probe"
        probe.write_text("")
        probe.unlink()
    except OSError:
        path = Path(tempfile.gettempdir()) / f"ps14-kernels-{os.getuid() if hasattr(os, 'getuid') else 0}"
        path.mkdir(parents=True, exist_ok=True)
    return path


def _module_name(source: str) -> str:
    return f"ps14_kernel_{hashlib.sha256(source.encode()).hexdigest()[:24]}"


def on_disk(source: str) -> bool:
    """True when the kernel cache holds machine code for a generated source (a load, not a
    compile): a fused kernel's object file (:mod:`ps14.engines.native`, for some argument layout),
    or numba's cache entry of a segment kernel (numba checks it against this process's CPU and
    numba version when loading)."""
    name = _module_name(source)
    path = cache_dir() / f"{name}.py"
    try:
        if source_is_fused(source):
            return any(path.parent.glob(f"{name}.*.kernel"))
        return path.read_text() == source and any((path.parent / "__pycache__").glob(f"{name}.*.nbi"))
    except OSError:
        return False


#: Generated sources whose kernel is compiled by its first call (numba compiles on the first call
#: for the argument types): that call shows a ticking bar (:func:`first_call`).
_COLD: set[str] = set()


def first_call(source: str) -> Any:
    """A context for a kernel call: a :func:`ps14.progress.ticking` bar when the call compiles."""
    if source not in _COLD:
        return contextlib.nullcontext()
    from ps14 import progress

    _COLD.discard(source)
    return progress.ticking("compiling the kernel (one-time)")


def source_is_fused(source: str) -> bool:
    """Whether a generated source is a fused kernel's (:func:`fused_source`) rather than a segment's."""
    return f"def {SEGMENT_SIGNATURE}:" not in source


def load_kernel(model: NumberModel, source: str) -> Any:
    """The compiled kernel of a generated source (in-process cache, then numba's disk cache)."""
    key = (model, source)
    with _LOCK:
        got = _KERNELS.get(key)
        if got is not None:
            return got
        name = _module_name(source)
        path = cache_dir() / f"{name}.py"
        if not on_disk(source):
            from ps14.progress import log

            _COLD.add(source)
            what = "fused kernel" if source_is_fused(source) else "kernel of one segment"
            log.info("compiling the compiled engine's %s for the %s model (one-time, typically 5-30 s and "
                     "up to minutes on a busy machine; cached in %s)", what, model.name, path.parent)
        if not path.exists() or path.read_text() != source:
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            try:
                tmp.write_text(source)
                os.replace(tmp, path)  # atomic: concurrent processes never import a partial file
            except BaseException:  # an interrupt or a full disk leaves no temporary behind
                tmp.unlink(missing_ok=True)
                raise
        spec = importlib.util.spec_from_file_location(name, path)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        # Registered before it runs: numba finds a function's module (for its disk cache) by name.
        sys.modules[name] = module
        spec.loader.exec_module(module)
        _KERNELS[key] = module.kernel
        return module.kernel


def compile_job(job: Job) -> list[tuple[Segment, Any]]:
    """The segments of a job's plan with their kernels (None for texture steps).

    Generating a segment's source (tracing its steps) takes well under a millisecond per
    instruction, so it is redone per job and the kernel looked up by its source.
    """
    return [(seg, load_kernel(job.model, kernel_source(job, seg)) if seg.kernel else None)
            for seg in segments(job.plan.steps)]


def is_compiled(job: Job, disk: bool = False) -> bool:
    """True when this job's kernels are already compiled in this process (cheap to run), or with
    ``disk`` also when the kernel cache holds their machine code (:func:`on_disk`: a load, not a
    compile)."""
    def ready(source: str) -> bool:
        linked = any(key[0] == source for key in _NATIVE) if source_is_fused(source) else \
            (job.model, source) in _KERNELS
        return linked or (disk and on_disk(source))

    if available() and fusable(job):
        return ready(fused_source(job))
    return all(not seg.kernel or ready(kernel_source(job, seg)) for seg in segments(job.plan.steps))


# ---------------------------------------------------------------------------------------------
# execution
# ---------------------------------------------------------------------------------------------

def _arrays(job: Job, state: MachineState) -> tuple[Any, ...]:
    dtype = job.model.dtype
    n = int(np.prod(state.r.shape[1:-1], dtype=np.int64))
    dummy = np.zeros((1, 4), dtype=dtype)
    colors = [dummy if v is None else np.ascontiguousarray(v, dtype=dtype).reshape(n, 4) for v in state.v]
    bump = np.zeros((6, 4), dtype=dtype)
    for s, m in state.bump.items():
        bump[s] = np.asarray(m, dtype=dtype)
    return np.ascontiguousarray(state.c, dtype=dtype), colors[0], colors[1], bump


def execute(job: Job, tile: int = MIN_TILE, fuse: bool = True,
            settings: KernelSettings = DEFAULT_SETTINGS) -> EngineOutput:
    """Run a job: one fused kernel when :func:`fusable` (and ``fuse``), generated with
    ``settings``, else per tile each kernel segment compiled and each texture step by the numpy
    engine. Neither the tile nor the settings change a result."""
    from ps14.engines import vector

    if fuse and fusable(job):
        return execute_fused(job, settings)

    plan_kernels = compile_job(job)
    shape = job.shape
    flat = len(shape) not in (0, 2)
    out = EngineOutput.empty(job)
    views = out.flat_views() if flat else out
    live = job.analysis if job.skip_dead else None
    for idx in vector._tiles(shape, max(tile, MIN_TILE)):
        state = vector.new_state(job, idx, flat)
        r_flat = state.r.reshape(6, -1, 4)  # a view: kernels update the tile's registers in place
        assert np.shares_memory(r_flat, state.r) or r_flat.size == 0
        consts, v0, v1, bump = _arrays(job, state)
        for seg, kernel in plan_kernels:
            if kernel is not None:
                with first_call(kernel_source(job, seg)) if _COLD else contextlib.nullcontext():
                    run_bands(kernel, (r_flat, consts, v0, v1, bump), r_flat.shape[1], 1, settings.threads)
            else:
                vector.run_step(job, state, job.plan.steps[seg.start], live)
        views.store(idx, state, job.model)
    return out


__all__ = ["available", "execute", "execute_fused", "fusable", "model_fusable", "FUSED_CONVERSIONS", "FUSED_PRIMITIVES",
           "fused_source", "fused_args", "compile_job", "is_compiled", "kernel_source", "segments", "scalar_kernel",
           "shared", "SCALAR_TWINS", "MIN_TILE"]
