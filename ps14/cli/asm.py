"""``ps14 asm``: assemble a listing into D3D9 bytecode (a binary file or a hex listing).

Exit codes: 0 assembled, 1 the listing is not a valid shader (diagnostics printed), 2 unreadable or
unwritable file or bad usage.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
from pathlib import Path

from ps14 import bytecode
from ps14.cli import example_help
from ps14.diagnostics import InputError, read_bytes
from ps14.parse import parse
from ps14.tree import Program

EXAMPLES = """\
  ps14 asm programs/diffuse_cube_mapping.psh -o diffuse.bin
  ps14 asm programs/diffuse_cube_mapping.psh --hex
  ps14 asm broken.psh --no-validate -o broken.bin   # encode as D3DAssemble does with validation skipped
"""


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = example_help(sub, "asm", "assemble a ps.1.4 listing into D3D9 bytecode", EXAMPLES,
                     description="Assemble a ps.1.4 listing into the DWORD stream Microsoft's assembler "
                     "writes. With -o the binary goes to a file (written whole or not at all); with --hex, "
                     "or without -o, a hex listing with the assembly of each instruction in a comment is "
                     "printed (or written to -o).")
    p.add_argument("file", metavar="FILE.psh", help="the listing to assemble")
    p.add_argument("-o", "--output", metavar="OUT", help="write the bytecode here (binary unless --hex)")
    p.add_argument("--hex", action="store_true", help="hex text instead of binary")
    p.add_argument("--no-validate", action="store_true",
                   help="encode a listing that parses but breaks validation rules, as D3DAssemble does "
                   "with D3DCOMPILE_SKIP_VALIDATION")
    return p


def read_listing(path: str) -> str:
    """The text of a listing, or an :class:`InputError` naming the file and the reason."""
    p = Path(path)
    data = read_bytes(p)
    if bytecode.looks_like_bytecode(data):
        raise InputError(f"{p}: this is already bytecode; 'ps14 disasm {p}' prints its listing")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as err:
        raise InputError(f"{p}: not a text listing (byte {err.start} is not UTF-8)") from None


def write_atomic(path: str, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename, so that a
    failure never leaves a partial output (and an existing file is replaced whole or kept)."""
    target = Path(path)
    tmp_name = None
    try:
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent or ".")
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp_name, target)
        tmp_name = None
    except OSError as err:
        raise InputError(f"{target}: cannot write: {err.strerror or err}") from None
    finally:
        if tmp_name is not None:
            try:
                os.unlink(tmp_name)
            except OSError:
                pass


def assemble_file(path: str, validate: bool) -> Program:
    """Parse (and unless ``validate`` is false, validate) a listing file; raises ShaderError."""
    text = read_listing(path)
    if not validate:
        # Validation skipped means exactly that: the validator is not consulted at all.
        return parse(text, path)
    from ps14.shader import assemble

    return assemble(text, path).program


def run(args: argparse.Namespace) -> int:
    program = assemble_file(args.file, validate=not args.no_validate)
    tokens = bytecode.encode(program)
    if args.hex or not args.output:
        text = bytecode.format_hex(tokens)
        if args.output:
            write_atomic(args.output, text.encode("utf-8"))
        else:
            sys.stdout.write(text)
        return 0
    write_atomic(args.output, bytecode.to_bytes(tokens))
    return 0
