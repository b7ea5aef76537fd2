"""Compiled engine speed: the chapter listing at 1024x1024 with bilinear filtering, numpy vs compiled.

The compiled engine runs the chapter as one fused kernel per frame in the r200, float32 and ideal
models (column "fused"); swiftshader runs segment kernels with numpy sampling in between.

Run:  .venv/bin/python benchmarks/bench_compiled.py [--size 1024] [--repeat 3] [--only models]

A second table ("models and sampler states") times the chapter in the setting of the peer benchmark
(bench_peers: ``ps14.Affine`` inputs, only r0 kept, 256x256 2-D maps and 32x32 cubes, all bilinear)
for the rows of issue 17's target: r200 bilinear, swiftshader bilinear, r200 and float32 trilinear
(box mip chains, linear mip filter), each against the r200 bilinear row of the compiled engine.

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


def model_rows(size: int, repeat: int) -> None:
    """The "models and sampler states" table (see the module docstring)."""
    import bench_peers as bp

    from ps14 import machine
    from ps14.engines import compiled

    planes = bp.ps14_affine_inputs(size)
    arrays = bp.texture_arrays()
    bilinear = bp.ps14_textures(arrays)
    trilinear = {s: t.with_sampler(mip_filter="linear") for s, t in
                 {s: (ps14.texture_cube(a, filter="linear", mips=True) if bp.STAGE_KINDS[s] == "cube" else
                      ps14.texture_2d(a, filter="linear", address="wrap", mips=True))
                  for s, a in arrays.items()}.items()}
    rows = [("r200 bilinear", "r200", bilinear), ("swiftshader bilinear", "swiftshader", bilinear),
            ("r200 trilinear (box mips, linear mip filter)", "r200", trilinear),
            ("float32 trilinear (box mips, linear mip filter)", "float32", trilinear)]
    text = bp.LISTING_PATH.read_text()
    print(f"\nModels and sampler states: the chapter at {size}x{size}, Affine inputs, r0 only (skip_dead), "
          f"best of {repeat}\n")
    print("| row | numpy ms/frame | compiled ms/frame | compiled / r200 bilinear | fused | same bits |")
    print("|---|---:|---:|---:|---|---|")
    base = None
    for name, profile, tex in rows:
        def run(engine: str) -> ps14.Result:
            return ps14.run(text, planes, textures=tex, profile=profile, engine=engine,  # noqa: B023
                            skip_dead=True)  # type: ignore[arg-type]

        slow_res = run("numpy")
        slow = timed(lambda: run("numpy"), repeat)
        first = run("compiled")
        fast = timed(lambda: run("compiled"), repeat)
        base = fast if base is None else base
        job = machine.prepare(text, planes, None, tex, None, profile)
        fused = compiled.fusable(job)
        print(f"| {name} | {slow * 1e3:.0f} | {fast * 1e3:.0f} | {fast / base:.1f}x | {'yes' if fused else 'no'} | "
              f"{'yes' if first.same_bits(slow_res, registers=('r0',)) else 'NO'} |", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--only", choices=("engines", "models"), default=None, help="one of the two tables")
    args = ap.parse_args()
    import numba

    print(f"`{command_line()}` on {platform.machine()}, {os.cpu_count()} cores, "
          f"numpy {np.__version__}, numba {numba.__version__} ({numba.get_num_threads()} threads); the numpy engine "
          "on one process here (it forks only while numba has started no threads: bench_peers and bench_engines "
          "time it first, on two)\n")
    if args.only == "models":
        model_rows(args.size, args.repeat)
        return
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
    if args.only != "engines":
        model_rows(args.size, args.repeat)


if __name__ == "__main__":
    main()
