"""The reference engine: a deliberately plain per-pixel interpreter, the oracle for tests and the
source of traces.

It walks the program the way docs/reference.md describes it, one pixel at a time: texture
instructions, arithmetic slots (a co-issued pair reads the registers as they were before it), the
phase boundary. The only thing it does for several pixels together is texld on an image, where a
2x2 quad of pixels is sampled as one call so that texture derivatives exist, as on hardware.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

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
from ps14.inputs import Affine
from ps14.job import Job
from ps14.program import ArithStep, PhaseStep, TexStep
from ps14.tree import Instruction


@dataclass
class TexRead:
    """What a texld of one pixel read: for traces (:mod:`ps14.tracing`).

    Attributes
    ----------
    stage: the texture stage.
    coords: (G, 3) float64 coordinates of the pixel's group (its 2x2 quad or the pixel alone), in
        the order the sampler received them; ``index`` is the traced pixel's row.
    probe: the sampler's record of the call (:class:`ps14.textures.sampler.SampleProbe`).
    """

    stage: int
    coords: NDArray[np.float64]
    index: int
    probe: Any


@dataclass
class TraceRow:
    """One instruction's effect on one pixel: what it wrote, in the model's numbers and as floats.

    ``before`` is the pixel's temporaries (6, 4) before the instruction's slot (a co-issued pair
    reads them as they were before the pair) and ``state`` the pixel's machine state (its t#, v#,
    c# and bump matrices, which instructions never write): with them a trace re-runs the
    instruction in exact arithmetic on the same inputs. ``texture`` is set for texld.
    """

    instr: Instruction | None
    label: str
    line: int
    register: str | None
    mask: str
    raw: NDArray[Any] | None
    value: NDArray[np.float64] | None
    before: NDArray[Any] | None = None
    state: MachineState | None = None
    texture: TexRead | None = None


@dataclass
class PixelTrace:
    """The rows of one pixel, in execution order, and its final state."""

    rows: list[TraceRow] = field(default_factory=list)
    killed: Any = False  #: bool (an array of the frame's pixels for a whole-frame group)
    depth: Any = None  #: float or None (likewise)


def _quads(shape: tuple[int, ...], quads: bool) -> list[list[tuple[int, ...]]]:
    """Groups of pixel indices run together: 2x2 quads of an even-sided image, else single pixels."""
    if len(shape) == 0:
        return [[()]]
    if quads:
        h, w = shape
        return [[(y, x), (y, x + 1), (y + 1, x), (y + 1, x + 1)] for y in range(0, h, 2) for x in range(0, w, 2)]
    return [[idx] for idx in np.ndindex(*shape)]


def _pixel_state(job: Job, idx: tuple[int, ...]) -> MachineState:
    """The state of one pixel; ``idx = ()`` of an image job is the whole frame (registers of shape
    (6, h, w, 4)), which :func:`run_group` runs as one group (see there)."""
    model = job.model
    t: list[Any] = [None] * 6
    v: list[Any] = [None] * 2
    for name, arr in job.inputs.items():
        value = np.asarray(arr.array() if isinstance(arr, Affine) and idx == () else arr[idx], dtype=np.float64)
        if name[0] == "t":
            t[int(name[1])] = texcoord_input(value)
        else:
            v[int(name[1])] = model.color(value)
    r = model.zeros((6, *job.shape[len(idx):], 4))
    for i, value in job.initial.items():
        r[i] = value
    return MachineState(r=r, t=t, v=v, c=job.constants,
                        killed=np.zeros((), dtype=bool), depth=None, bump=job.bump)


def _record(trace: PixelTrace | None, job: Job, ins: Instruction, state: MachineState,
            before: NDArray[Any] | None = None, texture: TexRead | None = None) -> None:
    if trace is None:
        return
    reg = ins.dest.reg if ins.dest is not None else None
    if reg is not None and reg.file == "r" and ins.opcode not in ("texkill", "texdepth"):
        raw = state.r[reg.index].copy()
        trace.rows.append(TraceRow(ins, str(ins), ins.pos.line, str(reg), ins.dest.mask if ins.dest else "",
                                   raw, job.model.to_float(raw), before, state, texture))
    else:
        trace.rows.append(TraceRow(ins, str(ins), ins.pos.line, None, "", None, None, before, state))


def run_group(job: Job, pixels: list[tuple[int, ...]],
              traces: dict[tuple[int, ...], PixelTrace] | None = None, probe: bool = True) -> list[MachineState]:
    """Run the program on a group of pixels (one, or a 2x2 quad) and return their final states.

    ``pixels = [()]`` of an image job runs the whole frame as one state of (h, w) arrays (texld
    then samples the image layout, whose LOD rule is the per-quad one): a trace of it holds every
    pixel's values, for :mod:`ps14.html_trace`. ``probe``: record the sampler's taps in texld rows.
    """
    model = job.model
    states = [_pixel_state(job, idx) for idx in pixels]
    tr = [traces.get(idx) if traces is not None else None for idx in pixels]
    for step in job.plan.steps:
        if isinstance(step, TexStep) and step.op == "texld":
            ins = step.instr
            assert ins.dest is not None
            stage = ins.dest.reg.index
            tex, sampler_state = job.textures[stage]
            from ps14.textures.sampler import SampleProbe, sample

            coords = np.stack([texture_coords(model, s, ins.sources[0]) for s in states])
            flat = coords.copy()
            if len(pixels) == 4 and job.quads:
                coords = coords.reshape(2, 2, 3)
            elif len(pixels) == 1 and coords.ndim == 4:
                coords = coords[0]  # a whole frame: the image layout
            rec = SampleProbe() if probe and any(t is not None for t in tr) else None
            befores = [None if t is None else s.r.copy() for s, t in zip(states, tr, strict=True)]
            texels = sample(tex, coords, model, sampler_state, probe=rec).reshape(len(pixels),
                                                                                 *states[0].r.shape[1:])
            for k, (s, texel, t) in enumerate(zip(states, texels, tr, strict=True)):
                write_dest(s.r[stage], ins.dest, texel)
                _record(t, job, ins, s, befores[k], None if t is None else TexRead(stage, flat, k, rec))
            continue
        for s, t in zip(states, tr, strict=True):
            if isinstance(step, PhaseStep):
                # The phase marker: r#.rgb persist, r#.a becomes what the model says.
                s.r[..., 3] = model.at_phase(s.r[..., 3])
                if t is not None:
                    t.rows.append(TraceRow(None, "phase", step.marker.pos.line, None, "", None, None))
            elif isinstance(step, TexStep):
                ins = step.instr
                assert ins.dest is not None
                before = None if t is None else s.r.copy()
                if step.op == "texcrd":
                    write_dest(s.r[ins.dest.reg.index], ins.dest, texcrd_value(model, s, ins.sources[0]))
                elif step.op == "texkill":
                    s.killed = s.killed | kill_mask(model, s, ins.dest.reg.file, ins.dest.reg.index)
                elif step.op == "texdepth":
                    s.depth = depth_value(model, s.r[5])
                _record(t, job, ins, s, before)
            elif isinstance(step, ArithStep):
                before = None if t is None else s.r.copy()
                run_slot(model, s, step.instrs)
                for ins in step.instrs:
                    _record(t, job, ins, s, before)
    for s, t in zip(states, tr, strict=True):
        if t is not None:
            t.killed = bool(s.killed) if np.ndim(s.killed) == 0 else np.array(s.killed)
            t.depth = None if s.depth is None else (float(s.depth) if np.ndim(s.depth) == 0 else np.array(s.depth))
    return states


def execute(job: Job) -> EngineOutput:
    """Run a job pixel by pixel (texld of an even-sided image by 2x2 quads)."""
    from ps14 import progress

    out = EngineOutput.empty(job)
    pixels = int(np.prod(job.shape, dtype=np.int64))
    with progress.bar(pixels, "reference engine", "pixel", hide=pixels < progress.MIN_PIXELS) as bar:
        for group in _quads(job.shape, job.quads):
            for idx, s in zip(group, run_group(job, group), strict=True):
                out.store(idx, s, job.model)
            bar.update(len(group))
    return out
