"""Fuzzing: mutated listings and bytecode streams end only in clean outcomes.

A mutant is assembled (or decoded); it must give a :class:`ps14.ShaderError` whose diagnostics
name a position, or a valid program that round-trips through bytecode and runs alike in the numpy
and reference engines (``tests/shader_fuzzing.py``). Never another exception. The seeds are the shipped
listings (``programs/``, ``programs/invalid/``) and their bytecode (what ``ps14 asm`` writes).
``benchmarks/fuzz_shaders.py`` runs the same checks for as long as one likes.
"""

from __future__ import annotations

import os
import random

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ps14
from ps14.diagnostics import Diagnostic, ShaderError
from tests.shader_fuzzing import (
    LISTINGS,
    _positioned,
    check_bytecode,
    check_listing,
    mutate_bytecode,
    mutate_listing,
    seed_streams,
)

THOROUGH = os.environ.get("PS14_HYPOTHESIS") == "thorough"


STREAMS = seed_streams()


@settings(max_examples=2000 if THOROUGH else 120, deadline=None)
@given(st.sampled_from(LISTINGS), st.randoms(use_true_random=False), st.integers(0, 2 ** 16))
def test_mutated_listings_end_cleanly(text: str, rng: random.Random, seed: int) -> None:
    check_listing(mutate_listing(rng, text), seed)


@settings(max_examples=5000 if THOROUGH else 300, deadline=None)
@given(st.sampled_from(STREAMS), st.randoms(use_true_random=False), st.integers(0, 2 ** 16))
def test_mutated_bytecode_ends_cleanly(data: bytes, rng: random.Random, seed: int) -> None:
    check_bytecode(mutate_bytecode(rng, data), seed)


def test_the_seeds_cover_valid_and_invalid_outcomes() -> None:
    # The checks can fail only if both kinds of outcome are reached: the shipped listings are
    # valid and run alike, the invalid examples are positioned errors.
    outcomes = [check_listing(t, i) for i, t in enumerate(LISTINGS)]
    assert outcomes.count("valid") >= 15 and outcomes.count("invalid") >= 10
    assert len(STREAMS) >= 15 and all(check_bytecode(d, run=False) == "valid" for d in STREAMS)
    rng = random.Random(0)
    kinds = {check_bytecode(mutate_bytecode(rng, STREAMS[0]), run=False) for _ in range(300)}
    assert kinds == {"undecodable", "invalid", "valid"}


@pytest.mark.parametrize(("text", "code"), [
    ("ps.1.4\ndef c0, 1e39, 0, 0, 0\nmov r0, c0", "P116"),
    ("ps.1.4\nmov r0, \ufeffc0", "P100"),
    ("ps.1.4\nmov r0, c0\x00", "P100"),
])
def test_known_escapes_stay_diagnostics(text: str, code: str) -> None:
    with pytest.raises(ShaderError) as err:
        ps14.assemble(text)
    assert err.value.diagnostics[0].code == code
    assert check_listing(text) == "invalid"


def test_an_unclean_outcome_fails_the_check() -> None:
    # The checks can fail: a diagnostic without a position is not a clean outcome.
    with pytest.raises(AssertionError):
        _positioned(ShaderError(Diagnostic("B300", "no position here")))
    with pytest.raises(AssertionError):
        _positioned(ShaderError(Diagnostic("V275", "r0 is never written")))  # line 0
