"""Probe for issue 8: would 32-bit lanes speed up the fused kernel's bilinear sums?

Run:  .venv/bin/python benchmarks/bench_lanes.py [--pixels 4096] [--repeat 200]

The r200 fused kernel filters an RGBA8 bilinear tap as ``S = sum(w_k * ((g_k >> 8c) & 255))``,
``N = 2 S + 4080``, ``q = (N * 33686019) >> 38`` (floor((S + 2040) / 4080) by magic multiply), in
int64: numba widens integer arithmetic to 64 bits, so a 512-bit vector holds 8 pixels. This script
times that loop against the same sums written with numba intrinsics that keep i32 (16 pixels a
vector) and divide in float32, exact for ``S + 2040 < 2^24`` (the argument of the numpy sampler's
float32 division route). Both run in the CPU caches (``--pixels`` per call) with the kernel's 512-bit
hint; it checks they agree and prints the times side by side. It is a probe, not an engine: the
kernel's loops also carry float64 values (by the model's definition of t# and cube coordinates),
and LLVM sizes a loop's vectors by its widest type.
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path
from typing import Any

import numba
import numpy as np
from numba import types
from numba.extending import intrinsic

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from ps14.engines.kernel_hints import prefer_512  # noqa: E402


def _i32_op(name: str) -> Any:
    @intrinsic
    def op(typingctx: Any, a: Any, b: Any) -> Any:
        if a != types.int32 or b != types.int32:
            return None

        def codegen(context: Any, builder: Any, sig: Any, args: Any) -> Any:
            return getattr(builder, name)(args[0], args[1])

        return types.int32(types.int32, types.int32), codegen

    return op


add32, mul32, and32, lshr32 = (_i32_op(n) for n in ("add", "mul", "and_", "lshr"))


@numba.njit(error_model="numpy")
def sums_int64(g: Any, w: Any, out: Any) -> None:  # pragma: no cover - compiled
    prefer_512()
    for i in range(out.shape[1]):
        g0, g1, g2, g3 = np.int64(g[0, i]), np.int64(g[1, i]), np.int64(g[2, i]), np.int64(g[3, i])
        w0, w1, w2, w3 = np.int64(w[0, i]), np.int64(w[1, i]), np.int64(w[2, i]), np.int64(w[3, i])
        for c in range(4):
            k = 8 * c
            s = w0 * ((g0 >> k) & 255) + w1 * ((g1 >> k) & 255) + w2 * ((g2 >> k) & 255) + w3 * ((g3 >> k) & 255)
            out[c, i] = np.int32(((2 * s + 4080) * 33686019) >> 38)


@numba.njit(error_model="numpy")
def sums_int32(g: Any, w: Any, out: Any) -> None:  # pragma: no cover - compiled
    prefer_512()
    m = np.int32(255)
    for i in range(out.shape[1]):
        g0, g1, g2, g3 = g[0, i], g[1, i], g[2, i], g[3, i]
        w0, w1, w2, w3 = w[0, i], w[1, i], w[2, i], w[3, i]
        for c in range(4):
            k = np.int32(8 * c)
            s = add32(add32(mul32(w0, and32(lshr32(g0, k), m)), mul32(w1, and32(lshr32(g1, k), m))),
                      add32(mul32(w2, and32(lshr32(g2, k), m)), mul32(w3, and32(lshr32(g3, k), m))))
            out[c, i] = np.int32(np.float32(add32(s, np.int32(2040))) / np.float32(4080.0))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pixels", type=int, default=4096, help="pixels per call (default 4096: in cache)")
    ap.add_argument("--repeat", type=int, default=200, help="timed calls, best taken (default 200)")
    args = ap.parse_args()
    rng = np.random.default_rng(0)
    n = args.pixels
    taps = rng.integers(0, 2 ** 32, (4, n), dtype=np.uint64).astype(np.uint32)
    f0, f1 = rng.integers(0, 256, n), rng.integers(0, 256, n)
    weights = np.stack([(256 - f0) * (256 - f1), f0 * (256 - f1), (256 - f0) * f1, f0 * f1]).astype(np.int32)
    out64, out32 = np.zeros((4, n), np.int32), np.zeros((4, n), np.int32)
    runs = {"int64 (as the fused kernel)": (sums_int64, (taps, weights, out64)),
            "int32 intrinsics, float32 division": (sums_int32, (taps.view(np.int32), weights, out32))}
    times = {}
    for name, (fn, fargs) in runs.items():
        fn(*fargs)
        best = float("inf")
        for _ in range(args.repeat):
            t = time.perf_counter()
            fn(*fargs)
            best = min(best, time.perf_counter() - t)
        asm = next(iter(fn.inspect_asm().values()))
        times[name] = (best, len(re.findall(r"\bv\w+\s[^\n]*zmm", asm)))
    same = np.array_equal(out64, out32)
    print(f"`{' '.join([Path(sys.executable).name, *sys.argv])}`: {n} pixels a call, best of {args.repeat}, "
          f"numba {numba.__version__}\n")
    print("| bilinear sums | us per call | ns per pixel | zmm instructions | speed-up |")
    print("|---|---:|---:|---:|---:|")
    base = times["int64 (as the fused kernel)"][0]
    for name, (t, zmm) in times.items():
        print(f"| {name} | {t * 1e6:.2f} | {t * 1e9 / n:.2f} | {zmm} | {base / t:.2f}x |")
    print(f"\nSame results: {'yes' if same else 'NO'}.")
    return 0 if same else 1


if __name__ == "__main__":
    sys.exit(main())
