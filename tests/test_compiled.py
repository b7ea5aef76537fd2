"""The compiled engine gives the numpy engine's (and so the reference engine's) bits in every model.

Each hypothesis example compiles a new program (about a second of numba time), so these tests draw
fewer examples than the numpy-vs-reference ones and pick one model per example; kernels land in
numba's disk cache, so a re-run replays hypothesis' database almost for free.
PS14_HYPOTHESIS=thorough explores more.
"""

from __future__ import annotations

import os
import warnings
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ps14
from ps14 import machine
from ps14.models import MODELS
from tests.strategies import ProgramParts, valid_program_parts
from tests.test_engines import _used, random_constants, random_inputs

compiled = pytest.importorskip("ps14.engines.compiled")
if not compiled.available():  # pragma: no cover
    pytest.skip("numba is not installed", allow_module_level=True)

PROFILES = tuple(MODELS)
THOROUGH = os.environ.get("PS14_HYPOTHESIS") == "thorough"
FEW = settings(max_examples=200 if THOROUGH else 10)


def random_textures(parts: ProgramParts, seed: int, linear: bool) -> dict[int, ps14.Texture]:
    """A random 2-D (8x8) or cube (4x4) RGBA8 texture, point or bilinear, on every sampled stage."""
    rng = np.random.default_rng(seed + 7)
    f: Any = "linear" if linear else "point"
    out: dict[int, ps14.Texture] = {}
    for s in sorted(parts.stages):
        if rng.integers(2):
            out[s] = ps14.texture_cube(rng.integers(0, 256, (6, 4, 4, 4), dtype=np.uint8), filter=f)
        else:
            out[s] = ps14.texture_2d(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8), filter=f,
                                     address=rng.choice(["wrap", "clamp", "mirror"]))
    return out


def _run_all(parts: ProgramParts, seed: int, profile: str, shape: tuple[int, ...], wide: bool, linear: bool,
             **extra: object) -> tuple[ps14.Result, ps14.Result]:
    inputs = _used(parts, random_inputs(seed, shape, wide))
    bump = {s: tuple(np.random.default_rng(seed).uniform(-2, 2, 4)) for s in parts.bem_stages}
    kw = dict(constants=random_constants(seed), bump=bump, profile=profile,
              textures=random_textures(parts, seed, linear), **extra)
    fast = ps14.run(parts.text, inputs, engine="compiled", **kw)  # type: ignore[arg-type]
    ref = ps14.run(parts.text, inputs, engine="numpy", **kw)  # type: ignore[arg-type]
    assert fast.engine == "compiled"
    return fast, ref


@FEW
@given(valid_program_parts(textures=False), st.integers(0, 2 ** 32 - 1), st.sampled_from(PROFILES), st.booleans())
def test_arithmetic_programs_agree(parts: ProgramParts, seed: int, profile: str, wide: bool) -> None:
    fast, ref = _run_all(parts, seed, profile, (7,), wide, False)
    assert fast.same_bits(ref), parts.text


@FEW
@given(valid_program_parts(), st.integers(0, 2 ** 32 - 1), st.sampled_from(PROFILES), st.booleans(),
       st.booleans())
def test_programs_with_textures_agree(parts: ProgramParts, seed: int, profile: str, wide: bool,
                                      linear: bool) -> None:
    # An even-sided image: texld of 2x2 quads, as on hardware.
    fast, ref = _run_all(parts, seed, profile, (4, 6), wide, linear)
    assert fast.same_bits(ref), parts.text


def test_against_the_reference_engine_in_every_model() -> None:
    text = ("ps.1.4\ndef c1, 0.5, -0.25, 1, 0.75\ntexld r1, t0\ntexcrd r2.rgb, t1\nmad_x2 r3.rgb, r1_bx2, r2, c1\n"
            "dp3_sat r4, r3, r1\nphase\ntexld r5, r3\ncmp r0.rgb, r3, r5, r4\n+lrp r0.a, r4.b, c1, v0")
    rng = np.random.default_rng(3)
    inputs = {"t0": rng.uniform(-1, 2, (4, 4, 4)), "t1": rng.uniform(-3, 3, (4, 4, 4)),
              "v0": rng.uniform(0, 1, (4, 4, 4))}
    tex = {1: ps14.texture_2d(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8), filter="linear"),
           5: ps14.texture_cube(rng.integers(0, 256, (6, 4, 4, 4), dtype=np.uint8), filter="linear")}
    for profile in PROFILES:
        a = ps14.run(text, inputs, textures=tex, profile=profile, engine="compiled")
        b = ps14.run(text, inputs, textures=tex, profile=profile, engine="reference")
        assert a.same_bits(b), profile


