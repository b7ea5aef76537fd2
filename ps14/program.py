"""What the machine runs: a validated shader resolved into steps.

:class:`Plan` groups co-issued pairs into one step (both halves read the registers as they were
before the pair), marks the phase boundary as a step of its own, folds the ``def`` constants (the
last ``def`` of a register wins, spec 1.4) and records what the program reads: texture stages,
coordinate sets, colours and constants. Engines read a plan and never the text.

A ps.1.1-1.3 listing is lowered into the same steps (:mod:`ps14.lowering`): its texture
instructions become coordinate reads, arithmetic and dependent texture reads of the ps.1.4 machine,
its registers machine temporaries (:attr:`Plan.registers` names them as the listing does).

References
----------
docs/reference.md
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from functools import cached_property, lru_cache
from typing import Any

from ps14 import lowering
from ps14.diagnostics import ShaderError
from ps14.shader import Shader, assemble
from ps14.tree import Instruction, PhaseMarker

#: The machine temporaries' names in a ps.1.4 listing.
MACHINE_NAMES: tuple[str, ...] = ("r0", "r1", "r2", "r3", "r4", "r5")


@dataclass(frozen=True)
class TexStep:
    """A texture-address instruction: texld, texcrd, texkill or texdepth."""

    instr: Instruction
    phase: int

    @property
    def op(self) -> str:
        return self.instr.opcode


@dataclass(frozen=True)
class ArithStep:
    """One arithmetic slot: a single instruction, or a co-issued pair."""

    instrs: tuple[Instruction, ...]
    phase: int


@dataclass(frozen=True)
class PhaseStep:
    """The phase marker: r#.a does not persist (what it becomes is the model's choice)."""

    marker: PhaseMarker


Step = TexStep | ArithStep | PhaseStep


class StepsKey:
    """A plan's steps as a dict key: equal when the steps are equal, its hash computed once."""

    __slots__ = ("steps", "_hash")

    def __init__(self, steps: tuple[Step, ...]):
        self.steps = steps
        self._hash = hash(steps)

    def __hash__(self) -> int:
        return self._hash

    def __eq__(self, other: object) -> bool:
        return isinstance(other, StepsKey) and (self.steps is other.steps or self.steps == other.steps)


@dataclass(frozen=True)
class Plan:
    """A shader ready to execute.

    Attributes
    ----------
    shader: the validated shader.
    steps: texture steps, arithmetic slots and the phase step, in order.
    defines: ``{c#: (x, y, z, w)}`` after folding (floats exactly as written; the model clamps and
        quantises them like runtime constants).
    registers: the listing's name of each machine temporary r0-r5 (a ps.1.1-1.3 listing's t0 is
        r4, :data:`ps14.lowering.MACHINE_REGISTER`).
    projected: ``((stage, count), ...)``: the D3DTTFF_PROJECTED stages the lowering divided for.
    luminance: ``{slot: {pair: stage}}``: machine bump slots holding texbeml luminance pairs
        (:func:`ps14.lowering.luminance_slots`).
    """

    shader: Shader
    steps: tuple[Step, ...]
    defines: dict[int, tuple[float, float, float, float]]
    registers: tuple[str, ...] = MACHINE_NAMES
    projected: tuple[tuple[int, int], ...] = ()
    luminance: dict[int, dict[str, int]] = field(default_factory=dict)

    @cached_property
    def instructions(self) -> tuple[Instruction, ...]:
        """The machine instructions of the steps, in order (a ps.1.4 listing's own)."""
        out: list[Instruction] = []
        for s in self.steps:
            if isinstance(s, TexStep):
                out.append(s.instr)
            elif isinstance(s, ArithStep):
                out.extend(s.instrs)
        return tuple(out)

    @property
    def lowered(self) -> bool:
        """Whether the listing is ps.1.1-1.3 (its steps are a lowering, :mod:`ps14.lowering`)."""
        return self.registers != MACHINE_NAMES

    @cached_property
    def key(self) -> StepsKey:
        """``steps`` as a cache key whose hash is computed once (the engines' caches look a plan
        up on every frame, and hashing its instruction trees each time cost about 0.1 ms)."""
        return StepsKey(self.steps)

    @cached_property
    def memo(self) -> dict[Any, Any]:
        """What other stages derive from this immutable plan once, by their own keys."""
        return {}

    @cached_property
    def stages(self) -> frozenset[int]:
        """Texture stages that texld samples (the destination register number, spec 4)."""
        return frozenset(s.instr.dest.reg.index for s in self.steps
                         if isinstance(s, TexStep) and s.op == "texld" and s.instr.dest is not None)

    @cached_property
    def bem_stages(self) -> frozenset[int]:
        return frozenset(i.dest.reg.index for i in self.instructions if i.opcode == "bem" and i.dest)

    @cached_property
    def inputs(self) -> frozenset[str]:
        """Input registers the program reads: ``t#`` and ``v#`` names."""
        names: set[str] = set()
        for i in self.instructions:
            regs = [s.reg for s in i.sources]
            if i.opcode == "texkill" and i.dest is not None:
                regs.append(i.dest.reg)
            names.update(str(r) for r in regs if r.file in "tv")
        return frozenset(names)

    @cached_property
    def constants(self) -> frozenset[int]:
        """Constant registers read and not defined by ``def`` (runtime constants)."""
        read = {s.reg.index for i in self.instructions for s in i.sources if s.reg.file == "c"}
        return frozenset(read - set(self.defines))

    @cached_property
    def uses_texkill(self) -> bool:
        return any(i.opcode == "texkill" for i in self.instructions)

    @cached_property
    def uses_texdepth(self) -> bool:
        return any(i.opcode == "texdepth" for i in self.instructions)

    @cached_property
    def has_phase(self) -> bool:
        return any(isinstance(s, PhaseStep) for s in self.steps)


