"""Run one benchmark against two source trees in turns and compare its tables cell by cell.

Each round runs the benchmark once per tree, in a child process with that tree first on
``PYTHONPATH`` (and a kernel cache of its own, so compiled kernels of one tree never serve the
other); the rounds alternate the trees, so both see the same machine load. Every numeric cell of
the benchmark's markdown tables is kept at its smallest value over the rounds, and each row of
the printed table is one such cell: before, after, and their ratio (after / before).

Usage: ``python benchmarks/side_by_side.py BEFORE_TREE AFTER_TREE [--rounds 3] -- BENCH.py ARGS...``
(``BENCH.py`` relative to ``benchmarks/``; e.g. ``-- bench_sampling.py --size 512``).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from cmdline import command_line  # noqa: E402

_NUMBER = re.compile(r"^-?\d+(\.\d+)?$")


def cells(text: str) -> dict[tuple[str, str], float]:
    """The numeric cells of the markdown tables in ``text``, keyed by (row label, column name):
    the label joins the row's non-numeric cells, the column is the header's name."""
    out: dict[tuple[str, str], float] = {}
    header: list[str] = []
    for line in text.splitlines():
        if not line.startswith("|"):
            header = []
            continue
        row = [c.strip() for c in line.strip().strip("|").split("|")]
        if not header:
            header = row
            continue
        if all(set(c) <= set("-:") for c in row):
            continue
        label = " / ".join(c for c in row if not _NUMBER.match(c.replace(",", "")))
        for name, c in zip(header, row, strict=False):
            if _NUMBER.match(c.replace(",", "")):
                out[(label, name)] = float(c.replace(",", ""))
    return out


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    split = argv.index("--") if "--" in argv else len(argv)
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before", help="source tree of the 'before' column")
    ap.add_argument("after", help="source tree of the 'after' column")
    ap.add_argument("--rounds", type=int, default=3, help="runs per tree, alternating (default 3)")
    ap.add_argument("--caches", help="directory of the trees' kernel caches (default: fresh ones, so cold)")
    args = ap.parse_args(argv[:split])
    bench = argv[split + 1:]
    if not bench:
        ap.error("give the benchmark after --")
    trees = {"before": Path(args.before).resolve(), "after": Path(args.after).resolve()}
    best: dict[str, dict[tuple[str, str], float]] = {k: {} for k in trees}
    with tempfile.TemporaryDirectory() as fresh:
        caches = args.caches or fresh
        for _ in range(args.rounds):
            for key, tree in trees.items():
                env = dict(os.environ, PYTHONPATH=str(tree), PS14_KERNEL_CACHE=str(Path(caches) / key))
                got = subprocess.run([sys.executable, *bench], cwd=tree / "benchmarks", env=env,
                                     capture_output=True, text=True)
                if got.returncode:
                    print(f"{key} tree: the benchmark failed:\n{got.stderr[-3000:]}", file=sys.stderr)
                    return 1
                for cell, value in cells(got.stdout).items():
                    best[key][cell] = min(best[key].get(cell, value), value)
    print(f"Command: `{command_line()}`, smallest value of each cell over {args.rounds} rounds\n")
    print("| row | column | before | after | after / before |\n|---|---|---:|---:|---:|")
    for cell, before in best["before"].items():
        after = best["after"].get(cell)
        if after is not None:
            ratio = f"{after / before:.2f}" if before else "-"
            print(f"| {cell[0]} | {cell[1]} | {before:g} | {after:g} | {ratio} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
