"""``ps14 extract``: pull ps.x.x listings out of C, C++, C# and similar source into ``.psh`` files.

Each listing is written as ``<stem>_<n>.psh`` in ``-o DIR`` with a leading comment naming the source
file and line. The files are written all or nothing: each goes to a temporary file in the target
folder, and they are renamed into place only when every one was written (:class:`ps14.outputs.OutputSet`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ps14.cli import example_help

EXAMPLES = """  ps14 extract engine/water.cpp engine/shaders.h -o extracted/
  ps14 extract tools/Effects.cs                # writes Effects_1.psh, ... in the current folder
  ps14 check extracted/*.psh
exit status: 0 listings written, all valid; 1 written, but some do not validate (each named);
2 no listing found in any input, an unreadable input or an unwritable folder (nothing written)
"""


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = example_help(sub, "extract", None,
                     EXAMPLES, description="Find ps.x.x listings in program source: string literals (adjacent "
                     "ones joined, escapes such as \\n undone, C# @\"...\" and C++ R\"(...)\" too) and asm { } "
                     "blocks (not MSVC _asm). Each is written as STEM_N.psh with the source file and line in a "
                     "leading comment.")
    p.add_argument("files", nargs="+", metavar="FILE", help="source files to search")
    p.add_argument("-o", "--out-dir", metavar="DIR", default=".",
                   help="folder for the .psh files (default .; created if missing, like every command's outputs)")
    return p


def run(args: argparse.Namespace) -> int:
    from ps14.diagnostics import read_bytes
    from ps14.extract import find_listings
    from ps14.outputs import OutputSet
    from ps14.validation import validate

    out_dir = Path(args.out_dir)
    planned: dict[Path, str] = {}
    report: list[str] = []
    empty: list[str] = []
    counters: dict[str, int] = {}
    status = 0
    for name in args.files:
        data = read_bytes(name)
        text = data.decode("utf-8", errors="replace")
        found = find_listings(text)
        if not found:
            empty.append(name)
            continue
        stem = Path(name).stem
        for f in found:
            counters[stem] = counters.get(stem, 0) + 1
            target = out_dir / f"{stem}_{counters[stem]}.psh"
            body = f.text if f.text.endswith("\n") else f.text + "\n"
            what = "string literal" if f.kind == "string" else "asm block"
            listing = f"; extracted by ps14 extract from {name}:{f.line} ({what})\n" + body
            planned[target] = listing
            problems = validate(listing, str(target))
            verdict = "valid" if not problems else f"{len(problems)} problem{'s' if len(problems) > 1 else ''} " \
                f"(ps14 check {target})"
            if problems:
                status = 1
            report.append(f"  wrote {target} from {name}:{f.line} ({verdict})")
    for name in empty:
        print(f"ps14 extract: {name}: no ps.x.x listing found (string literals and asm {{ }} blocks searched)",
              file=sys.stderr)
    if not planned:
        return 2
    with OutputSet() as outs:
        for target, listing in planned.items():
            outs.write_text(target, listing)
    for line in report:
        print(line)
    return status
