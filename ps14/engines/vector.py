"""The vectorised engine: every step over a tile of pixels at once, with numpy.

Images run in tiles of whole rows (an even number, so 2x2 quads stay whole and texture
derivatives are the same as in one piece); batches in chunks. No per-pixel Python loop.

:func:`execute` holds a tile's registers as planes (:mod:`ps14.engines.planes`): one 1-D array
(or one scalar) per register component, so selectors and write masks move references instead of
copying pixels, and only the components an instruction writes are computed. The program is traced
once per job and replayed on every tile. A large frame's tiles are shared out between forked
processes (:mod:`ps14.engines.forking`); each writes its own rows of the output. (Not threads:
a tile is hundreds of short numpy calls, and threads pass the GIL back and forth between them
more than they overlap their loops.)

:func:`new_state` and :func:`run_step` run single steps on a :class:`MachineState` of (6, *P, 4)
arrays instead (the compiled engine's texture steps between its kernels).
"""

from __future__ import annotations

import threading
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ps14.analysis import Analysis, slot_instructions
from ps14.engines import forking
from ps14.engines.common import (
    COORD_LIMIT,
    EngineOutput,
    MachineState,
    depth_value,
    kill_mask,
    output_registers,
    run_slot,
    texcoord_input,
    texcrd_value,
    texture_coords,
    write_dest,
)
from ps14.engines.planes import CallGraph, Inputs, TileContext, trace
from ps14.inputs import Affine, affine_columns
from ps14.job import Job
from ps14.program import ArithStep, PhaseStep, Step, TexStep

#: Pixels per tile of :func:`execute` by default (whole rows; never changes a result): large
#: enough that a tile's fixed cost, its hundred-odd Python calls, is small beside its work, while
#: the sampler works through large tiles in cache-sized slices (``sampler._CHUNK``) anyway; every
#: model ran fastest at 16k-32k pixels (BENCHMARKS.md, "numpy engine tile size").
TILE = 1 << 15
_PROGRAMS_LOCK = threading.Lock()


