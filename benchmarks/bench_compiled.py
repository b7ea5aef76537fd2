"""Compiled engine speed: the chapter listing at 1024x1024 with bilinear filtering, numpy vs compiled.

The compiled engine runs the chapter as one fused kernel per frame in the r200, float32 and ideal
models (column "fused"); swiftshader runs segment kernels with numpy sampling in between.

Run:  .venv/bin/python benchmarks/bench_compiled.py [--size 1024] [--repeat 3]

Textures as benchmarks/bench_engines.py: 256x256 2-D maps (the normal map point-sampled, the base
map bilinear) and 32x32 cube maps (bilinear). Prints a markdown table (ms per frame of each engine,
their ratio, the compiled engine's CPU time over all threads -- steadier than wall time on a shared
machine --, the one-off compile time of the compiled engine in this process and whether both
engines agreed bit for bit) with the command line at the top. The compile column is near zero when
numba's disk cache already holds the kernels.
"""

from __future__ import annotations

import argparse
import os
import platform
import sys
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np
from cmdline import command_line  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_engines as be  # noqa: E402

import ps14  # noqa: E402


def timed(fn: Callable[[], object], repeat: int) -> float:
    return timed_cpu(fn, repeat)[0]


def timed_cpu(fn: Callable[[], object], repeat: int) -> tuple[float, float]:
    """Best wall time and best CPU time (all threads) of ``repeat`` calls: on a shared machine the
    CPU time is the steadier measure of the work done."""
    best, cpu = float("inf"), float("inf")
    for _ in range(repeat):
        t, c = time.perf_counter(), time.process_time()
        fn()
        best = min(best, time.perf_counter() - t)
        cpu = min(cpu, time.process_time() - c)
    return best, cpu


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    import numba

    print(f"`{command_line()}` on {platform.machine()}, {os.cpu_count()} cores, "
          f"numpy {np.__version__}, numba {numba.__version__} ({numba.get_num_threads()} threads); the numpy engine "
          "on one process here (it forks only while numba has started no threads: bench_peers and bench_engines "
          "time it first, on two)\n")
    print("| listing | profile | numpy ms/frame | compiled ms/frame | compiled CPU ms | speed-up | fused | compile s "
          "| same bits |")
    print("|---|---|---:|---:|---:|---:|---|---:|---|")
    from ps14 import machine
    from ps14.engines import compiled
    inputs = be.scene_inputs(args.size)
    listings = {"chapter (bilinear)": (be.CHAPTER, True), "arithmetic only": (be.ARITH, False)}
    for name, (text, linear) in listings.items():
        tex = be.textures(linear)
        for profile in ps14.MODELS:
            t0 = time.perf_counter()
            first = ps14.run(text, inputs, textures=tex, profile=profile, engine="compiled")
            compile_s = time.perf_counter() - t0
            fast, cpu = timed_cpu(lambda: ps14.run(text, inputs, textures=tex, profile=profile,  # noqa: B023
                                                   engine="compiled"), args.repeat)
            compile_s = max(0.0, compile_s - fast)
            slow_res = ps14.run(text, inputs, textures=tex, profile=profile, engine="numpy")
            slow = timed(lambda: ps14.run(text, inputs, textures=tex, profile=profile,  # noqa: B023
                                          engine="numpy"), args.repeat)
            fused = compiled.fusable(machine.prepare(text, inputs, None, tex, None, profile))
            print(f"| {name} | {profile} | {slow * 1e3:.0f} | {fast * 1e3:.0f} | {cpu * 1e3:.0f} | {slow / fast:.1f} | "
                  f"{'yes' if fused else 'no'} | {compile_s:.1f} | {'yes' if first.same_bits(slow_res) else 'NO'} |",
                  flush=True)


if __name__ == "__main__":
    main()
