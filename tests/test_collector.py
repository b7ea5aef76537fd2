"""Checking a long listing runs Python's cycle collector at most once (when it resumes), not every
few hundred allocations: the statements, issues and diagnostics hold no cycles, and each of its
passes would walk the ones still young (about a quarter of validation's time at 20,000 lines;
BENCHMARKS.md, "Parsing and checking long listings")."""

from __future__ import annotations

import gc
from collections.abc import Iterator
from pathlib import Path

import pytest

from ps14.cli.check import check_file
from ps14.parse import parse
from ps14.validation import validate_program

#: Lines that each make a diagnostic or two (unwritten components, modifiers on constants), so
#: that the error path's objects accumulate too.
_PATTERN = ["mul r0, r0, c0", "add r1, r0, c0 ; comment", "dp3_sat r2.rgb, r0_bx2, -c1",
            "mad_x2 r3.a, 1-r1.b, c0.a, r2 // why"]


def _listing(lines: int) -> str:
    return "ps.1.4\ndef c0, 1, 0.5, 0.25, -1\n" + "\n".join(_PATTERN[i % 4] for i in range(lines)) + "\n"


@pytest.fixture
def collections() -> Iterator[list[int]]:
    """The generations of the collections that run while the test does."""
    seen: list[int] = []

    def note(phase: str, info: dict[str, int]) -> None:
        if phase == "start":
            seen.append(info["generation"])

    gc.collect()
    gc.callbacks.append(note)
    try:
        yield seen
    finally:
        gc.callbacks.remove(note)


def test_validation_runs_no_collection(collections: list[int]) -> None:
    program = parse(_listing(5_000))
    gc.collect()  # (the allocations parse counted while it paused the collector start no pass here)
    collections.clear()
    diags = validate_program(program)
    assert len(diags) > 2_000
    assert len(collections) <= 1, collections  # (one pass when it resumes: the allocations it counted)


def test_check_runs_no_collection(tmp_path: Path, collections: list[int]) -> None:
    path = tmp_path / "long.psh"
    path.write_text(_listing(5_000))
    gc.collect()
    collections.clear()
    status, lines = check_file(path)
    assert status == 1 and len(lines) > 2_000
    assert len(collections) <= 1, collections  # (one pass when it resumes: the allocations it counted)
