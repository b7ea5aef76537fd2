"""``ps14 study``: speed against accuracy of the chapter's methods, and where each one fails."""

from __future__ import annotations

import argparse

from ps14.cli import example_help

EXAMPLES = """  ps14 study --quick -o out/study
  ps14 study -o docs/study          # the full run behind docs/study.md
"""


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = example_help(sub, "study", None,
                     EXAMPLES)
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--quick", action="store_true",
                      help="64x64 frame, faces 8-32 (a few minutes on a 2-core machine; docs/study.md has a timing)")
    mode.add_argument("--medium", action="store_true", help="frame 128, faces up to 128")
    p.add_argument("-o", "--output", metavar="DIR", default="out/study", help="where CSVs and charts go")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (by default one shows on a terminal)")
    return p


def run(args: argparse.Namespace) -> int:
    from ps14.study import StudyConfig, run_study

    cfg = StudyConfig.quick() if args.quick else StudyConfig.medium() if args.medium else StudyConfig()
    res = run_study(cfg, args.output, progress=not args.no_progress)
    print(f"ps14 study: {len(res.methods)} methods, {len(res.sweeps)} sweeps in {res.seconds:.0f} s -> {args.output}")
    return 0
