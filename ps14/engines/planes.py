"""Registers as planes: the numpy engine's program, traced once per job and replayed per tile.

A tile's register component is a *plane*: a contiguous 1-D array of the tile's pixels, or a scalar
where every pixel holds the same value (a constant, a register not yet written, an alpha the phase
marker zeroed). On planes a selector or a replicate is a choice of references, a write mask a
rebinding of references, and only the components an instruction writes are ever computed.

How the program is made
-----------------------
Nothing here restates a semantic. :func:`trace` runs the *same* step code as every engine
(:func:`ps14.engines.common.run_slot`, :func:`~ps14.engines.common.arith_value`,
:func:`~ps14.engines.common.write_dest`, the opcode bodies of :mod:`ps14.isa`, the model's
``override`` bodies and ``at_phase``) on registers that are (6, 4) numpy object arrays of
:class:`Sym`, with :class:`Recorder` as the model: a stand-in whose primitives record a call of the
model's *shared primitive* (``fn, extra = model.kernel_call(name, *static)``, the function the
model's own numpy methods call, e.g. :func:`ps14.models.fixed.fx_finish`) per component, exactly as
:class:`ps14.engines.compiled.Tracer` emits one. The texture steps record calls of the common
functions (:func:`~ps14.engines.common.texture_coords`, :func:`~ps14.engines.common.texcrd_value`,
:func:`~ps14.engines.common.kill_mask`, :func:`~ps14.engines.common.depth_value`) and the sampler
on the planes they read, stacked into (pixels, k) arrays.

What the recording adds is bookkeeping that never changes a value: a call whose operands are all
scalars is computed once, at trace time (the same function on the same scalars); a call repeated
with the same operands is recorded once (the shared primitives are pure); a call that hands back
its operand itself (a "none" source modifier) is not recorded; a call whose result nothing reads
is dropped; a plane is released after its last read. Operands are converted to the
model dtype where the model's methods convert them (``source``, ``lift``, ``mul``, ``finish``) and
where the reference engine's registers (arrays of the model dtype) would cast a written value.

Replaying (:meth:`CallGraph.run`) is then one Python call per recorded call and tile.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ps14 import isa
from ps14.analysis import slot_instructions
from ps14.engines.common import (
    MachineState,
    SymbolicModel,
    depth_value,
    kill_mask,
    run_slot,
    texcrd_value,
    texture_coords,
    write_dest,
)
from ps14.models.base import NumberModel
from ps14.program import ArithStep, PhaseStep, Plan, TexStep
from ps14.tree import Instruction, Source

#: The slot of the tile context (:class:`TileContext`) in every program.
CTX = 0


class Sym:
    """A per-pixel value of the traced program.

    Attributes
    ----------
    slot: its index in a tile's value list.
    dtype: the dtype of its plane (``None`` for a non-plane value, e.g. a t# block).
    value: the scalar for a value that is the same at every pixel, else ``None``.
    """

    __slots__ = ("slot", "dtype", "value")

    def __init__(self, slot: int, dtype: Any, value: Any = None):
        self.slot, self.dtype, self.value = slot, dtype, value

    def __repr__(self) -> str:
        return f"Sym({self.slot}{'' if self.value is None else f'={self.value!r}'})"


@dataclass
class Node:
    """One recorded call: ``fn(*values of ins, *extra)`` into ``outs`` (one slot, or a tuple of slots
    for a call returning a tuple); ``root`` calls (texkill, texdepth) act on the tile context."""

    fn: Callable[..., Any]
    ins: tuple[int, ...]
    extra: tuple[Any, ...]
    outs: int | tuple[int, ...]
    root: bool = False


@dataclass
class TileContext:
    """What a tile's non-arithmetic calls read and set.

    Attributes
    ----------
    n: pixels of the tile. rows: its image rows (0 for a batch). lo, hi, y0, y1: where it is in
    the frame (flat pixels; image rows). killed: (n,) bool or None (no texkill ran). depth: (n,)
    float64 or None. data: what the job's input readers need (:class:`ps14.engines.vector`).
    """

    n: int
    rows: int
    lo: int
    hi: int
    y0: int
    y1: int
    data: Any
    killed: NDArray[np.bool_] | None = None
    depth: NDArray[np.float64] | None = None


@dataclass
class CallGraph:
    """The calls a plan makes on one tile, traced once per job with the number model: a straight-line
    sequence of primitive calls over slots, which the numpy engine replays on every tile; slot
    :data:`CTX` holds the tile context.

    Attributes
    ----------
    template: the initial value list (scalars of constant values in their slots).
    nodes: the recorded calls, in order.
    final: (6, 4) the slot of each register component after the last step.
    """

    dtype: np.dtype[Any]
    template: list[Any] = field(default_factory=lambda: [None])
    nodes: list[Node] = field(default_factory=list)
    final: list[list[int]] = field(default_factory=list)
    _consts: dict[tuple[Any, ...], Sym] = field(default_factory=dict)
    _seen: dict[tuple[Any, ...], Sym] = field(default_factory=dict)
    _probes: dict[tuple[Any, ...], tuple[Any, int | None]] = field(default_factory=dict)
    _steps: list[tuple[Any, ...]] = field(default_factory=list)
    #: The dtype of each recorded plane's slot (None for a non-plane value, e.g. a t# block).
    _dtypes: dict[int, Any] = field(default_factory=dict)

    # -- recording ------------------------------------------------------------------------------
    def const(self, value: Any) -> Sym:
        """A value that is the same at every pixel (a numpy scalar)."""
        v = value if isinstance(value, np.generic) else np.asarray(value)[()]
        key = (v.dtype.str, v.tobytes())
        got = self._consts.get(key)
        if got is None:
            got = Sym(len(self.template), v.dtype, v)
            self.template.append(v)
            self._consts[key] = got
        return got

    def _slot(self) -> int:
        self.template.append(None)
        return len(self.template) - 1

    def call(self, fn: Callable[..., Any], args: Sequence[Sym], extra: tuple[Any, ...],
             extra_key: Any = None) -> Sym:
        """Record ``fn(*args, *extra)`` of planes (computed now when every operand is a scalar).

        ``extra_key``: a hashable stand-in for ``extra`` that tells its values apart bit for bit
        (default: made from ``extra``, which costs a little per call).
        """
        if all(a.value is not None for a in args):
            return self.const(fn(*[a.value for a in args], *extra))
        if extra_key is None:
            extra_key = _key(extra)
        key = (fn, tuple(a.slot for a in args), extra_key)
        got = self._seen.get(key)
        if got is not None:
            return got
        # The result's dtype, from a call on two-pixel stand-ins of the operands (once per function,
        # operand kinds and constants); a call that hands back one of its operands itself (a "none"
        # source modifier, a float lift) is not recorded.
        pkey = (fn, tuple(a.dtype if a.value is None else a.slot for a in args), extra_key)
        probed = self._probes.get(pkey)
        if probed is None:
            stand_ins = [np.zeros(2, dtype=a.dtype) if a.value is None else a.value for a in args]
            with np.errstate(all="ignore"):
                probe = fn(*stand_ins, *extra)
            same = [k for k, x in enumerate(stand_ins) if probe is x and args[k].value is None]
            probed = self._probes[pkey] = (np.asarray(probe).dtype, same[0] if same else None)
        dtype, same_as = probed
        if same_as is not None:
            self._seen[key] = args[same_as]
            return args[same_as]
        out = Sym(self._slot(), dtype)
        self._dtypes[out.slot] = dtype
        self.nodes.append(Node(fn, tuple(a.slot for a in args), extra, out.slot))
        self._seen[key] = out
        return out

    def cast(self, x: Sym, dtype: np.dtype[Any]) -> Sym:
        """``x`` in ``dtype`` (what ``np.asarray(x, dtype)`` or a store into a register array does)."""
        if x.dtype == dtype:
            return x
        return self.call(_as_dtype, [x], (dtype,))

    def tile_call(self, fn: Callable[..., Any], args: Sequence[Sym], extra: tuple[Any, ...], n_out: int,
                  dtype: Any, root: bool = False) -> list[Sym]:
        """Record ``fn(context, *args, *extra)``, a call on the tile (inputs, texture steps); it
        returns ``n_out`` values of ``dtype`` (one value, or a tuple of them)."""
        outs = [Sym(self._slot(), dtype) for _ in range(n_out)]
        for o in outs:
            self._dtypes[o.slot] = None if dtype is None else np.dtype(dtype)
        slots: int | tuple[int, ...] = outs[0].slot if n_out == 1 else tuple(o.slot for o in outs)
        self.nodes.append(Node(fn, (CTX, *(a.slot for a in args)), extra, slots, root))
        return outs

    # -- finishing --------------------------------------------------------------------------------
    def finish(self, final: NDArray[Any], keep: int, model: NumberModel | None = None) -> None:
        """Keep what registers r0..r(keep-1) and the root calls need; with ``model``, compute in
        int32 where that is exact (:func:`narrow`); plan the releases."""
        self.final = [[final[i, c].slot for c in range(4)] for i in range(6)]
        needed = {s for i in range(keep) for s in self.final[i]}
        kept: list[Node] = []
        for node in reversed(self.nodes):
            outs = (node.outs,) if isinstance(node.outs, int) else node.outs
            if node.root or any(s in needed for s in outs):
                kept.append(node)
                needed.update(node.ins)
        kept.reverse()
        self.nodes = kept
        if model is not None:
            narrow(self, model)
        self.nodes = _group_texlds(self.nodes)
        kept = self.nodes
        # Release each plane after its last read (the final registers stay).
        last: dict[int, int] = {}
        for k, node in enumerate(kept):
            for s in node.ins:
                last[s] = k
        stay = {CTX} | {s for i in range(keep) for s in self.final[i]} | {c.slot for c in self._consts.values()}
        frees: list[list[int]] = [[] for _ in kept]
        for s, k in last.items():
            if s not in stay:
                frees[k].append(s)
        self._steps = [(n.fn, n.ins, n.extra, n.outs, tuple(f)) for n, f in zip(kept, frees, strict=True)]
        self._seen.clear()
        self._probes.clear()

    # -- replaying --------------------------------------------------------------------------------
    def run(self, ctx: TileContext) -> list[Any]:
        """Run the program on one tile; returns the value list (final registers in :attr:`final`)."""
        vals = list(self.template)
        vals[CTX] = ctx
        for fn, ins, extra, outs, frees in self._steps:
            value = fn(*[vals[i] for i in ins], *extra)
            if type(outs) is int:
                vals[outs] = value
            elif outs:
                for s, v in zip(outs, value, strict=True):
                    vals[s] = v
            for s in frees:
                vals[s] = None
        return vals


def _key(extra: tuple[Any, ...]) -> tuple[Any, ...]:
    """A hashable key of constant arguments that tells -0.0 from 0.0 (and float32 from float64)."""
    return tuple((type(e), e.tobytes()) if isinstance(e, np.generic) else (type(e), repr(e)) for e in extra)


def _as_dtype(x: Any, dtype: np.dtype[Any]) -> Any:
    return np.asarray(x, dtype=dtype)


class Recorder(SymbolicModel):
    """A stand-in number model whose primitives record calls on :class:`Sym` planes.

    Every primitive maps elementwise over object arrays (numpy broadcasting does the component
    shapes, as for real values) and records ``fn(*operands, *extra)`` with
    ``fn, extra = model.kernel_call(name, *static)``.
    """

    #: The primitives whose model methods convert their operands to the model dtype.
    CONVERTS = frozenset({"source", "lift", "mul", "finish"})

    def __init__(self, model: NumberModel, prog: CallGraph):
        self.model, self.prog = model, prog
        self.dtype = np.dtype(model.dtype)
        self._ufuncs: dict[tuple[Any, ...], Any] = {}

    def sym(self, x: Any) -> Sym:
        """An operand as a :class:`Sym` (plain numbers, e.g. at_phase's zero, in the model dtype)."""
        return x if isinstance(x, Sym) else self.prog.const(self.dtype.type(x))

    def _ufunc(self, name: str, n: int, static: tuple[Any, ...]) -> Any:
        key = (name, n, static)
        got = self._ufuncs.get(key)
        if got is None:
            fn, extra = self.model.kernel_call(name, *static)
            prog, dtype, sym, converts = self.prog, self.dtype, self.sym, name in self.CONVERTS
            extra_key = _key(extra)

            def record(*args: Any) -> Sym:
                xs = [sym(a) for a in args]
                if converts:
                    xs = [prog.cast(x, dtype) for x in xs]
                out = prog.call(fn, xs, extra, extra_key)
                return prog.cast(out, dtype) if name == "finish" else out

            got = self._ufuncs[key] = np.frompyfunc(record, n, 1)
        return got

    def _apply(self, name: str, values: Sequence[Any], static: tuple[Any, ...] = ()) -> Any:
        return self._ufunc(name, len(values), static)(*values)



# -- the tile calls ---------------------------------------------------------------------------------

def coordinate_components(src: Source) -> set[int]:
    """The components a texld/texcrd source reads (x, y, the third of its selector, the divisor)."""
    comps = {0, 1, 3 if src.swizzle == isa.SEL_XYW else 2}
    if src.modifier == "dz":
        comps.add(2)
    elif src.modifier == "dw":
        comps.add(3)
    return comps


def stack(planes: Sequence[Any], n: int, dtype: Any) -> NDArray[Any]:
    """(n, k) values of k planes (scalars broadcast), component-major: each column contiguous."""
    block = np.empty((len(planes), n), dtype=dtype)
    for c, p in enumerate(planes):
        block[c] = p
    return block.T


@dataclass(frozen=True)
class TexArgs:
    """What a texture call needs besides its planes: the model, the instruction, the register
    file it reads (t: a block; r: k component planes) and the dtype of those planes."""

    model: NumberModel
    instr: Instruction
    file: str
    dtype: Any
    stage: Any = None
    quads: bool = False
    #: The dtype of the planes it returns (default: the model dtype; see :func:`narrow`).
    out_dtype: Any = None


def _state(ctx: TileContext, args: TexArgs, index: int, raw: Sequence[Any]) -> MachineState:
    """A machine state holding the one register a common texture function reads, as (n, k)."""
    value = raw[0] if args.file == "t" else stack(raw, ctx.n, args.dtype)
    regs: list[Any] = [None] * 6
    regs[index] = value
    return MachineState(r=regs, t=regs, v=[None, None], c=None, killed=np.zeros(0, dtype=bool))  # type: ignore[arg-type]


def _columns(value: Any, k: int, dtype: Any) -> tuple[Any, ...]:
    a = np.asarray(value, dtype=dtype)
    return tuple(a[:, c] for c in range(k))


def texcrd_call(ctx: TileContext, *raw_and_args: Any) -> tuple[Any, ...]:
    *raw, args = raw_and_args
    src = args.instr.sources[0]
    state = _state(ctx, args, src.reg.index, raw)
    as_dtype = getattr(args.model, "texcoord_as", None) if args.out_dtype is not None else None
    if as_dtype is not None:
        # texcrd_value's conversion, straight into the narrowed dtype (see narrow).
        return _columns(as_dtype(texture_coords(args.model, state, src), args.out_dtype), 3, args.out_dtype)
    return _columns(texcrd_value(args.model, state, src), 3, args.out_dtype or args.model.dtype)


def texld_call(ctx: TileContext, *raw_and_args: Any) -> tuple[Any, ...]:
    from ps14.textures.sampler import sample, sample_registers, uses_lod

    *raw, args = raw_and_args
    src = args.instr.sources[0]
    tex, sampler_state = args.stage
    scale = getattr(args.model, "coord_scale", None)
    if args.file == "r" and scale is not None and src.modifier not in ("dz", "dw") and src.swizzle != isa.SEL_XYW:
        # A register as an undivided x, y, z coordinate: texture_coords would give q / scale; the
        # sampler may address with q itself (same results, see sample_registers).
        q = [np.broadcast_to(np.asarray(v), (ctx.n,)) for v in raw[:3]]
        planes = np.empty((4, ctx.n), dtype=args.out_dtype or args.model.dtype)
        if sample_registers(tex, q, scale, args.model, sampler_state, out=planes.T) is not None:
            return tuple(planes)
    coords = texture_coords(args.model, _state(ctx, args, src.reg.index, raw), src)
    if args.quads and uses_lod(tex, sampler_state):
        # The image layout only matters to the LOD (a copy: the coordinates are component-major).
        coords = coords.reshape(ctx.rows, -1, 3)
    if args.out_dtype is not None:
        # Straight into component planes of the narrowed dtype (see narrow).
        planes = np.empty((4, ctx.n), dtype=args.out_dtype)
        sample(tex, coords, args.model, sampler_state, out=planes.T)
        return tuple(planes)
    value = sample(tex, coords, args.model, sampler_state).reshape(ctx.n, 4)
    return _columns(value, 4, args.model.dtype)


def texld_group_call(ctx: TileContext, *raw_and_args: Any) -> tuple[Any, ...]:
    """Several texld of one t# source (:func:`_group_texlds`): the coordinates formed once, the
    samples taken together (:func:`ps14.textures.sampler.sample_many`); their four planes each."""
    from ps14.textures.sampler import sample_many

    *raw, group = raw_and_args
    first: TexArgs = group[0]
    src = first.instr.sources[0]
    coords = texture_coords(first.model, _state(ctx, first, src.reg.index, raw), src)
    items: list[tuple[Any, Any, NDArray[Any]]] = []
    planes: list[NDArray[Any]] = []
    for args in group:
        tex, sampler_state = args.stage
        block = np.empty((4, ctx.n), dtype=args.out_dtype or args.model.dtype)
        items.append((tex, sampler_state, block.T))
        planes.extend(block)
    sample_many(items, coords, first.model)
    return tuple(planes)


def _group_texlds(nodes: list[Node]) -> list[Node]:
    """One call for the texld of a t# source that more than one stage samples with the same
    selector and modifier (the same coordinates), placed where the first was (its operands are
    inputs, ready from the start). Only where no stage computes a LOD: the call passes flat
    coordinates, which the quad LOD rule would need as an image."""
    from ps14.textures.sampler import uses_lod

    out: list[Node] = []
    first: dict[tuple[Any, ...], int] = {}
    for node in nodes:
        if node.fn is texld_call and node.extra[0].file == "t" and not uses_lod(*node.extra[0].stage):
            args: TexArgs = node.extra[0]
            src = args.instr.sources[0]
            key = (node.ins, src.swizzle, src.modifier)
            k = first.get(key)
            if k is not None:
                g = out[k]
                group = g.extra[0] if g.fn is texld_group_call else (g.extra[0],)
                outs = g.outs if isinstance(g.outs, tuple) else (g.outs,)
                assert isinstance(node.outs, tuple)
                out[k] = Node(texld_group_call, g.ins, (group + (args,),), outs + node.outs)
                continue
            first[key] = len(out)
        out.append(node)
    return out


def texkill_call(ctx: TileContext, *raw_and_args: Any) -> None:
    *raw, args = raw_and_args
    reg = args.instr.dest.reg
    kill = kill_mask(args.model, _state(ctx, args, reg.index, raw), reg.file, reg.index)
    ctx.killed = kill if ctx.killed is None else ctx.killed | kill


def texdepth_call(ctx: TileContext, r: Any, g: Any, args: TexArgs) -> None:
    ctx.depth = depth_value(args.model, stack([r, g], ctx.n, args.dtype))


def _row(syms: Sequence[Sym]) -> NDArray[Any]:
    out = np.empty(len(syms), dtype=object)
    for i, x in enumerate(syms):
        out[i] = x
    return out


# -- tracing a plan ---------------------------------------------------------------------------------

@dataclass(frozen=True)
class Inputs:
    """How a traced program reads its inputs (calls on the tile context).

    ``t_block(ctx, i, k, comps, f32)``: t#i as (n, k) float64 (:func:`common.texcoord_input`), the
    components ``comps`` filled; with ``f32`` it may hand back the same numbers in float32.
    ``color(ctx, j, c)``: component ``c`` of v#j (``model.color``), a plane of ``color_dtype``.
    """

    t_block: Callable[..., Any]
    color: Callable[..., Any]
    color_dtype: Any


def trace(plan: Plan, model: NumberModel, constants: NDArray[Any], bump: dict[int, Any], initial: NDArray[Any],
          inputs: Inputs, textures: dict[int, Any], quads: bool, live: Any, keep: int) -> CallGraph:
    """Record the program of a plan (see the module docstring).

    ``initial``: (6, 4) starting registers in the model dtype; ``live``: an
    :class:`~ps14.analysis.Analysis` to skip dead work with (or None); ``keep``: how many final
    registers (r0..) are stored.
    """
    dtype = np.dtype(model.dtype)
    prog = CallGraph(dtype)
    rec: Any = Recorder(model, prog)
    r = np.empty((6, 4), dtype=object)
    for i, c in np.ndindex(6, 4):
        r[i, c] = prog.const(dtype.type(initial[i, c]))
    consts = np.empty((8, 4), dtype=object)
    for i, c in np.ndindex(8, 4):
        consts[i, c] = prog.const(constants[i, c])
    t_comps: dict[int, set[int]] = {}
    # t# sets that only texcrd without a divide and texkill read can stay float32: model.texcoord
    # gives the same results on them as on their float64 widening (NumberModel.texcoord), and
    # texkill's sign test is the same in either width. (texld's sampler works in float64 anyway,
    # and a _dz/_dw divide must be a float64 one.)
    t_f32: dict[int, bool] = {}
    for step in plan.steps:
        if isinstance(step, TexStep):
            ins = step.instr
            assert ins.dest is not None
            if step.op in ("texld", "texcrd") and ins.sources[0].reg.file == "t":
                src = ins.sources[0]
                t_comps.setdefault(src.reg.index, set()).update(coordinate_components(src))
                narrow = step.op == "texcrd" and src.modifier not in ("dz", "dw")
                t_f32[src.reg.index] = t_f32.get(src.reg.index, True) and narrow
            elif step.op == "texkill" and ins.dest.reg.file == "t":
                t_comps.setdefault(ins.dest.reg.index, set()).update((0, 1, 2))
    t: list[Any] = [None] * 6
    for k, comps in sorted(t_comps.items()):
        extra = (k, max(comps) + 1, frozenset(comps), t_f32.get(k, True))
        t[k] = prog.tile_call(inputs.t_block, [], extra, 1, None)[0]
    v: list[Any] = [None] * 2
    for j in range(2):
        if f"v{j}" in plan.inputs:
            v[j] = _row([prog.tile_call(inputs.color, [], (j, c), 1, inputs.color_dtype)[0] for c in range(4)])
    bumps: dict[int, tuple[Any, Any, Any, Any]] = {
        s: (prog.const(m[0]), prog.const(m[1]), prog.const(m[2]), prog.const(m[3])) for s, m in bump.items()}
    state = MachineState(r=r, t=[None] * 6, v=v, c=consts, killed=np.zeros((), dtype=bool), bump=bumps)

    def reads(src_file: str, index: int, comps: set[int], k: int) -> tuple[list[Sym], str]:
        if src_file == "t":
            return [t[index]], "t"
        zero = prog.const(dtype.type(0))
        return [r[index, c] if c in comps else zero for c in range(k)], "r"

    for step in plan.steps:
        if isinstance(step, ArithStep):
            run_slot(rec, state, slot_instructions(step, live))
        elif isinstance(step, PhaseStep):
            state.r[:, 3] = rec.at_phase(state.r[:, 3])
        else:
            ins = step.instr
            assert ins.dest is not None
            if live is not None and step.op in ("texld", "texcrd") and live.dead(ins):
                continue
            if step.op in ("texld", "texcrd"):
                src = ins.sources[0]
                comps = coordinate_components(src)
                raw, f = reads(src.reg.file, src.reg.index, comps, max(comps) + 1)
                stage = textures[ins.dest.reg.index] if step.op == "texld" else None
                args = TexArgs(model, ins, f, dtype, stage, quads)
                fn = texld_call if step.op == "texld" else texcrd_call
                out = prog.tile_call(fn, raw, (args,), 4 if step.op == "texld" else 3, dtype)
                write_dest(state.r[ins.dest.reg.index], ins.dest, _row(out))
            elif step.op == "texkill":
                reg = ins.dest.reg
                raw, f = reads(reg.file, reg.index, {0, 1, 2}, 3)
                prog.tile_call(texkill_call, raw, (TexArgs(model, ins, f, dtype),), 0, None, root=True)
            elif step.op == "texdepth":
                prog.tile_call(texdepth_call, [r[5, 0], r[5, 1]], (TexArgs(model, ins, "r", dtype),), 0, None,
                               root=True)
        # A register array of the model dtype casts what is written into it.
        for i, c in np.ndindex(6, 4):
            r[i, c] = prog.cast(rec.sym(r[i, c]), dtype)
    prog.finish(r, keep, model)
    return prog


# -- int32 planes ------------------------------------------------------------------------------------
#
# A fixed-point model computes in int64, but most of a program's values are far smaller: registers
# are s3.12 (16 bits), texels at most 1.0. int32 arithmetic moves half the bytes and runs on twice
# the SIMD lanes (int64 multiplies and shifts have no fast vector forms), and it gives the same
# integers wherever no value it computes leaves the int32 range. :func:`narrow` proves that per
# recorded call with interval bounds, and leaves every other call in int64.

_I32 = np.dtype(np.int32)
_I64 = np.dtype(np.int64)
_I32_MIN, _I32_MAX = -(1 << 31), (1 << 31) - 1


class _Probe(np.ndarray):
    """An array of Python integers (object dtype: no operation can overflow) that logs the extremes
    of every integer array computed from it (by ufuncs, operators and numpy functions): what a
    primitive computes on the corners of a box of operand values, intermediates included."""

    log: list[tuple[int, int]]

    def __array_finalize__(self, obj: Any) -> None:
        self.log = getattr(obj, "log", [])

    def _wrap(self, res: Any) -> Any:
        if isinstance(res, np.ndarray) and res.dtype.kind in "iuO":
            if res.size:
                self.log.append((int(res.min()), int(res.max())))
            res = res.view(np.ndarray).view(_Probe)
            res.log = self.log
        elif isinstance(res, (int, np.integer)) and not isinstance(res, bool):
            self.log.append((int(res), int(res)))
        return res

    def __array_ufunc__(self, ufunc: Any, method: str, *inputs: Any, **kwargs: Any) -> Any:
        args = [x.view(np.ndarray) if isinstance(x, _Probe) else x for x in inputs]
        if "out" in kwargs:
            kwargs["out"] = tuple(o.view(np.ndarray) if isinstance(o, _Probe) else o for o in kwargs["out"])
        return self._wrap(getattr(ufunc, method)(*args, **kwargs))

    def __array_function__(self, func: Any, types: Any, args: Any, kwargs: Any) -> Any:
        return self._wrap(super().__array_function__(func, types, args, kwargs))


def corner_bounds(fn: Callable[..., Any], values: list[list[Any]], extra: tuple[Any, ...]
                   ) -> tuple[tuple[int, int] | None, tuple[int, int] | None]:
    """``fn(*operands, *extra)`` on every corner of a box of operands (``values``: each operand's
    candidate values: an interval's two ends, a constant, or False and True), in Python integers:
    the bounds of its result (None unless integer) and of everything it computes on the way (None:
    nothing)."""
    grids = np.meshgrid(*[np.array(v, dtype=object if not isinstance(v[0], bool) else bool) for v in values],
                        indexing="ij")
    log: list[tuple[int, int]] = []
    probes = []
    for g in grids:
        a = g.reshape(-1)
        if a.dtype == object:
            pa = a.view(_Probe)
            pa.log = log
            probes.append(pa)
        else:
            probes.append(a)
    if not any(isinstance(p, _Probe) for p in probes):
        return None, None
    with np.errstate(all="ignore"):
        res = np.asarray(fn(*probes, *extra))
    out = (int(res.min()), int(res.max())) if res.dtype.kind in "iuO" and res.size else None
    if out is not None:
        log.append(out)
    every = (min(lo for lo, _ in log), max(hi for _, hi in log)) if log else None
    return out, every


def _fits(bounds: tuple[int, int] | None) -> bool:
    return bounds is not None and _I32_MIN <= bounds[0] and bounds[1] <= _I32_MAX


def narrow(prog: CallGraph, model: NumberModel) -> None:
    """Compute in int32 the calls of ``prog.nodes`` where that gives the int64 results exactly.

    Applies to a fixed-point model that names its *monotone* shared primitives
    (``model.monotone_primitives``): functions each of whose computed values, intermediates
    included, is monotone in each integer operand separately (the direction may depend on the
    others), so that over a box of operand values all of them lie between their values at the
    box's corners (boolean operands take both values, a bitwise mask lies in its own range).
    Bounds then flow through the program: constants are exact, texcrd results lie in the model's
    register range (``qmin``, ``qmax``), texld results in the sampler's
    (:func:`ps14.textures.sampler.value_range`), a call's result between its corner values
    (:func:`corner_bounds`, in Python integers, exact). A call runs in
    int32 when its operands and every value it computes at the corners fit int32: each int32
    operation is then exact, so it gives the int64 integers. Any other call runs in int64, its
    int32 operands widened first (a cast call, once per plane) so nothing wraps; constants get
    int32 twins where int32 calls read them (a numpy int64 scalar would widen the call).

    texld and texcrd hand back int32 planes (``TexArgs.out_dtype``) where their bounds fit; the
    texture calls read register planes of any integer width (``stack`` widens them). Results in
    final registers may be int32: the engine stores registers as int16 codes anyway, and the
    model's ``output_bytes`` must take int32 planes (R200's does; no other model names monotone
    primitives).
    """
    allowed: frozenset[Any] = getattr(model, "monotone_primitives", frozenset())
    qmin, qmax = getattr(model, "qmin", None), getattr(model, "qmax", None)
    if not allowed or np.dtype(model.dtype) != _I64 or qmin is None or qmax is None:
        return
    from ps14.textures.sampler import value_range

    kind: dict[int, Any] = dict(prog._dtypes)
    bounds: dict[int, tuple[int, int]] = {}
    for slot, v in enumerate(prog.template):
        if isinstance(v, np.generic):
            kind[slot] = v.dtype
            if v.dtype.kind in "iu":
                bounds[slot] = (int(v), int(v))
    casts: dict[tuple[int, Any], int] = {}
    nodes: list[Node] = []

    def as_dtype(slot: int, dt: Any) -> int:
        """``slot``'s value in dtype ``dt`` (a constant twin or a cast plane, made once)."""
        if kind.get(slot) == dt:
            return slot
        got = casts.get((slot, dt))
        if got is None:
            v = prog.template[slot]
            if v is not None and slot != CTX:
                got = prog.const(dt.type(v)).slot
            else:
                got = prog._slot()
                nodes.append(Node(_as_dtype, (slot,), (dt,), got))
            kind[got] = dt
            if slot in bounds:
                bounds[got] = bounds[slot]
            casts[(slot, dt)] = got
        return got

    def integer(slot: int) -> bool:
        dt = kind.get(slot)
        return dt is not None and np.dtype(dt).kind in "iu"

    for node in prog.nodes:
        outs = (node.outs,) if isinstance(node.outs, int) else node.outs
        if node.fn in (texld_call, texcrd_call):
            args: TexArgs = node.extra[0]
            if node.fn is texcrd_call:
                rng: tuple[int, int] | None = (int(qmin), int(qmax))
            else:
                tex, state = args.stage
                rng = value_range(tex, model, state)
            if _fits(rng):
                node = Node(node.fn, node.ins, (replace(args, out_dtype=_I32),), node.outs, node.root)
                for o in outs:
                    kind[o] = _I32
            if rng is not None:
                for o in outs:
                    bounds[o] = rng
            nodes.append(node)
            continue
        if node.fn in (texkill_call, texdepth_call):
            nodes.append(node)  # they stack their register planes into the model dtype
            continue
        if node.fn is _as_dtype and integer(node.ins[0]) and np.dtype(node.extra[0]) == _I64:
            # A cast to the model dtype of an integer plane: the same integers in its own width.
            src, out = node.ins[0], outs[0]
            dt = kind[src] if _fits(bounds.get(src)) else _I64
            nodes.append(Node(_as_dtype, (src,), (dt,), out))
            kind[out] = dt
            if src in bounds:
                bounds[out] = bounds[src]
            continue
        ins = node.ins
        ok = node.fn in allowed and not node.root and isinstance(node.outs, int) and all(
            kind.get(s) is not None and (np.dtype(kind[s]) == np.bool_ or s in bounds) for s in ins)
        if ok:
            values: list[list[Any]] = [[False, True] if np.dtype(kind[s]) == np.bool_ else
                                       sorted(set(bounds[s])) for s in ins]
            out_rng, every = corner_bounds(node.fn, values, node.extra)
            small = all(np.dtype(kind[s]) == np.bool_ or _fits(bounds[s]) for s in ins)
            out = outs[0]
            if out_rng is not None:
                bounds[out] = out_rng
            if small and (every is None or _fits(every)):
                ins = tuple(s if not integer(s) else as_dtype(s, _I32) for s in ins)
                nodes.append(Node(node.fn, ins, node.extra, out, node.root))
                if out_rng is not None:
                    kind[out] = _I32
                continue
        # In the model dtype: int32 operands widened.
        ins = tuple(as_dtype(s, _I64) if kind.get(s) == _I32 else s for s in node.ins)
        nodes.append(Node(node.fn, ins, node.extra, node.outs, node.root))
        for o in outs:
            if o in prog._dtypes:
                kind[o] = prog._dtypes[o]
    prog.nodes = nodes
