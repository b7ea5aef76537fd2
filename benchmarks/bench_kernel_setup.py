"""What getting the chapter's fused kernel costs a fresh process: a cold compile, a load from the
kernel cache, and (for comparison, in the same run) a cold compile of the same kernel as a numba
``parallel=True`` function with ``prange`` over the rows, the form the engine used before its row
bands (``ps14.engines.compiled.run_bands``).

Run:  .venv/bin/python benchmarks/bench_kernel_setup.py [--size 256] [--skip-parallel]

Each figure comes from a fresh interpreter with an empty or a filled temporary kernel cache
(``PS14_KERNEL_CACHE``), timed around the first ``ps14.run(..., engine="compiled")`` minus a warm
call (the frame itself). The parallel variant is the generated source with its decorator and
band loop rewritten (``parallel=True``, ``for y in numba.prange(rows)``), compiled by its first
call; its frame is checked against the numpy engine's bytes.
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

SETUP = r"""
import json, sys, time
from ps14.data import chapter_listing
from ps14.scenes import ChapterScene, chapter_textures, scene_inputs
import ps14
size = int(sys.argv[1])
scene = ChapterScene("sphere", size, size)
inputs, textures = dict(scene_inputs(scene)), chapter_textures(scene)
listing = chapter_listing()[0]
ps14.run(listing, inputs, textures=textures, profile="r200", engine="numpy")  # parse, scene: not counted
"""

ENGINE = SETUP + r"""
times = []
for _ in range(2):
    t = time.perf_counter()
    ps14.run(listing, inputs, textures=textures, profile="r200", engine="compiled")
    times.append(time.perf_counter() - t)
print(json.dumps({"setup": times[0] - times[1], "numba": "numba.core" in sys.modules}))
"""

PARALLEL = SETUP + r"""
import importlib.util, re
import numpy as np
from ps14 import machine
from ps14.engines import compiled
from ps14.engines.common import EngineOutput
job = machine.prepare(listing, inputs, None, textures, None, "r200")
src = compiled.fused_source(job)
src = src.replace("@numba.njit(fastmath=False,", "@numba.njit(parallel=True, fastmath=False,")
src = src.replace(", Y0, Y1):", "):").replace("for y in range(Y0, Y1):", "for y in numba.prange(O8.shape[0]):")
path = sys.argv[2] + "/parallel_kernel.py"
open(path, "w").write(src)
spec = importlib.util.spec_from_file_location("parallel_kernel", path)
mod = importlib.util.module_from_spec(spec); sys.modules["parallel_kernel"] = mod; spec.loader.exec_module(mod)
times, outs = [], []
for _ in range(2):
    out = EngineOutput.empty(job)
    args = compiled._fused_arrays(job, out, src)
    t = time.perf_counter(); mod.kernel(*args); times.append(time.perf_counter() - t)
    outs.append(out.rgba8)
ref = ps14.run(listing, inputs, textures=textures, profile="r200", engine="numpy").rgba8
same = bool(np.array_equal(outs[0].reshape(-1), np.asarray(ref).reshape(-1)))
print(json.dumps({"setup": times[0] - times[1], "same": same}))
"""


def child(code: str, size: int, cache: str) -> dict[str, object]:
    env = dict(os.environ, PYTHONPATH=str(ROOT), PS14_KERNEL_CACHE=cache)
    env.pop("PYTHONDONTWRITEBYTECODE", None)  # as a user's machine: ps14's own modules from .pyc
    done = subprocess.run([sys.executable, "-c", code, str(size), cache], env=env, cwd=ROOT, capture_output=True,
                          text=True, check=True)
    return dict(json.loads(done.stdout.splitlines()[-1]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--size", type=int, default=256)
    ap.add_argument("--skip-parallel", action="store_true", help="skip the parallel=True comparison")
    args = ap.parse_args()
    print(f"`{command_line()}` on {platform.machine()}, {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.1f} at the start")
    print()
    print("| step | seconds | note |")
    print("|---|---:|---|")
    with tempfile.TemporaryDirectory() as cache:
        cold = child(ENGINE, args.size, cache)
        print(f"| cold compile (row bands, object file kept) | {cold['setup']:.1f} | |")
        for k in range(2):
            warm = child(ENGINE, args.size, cache)
            print(f"| load from the kernel cache, run {k + 1} | {warm['setup']:.2f} | numba imported: "
                  f"{'yes' if warm['numba'] else 'no'} |")
    if not args.skip_parallel:
        with tempfile.TemporaryDirectory() as cache:
            par = child(PARALLEL, args.size, cache)
            print(f"| cold compile as numba parallel=True / prange | {par['setup']:.1f} | same bytes: {par['same']}; "
                  f"{par['setup'] / cold['setup']:.1f}x the row-band compile |")


if __name__ == "__main__":
    main()
