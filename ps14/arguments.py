"""Checks of what a caller passes to the public functions, each failing with an
:class:`~ps14.diagnostics.ArgumentError` that names the argument and the call that takes what was
probably meant (``textures={0: ps14.texture_2d(array)}``), instead of an ``AttributeError`` from
deep inside. One definition per kind of argument, shared by every function that takes it (a
``textures={stage: ...}`` entry is checked by :func:`ps14.textures.texture.stage_binding`, beside
the types it takes).
"""

from __future__ import annotations

import math
import numbers
import os
from collections.abc import Mapping
from typing import Any

from ps14.diagnostics import ArgumentError


def describe(value: Any) -> str:
    """A short description of a value for a message: ``a numpy array of shape (4, 4, 3)``."""
    shape = getattr(value, "shape", None)
    if shape is not None and type(value).__module__.startswith("numpy"):
        return f"a numpy array of shape {tuple(shape)}"
    if isinstance(value, str):
        return f"the string {value!r}"
    if isinstance(value, (bytes, bytearray)):
        return f"{len(value)} bytes"
    if value is None:
        return "None"
    if isinstance(value, tuple):
        return f"a {len(value)}-tuple"
    return f"a {type(value).__name__}"


def mapping(name: str, value: Any, example: str) -> Mapping[Any, Any]:
    """``value`` when it is a mapping (or None -> empty), else an error showing ``example``."""
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise ArgumentError(f"{name}: give a mapping such as {example}, not {describe(value)}")
    return value


def whole_number(name: str, value: Any, minimum: int = 1) -> int:
    """An integer >= ``minimum`` (bools refused), else an error naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or int(value) < minimum:
        raise ArgumentError(f"{name}: give a whole number >= {minimum}, not {value!r}")
    return int(value)


def finite_number(name: str, value: Any) -> float:
    """A finite real number, else an error naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(float(value)):
        raise ArgumentError(f"{name}: give a finite number, not {value!r}")
    return float(value)


def path(name: str, value: Any, call: str) -> str | os.PathLike[str]:
    """A file path (str or ``os.PathLike``), else an error showing ``call``."""
    if not isinstance(value, (str, os.PathLike)):
        raise ArgumentError(f"{name}: give a file path, e.g. {call}, not {describe(value)}")
    return value


__all__ = ["describe", "finite_number", "mapping", "path", "whole_number"]
