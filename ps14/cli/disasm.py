"""``ps14 disasm``: D3D9 bytecode (binary or hex text) -> the canonical ps.1.1-1.4 listing.

Exit codes: 0 decoded (and, with ``--validate``, valid), 1 malformed bytecode or (with
``--validate``) an invalid shader, 2 unreadable or unwritable file or bad usage.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ps14 import bytecode
from ps14.cli import example_help
from ps14.cli.asm import write_atomic
from ps14.diagnostics import InputError, ShaderError
from ps14.options import DEFAULT_OPTIONS
from ps14.tree import format_program

EXAMPLES = """\
  ps14 disasm diffuse.bin
  ps14 disasm diffuse.hex -o diffuse.psh
  ps14 disasm diffuse.bin --validate          # also check the decoded program; errors point at its lines
  ps14 disasm diffuse.bin --hex               # the tokens, one instruction a line, annotated
"""


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = example_help(sub, "disasm", None, EXAMPLES,
                     description="Decode ps_1_1 to ps_1_4 bytecode (a binary file, or hex text such as a C array or "
                     "the output of 'ps14 asm --hex') and print its canonical listing, which 'ps14 check' "
                     "accepts when the bytecode is valid.")
    p.add_argument("file", metavar="FILE", help="binary bytecode or hex text")
    p.add_argument("-o", "--output", metavar="OUT", help="write the listing here instead of printing it")
    p.add_argument("--hex", action="store_true", help="print the annotated hex listing instead")
    p.add_argument("--validate", action="store_true",
                   help="also validate the decoded program (exit 1 with diagnostics if it is invalid)")
    return p


def run(args: argparse.Namespace) -> int:
    path = Path(args.file)
    try:
        data = path.read_bytes()
    except OSError as err:
        raise InputError(f"{path}: cannot read: {err.strerror or err}") from None
    program = bytecode.decode(data, filename=str(path))
    if args.validate:
        from ps14.validation import validate_program

        diags = validate_program(program, DEFAULT_OPTIONS)
        if diags:
            raise ShaderError(diags)
    text = bytecode.format_hex(bytecode.encode(program)) if args.hex else format_program(program)
    if args.output:
        write_atomic(args.output, text.encode("utf-8"))
    else:
        sys.stdout.write(text)
    return 0

