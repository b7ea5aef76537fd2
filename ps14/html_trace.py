"""A self-contained HTML page of a rendered frame where every pixel's trace is one click away.

:func:`frame_trace` runs the reference engine once per model over the whole frame (one state of
(h, w) arrays, :func:`ps14.engines.reference.run_group`; texld samples the image layout, whose LOD
rule is the per-quad one) and keeps, per model and instruction, what :func:`ps14.tracing.trace`
shows for one pixel: the value (codes for the s3.12 models, floats to 1e-5 otherwise), ``err``
against ``ideal`` and the instruction's ``own`` error (docs/models.md), both in 8-bit steps.

:func:`build_html` packs them as integer planes (:func:`pack`: later models as residuals from the
first, smooth planes differenced along the pixels, bytes grouped by significance, deflated, base64;
the chapter's listing at 128x128 makes a page of 1.7 MB in r200 and ideal, 2.4 MB with swiftshader
too) with the frame and a heat map of where the models' bytes differ, as PNGs. The page's script
inflates the planes in the browser (``DecompressionStream``) and builds the table of a clicked
pixel; clicking a row lights the instruction's line in the listing shown beside the table. No
external resources.
"""

from __future__ import annotations

import base64
import html
import json
import os
import struct
import zlib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ps14 import progress
from ps14.diagnostics import PS14Error
from ps14.engines import reference
from ps14.machine import prepare
from ps14.models import NumberModel, get_model
from ps14.program import Plan, plan
from ps14.shader import Shader
from ps14.tracing import IDEAL, as_written, input_value, inputs_read, own_values

#: Frames of at most this many pixels can be traced (256 x 256): every pixel is.
MAX_PIXELS = 256 * 256
#: Displayed width of the frame and of the heat map in CSS pixels (both fit a 768-pixel-high screen).
DISPLAY_WIDTH = 300
#: Float values are stored in units of 1e-5 (the 5 decimals the table shows), err and own in
#: units of 1/100 of an 8-bit step.
VALUE_UNIT = 100000
STEP_UNIT = 100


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


@dataclass(frozen=True)
class FrameStep:
    """One instruction of a frame trace, per model (arrays over the frame's pixels).

    Attributes
    ----------
    line, text, register, mask: the instruction as written and its destination (``register``
        None for steps that write nothing, e.g. the phase marker); the c#/v# inputs the program
        reads come first, as ``c0 (given)`` steps of line 0 (their conversion into each model).
    values: per model the written components, (h, w, k) float64 (``ideal``'s too, always).
    codes: per fixed-point model the integer codes of them, (h, w, k) int64.
    error, own: per model (h, w) float64 in 8-bit steps (NaN where not defined), as
        :class:`ps14.tracing.Row`.
    """

    line: int
    text: str
    register: str | None
    mask: str
    values: dict[str, NDArray[np.float64]]
    codes: dict[str, NDArray[np.int64]]
    error: dict[str, NDArray[np.float64]]
    own: dict[str, NDArray[np.float64]]


@dataclass(frozen=True)
class FrameTrace:
    """Every pixel's trace of a frame: the steps, and per model the bytes and killed pixels."""

    profiles: tuple[str, ...]
    steps: tuple[FrameStep, ...]
    rgba8: dict[str, NDArray[np.uint8]]
    killed: dict[str, NDArray[np.bool_]]
    source: str
    models: tuple[NumberModel, ...] = ()


def _largest(d: NDArray[np.float64]) -> NDArray[np.float64]:
    """Per pixel the component of ``d`` (.., k) with the largest magnitude, times 255."""
    k = np.argmax(np.abs(d), axis=-1)[..., None]
    return np.take_along_axis(d, k, axis=-1)[..., 0] * 255.0


