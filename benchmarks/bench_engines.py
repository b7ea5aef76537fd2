"""Engine speed: listings at 1024x1024 in each number model, vectorised against reference.

Run:  .venv/bin/python benchmarks/bench_engines.py [--size 1024] [--repeat 3]

Prints a markdown table (ms per frame, Mpixel/s, the reference engine's rate measured on a small
patch, their ratio, and peak memory of one frame measured in a child process) with the command line
at the top, for BENCHMARKS.md. All numbers in one table come from one run on one machine.
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from cmdline import command_line  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import ps14  # noqa: E402
from ps14.textures.texture import texture_2d, texture_cube  # noqa: E402

CHAPTER = (ROOT / "programs" / "diffuse_cube_mapping.psh").read_text()


def phase1_only(text: str) -> str:
    """The chapter's phase 1 (one point 2D read, four texcrd, eight arithmetic) and a minimal phase 2."""
    head = text.split("\nphase\n")[0]
    return head + "\nphase\nmov r0.rgb, r2\n+mov r0.a, c0.a\n"


ARITH = """ps.1.4
def c0, 0.5, 0.25, 1, 1
texcrd r1.rgb, t0
texcrd r2.rgb, t1
mul r3.rgb, r1, r2
+mov r3.a, c0.b
mad r4.rgb, r1_bx2, r2, r3
dp3 r5, r4, r1
lrp r3.rgb, r5, r4, r1
phase
mad r0.rgb, r3, v0, r1
+mov r0.a, c0.a
"""


def scene_inputs(size: int) -> dict[str, np.ndarray]:
    """Smooth synthetic inputs: uv in t0, an orthonormal frame in t1-t3, an eye vector in t4."""
    y, x = np.mgrid[0:size, 0:size] / size
    uv = np.stack([x, y, np.zeros_like(x), np.ones_like(x)], -1)
    ang = 2 * np.pi * x
    t1 = np.stack([np.cos(ang), np.zeros_like(x), -np.sin(ang), np.zeros_like(x)], -1)
    t2 = np.stack([np.zeros_like(x), np.ones_like(x), np.zeros_like(x), np.zeros_like(x)], -1)
    t3 = np.stack([np.sin(ang), np.zeros_like(x), np.cos(ang), np.zeros_like(x)], -1)
    e = np.stack([x - 0.5, y - 0.5, -np.ones_like(x), np.zeros_like(x)], -1)
    e[..., :3] /= np.linalg.norm(e[..., :3], axis=-1, keepdims=True)
    return {"t0": uv, "t1": t1, "t2": t2, "t3": t3, "t4": e, "v0": uv}


def textures(linear: bool) -> dict[int, object]:
    rng = np.random.default_rng(1)
    f = "linear" if linear else "point"
    normal = texture_2d(rng.integers(0, 256, (256, 256, 4), dtype=np.uint8), filter="point")
    base = texture_2d(rng.integers(0, 256, (256, 256, 4), dtype=np.uint8), filter=f)
    cube = rng.integers(0, 256, (6, 32, 32, 4), dtype=np.uint8)
    return {0: normal, 2: texture_cube(cube, filter=f), 3: base, 4: texture_cube(cube[::-1].copy(), filter=f)}


def timed(fn, repeat: int) -> float:  # type: ignore[no-untyped-def]
    best = float("inf")
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def peak_mb(listing: str, profile: str, size: int) -> float:
    """Peak resident memory of a child process that renders one frame (MB).

    Linux's ``VmHWM`` (/proc/self/status): the peak of the child's own address space. Not
    ``getrusage``'s ``ru_maxrss``, which Linux carries across ``exec`` from the forked (or vforked)
    copy of this parent, so it reports this process's size whenever that is larger."""
    code = (f"import sys; sys.path.insert(0, {str(ROOT)!r}); sys.path.insert(0, {str(ROOT / 'benchmarks')!r});"
            "import bench_engines as b, ps14, resource;"
            f"ps14.run({listing!r}, b.scene_inputs({size}), textures=b.textures(True), profile={profile!r},"
            " engine='numpy');"
            "hwm = [l.split()[1] for l in open('/proc/self/status') if l.startswith('VmHWM:')];"
            "print(hwm[0] if hwm else resource.getrusage(resource.RUSAGE_SELF).ru_maxrss)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return int(out.stdout.strip()) / 1024


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--size", type=int, default=1024)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--ref-pixels", type=int, default=64, help="side of the patch the reference engine runs")
    args = ap.parse_args()
    size, n = args.size, args.size * args.size
    from ps14.engines import forking, vector

    procs = forking.workers_for(len(vector._spans((size, size), vector.TILE)))
    print(f"`{command_line()}` on {platform.machine()}, {os.cpu_count()} cores, "
          f"numpy {np.__version__}, numpy engine on up to {procs} process(es) a frame\n")
    print("| listing | profile | numpy ms/frame | numpy Mpixel/s | reference Mpixel/s | numpy / reference | "
          "compiled ms/frame | peak MB |")
    print("|---|---|---:|---:|---:|---:|---:|---:|")
    listings = {"chapter (bilinear)": (CHAPTER, True), "chapter phase 1": (phase1_only(CHAPTER), False),
                "arithmetic only": (ARITH, False)}
    inputs = scene_inputs(size)
    small = scene_inputs(args.ref_pixels)
    # Every numpy row first: the engine forks worker processes per frame only while this process
    # runs no threads of its own (ps14.engines.forking), and the compiled engine starts numba's.
    cases = [(name, text, textures(linear), profile) for name, (text, linear) in listings.items()
             for profile in ps14.MODELS]
    numpy_t = [timed(lambda: ps14.run(text, inputs, textures=tex, profile=profile,  # noqa: B023
                                      engine="numpy"), args.repeat) for _, text, tex, profile in cases]
    for (name, text, tex, profile), t in zip(cases, numpy_t, strict=True):
        ps14.run(text, inputs, textures=tex, profile=profile, engine="compiled")  # compile (or load) first
        tc = timed(lambda: ps14.run(text, inputs, textures=tex, profile=profile,  # noqa: B023
                                    engine="compiled"), args.repeat)
        ref = timed(lambda: ps14.run(text, small, textures=tex, profile=profile,  # noqa: B023
                                     engine="reference"), 1)
        ref_rate = args.ref_pixels ** 2 / ref / 1e6
        mem = peak_mb(text, profile, size) if name == "chapter (bilinear)" else float("nan")
        print(f"| {name} | {profile} | {t * 1e3:.0f} | {n / t / 1e6:.1f} | {ref_rate:.4f} | "
              f"{(n / t / 1e6) / ref_rate:.0f} | {tc * 1e3:.0f} | {mem:.0f} |")


if __name__ == "__main__":
    main()
