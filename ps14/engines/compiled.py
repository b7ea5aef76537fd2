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

from ps14.engines.common import EngineOutput, MachineState, arith_value, write_dest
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
KERNEL_FORMAT = 2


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
            jitted = numba.njit(clone)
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
    head = [f"# ps14 compiled kernel, format {KERNEL_FORMAT}, model {model!r}", "import numpy as np",
            "import numba", "from ps14.engines.compiled import shared", ""]
    head += [f"{alias} = shared({mod!r}, {qual!r})" for (mod, qual), alias in em.imports.items()]
    head += [f"{name} = {text}" for name, text in em.consts.items()]
    loop = ["", "", "@numba.njit(parallel=True, fastmath=False, cache=True, nogil=True)",
            "def kernel(R, C, V0, V1, B):", "    for p in numba.prange(R.shape[1]):"]
    loop += [f"        {line}" for line in body] or ["        pass"]
    return "\n".join(head + loop) + "\n"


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


def execute(job: Job, tile: int = MIN_TILE) -> EngineOutput:
    """Run a job: per tile, each kernel segment compiled, each texture step by the numpy engine."""
    from ps14.engines import vector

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


__all__ = ["available", "execute", "compile_job", "is_compiled", "kernel_source", "segments", "scalar_kernel",
           "shared", "SCALAR_TWINS", "MIN_TILE"]
