"""Two engines, one truth: the vectorised engine agrees bit for bit with the per-pixel reference on
random valid programs and random inputs, in every model; and the tile size never changes a result."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

import ps14
from ps14.models import MODELS
from tests.strategies import ProgramParts, hostile_array, random_textures, valid_program_parts

PROFILES = tuple(MODELS)


def random_inputs(seed: int, shape: tuple[int, ...], wide: bool, hostile: bool = False) -> dict[str, np.ndarray]:
    """t0-t5 and v0-v1 with values in and beyond the documented ranges (wide: +-12, NaN-free;
    hostile: half of them NaN, infinities, overflow, denormals and range edges, ``hostile_array``)."""
    rng = np.random.default_rng(seed)
    span = 12.0 if wide else 1.0
    if hostile:
        return {name: hostile_array(rng, shape + (4,), span) for name in
                ("t0", "t1", "t2", "t3", "t4", "t5", "v0", "v1")}
    out = {f"t{i}": rng.uniform(-span, span, shape + (4,)) for i in range(6)}
    out.update({f"v{i}": rng.uniform(-0.25, 1.25, shape + (4,)) for i in range(2)})
    return out


def random_constants(seed: int, hostile: bool = False) -> dict[str, tuple[float, ...]]:
    rng = np.random.default_rng(seed + 1)
    if hostile:
        return {f"c{i}": tuple(hostile_array(rng, (4,), 1.5)) for i in range(8)}
    return {f"c{i}": tuple(rng.uniform(-1.5, 1.5, 4)) for i in range(8)}


def random_bump(parts: ProgramParts | Any, seed: int, hostile: bool = False) -> dict[int, tuple[float, ...]]:
    """bem matrices for ``parts.bem_stages``: uniform in [-2, 2], or (hostile) with extreme finite
    entries (a bump matrix must be finite: ``ps14.run`` refuses NaN and infinities)."""
    rng = np.random.default_rng(seed)
    out = {}
    for s in parts.bem_stages:
        m = hostile_array(rng, (4,)) if hostile else rng.uniform(-2, 2, 4)
        out[s] = tuple(np.nan_to_num(m, nan=0.5, posinf=1e30, neginf=-1e30))
    return out


def _used(parts: ProgramParts, inputs: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    keep = {f"t{i}" for i in parts.texcoords} | ({"v0", "v1"} if parts.uses_colors else set())
    return {k: v for k, v in inputs.items() if k in keep}


@given(valid_program_parts(textures=False), st.integers(0, 2 ** 32 - 1), st.sampled_from(PROFILES),
       st.booleans())
def test_arithmetic_programs_agree(parts: ProgramParts, seed: int, profile: str, wide: bool) -> None:
    inputs = _used(parts, random_inputs(seed, (5,), wide))
    bump = {s: tuple(np.random.default_rng(seed).uniform(-2, 2, 4)) for s in parts.bem_stages}
    kw = dict(constants=random_constants(seed), bump=bump, profile=profile)
    fast = ps14.run(parts.text, inputs, engine="numpy", **kw)  # type: ignore[arg-type]
    ref = ps14.run(parts.text, inputs, engine="reference", **kw)  # type: ignore[arg-type]
    assert fast.same_bits(ref), parts.text


@given(valid_program_parts(textures=False, max_instructions=4), st.integers(0, 2 ** 32 - 1),
       st.sampled_from(PROFILES), st.integers(1, 40))
def test_tile_size_never_changes_a_result(parts: ProgramParts, seed: int, profile: str, tile: int) -> None:
    inputs = _used(parts, random_inputs(seed, (6, 10), True))
    kw = dict(constants=random_constants(seed), profile=profile)
    whole = ps14.run(parts.text, inputs, tile=1 << 20, **kw)  # type: ignore[arg-type]
    tiled = ps14.run(parts.text, inputs, tile=tile, **kw)  # type: ignore[arg-type]
    assert whole.same_bits(tiled)


def test_same_bits_detects_a_difference() -> None:
    # The oracle comparison itself must be able to fail.
    a = ps14.run("ps.1.4\nmov r0, v0", {"v0": np.full((3, 4), 0.5)})
    b = ps14.run("ps.1.4\nmov r0, v0", {"v0": np.full((3, 4), 0.25)})
    assert not a.same_bits(b)


@given(valid_program_parts(), st.integers(0, 2 ** 32 - 1), st.sampled_from(PROFILES), st.booleans())
def test_programs_agree_on_hostile_inputs(parts: ProgramParts, seed: int, profile: str, linear: bool) -> None:
    # NaN, infinities, overflow, denormals and range edges in every input, constant and (float)
    # texel: the numpy engine still gives the reference engine's bits, and no RuntimeWarning.
    inputs = _used(parts, random_inputs(seed, (4, 6), True, hostile=True))
    kw = dict(constants=random_constants(seed, hostile=True), bump=random_bump(parts, seed, hostile=True),
              profile=profile, textures=random_textures(parts, seed, linear, hostile=True))
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        fast = ps14.run(parts.text, inputs, engine="numpy", **kw)  # type: ignore[arg-type]
        ref = ps14.run(parts.text, inputs, engine="reference", **kw)  # type: ignore[arg-type]
    assert fast.same_bits(ref), parts.text
