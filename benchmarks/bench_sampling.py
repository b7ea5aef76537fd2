"""Cost of texture sampling per model and filter, in milliseconds per Mpixel.

Samples a 256x256 A8R8G8B8 2-D texture and a 32x32 X8R8G8B8 cube map at a 1024x1024 frame of
coordinates (image layout, so the quad LOD rule is active but irrelevant: no mips), for every number
model and point / linear filtering, and prints a markdown table (best of ``--repeat`` runs). The
last line estimates the chapter shader's texture work in r200: three bilinear lookups (two 32x32
cube maps, one 256x256 2-D map) and one point 2-D lookup.

With ``--tile N`` the frame is sampled in tiles of whole even rows of about N pixels (one
``sample()`` call per tile, quad layout kept), as the vectorised engine calls it (N = 8192);
per-call overhead and cache effects then show.

Usage: ``python benchmarks/bench_sampling.py [--size 1024] [--repeat 3] [--tile 8192]``
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np
from cmdline import command_line  # noqa: E402

from ps14.models import MODELS, NumberModel, get_model
from ps14.textures.sampler import sample
from ps14.textures.texture import Texture, texture_2d, texture_cube


def best_of(fn: Callable[[], object], repeat: int) -> float:
    """Best wall time of ``repeat`` runs after one warm-up, in seconds."""
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--size", type=int, default=1024, help="frame edge in pixels (default 1024)")
    ap.add_argument("--repeat", type=int, default=3, help="timed runs per cell, best kept (default 3)")
    ap.add_argument("--tile", type=int, default=0, help="pixels per sample() call (default: whole frame)")
    args = ap.parse_args(argv)
    rng = np.random.default_rng(0)
    n = args.size
    mpix = n * n / 1e6
    tex2d = texture_2d(rng.integers(0, 256, (256, 256, 4), dtype=np.uint8))
    cube = texture_cube(rng.integers(0, 256, (6, 32, 32, 3), dtype=np.uint8))
    j, i = np.meshgrid(np.arange(n), np.arange(n))
    coords2d = np.stack([(j + 0.5) / n * 1.3 - 0.1, (i + 0.5) / n * 1.3 - 0.1, np.zeros((n, n))], -1)
    theta = (j + 0.5) / n * 2 * np.pi
    phi = (i + 0.5) / n * np.pi
    dirs = np.stack([np.sin(phi) * np.cos(theta), np.cos(phi), np.sin(phi) * np.sin(theta)], -1)

    print(f"Command: `{command_line()}`  ")
    rows = max(2, (args.tile // n) & ~1) if args.tile else n
    tiling = f"tiles of {rows} rows" if rows < n else "one call"
    print(f"Frame {n}x{n} ({tiling}); 2-D texture 256x256 A8R8G8B8; cube 32x32 X8R8G8B8; ms per Mpixel, "
          f"best of {args.repeat}.\n")
    print("| model | 2-D point | 2-D linear | cube point | cube linear |")
    print("|---|---:|---:|---:|---:|")
    cells: dict[tuple[str, str, str], float] = {}
    for name in MODELS:
        model = get_model(name)
        row = []
        for kind, tex, co in (("2d", tex2d, coords2d), ("cube", cube, dirs)):
            for filt in ("point", "linear"):
                t: Texture = tex.with_sampler(filter=filt)
                tiles = [co[r:r + rows] for r in range(0, n, rows)]

                def run(t: Texture = t, tiles: list[np.ndarray] = tiles, model: NumberModel = model) -> None:
                    for c in tiles:
                        sample(t, c, model)

                sec = best_of(run, args.repeat)
                cells[(name, kind, filt)] = sec
                row.append(f"{sec / mpix * 1000:.1f}")
        print(f"| {name} | " + " | ".join(row) + " |")
    r200 = cells[("r200", "cube", "linear")] * 2 + cells[("r200", "2d", "linear")] + cells[("r200", "2d", "point")]
    print(f"\nChapter shader texture work in r200 at {n}x{n} (2 cube bilinear + 2-D bilinear + 2-D point): "
          f"{r200 * 1000:.0f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
