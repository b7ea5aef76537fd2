"""The numpy engine's plane programs (ps14.engines.planes): the tile size and the thread count never
change a result, non-finite inputs give the reference engine's bits, and the recording only drops
work that cannot change a value (scalar calls folded, repeats shared, unread results skipped)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ps14
from ps14.engines import planes, vector
from ps14.engines.common import COORD_LIMIT, texcoord_input
from ps14.machine import finish_result, prepare
from ps14.models import MODELS
from tests.strategies import ProgramParts, random_textures, valid_program_parts
from tests.test_engines import _used, random_constants, random_inputs

PROFILES = tuple(MODELS)


def with_specials(inputs: dict[str, np.ndarray], seed: int) -> dict[str, np.ndarray]:
    """Inputs with NaN, infinities, -0.0, huge and tiny values sprinkled in."""
    rng = np.random.default_rng(seed + 3)
    specials = np.array([np.nan, np.inf, -np.inf, -0.0, 3e38, -3e38, 1e-40, COORD_LIMIT, -2 * COORD_LIMIT])
    out = {}
    for name, a in inputs.items():
        a = a.copy()
        hit = rng.random(a.shape) < 0.2
        a[hit] = rng.choice(specials, size=int(hit.sum()))
        out[name] = a
    return out


def _job(parts: ProgramParts, seed: int, profile: str, shape: tuple[int, ...], linear: bool,
         special: bool = False) -> Any:
    inputs = _used(parts, random_inputs(seed, shape, True))
    if special:
        inputs = with_specials(inputs, seed)
    bump = {s: tuple(np.random.default_rng(seed).uniform(-2, 2, 4)) for s in parts.bem_stages}
    return prepare(parts.text, inputs, random_constants(seed), random_textures(parts, seed, linear), bump, profile)


@settings(max_examples=60, deadline=None)
@given(valid_program_parts(max_instructions=6), st.integers(0, 2 ** 32 - 1), st.sampled_from(PROFILES),
       st.booleans(), st.integers(1, 40),
       st.sampled_from([(6, 10), (5, 7), (13,), (2, 3, 4)]))
def test_tiles_never_change_a_result(parts: ProgramParts, seed: int, profile: str, linear: bool,
                                     tile: int, shape: tuple[int, ...]) -> None:
    job = _job(parts, seed, profile, shape, linear)
    whole = finish_result(job, vector.execute(job, tile=1 << 20, processes=1), "numpy")
    tiled = finish_result(job, vector.execute(job, tile=tile, processes=1), "numpy")
    assert whole.same_bits(tiled), parts.text


@pytest.mark.filterwarnings("ignore::RuntimeWarning")  # float32 models overflow on casts of 3e38
@settings(max_examples=60, deadline=None)
@given(valid_program_parts(), st.integers(0, 2 ** 32 - 1), st.sampled_from(PROFILES), st.booleans())
def test_non_finite_inputs_agree_with_the_reference(parts: ProgramParts, seed: int, profile: str,
                                                    linear: bool) -> None:
    job = _job(parts, seed, profile, (4, 4), linear, special=True)
    from ps14.engines import reference

    fast = finish_result(job, vector.execute(job, tile=8, processes=1), "numpy")
    ref = finish_result(job, reference.execute(job), "reference")
    assert fast.same_bits(ref), parts.text


def test_coordinate_fast_path_is_texcoord_input() -> None:
    # The engine widens t# alone when every value is finite and within COORD_LIMIT; texcoord_input
    # must then change nothing (signed zeros, subnormals and the limits themselves included).
    lim = np.float32(COORD_LIMIT)
    x = np.array([0.0, -0.0, 1e-45, -1e-45, lim, -lim, np.nextafter(lim, np.float32(0)), 0.1, -7.5],
                 dtype=np.float32)
    assert np.array_equal(texcoord_input(x).view(np.uint64), x.astype(np.float64).view(np.uint64))


def _program(text: str, profile: str = "r200", **inputs: Any) -> planes.CallGraph:
    shape = (4,)
    given = {k: np.broadcast_to(np.asarray(v, dtype=np.float64), shape + (4,)) for k, v in inputs.items()}
    return vector._Frame(prepare(text, given, None, None, None, profile)).program


class TestRecording:
    def test_constant_work_is_folded(self) -> None:
        prog = _program("ps.1.4\ndef c1, 0.5, 0.25, 1, 1\nmul r0, c1, c1\nadd r1, r0, c0")
        assert prog.nodes == []

    def test_unread_results_are_never_computed(self) -> None:
        # v0's conversion feeds only r1's first value, which mov r1, v1 replaces before anything reads it.
        prog = _program("ps.1.4\nmov r1, v0\nmov r1, v1\nmov r0, r1", v0=(0.5, 0.5, 0.5, 1), v1=(1, 0, 0, 1))
        colors = [n.extra for n in prog.nodes if n.fn is vector._color]
        assert colors and all(index == 1 for index, _ in colors)

    def test_a_repeated_call_is_recorded_once(self) -> None:
        prog = _program("ps.1.4\ndp3 r1, v0_bx2, v0_bx2\ndp3 r2, v0_bx2, v0\nmov r0, r1", v0=(0.5, 0.5, 0.5, 1))
        bx2 = [n for n in prog.nodes if n.fn.__name__ == "fx_source" and n.extra[0] == 4]
        assert len(bx2) == 3  # x, y, z of v0_bx2, once each

    def test_identity_calls_are_not_recorded(self) -> None:
        # A "none" source modifier hands back its operand in every model.
        for profile in PROFILES:
            prog = _program("ps.1.4\nadd r0, v0, v0", profile, v0=(0.5, 0.5, 0.5, 1))
            fns = {n.fn.__name__ for n in prog.nodes}
            assert "fx_source" not in fns and "fl_source" not in fns and "sw_source" not in fns, profile


@pytest.mark.parametrize("profile", PROFILES)
def test_large_frame_in_small_tiles_matches_one_tile(profile: str) -> None:
    # Enough pixels for many tiles of the default size on every worker.
    rng = np.random.default_rng(5)
    src = ("ps.1.4\ntexcrd r1.rgb, t0\ntexcrd r2.rgb, t1\nmad r3.rgb, r1_bx2, r2, r1\ndp3_sat r4, r3, r1\n"
           "phase\ntexkill r4\nlrp r0.rgb, r4, r3, v0\n+mov r0.a, v0.b")
    inputs = {"t0": rng.uniform(-2, 2, (64, 300, 4)), "t1": rng.uniform(-2, 2, (64, 300, 4)),
              "v0": rng.uniform(0, 1, (64, 300, 4))}
    job = prepare(src, inputs, None, None, None, profile)
    one = finish_result(job, vector.execute(job, tile=1 << 20, processes=1), "numpy")
    many = finish_result(job, vector.execute(job, tile=600, processes=1), "numpy")
    assert one.same_bits(many)
    patch = {k: v[:2, :6] for k, v in inputs.items()}
    ref = ps14.run(src, patch, profile=profile, engine="reference")
    assert ref.same_bits(ps14.run(src, patch, profile=profile, engine="numpy"))


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("form", ["t0", "t0.xyz", "t0.xyw", "t0_dw.xyw", "r1", "r1.xyz", "r1_dz", "r1_dz.xyz"])
def test_coordinates_read_only_the_components_the_engine_passes(profile: str, form: str) -> None:
    # The engine hands texture_coords only coordinate_components(src) of a register (the rest 0):
    # whatever the other components hold never changes the coordinates.
    from ps14.engines.common import MachineState, texture_coords
    from ps14.program import plan

    model = MODELS[profile]
    p = plan(f"ps.1.4\ntexcrd r1.rgb, t1\nphase\ntexld r0, {form}" if form.startswith("r") else
             f"ps.1.4\ntexld r0, {form}")
    src = p.steps[-1].instr.sources[0]  # type: ignore[union-attr]
    keep = planes.coordinate_components(src)
    rng = np.random.default_rng(1)
    full = rng.uniform(-2, 2, (16, 4))
    if src.reg.file == "r":
        full = model.texcoord(full)
    part = full.copy()
    part[:, [c for c in range(4) if c not in keep]] = 0
    regs: list[Any] = [None] * 6

    def coords(x: np.ndarray) -> np.ndarray:
        regs[src.reg.index] = x
        return texture_coords(model, MachineState(r=regs, t=regs, v=[None, None], c=None,  # type: ignore[arg-type]
                                                  killed=np.zeros(0, dtype=bool)), src)

    assert np.array_equal(coords(full).view(np.uint64), coords(part).view(np.uint64))
