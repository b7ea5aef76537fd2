"""Language choices that the sources leave open, in one place, each with its reason and anchor.

The parser and the validator read a :class:`LanguageOptions`; the defaults are ps14's choices.
Numeric choices live on the number models (``ps14.models``), sampler choices on the sampler state.

References
----------
docs/reference.md; docs/choices.md (each open question and its decision).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

CoissueMasks = Literal["rgb+a", "disjoint", "any"]


@dataclass(frozen=True)
class LanguageOptions:
    """Choices for what the parser and validator accept.

    Attributes
    ----------
    sat_before_shift:
        Accept ``add_sat_x2`` as well as ``add_x2_sat`` (UNCONFIRMED, spec 1.3 / 12.4). Default
        ``True``: the modifiers are independent bits of the destination token, so either order
        encodes the same instruction; the canonical text writes the shift first.
    coissue_masks:
        Which write-mask pairs a co-issued pair may have (UNCONFIRMED, spec 6 / 12.3).
        ``"rgb+a"`` (default): one half writes only ``.a`` and the other only colour components
        (a subset of ``.rgb``), the documented vector-pipe + scalar-pipe split [D4]. ``"disjoint"``:
        any two non-overlapping masks (SwiftShader's read-before-write makes this well defined).
        ``"any"``: no mask rule (what the assembler encodes with validation skipped).
    constant_selectors:
        Allow replicate selectors such as ``c0.a`` on constants (UNCONFIRMED whether a selector counts
        as a "modifier" for the 1.4 no-modifiers-on-constants rule, spec 5.1 / 12.4). Default ``True``:
        the chapter's own listing writes ``mov r0.a, c0.a``, and the ATI hardware replicates
        constants through the same argument selector as registers.
    empty_phase1:
        Allow ``phase`` with no instruction before it (UNCONFIRMED, spec 12.6). Default ``True``:
        nothing in the documents forbids it, and it means the same as a shader without a marker.
    texkill_after_texld:
        Allow a phase-2 ``texkill`` to read an r# written by a texld earlier in the same phase
        (UNCONFIRMED, spec 12.5). Default ``True``: ordinary read-after-write.
    repeated_texture_dest:
        Allow the same r# to be the destination of more than one texture instruction in a phase
        (UNCONFIRMED, spec 12.5). Default ``False``: each r# names the texture stage it samples,
        and hardware routes one result per stage per phase.
    texcoord_alpha:
        What ps.1.1-1.3's ``texcoord t(m)`` writes to alpha (:mod:`ps14.lowering`). ``"one"``
        (default): 1, as Microsoft's texcoord page has it ("texture coordinate set (UVW1) data as
        color data"). ``"clamp"``: the fourth coordinate clamped to [0, 1] like the others, as Wine's
        shader backends write it (``clamp(texcoord, 0.0, 1.0)``). The two agree for the usual
        w = 1.
    """

    sat_before_shift: bool = True
    coissue_masks: CoissueMasks = "rgb+a"
    constant_selectors: bool = True
    empty_phase1: bool = True
    texkill_after_texld: bool = True
    repeated_texture_dest: bool = False
    texcoord_alpha: Literal["one", "clamp"] = "one"


DEFAULT_OPTIONS = LanguageOptions()
