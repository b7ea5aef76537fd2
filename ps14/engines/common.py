"""The steps both engines share: machine state, reading a source, computing an arithmetic
instruction, writing a destination, and forming texture coordinates.

Selectors and source modifiers are applied in :func:`read_source` only; instruction modifiers
in the model's ``finish`` called from :func:`arith_value` only; write masks in :func:`write_dest`
only. The engines differ in how they walk pixels and steps, never in what a step computes.

Arrays here have a pixel shape ``P`` in front of the component axis: ``()`` for one pixel in the
reference engine, ``(n,)`` or ``(h, w)`` for a tile in the vectorised engine.
"""

from __future__ import annotations

import os
import sys
import threading
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ps14 import isa
from ps14.models.base import Array, NumberModel, clip, negative, select
from ps14.tree import Dest, Instruction, Source

#: Texture coordinates are finite everywhere past the input: a NaN interpolant reads as 0 and
#: anything beyond +-2**20 (infinities included) as +-2**20, a value far outside every texture
#: yet exact in float64 addressing maths. Float models' registers used as coordinates get the
#: same treatment.
COORD_LIMIT = float(2 ** 20)
#: How :func:`ps14.engines.compiled.scalar_kernel` compiles the shared steps below: no Python
#: zero-division checks (every division here is guarded by a test of its divisor).
NUMBA_OPTIONS: dict[str, Any] = {"error_model": "numpy"}


def quiet_floats() -> Any:
    """numpy's error handling for engine work (a context manager): overflow, invalid and divide
    ignored. The float models compute IEEE results on purpose (an overflow is +-inf, inf - inf is
    NaN; the documented rules take it from there: range clamps, NaN -> 0 at coordinates and output)
    and the conversions of hostile inputs saturate, so numpy's RuntimeWarnings would only report the
    documented behaviour, once per tile. ``ps14.machine.run`` enters it around the whole job (numpy
    keeps this state per thread; the numpy engine's forked workers inherit it)."""
    return np.errstate(over="ignore", invalid="ignore", divide="ignore")


# -- shared steps of texture coordinates and texdepth ----------------------------------------------
# Written with operators and ps14.models.base's ``clip``/``select``, so that the same function body
# runs on arrays here (numpy and reference engines) and, compiled by numba with those helpers bound
# to their scalar twins, on one pixel's scalars in the compiled engine (ps14.engines.compiled).

def finite_coord(x: Any) -> Any:
    """A coordinate made finite: NaN -> 0, then limited to +-:data:`COORD_LIMIT` (infinities
    included). What every t# interpolant gets at input, and every coordinate after a divide or
    read from a float register (arrays or one scalar, float64)."""
    return clip(select(x != x, 0.0, x), -COORD_LIMIT, COORD_LIMIT)


def divide(num: Any, den: Any) -> Any:
    """x/d with the documented zero rule: ``x' = 1.0`` when the divisor is 0 (spec 5.3 [M19]).
    A quotient of finite operands may still overflow to +-inf (or be NaN from inf/inf when a float
    register is the coordinate); :func:`texture_coords` makes it finite afterwards."""
    zero = den == 0
    return select(zero, 1.0, num / select(zero, 1.0, den))


def depth_ratio(r: Any, g: Any) -> Any:
    """texdepth's value from r5.r and r5.g as float64: r / g, 1.0 where g is 0 or the quotient
    is NaN, clamped to [0, 1] (spec 4, 12.10, 12.12)."""
    d = divide(r, g)
    return clip(select(d != d, 1.0, d), 0.0, 1.0)


def texcoord_input(a: NDArray[Any]) -> NDArray[np.float64]:
    """Interpolated texture coordinates as the machine holds them: float32 precision (the
    interpolators' on every implementation), widened to float64, made finite (:func:`finite_coord`)."""
    with np.errstate(over="ignore"):  # beyond float32 is +-inf, which finite_coord limits
        x = np.asarray(a, dtype=np.float32).astype(np.float64)
    return np.asarray(finite_coord(x))