def frame_trace(program: str | Shader | Plan, inputs: Mapping[str, Any],
                profiles: Sequence[str | NumberModel] = ("r200", "ideal"), textures: Mapping[Any, Any] | None = None,
                constants: Mapping[str, Any] | None = None, bump: Mapping[Any, Any] | None = None) -> FrameTrace:
    """Trace every pixel of an image (inputs ``{"t0": (H, W, k), ...}``) in each model.

    The per-pixel results equal :func:`ps14.tracing.trace` ``(..., inputs, pixel=(x, y))``'s rows
    (``tests/test_html_trace.py`` checks it).
    """
    p = program if isinstance(program, Plan) else plan(program)
    models = [get_model(m) for m in profiles]
    if not models:
        raise PS14Error("frame_trace needs at least one number model")
    names = tuple(m.name for m in models)
    runs = list(models)
    if IDEAL not in names:
        runs.append(get_model(IDEAL))
    ideal_vals: list[NDArray[np.float64] | None] = []
    per: dict[str, Any] = {}
    order = [m for m in runs if m.name == IDEAL] + [m for m in runs if m.name != IDEAL]
    jobs = [prepare(p, inputs, constants, textures, bump, model) for model in order]
    shape = jobs[0].shape
    if len(shape) != 2:
        raise PS14Error("frame_trace needs image-shaped inputs (H, W, k)")
    if shape[0] * shape[1] > MAX_PIXELS:
        raise PS14Error(f"an HTML trace holds at most {MAX_PIXELS} pixels (256x256); the frame is "
                        f"{shape[1]}x{shape[0]}")
    hide = shape[0] * shape[1] < progress.MIN_PIXELS
    for model, job in progress.each(zip(order, jobs, strict=True), len(order), "HTML trace: models", "model",
                                    hide=hide):
        pt = reference.PixelTrace()
        state = reference.run_group(job, [()], {(): pt}, probe=False)[0]
        vals: list[NDArray[np.float64] | None] = []
        codes: list[NDArray[Any] | None] = []
        errs: list[NDArray[np.float64] | None] = []
        owns: list[NDArray[np.float64] | None] = []
        for i, row in enumerate(pt.rows):
            ins = row.instr
            if row.value is None or ins is None or ins.dest is None:
                vals.append(None)
                codes.append(None)
                errs.append(None)
                owns.append(None)
                if model.name == IDEAL:
                    ideal_vals.append(None)
                continue
            comps = list(ins.dest.components)
            v = np.asarray(row.value)[..., comps]
            if model.name == IDEAL:
                ideal_vals.append(v)
            ref = ideal_vals[i]
            vals.append(v)
            codes.append(np.asarray(row.raw)[..., comps] if model.kind == "fixed" else None)
            errs.append(None if ref is None else _largest(v - ref))
            exact = own_values(model, job, row)
            owns.append(None if exact is None else _largest(v[..., :exact.shape[-1]] - exact))
            row.before = None  # the frame's registers per step are large; the planes above suffice
        per[model.name] = (pt, vals, codes, errs, owns, model.output(state.r[0])[1], np.asarray(state.killed), job)
    first = per[names[0]][0]
    steps = []
    shape = per[names[0]][7].shape
    for name in inputs_read(first):
        # The c#/v# registers as each model converted them: own (= err) is the conversion's error.
        vals_in: dict[str, NDArray[np.float64]] = {}
        codes_in: dict[str, NDArray[np.int64]] = {}
        for n in (*names, IDEAL):
            if n not in per or n in vals_in:
                continue
            raw = input_value(per[n][7], per[n][0], name)
            if raw is None:
                continue
            vals_in[n] = np.broadcast_to(per[n][7].model.to_float(raw), shape + (4,))
            if per[n][7].model.kind == "fixed":
                codes_in[n] = np.broadcast_to(np.asarray(raw, dtype=np.int64), shape + (4,))
        if IDEAL not in vals_in:
            continue
        diffs = {n: _largest(v - vals_in[IDEAL]) for n, v in vals_in.items() if n in names}
        given = "given" if name[0] == "v" or int(name[1]) not in p.defines else "def"
        steps.append(FrameStep(0, f"{name} ({given})", name, "xyzw", vals_in, codes_in, diffs, dict(diffs)))
    for i, base in enumerate(first.rows):
        ins = base.instr
        text, dest = as_written(ins) if ins is not None else ("phase", None)
        mask = ins.dest.mask if ins is not None and ins.dest is not None and base.value is not None else ""
        steps.append(FrameStep(base.line, text, dest if mask else None, mask,
                               {n: per[n][1][i] for n in (*names, IDEAL) if n in per and per[n][1][i] is not None},
                               {n: per[n][2][i] for n in names if per[n][2][i] is not None},
                               {n: per[n][3][i] for n in names if per[n][3][i] is not None},
                               {n: per[n][4][i] for n in names if per[n][4][i] is not None}))
    rgba8 = {n: np.asarray(per[n][5], dtype=np.uint8) for n in names}
    killed = {n: np.broadcast_to(per[n][6], rgba8[n].shape[:2]).copy() for n in names}
    for n in names:
        rgba8[n][killed[n]] = 0
    return FrameTrace(names, tuple(steps), rgba8, killed, p.shader.program.source, tuple(models))