def test_float32_rounds_every_operation_and_never_fuses() -> None:
    # mad r0, r1, r1, -r2 with r1 = 1 + 2^-12, r2 = 1 + 2^-11: the exact a*a + c is 2^-24, which
    # float32 cannot get without an FMA: round(a*a) is a tie that rounds to even (1 + 2^-11), so the
    # unfused result is exactly 0.
    a, c = 1 + 2.0 ** -12, 1 + 2.0 ** -11
    text = "ps.1.4\ntexcrd r1.rgb, t0\ntexcrd r2.rgb, t1\nmad r0.rgb, r1, r1, -r2\n+mov r0.a, r1.b"
    inputs = {"t0": np.full((3, 4), a), "t1": np.full((3, 4), c)}
    res = ps14.run(text, inputs, profile="float32", engine="compiled")
    assert np.all(res.raw["r0"][:, :3] == np.float32(0.0))
    assert res.same_bits(ps14.run(text, inputs, profile="float32", engine="numpy"))
    # float64 (ideal) keeps the 2^-24.
    ideal = ps14.run(text, inputs, profile="ideal", engine="compiled")
    assert np.all(ideal.raw["r0"][:, :3] == 2.0 ** -24)


@pytest.mark.parametrize("dtype", [np.float32, np.float64, np.int64])
def test_scalar_clip_twin_is_np_clip(dtype: type) -> None:
    specials = [-0.0, 0.0, np.nan, -np.nan, np.inf, -np.inf, 1.0, -1.0, 0.5, 8.0, -8.0, 9.0, -9.0, 1e-45]
    xs: np.ndarray = np.array(specials if dtype is not np.int64 else [-9, -8, -1, 0, 1, 7, 8, 9], dtype=dtype)
    twin = compiled.scalar_kernel(ps14.models.base.clip)
    for lo, hi in ((0, 1), (-8, 8)):
        lo_, hi_ = dtype(lo), dtype(hi)
        want = np.clip(xs, lo_, hi_)
        got: np.ndarray = np.array([twin(x, lo_, hi_) for x in xs], dtype=dtype)
        assert want.tobytes() == got.tobytes()


def test_skip_dead_keeps_the_guaranteed_outputs() -> None:
    text = "ps.1.4\nmul r1, v0, c0\nadd r2, v0, c1\nmov r0.rgb, r2\n+mov r0.a, c2"
    inputs = {"v0": np.random.default_rng(0).uniform(0, 1, (5, 4))}
    consts = {"c0": (0.5, 0.5, 0.5, 0.5), "c1": (0.25, 0.1, 0.2, 0.3), "c2": (1, 1, 1, 1)}
    full = ps14.run(text, inputs, consts, engine="reference")
    skip = ps14.run(text, inputs, consts, engine="compiled", skip_dead=True)
    assert np.array_equal(full.raw["r0"], skip.raw["r0"]) and np.array_equal(full.rgba8, skip.rgba8)
    assert not np.array_equal(full.raw["r1"], skip.raw["r1"])  # mul r1 is dead, so never computed
    assert ps14.run(text, inputs, consts, engine="compiled").same_bits(full)  # not skipping: complete


def test_engine_names_and_auto_choice() -> None:
    assert "compiled" in machine.ENGINES and "auto" in machine.ENGINES
    small = ps14.run("ps.1.4\nmov r0, c3", {}, {"c3": (0.1, 0.2, 0.3, 0.4)})
    assert small.engine in ("numpy", "compiled")
    big = ps14.run("ps.1.4\nmov r0, v0", {"v0": np.zeros((256, 256, 4))}, engine="auto")
    assert big.engine == "compiled"
    with pytest.raises(ps14.PS14Error):
        ps14.run("ps.1.4\nmov r0, v0", {"v0": (1, 1, 1, 1)}, engine="turbo")  # type: ignore[arg-type]


def test_without_numba_the_numpy_engine_runs_and_says_so_once(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(compiled, "numba", None)
    monkeypatch.setattr(machine, "_warned", [])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        a = ps14.run("ps.1.4\nmov r0, v0", {"v0": (0.5, 0, 0, 1)}, engine="compiled")
        b = ps14.run("ps.1.4\nmov r0, v0", {"v0": (0.5, 0, 0, 1)}, engine="auto")
    assert a.engine == b.engine == "numpy"
    assert sum("numba is not installed" in str(w.message) for w in caught) == 1


def test_kernels_are_cached_in_process() -> None:
    text = "ps.1.4\nmul_x2 r0, v0, c0"
    job = machine.prepare(text, {"v0": np.zeros((2, 4))}, {"c0": (1, 1, 1, 1)}, None, None, "swiftshader")
    first = compiled.compile_job(job)
    assert compiled.is_compiled(job)
    again = compiled.compile_job(machine.prepare(text, {"v0": np.ones((9, 4))}, None, None, None, "swiftshader"))
    assert [k for _, k in first] == [k for _, k in again]


@FEW
@given(valid_program_parts(), st.integers(0, 2 ** 32 - 1), st.sampled_from(PROFILES))
def test_compiled_skipping_dead_work_keeps_the_guaranteed_outputs(parts: ProgramParts, seed: int,
                                                                  profile: str) -> None:
    from tests.test_analysis import _guaranteed_equal

    fast, ref = _run_all(parts, seed, profile, (4, 4), True, True, skip_dead=True)
    assert _guaranteed_equal(fast, ref), parts.text
