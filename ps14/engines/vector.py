"""The vectorised engine: every step over a tile of pixels at once, with numpy.

Images run in tiles of whole rows (an even number, so 2x2 quads stay whole and texture
derivatives are the same as in one piece); batches in chunks. No per-pixel Python loop.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from ps14.analysis import Analysis
from ps14.engines.common import (
    EngineOutput,
    MachineState,
    depth_value,
    kill_mask,
    run_slot,
    texcoord_input,
    texcrd_value,
    texture_coords,
    write_dest,
)
from ps14.machine import Job
from ps14.program import ArithStep, PhaseStep, Step, TexStep


def _tiles(shape: tuple[int, ...], tile: int) -> list[tuple[slice, ...]]:
    if len(shape) == 0:
        return [()]
    if len(shape) == 2:
        h, w = shape
        rows = max(2, (max(1, tile // max(w, 1))) & ~1)
        return [(slice(y, min(y + rows, h)), slice(None)) for y in range(0, h, rows)]
    n = int(np.prod(shape))
    return [(slice(i, min(i + tile, n)),) for i in range(0, n, tile)]


def run_steps(job: Job, state: MachineState) -> None:
    """Execute the plan's steps on one tile's state, in place.

    With ``job.skip_dead`` the program's liveness (:mod:`ps14.analysis`) drops dead instructions,
    narrows write masks to the live components and skips texld of stages whose result is never
    read; colour, kill, depth and r0 stay bit for bit the same, r1-r5 are then not guaranteed.
    """
    live = job.analysis if job.skip_dead else None
    for step in job.plan.steps:
        run_step(job, state, step, live)


def run_step(job: Job, state: MachineState, step: Step, live: Analysis | None = None) -> None:
    """Execute one step on a tile's state, in place (``live``: skip what it marks dead)."""
    model = job.model
    if isinstance(step, ArithStep):
        instrs = step.instrs if live is None else tuple(r for r in map(live.reduced, step.instrs) if r is not None)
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


def execute(job: Job, tile: int = 1 << 13) -> EngineOutput:
    """Run a job tile by tile; the output conversion runs per tile too (it stays in cache)."""
    shape = job.shape
    flat = len(shape) not in (0, 2)
    out = EngineOutput.empty(job)
    views = out.flat_views() if flat else out
    for idx in _tiles(shape, tile):
        state = new_state(job, idx, flat)
        run_steps(job, state)
        views.store(idx, state, job.model)
    return out
