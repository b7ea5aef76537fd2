"""The constants of ``--engine auto``'s cost model (:mod:`ps14.engines.cost`), measured.

Run:  .venv/bin/python benchmarks/bench_auto.py [--sizes 256,1024] [--repeat 3] [--cold]

Each figure comes from a fresh interpreter, as a one-shot ``ps14 run`` sees it: the chapter
listing (r200) on the built-in sphere scene, timed from the ``ps14.run`` call to its result.

- numpy us/pixel: the numpy engine's best frame time over the pixel count;
- compiled us/pixel: the compiled engine's best frame time once its kernel is in the process;
- load s: getting the kernel from the kernel cache (generating its source, linking its object
  file), the first compiled call's time minus a warm call's, after a numpy frame in the same
  process has paid what both engines pay first (parsing the listing, imports);
- compile s (``--cold``): the same with an empty kernel cache (a temporary ``PS14_KERNEL_CACHE``),
  i.e. generating and compiling the kernel.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from cmdline import command_line  # noqa: E402

CHILD = r"""
import json, sys, time
from ps14.data import chapter_listing
from ps14.scenes import ChapterScene, chapter_textures, scene_inputs
import ps14
size, engine, repeat = int(sys.argv[1]), sys.argv[2], int(sys.argv[3])
scene = ChapterScene("sphere", size, size)
inputs, textures = dict(scene_inputs(scene)), chapter_textures(scene)
listing = chapter_listing()[0]
if engine != "numpy":  # what both engines pay first (parsing, imports, the scene) is not the load
    ps14.run(listing, inputs, textures=textures, profile="r200", engine="numpy")
times = []
for _ in range(repeat):
    t = time.perf_counter()
    ps14.run(listing, inputs, textures=textures, profile="r200", engine=engine)
    times.append(time.perf_counter() - t)
print(json.dumps(times))
"""


def child(size: int, engine: str, repeat: int, cache: str | None = None) -> list[float]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    if cache is not None:
        env["PS14_KERNEL_CACHE"] = cache
    done = subprocess.run([sys.executable, "-c", CHILD, str(size), engine, str(repeat)], env=env, cwd=ROOT,
                          capture_output=True, text=True, check=True)
    return list(json.loads(done.stdout.splitlines()[-1]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--sizes", default="256,1024")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--cold", action="store_true", help="also time a compile into an empty kernel cache")
    args = ap.parse_args()
    print(f"`{command_line()}` on {platform.machine()}, "
          f"{os.cpu_count()} cores")
    print()
    print("| frame | numpy us/pixel | compiled us/pixel (warm) | load s (kernel cache) | compile s (cold) |")
    print("|---|---:|---:|---:|---:|")
    for size in (int(s) for s in args.sizes.split(",")):
        px = size * size
        numpy_t = child(size, "numpy", args.repeat)
        child(size, "compiled", 1)  # makes sure the disk cache holds the kernel
        comp = child(size, "compiled", args.repeat)
        load = comp[0] - min(comp[1:])
        cold = "-"
        if args.cold:
            with tempfile.TemporaryDirectory() as tmp:
                first = child(size, "compiled", 2, cache=tmp)
            cold = f"{first[0] - first[1]:.1f}"
        print(f"| {size}x{size} | {min(numpy_t) / px * 1e6:.3f} | {min(comp[1:]) / px * 1e6:.3f} | {load:.2f} | "
              f"{cold} |")


if __name__ == "__main__":
    main()
