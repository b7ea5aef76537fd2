"""Every shipped listing gives the same bits in every engine and model on hostile inputs.

Hostile: NaN, infinities, float32 overflow, denormals and values just outside the documented
ranges (``tests.strategies.HOSTILE_VALUES``) in every t# and v# input and constant, float textures
(A32B32G32R32F, A16B16G16R16F) holding such texels, and extreme finite bump matrices. The engines
must agree bit for bit (``Result.same_bits``) and print no NumPy RuntimeWarning (they are errors
here). Each compiled case loads (or, with an empty kernel cache, compiles) kernels, so the default
run draws one input set per listing and model and runs the compiled engine for one model per
listing (:func:`engines_for`); PS14_HYPOTHESIS=thorough draws four and runs it for every model.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np
import pytest

import ps14
from ps14.cli.bindings import parse_stages
from ps14.program import plan
from tests.strategies import random_textures
from tests.test_engines import random_bump, random_constants, random_inputs

ROOT = Path(__file__).resolve().parents[1]
PROGRAMS = sorted((ROOT / "programs").glob("*.psh"))
PROFILES = ("r200", "swiftshader", "float32", "ideal")
THOROUGH = os.environ.get("PS14_HYPOTHESIS") == "thorough"
SEEDS = range(4) if THOROUGH else range(1)


def engines_for(index: int, profile: str) -> tuple[str, ...]:
    """The engines compared for listing ``index`` in ``profile``: numpy against the reference
    always; the compiled engine too for one model per listing by default (listing i in model
    i mod 4, so every listing and every model meet it; each case compiles kernels for seconds),
    and for all of them under ``PS14_HYPOTHESIS=thorough``."""
    compiled = THOROUGH or PROFILES.index(profile) == index % len(PROFILES)
    return ("reference", "numpy", "compiled") if compiled else ("reference", "numpy")


def hostile_run(text: str, seed: int, profile: str, engine: str) -> ps14.Result:
    """One listing on a 4x6 image (2x2 quads, so mip LODs are computed) of hostile inputs."""
    p = plan(text)
    cubes = frozenset(s for s, info in parse_stages(text).items() if info.kind == "cube")
    inputs = random_inputs(seed, (4, 6), True, hostile=True)
    return ps14.run(text, inputs, random_constants(seed, hostile=True),
                    random_textures(p, seed, linear=seed % 2 == 0, hostile=True, cubes=cubes),
                    random_bump(p, seed, hostile=True), profile=profile, engine=engine)  # type: ignore[arg-type]


def test_the_inputs_are_hostile() -> None:
    # The oracle can fail only if the inputs hold what the tests claim: NaN, +-inf, beyond float32.
    x = np.concatenate([v.ravel() for v in random_inputs(0, (4, 6), True, hostile=True).values()])
    assert np.isnan(x).any() and np.isposinf(x).any() and np.isneginf(x).any()
    assert (np.abs(x[np.isfinite(x)]) > 3.5e38).any() and ((x != 0) & (np.abs(x) < 1e-38)).any()
    tex = random_textures(plan(PROGRAMS[0].read_text()), 0, True, hostile=True)
    assert any(t.info.is_float and np.isnan(t.levels[0]).any() for t in tex.values())


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("path", PROGRAMS, ids=[p.stem for p in PROGRAMS])
def test_shipped_listings_agree_on_hostile_inputs(path: Path, profile: str) -> None:
    text = path.read_text()
    engines = engines_for(PROGRAMS.index(path), profile)
    for seed in SEEDS:
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            got = {e: hostile_run(text, seed, profile, e) for e in engines}
        for e in engines[1:]:
            assert got[e].engine == e
            assert got[e].same_bits(got["reference"]), (path.name, profile, e, seed)


def test_every_listing_and_every_model_meet_the_compiled_engine() -> None:
    pairs = [(i, p) for i in range(len(PROGRAMS)) for p in PROFILES if "compiled" in engines_for(i, p)]
    assert {i for i, _ in pairs} == set(range(len(PROGRAMS)))
    assert {p for _, p in pairs} == set(PROFILES) or len(PROGRAMS) < len(PROFILES)
