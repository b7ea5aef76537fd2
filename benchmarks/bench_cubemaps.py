"""Benchmark the diffuse cube-map builders; prints markdown tables (the command line comes first).

Tables
------
1. Brennan's per-light builder against the number of lights (face size fixed), both accumulation
   models, with the cost per light-texel (spec/cubemaps.md section 9: 6 N^2 dot products per light).
2. The same against the face size (number of lights fixed).
3. Probe methods (brute force, sh9, sh25) against the input face size, with the brute-force tap
   count (36 Nin^2 Nout^2, section 0) and each SH method's error against brute force as a fraction
   of the peak; plus SH straight from the lat-long probe.
4. Probe methods against the output face size.

Usage::

    .venv/bin/python benchmarks/bench_cubemaps.py                 # full run (about a minute)
    .venv/bin/python benchmarks/bench_cubemaps.py --quick         # smaller grid
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path

import numpy as np
from cmdline import command_line  # noqa: E402

from ps14.cubemaps import (
    DirectionalLight,
    diffuse_from_lights,
    diffuse_from_probe_brute,
    diffuse_from_probe_sh,
    downsample_cube,
)
from ps14.textures.cubegeom import texel_directions


def _ints(text: str) -> list[int]:
    return [int(t) for t in text.split(",") if t.strip()]


def best_time(fn: Callable[[], object], repeat: int) -> float:
    """Best wall time of ``repeat`` calls, in seconds (one untimed warm-up call first)."""
    fn()
    best = math.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def fmt_ms(seconds: float) -> str:
    ms = seconds * 1e3
    return f"{ms:.3f}" if ms < 1 else f"{ms:.1f}" if ms < 1000 else f"{ms:.0f}"


def random_lights(k: int, seed: int = 0) -> list[DirectionalLight]:
    rng = np.random.default_rng(seed)
    return [DirectionalLight(tuple(rng.normal(size=3)), tuple(rng.uniform(0.0, 1.0 / max(k, 1), 3)))
            for _ in range(k)]


def latlong_to_cube(img: np.ndarray, m: int) -> np.ndarray:
    """Bilinear lat-long -> (6, m, m, 3) faces (ps14.cubemaps.sh lat-long convention)."""
    h, w = img.shape[:2]
    d = texel_directions(m)
    phi = np.arctan2(d[..., 0], d[..., 2])
    lat = np.arcsin(np.clip(d[..., 1], -1, 1))
    px = (phi + math.pi) / (2 * math.pi) * w - 0.5
    py = (math.pi / 2 - lat) / math.pi * h - 0.5
    x0, y0 = np.floor(px).astype(int), np.floor(py).astype(int)
    fx, fy = (px - x0)[..., None], (py - y0)[..., None]

    def at(y: np.ndarray, x: np.ndarray) -> np.ndarray:
        return img[np.clip(y, 0, h - 1), x % w]

    top = (1 - fx) * at(y0, x0) + fx * at(y0, x0 + 1)
    bottom = (1 - fx) * at(y0 + 1, x0) + fx * at(y0 + 1, x0 + 1)
    return (1 - fy) * top + fy * bottom


def load_probe(path: str | None) -> tuple[np.ndarray, str]:
    """A lat-long probe (H, 2H, 3) float64: the given EXR/HDR, a shared probe, or a synthetic sky."""
    candidates = [Path(path)] if path else []
    shared = os.environ.get("PS14_SHARED") or str(Path(__file__).resolve().parents[2] / "shared")
    candidates += sorted((Path(shared) / "data" / "probes").glob("*.exr"))
    for p in candidates:
        try:
            import OpenImageIO as oiio

            buf = oiio.ImageBuf(str(p))
            img = np.asarray(buf.get_pixels(oiio.FLOAT), dtype=np.float64)[..., :3]
            if img.size:
                return np.maximum(img, 0.0), p.name  # DWAB leaves tiny negatives
        except Exception:  # noqa: BLE001 - fall through to the next candidate / synthetic probe
            continue
    rng = np.random.default_rng(0)
    img = rng.uniform(0.0, 1.0, (512, 1024, 3))
    img[100:104, 700:704] = 3000.0  # a small sun
    return img, "synthetic 1024x512"


def table(headers: list[str], rows: list[list[str]]) -> str:
    out = ["| " + " | ".join(headers) + " |", "|" + "|".join("---:" for _ in headers) + "|"]
    out += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0] if __doc__ else None)
    ap.add_argument("--lights", type=_ints, default=[1, 10, 100, 1000, 10000], help="light counts (table 1)")
    ap.add_argument("--light-size", type=int, default=32, help="face size for table 1")
    ap.add_argument("--sizes", type=_ints, default=[8, 16, 32, 64, 128, 256], help="face sizes (tables 2-4)")
    ap.add_argument("--size-lights", type=int, default=100, help="number of lights for table 2")
    ap.add_argument("--out-size", type=int, default=32, help="output face size for table 3")
    ap.add_argument("--in-size", type=int, default=64, help="input face size for table 4")
    ap.add_argument("--max-taps", type=float, default=3e9, help="skip brute force above this many taps")
    ap.add_argument("--probe", default=None, help="lat-long probe (default: first shared probe)")
    ap.add_argument("--repeat", type=int, default=3, help="timed calls per cell (best is reported)")
    ap.add_argument("--quick", action="store_true", help="small grid for a smoke run")
    args = ap.parse_args(argv)
    if args.quick:
        args.lights = [1, 100, 1000]
        args.sizes = [8, 16, 32]
        args.repeat = 1

    given = sys.argv[1:] if argv is None else argv
    cmd = command_line([sys.argv[0], *given])
    print(f"Command: `python {cmd}`\n")
    print(f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
          f"Python {platform.python_version()}, numpy {np.__version__}; times are the best of "
          f"{args.repeat} (ms)\n")

    # 1. lights sweep
    rows = []
    n = args.light_size
    for k in args.lights:
        lights = random_lights(k)
        tf = best_time(partial(diffuse_from_lights, lights, size=n), args.repeat)
        th = best_time(partial(diffuse_from_lights, lights, size=n, accumulate="hardware"), args.repeat)
        per = tf / (6 * n * n * k) * 1e9
        rows.append([str(k), f"{n}", fmt_ms(tf), fmt_ms(th), f"{per:.2f}"])
    print(f"### 1. Brennan's builder: time against the number of lights ({n}x{n} faces)\n")
    print(table(["lights", "face", "float (ms)", "hardware 8-bit (ms)", "float ns per light-texel"], rows))
    print()

    # 2. size sweep
    rows = []
    lights = random_lights(args.size_lights)
    for n in args.sizes:
        tf = best_time(partial(diffuse_from_lights, lights, size=n), args.repeat)
        th = best_time(partial(diffuse_from_lights, lights, size=n, accumulate="hardware"), args.repeat)
        rows.append([f"{n}", str(args.size_lights), fmt_ms(tf), fmt_ms(th)])
    print(f"### 2. Brennan's builder: time against the face size ({args.size_lights} lights)\n")
    print(table(["face", "lights", "float (ms)", "hardware 8-bit (ms)"], rows))
    print()

    # 3. probe methods against the input size
    img, name = load_probe(args.probe)
    t0 = time.perf_counter()
    big = latlong_to_cube(img, max(args.sizes + [args.in_size]) * 2)
    convert = time.perf_counter() - t0
    cubes = {m: downsample_cube(big, m) for m in sorted(set(args.sizes + [args.in_size]))}

    def probe_row(faces: np.ndarray, label: str, n_out: int) -> list[str]:
        k_in = int(np.prod(faces.shape[:-1]))  # input samples: 6 M^2 texels or H W pixels
        taps = k_in * 6 * n_out * n_out
        ts9 = best_time(lambda: diffuse_from_probe_sh(faces, n_out, order=3), args.repeat)
        ts25 = best_time(lambda: diffuse_from_probe_sh(faces, n_out, order=5), args.repeat)
        if taps <= args.max_taps:
            tb = best_time(lambda: diffuse_from_probe_brute(faces, n_out), 1 if taps > 2e8 else args.repeat)
            ref = diffuse_from_probe_brute(faces, n_out).astype(np.float64)
            peak = ref.max()
            e9 = np.abs(diffuse_from_probe_sh(faces, n_out, order=3) - ref).max() / peak
            e25 = np.abs(diffuse_from_probe_sh(faces, n_out, order=5) - ref).max() / peak
            brute, err9, err25 = fmt_ms(tb), f"{e9:.2%}", f"{e25:.2%}"
        else:
            brute, err9, err25 = "skipped", "-", "-"
        return [label, f"{n_out}", f"{taps / 1e6:.1f} M", brute, fmt_ms(ts9), fmt_ms(ts25), err9, err25]

    headers = ["input", "output face", "brute taps", "brute (ms)", "sh9 (ms)", "sh25 (ms)",
               "sh9 max err / peak", "sh25 max err / peak"]
    rows = [probe_row(cubes[m], f"cube {m}x{m}", args.out_size) for m in args.sizes]
    rows.append(probe_row(img, f"lat-long {img.shape[1]}x{img.shape[0]}", args.out_size))
    print(f"### 3. Probe methods against the input size ({name}; output {args.out_size}x{args.out_size}; "
          f"lat-long -> cube conversion {convert * 1e3:.0f} ms, not timed below)\n")
    print(table(headers, rows))
    print()

    # 4. probe methods against the output size
    rows = [probe_row(cubes[args.in_size], f"cube {args.in_size}x{args.in_size}", n) for n in args.sizes]
    m = args.in_size
    print(f"### 4. Probe methods against the output face size ({name}, input {m}x{m})\n")
    print(table(headers, rows))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
