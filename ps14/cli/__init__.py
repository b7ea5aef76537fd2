"""The ``ps14`` command line: a thin dispatcher over one module per subcommand.

Each subcommand module defines ``add_parser(subparsers) -> argparse.ArgumentParser`` and
``run(args) -> int``. Errors that ps14 raises on purpose (``PS14Error``) are printed as their
message, without a traceback, and give exit code 2 for unreadable input or bad usage, 1 otherwise
unless the subcommand says more.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from ps14.diagnostics import InputError, PS14Error, ShaderError

#: Subcommand modules, in the order ``ps14 --help`` lists them.
COMMANDS: tuple[str, ...] = ("check", "asm", "disasm", "ops", "trace", "cubemap", "texture", "demo", "run", "study",
                             "extract")


class _Parser(argparse.ArgumentParser):
    """argparse that exits with 2 and one line on bad usage (its default), examples kept verbatim."""


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="ps14",
        description="Assemble, validate and run Direct3D pixel shader 1.4 listings.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n  ps14 demo\n  ps14 check programs/*.psh\n  ps14 run programs/diffuse_cube_mapping.psh\n",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        module = importlib.import_module(f"ps14.cli.{name}")
        p = module.add_parser(sub)
        p.set_defaults(_run=module.run)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``ps14`` console script; returns the exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "_run", None):
        parser.print_help()
        return 2
    try:
        return int(args._run(args))
    except ShaderError as err:
        print(err, file=sys.stderr)
        return 1
    except InputError as err:
        print(f"ps14: {err}", file=sys.stderr)
        return 2
    except PS14Error as err:
        print(f"ps14: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("ps14: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # The reader (e.g. `| head`) went away: stop quietly, as command-line tools do.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141


def example_help(sub: argparse._SubParsersAction, name: str, summary: str, examples: str,
                 description: str = "") -> argparse.ArgumentParser:
    """Add a subcommand parser whose ``--help`` ends with its examples."""
    return sub.add_parser(
        name, help=summary, description=description or summary,
        epilog="examples:\n" + examples, formatter_class=argparse.RawDescriptionHelpFormatter,
    )


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
