"""The compiled engine: each run of arithmetic steps becomes one fused, multi-threaded numba kernel.

How a kernel is made
--------------------
Nothing here restates a semantic. The code generator runs the *same* step code as the numpy
engine (:func:`ps14.engines.common.arith_value`, :func:`~ps14.engines.common.write_dest`, the
opcode bodies of :mod:`ps14.isa`, the model's ``override`` bodies and ``at_phase``) on one symbolic
pixel: the registers are numpy object arrays of :class:`Expr` and the "model" is a :class:`Tracer`
whose primitives (``lift``, ``mul``, ``add``, ``finish``, ``source`` ...) emit one line of Python
each: a call of the model's *shared primitive* (``NumberModel.kernel_call``: the module-level
function that the model's numpy methods call too, e.g. :func:`ps14.models.fixed.fx_finish`) with
the constants the model binds it with. The lines form the body of a ``prange`` loop over pixels;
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

Caching
-------
Kernels are cached in-process by (model, generated source) and on disk with numba ``cache=True``:
the generated source is written to ``$PS14_KERNEL_CACHE`` (default ``~/.cache/ps14/kernels``) as a
module named by its hash, so a later process loads the machine code instead of compiling.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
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
from ps14.engines.common import (
    Affine,
    EngineOutput,
    MachineState,
    affine_at,
    arith_value,
    output_registers,
    run_slot,
    write_dest,
)
from ps14.machine import Job
from ps14.models import base as model_base
from ps14.models.base import NumberModel
from ps14.program import ArithStep, PhaseStep, Step, TexStep

numba: Any
try:  # numba is optional (the ``compiled`` extra)
    import numba
except ImportError:  # pragma: no cover - exercised where numba is absent
    numba = None

#: Smallest tile of the compiled engine: a kernel call costs a thread-pool dispatch, so tiles are
#: much larger than the numpy engine's cache-sized ones (the tile never changes a result).
MIN_TILE = 1 << 16
#: Bumped when generated modules change meaning, so stale disk-cache entries are never loaded.
KERNEL_FORMAT = 5


def _sources_digest() -> str:
    """A digest of the modules whose functions generated kernels call: numba's disk cache keeps
    the callees' machine code inside a kernel's, so a change to them must change the kernel source
    (its cache key) too."""
    here = Path(__file__).resolve().parent
    files = [here / "kernel_sampling.py", *sorted((here.parent / "models").glob("*.py"))]
    h = hashlib.sha256()
    for f in files:
        try:
            h.update(f.read_bytes())
        except OSError:  # pragma: no cover - an installed package without sources
            h.update(f.name.encode())
    return h.hexdigest()[:16]


SOURCES_DIGEST = _sources_digest()


def available() -> bool:
    """True when numba imports (the compiled engine can run)."""
    return numba is not None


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
            jitted = numba.njit(twin)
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
            jitted = numba.njit(**getattr(sys.modules[fn.__module__], "NUMBA_OPTIONS", {}))(clone)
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
    emitted then, so a kernel reads only what its segment uses)."""

    __slots__ = ("_em", "_src", "_name")

    def __init__(self, em: Emitter, name: str, src: str):
        super().__init__("")
        self._em, self._src = em, src
        self._name = name

    def __getattribute__(self, attr: str) -> Any:
        if attr == "code":
            if not object.__getattribute__(self, "_src"):
                return object.__getattribute__(self, "_name")
            em, src, name = (object.__getattribute__(self, k) for k in ("_em", "_src", "_name"))
            em.lines.append(f"{name} = {src}")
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

    def call(self, fn: Callable[..., Any], args: Sequence[Any], extra: Sequence[Any]) -> Expr:
        name = self.fresh()
        text = ", ".join([self.value(a) for a in args] + [self.literal(e) for e in extra])
        self.lines.append(f"{name} = {self.function(fn)}({text})")
        return Expr(name)


