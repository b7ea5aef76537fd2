"""Run every benchmark script and write their tables into BENCHMARKS.md.

Run:  make bench     (or  .venv/bin/python benchmarks/run_all.py [--only engines,sampling])

Each script prints markdown that starts with the command that produced it; this collects them under
one heading each, with the date and the machine, so that every ratio in a table was measured side
by side in one run. Benchmarks never run in CI (they are timings, not tests).
"""

from __future__ import annotations

import argparse
import datetime
import os
import platform
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MARKER = "<!-- measured tables below are written by benchmarks/run_all.py -->"
SCRIPTS = {
    "engines": ("Engines: listings at 1024x1024, vectorised against reference", ["bench_engines.py"]),
    "sampling": ("Sampling cost per Mpixel, per model and filter", ["bench_sampling.py"]),
    "cubemaps": ("Diffuse cube-map builds: lights, face sizes, brute force against SH", ["bench_cubemaps.py"]),
    "compiled": ("Compiled engine against the numpy engine", ["bench_compiled.py"]),
    "memory": ("Peak memory of ps14 run against the frame size", ["bench_memory.py"]),
    "peers": ("Peers: Mesa llvmpipe and softpipe through GL_ATI_fragment_shader", ["bench_peers.py"]),
    "auto": ("Cost model of --engine auto", ["bench_auto.py", "--cold"]),
    "parsing": ("Parsing and checking 20,000-line listings (CPU seconds)", ["bench_parse.py"]),
}


def _sections(text: str) -> dict[str, str]:
    """The measured sections of an earlier run by title (each from its ``## `` heading on)."""
    out: dict[str, str] = {}
    for part in text.split("\n## ")[1:]:
        title = part.split("\n", 1)[0].strip()
        out[title] = "## " + part.rstrip() + "\n"
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--only", default="", help="comma-separated subset of: " + ", ".join(SCRIPTS))
    ap.add_argument("--out", default=str(ROOT / "BENCHMARKS.md"))
    args = ap.parse_args()
    chosen = [s for s in args.only.split(",") if s] or list(SCRIPTS)
    unknown = [s for s in chosen if s not in SCRIPTS]
    if unknown:
        ap.error(f"unknown section(s) {', '.join(unknown)}; choose from {', '.join(SCRIPTS)}")
    out = Path(args.out)
    # With --only, the other sections keep what an earlier run measured (they are not re-run).
    kept = _sections(out.read_text().split(MARKER, 1)[1]) if out.exists() and MARKER in out.read_text() else {}
    sections = []
    for key in SCRIPTS:
        title, argv = SCRIPTS[key]
        if key not in chosen:
            if title in kept:
                sections.append(kept[title])
            continue
        script = ROOT / "benchmarks" / argv[0]
        if not script.exists():
            sections.append(f"## {title}\n\n(not run: {argv[0]} is missing)\n")
            continue
        print(f"running {argv[0]} ...", file=sys.stderr)
        proc = subprocess.run([sys.executable, str(script), *argv[1:]], capture_output=True, text=True, cwd=ROOT)
        if proc.returncode == 0:
            body = proc.stdout.strip()
        else:
            body = f"failed (exit {proc.returncode}):\n\n```\n{proc.stderr[-2000:]}\n```"
        sections.append(f"## {title}\n\n{body}\n")
    stamp = datetime.date.today().isoformat()
    head = (f"Measured by `make bench` (`benchmarks/run_all.py`) on {stamp}, {platform.machine()}, "
            f"{os.cpu_count()} cores, Python {platform.python_version()}. Each table was measured in one run, "
            "side by side; timings on this shared 2-core machine vary by up to 2x between runs, ratios much less.\n")
    # The hand-written summary above the marker stays; the measured tables below it are replaced.
    summary = out.read_text().split(MARKER)[0] if out.exists() else "# Benchmarks\n\n"
    out.write_text(summary + MARKER + "\n\n" + head + "\n" + "\n".join(sections))
    print(f"wrote {args.out}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
