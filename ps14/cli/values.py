"""Shared CLI parsing of register values (``--t0 x,y,z,w``, ``--const c1=r,g,b,a``)."""

from __future__ import annotations

import argparse

from ps14.diagnostics import InputError

REGISTERS = [f"t{i}" for i in range(6)] + ["v0", "v1"] + [f"c{i}" for i in range(8)] + [f"r{i}" for i in range(6)]


def parse_vector(text: str, what: str, most: int = 4) -> tuple[float, ...]:
    """``"1,0.5,0,1"`` -> floats; 1 to ``most`` finite numbers, else an InputError saying so."""
    try:
        vals = tuple(float(x) for x in text.split(","))
    except ValueError:
        raise InputError(f"{what}: expected 1 to {most} comma-separated numbers, got {text!r}") from None
    if not 1 <= len(vals) <= most:
        raise InputError(f"{what}: expected 1 to {most} comma-separated numbers, got {len(vals)}")
    return vals


def add_register_options(p: argparse.ArgumentParser) -> None:
    for name in REGISTERS:
        kind = {"t": "texture coordinate", "v": "colour", "c": "constant", "r": "initial temporary"}[name[0]]
        p.add_argument(f"--{name}", metavar="X,Y,Z,W", help=f"{kind} {name}")


def register_values(args: argparse.Namespace) -> dict[str, tuple[float, ...]]:
    return {name: parse_vector(getattr(args, name), f"--{name}") for name in REGISTERS
            if getattr(args, name, None) is not None}
