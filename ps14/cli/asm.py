"""``ps14 asm``: assemble a listing into D3D9 bytecode (a binary file or a hex listing).

Exit codes: 0 assembled, 1 the listing is not a valid shader (diagnostics printed), 2 unreadable or
unwritable file or bad usage.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ps14 import bytecode
from ps14.cli import example_help
from ps14.cli.source import add_source_options
from ps14.diagnostics import InputError, read_bytes
from ps14.tree import ParsedListing

EXAMPLES = """\
  ps14 asm programs/diffuse_cube_mapping.psh -o diffuse.bin
  ps14 asm programs/diffuse_cube_mapping.psh --hex
  ps14 asm broken.psh --no-validate -o broken.bin   # encode as D3DAssemble does with validation skipped
  ps14 asm programs/preprocessed/tinted.psh -D DETAIL=2 -I programs/preprocessed --hex
  ps14 asm programs/effects/two_techniques.fx --technique Detail --pass Blend --hex
"""


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = example_help(sub, "asm", None, EXAMPLES,
                     description="Assemble a ps.1.x (1.1-1.4) listing into the DWORD stream Microsoft's assembler "
                     "writes. With -o the binary goes to a file (written whole or not at all); with --hex, "
                     "or without -o, a hex listing with the assembly of each instruction in a comment is "
                     "printed (or written to -o).")
    p.add_argument("file", metavar="FILE.psh", help="the listing to assemble")
    p.add_argument("-o", "--output", metavar="OUT", help="write the bytecode here (binary unless --hex)")
    p.add_argument("--hex", action="store_true", help="hex text instead of binary")
    p.add_argument("--no-validate", action="store_true",
                   help="encode a listing that parses but breaks validation rules, as D3DAssemble does "
                   "with D3DCOMPILE_SKIP_VALIDATION (register numbers the version lacks are still refused)")
    add_source_options(p)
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
    """Write ``data`` to ``path`` through a checked temporary file and a rename
    (:class:`ps14.outputs.OutputSet`), so that a failure never leaves a partial output (and an
    existing file is replaced whole or kept); the file gets the mode the umask gives."""
    from ps14.outputs import OutputSet

    with OutputSet.join() as outs:
        outs.write_bytes(path, data)


def assemble_file(path: str, validate: bool, args: argparse.Namespace | None = None) -> ParsedListing:
    """Parse (and unless ``validate`` is false, validate) a listing file or an effect's pass;
    raises ShaderError. ``args`` gives ``-D``/``-U``/``-I`` and ``--technique``/``--pass``."""
    from ps14.cli.source import defines_of, is_effect, load_effect_of

    if args is None:
        args = argparse.Namespace(macros=None, include_dirs=None, technique=None, pass_name=None)
    if is_effect(path):
        chosen = load_effect_of(args, path).select(args.technique, args.pass_name)
        return chosen.require_shader(validate).program
    if args.technique or args.pass_name:
        raise InputError(f"{path}: --technique and --pass select a pass of a .fx effect file")
    text = read_listing(path)
    from ps14.shader import assemble

    # With validation skipped, only what D3DAssemble refuses even then stops the encoding (a
    # register number the version does not have); see ps14.shader.assemble.
    return assemble(text, path, validate, defines=defines_of(args), include_dirs=args.include_dirs or ()).program


def run(args: argparse.Namespace) -> int:
    program = assemble_file(args.file, validate=not args.no_validate, args=args)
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
