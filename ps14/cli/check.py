"""``ps14 check``: validate listings (or bytecode files) and print every diagnostic."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ps14.cli import example_help

EXAMPLES = """  ps14 check programs/*.psh          # prints nothing and exits 0 when all are valid
  ps14 check shader.bin              # D3D9 bytecode (binary or hex text) is validated too
  ps14 check --codes                 # the diagnostic codes and the rule behind each
exit status: 0 all valid, 1 some listing invalid, 2 a file unreadable or bad usage
"""


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = example_help(sub, "check", "validate ps.1.4 listings and print every problem", EXAMPLES)
    p.add_argument("files", nargs="*", metavar="FILE", help="listings (.psh) or bytecode files")
    p.add_argument("--codes", action="store_true", help="list the diagnostic codes and exit")
    return p


def check_file(path: Path) -> tuple[int, list[str]]:
    """(status, printed lines) for one file: 0 valid, 1 invalid, 2 unreadable."""
    from ps14 import bytecode
    from ps14.diagnostics import InputError, ShaderError, read_bytes
    from ps14.validation import validate, validate_program

    try:
        data = read_bytes(path)
    except InputError as err:
        return 2, [f"ps14: {err}"]
    if bytecode.looks_like_bytecode(data):
        try:
            diags = validate_program(bytecode.decode(data, filename=str(path)))
        except ShaderError as err:
            return 1, [d.render() for d in err.diagnostics]
    else:
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            text = ""
        if not text or "\x00" in text:
            return 2, [f"ps14: {path}: neither a ps.1.4 listing (not UTF-8 text) nor D3D9 bytecode"]
        diags = validate(text, str(path))
    return (1 if diags else 0), [d.render() for d in diags]


def run(args: argparse.Namespace) -> int:
    if args.codes:
        from ps14.validation import CODES

        for code, text in sorted(CODES.items()):
            print(f"{code}  {text}")
        return 0
    if not args.files:
        print("ps14 check: give one or more files (see ps14 check --help)", file=sys.stderr)
        return 2
    status = 0
    for name in args.files:
        file_status, lines = check_file(Path(name))
        for line in lines:
            print(line, file=sys.stderr if file_status == 2 else sys.stdout)
        status = max(status, file_status)
    return status