@dataclass
class MachineState:
    """Registers of one pixel (pixel shape ``()``) or of a tile of pixels.

    Attributes
    ----------
    r: (6, *P, 4) temporaries in the model's representation.
    t: six (*P, 4) float64 texture coordinate arrays (float32 interpolants, widened); None where
        the program does not read that set.
    v: two (*P, 4) colour inputs in the model's representation (None where not read).
    c: (8, 4) constants in the model's representation.
    killed: (*P) bool, set by texkill.
    depth: (*P) float64 in [0, 1], set by texdepth (else None).
    """

    r: Array
    t: list[Any]
    v: list[Any]
    c: Array
    killed: NDArray[np.bool_]
    depth: NDArray[np.float64] | None = None
    bump: dict[int, tuple[Any, Any, Any, Any]] = field(default_factory=dict)

    def file(self, letter: str) -> Any:
        if letter == "r":
            return self.r
        return {"t": self.t, "v": self.v, "c": self.c}[letter]


def _lanes(x: Array, comps: list[int]) -> Array:
    """``x[..., comps]``, as a view where the components are one run or all the same."""
    first = comps[0]
    if comps == list(range(first, first + len(comps))):
        return x[..., first:first + len(comps)]
    if all(c == first for c in comps):
        # A replicate: a broadcast view of one component, no copy.
        return np.broadcast_to(x[..., first:first + 1], x.shape[:-1] + (len(comps),))
    return x[..., comps]


#: Frames of at least this many pixels recycle their output arrays (:meth:`EngineOutput.empty`).
RECYCLE_PIXELS = 1 << 16
#: The most recent output arrays per (shape, register dtype, depth), at most :data:`_POOL_SIZE`.
_POOL: dict[tuple[Any, ...], tuple[NDArray[Any], ...]] = {}
_POOL_SIZE = 6
_POOL_LOCK = threading.Lock()


def _refcount(arrays: tuple[NDArray[Any], ...], i: int) -> int:
    return sys.getrefcount(arrays[i])


#: What :func:`_refcount` reports for an array that only a pool tuple references.
_UNUSED_REFS = _refcount((np.empty(1),), 0)


def _unused(arrays: tuple[NDArray[Any], ...]) -> bool:
    """True when nothing outside the pool references any of ``arrays`` (no Result, view or buffer
    holds them: a view keeps its base array referenced)."""
    return all(_refcount(arrays, i) <= _UNUSED_REFS for i in range(len(arrays)))


def _recycled(key: tuple[Any, ...], fresh: Any) -> tuple[NDArray[Any], ...]:
    with _POOL_LOCK:
        got = _POOL.get(key)
        if got is not None and _unused(got):
            return got
        arrays: tuple[NDArray[Any], ...] = fresh()
        _POOL.pop(key, None)
        _POOL[key] = arrays
        while len(_POOL) > _POOL_SIZE:
            del _POOL[next(iter(_POOL))]
        return arrays


def storage_dtype(model: NumberModel) -> np.dtype[Any]:
    """The narrowest exact dtype for final registers: int16 when a fixed model's clamp fits it.

    Working registers are int64 (wide intermediates); results are stored narrow because a frame's
    six registers in int64 cost more in memory traffic than the whole arithmetic of a listing.
    """
    lo, hi = getattr(model, "qmin", None), getattr(model, "qmax", None)
    if model.kind == "fixed" and lo is not None and hi is not None and -32768 <= lo and hi <= 32767:
        return np.dtype(np.int16)
    return model.dtype


def output_registers(job: Any) -> int:
    """How many final temporaries an engine stores: all six, or only r0 with ``skip_dead`` (the
    others are then not part of the result)."""
    return 1 if job.skip_dead else 6