class Tracer:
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

    def source(self, x: Any, modifier: str) -> Any:
        return self._apply("source", [x], (modifier,))

    def finish(self, e: Any, shift: int, saturate: bool) -> Any:
        return self._apply("finish", [e], (shift, saturate))

    def override(self, opcode: str) -> Any:
        return self.model.override(opcode)

    def at_phase(self, alpha: Any) -> Any:
        return self.model.at_phase(alpha)

    def __getattr__(self, name: str) -> Callable[..., Any]:
        # lift, mul, add, sub, comp, gt_half, ge_zero, where and model-specific ones (bem_term).
        if name.startswith("_"):
            raise AttributeError(name)
        return lambda *values: self._apply(name, values)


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
            instrs = step.instrs if live is None else tuple(x for x in map(live.reduced, step.instrs) if x is not None)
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
    loop = ["", "", "@numba.njit(parallel=True, fastmath=False, cache=True, nogil=True)",
            "def kernel(R, C, V0, V1, B):", "    for p in numba.prange(R.shape[1]):"]
    loop += [f"        {line}" for line in body] or ["        pass"]
    return "\n".join(head + loop) + "\n"


# ---------------------------------------------------------------------------------------------
# the fused kernel: one prange over the whole frame, every step of the plan in one loop body
# ---------------------------------------------------------------------------------------------

