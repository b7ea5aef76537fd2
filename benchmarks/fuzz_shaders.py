"""A long fuzz run over listings and bytecode: the checks of tests/test_fuzz_shaders.py, for as long as asked.

Run:  .venv/bin/python benchmarks/fuzz_shaders.py [--listings 20000] [--bytecode 200000] [--seed 1]
      [--seconds 600] [--no-long-numbers] [--no-run]

Mutates the shipped listings (programs/, programs/invalid/) and their bytecode with the mutations
of ``tests/shader_fuzzing.py`` and checks that every mutant ends cleanly: a ShaderError whose diagnostics
name a position, or a valid program that round-trips through bytecode and runs alike in the numpy
and reference engines. Listing mutants here may also hold digit runs of thousands of digits (beyond
Python's integer-string limit), unless ``--no-long-numbers``. Prints a markdown table of the
outcomes and, for each failure, the exception and a reproducer (the mutant's text or hex); exits 1
if any check failed. Not part of the test suite and not a timing: a budget run for CI-free time.
"""

from __future__ import annotations

import argparse
import random
import sys
import time
import traceback
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from tests.shader_fuzzing import (  # noqa: E402
    LISTINGS,
    check_bytecode,
    check_listing,
    mutate_bytecode,
    mutate_listing,
    seed_streams,
)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--listings", type=int, default=20000, help="listing mutants (default 20000)")
    ap.add_argument("--bytecode", type=int, default=200000, help="bytecode mutants (default 200000)")
    ap.add_argument("--seed", type=int, default=1, help="seed of the mutations (default 1)")
    ap.add_argument("--seconds", type=float, default=None, help="stop each part after this long")
    ap.add_argument("--no-long-numbers", action="store_true", help="no digit runs of thousands of digits")
    ap.add_argument("--no-run", action="store_true", help="do not run valid mutants in the engines")
    ap.add_argument("--show", type=int, default=5, help="failures printed in full per part (default 5)")
    args = ap.parse_args(argv)
    rng = random.Random(args.seed)
    streams = list(seed_streams())
    rows: list[tuple[str, Counter[str], float]] = []
    failures: list[tuple[str, str, str]] = []
    parts = [("listings", args.listings), ("bytecode", args.bytecode)]
    for part, count in parts:
        outcomes: Counter[str] = Counter()
        start = time.perf_counter()
        shown = 0
        for i in range(count):
            if args.seconds is not None and time.perf_counter() - start > args.seconds:
                break
            if part == "listings":
                mutant: str | bytes = mutate_listing(rng, rng.choice(LISTINGS), not args.no_long_numbers)
            else:
                mutant = mutate_bytecode(rng, rng.choice(streams))
            try:
                if part == "listings":
                    assert isinstance(mutant, str)
                    outcomes[check_listing(mutant, i, run=not args.no_run)] += 1
                else:
                    outcomes[check_bytecode(mutant, i, run=not args.no_run)] += 1
            except Exception as exc:  # noqa: BLE001 - every escape is what the run reports
                outcomes["FAILED"] += 1
                key = f"{type(exc).__name__}: {str(exc).splitlines()[0][:120] if str(exc) else ''}"
                if shown < args.show:
                    shown += 1
                    text = repr(mutant if isinstance(mutant, str) else mutant.hex())
                    if len(text) > 1500:  # the same --seed reproduces the whole mutant
                        text = f"{text[:700]} ... ({len(text) - 1400} characters) ... {text[-700:]}"
                    failures.append((part, key, f"mutant {i}: {text}\n{traceback.format_exc(limit=4)}"))
        rows.append((part, outcomes, time.perf_counter() - start))
    print(f"Command: `python benchmarks/fuzz_shaders.py {' '.join(sys.argv[1:] if argv is None else argv)}`\n")
    print("| part | mutants | valid | invalid | undecodable | FAILED | seconds |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    for part, c, secs in rows:
        print(f"| {part} | {sum(c.values())} | {c['valid']} | {c['invalid']} | {c['undecodable']} | {c['FAILED']} "
              f"| {secs:.0f} |")
    for part, key, detail in failures:
        print(f"\n{part}: {key}\n{detail}")
    return 1 if any(c["FAILED"] for _, c, _ in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
