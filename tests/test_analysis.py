"""Program analysis: liveness, dead instructions and stages, and that skipping dead work never
changes the guaranteed outputs (colour, rgba8, killed, depth and r0) in any model."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

import ps14
from ps14.analysis import analyse
from ps14.models import MODELS, get_model
from ps14.program import Plan, plan
from ps14.tree import Instruction
from tests.strategies import ProgramParts, valid_program_parts
from tests.test_engines import _used, random_constants, random_inputs

PROFILES = tuple(MODELS)


def _instrs(p: Plan) -> list[Instruction]:
    return list(p.instructions)


def test_liveness_by_component() -> None:
    p = plan("ps.1.4\ndef c0, 1, 1, 1, 1\nmul r1, v0, c0\nadd r2, v0, c0\nmov r3, v1\n"
             "mov r0.rgb, r2\n+mov r0.a, r3.b")
    a = analyse(p)
    mul, add, mov3, mov0, mova = _instrs(p)
    assert a.dead(mul) and a.live_mask(mul) == ""
    assert a.live_mask(add) == "xyz" and a.live_mask(mov3) == "z"
    assert a.live_mask(mov0) == "xyz" and a.live_mask(mova) == "w"
    assert a.dead_instructions == (mul,)
    assert a.constants == {0: (1.0, 1.0, 1.0, 1.0)}
    narrowed = a.reduced(add)
    assert narrowed is not None and narrowed.dest is not None and narrowed.dest.mask == "xyz"


def test_dp3_reads_its_fixed_components_and_stages() -> None:
    p = plan("ps.1.4\ntexld r1, t0\ntexld r2, t1\ntexcrd r3.rgb, t2\ndp3 r4.x, r1, r3\nmov r0, r4.r")
    a = analyse(p)
    assert a.live_stages == frozenset({1})  # r2 is sampled but never read
    tex2 = _instrs(p)[1]
    assert a.dead(tex2)
    assert {(1, 0), (1, 1), (1, 2), (3, 0), (3, 1), (3, 2)} <= a.live_after[2]


def test_texkill_is_never_dead_and_makes_its_register_live() -> None:
    p = plan("ps.1.4\ntexcrd r1.rgb, t0\nphase\ntexkill r1\nmov r0, c0")
    a = analyse(p)
    crd, kill, _ = _instrs(p)
    assert not a.dead(kill) and a.live_mask(crd) == "xyz"


def test_phase_marker_alpha() -> None:
    # Validation forbids reading a phase-1 alpha in phase 2, so r1.a is dead under either marker rule.
    p = plan("ps.1.4\nmov r1, c1\nphase\nmov r0.rgb, r1\n+mov r0.a, c0")
    mov1 = _instrs(p)[0]
    for model in (get_model("r200"), get_model("swiftshader"), None):
        assert analyse(p, model).live_mask(mov1) == "xyz"
    # With phase_alpha="zero" the marker redefines every alpha: nothing before it is live there.
    a = analyse(p, get_model("r200"))
    assert all(c != 3 for _, c in a.live_after[0])



@given(valid_program_parts(), st.integers(0, 2 ** 32 - 1), st.sampled_from(PROFILES), st.booleans())
def test_skipping_dead_work_keeps_the_guaranteed_outputs(parts: ProgramParts, seed: int, profile: str,
                                                         linear: bool) -> None:
    from tests.strategies import random_textures

    inputs = _used(parts, random_inputs(seed, (4, 4), True))
    bump = {s: tuple(np.random.default_rng(seed).uniform(-2, 2, 4)) for s in parts.bem_stages}
    kw = dict(constants=random_constants(seed), bump=bump, profile=profile,
              textures=random_textures(parts, seed, linear))
    full = ps14.run(parts.text, inputs, engine="reference", **kw)  # type: ignore[arg-type]
    skipped = ps14.run(parts.text, inputs, engine="numpy", skip_dead=True, **kw)  # type: ignore[arg-type]
    assert full.same_bits(skipped, registers=("r0",)), parts.text
    # Skipping is opt-in: the default run computes every register.
    assert ps14.run(parts.text, inputs, engine="numpy", **kw).same_bits(full)  # type: ignore[arg-type]