def fusable(job: Job) -> bool:
    """Whether the whole plan runs as one fused kernel (:func:`fused_source`).

    The model must be exactly :class:`~ps14.models.fixed.R200` or
    :class:`~ps14.models.float.FloatModel` (whose input, coordinate and output conversions
    :mod:`ps14.engines.kernel_sampling` ports; a subclass such as SwiftShader may override any of
    them), and every live texld stage must be one the in-kernel sampler handles
    (:func:`kernel_sampling.stage_supported`). Everything else runs segment by segment.
    """
    from ps14.engines import kernel_sampling as ks
    from ps14.models.fixed import R200
    from ps14.models.float import FloatModel

    model = job.model
    if type(model) not in (R200, FloatModel):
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
    """Emits the non-arithmetic steps of the fused kernel: each a call of a scalar port of
    :mod:`ps14.engines.kernel_sampling` (the arithmetic goes through :class:`Tracer`)."""

    def __init__(self, job: Job, em: Emitter):
        from ps14.engines import kernel_sampling as ks

        self.job, self.em, self.ks = job, em, ks
        self.model: Any = job.model
        self.fixed = self.model.kind == "fixed"
        self.dt = self.model.dtype.name
        self.hoisted: set[int] = set()

    def call(self, fn: Callable[..., Any], args: Sequence[Expr], extra: Sequence[Any] = ()) -> Expr:
        """``fn(args, extra)`` as a new local (args are expressions, extra constants)."""
        name = self.em.fresh()
        text = ", ".join([a.code for a in args] + [self.em.literal(e) for e in extra])
        self.em.lines.append(f"{name} = {self.em.function(fn)}({text})")
        return Expr(name)

    def tuple_call(self, fn: Callable[..., Any], args: Sequence[str], n: int) -> list[Expr]:
        """``a, b, ... = fn(args)`` (args given as source text)."""
        base = self.em.fresh("s")
        names = [f"{base}_{i}" for i in range(n)]
        self.em.lines.append(f"{', '.join(names)} = {self.em.function(fn)}({', '.join(args)})")
        return [Expr(x) for x in names]

    def cast(self, x: Expr, dtype: str) -> Expr:
        name = self.em.fresh()
        self.em.lines.append(f"{name} = np.{dtype}({x.code})")
        return Expr(name)

    # inputs ------------------------------------------------------------------------------------
    def t_input(self, i: int, c: int) -> Load:
        em = self.em
        if isinstance(self.job.inputs[f"t{i}"], Affine):
            # The coefficients are per-frame values (prologue); common.affine_at fixes the order
            # of the float64 operations, the same as the numpy engine's evaluation of the tile.
            em.prologue += [f"A{i}_{c}_{k} = T{i}[{k}, {c}]" for k in range(3)]
            value = f"{em.function(affine_at)}(A{i}_{c}_0, A{i}_{c}_1, A{i}_{c}_2, xf, yf)"
        else:
            value = f"T{i}[y, x, {c}]"
        return Load(em, f"t{i}_{c}", f"{em.function(self.ks.input_t)}({value})")

    def v_input(self, j: int, c: int) -> Load:
        em, m, ks = self.em, self.model, self.ks
        raw = (f"{em.function(affine_at)}(V{j}[0, {c}], V{j}[1, {c}], V{j}[2, {c}], xf, yf)"
               if isinstance(self.job.inputs[f"v{j}"], Affine) else f"np.float64(V{j}[y, x, {c}])")
        if self.fixed:
            bits = 0 if m.color_bits is None else int(m.color_bits)
            mode = 0 if m.texel_expand == "round" else 1
            return Load(em, f"u{j}_{c}", f"{em.function(ks.fx_color)}({raw}, {bits}, {m.one}, {mode}, {m.frac_bits})")
        f = m.dtype.type
        src = (f"{em.function(ks.clip_twin)}(np.{self.dt}({em.function(ks.nan_zero)}({raw})), "
               f"{em.literal(f(0))}, {em.literal(f(1))})")
        return Load(em, f"u{j}_{c}", src)

    # texture coordinates, texcrd, texkill, texdepth -------------------------------------------
    def coords(self, state: MachineState, src: Any) -> list[Expr]:
        """``common.texture_coords`` of one pixel: three float64 expressions."""
        ks, m = self.ks, self.model
        raw = state.file(src.reg.file)[src.reg.index]
        third = 3 if src.swizzle == isa.SEL_XYW else 2
        need = [0, 1, third] + ([2] if src.modifier == "dz" else [3] if src.modifier == "dw" else [])
        xs: dict[int, Expr] = {}
        for c in dict.fromkeys(need):
            if src.reg.file == "t":
                xs[c] = raw[c]
            elif self.fixed:
                xs[c] = self.call(ks.fx_coord, [raw[c]], [int(m.dependent_scale)])
            else:
                xs[c] = self.cast(raw[c], "float64")
        xyz = [xs[0], xs[1], xs[third]]
        if src.modifier in ("dz", "dw"):
            d = xs[2] if src.modifier == "dz" else xs[3]
            xyz = [self.call(ks.divide, [xyz[0], d]), self.call(ks.divide, [xyz[1], d]), Expr(self.em.literal(1.0))]
        return [self.call(ks.coord_limit, [e]) for e in xyz]

    def texcoord(self, e: Expr) -> Expr:
        """``model.texcoord`` of one coordinate."""
        m, ks = self.model, self.ks
        if self.fixed:
            wrap = m.texcrd_clamp == "wrap"
            return self.call(ks.fx_texcoord, [e], [m.one, m.qmin, m.qmax, wrap, 1 << (m.frac_bits + 4)])
        x = self.cast(e, self.dt)
        if m.texcrd_clamp is None:
            return x
        f = m.dtype.type
        return self.call(ks.clip_twin, [x], [f(-m.texcrd_clamp), f(m.texcrd_clamp)])

    def to_float(self, x: Any) -> Expr:
        if self.fixed:
            return self.call(self.ks.fx_to_float, [x], [self.model.one])
        return self.cast(x, "float64")

    def sample(self, stage: int, xyz: list[Expr]) -> list[Expr]:
        """A texld written out in the loop body (:class:`kernel_sampling.SampleEmitter`, the
        stage's sizes, modes, filter and divisors as constants): no calls, so no array
        reference counting per pixel and nothing left for numba's inliner."""
        spec = stage_spec_of(self.job, stage)
        border = [f"XB{stage}_{c}" for c in range(4)]
        if stage not in self.hoisted:
            self.hoisted.add(stage)
            cast = "np.int64" if spec.fixed else ""
            self.em.prologue += [f"{b} = {cast}(XB{stage}[{c}])" for c, b in enumerate(border)]
        se = self.ks.SampleEmitter(spec, self.em.fresh("s") + "_", f"X{stage}", border)
        out = se.sample([e.code for e in xyz])
        self.em.lines += se.lines
        return [Expr(x) for x in out]

    def output(self, r0: Sequence[Any]) -> list[str]:
        m, ks, em = self.model, self.ks, self.em
        lines = []
        for c in range(4):
            q = em.value(r0[c])
            if self.fixed:
                add = (m.one >> 1) if m.output_rounding == "round" else 0
                call = f"{em.function(ks.fx_output)}({q}, {m.one}, {add}, {m.frac_bits})"
            else:
                call = f"{em.function(ks.fl_output)}({q})"
            lines += [f"oc_{c}, ob_{c} = {call}", f"O8[y, x, {c}] = ob_{c}"]
        return lines


