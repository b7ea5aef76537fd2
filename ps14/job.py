"""A job: everything an engine needs to run a listing, validated and converted by
:func:`ps14.machine.prepare`. It sits below the engines, which take one and return their output."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any

from ps14.models import NumberModel
from ps14.program import Plan

if TYPE_CHECKING:
    from ps14.analysis import Analysis


@dataclass(frozen=True)
class Job:
    """Everything an engine needs, validated and converted.

    Attributes
    ----------
    plan: the program.
    model: the number model.
    shape: the pixel shape: ``()`` one pixel, ``(n,)`` a batch, ``(h, w)`` an image.
    inputs: ``{"t0": (*shape, 4) float32 or float64, ...}`` for the inputs the program reads
        (broadcast views), or an :class:`~ps14.engines.common.Affine` of the image (evaluated where
        an engine reads it); engines round texture coordinates to float32, the interpolators' precision.
    constants: (8, 4) in model representation, ``def`` applied.
    bump: ``{stage: (M00, M01, M10, M11)}`` in model representation, for bem's stages.
    textures: ``{stage: (texture, sampler_state)}`` for each stage texld samples.
    quads: whether 2x2 pixel quads give texture derivatives (image shape with even sides).
    """

    plan: Plan
    model: NumberModel
    shape: tuple[int, ...]
    inputs: dict[str, Any]
    constants: Any
    bump: dict[int, tuple[Any, Any, Any, Any]]
    textures: dict[int, tuple[Any, Any]]
    quads: bool
    initial: dict[int, Any] = field(default_factory=dict)
    skip_dead: bool = False

    @cached_property
    def analysis(self) -> Analysis:
        """The program's liveness for this model (what ``skip_dead`` engines skip)."""
        from ps14.analysis import analyse

        return analyse(self.plan, self.model)
