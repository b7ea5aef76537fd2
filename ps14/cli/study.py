"""``ps14 study``: speed against accuracy of the chapter's methods, and where each one fails."""

from __future__ import annotations

import argparse

from ps14.cli import example_help

EXAMPLES = """  ps14 study --quick -o out/study
  ps14 study -o docs/study          # the full run behind docs/study.md
  ps14 study --redraw docs/study    # its charts drawn again from its CSVs (no run; under a minute)
"""

DESCRIPTION = """time and measure every method against float64 truth; stability sweeps.

Writes study.csv, lights_cost.csv, sweeps.csv, boundaries.csv, claims.csv, ps11.csv and the charts
(pareto, face_size, lights_cost, sweep_<name>; PNG and SVG) into -o's folder, all or none.
--redraw DIR runs nothing: it reads DIR's study.csv, lights_cost.csv, sweeps.csv and boundaries.csv
and draws every chart again from them with the same chart code, into DIR (or -o's folder when
given), all or none; a missing or malformed CSV is one error line naming the file (exit 2)."""


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = example_help(sub, "study", None, EXAMPLES, DESCRIPTION)
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--quick", action="store_true",
                      help="64x64 frame, faces 8-32 (a few minutes on a 2-core machine; docs/study.md has a timing)")
    mode.add_argument("--medium", action="store_true", help="frame 128, faces up to 128")
    mode.add_argument("--redraw", metavar="DIR",
                      help="no run: draw the charts of the study in DIR again from its CSVs (into DIR, or -o)")
    p.add_argument("-o", "--output", metavar="DIR", default=None,
                   help="where CSVs and charts go (default out/study; with --redraw, the charts only, default DIR)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar (by default one shows on a terminal)")
    return p


def run(args: argparse.Namespace) -> int:
    if args.redraw is not None:
        from ps14.study.records import redraw

        written = redraw(args.redraw, args.output)
        print(f"ps14 study: {len(written)} chart files redrawn from the CSVs of {args.redraw} -> "
              f"{args.output or args.redraw}")
        return 0
    from ps14.study import StudyConfig, run_study

    output = args.output or "out/study"
    cfg = StudyConfig.quick() if args.quick else StudyConfig.medium() if args.medium else StudyConfig()
    res = run_study(cfg, output, progress=not args.no_progress)
    print(f"ps14 study: {len(res.methods)} methods, {len(res.sweeps)} sweeps in {res.seconds:.0f} s -> {output}")
    return 0
