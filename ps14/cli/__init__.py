"""The ``ps14`` command line: a thin dispatcher over one module per subcommand.

Each subcommand module defines ``add_parser(subparsers) -> argparse.ArgumentParser`` and
``run(args) -> int``. Only the chosen subcommand's module is imported and its parser built (the
others are listed by their one-line summary), so ``ps14 check`` imports what checking needs and
nothing of the scene, the image I/O or numba.

Exit status, the same for every subcommand (:func:`exit_code`):

- 0: success;
- 1: the listing is invalid (a :class:`~ps14.ShaderError` carrying the listing's or bytecode's
  diagnostics, or ``ps14 check`` finding one);
- 2: bad usage or input: a bad option (argparse), an unreadable or bad file, an argument ps14
  cannot honour, a run request the listing's inputs do not meet (``R000``), any other
  :class:`~ps14.PS14Error`;
- 128 + the signal's number when a signal stopped the command: 130 interrupted (Ctrl-C, SIGINT),
  143 terminated (SIGTERM), 129 hung up (SIGHUP); 141: the reader of the output went away
  (``| head``).

A signal that stops a command unwinds it like Ctrl-C does (:class:`Terminated`): every temporary
file is removed, no partial output is left, forked worker processes are stopped and reaped, and one
``ps14: ...`` line says what stopped it.

Errors that ps14 raises on purpose are printed as their message, without a traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import logging
import os
import signal
import sys
import threading
import warnings
from collections.abc import Iterable, Iterator, Sequence
from typing import TextIO

from ps14.diagnostics import InputError, PS14Error, ShaderError

#: Subcommands (each the module ``ps14.cli.NAME``) with the one-line summary ``ps14 --help`` lists, in
#: that order; each module's parser takes its summary from here.
SUMMARIES: dict[str, str] = {
    "check": "validate ps.1.1-1.4 listings and print every problem",
    "asm": "assemble a ps.1.x (1.1-1.4) listing into D3D9 bytecode",
    "disasm": "print the ps.1.1-1.4 listing of D3D9 bytecode",
    "ops": "list the ps.1.1-1.4 instructions (the opcode table)",
    "trace": "print every instruction's result for one pixel, per number model",
    "cubemap": "build diffuse and reflection cube maps from lights or a probe",
    "texture": "convert textures between layouts and formats, describe files",
    "demo": "render the chapter's listing on the built-in scene into a folder of images",
    "run": "run a listing over a frame of the built-in scene and save the image",
    "study": "time and measure every method against float64 truth; stability sweeps",
    "extract": "find ps.x.x listings in C/C++/C# source and write them as .psh files",
}
COMMANDS: tuple[str, ...] = tuple(SUMMARIES)
#: Exit status of each outcome (module docstring).
EXIT_OK, EXIT_INVALID, EXIT_USAGE = 0, 1, 2


#: Signals that stop a command through :class:`Terminated` (SIGINT is Python's KeyboardInterrupt).
#: (By name: Windows has no SIGHUP.)
TERMINATING: tuple[int, ...] = tuple(getattr(signal, name) for name in ("SIGTERM", "SIGHUP")
                                     if hasattr(signal, name))


class Terminated(BaseException):
    """A terminating signal (:data:`TERMINATING`) raised in the main thread, so that a command stops
    the way Ctrl-C stops it: every ``finally`` and every :class:`~ps14.outputs.OutputSet` cleans up
    on the way out. A BaseException, like KeyboardInterrupt, so that no ``except Exception`` takes it.

    Attributes
    ----------
    signum: the signal's number.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = int(signum)


def _terminate(signum: int, frame: object) -> None:
    raise Terminated(signum)