@dataclass
class EngineOutput:
    """What an engine hands back: final temporaries, framebuffer bytes, kill mask and depth, per pixel.

    The float colour is not stored: :class:`ps14.machine.Result` derives it from r0 when asked
    (the model's ``output``, the same function the engines apply for ``rgba8``).

    Attributes
    ----------
    r: (k, *P, 4) final temporaries r0..r(k-1) in the model's representation (k = 6, or 1 with
        ``skip_dead``), stored in :func:`storage_dtype` (int16 codes for the s3.12 models).
    rgba8: (*P, 4) uint8, r0 after the model's output conversion.
    killed: (*P) bool. depth: (*P) float64, or None without texdepth (1.0 where not written).
    """

    r: Array
    rgba8: NDArray[np.uint8]
    killed: NDArray[np.bool_]
    depth: NDArray[np.float64] | None

    @staticmethod
    def empty(job: Any, shared: bool = False) -> EngineOutput:
        """Output arrays for a job; every engine writes every element of them (depth starts at 1.0).

        A large frame reuses the arrays of an earlier frame of its shape once no result, or view
        of one, references them any more: fresh memory costs its page faults on first touch, tens
        of ms per 1024x1024 frame. ``shared``: in shared memory, for forked workers to write
        (:func:`ps14.engines.forking.shared_empty`).
        """
        shape = job.shape
        rdt = np.dtype(storage_dtype(job.model))
        depth = bool(job.plan.uses_texdepth)
        k = output_registers(job)

        if shared:
            from ps14.engines.forking import shared_empty as new
        else:
            new = np.empty

        def fresh() -> tuple[NDArray[Any], ...]:
            return (new((k, *shape, 4), dtype=rdt), new(shape + (4,), dtype=np.uint8),
                    new(shape, dtype=bool), new(shape if depth else (0,), dtype=np.float64))

        if int(np.prod(shape, dtype=np.int64)) >= RECYCLE_PIXELS:
            # (Shared staging is kept per process: a fork of the caller's own inherits the mapping,
            # and two processes writing one staging buffer would copy each other's tiles.)
            arrays = _recycled((shape, rdt.str, depth, k, shared and os.getpid()), fresh)
        else:
            arrays = fresh()
        if depth:
            arrays[3].fill(1.0)
        r, rgba8, killed, depth_values = arrays
        return EngineOutput(r, rgba8, killed, depth_values if depth else None)

    def flat_views(self) -> EngineOutput:
        """The same arrays seen with one pixel axis (for batches of any shape)."""
        return EngineOutput(self.r.reshape(self.r.shape[0], -1, 4), self.rgba8.reshape(-1, 4),
                            self.killed.reshape(-1), None if self.depth is None else self.depth.reshape(-1))

    def store(self, idx: tuple[Any, ...], state: MachineState, model: NumberModel) -> None:
        """Write one tile's (or pixel's) final state at ``idx``."""
        k = self.r.shape[0]
        self.r[(slice(None), *idx)] = state.r[:k]
        self.rgba8[idx] = model.output(state.r[0])[1]
        self.killed[idx] = state.killed
        if self.depth is not None and state.depth is not None:
            self.depth[idx] = state.depth


class SymbolicModel:
    """The shape of a stand-in number model that the code generators run the shared step code
    with (the compiled engine's ``Tracer``, the plane engine's ``Recorder``): every primitive of
    the model interface goes through :meth:`_apply`, which maps it elementwise over (6, 4)-style
    object arrays of symbolic values; the op overrides and the phase rule stay the model's own."""

    model: NumberModel

    def _apply(self, name: str, values: Sequence[Any], static: tuple[Any, ...] = ()) -> Any:
        raise NotImplementedError

    def source(self, x: Any, modifier: str) -> Any:
        return self._apply("source", [x], (modifier,))

    def finish(self, e: Any, shift: int, saturate: bool) -> Any:
        return self._apply("finish", [e], (shift, saturate))

    def override(self, opcode: str) -> Any:
        return self.model.override(opcode)

    def at_phase(self, alpha: Any) -> Any:
        return self.model.at_phase(alpha)

    def __getattr__(self, name: str) -> Any:
        # lift, mul, add, sub, comp, gt_half, ge_zero, where and model-specific ones (bem_term).
        if name.startswith("_"):
            raise AttributeError(name)
        return lambda *values: self._apply(name, values)


def read_source(model: NumberModel, state: MachineState, src: Source,
                comps: tuple[int, ...] = (0, 1, 2, 3)) -> Array:
    """An arithmetic source: register, then selector, then source modifier (spec 5.6 step 1).

    Only the components ``comps`` of the result are formed (those the instruction will use);
    modifiers are per component, so this never changes a value.
    """
    x = state.file(src.reg.file)[src.reg.index]
    return model.source(_lanes(x, [src.swizzle[c] for c in comps]), src.modifier)


