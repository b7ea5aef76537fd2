"""Peak memory of ``ps14 run`` against the frame size; prints a markdown table (command first).

Run:  PYTHONPATH=. .venv/bin/python benchmarks/bench_memory.py [--sizes 1024,2048,4096,8192]
      [--engine numpy] [--program programs/diffuse_cube_mapping.psh]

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


def measure(program: str, size: int, engine: str, limit_gb: float,
            extra: list[str]) -> tuple[float, float, float, str]:
    """(peak MiB, largest forked worker's peak MiB, seconds, note) of one ``ps14 run`` at ``size`` x
    ``size``."""
    limit = int(limit_gb * (1 << 30))

    def cap() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    with tempfile.TemporaryDirectory() as tmp:
        argv = ["run", program, "--size", f"{size}x{size}", "--engine", engine, "-o", str(Path(tmp) / "o.png"), *extra]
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
    ap.add_argument("--limit-gb", type=float, default=8.0)
    args = ap.parse_args()
    sizes = [int(s) for s in args.sizes.split(",") if s]
    extra = ["--float", "FLOAT"] if args.float else []
    print(f"`PYTHONPATH=. python benchmarks/bench_memory.py --sizes {args.sizes} --engine {args.engine}"
          f"{' --float' if args.float else ''}` ({args.program}; peak resident memory of the process)\n")
    print("| frame | pixels | peak memory | largest worker (shares the parent's pages) | time (s) | note |")
    print("|---|---|---|---|---|---|")
    for n in sizes:
        with tempfile.TemporaryDirectory() as tmp:
            ex = [str(Path(tmp) / "f.exr") if a == "FLOAT" else a for a in extra]
            peak, worker, seconds, note = measure(args.program, n, args.engine, args.limit_gb, ex)
        print(f"| {n}x{n} | {n * n / 1e6:.1f} M | {peak:.0f} MiB | {worker:.0f} MiB | {seconds:.0f} | {note} |",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
