"""``ps14 check``: validate listings (or bytecode files) and print every diagnostic."""

from __future__ import annotations

import argparse
import sys
import textwrap
from pathlib import Path

from ps14.cli import example_help
from ps14.cli.source import add_source_options

EXAMPLES = """  ps14 check programs/*.psh          # prints nothing and exits 0 when all are valid
  ps14 check shader.bin              # D3D9 bytecode (binary or hex text) is validated too
  ps14 check --codes                 # the diagnostic codes and the rule behind each
  ps14 check programs/preprocessed/tinted.psh -D DETAIL=2    # #include, #if on a -D macro, macros
  ps14 check -E programs/preprocessed/tinted.psh -D DETAIL=2 # print the preprocessed listing
  ps14 check programs/effects/two_techniques.fx  # lists techniques and passes, checks each pass
  ps14 check programs/effects/two_techniques.fx -D TINT_REG=c3   # -D reaches the effect's asm blocks
exit status: 0 all valid, 1 some listing invalid, 2 a file unreadable or bad usage
"""


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    p = example_help(sub, "check", None, EXAMPLES)
    p.add_argument("files", nargs="*", metavar="FILE", help="listings (.psh) or bytecode files")
    p.add_argument("--codes", action="store_true", help="list the diagnostic codes and exit")
    p.add_argument("-E", dest="preprocess_only", action="store_true",
                   help="print the preprocessed listing (of each pass of an effect) instead of checking")
    add_source_options(p, effects=False)
    return p


def check_file(path: Path, args: argparse.Namespace | None = None) -> tuple[int, list[str]]:
    """(status, printed lines) for one file: 0 valid, 1 invalid, 2 unreadable."""
    from ps14.parse import _collector_paused

    # Paused for the whole file, its diagnostics' lines included: a long listing's statements and
    # diagnostics hold no cycles, and every pass of the collector would walk them all.
    with _collector_paused():
        return _check_file(path, args)


def _check_file(path: Path, args: argparse.Namespace | None) -> tuple[int, list[str]]:
    from ps14 import bytecode
    from ps14.cli.source import defines_of, is_effect
    from ps14.diagnostics import InputError, ShaderError, read_bytes
    from ps14.validation import validate, validate_program

    args = args or argparse.Namespace(macros=None, include_dirs=None, preprocess_only=False)
    try:
        if is_effect(str(path)):
            return check_effect(path, args)
        defines, dirs = defines_of(args), args.include_dirs or ()
        data = read_bytes(path)
    except InputError as err:
        return 2, [f"ps14: {err}"]
    except ShaderError as err:
        return 1, [d.render() for d in err.diagnostics]
    if bytecode.looks_like_bytecode(data):
        try:
            diags = validate_program(bytecode.decode(data, filename=str(path)))
        except ShaderError as err:
            return 1, [d.render() for d in err.diagnostics]
    else:
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            return 2, [f"ps14: {path}: neither a ps.1.x listing (not UTF-8 text) nor D3D9 bytecode"]
        if "\x00" in text:
            return 2, [f"ps14: {path}: neither a ps.1.x listing (text with NUL bytes) nor D3D9 bytecode"]
        if getattr(args, "preprocess_only", False):
            from ps14.preprocess import needs_preprocessing, preprocess

            try:
                shown = preprocess(text, str(path), defines, dirs).text if needs_preprocessing(text, defines) \
                    else text.removeprefix("\ufeff")
            except ShaderError as err:
                return 1, [d.render() for d in err.diagnostics]
            return 0, [shown.rstrip("\n")]
        diags = validate(text, str(path), defines=defines, include_dirs=dirs)
    return (1 if diags else 0), [d.render() for d in diags]


def check_effect(path: Path, args: argparse.Namespace) -> tuple[int, list[str]]:
    """An effect: each technique and pass listed, each pass's asm pixel shader checked."""
    from ps14.cli.source import load_effect_of
    from ps14.diagnostics import ShaderError

    effect = load_effect_of(args, str(path))
    status, out = 0, []
    if not effect.techniques:
        return 1, [f"{path}: no technique found (an effect is 'technique NAME {{ pass NAME {{ ... }} }}')"]
    for tech in effect.techniques:
        out.append(f"{path}: technique {tech.name} ({len(tech.passes)} pass{'es' if len(tech.passes) != 1 else ''})")
        for p in tech.passes:
            ps = p.pixel_shader
            head = f"  pass {p.name} (line {p.line})"
            if ps is None or ps.form != "asm":
                what = "no PixelShader" if ps is None else f"PixelShader = {ps.text}"
                vs = f" (and VertexShader = {p.vertex_shader.text})" if p.vertex_shader is not None else ""
                out.append(f"{head}: skipped, {what}{vs} is not an asm block ps14 runs")
                continue
            if getattr(args, "preprocess_only", False):
                out.append(f"{head}:")
                out.append(textwrap.indent(textwrap.dedent(ps.text).strip("\n "), "    "))
                continue
            try:
                ps.assemble()
            except ShaderError as err:
                status = 1
                out.append(f"{head}: invalid")
                out.extend(d.render() for d in err.diagnostics)
                continue
            out.append(f"{head}: valid; {p.summary()}")
    return status, out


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
        file_status, lines = check_file(Path(name), args)
        if lines:  # one write for a file's lines: a long listing may have thousands
            print("\n".join(lines), file=sys.stderr if file_status == 2 else sys.stdout)
        status = max(status, file_status)
    return status