def arith_value(model: NumberModel, instr: Instruction, state: MachineState) -> Array:
    """What an arithmetic instruction writes, for its masked components: op, shift, rounding, clamp.

    Returns an array whose last axis is the written components (or 1, replicated to them).
    """
    assert instr.dest is not None
    info = instr.info
    body = model.override(instr.opcode) or info.semantic
    assert body is not None, f"{instr.opcode} has no arithmetic body"
    comps = instr.dest.components
    srcs = [read_source(model, state, s, info.reads or comps) for s in instr.sources]
    env = isa.OpEnv(bump=state.bump.get(instr.dest.reg.index))
    value = body(model, srcs, env)
    if info.reads is not None and np.shape(value)[-1] != 1:
        value = value[..., [info.reads.index(c) for c in comps]]
    return model.finish(value, instr.shift, instr.saturate)


def run_slot(model: Any, state: MachineState, instrs: Sequence[Instruction]) -> None:
    """One arithmetic slot: a co-issued pair reads the registers as they were before the pair,
    so both halves are computed before either is written."""
    values = [arith_value(model, ins, state) for ins in instrs]
    for ins, value in zip(instrs, values, strict=True):
        assert ins.dest is not None
        write_dest(state.r[ins.dest.reg.index], ins.dest, value)


def write_dest(target: Array, dest: Dest, value: Array) -> None:
    """Write ``value`` into a register's (*P, 4) array through the mask.

    ``value``'s last axis holds the masked components, or 1 (replicated), or components 0..k-1
    of which the masked ones are taken (a texture result: texld's four, texcrd's x, y, z).
    """
    comps = list(dest.components)
    if np.shape(value)[-1] not in (len(comps), 1):
        value = value[..., comps]
    first = comps[0]
    if comps == list(range(first, first + len(comps))):
        target[..., first:first + len(comps)] = value
    else:
        target[..., comps] = np.broadcast_to(value, target.shape[:-1] + (len(comps),))


def texture_coords(model: NumberModel, state: MachineState, src: Source) -> NDArray[np.float64]:
    """The (*P, 3) float64 coordinates a texld/texcrd source gives: selector, then _dz/_dw divide.

    ``t#`` sources are the float interpolants; ``r#`` sources (phase 2 texld) go through the
    model's ``coord`` conversion. ``.xyw`` selects x, y, w; ``_dw`` divides x and y by w and
    ``_dz`` by z (the third coordinate is then 1, as the divide makes it).
    """
    raw = state.file(src.reg.file)[src.reg.index]
    # t# inputs are finite already (texcoord_input); so are fixed-point registers, always small.
    finite = src.reg.file == "t" or model.kind == "fixed"
    x = raw if src.reg.file == "t" else model.coord(raw)
    if src.modifier in ("dz", "dw"):
        d = x[..., 2] if src.modifier == "dz" else x[..., 3]
        with np.errstate(over="ignore", invalid="ignore"):  # made finite below
            xyz = np.stack([divide(x[..., 0], d), divide(x[..., 1], d), np.ones_like(d)], axis=-1)
        # x/d of finite values overflows for a tiny divisor: a t# with w = 1e-30, or (float models)
        # a register; only a fixed-point register divided by another (|x| <= 8, |d| >= 2**-12)
        # stays small.
        finite = src.reg.file == "r" and model.kind == "fixed"
    elif src.swizzle == isa.SEL_XYW:
        xyz = x[..., [0, 1, 3]]
    else:
        xyz = x[..., :3]  # a view: callers only read coordinates
    if finite:
        return xyz
    return np.asarray(finite_coord(xyz))


def texcrd_value(model: NumberModel, state: MachineState, src: Source) -> Array:
    """texcrd's (*P, 3) x, y, z register values: the coordinates converted by the model (texcrd
    never writes w, which stays unset)."""
    return model.texcoord(texture_coords(model, state, src))


def kill_mask(model: NumberModel, state: MachineState, reg_file: str, index: int) -> NDArray[np.bool_]:
    """texkill: any of x, y, z strictly below zero (w ignored, spec 4)."""
    x = state.file(reg_file)[index][..., :3]
    neg = negative(x) if reg_file == "t" else model.negative(x)
    return np.asarray(np.asarray(neg).any(axis=-1))


def depth_value(model: NumberModel, r5: Array) -> NDArray[np.float64]:
    """texdepth: r5.r / r5.g, 1.0 where r5.g is 0, clamped to [0, 1] (spec 4, 12.10, 12.12)."""
    x = model.to_float(r5)
    with np.errstate(over="ignore", invalid="ignore"):  # inf/inf and overflow: the rule's NaN and clamp
        return np.asarray(depth_ratio(x[..., 0], x[..., 1]))

