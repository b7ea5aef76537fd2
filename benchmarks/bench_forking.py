"""The numpy engine on one process against two, on a quiet machine and with the other core busy.

Run:  .venv/bin/python benchmarks/bench_forking.py [--size 1024] [--rounds 5]

The chapter listing (``programs/diffuse_cube_mapping.psh``) at ``--size`` squared, r200, Affine
inputs, ``skip_dead``, bilinear 256x256 2-D maps and 32x32 cubes (``bench_engines.textures``). Each round
times one frame with ``processes=1``, one with ``processes=2`` and one with the default (as many
as :func:`ps14.engines.forking.spare_cores` finds), alternately, so that drift in the
machine's speed touches both columns alike; the "busy" rows run the same rounds while a child
process spins on the CPU (``--hogs`` of them, default one: on a 2-core machine, the second core).
Prints a markdown table (best and median ms per frame, and the ratio of two processes over one)
with the command at the top, for BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import platform
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bench_engines import textures  # noqa: E402

import ps14  # noqa: E402
from ps14.inputs import Affine  # noqa: E402


def spin() -> None:  # pragma: no cover - runs in the hog process
    """Keep one CPU busy until killed."""
    x = 0
    while True:
        x += 1


def planes(size: int) -> dict[str, Affine]:
    """A full-screen quad's inputs: uv in t0, a constant frame in t1-t3, an eye ramp in t4."""
    s = 1.0 / size
    return {
        "t0": Affine((0.5 * s, 0.5 * s, 0, 1), (s, 0, 0, 0), (0, s, 0, 0), (size, size)),
        "t1": Affine((1, 0, 0, 0), (0, 0, 0, 0), (0, 0, 0, 0), (size, size)),
        "t2": Affine((0, 1, 0, 0), (0, 0, 0, 0), (0, 0, 0, 0), (size, size)),
        "t3": Affine((0, 0, 1, 0), (0, 0, 0, 0), (0, 0, 0, 0), (size, size)),
        "t4": Affine((-0.5, -0.5, -1, 0), (s, 0, 0, 0), (0, s, 0, 0), (size, size)),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--hogs", type=int, default=1, help="busy processes in the 'busy' rows")
    args = ap.parse_args()
    listing = (ROOT / "programs" / "diffuse_cube_mapping.psh").read_text()
    feed, tex = planes(args.size), textures(linear=True)

    def frame(processes: int | None) -> float:
        t = time.perf_counter()
        ps14.run(listing, feed, textures=tex, engine="numpy", skip_dead=True, processes=processes)
        return time.perf_counter() - t

    frame(1)  # caches (the traced program, the sampler's tables) filled before timing
    rows = []
    for label, hogs in (("quiet", 0), (f"{args.hogs} busy process(es)", args.hogs)):
        # fork, not spawn: the hogs start at once, and they are killed before the frames that follow
        ctx = multiprocessing.get_context("fork")
        procs = [ctx.Process(target=spin, daemon=True) for _ in range(hogs)]
        for p in procs:
            p.start()
        try:
            time.sleep(0.5 if hogs else 0.0)
            times: dict[int | None, list[float]] = {1: [], 2: [], None: []}
            for _ in range(args.rounds):
                for n in (1, 2, None):
                    times[n].append(frame(n))
        finally:
            for p in procs:
                p.kill()
                p.join()
        one, two, auto = (statistics.median(times[n]) for n in (1, 2, None))
        rows.append((label, min(times[1]), one, min(times[2]), two, two / one, auto / one))
    print(f"`python benchmarks/bench_forking.py --size {args.size} --rounds {args.rounds} --hogs {args.hogs}` "
          f"({platform.machine()}, {os.cpu_count()} CPUs, Python {platform.python_version()}, "
          f"numpy {np.__version__})\n")
    print("| machine | 1 process best / median (ms) | 2 processes best / median (ms) | 2 over 1 (medians) | "
          "default (spare cores) over 1 |")
    print("|---|---:|---:|---:|---:|")
    for label, b1, m1, b2, m2, ratio, auto in rows:
        print(f"| {label} | {b1 * 1e3:.0f} / {m1 * 1e3:.0f} | {b2 * 1e3:.0f} / {m2 * 1e3:.0f} | {ratio:.2f} | "
              f"{auto:.2f} |")


if __name__ == "__main__":
    main()
