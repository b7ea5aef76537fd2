"""Peak memory of ``ps14 run`` against the frame size; prints a markdown table (command first).

Run:  PYTHONPATH=. .venv/bin/python benchmarks/bench_memory.py [--sizes 1024,2048,4096,8192]
      [--engine numpy] [--program programs/diffuse_cube_mapping.psh] [--inputs]

``--inputs``: ``ps14 run PROGRAM --inputs FILE`` instead of the scene, FILE an ``.npz`` of the
scene's eight registers at that size (float32, stored uncompressed; written band by band here, so
the script itself never holds a frame).

Each size runs in a fresh child process under an address-space limit (``--limit-gb``, default 8,
so that a regression is a clean failure instead of an out-of-memory kill on a shared machine); the
child reports its own peak resident memory (``VmHWM`` of /proc/self/status) after the command. The
numpy engine's forked workers (``ps14.engines.forking``) write into memory shared with the parent,
which the parent's figure already counts; their private memory is a tile each.
"""

from __future__ import annotations

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = """
import resource, sys
from ps14.cli import main
code = main(sys.argv[1:])
for line in open('/proc/self/status'):
    if line.startswith('VmHWM'):
        print('VMHWM', int(line.split()[1]))
print('WORKER', resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)
sys.exit(code)
"""


def write_scene_npz(path: Path, size: int) -> None:
    """The scene's input registers at ``size`` x ``size`` as an NPZ of float32 arrays, band by band."""
    import zipfile

    import numpy as np

    from ps14.render import bands
    from ps14.scenes import ChapterScene, scene_inputs
    from ps14.scenes.inputs_file import INPUT_NAMES

    scene = ChapterScene("sphere", size, size)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_STORED, allowZip64=True) as z:
        for reg in INPUT_NAMES:
            with z.open(f"{reg}.npy", "w", force_zip64=True) as fh:
                np.lib.format.write_array_header_1_0(fh, {"descr": "<f4", "fortran_order": False,
                                                          "shape": (size, size, 4)})
                for y0, y1 in bands(size, size):
                    fh.write(np.ascontiguousarray(scene_inputs(scene, (y0, y1))[reg], dtype="<f4").tobytes())


def measure(program: str, size: int, engine: str, limit_gb: float,
            extra: list[str], inputs: Path | None = None) -> tuple[float, float, float, str]:
    """(peak MiB, largest forked worker's peak MiB, seconds, note) of one ``ps14 run`` at ``size`` x
    ``size`` (of the inputs file ``inputs`` when given)."""
    limit = int(limit_gb * (1 << 30))

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    with tempfile.TemporaryDirectory() as tmp:
        frame = ["--inputs", str(inputs)] if inputs is not None else ["--size", f"{size}x{size}"]
        argv = ["run", program, *frame, "--engine", engine, "-o", str(Path(tmp) / "o.png"), *extra]
        t = time.perf_counter()
        done = subprocess.run([sys.executable, "-c", CHILD, *argv], capture_output=True, text=True, cwd=ROOT,
                              preexec_fn=cap, env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
        seconds = time.perf_counter() - t
    peak = next((int(ln.split()[1]) for ln in done.stdout.splitlines() if ln.startswith("VMHWM")), 0)
    worker = next((int(ln.split()[1]) for ln in done.stdout.splitlines() if ln.startswith("WORKER")), 0)
    note = "" if done.returncode == 0 else f"exit {done.returncode}: {done.stderr.strip().splitlines()[-1:]}"
    return peak / 1024, worker / 1024, seconds, note


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", default="1024,2048,4096,8192")
    ap.add_argument("--engine", default="numpy", choices=("numpy", "compiled", "auto"))
    ap.add_argument("--program", default="programs/diffuse_cube_mapping.psh")
    ap.add_argument("--float", action="store_true", help="also write --float out.exr")
    ap.add_argument("--inputs", action="store_true", help="run on an .npz of the scene's registers (--inputs)")
    ap.add_argument("--limit-gb", type=float, default=8.0)
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",") if s]
    extra = ["--float", "FLOAT"] if args.float else []
    print(f"`PYTHONPATH=. python benchmarks/bench_memory.py --sizes {args.sizes} --engine {args.engine}"
          f"{' --float' if args.float else ''}{' --inputs' if args.inputs else ''}` ({args.program}; peak resident "
          f"memory of the process)\n")
    print("| frame | pixels | peak memory | largest worker (shares the parent's pages) | time (s) | note |")
    print("|---|---|---|---|---|---|")
    for n in sizes:
        with tempfile.TemporaryDirectory() as tmp:
            ex = [str(Path(tmp) / "f.exr") if a == "FLOAT" else a for a in extra]
            source = None
            if args.inputs:
                source = Path(tmp) / "in.npz"
                write_scene_npz(source, n)
            peak, worker, seconds, note = measure(args.program, n, args.engine, args.limit_gb, ex, source)
        print(f"| {n}x{n} | {n * n / 1e6:.1f} M | {peak:.0f} MiB | {worker:.0f} MiB | {seconds:.0f} | {note} |",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
