"""Program analysis every engine can use: liveness per register component, dead instructions,
dead texture stages and the folded ``def`` constants.

:func:`analyse` walks a :class:`~ps14.program.Plan` backwards, one step at a time, tracking which
components of the temporaries r0-r5 are *live*: read later by a live instruction, by a texture
instruction (dependent-read coordinates, texkill, texdepth), or part of r0 at the end (all four
components). From that it tells, for every instruction, which components of its result matter
(:meth:`Analysis.live_mask`), whether it can be skipped altogether (:meth:`Analysis.dead`), and
which texture stages are sampled by a live ``texld`` (:attr:`Analysis.live_stages`).

Rules
-----
* Componentwise ops (mov, add, mul, mad, lrp, cnd, cmp, sub) read, through the selector, only the
  source components of the live destination components; dp3, dp4 and bem read their fixed
  components (the ``reads`` of :mod:`ps14.isa`) as soon as any destination component is live.
* A co-issued pair reads before either half writes: its reads join after both writes are removed.
* texkill and texdepth are never dead (they decide ``killed`` and ``depth``); texkill r# reads x,
  y, z, texdepth reads r5.r and r5.g.
* texld r# (phase 2) reads x, y and z (``.xyz`` selector: x, y, z; ``_dz``: also z as divisor).
* The phase marker: with ``phase_alpha == "zero"`` r#.a is redefined there, so alphas written in
  phase 1 are dead unless phase 1 reads them; with ``keep`` (or without a model) the marker passes
  every component through, the conservative choice.

What skipping dead work guarantees
----------------------------------
An engine that skips dead instructions, dead components and dead stages produces the same
``color``, ``rgba8``, ``killed``, ``depth`` and final ``r0`` bit for bit. The final values of r1-r5
are then *not* guaranteed (nothing reads them after the last instruction, so their last writes are
usually dead). ``ps14.run`` therefore skips only when asked (``skip_dead=True``); the reference
engine never skips.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import TYPE_CHECKING

from ps14 import isa
from ps14.program import ArithStep, PhaseStep, Plan, TexStep
from ps14.tree import Dest, Instruction, Source

if TYPE_CHECKING:
    from ps14.models.base import NumberModel

#: A temporary's component: (register index 0-5, component 0-3).
Lane = tuple[int, int]
N_TEMPS = isa.REGISTER_FILES["r"].count


def _source_lanes(src: Source, comps: tuple[int, ...]) -> set[Lane]:
    """The r# lanes an arithmetic source reads for result components ``comps``."""
    if src.reg.file != "r":
        return set()
    return {(src.reg.index, src.swizzle[c]) for c in comps}


def _coord_lanes(src: Source) -> set[Lane]:
    """The r# lanes a texld/texcrd coordinate source reads (x, y, the third, the divisor)."""
    if src.reg.file != "r":
        return set()
    third = 3 if src.swizzle == isa.SEL_XYW else 2
    comps = {0, 1, third}
    if src.modifier == "dz":
        comps.add(2)
    elif src.modifier == "dw":
        comps.add(3)
    return {(src.reg.index, c) for c in comps}


def instruction_reads(instr: Instruction, live: tuple[int, ...]) -> set[Lane]:
    """The r# lanes an arithmetic instruction reads when components ``live`` of its result matter."""
    if not live:
        return set()
    info = instr.info
    comps = info.reads if info.reads is not None else live
    out: set[Lane] = set()
    for src in instr.sources:
        out |= _source_lanes(src, tuple(comps))
    return out


