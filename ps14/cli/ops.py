"""``ps14 ops``: list the opcode table (every version's instructions, or one version's)."""

from __future__ import annotations

import argparse
import re

from ps14 import isa
from ps14.cli import example_help

EXAMPLES = """\
  ps14 ops                    # every instruction of ps.1.1-1.4 and the versions that have it
  ps14 ops --version 1.1      # the instructions of ps.1.1 (also ps.1.1 or ps_1_1)
"""


def _minor(text: str) -> int:
    """``1.1``, ``ps.1.1``, ``ps_1_1`` -> 1; anything else is a usage error naming the versions."""
    m = re.fullmatch(r"(?i:ps[._])?1[._]([1-4])", text.strip())
    if m is None:
        raise argparse.ArgumentTypeError(f"'{text}' is not a version ps14 takes; use 1.1, 1.2, 1.3 or 1.4")
    return int(m.group(1))


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = example_help(sub, "ops", None, EXAMPLES)
    p.add_argument("--version", dest="shader_version", type=_minor, metavar="V",
                   help="list only the instructions of pixel shader version V (1.1, 1.2, 1.3 or 1.4)")
    return p


def run(args: argparse.Namespace) -> int:
    minor = getattr(args, "shader_version", None)
    table = isa.ALL_OPCODES if minor is None else isa.opcodes_for(minor)
    if minor is not None:
        rules = isa.VERSIONS[minor]
        files = ", ".join(f"{rf.letter}0-{rf.letter}{rf.count - 1} ({rf.read_ports} read ports)"
                          for rf in rules.registers.values())
        print(f"{rules.name}: registers {files}; {rules.tex_slots} texture and {rules.arith_slots} arithmetic "
              "slots" + (" per phase" if minor == 4 else ""))
    print(f"{'opcode':12} {'token':>6}  {'kind':6} {'srcs':>4} {'slots':>5}  {'phases':7} {'pair':4}  "
          f"{'versions':10} summary")
    for info in sorted(table.values(), key=lambda i: (i.kind != "arith", i.name)):
        phases = "+".join(str(p) for p in sorted(info.phases)) if 4 in info.versions else "-"
        pair = "yes" if info.can_coissue else "no"
        print(f"{info.name:12} 0x{info.token:04X}  {info.kind:6} {info.n_src:>4} {info.slots:>5}  {phases:7} "
              f"{pair:4}  {isa.versions_text(info.versions):10} {info.summary}")
    return 0