# -- the page's data ---------------------------------------------------------------------------------

def heat(ft: FrameTrace) -> NDArray[np.int64]:
    """Per pixel the largest difference of any model's bytes from the first model's, in 8-bit steps."""
    base = ft.rgba8[ft.profiles[0]].astype(np.int64)
    out = np.zeros(base.shape[:2], dtype=np.int64)
    for n in ft.profiles[1:]:
        out = np.maximum(out, np.abs(ft.rgba8[n].astype(np.int64) - base).max(axis=-1))
    return out


#: Colours of the heat map by difference (0, 1, 2, 3-4, 5-8, 9+ steps) and their labels.
HEAT_COLOURS = ((24, 26, 31), (40, 90, 160), (60, 170, 110), (230, 200, 60), (240, 120, 40), (230, 40, 60))
HEAT_LABELS = ("0", "1", "2", "3-4", "5-8", "9+")


def heat_image(diff: NDArray[np.int64]) -> NDArray[np.uint8]:
    """The heat map as (H, W, 4) RGBA bytes (:data:`HEAT_COLOURS`)."""
    level = np.select([diff == 0, diff == 1, diff == 2, diff <= 4, diff <= 8], [0, 1, 2, 3, 4], 5)
    img = np.zeros(diff.shape + (4,), dtype=np.uint8)
    img[..., :3] = np.asarray(HEAT_COLOURS, dtype=np.uint8)[level]
    img[..., 3] = 255
    return img


def _units(x: NDArray[np.float64], unit: int) -> NDArray[np.int64]:
    y = np.nan_to_num(np.asarray(x, dtype=np.float64) * unit, nan=-(2.0 ** 31), posinf=2.0 ** 31 - 1,
                      neginf=-(2.0 ** 31) + 1)
    return np.clip(np.rint(y), -(2 ** 31) + 1, 2 ** 31 - 1).astype(np.int64)


#: zlib level of the page's blob. Level 9 makes the chapter's 128x128 page about 8 % smaller than
#: level 6 but takes about 15 times as long on these byte planes (long runs of equal bytes make its
#: lazy matching search far), and the page is written while the user waits.
BLOB_LEVEL = 6
#: zlib level of the per-plane trial that chooses a plane's form: only the two sizes' order matters.
TRIAL_LEVEL = 1


def _deflated(q: NDArray[np.int64]) -> int:
    """The size of one plane as the blob stores it (bytes grouped by significance), deflated at
    :data:`TRIAL_LEVEL`."""
    return len(zlib.compress(np.asarray(q, dtype="<i4").view(np.uint8).reshape(-1, 4).T.tobytes(), TRIAL_LEVEL))


def predict(base: NDArray[np.int64], unit: int, base_unit: int) -> NDArray[np.int64]:
    """A plane's prediction from the first model's value in the same step: that value in this
    plane's unit, ``floor(base * unit / base_unit + 1/2)`` (the page computes the same)."""
    return np.floor(base.astype(np.float64) * unit / base_unit + 0.5).astype(np.int64)


def get_model_named(ft: FrameTrace, name: str) -> NumberModel:
    """The model of a frame trace by its name."""
    return ft.models[ft.profiles.index(name)]