def fused_args(job: Job) -> list[str]:
    """The fused kernel's parameters, in order (what :func:`_fused_arrays` binds)."""
    ins = [n.upper() for n in sorted(job.plan.inputs)]
    stages: list[str] = []
    for s in _live_stages(job):
        stages += [f"X{s}", f"XB{s}"]
    return ins + ["C", "B", "INIT"] + stages + ["OR", "O8", "OK", "OD"]


def fused_source(job: Job) -> str:
    """The Python source of the fused kernel of a job (deterministic: the cache key).

    The symbolic pixel of :func:`kernel_source` runs every step of the plan: arithmetic and the
    phase through the shared step code and :class:`Tracer`; the texture steps, the inputs and the
    output conversion through :class:`_FusedTracer`'s calls of the scalar ports. The loop body then
    reads a pixel's inputs, keeps its registers in locals and writes its outputs.
    """
    model = job.model
    em = Emitter(model)
    tracer: Any = Tracer(model, em)
    ft = _FusedTracer(job, em)
    r = np.empty((6, 4), dtype=object)
    for i in range(6):
        for c in range(4):
            r[i, c] = Load(em, f"r{i}_{c}", f"INIT[{i}, {c}]")
    consts = np.empty((8, 4), dtype=object)
    for i in range(8):
        for c in range(4):
            consts[i, c] = Load(em, f"c{i}_{c}", f"C[{i}, {c}]")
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
        s: (Load(em, f"b{s}_0", f"B[{s}, 0]"), Load(em, f"b{s}_1", f"B[{s}, 1]"), Load(em, f"b{s}_2", f"B[{s}, 2]"),
            Load(em, f"b{s}_3", f"B[{s}, 3]")) for s in range(6)}
    state = MachineState(r=r, t=t, v=v, c=consts, killed=np.zeros((), dtype=bool), bump=bump)
    live = job.analysis if job.skip_dead else None
    ks = ft.ks
    for step in job.plan.steps:
        if isinstance(step, ArithStep):
            instrs = step.instrs if live is None else tuple(x for x in map(live.reduced, step.instrs) if x is not None)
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
                val = np.array(ft.sample(stage, ft.coords(state, ins.sources[0])), dtype=object)
                write_dest(state.r[stage], ins.dest, val)
            elif step.op == "texkill":
                x = state.file(ins.dest.reg.file)[ins.dest.reg.index]
                neg = " | ".join(f"{em.function(ks.negative)}({em.value(x[c])})" for c in range(3))
                em.lines.append(f"kill = kill | {neg}")
            elif step.op == "texdepth":
                a, b = ft.to_float(state.r[5, 0]), ft.to_float(state.r[5, 1])
                em.lines.append(f"dep = {em.function(ks.depth)}({a.code}, {b.code})")
    stores = [f"OR[{i}, y, x, {c}] = {em.value(state.r[i, c])}" for i in range(output_registers(job))
              for c in range(4)]
    stores += ft.output(state.r[0])
    stores.append("OK[y, x] = kill")
    if job.plan.uses_texdepth:
        stores.append("OD[y, x] = dep")
    body = ["kill = False", "dep = 1.0", "xf = np.float64(x)", "yf = np.float64(y)"] + em.lines + stores
    head = [f"# ps14 fused kernel, format {KERNEL_FORMAT}, sources {SOURCES_DIGEST}, model {model!r}",
            "import math", "import numpy as np", "import numba", "from ps14.engines.compiled import shared", ""]
    head += [f"{alias} = shared({mod!r}, {qual!r})" for (mod, qual), alias in em.imports.items()]
    head += [f"{name} = {text}" for name, text in em.consts.items()]
    loop = ["", "", "@numba.njit(parallel=True, fastmath=False, cache=True, nogil=True)",
            f"def kernel({', '.join(fused_args(job))}):"]
    loop += [f"    {line}" for line in em.prologue]
    loop += ["    for y in numba.prange(O8.shape[0]):", "        for x in range(O8.shape[1]):"]
    loop += [f"            {line}" for line in body]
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


