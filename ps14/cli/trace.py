"""``ps14 trace``: the per-instruction table of one pixel, in several number models side by side."""

from __future__ import annotations

import argparse

from ps14.cli import example_help
from ps14.cli.values import add_register_options, register_values

EXAMPLES = """  ps14 trace programs/diffuse_cube_mapping.psh --scene sphere --pixel 40,30
  ps14 trace my.psh --t0 0.5,0.25,1,1 --v0 1,0,0,1 --c1 0.5,0.5,0.5,1 --profiles r200,swiftshader,ideal
"""


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = example_help(sub, "trace", "print every instruction's result for one pixel, per number model", EXAMPLES)
    p.add_argument("program", metavar="FILE", help="a ps.1.4 listing or bytecode file")
    p.add_argument("--profiles", default="r200,ideal",
                   help="comma-separated number models, the first is the baseline (default r200,ideal)")
    add_register_options(p)
    return p


def run(args: argparse.Namespace) -> int:
    from ps14.shader import load_shader
    from ps14.trace import trace

    shader = load_shader(args.program)
    profiles = [s.strip() for s in args.profiles.split(",") if s.strip()]
    regs = register_values(args)
    print(trace(shader, profiles=profiles, **regs).table())  # type: ignore[arg-type]
    return 0