@contextlib.contextmanager
def terminating_signals() -> Iterator[None]:
    """While the block runs, SIGTERM and SIGHUP raise :class:`Terminated` instead of killing the
    process outright (which would leave the temporary files and the worker processes behind).

    A signal the caller ignores (``nohup`` ignores SIGHUP) stays ignored, and one with a handler
    of the caller's keeps it; outside the main thread (where Python cannot set handlers) nothing
    changes.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old: dict[int, object] = {}
    try:
        for signum in TERMINATING:
            if signal.getsignal(signum) == signal.SIG_DFL:
                old[signum] = signal.signal(signum, _terminate)
        yield
    finally:
        for signum, handler in old.items():
            signal.signal(signum, handler)  # type: ignore[arg-type]


class _Parser(argparse.ArgumentParser):
    """argparse that exits with 2 and one line on bad usage (its default), examples kept verbatim."""


def build_parser(full: Iterable[str] = COMMANDS) -> argparse.ArgumentParser:
    """The ``ps14`` parser; the subcommands in ``full`` get their whole parser (importing their
    module), the others only their name and summary (enough for ``ps14 --help``)."""
    from ps14 import __version__

    parser = _Parser(
        prog="ps14",
        description="Assemble, validate and run Direct3D pixel shader 1.x (1.1-1.4) listings.",
        formatter_class=argparse.RawDescriptionHelpFormatter,
        epilog="examples:\n  ps14 demo\n  ps14 check programs/*.psh\n  ps14 run programs/diffuse_cube_mapping.psh\n",
    )
    parser.add_argument("--version", action="version", version=f"ps14 {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    chosen = set(full)
    for name in COMMANDS:
        if name in chosen:
            module = importlib.import_module(f"ps14.cli.{name}")
            p = module.add_parser(sub)
            p.set_defaults(_run=module.run)
        else:
            sub.add_parser(name, help=SUMMARIES[name], add_help=False)
    return parser


def chosen_command(argv: Sequence[str]) -> str | None:
    """The subcommand ``argv`` names: its first word that is not an option (the top-level parser
    has only flags), or None."""
    for word in argv:
        if not word.startswith("-"):
            return word if word in SUMMARIES else None
    return None


def exit_code(err: PS14Error) -> int:
    """The exit status of an error (module docstring): 1 when a listing is invalid, else 2."""
    if isinstance(err, ShaderError) and any(d.code != "R000" for d in err.diagnostics):
        return EXIT_INVALID
    return EXIT_USAGE


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``ps14`` console script; returns the exit code."""
    words = list(sys.argv[1:] if argv is None else argv)
    command = chosen_command(words)
    parser = build_parser(() if command is None else (command,))
    args = parser.parse_args(words)
    if not getattr(args, "_run", None):
        parser.print_help()
        return 2
    from ps14 import progress

    show = True if getattr(args, "progress", False) else False if getattr(args, "no_progress", False) else None
    try:
        with terminating_signals(), _reporting(bool(getattr(args, "verbose", False))), progress.policy(show):
            return _run(parser, args)
    except Terminated as stop:  # (a signal just before or after the command's own handling)
        return _stopped(stop)


@contextlib.contextmanager
def _reporting(verbose: bool) -> Iterator[None]:
    """While a subcommand runs: the ``ps14`` logger (a compile about to start; with ``verbose`` what
    ``auto`` chose) and warnings each as one ``ps14: ...`` line on stderr."""
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("ps14: %(message)s"))
    logger = logging.getLogger("ps14")
    old_level = logger.level
    logger.addHandler(handler)
    logger.setLevel(logging.DEBUG if verbose else logging.INFO)

    def show(message: Warning | str, category: type[Warning], filename: str, lineno: int,
             file: TextIO | None = None, line: str | None = None) -> None:
        print(f"ps14: warning: {message}", file=sys.stderr)

    try:
        with warnings.catch_warnings():
            warnings.showwarning = show
            yield
    finally:
        logger.removeHandler(handler)
        logger.setLevel(old_level)


