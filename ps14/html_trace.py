"""A self-contained HTML page of a rendered frame where clicking a pixel shows its trace.

:func:`trace_pixels` traces many pixels of one frame at once (each 2x2 quad runs once per model
with every wanted pixel of it recorded, the same run :func:`ps14.trace.trace` makes for one pixel),
and :func:`write_html` writes one HTML file holding the frame as a base64 PNG, the traces as JSON
and a small script: a click maps to the nearest traced pixel and shows its table (instruction,
the value written in each model with its fixed-point codes, and the largest difference from the
first model in 8-bit steps), as ``ps14 trace --pixel`` prints it. No external resources.

Size: a pixel's trace is about 1 KB of JSON for the chapter's listing in two models, so the page
traces every pixel of frames up to :data:`MAX_TRACED` pixels and an even grid of 2x2 quads of
larger ones (the nearest traced pixel answers a click elsewhere).
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
import struct
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ps14.diagnostics import PS14Error
from ps14.engines import reference
from ps14.machine import prepare
from ps14.models import NumberModel, get_model
from ps14.program import Plan, plan
from ps14.shader import Shader
from ps14.trace import Trace, side_by_side

#: Frames with at most this many pixels have every pixel traced (64 x 64).
MAX_TRACED = 4096
#: Page budget for the traces, and the JSON bytes a pixel takes per instruction and model
#: (measured: about 26 for the chapter's listing in r200 + ideal).
MAX_BYTES = 4_500_000
BYTES_PER_CELL = 28
#: Displayed width of the frame in CSS pixels (an integer multiple of the frame width, so every
#: pixel is a square of the same size).
DISPLAY_WIDTH = 512


def png_bytes(rgba8: NDArray[np.uint8]) -> bytes:
    """An (H, W, 4) uint8 image as PNG file bytes (8-bit RGBA, no filtering, zlib level 9)."""
    img = np.ascontiguousarray(rgba8, dtype=np.uint8)
    if img.ndim != 3 or img.shape[2] != 4:
        raise PS14Error(f"png_bytes takes (H, W, 4) uint8 pixels, got shape {img.shape}")
    h, w = img.shape[:2]
    rows = np.concatenate([np.zeros((h, 1), np.uint8), img.reshape(h, w * 4)], axis=1)

    def chunk(tag: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(rows.tobytes(), 9))
            + chunk(b"IEND", b""))


def pixel_budget(program: str | Shader | Plan, profiles: int) -> int:
    """How many pixels a page may trace to stay under :data:`MAX_BYTES` (at most :data:`MAX_TRACED`)."""
    p = program if isinstance(program, Plan) else plan(program)
    # One row per instruction (a co-issued pair is two) and one for the phase marker.
    cells = (len(p.instructions) + 1) * max(1, profiles)
    return max(4, min(MAX_TRACED, MAX_BYTES // (cells * BYTES_PER_CELL)))


def traced_pixels(width: int, height: int, max_pixels: int = MAX_TRACED) -> list[tuple[int, int]]:
    """The (x, y) pixels a page traces: all of them up to ``max_pixels``, else every pixel of an
    even grid of 2x2 quads (whole quads, since a quad's four pixels cost one run), at most
    ``max_pixels`` in all."""
    if width * height <= max_pixels:
        return [(x, y) for y in range(height) for x in range(width)]
    def lattice(n: int, ratio: float) -> list[int]:
        """About ``n * ratio`` evenly spread indices of range(n)."""
        k = max(1, math.floor(n * ratio))
        return sorted({int(round(v)) for v in np.linspace(0, n - 1, k)})

    if width % 2 == 0 and height % 2 == 0:
        qw, qh = width // 2, height // 2
        ratio = math.sqrt(max(1, max_pixels // 4) / (qw * qh))
        return [(2 * qx + dx, 2 * qy + dy) for qy in lattice(qh, ratio) for qx in lattice(qw, ratio)
                for dy in (0, 1) for dx in (0, 1)]
    ratio = math.sqrt(max_pixels / (width * height))
    return [(x, y) for y in lattice(height, ratio) for x in lattice(width, ratio)]


def trace_pixels(program: str | Shader | Plan, inputs: Mapping[str, Any], pixels: Sequence[tuple[int, int]],
                 profiles: Sequence[str | NumberModel] = ("r200", "ideal"), textures: Mapping[Any, Any] | None = None,
                 constants: Mapping[str, Any] | None = None, bump: Mapping[Any, Any] | None = None,
                 ) -> dict[tuple[int, int], Trace]:
    """Traces of many pixels of an image, as :func:`ps14.trace.trace` ``(..., inputs, pixel=(x, y))``
    gives each, computed with one run per 2x2 quad and model.

    Parameters
    ----------
    program: listing text, a Shader or a plan.
    inputs: image-shaped inputs ``{"t0": (H, W, k), ...}``.
    pixels: the (x, y) pixels to trace.
    profiles: the models; the first is the baseline of the difference column.
    textures, constants, bump: as for :func:`ps14.run`.
    """
    p = program if isinstance(program, Plan) else plan(program)
    models = [get_model(m) for m in profiles]
    names = tuple(m.name for m in models)
    per: dict[str, dict[tuple[int, int], reference.PixelTrace]] = {}
    finals: dict[str, dict[tuple[int, int], tuple[int, ...]]] = {}
    for model in models:
        job = prepare(p, inputs, constants, textures, bump, model)
        if len(job.shape) != 2:
            raise PS14Error("trace_pixels needs image-shaped inputs (H, W, k)")
        h, w = job.shape
        groups: dict[tuple[int, int], list[tuple[int, int]]] = {}
        for x, y in pixels:
            if not (0 <= x < w and 0 <= y < h):
                raise PS14Error(f"pixel ({x}, {y}) is outside the {w}x{h} image")
            key = (y & ~1, x & ~1) if job.quads else (y, x)
            groups.setdefault(key, []).append((y, x))
        traces: dict[tuple[int, int], reference.PixelTrace] = {}
        outs: dict[tuple[int, int], tuple[int, ...]] = {}
        for (y0, x0), wanted in groups.items():
            group: list[tuple[int, ...]] = ([(y0, x0), (y0, x0 + 1), (y0 + 1, x0), (y0 + 1, x0 + 1)]
                                            if job.quads else [(y0, x0)])
            pts = {idx: reference.PixelTrace() for idx in wanted}
            states = reference.run_group(job, group, pts)  # type: ignore[arg-type]
            for idx in wanted:
                traces[(idx[1], idx[0])] = pts[idx]
                final = states[group.index(idx)]
                outs[(idx[1], idx[0])] = tuple(int(c) for c in model.output(final.r[0])[1])
        per[model.name] = traces
        finals[model.name] = outs
    source = p.shader.program.source
    out = {xy: side_by_side(names, {n: per[n][xy] for n in names}, {n: finals[n][xy] for n in names}, source)
           for xy in pixels}
    return out


#: Values are stored as integers in units of 1e-5, the 5 decimals the table shows (about a quarter
#: smaller than decimal fractions in JSON).
VALUE_UNIT = 100000


def _num(v: float) -> int:
    """A value in units of 1e-5, rounded as ``f"{v:.5f}"`` rounds (the digits the text table prints)."""
    return int(round(float(f"{v:.5f}") * VALUE_UNIT))


def _signed(v: float) -> int | float:
    """:func:`_num`, but a value that prints as -0.00000 stays a negative zero (JSON -0.0)."""
    n = _num(v)
    return -0.0 if n == 0 and f"{v:+.5f}".startswith("-") else n


def trace_json(traces: Mapping[tuple[int, int], Trace], shaded: NDArray[np.bool_] | None = None) -> dict[str, Any]:
    """The page's data: the steps once (they are the same for every pixel of a program) and per
    pixel ``[x, y, shaded, rgba8 per model, killed per model, cells]`` where ``cells[step][model]``
    is null or ``[values of the written components]`` (integers in units of 1e-5, keeping the sign of
    a negative zero as -0.0) plus ``[codes]`` for fixed-point models."""
    items = list(traces.items())
    if not items:
        raise PS14Error("no pixels traced")
    profiles = list(items[0][1].profiles)
    head = items[0][1].steps
    steps = [[st.line, st.text, st.register, st.mask] for st in head]
    pixels = []
    for (x, y), tr in items:
        if len(tr.steps) != len(head):
            raise PS14Error("traces of one program have different steps")
        cells = []
        for st in tr.steps:
            comps = ["xyzw".index(c) for c in st.mask]
            row: list[Any] = []
            for prof in profiles:
                v, raw = st.values.get(prof), st.raw.get(prof)
                if v is None:
                    row.append(None)
                    continue
                cell: list[Any] = [[_signed(v[c]) for c in comps]]
                if raw is not None and isinstance(raw[0], int):
                    cell.append([int(raw[c]) for c in comps])
                row.append(cell)
            cells.append(row)
        on = bool(shaded[y, x]) if shaded is not None else True
        pixels.append([x, y, int(on), [list(tr.rgba8[p]) for p in profiles],
                       [int(tr.killed[p]) for p in profiles], cells])
    return {"profiles": profiles, "steps": steps, "pixels": pixels}


_PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>ps14 trace: {title}</title>
<style>
body {{ font: 14px/1.4 system-ui, sans-serif; margin: 16px; background: #1b1c20; color: #ddd; }}
h1 {{ font-size: 16px; font-weight: 600; }}
#frame {{ position: relative; display: inline-block; cursor: crosshair; }}
#frame img {{ display: block; image-rendering: pixelated; width: {disp_w}px; height: {disp_h}px; }}
#marker {{ position: absolute; border: 1px solid #ff0; box-shadow: 0 0 0 1px #000; pointer-events: none;
  display: none; }}
#info {{ margin: 8px 0; }}
table {{ border-collapse: collapse; font: 12px/1.3 ui-monospace, monospace; margin-top: 6px; }}
th, td {{ border: 1px solid #444; padding: 2px 6px; text-align: left; white-space: pre; }}
th {{ background: #2a2c33; }}
td.d {{ text-align: right; }} td.hot {{ color: #ff8a65; }}
</style></head><body>
<h1>{title}</h1>
<div>{subtitle}</div>
<div id="frame"><img id="image" alt="rendered frame" src="data:image/png;base64,{png}"><div id="marker"></div></div>
<div id="info">Click a pixel to see every instruction's result there, per number model.</div>
<div id="trace"></div>
<script id="data" type="application/json">{data}</script>
<script>
(function () {{
  "use strict";
  var W = {width}, H = {height};
  var D = JSON.parse(document.getElementById("data").textContent);
  var img = document.getElementById("image"), marker = document.getElementById("marker");
  // Values are integers in units of 1e-5 (a negative zero is -0): print them as "+0.50195".
  function fmt(q) {{
    var neg = q < 0 || Object.is(q, -0), a = String(Math.abs(q));
    while (a.length < 6) a = "0" + a;
    return (neg ? "-" : "+") + a.slice(0, -5) + "." + a.slice(-5);
  }}
  function esc(s) {{ return String(s).replace(/[&<>]/g, function (c) {{
    return {{"&": "&amp;", "<": "&lt;", ">": "&gt;"}}[c]; }}); }}
  function nearest(x, y) {{
    var best = null, bd = Infinity;
    for (var i = 0; i < D.pixels.length; i++) {{
      var p = D.pixels[i], d = (p[0] - x) * (p[0] - x) + (p[1] - y) * (p[1] - y);
      if (d < bd) {{ bd = d; best = p; }}
    }}
    return best;
  }}
  function show(p) {{
    var prof = D.profiles, n = prof.length;
    var s = W > 0 ? img.clientWidth / W : 1;
    marker.style.display = "block";
    marker.style.left = (p[0] * s - 1) + "px"; marker.style.top = (p[1] * s - 1) + "px";
    marker.style.width = Math.max(s, 2) + "px"; marker.style.height = Math.max(s, 2) + "px";
    var out = [];
    out.push("<div id=\\"pixel\\">pixel (" + p[0] + ", " + p[1] + ")" + (p[2] ? "" : " (background: the frame " +
             "shows the scene's background here; the listing still ran)") + "</div>");
    out.push("<table><tr><th>line</th><th>instruction</th>");
    for (var k = 0; k < n; k++) out.push("<th>" + esc(prof[k]) + "</th>");
    if (n > 1) out.push("<th>max |d| vs " + esc(prof[0]) + " (1/255)</th>");
    out.push("</tr>");
    for (var i = 0; i < D.steps.length; i++) {{
      var st = D.steps[i], cells = p[5][i], first = null, worst = null;
      out.push("<tr><td>" + st[0] + "</td><td>" + esc(st[1]) + "</td>");
      for (var k = 0; k < n; k++) {{
        var c = cells[k];
        if (!c) {{ out.push("<td></td>"); continue; }}
        var text = st[2] + "." + st[3] + "=" + c[0].map(fmt).join(" ");
        if (c.length > 1) text += " [" + c[1].join(" ") + "]";
        out.push("<td>" + esc(text) + "</td>");
        if (first === null) first = c[0];
        for (var j = 0; j < c[0].length; j++) {{
          var d = Math.abs(c[0][j] - first[j]) / 1e5;
          worst = worst === null ? d : Math.max(worst, d);
        }}
      }}
      if (n > 1) out.push("<td class=\\"d" + (worst * 255 >= 1 ? " hot" : "") + "\\">" +
                          (worst === null ? "" : (worst * 255).toFixed(2)) + "</td>");
      out.push("</tr>");
    }}
    out.push("<tr><td>output</td><td>rgba8</td>");
    for (var k = 0; k < n; k++) out.push("<td>(" + p[3][k].join(", ") + ")" + (p[4][k] ? " killed" : "") + "</td>");
    if (n > 1) out.push("<td></td>");
    out.push("</tr></table>");
    document.getElementById("trace").innerHTML = out.join("");
  }}
  img.addEventListener("click", function (e) {{
    var r = img.getBoundingClientRect();
    var x = Math.min(W - 1, Math.max(0, Math.floor((e.clientX - r.left) / r.width * W)));
    var y = Math.min(H - 1, Math.max(0, Math.floor((e.clientY - r.top) / r.height * H)));
    var p = nearest(x, y);
    if (p) {{
      document.getElementById("info").textContent = "clicked (" + x + ", " + y + "); nearest traced pixel (" +
        p[0] + ", " + p[1] + ") of " + D.pixels.length + " traced";
      show(p);
    }}
  }});
}})();
</script></body></html>
"""


@dataclass(frozen=True)
class Page:
    """What :func:`build_html` made: the text and how many pixels it traced."""

    text: str
    traced: int


def build_html(rgba8: NDArray[np.uint8], traces: Mapping[tuple[int, int], Trace], title: str, subtitle: str = "",
               shaded: NDArray[np.bool_] | None = None) -> Page:
    """The page's HTML text for a frame (H, W, 4 uint8) and the traces of some of its pixels."""
    h, w = rgba8.shape[:2]
    scale = max(1, DISPLAY_WIDTH // w)
    data = json.dumps(trace_json(traces, shaded), separators=(",", ":"))
    # "</" inside the JSON would end the script element early; "<\/" means the same in JSON.
    data = data.replace("</", "<\\/")
    text = _PAGE.format(title=html.escape(title), subtitle=html.escape(subtitle), width=w, height=h,
                        disp_w=w * scale, disp_h=h * scale, png=base64.b64encode(png_bytes(rgba8)).decode("ascii"),
                        data=data)
    return Page(text, len(traces))


def write_html(path: str | os.PathLike[str], page: Page) -> None:
    """Write the page atomically (a failure leaves no partial file)."""
    from ps14.textures.io import atomic_output

    name = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(name))
    os.makedirs(folder, exist_ok=True)
    with atomic_output(name) as tmp, open(tmp, "w", encoding="utf-8") as fh:
        fh.write(page.text)


__all__ = ["DISPLAY_WIDTH", "MAX_BYTES", "MAX_TRACED", "Page", "build_html", "pixel_budget", "png_bytes",
           "trace_json", "trace_pixels", "traced_pixels", "write_html"]
