"""``ps14 ops``: list the opcode table."""

from __future__ import annotations

import argparse

from ps14 import isa
from ps14.cli import example_help


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    return example_help(sub, "ops", None, "  ps14 ops\n")


def run(args: argparse.Namespace) -> int:
    print(f"{'opcode':9} {'token':>6}  {'kind':6} {'srcs':>4} {'slots':>5}  {'phases':7} {'pair':4}  summary")
    for info in sorted(isa.OPCODES.values(), key=lambda i: (i.kind != "arith", i.name)):
        phases = "+".join(str(p) for p in sorted(info.phases))
        pair = "yes" if info.can_coissue else "no"
        print(f"{info.name:9} 0x{info.token:04X}  {info.kind:6} {info.n_src:>4} {info.slots:>5}  {phases:7} "
              f"{pair:4}  {info.summary}")
    return 0