@dataclass(frozen=True)
class Analysis:
    """The result of :func:`analyse`.

    Attributes
    ----------
    plan: the analysed plan.
    live_after: per step of ``plan.steps``, the r# lanes live right after it.
    live_writes: per step, per instruction of the step, the live components of its destination
        (sorted component numbers; empty for a dead instruction; all components for texkill and
        texdepth, which are never dead).
    live_stages: texture stages sampled by at least one live texld.
    constants: the ``def`` constants (``{c#: (x, y, z, w)}`` as written, before the model's
        clamp and quantisation): compile-time values every engine may fold.
    """

    plan: Plan
    live_after: tuple[frozenset[Lane], ...]
    live_writes: tuple[tuple[tuple[int, ...], ...], ...]
    live_stages: frozenset[int]
    constants: dict[int, tuple[float, float, float, float]]

    @cached_property
    def _by_instruction(self) -> dict[int, tuple[int, ...]]:
        # By identity: equal instructions on different lines are different instructions.
        out: dict[int, tuple[int, ...]] = {}
        for step, writes in zip(self.plan.steps, self.live_writes, strict=True):
            instrs = step.instrs if isinstance(step, ArithStep) else (step.instr,) if isinstance(step, TexStep) else ()
            for ins, live in zip(instrs, writes, strict=True):
                out[id(ins)] = live
        return out

    def _find(self, instr: Instruction) -> tuple[int, ...]:
        got = self._by_instruction.get(id(instr))
        if got is None:
            raise KeyError(f"{instr} is not an instruction of the analysed plan")
        return got

    def live_components(self, instr: Instruction) -> tuple[int, ...]:
        """The live components of ``instr``'s result (component numbers)."""
        return self._find(instr)

    def live_mask(self, instr: Instruction) -> str:
        """The live components of ``instr``'s result as a mask (``"xz"``; ``""`` when dead)."""
        return "".join(isa.XYZW[c] for c in self._find(instr))

    def dead(self, instr: Instruction) -> bool:
        """True when no component ``instr`` writes is read later (texkill/texdepth never are)."""
        return not self._find(instr)

    @property
    def dead_instructions(self) -> tuple[Instruction, ...]:
        """Every dead instruction, in program order."""
        out: list[Instruction] = []
        for step, writes in zip(self.plan.steps, self.live_writes, strict=True):
            instrs = step.instrs if isinstance(step, ArithStep) else (step.instr,) if isinstance(step, TexStep) else ()
            out += [ins for ins, live in zip(instrs, writes, strict=True) if not live]
        return tuple(out)

    def reduced(self, instr: Instruction) -> Instruction | None:
        """``instr`` with its write mask narrowed to the live components (None when dead); the
        same instruction when every written component is live."""
        live = self._find(instr)
        if not live:
            return None
        assert instr.dest is not None
        if live == tuple(instr.dest.components):
            return instr
        mask = "".join(isa.XYZW[c] for c in live)
        return Instruction(instr.opcode, Dest(instr.dest.reg, mask), instr.sources, instr.shift,
                           instr.saturate, instr.coissue, instr.pos)


def slot_instructions(step: ArithStep, live: Analysis | None) -> tuple[Instruction, ...]:
    """The instructions an engine computes for an arithmetic slot: all of them without liveness,
    else each :meth:`Analysis.reduced` and the dead ones dropped (what ``skip_dead`` runs)."""
    if live is None:
        return step.instrs
    return tuple(x for x in map(live.reduced, step.instrs) if x is not None)


def analyse(plan: Plan, model: NumberModel | None = None) -> Analysis:
    """Liveness of a plan (see the module docstring); ``model`` only refines the phase marker.
    Kept in the plan's ``memo`` (plans are immutable, and one listing's plan is reused from frame
    to frame: repeating the analysis cost about a quarter of a millisecond per frame)."""
    drop_alpha = model is not None and model.phase_alpha == "zero"
    key = ("analysis", drop_alpha)
    got: Analysis | None = plan.memo.get(key)
    if got is None:
        got = plan.memo[key] = _analyse(plan, drop_alpha)
    return got


def _analyse(plan: Plan, drop_alpha: bool) -> Analysis:
    live: set[Lane] = {(0, c) for c in range(4)}
    after: list[frozenset[Lane]] = []
    writes: list[tuple[tuple[int, ...], ...]] = []
    stages: set[int] = set()
    for step in reversed(plan.steps):
        after.append(frozenset(live))
        if isinstance(step, ArithStep):
            step_live: list[tuple[int, ...]] = []
            reads: set[Lane] = set()
            written: set[Lane] = set()
            for ins in step.instrs:
                assert ins.dest is not None
                reg = ins.dest.reg.index
                comps = tuple(c for c in ins.dest.components if (reg, c) in live)
                step_live.append(comps)
                reads |= instruction_reads(ins, comps)
                written |= {(reg, c) for c in ins.dest.components}
            live = (live - written) | reads
            writes.append(tuple(step_live))
        elif isinstance(step, TexStep):
            ins = step.instr
            assert ins.dest is not None
            dreg = ins.dest.reg
            if step.op in ("texld", "texcrd"):
                comps = tuple(c for c in ins.dest.components if (dreg.index, c) in live)
                writes.append((comps,))
                live -= {(dreg.index, c) for c in ins.dest.components}
                if comps:
                    live |= _coord_lanes(ins.sources[0])
                    if step.op == "texld":
                        stages.add(dreg.index)
            elif step.op == "texkill":
                writes.append(((0, 1, 2),))
                if dreg.file == "r":
                    live |= {(dreg.index, c) for c in range(3)}
            else:  # texdepth reads r5.r and r5.g
                writes.append(((0, 1),))
                live |= {(5, 0), (5, 1)}
        elif isinstance(step, PhaseStep):
            writes.append(())
            if drop_alpha:
                live -= {(r, 3) for r in range(N_TEMPS)}
    return Analysis(plan, tuple(reversed(after)), tuple(reversed(writes)), frozenset(stages), dict(plan.defines))