def pack(ft: FrameTrace, shaded: NDArray[np.bool_] | None = None) -> dict[str, Any]:
    """The page's data: the steps once and every per-pixel plane in one deflated blob.

    ``planes`` lists, in blob order, ``[step, model, kind, components, unit, fixed]`` with kind ``v``
    (values: codes for fixed models, unit their 1.0; floats in units of 1e-5; ``ideal``'s always, the
    page computes ``err`` from them) or ``o`` (own) in 1/100 steps; then per model ``rgba8`` and
    ``killed``, and ``shaded``. ``consts[k]`` is the value of plane k where it holds one value
    (the blob leaves it out), else null. Each plane is H*W int32
    in row-major order; ``refs[k]`` is the plane that plane k is a residual from (its value is the
    residual plus :func:`predict` of that plane's value) or -1; kept planes with ``smooth`` set are
    differenced (x[i] - x[i-1]), whichever form deflates smaller in a quick trial; the blob holds
    byte 0 of every value, then byte 1, 2, 3 (little endian), deflated (zlib) and base64.
    """
    h, w = ft.rgba8[ft.profiles[0]].shape[:2]
    planes: list[NDArray[np.int64]] = []
    layout: list[list[Any]] = []
    refs: list[int] = []  # per plane the plane it is predicted from, or -1
    pred_of: list[NDArray[np.int64]] = []  # per plane the prediction subtracted from it
    base: dict[int, tuple[int, int, int]] = {}  # step -> (first plane, components, unit) of its first model


    def add(q: NDArray[np.int64]) -> None:
        planes.append(q)
        refs.append(-1)
        pred_of.append(np.zeros_like(q))

    shown = list(ft.profiles) + ([] if IDEAL in ft.profiles else [IDEAL])
    for i, st in enumerate(ft.steps):
        for n in shown:
            if n not in st.values:
                continue
            fixed = n in st.codes
            v = st.codes[n] if fixed else _units(st.values[n], VALUE_UNIT)
            scale = int(getattr(get_model_named(ft, n), "one", 4096)) if fixed else VALUE_UNIT
            first = base.get(i)
            for c in range(v.shape[-1]):
                q = np.asarray(v[..., c], dtype=np.int64).reshape(-1)
                if first is not None and first[1] == v.shape[-1]:
                    # Stored as the difference from the first model's value in this unit (small).
                    q = q - predict(planes[first[0] + c] + pred_of[first[0] + c], scale, first[2])
                    pred_of.append(predict(planes[first[0] + c] + pred_of[first[0] + c], scale, first[2]))
                    refs.append(first[0] + c)
                else:
                    pred_of.append(np.zeros_like(q))
                    refs.append(-1)
                planes.append(q)
            if first is None:
                base[i] = (len(planes) - v.shape[-1], v.shape[-1], scale)
            layout.append([i, n, "v", v.shape[-1], scale, int(fixed)])
            if n in st.own:
                add(_units(st.own[n], STEP_UNIT).reshape(-1))
                layout.append([i, n, "o", 1, STEP_UNIT, 0])
    for n in ft.profiles:
        for c in range(4):
            add(ft.rgba8[n][..., c].astype(np.int64).reshape(-1))
        layout.append([-1, n, "rgba8", 4, 1, 0])
        add(ft.killed[n].astype(np.int64).reshape(-1))
        layout.append([-1, n, "killed", 1, 1, 0])
    add((np.ones((h, w), bool) if shaded is None else shaded).astype(np.int64).reshape(-1))
    layout.append([-1, "", "shaded", 1, 1, 0])
    # A plane that holds one value (an ideal own error, a constant register) is stored as that value.
    consts: list[int | None] = [int(q[0]) if np.all(q == q[0]) else None for q in planes]
    kept = [q for q, c in zip(planes, consts, strict=True) if c is None] or [np.zeros(h * w, dtype=np.int64)]
    stack = np.stack(kept)
    # Each plane is stored as it is or differenced along the pixels, whichever deflates smaller
    # (smooth values shrink when differenced; residuals and own errors are noise and would grow).
    diffed = np.diff(stack, axis=1, prepend=0)
    with progress.bar(len(kept) + 1, "HTML trace: packing", "plane", hide=h * w < progress.MIN_PIXELS) as bar:
        smooth = np.zeros(len(kept), dtype=bool)
        for k, (q, d) in enumerate(zip(stack, diffed, strict=True)):
            smooth[k] = _deflated(d) < _deflated(q)
            bar.update(1)
        delta = np.where(smooth[:, None], diffed, stack).astype("<i4")
        shuffled = delta.view(np.uint8).reshape(-1, 4).T.copy()
        blob = base64.b64encode(zlib.compress(shuffled.tobytes(), BLOB_LEVEL)).decode("ascii")
        bar.update(1)
    steps = [[st.line, st.text, st.register, st.mask] for st in ft.steps]
    return {"w": w, "h": h, "profiles": list(ft.profiles), "ideal": IDEAL, "steps": steps, "planes": layout,
            "consts": consts, "refs": refs, "smooth": [int(x) for x in smooth], "count": len(kept), "blob": blob}


_PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>ps14 trace: {title}</title>
<style>
body {{ font: 13px/1.35 system-ui, sans-serif; margin: 10px; background: #1b1c20; color: #ddd; }}
h1 {{ font-size: 15px; font-weight: 600; margin: 0 0 4px; }}
#page {{ display: flex; gap: 12px; align-items: flex-start; max-width: 1380px; }}
#left {{ flex: 0 0 {disp_w}px; }}
.pic {{ position: relative; cursor: crosshair; width: {disp_w}px; height: {disp_h}px; margin-bottom: 6px; }}
.pic img {{ display: block; image-rendering: pixelated; width: {disp_w}px; height: {disp_h}px; }}
.marker {{ position: absolute; border: 1px solid #ff0; box-shadow: 0 0 0 1px #000; pointer-events: none;
  display: none; }}
#keys span {{ display: inline-block; padding: 0 4px; margin-right: 2px; color: #000; }}
#src {{ flex: 0 0 240px; margin: 0; font: 11px/1.45 ui-monospace, monospace; max-height: calc(100vh - 60px);
  overflow: auto; background: #24262c; padding: 4px; }}
#src div {{ white-space: pre; }} #src div.lit {{ background: #665c00; color: #fff; }}
#right {{ flex: 1 1 auto; min-width: 0; max-height: calc(100vh - 60px); overflow: auto; }}
table {{ border-collapse: collapse; font: 11px/1.3 ui-monospace, monospace; }}
th, td {{ border: 1px solid #444; padding: 1px 4px; text-align: left; white-space: pre; }}
th {{ background: #2a2c33; }} td.n {{ text-align: right; }} td.hot {{ color: #ff8a65; }}
span.codes {{ color: #9aa; }}
tr.step {{ cursor: pointer; }} tr.step.sel td {{ background: #3a3520; }}
</style></head><body>
<h1>{title}</h1>
<div>{subtitle}</div>
<div id="page">
<div id="left">
<div class="pic" id="framebox"><img id="image" alt="rendered frame" src="data:image/png;base64,{png}">
<div class="marker" id="m1"></div></div>
<div>where the models' bytes differ from {first} (8-bit steps):</div>
<div class="pic" id="heatbox"><img id="heat" alt="heat map of model differences" src="data:image/png;base64,{heat}">
<div class="marker" id="m2"></div></div>
<div id="keys">{keys}</div>
<div id="info">Click a pixel of the frame or of the heat map.</div>
</div>
<pre id="src">{listing}</pre>
<div id="right"><div id="trace"></div></div>
</div>
<script id="data" type="application/json">{data}</script>
<script>
(function () {{
  "use strict";
  var D = JSON.parse(document.getElementById("data").textContent);
  var W = D.w, H = D.h, N = W * H, P = null;
  function inflate(b64) {{
    var bin = atob(b64), bytes = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    var ds = new DecompressionStream("deflate");
    return new Response(new Blob([bytes]).stream().pipeThrough(ds)).arrayBuffer();
  }}
  var ready = inflate(D.blob).then(function (buf) {{
    var b = new Uint8Array(buf), n = D.count * N, out = new Int32Array(n);
    for (var i = 0; i < n; i++) out[i] = b[i] | (b[n + i] << 8) | (b[2 * n + i] << 16) | (b[3 * n + i] << 24);
    for (var p = 0; p < D.count; p++) {{
      if (!D.smooth[p]) continue;
      for (var j = 1; j < N; j++) out[p * N + j] += out[p * N + j - 1];
    }}
    P = {{}};
    var k = 0;
    D.planes.forEach(function (e) {{ P[e[0] + "|" + e[1] + "|" + e[2]] = [k, e[3], e[4], e[5]]; k += e[3]; }});
    // Plane k's row in the inflated data, or null for a plane of one value (D.consts[k]).
    var row = [], r = 0;
    D.consts.forEach(function (c) {{ row.push(c === null ? r++ : null); }});
    P.row = row;
    P.unit = [];
    D.planes.forEach(function (e) {{ for (var c = 0; c < e[3]; c++) P.unit.push(e[4]); }});
    P.data = out;
    document.body.setAttribute("data-ready", "1");
  }});
  // Plane k at pixel idx: its stored residual plus the prediction from the plane it refers to.
  function value(k, idx) {{
    var at = P.row[k], q = at === null ? D.consts[k] : P.data[at * N + idx], b = D.refs[k];
    if (b < 0) return q;
    return q + Math.floor(value(b, idx) * P.unit[k] / P.unit[b] + 0.5);
  }}
  function get(step, model, kind, idx) {{
    var e = P[step + "|" + model + "|" + kind];
    if (!e) return null;
    var r = [];
    for (var c = 0; c < e[1]; c++) r.push(value(e[0] + c, idx));
    return [r, e[2], e[3]];
  }}
  // A value in units of 1/unit as "+0.50195" (codes / 4096 for the s3.12 models, 1e-5 units otherwise).
  function fmt(q, unit) {{ return (q < 0 ? "-" : "+") + (Math.abs(q) / unit).toFixed(5); }}
  function steps8(q) {{ return q === null ? "" : (Math.abs(q[0][0]) < 1 ? "+0.00" :
    (q[0][0] < 0 ? "-" : "+") + (Math.abs(q[0][0]) / q[1]).toFixed(2)); }}
  function esc(s) {{ return String(s).replace(/[&<>]/g, function (c) {{
    return {{"&": "&amp;", "<": "&lt;", ">": "&gt;"}}[c]; }}); }}
  function light(line) {{
    var rows = document.querySelectorAll("#src div");
    for (var i = 0; i < rows.length; i++) rows[i].classList.toggle("lit", +rows[i].dataset.line === line);
    var lit = document.querySelector("#src div.lit");
    if (lit) lit.scrollIntoView({{block: "nearest"}});
  }}
  function show(x, y) {{
    var idx = y * W + x, prof = D.profiles;
    ["m1", "m2"].forEach(function (id) {{
      var m = document.getElementById(id), s = {disp_w} / W;
      m.style.display = "block"; m.style.left = (x * s - 1) + "px"; m.style.top = (y * s - 1) + "px";
      m.style.width = Math.max(s, 2) + "px"; m.style.height = Math.max(s, 2) + "px";
    }});
    var shaded = get(-1, "", "shaded", idx)[0][0];
    var out = ["<div id=\\"pixel\\">pixel (" + x + ", " + y + ")" + (shaded ? "" :
      " (background: the frame shows the scene's background here; the listing still ran)") + "</div>"];
    out.push("<table><tr><th>line</th><th>instruction</th><th>model</th><th>value<br>[codes]</th>" +
             "<th>err</th><th>own</th></tr>");
    D.steps.forEach(function (st, i) {{
      prof.forEach(function (m, k) {{
        var v = get(i, m, "v", idx), o = get(i, m, "o", idx), id = get(i, D.ideal, "v", idx), e = null;
        if (v && id) {{  // err: the component with the largest |value - ideal|, in 1/100 steps
          var best = 0;
          for (var c = 0; c < v[0].length; c++) {{
            var d = (v[0][c] / v[1] - id[0][c] / id[1]) * 25500;
            if (Math.abs(d) > Math.abs(best)) best = d;
          }}
          e = [[Math.round(best)], 100];
        }}
        var val = "", codes = "";
        if (v) {{
          val = v[0].map(function (q) {{ return fmt(q, v[1]); }}).join(" ");
          if (v[2]) codes = "[" + v[0].join(" ") + "]";
        }}
        var hot = e && Math.abs(e[0][0]) >= e[1];
        out.push("<tr class=\\"step\\" data-line=\\"" + st[0] + "\\" data-step=\\"" + i + "\\">" +
                 "<td class=\\"n\\">" + (k === 0 && st[0] ? st[0] : "") + "</td><td>" + (k === 0 ? esc(st[1]) : "") +
                 "</td><td>" + esc(m) + "</td><td>" + (v ? esc(val) : "") +
                 (codes ? "<br><span class=\\"codes\\">" + codes + "</span>" : "") +
                 "</td><td class=\\"n" + (hot ? " hot" : "") + "\\">" + steps8(e) + "</td><td class=\\"n\\">" +
                 steps8(o) + "</td></tr>");
      }});
    }});
    prof.forEach(function (m, k) {{
      var c = get(-1, m, "rgba8", idx)[0], kd = get(-1, m, "killed", idx)[0][0];
      out.push("<tr><td></td><td>" + (k === 0 ? "output rgba8" : "") + "</td><td>" + esc(m) + "</td><td>(" +
               c.join(", ") + ")" + (kd ? " killed" : "") + "</td><td></td><td></td></tr>");
    }});
    out.push("</table>");
    var box = document.getElementById("trace");
    box.innerHTML = out.join("");
    var rows = box.querySelectorAll("tr.step");
    for (var r = 0; r < rows.length; r++) rows[r].addEventListener("click", function () {{
      var all = box.querySelectorAll("tr.step");
      for (var q = 0; q < all.length; q++) all[q].classList.toggle("sel", all[q].dataset.step === this.dataset.step);
      light(+this.dataset.line);
    }});
  }}
  function pick(img) {{
    img.addEventListener("click", function (ev) {{
      var r = img.getBoundingClientRect();
      var x = Math.min(W - 1, Math.max(0, Math.floor((ev.clientX - r.left) / r.width * W)));
      var y = Math.min(H - 1, Math.max(0, Math.floor((ev.clientY - r.top) / r.height * H)));
      ready.then(function () {{
        document.getElementById("info").textContent = "clicked (" + x + ", " + y + ") on the " + img.alt;
        show(x, y);
      }});
    }});
  }}
  pick(document.getElementById("image"));
  pick(document.getElementById("heat"));
}})();
</script></body></html>
"""


@dataclass(frozen=True)
class Page:
    """What :func:`build_html` made: the text and how many pixels it traced."""

    text: str
    traced: int


def build_html(ft: FrameTrace, title: str, subtitle: str = "", shaded: NDArray[np.bool_] | None = None,
               image: NDArray[np.uint8] | None = None) -> Page:
    """The page's HTML text for a frame trace. The image shown is ``image`` (H, W, 4 bytes, e.g. a
    render composited over its background) or the first model's output."""
    first = ft.profiles[0]
    rgba8 = ft.rgba8[first] if image is None else np.asarray(image, dtype=np.uint8)
    h, w = rgba8.shape[:2]
    disp_w = DISPLAY_WIDTH
    disp_h = max(1, round(DISPLAY_WIDTH * h / w))
    data = json.dumps(pack(ft, shaded), separators=(",", ":")).replace("</", "<\\/")
    listing = "".join(f'<div data-line="{i}">{i:>3}  {html.escape(text)}</div>'
                      for i, text in enumerate(ft.source.splitlines(), start=1))
    keys = "".join(f'<span style="background: rgb{c}; color: {"#ddd" if i < 2 else "#000"}">{lab}</span>'
                   for i, (c, lab) in enumerate(zip(HEAT_COLOURS, HEAT_LABELS, strict=True)))
    diff = heat(ft)
    text = _PAGE.format(title=html.escape(title), subtitle=html.escape(subtitle), disp_w=disp_w, disp_h=disp_h,
                        png=base64.b64encode(png_bytes(rgba8)).decode("ascii"),
                        heat=base64.b64encode(png_bytes(heat_image(diff))).decode("ascii"),
                        first=html.escape(first), keys=keys, listing=listing, data=data)
    return Page(text, h * w)


def write_html(path: str | os.PathLike[str], page: Page) -> None:
    """Write the page atomically, checked (a failure leaves no partial file)."""
    from ps14.outputs import OutputSet

    with OutputSet.join() as outs:
        outs.write_text(path, page.text)


__all__ = ["DISPLAY_WIDTH", "FrameStep", "FrameTrace", "MAX_PIXELS", "Page", "build_html", "frame_trace", "heat",
           "heat_image", "pack", "png_bytes", "write_html"]
