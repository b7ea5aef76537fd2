"""Per-instruction traces of one pixel, in several number models side by side.

:func:`trace` runs the reference engine on one pixel (or on the 2x2 quad holding an image pixel, so
that texture derivatives are as in the full render) once per model and lines up, for every
instruction, the register it wrote in each model. The table shows where precision is lost: each
fixed-point value is printed with its integer code, and the last column gives the largest
difference from the first model, in 8-bit steps (1/255).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from ps14.diagnostics import PS14Error
from ps14.engines import reference
from ps14.inputs import INPUT_NAMES
from ps14.machine import prepare
from ps14.models import NumberModel, get_model
from ps14.program import Plan, plan
from ps14.shader import Shader


@dataclass(frozen=True)
class TraceStep:
    """One instruction and what it wrote in each model."""

    line: int
    text: str
    register: str | None
    mask: str
    values: dict[str, tuple[float, ...] | None]
    raw: dict[str, tuple[Any, ...] | None]


@dataclass(frozen=True)
class Trace:
    """A pixel's trace: the steps, and the final output per model."""

    profiles: tuple[str, ...]
    steps: tuple[TraceStep, ...]
    rgba8: dict[str, tuple[int, ...]]
    killed: dict[str, bool]
    depth: dict[str, float | None]
    source: str

    def table(self) -> str:
        """The trace as a plain-text table (what ``ps14 trace`` prints)."""
        head = ["line", "instruction"] + list(self.profiles) + ([f"max |d| vs {self.profiles[0]} (1/255)"]
                                                              if len(self.profiles) > 1 else [])
        rows: list[list[str]] = []
        for st in self.steps:
            cells = [str(st.line), st.text]
            vals = []
            for p in self.profiles:
                v, raw = st.values.get(p), st.raw.get(p)
                if v is None:
                    cells.append("")
                    continue
                comps = ["xyzw".index(c) for c in st.mask]
                vals.append(np.array([v[c] for c in comps]))
                text = f"{st.register}.{st.mask}=" + " ".join(f"{v[c]:+.5f}" for c in comps)
                if raw is not None and isinstance(raw[0], int):
                    text += " [" + " ".join(f"{int(raw[c])}" for c in comps) + "]"
                cells.append(text)
            if len(self.profiles) > 1:
                cells.append(f"{max(float(np.max(np.abs(x - vals[0]))) for x in vals) * 255:.2f}" if vals else "")
            rows.append(cells)
        out = [" | ".join(["output rgba8", ""] + [str(self.rgba8[p]) + (" killed" if self.killed[p] else "")
                                                   for p in self.profiles])]
        widths = [max(len(r[i]) for r in [head] + rows) for i in range(len(head))]
        lines = [" | ".join(h.ljust(w) for h, w in zip(head, widths, strict=True)),
                 "-+-".join("-" * w for w in widths)]
        lines += [" | ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)) for r in rows]
        return "\n".join(lines + out)


def trace(program: str | Shader | Plan, profiles: Sequence[str | NumberModel] = ("r200", "ideal"),
          textures: Mapping[Any, Any] | None = None, bump: Mapping[Any, Any] | None = None,
          inputs: Mapping[str, Any] | None = None, pixel: tuple[int, int] | None = None,
          **registers: Any) -> Trace:
    """Trace one pixel through every instruction in each model.

    Parameters
    ----------
    program: listing text, a Shader or a plan.
    profiles: the models, side by side; the first is the one others are compared with.
    textures, bump: as for :func:`ps14.run`.
    inputs: image-shaped inputs ``{"t0": (h, w, k) ...}`` together with ``pixel=(x, y)``: traces that
        pixel of the image (its 2x2 quad runs, for texture derivatives).
    registers: one pixel's registers by name (``t0=(...)``, ``v0=(...)``, ``c0=(...)``, ``r1=(...)``).
    """
    p = program if isinstance(program, Plan) else plan(program)
    given = dict(inputs or {})
    consts = {k: v for k, v in registers.items() if k.lower().startswith("c")}
    temps = {k: v for k, v in registers.items() if k.lower().startswith("r")}
    given.update({k: v for k, v in registers.items() if k.lower() in INPUT_NAMES})
    names = tuple(get_model(m).name for m in profiles)
    per_model: dict[str, reference.PixelTrace] = {}
    outputs: dict[str, tuple[int, ...]] = {}
    for prof in profiles:
        model = get_model(prof)
        job = prepare(p, given, consts, textures, bump, model, temps)
        if pixel is not None:
            if len(job.shape) != 2:
                raise PS14Error("pixel=(x, y) needs image-shaped inputs (h, w, k)")
            x, y = pixel
            h, w = job.shape
            if not (0 <= x < w and 0 <= y < h):
                raise PS14Error(f"pixel ({x}, {y}) is outside the {w}x{h} image")
            target: tuple[int, ...] = (y, x)
            y0, x0 = y & ~1, x & ~1  # the 2x2 quad holding the pixel, as the engines group them
            group: list[tuple[int, ...]] = ([(y0, x0), (y0, x0 + 1), (y0 + 1, x0), (y0 + 1, x0 + 1)]
                                            if job.quads else [target])
        else:
            if job.shape != ():
                raise PS14Error("trace takes one pixel: give single values, or image inputs with pixel=(x, y)")
            target, group = (), [()]  # one pixel
        pt = reference.PixelTrace()
        states = reference.run_group(job, group, {target: pt})
        final = states[group.index(target)]
        per_model[model.name] = pt
        outputs[model.name] = tuple(int(c) for c in model.output(final.r[0])[1])
    return side_by_side(names, per_model, outputs, p.shader.program.source)


def side_by_side(names: Sequence[str], per_model: Mapping[str, reference.PixelTrace],
                 rgba8: Mapping[str, tuple[int, ...]], source: str) -> Trace:
    """One pixel's reference-engine traces in several models, lined up instruction by instruction."""
    steps = []
    for i, row in enumerate(per_model[names[0]].rows):
        vals: dict[str, tuple[float, ...] | None] = {}
        raws: dict[str, tuple[Any, ...] | None] = {}
        for name in names:
            r = per_model[name].rows[i]
            vals[name] = None if r.value is None else tuple(float(x) for x in r.value)
            raws[name] = None if r.raw is None else tuple(x.item() for x in r.raw)
        steps.append(TraceStep(row.line, row.label, row.register, row.mask, vals, raws))
    return Trace(tuple(names), tuple(steps), dict(rgba8), {n: per_model[n].killed for n in names},
                 {n: per_model[n].depth for n in names}, source)