def _fused_arrays(job: Job, out: EngineOutput) -> list[Any]:
    """The fused kernel's arguments (see :func:`fused_args`)."""
    from ps14.engines import kernel_sampling as ks

    model = job.model
    dtype = model.dtype
    h, w = _grid(job.shape)
    args: list[Any] = []
    for name in sorted(job.plan.inputs):
        a = job.inputs[name]
        if isinstance(a, Affine):
            args.append(a.coefficients)
        else:
            args.append(a if a.shape == (h, w, 4) else np.reshape(a, (h, w, 4)))
    bump = np.zeros((6, 4), dtype=dtype)
    for s, m in job.bump.items():
        bump[s] = np.asarray(m, dtype=dtype)
    init = model.zeros((6, 4))
    for i, value in job.initial.items():
        init[i] = value
    args += [np.ascontiguousarray(job.constants, dtype=dtype), bump, init]
    for s in _live_stages(job):
        tex, state = job.textures[s]
        args += list(ks.stage_tables(tex, state, model)[:2])
    depth = out.depth.reshape(h, w) if out.depth is not None else np.ones((1, 1))
    args += [out.r.reshape(out.r.shape[0], h, w, 4), out.rgba8.reshape(h, w, 4), out.killed.reshape(h, w), depth]
    return args


def execute_fused(job: Job) -> EngineOutput:
    """Run a :func:`fusable` job as one kernel call over the whole frame."""
    kernel = load_kernel(job.model, fused_source(job))
    out = EngineOutput.empty(job)
    kernel(*_fused_arrays(job, out))
    return out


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


def load_kernel(model: NumberModel, source: str) -> Any:
    """The compiled kernel of a generated source (in-process cache, then numba's disk cache)."""
    key = (model, source)
    with _LOCK:
        got = _KERNELS.get(key)
        if got is not None:
            return got
        digest = hashlib.sha256(source.encode()).hexdigest()[:24]
        name = f"ps14_kernel_{digest}"
        path = cache_dir() / f"{name}.py"
        if not path.exists() or path.read_text() != source:
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(source)
            os.replace(tmp, path)  # atomic: concurrent processes never import a partial file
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


def is_compiled(job: Job) -> bool:
    """True when this job's kernels are already compiled in this process (cheap to run)."""
    if available() and fusable(job):
        return (job.model, fused_source(job)) in _KERNELS
    return all(not seg.kernel or (job.model, kernel_source(job, seg)) in _KERNELS
               for seg in segments(job.plan.steps))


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


def execute(job: Job, tile: int = MIN_TILE, fuse: bool = True) -> EngineOutput:
    """Run a job: one fused kernel when :func:`fusable` (and ``fuse``), else per tile each kernel
    segment compiled and each texture step by the numpy engine."""
    from ps14.engines import vector

    if fuse and fusable(job):
        return execute_fused(job)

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
                kernel(r_flat, consts, v0, v1, bump)
            else:
                vector.run_step(job, state, job.plan.steps[seg.start], live)
        views.store(idx, state, job.model)
    return out


__all__ = ["available", "execute", "execute_fused", "fusable", "fused_source", "fused_args",
           "compile_job", "is_compiled", "kernel_source", "segments", "scalar_kernel",
           "shared", "SCALAR_TWINS", "MIN_TILE"]