def _run(parser: argparse.ArgumentParser, args: argparse.Namespace) -> int:
    try:
        refuse_empty(parser, args)
        return int(args._run(args))
    except ShaderError as err:
        print(err, file=sys.stderr)
        return exit_code(err)
    except PS14Error as err:
        print(f"ps14: {err}", file=sys.stderr)
        return exit_code(err)
    except KeyboardInterrupt:
        _say("ps14: interrupted")
        return 128 + int(signal.SIGINT)
    except Terminated as stop:
        return _stopped(stop)
    except BrokenPipeError:
        # The reader (e.g. `| head`) went away: stop quietly, as command-line tools do.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 141


#: What the message of a signal's exit says (module docstring).
_STOPPED = {getattr(signal, name): word for name, word in (("SIGTERM", "terminated"), ("SIGHUP", "hung up"))
            if hasattr(signal, name)}


def _stopped(stop: Terminated) -> int:
    """The message and exit status (128 + the signal) of a command a signal stopped."""
    _say(f"ps14: {_STOPPED.get(stop.signum, 'stopped')} ({signal.Signals(stop.signum).name})")
    return 128 + stop.signum


def _say(line: str) -> None:
    """``line`` on stderr, if stderr is still there (after SIGHUP the terminal may be gone)."""
    with contextlib.suppress(OSError, ValueError):
        print(line, file=sys.stderr)


def _actions(parser: argparse.ArgumentParser, args: argparse.Namespace) -> list[argparse.Action]:
    """The actions of ``parser`` and of the subcommand parsers that ``args`` went through."""
    found: list[argparse.Action] = []
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            chosen = getattr(args, action.dest, None) if action.dest != argparse.SUPPRESS else None
            if chosen in action.choices:
                found += _actions(action.choices[chosen], args)
        else:
            found.append(action)
    return found


def refuse_empty(parser: argparse.ArgumentParser, args: argparse.Namespace) -> None:
    """InputError for an option or argument given as an empty string (``-o ''``, ``--size ''``):
    an empty value is a mistake in a script, not a request for the default."""
    for action in _actions(parser, args):
        value = getattr(args, action.dest, None)
        values = value if isinstance(value, list) else [value]
        if any(isinstance(v, str) and not v.strip() for v in values):
            name = "/".join(action.option_strings) or action.metavar or action.dest
            raise InputError(f"{name}: the value is empty")


def example_help(sub: argparse._SubParsersAction, name: str, summary: str | None, examples: str,
                 description: str = "") -> argparse.ArgumentParser:
    """Add a subcommand parser whose ``--help`` ends with its examples; ``summary`` None takes the
    top-level subcommand's from :data:`SUMMARIES`."""
    top = summary is None
    summary = SUMMARIES[name] if summary is None else summary
    p = sub.add_parser(
        name, help=summary, description=description or summary,
        epilog="examples:\n" + examples, formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    if top:
        p.add_argument("-v", "--verbose", action="store_true",
                       help="say what ps14 decides on the way (e.g. which engine auto runs, and why)")
        p.add_argument("--progress", action="store_true",
                       help="progress bars on stderr for long steps even when it is not a terminal")
    return p




def warn(message: str) -> None:
    """One ``ps14: warning: ...`` line on stderr: the run goes on, but not as the user may expect."""
    print(f"ps14: warning: {message}", file=sys.stderr)


def add_engine_option(p: argparse.ArgumentParser) -> None:
    """``--engine``, as ``run`` and ``demo`` take it."""
    p.add_argument("--engine", default="auto", choices=("auto", "numpy", "compiled", "reference"),
                   help="auto (default: the engine expected to give the result first, counting a compiled "
                        "kernel's load from the kernel cache (~0.5 s) or compile (seconds to minutes); -v says "
                        "which and why), numpy (vectorised), compiled (numba; an error without it) or reference "
                        "(per pixel, slow)")


def check_engine(name: str) -> None:
    """Fail before any work when ``--engine`` names an engine that cannot run here."""
    from ps14.machine import choose_engine

    if name == "compiled":
        choose_engine(name)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