def plan(program: str | Shader, projected: Iterable[tuple[int, int]] = ()) -> Plan:
    """Resolve a listing (text or :class:`Shader`) into a :class:`Plan`.

    ``projected``: ``(stage, count)`` pairs of the texture stages whose D3DTTFF_PROJECTED flag is
    set, with their D3DTTFF_COUNTn (3: divide by z, 4: by w): what ``tex``, ``texbem`` and
    ``texbeml`` of a ps.1.1-1.3 listing divide by (ps.1.4 divides with ``_dz``/``_dw`` instead).

    Raises
    ------
    ShaderError: if the program does not pass validation (an engine trusts a validated program).
    """
    proj = tuple(sorted((int(s), int(c)) for s, c in projected))
    if isinstance(program, str):
        return _plan_of_text(program, proj)
    return _plan_of_shader(program, proj)


@lru_cache(maxsize=64)
def _plan_of_text(text: str, projected: tuple[tuple[int, int], ...] = ()) -> Plan:
    # Plans are immutable; assembling a listing costs a few ms, as much as a small frame's run,
    # and ps14.run is often called again and again with the same text.
    return _plan_of_shader(assemble(text), projected)


def _is_lowered(shader: Shader) -> bool:
    v = shader.program.version
    return v is not None and v.major == 1 and v.minor < 4


def refuse_projection(shader: Shader) -> None:
    """Raise the error of a projected stage asked for a listing that is not ps.1.1-1.3.

    Raises
    ------
    ShaderError: unless ``shader`` is a ps.1.1-1.3 listing.
    """
    if not _is_lowered(shader):
        raise ShaderError("projected= applies to ps.1.1-1.3 listings (the stage's D3DTTFF_PROJECTED); a ps.1.4 "
                          "listing divides with texld's _dz/_dw itself")


def _plan_of_shader(shader: Shader, projected: tuple[tuple[int, int], ...] = ()) -> Plan:
    if not shader.valid:
        raise ShaderError(list(shader.diagnostics))
    if _is_lowered(shader):
        return _lowered_plan(shader, projected)
    if projected:
        refuse_projection(shader)
    steps: list[Step] = []
    defines: dict[int, tuple[float, float, float, float]] = {}
    phase = 1 if any(isinstance(s, PhaseMarker) for s in shader.program.statements) else 2
    for stmt in shader.program.statements:
        if isinstance(stmt, PhaseMarker):
            steps.append(PhaseStep(stmt))
            phase = 2
        elif isinstance(stmt, Instruction):
            info = stmt.info
            if info.kind == "tex":
                steps.append(TexStep(stmt, phase))
            elif info.kind == "arith":
                if stmt.coissue and steps and isinstance(steps[-1], ArithStep):
                    steps[-1] = ArithStep(steps[-1].instrs + (stmt,), phase)
                else:
                    steps.append(ArithStep((stmt,), phase))
        else:
            defines[stmt.reg.index] = stmt.values
    return Plan(shader, tuple(steps), defines)


def _lowered_plan(shader: Shader, projected: tuple[tuple[int, int], ...]) -> Plan:
    """The plan of a ps.1.1-1.3 listing (:mod:`ps14.lowering`): no phase marker, every step phase 2."""
    proj = dict(projected)
    steps: list[Step] = []
    defines: dict[int, tuple[float, float, float, float]] = {}
    for stmt in shader.program.statements:
        if isinstance(stmt, Instruction):
            if stmt.opcode in lowering.TEXTURE_OPCODES:
                for ins in lowering.lower_texture(stmt, proj, shader.options.texcoord_alpha):
                    steps.append(TexStep(ins, 2) if ins.info.kind == "tex" else ArithStep((ins,), 2))
            elif stmt.info.kind == "arith":
                ins = lowering.lower_arithmetic(stmt)
                if stmt.coissue and steps and isinstance(steps[-1], ArithStep):
                    steps[-1] = ArithStep(steps[-1].instrs + (ins,), 2)
                else:
                    steps.append(ArithStep((ins,), 2))
        elif not isinstance(stmt, PhaseMarker):
            defines[stmt.reg.index] = stmt.values
    return Plan(shader, tuple(steps), defines, lowering.LISTING_NAMES, projected,
                lowering.luminance_slots(shader.program.instructions))
