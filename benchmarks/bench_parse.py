"""CPU time of parsing and checking long listings (issue 20: 20,000 lines check in under a second).

Run:  PYTHONPATH=$PWD .venv/bin/python benchmarks/bench_parse.py [--lines 20000] [--rounds 3]
          [--against DIR]

Three listings of ``--lines`` statement lines each (after ``ps.1.4`` and a ``def``): arithmetic
with comments and modifiers (``mul``/``add ; comment``/``dp3_sat r2.rgb, r0_bx2, t0``-like operands),
co-issued pairs (``+mov r0.a, ...``), and a texture-heavy one (``texcrd``/``texld``). None is valid
(ps.1.4 fits 8 arithmetic slots a phase), so ``check`` goes through the error path too. Each row
gives the best ``time.process_time()`` of ``--rounds`` runs (CPU seconds, not wall time, as the
machine may be shared) for ``ps14.parse.parse``, ``ps14.validation.validate`` (parse + validate)
and the ``ps14 check`` command (with its diagnostics formatted, output discarded), and the number
of diagnostics. Each round runs in a fresh child process; ``--against DIR`` also measures the ``ps14`` package
found in ``DIR`` (e.g. ``git archive main ps14 | tar -x -C DIR``), alternating with this one round by
round, and prints its rows beside.
Prints a markdown table with the command at the top, for BENCHMARKS.md.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: Lines each listing repeats; every line is a statement of its own.
PATTERNS: dict[str, list[str]] = {
    "arithmetic": ["mul r0, r0, c0", "add r1, r0, c0 ; comment",
                   "dp3_sat r2.rgb, r0_bx2, -c1", "mad_x2 r3.a, 1-r1.b, c0.a, r2 // why"],
    "co-issue": ["add r0.rgb, r0, c0_bx2", "+mov r0.a, -c1.a", "mul_sat r1.rgb, r0, c1", "+add r1.a, r0.a, c0"],
    "texture": ["texcrd r0.rgb, t0", "texld r1, t1_dw.xyw", "texcrd r2.rg, t2_dw.xyw", "texld r3, t3.xyz"],
}


def listing(kind: str, lines: int) -> str:
    """``ps.1.4``, a ``def`` and ``lines`` lines of the ``kind`` pattern."""
    pat = PATTERNS[kind]
    body = "\n".join(pat[i % len(pat)] for i in range(lines))
    return "ps.1.4\ndef c0, 1.0, 0.5, 0.25f, -1\ndef c1, .5, 1e-2, 0, 1\n" + body + "\n"


def best(fn: Callable[[], object], rounds: int) -> float:
    out = []
    for _ in range(rounds):
        t = time.process_time()
        fn()
        out.append(time.process_time() - t)
    return min(out)


def measure(lines: int, rounds: int) -> list[dict[str, object]]:
    """Rows of CPU seconds for each listing kind, with the package importable as ``ps14``."""
    import ps14.parse
    import ps14.validation
    from ps14.cli import main as cli_main
    from ps14.diagnostics import ShaderError

    rows: list[dict[str, object]] = []
    for kind in PATTERNS:
        text = listing(kind, lines)

        def parse_only(text: str = text) -> None:
            with contextlib.suppress(ShaderError):
                ps14.parse.parse(text)

        path = Path(os.environ.get("TMPDIR", "/tmp")) / f"bench_parse_{os.getpid()}_{kind}.psh"
        path.write_text(text)

        def check(path: Path = path) -> None:
            with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
                cli_main(["check", str(path)])

        n_diags = len(ps14.validation.validate(text))
        rows.append({"kind": kind, "parse": best(parse_only, rounds),
                     "validate": best(lambda text=text: ps14.validation.validate(text), rounds),
                     "check": best(check, rounds), "diagnostics": n_diags})
        path.unlink()
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--lines", type=int, default=20_000)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--against", default="", help="a folder holding another ps14 package to measure too")
    ap.add_argument("--json", action="store_true", help=argparse.SUPPRESS)  # the child's output
    args = ap.parse_args()
    if args.json:
        print(json.dumps(measure(args.lines, args.rounds)))
        return
    ours: list[dict[str, object]] | None = None
    theirs: list[dict[str, object]] | None = None
    # One child process a round for each package, alternately, so that the load of a shared machine
    # falls on both alike; each figure is the best over the rounds.
    for _ in range(args.rounds):
        for pkg in [str(ROOT)] + ([str(Path(args.against).resolve())] if args.against else []):
            env = dict(os.environ, PYTHONPATH=pkg)
            out = subprocess.run([sys.executable, __file__, "--json", "--lines", str(args.lines), "--rounds", "1"],
                                 env=env, check=True, capture_output=True, text=True).stdout
            got = json.loads(out)
            old = ours if pkg == str(ROOT) else theirs
            if old is not None:
                for a, b in zip(got, old, strict=True):
                    for k in ("parse", "validate", "check"):
                        a[k] = min(a[k], b[k])  # type: ignore[type-var]
            if pkg == str(ROOT):
                ours = got
            else:
                theirs = got
    assert ours is not None
    print("`" + " ".join(["python", "benchmarks/bench_parse.py", *sys.argv[1:]]) + "`")
    print()
    print(f"{args.lines} lines, best of {args.rounds}, CPU seconds (process_time)")
    print()
    if theirs is None:
        print("| listing | parse | validate | check | diagnostics |")
        print("|---|---|---|---|---|")
        for r in ours:
            print(f"| {r['kind']} | {r['parse']:.3f} | {r['validate']:.3f} | {r['check']:.3f} | {r['diagnostics']} |")
        return
    print("| listing | parse before / after | validate before / after | check before / after | "
          "diagnostics before / after |")
    print("|---|---|---|---|---|")
    for a, b in zip(theirs, ours, strict=True):
        cells = [f"{a[k]:.3f} / {b[k]:.3f} ({a[k] / max(b[k], 1e-9):.1f}x)"  # type: ignore[operator]
                 for k in ("parse", "validate", "check")]
        print(f"| {a['kind']} | " + " | ".join(cells) + f" | {a['diagnostics']} / {b['diagnostics']} |")


if __name__ == "__main__":
    main()
