"""Helpers for unit tests of shaders and instruction semantics (pytest or plain ``assert``).

:func:`assert_pixel` runs a listing on one pixel and compares its output with what the test
expects: framebuffer bytes (``rgba8``), or register values (``values``, compared in 8-bit steps or
in the model's codes). On a mismatch the ``AssertionError`` message holds the expected and actual
numbers and the per-instruction trace of that pixel (:func:`ps14.tracing.trace`: value, codes, error
against ``ideal`` and each instruction's own error), so a failing test says which instruction
lost the precision.

>>> from ps14.testing import assert_pixel
>>> _ = assert_pixel("ps.1.4\\nmul r0, c0, c1", rgba8=(64, 64, 64, 64), c0=(0.5,) * 4, c1=(0.5,) * 4)
>>> assert_pixel("ps.1.4\\nmul r0, c0, c1", values=(0.25,) * 4, exact_inputs=True,
...              c0=(0.5,) * 4, c1=(0.5,) * 4).raw["r0"]
(1024, 1024, 1024, 1024)

The expected numbers of each model, input expansion and rounding are worked out in docs/models.md.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from ps14.machine import PixelResult, exact_model, run_pixel
from ps14.models import NumberModel, get_model
from ps14.shader import Shader


def assert_pixel(program: str | Shader, *, rgba8: Sequence[int] | None = None, values: Sequence[float] | None = None,
                 register: str = "r0", profile: str | NumberModel = "r200", steps: float = 0.0,
                 codes: int | None = None, exact_inputs: bool = False, textures: Mapping[Any, Any] | None = None,
                 bump: Mapping[Any, Any] | None = None, **registers: Any) -> PixelResult:
    """Run ``program`` on one pixel and assert its output.

    Parameters
    ----------
    program: listing text or a Shader.
    rgba8: the expected framebuffer bytes (r, g, b, a), 0-255 each.
    values: the expected final values of ``register`` (default ``r0``; one to four numbers, the
        first components), before the output conversion.
    profile: the number model (a name or a model).
    steps: tolerance in 8-bit steps (1/255) for ``values`` and in byte values for ``rgba8``.
    codes: tolerance in the model's integer codes (1/4096 for s3.12) for ``values``; overrides ``steps``
        there (fixed-point models only).
    exact_inputs: c# and v# bypass the 8-bit input expansion (:func:`ps14.run_pixel`).
    textures, bump, registers: as for :func:`ps14.run_pixel` (``t0=(...)``, ``v0=(...)``, ``c0=(...)``).

    Returns
    -------
    The :class:`ps14.PixelResult` (for further checks).

    Raises
    ------
    AssertionError: with the expected and actual numbers and the pixel's trace.
    ValueError: neither ``rgba8`` nor ``values`` given, or ``codes`` with a float model.
    """
    if rgba8 is None and values is None:
        raise ValueError("assert_pixel: give rgba8=(r, g, b, a) or values=(...) to compare with")
    model = exact_model(profile) if exact_inputs else get_model(profile)
    if codes is not None and model.kind != "fixed":
        raise ValueError(f"assert_pixel: codes= is a tolerance in fixed-point codes; {model.name} is a float model")
    res = run_pixel(program, model, textures=textures, bump=bump, **registers)
    problems = []
    if rgba8 is not None:
        want = np.asarray(rgba8, dtype=np.int64)
        got = np.asarray(res.rgba8, dtype=np.int64)
        if want.shape != (4,) or np.any(np.abs(got - want) > steps):
            problems.append(f"rgba8 {tuple(int(x) for x in got)} != expected {tuple(int(x) for x in want)} "
                            f"(tolerance {steps:g})")
    if values is not None:
        want_v = np.asarray(values, dtype=np.float64).reshape(-1)
        k = len(want_v)
        got_v = np.asarray(res.registers[register][:k], dtype=np.float64)
        if codes is not None:
            one = float(getattr(model, "one", 4096))
            off = np.abs(np.asarray(res.raw[register][:k], dtype=np.float64) - np.rint(want_v * one))
            bad = bool(np.any(off > codes))
            unit = f"{codes} code(s) of 1/{int(one)}"
        else:
            bad = bool(np.any(np.abs(got_v - want_v) * 255 > steps + 1e-9))
            unit = f"{steps:g} 8-bit step(s)"
        if bad:
            diff = ", ".join(f"{(g - w) * 255:+.2f}" for g, w in zip(got_v, want_v, strict=True))
            problems.append(f"{register} {tuple(float(x) for x in got_v)} != expected {tuple(want_v.tolist())} "
                            f"(differences in 8-bit steps: {diff}; tolerance {unit})")
    if problems:
        from ps14.tracing import trace

        table = trace(program, (model,), textures=textures, bump=bump, **registers).table()
        raise AssertionError(f"in model {model.name}: " + "; ".join(problems) + "\ntrace of the pixel:\n" + table)
    return res


__all__ = ["assert_pixel"]