def _tiles(shape: tuple[int, ...], tile: int) -> list[tuple[slice, ...]]:
    """Index tuples of the tiles of a frame of about ``tile`` pixels: an image's in whole, even
    numbers of rows (2x2 quads stay whole), a batch's in runs of its flat pixels."""
    if len(shape) == 0:
        return [()]
    if len(shape) == 2:
        h, w = shape
        rows = max(2, (max(1, tile // max(w, 1))) & ~1)
        return [(slice(y, min(y + rows, h)), slice(None)) for y in range(0, h, rows)]
    n = int(np.prod(shape))
    return [(slice(i, min(i + tile, n)),) for i in range(0, n, tile)]


def run_step(job: Job, state: MachineState, step: Step, live: Analysis | None = None) -> None:
    """Execute one step on a tile's state, in place (``live``: skip what it marks dead)."""
    model = job.model
    if isinstance(step, ArithStep):
        instrs = slot_instructions(step, live)
        run_slot(model, state, instrs)
    elif isinstance(step, TexStep):
        ins = step.instr
        assert ins.dest is not None
        if live is not None and step.op in ("texld", "texcrd") and live.dead(ins):
            return
        if step.op == "texld":
            stage = ins.dest.reg.index
            coords = texture_coords(model, state, ins.sources[0])
            if not job.quads:
                coords = coords.reshape(-1, 3)
            tex, sampler_state = job.textures[stage]
            from ps14.textures.sampler import sample

            value = sample(tex, coords, model, sampler_state).reshape(state.r.shape[1:])
            write_dest(state.r[stage], ins.dest, value)
        elif step.op == "texcrd":
            write_dest(state.r[ins.dest.reg.index], ins.dest, texcrd_value(model, state, ins.sources[0]))
        elif step.op == "texkill":
            state.killed |= kill_mask(model, state, ins.dest.reg.file, ins.dest.reg.index)
        elif step.op == "texdepth":
            state.depth = depth_value(model, state.r[5])
    elif isinstance(step, PhaseStep):
        state.r[..., 3] = model.at_phase(state.r[..., 3])


def new_state(job: Job, index: tuple[slice, ...] | tuple[Any, ...], flat: bool) -> MachineState:
    """The machine state of one tile."""
    model = job.model

    def pick(a: Any) -> NDArray[np.float64]:
        # float32 inputs are widened here, a tile at a time (every model computes in float64 from
        # there); an Affine input is evaluated on the tile's rows.
        return np.asarray(a.reshape(-1, 4)[index] if flat else a[index], dtype=np.float64)

    sizes = np.empty(job.shape, dtype=np.bool_)
    pshape = (sizes.reshape(-1) if flat else sizes)[index].shape
    t: list[Any] = [None] * 6
    v: list[Any] = [None] * 2
    for name, arr in job.inputs.items():
        if name[0] == "t":
            # Texture coordinates are float32 interpolants on every implementation.
            t[int(name[1])] = texcoord_input(np.broadcast_to(pick(arr), pshape + (4,)))
        else:
            v[int(name[1])] = model.color(np.broadcast_to(pick(arr), pshape + (4,)))
    r = model.zeros((6, *pshape, 4))
    for i, value in job.initial.items():
        r[i] = value
    return MachineState(
        r=r, t=t, v=v, c=job.constants,
        killed=np.zeros(pshape, dtype=bool), depth=None, bump=job.bump,
    )


# ---------------------------------------------------------------------------------------------
# the plane engine
# ---------------------------------------------------------------------------------------------

def _spans(shape: tuple[int, ...], tile: int) -> list[tuple[int, int, int, int]]:
    """The tiles of a frame (as :func:`_tiles`): (first pixel, end pixel, first row, end row);
    the rows are 0 for a batch."""
    if len(shape) == 2:
        w = shape[1]
        return [(sl.start * w, sl.stop * w, sl.start, sl.stop) for sl, _ in _tiles(shape, tile)]
    n = int(np.prod(shape, dtype=np.int64))
    return [(i, min(i + tile, n), 0, 0) for i in range(0, n, max(1, tile))]


#: Traced programs by what they depend on (:func:`_program`), most recent last.
_PROGRAMS: dict[tuple[Any, ...], CallGraph] = {}
_PROGRAMS_SIZE = 64


def _program(job: Job) -> CallGraph:
    """The traced program of a job (:func:`ps14.engines.planes.trace`), cached: tracing costs a few
    milliseconds, more than running a small job. A program depends on the plan's steps, the model,
    the constants, bump matrices and initial registers (folded into it), the textures bound (held
    by the program, so their ids stay theirs), the quad layout, ``skip_dead`` and the inputs read."""
    model = job.model
    init = model.zeros((6, 4))
    for i, value in job.initial.items():
        init[i] = value
    key = (job.plan.key, model, job.constants.tobytes(), init.tobytes(), job.quads, job.skip_dead,
           tuple(sorted((s, np.asarray(m).tobytes()) for s, m in job.bump.items())),
           tuple(sorted((s, id(tex), id(st)) for s, (tex, st) in job.textures.items())), frozenset(job.inputs))
    with _PROGRAMS_LOCK:
        got = _PROGRAMS.pop(key, None)
        if got is not None:
            _PROGRAMS[key] = got
            return got
    color_dtype = np.asarray(model.color(np.zeros((1, 4)))).dtype
    prog = trace(job.plan, model, job.constants, job.bump, init, Inputs(_t_block, _color, color_dtype),
                 job.textures, job.quads, job.analysis if job.skip_dead else None, output_registers(job))
    with _PROGRAMS_LOCK:
        _PROGRAMS[key] = prog
        while len(_PROGRAMS) > _PROGRAMS_SIZE:
            del _PROGRAMS[next(iter(_PROGRAMS))]
    return prog


class _Frame:
    """A job prepared for the plane engine: its traced program and how tiles read the inputs."""

    def __init__(self, job: Job):
        self.job = job
        model = job.model
        self.model = model
        self.dtype = np.dtype(model.dtype)
        self.image = len(job.shape) == 2
        # A batch of any shape is read through one flat pixel axis (a view where the broadcast
        # allows it, else one copy per job rather than one per tile).
        self.inputs: dict[str, Any] = {
            name: a if self.image else np.reshape(a, (-1, 4)) for name, a in job.inputs.items()}
        self.program = _program(job)
        # Affine t# inputs, evaluated separably (see _AffineRows).
        self.rows: dict[str, _AffineRows] = {
            name: _AffineRows(a) for name, a in self.inputs.items() if name[0] == "t" and isinstance(a, Affine)}

    def pick(self, name: str, ctx: TileContext) -> Any:
        """An input's (rows, w, 4) or (n, 4) values on a tile (an Affine evaluated there)."""
        a = self.inputs[name]
        if self.image:
            return a[ctx.y0:ctx.y1, :]
        return a[ctx.lo:ctx.hi]

    def run(self, span: tuple[int, int, int, int], out: EngineOutput) -> None:
        """Run the program on one tile and store its results in ``out`` (flat views)."""
        lo, hi, y0, y1 = span
        ctx = TileContext(hi - lo, y1 - y0, lo, hi, y0, y1, self)
        vals = self.program.run(ctx)
        final = self.program.final
        for i in range(out.r.shape[0]):
            for c in range(4):
                out.r[i, lo:hi, c] = vals[final[i][c]]
        # The output conversion is componentwise in every model: one call per plane, and on the
        # scalar alone where r0's component is the same at every pixel.
        for c in range(4):
            # (r0 may be held in int32 by planes.narrow, which only the R200 model enables: its
            # output_bytes takes int32 planes.)
            out.rgba8[lo:hi, c] = self.model.output_bytes(vals[final[0][c]])
        out.killed[lo:hi] = False if ctx.killed is None else ctx.killed
        if out.depth is not None and ctx.depth is not None:
            out.depth[lo:hi] = ctx.depth


class _AffineRows:
    """An :class:`Affine` input prepared for evaluation by rows: per component ``c`` the column
    part ``at_origin[c] + per_x[c] * x`` (w,) (:func:`affine_columns`) and the row part
    ``per_y[c] * y`` (h,), float64, so that a tile is one broadcast sum ``cols + rows[y0:y1,
    None]``: :func:`affine_at`'s operations in its order, the same bits as :meth:`Affine.component`.

    ``in_range``: every value of the frame, rounded to float32, is finite and within
    :data:`COORD_LIMIT`, so :func:`texcoord_input` is the float32 rounding alone. Rounding is
    monotonic, so ``fl(a + fl(dx x))`` is monotonic in x, ``fl(dy y)`` in y and their rounded sum in
    both: the extremes of the frame are the rounded sums of the extremes of the two parts (and
    finite sums of finite parts exclude NaN).
    """

    def __init__(self, a: Affine):
        h, w = a.shape
        y = np.arange(h, dtype=np.float64)
        self.cols = [affine_columns(a.at_origin[c], a.per_x[c], w) for c in range(4)]
        self.rows = [np.ascontiguousarray((a.per_y[c] * y)[:, None]) for c in range(4)]
        with np.errstate(over="ignore", invalid="ignore"):
            ends = np.array([[col.min() + row.min(), col.max() + row.max()]
                             for col, row in zip(self.cols, self.rows, strict=True)]).astype(np.float32)
        self.in_range = bool(np.all(np.abs(ends) <= COORD_LIMIT))  # False for inf and NaN

    def component(self, c: int, y0: int, y1: int, out: NDArray[np.float32]) -> None:
        """Component ``c`` on rows y0..y1-1, rounded to float32, into ``out`` (y1 - y0, w).

        (The float64 sum, then one rounding: an ``np.add`` into float32 ``out`` would round the
        same way but measured slower, through the ufunc's cast buffers.)
        """
        with np.errstate(over="ignore"):  # beyond float32 is +-inf, as the straight conversion gives
            out[...] = self.cols[c] + self.rows[c][y0:y1]


def _t_block(ctx: TileContext, index: int, k: int, comps: frozenset[int], f32_ok: bool = False) -> NDArray[Any]:
    """t#index on a tile as (n, k) float64, component-major: :func:`texcoord_input` of the
    components ``comps`` (the others, never read, 0). With ``f32_ok`` an in-range Affine input is
    handed back as the same numbers in float32 (see :class:`ps14.engines.planes.Inputs`)."""
    frame: _Frame = ctx.data
    a = frame.inputs[f"t{index}"]
    # texcoord_input's float32 rounding happens while the components are gathered.
    if isinstance(a, Affine):
        prep = frame.rows[f"t{index}"]
        rows = ctx.y1 - ctx.y0
        f32 = np.empty((k, rows, a.shape[1]), dtype=np.float32)
        for c in range(k):
            if c in comps:
                prep.component(c, ctx.y0, ctx.y1, f32[c])
            else:
                f32[c] = 0.0
        if prep.in_range:
            x = f32.reshape(k, ctx.n)
            return x.T if f32_ok else x.astype(np.float64).T
    else:
        a = frame.pick(f"t{index}", ctx)
        f32 = np.empty((k,) + a.shape[:-1], dtype=np.float32)
        for c in range(k):
            f32[c] = a[..., c] if c in comps else 0.0
    x = f32.reshape(k, ctx.n)
    # On finite values within COORD_LIMIT texcoord_input is the widening alone (its NaN, infinity
    # and limit passes change nothing there); min and max see a NaN as failing both tests.
    if x.size and x.min() >= -COORD_LIMIT and x.max() <= COORD_LIMIT:
        return x.astype(np.float64).T
    return texcoord_input(x).T


def _color(ctx: TileContext, index: int, c: int) -> Any:
    """Component ``c`` of v#index on a tile: ``model.color`` of the float64 values."""
    frame: _Frame = ctx.data
    a = frame.inputs[f"v{index}"]
    values = (a.component(c, slice(ctx.y0, ctx.y1)) if isinstance(a, Affine)
              else np.asarray(frame.pick(f"v{index}", ctx)[..., c], dtype=np.float64))
    return np.asarray(frame.model.color(values)).reshape(ctx.n)


def execute(job: Job, tile: int = TILE, processes: int | None = None) -> EngineOutput:
    """Run a job tile by tile on planes (see the module docstring), shared out between up to
    ``processes`` forked processes (default :func:`ps14.engines.forking.processes_setting`, where
    :func:`ps14.engines.forking.workers_for` finds it safe and worth it). Neither the tile size
    nor the process count changes a result."""
    frame = _Frame(job)
    spans = _spans(job.shape, tile) if job.shape else [(0, 1, 0, 0)]
    forks = forking.workers_for(len(spans), processes)
    out = EngineOutput.empty(job)
    flat = out.flat_views()
    if forks <= 1:
        for span in spans:
            frame.run(span, flat)
        return out
    # Children write to shared staging arrays and this process copies their tiles over, so that
    # the result is ordinary private memory (a later fork of the caller's own must not share it).
    staging = EngineOutput.empty(job, shared=True)
    shared = staging.flat_views()

    def run(span: tuple[int, int, int, int], in_child: bool) -> None:
        frame.run(span, shared if in_child else flat)

    for lo, hi, _, _ in forking.run_shared(spans, run, forks):
        flat.r[:, lo:hi] = shared.r[:, lo:hi]
        flat.rgba8[lo:hi] = shared.rgba8[lo:hi]
        flat.killed[lo:hi] = shared.killed[lo:hi]
        if flat.depth is not None and shared.depth is not None:
            flat.depth[lo:hi] = shared.depth[lo:hi]
    return out
