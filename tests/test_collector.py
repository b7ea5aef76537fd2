"""Checking a long listing runs Python's cycle collector not at all, where it would run every few
hundred allocations: the statements, issues and diagnostics hold no cycles, and each of its passes
would walk the ones still young (about a quarter of validation's time at 20,000 lines;
BENCHMARKS.md, "Parsing and checking long listings"). When the collector resumes, what was made
meanwhile goes to the oldest generation unwalked, and the collector still finds the cycles there."""

from __future__ import annotations

import gc
import weakref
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
    assert collections == []  # (not even when it resumes: what the pause made moved to the oldest generation)


def test_check_runs_no_collection(tmp_path: Path, collections: list[int]) -> None:
    path = tmp_path / "long.psh"
    path.write_text(_listing(5_000))
    gc.collect()
    collections.clear()
    status, lines = check_file(path)
    assert status == 1 and len(lines) > 2_000
    assert collections == []


def test_what_the_pause_made_moves_to_the_oldest_generation() -> None:
    # so that the first young collection after it does not walk every statement (ps14.parse)
    gc.collect()
    program = parse(_listing(300))
    oldest = {id(o) for o in gc.get_objects(generation=2)}
    assert all(id(s) in oldest for s in program.statements)
    assert id(program) in oldest


def test_cycles_made_around_a_parse_are_still_collected() -> None:
    class Node:
        other: object = None

    a, b = Node(), Node()
    a.other, b.other = b, a  # a cycle, young when the parse starts
    gone = weakref.ref(a)
    parse(_listing(200))
    del a, b
    gc.collect()
    assert gone() is None


def test_objects_the_program_froze_stay_frozen() -> None:
    # gc.unfreeze would release them: the resume then skips moving its objects (ps14.parse).
    gc.freeze()
    try:
        frozen = gc.get_freeze_count()
        assert frozen > 0
        parse(_listing(200))
        validate_program(parse(_listing(200)))
        assert gc.get_freeze_count() == frozen
    finally:
        gc.unfreeze()
