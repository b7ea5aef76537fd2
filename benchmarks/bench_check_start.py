"""Time to check one listing from a cold start: ``ps14 check FILE`` as an editor or a pre-commit
hook runs it (issue 15: under 0.3 s), interpreter start and imports included.

Run:  .venv/bin/python benchmarks/bench_check_start.py [--rounds 9] [--against DIR] [FILE ...]

Each round starts a fresh ``python -c "from ps14.cli import main; main(['check', FILE])"`` with
Python's bytecode cache on (as an installed package runs; ``PYTHONDONTWRITEBYTECODE`` is removed
from the child's environment) and reports its wall time and its CPU time (user + system, from
``resource.getrusage(RUSAGE_CHILDREN)``), best and median of ``--rounds``; the child also says
which heavy modules it imported (numpy, numba, OpenImageIO, the scene). ``--against DIR`` runs the
``ps14`` package found in ``DIR`` (``git archive REV ps14 | tar -x -C DIR``) in alternating rounds.
The default listing is the chapter's (``programs/diffuse_cube_mapping.psh``). Prints a markdown
table for BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = """
import sys
from ps14.cli import main
code = main(["check", sys.argv[1]])
heavy = [m for m in ("numpy", "numba", "OpenImageIO", "ps14.scenes", "ps14.machine") if m in sys.modules]
print("imported:", ",".join(heavy) or "-", file=sys.stderr)
sys.exit(code)
"""


def one_round(package_root: Path, listing: Path) -> tuple[float, float, str]:
    """Wall and CPU seconds of one ``ps14 check`` child, and the heavy modules it imported."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
    env["PYTHONPATH"] = str(package_root)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    # (cwd: the tree itself, since `python -c` puts the working folder first on the path)
    done = subprocess.run([sys.executable, "-c", CHILD, str(listing.resolve())], env=env, cwd=package_root,
                          capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode not in (0, 1):
        raise SystemExit(f"bench_check_start: the check of {listing} failed:\n{done.stderr}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    imported = next((line.split(":", 1)[1].strip() for line in done.stderr.splitlines()
                     if line.startswith("imported:")), "?")
    return wall, cpu, imported


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("files", nargs="*", type=Path, default=[ROOT / "programs" / "diffuse_cube_mapping.psh"])
    ap.add_argument("--rounds", type=int, default=9)
    ap.add_argument("--against", type=Path, default=None, help="a folder holding another ps14 package")
    args = ap.parse_args()
    trees = [("this tree", ROOT)] + ([("against", args.against)] if args.against else [])
    for tree in trees:  # warm the bytecode caches: the first start of a tree compiles its modules
        one_round(tree[1], args.files[0])
    rows: dict[tuple[str, str], list[tuple[float, float, str]]] = {}
    for _ in range(args.rounds):
        for listing in args.files:
            for name, root in trees:
                rows.setdefault((listing.name, name), []).append(one_round(root, listing))
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = float("nan")
    print(f"`python benchmarks/bench_check_start.py --rounds {args.rounds}"
          f"{' --against DIR' if args.against else ''}` (load average {load:.1f} at the end)\n")
    print("| listing | tree | wall best / median (s) | CPU best / median (s) | heavy modules imported |")
    print("|---|---|---:|---:|---|")
    for (listing_name, tree), got in rows.items():
        walls, cpus = [g[0] for g in got], [g[1] for g in got]
        print(f"| {listing_name} | {tree} | {min(walls):.3f} / {statistics.median(walls):.3f} | "
              f"{min(cpus):.3f} / {statistics.median(cpus):.3f} | {got[-1][2]} |")


if __name__ == "__main__":
    main()
