"""docs/study.md states what the CSVs of its run hold (docs/study/*.csv, the record), and its charts
are redrawn from them by the command it names (``ps14 study --redraw docs/study``).

The markdown tables (face sizes, boundaries) are parsed and every cell is checked against the CSVs;
the Pareto front lists are parsed and checked against the fronts that the study's own front
function computes from ``study.csv``; figures in prose are listed in :data:`PROSE`, each with the
doc's sentence (verbatim, so a changed figure there fails) and the value it stands for. A figure
matches when the CSV value rounds to it at the figure's own precision (half a unit of its last
digit), or within an explicit tolerance where the doc rounds further (``{600~5}``).
"""

from __future__ import annotations

import csv
import functools
import math
import re
import shutil
import statistics
import xml.etree.ElementTree as ET
from collections.abc import Callable, Iterable, Sequence
from pathlib import Path
from typing import Any

import pytest

from ps14.study import charts, records, runner, sweeps
from ps14.study.common import MODEL_NAMES, MethodResult, pareto_front

ROOT = Path(__file__).resolve().parents[1]
DOC = ROOT / "docs" / "study.md"
STUDY = ROOT / "docs" / "study"


@functools.cache
def doc() -> str:
    return DOC.read_text(encoding="utf-8")


@functools.cache
def flat_doc() -> str:
    """The doc with every run of white space one space (sentences wrap across lines)."""
    return " ".join(doc().split())


@functools.cache
def record() -> records.StudyRecord:
    return records.read_study(STUDY)


@functools.cache
def csv_rows(name: str) -> list[dict[str, str]]:
    with (STUDY / name).open(newline="", encoding="utf-8") as fh:
        return list(csv.DictReader(fh))


def rounds_to(quoted: str, value: float, tol: float | None = None) -> bool:
    """Whether ``value`` is what the doc's figure ``quoted`` says: within half a unit of its last
    digit (``0.23`` holds 0.225-0.235), or within ``tol``; ``none`` is infinity."""
    if quoted == "none":
        return math.isinf(value)
    q = float(quoted.replace(",", ""))
    if tol is None:
        decimals = len(quoted.split(".")[1]) if "." in quoted else 0
        tol = 0.5 * 10.0 ** -decimals
    return abs(value - q) <= tol * (1 + 1e-6) + 1e-12


def cells(line: str) -> list[str]:
    return [c.strip().replace("**", "") for c in line.strip().strip("|").split("|")]


def table_after(marker: str) -> list[list[str]]:
    """The first markdown table after the line holding ``marker``: header, then rows (no rule)."""
    lines = doc().splitlines()
    start = next(i for i, line in enumerate(lines) if marker in line)
    first = next(i for i in range(start, len(lines)) if lines[i].startswith("|"))
    rows = []
    for line in lines[first:]:
        if not line.startswith("|"):
            break
        if not re.fullmatch(r"\|(\s*-+\s*\|)+", line.strip()):
            rows.append(cells(line))
    return rows


@functools.cache
def methods_by_key() -> dict[tuple[str, str, str, int, str, str], MethodResult]:
    return {(m.scene, m.source, m.model, m.size, m.filter, m.engine): m for m in record().methods}


def method(scene: str, source: str, model: str, size: int, filt: str, engine: str = "numpy") -> MethodResult:
    return methods_by_key()[(scene, source, model, size, filt, engine)]


def numpy_methods(scene: str | None = None, **fields: Any) -> list[MethodResult]:
    return [m for m in record().methods if m.engine == "numpy" and scene in (None, m.scene)
            and all(getattr(m, k) == v for k, v in fields.items())]


def spread(values: Iterable[float]) -> list[float]:
    v = list(values)
    return [min(v), max(v)]


def cost(lights: int) -> Any:
    return next(p for p in record().cost if p.lights == lights)


def sweep(name: str) -> sweeps.SweepResult:
    return record().sweeps[name]


def point(name: str, series: str, x: float) -> float:
    res = sweep(name)
    i = min(range(len(res.values)), key=lambda k: abs(res.values[k] - x))
    assert math.isclose(res.values[i], x, rel_tol=1e-4), (name, x, res.values[i])
    return res.series[series][i]


def boundary(name: str, key: str) -> float:
    row = next(r for r in csv_rows("boundaries.csv") if (r["sweep"], r["boundary"]) == (name, key))
    return float(row["measured"])


def claim(variant: str, k: float, model: str) -> float:
    row = next(r for r in csv_rows("claims.csv") if r["variant"].startswith(variant)
               and float(r["normal_length"]) == k and r["model"] == model)
    return float(row["specular_p99"])


def ps11(model: str, form: str, term: str, stat: str) -> float:
    row = next(r for r in csv_rows("ps11.csv") if (r["model"], r["form"].split()[0], r["term"]) == (model, form, term))
    return float(row[stat])


def crossover() -> float:
    """The lights-cost crossover as the study computes it (:func:`ps14.study.runner.crossover`)."""
    value = runner.crossover(record().cost)
    assert value is not None, "lights_cost.csv: the cube map never becomes cheaper"
    return value


def ms(m: MethodResult) -> float:
    return m.total_s * 1e3


def seam_point_peaks_and_dips(model: str) -> tuple[list[float], list[float]]:
    """The cube-seam paths with point filtering, both paths: the largest error within half a texel
    of each texel boundary (where the nearest texel changes; the path's x is in texels from the
    face edge, a texel boundary) and the smallest within each texel (between two changes)."""
    res = sweep("cube_seam")
    peaks: list[float] = []
    dips: list[float] = []
    for path in ("edge", "corner"):
        pts = list(zip(res.values, res.series[f"{model} point {path}"], strict=True))
        peaks += [max(y for x, y in pts if k - 0.5 <= x < k + 0.5) for k in range(-4, 5)]
        dips += [min(y for x, y in pts if k <= x < k + 1) for k in range(-4, 4)]
    return peaks, dips


def r200_vs_float_models_8bit() -> float:
    """The largest mean or p99 difference, any term, between r200 and float32 / ideal with the
    chapter's 8-bit maps (the lights scene's hardware, sh9 and sh25 sources)."""
    worst = 0.0
    for m in numpy_methods("lights", model="r200"):
        if m.source == "float":
            continue
        for other in ("float32", "ideal"):
            o = method("lights", m.source, other, m.size, m.filter)
            for term in ("color", "diffuse", "specular"):
                worst = max(worst, abs(m.errors[term].mean - o.errors[term].mean),
                            abs(m.errors[term].p99 - o.errors[term].p99))
    return worst


def _c(m: MethodResult) -> list[float]:
    return [m.errors["color"].mean, m.errors["color"].p99, m.errors["color"].max]


L = "lights"
P = "probe"

#: What a figure stands for: one value, or several that the figure states alike ("6.6 steps" for
#: every model but one); each must match it.
Value = float | Sequence[float]

#: Figures of the doc's prose: ``(sentence, values)``. The sentence is the doc's text (white space
#: collapsed) with each checked figure in braces: ``{0.34}`` (rounded), ``{600~5}`` (within 5),
#: ``{<0.0002}`` (a bound the value stays below); ``values`` computes what each figure stands for,
#: in order, from the CSVs. The comments name the section each group of sentences is in.
PROSE: list[tuple[str, Callable[[], Sequence[Value]]]] = [
    # -- Method
    ("(the r200 frame, the same listing over the same pixels in every method of the lights scene, took "
     "{78}-{426} ms)", lambda: spread(m.frame_s * 1e3 for m in numpy_methods(L, model="r200"))),
    ("differs by up to {5.5}x", lambda: [max(m.frame_s for m in numpy_methods(L, model="r200"))
                                         / min(m.frame_s for m in numpy_methods(L, model="r200"))]),
    ("(4 + 3 sources) x 6 sizes x 2 filters x 4 models = {336} numpy methods, plus {4} reference-engine rows: "
     "the run's {340} methods",
     lambda: [len(numpy_methods()), sum(m.engine == "reference" for m in record().methods), len(record().methods)]),
    ("over the object's pixels ({42,033} of the 256x256 frame, in both scenes)",
     lambda: [[v for m in record().methods for v in (m.pixels, *(st.pixels for st in m.errors.values()))]]),
    # -- Error against cost: lights scene
    ("({78}-{597} ms per frame with the numpy engine in this run, median {174} ms, whatever the map)",
     lambda: [*spread(m.frame_s * 1e3 for m in numpy_methods(L)),
              statistics.median(m.frame_s * 1e3 for m in numpy_methods(L))]),
    ("a map of 32x32 or less builds in {0.3}-{3.4} ms; only the 64-256 maps cost something ({19}-{69} ms at 64, "
     "{0.3}-{1.1} s at 256)",
     lambda: [*spread(m.build_s * 1e3 for m in numpy_methods(L) if m.size <= 32),
              *spread(m.build_s * 1e3 for m in numpy_methods(L, size=64)),
              *spread(m.build_s for m in numpy_methods(L, size=256))]),
    ("ideal hardware 64 linear makes the same error at {171} ms",
     lambda: [ms(method(L, "hardware", "ideal", 64, "linear"))]),
    ("of which the 256 map's build is {297} ms", lambda: [method(L, "float", "float32", 256, "linear").build_s * 1e3]),
    ("(r200 at 32 linear hardware: colour {0.34} mean / {1.35} p99 / {7.6} max steps; float32 and ideal "
     "{0.33} / {1.31} / {7.5})",
     lambda: [*_c(method(L, "hardware", "r200", 32, "linear")), *_c(method(L, "hardware", "float32", 32, "linear"))]),
    ("(medians {145}, {156} and {180} ms)",
     lambda: [statistics.median(m.frame_s * 1e3 for m in numpy_methods(L, model=k))
              for k in ("r200", "float32", "ideal")]),
    ("(colour p99 {0.49} / {0.36} / {0.35} at 64 / 128 / 256 against float32's {0.38} / {0.14} / {0.04}; ideal's "
     "errors equal float32's)",
     lambda: [method(L, "float", k, s, "linear").errors["color"].p99 for k in ("r200", "float32")
              for s in (64, 128, 256)]),
    ("SwiftShader is worse ({1.18} / {5.12} / {13.8} at 32 linear hardware, its specular term alone {4.9} p99) and "
     "the slowest model here (median frame {261} ms)",
     lambda: [*_c(method(L, "hardware", "swiftshader", 32, "linear")),
              method(L, "hardware", "swiftshader", 32, "linear").errors["specular"].p99,
              statistics.median(m.frame_s * 1e3 for m in numpy_methods(L, model="swiftshader"))]),
    ("SH9 stays at {13.2}-{13.6} steps p99 and SH25 at {7.8}-{7.9} from 32 faces on with linear filtering",
     lambda: [v for src in ("sh9", "sh25") for v in spread(
         m.errors["color"].p99 for m in numpy_methods(L, source=src, filter="linear") if m.size >= 32)]),
    ("The reference engine (crosses) ran {94}-{196} pixels per second, {1,650~10}-{2,900~10} times slower than the "
     "numpy frame of the same method, and agreed bit for bit",
     lambda: [*spread(float(re.search(r"rate (\d+) px/s", m.note).group(1))  # type: ignore[union-attr]
                      for m in record().methods if m.engine == "reference"),
              *spread(m.frame_s / method(L, m.source, m.model, m.size, m.filter).frame_s
                      for m in record().methods if m.engine == "reference")]),
    # -- Error against cost: probe scene
    ("in the 8-bit reflection map for every method, {120}-{122} steps p99): the render dominates again for SH maps "
     "(builds {28}-{41} ms at 8-32 faces)",
     lambda: [*spread(m.errors["color"].p99 for m in numpy_methods(P)),
              *spread(m.build_s * 1e3 for m in numpy_methods(P) if m.source != "brute" and m.size <= 32)]),
    ("differ in the CSV's later digits (float32 and ideal brute 16: {0.791865~0} and {0.791863~0})",
     lambda: [method(P, "brute", k, 16, "linear").errors["diffuse"].p99 for k in ("float32", "ideal")]),
    ("SH9 at 16-64 faces gives {6.6} steps p99 (SwiftShader {6.8}-{6.9}) in {117}-{319} ms and is never on the front "
     "past 8 faces",
     lambda: [[m.errors["diffuse"].p99 for m in numpy_methods(P, source="sh9", filter="linear")
               if 16 <= m.size <= 64 and m.model != "swiftshader"],
              *spread(m.errors["diffuse"].p99 for m in numpy_methods(P, source="sh9", filter="linear",
                                                                     model="swiftshader") if 16 <= m.size <= 64),
              *spread(ms(m) for m in numpy_methods(P, source="sh9", filter="linear") if 16 <= m.size <= 64)]),
    ("**SH25 at 16-32 faces {1.8} steps in {112}-{197} ms** (r200 {1.83} / {1.77}, SwiftShader {2.2})",
     lambda: [[m.errors["diffuse"].p99 for m in numpy_methods(P, source="sh25", filter="linear")
               if m.size in (16, 32) and m.model != "swiftshader"],
              *spread(ms(m) for m in numpy_methods(P, source="sh25", filter="linear") if m.size in (16, 32)),
              *(method(P, "sh25", "r200", s, "linear").errors["diffuse"].p99 for s in (16, 32)),
              [method(P, "sh25", "swiftshader", s, "linear").errors["diffuse"].p99 for s in (16, 32)]]),
    ("brute force is the only way below 1 step ({0.79} at 16 faces, {0.38} at 32, {0.34} at 64, {0.34} at 128)",
     lambda: [method(P, "brute", "float32", s, "linear").errors["diffuse"].p99 for s in (16, 32, 64, 128)]),
    ("costs seconds to minutes per build ({3.1} s at 16, {20} s at 32, {56} s at 64, {199} s at 128, {849} s at 256",
     lambda: [method(P, "brute", "r200", s, "linear").build_s for s in (16, 32, 64, 128, 256)]),
    # -- Face size
    ("With point filtering 32 is not enough ({4.0} p99 / {6.9} max with the hardware map); point needs 128-256 "
     "faces ({1.47} and {1.18} steps p99 with the hardware map)",
     lambda: [method(L, "hardware", "r200", 32, "point").errors["diffuse"].p99,
              method(L, "hardware", "r200", 32, "point").errors["diffuse"].max,
              *(method(L, "hardware", "r200", s, "point").errors["diffuse"].p99 for s in (128, 256))]),
    ("is {0.85} p99 at 32 with the hardware-accumulated reflection map ({5.4} with point filtering)",
     lambda: [method(L, "hardware", "r200", 32, f).errors["specular"].p99 for f in ("linear", "point")]),
    ("accumulated in float: {0.83} at 32 ({5.4} point), falling to {0.25} at 256 where the hardware one stops at "
     "{0.44}",
     lambda: [method(L, "float", "r200", 32, "linear").errors["specular"].p99,
              method(L, "float", "r200", 32, "point").errors["specular"].p99,
              method(L, "float", "r200", 256, "linear").errors["specular"].p99,
              method(L, "hardware", "r200", 256, "linear").errors["specular"].p99]),
    # -- Cost against the number of lights
    ("all passes actually run ({1,888} in total)",
     lambda: [sum(p.passes_measured for p in record().cost)
              if all(p.passes_measured == p.lights for p in record().cost) else math.nan]),
    ("whatever N ({16}-{36} ms in this run: the same work, spread by the load)",
     lambda: spread(p.cube_frame_s * 1e3 for p in record().cost)),
    ("6 N^2 dot products per light: {1.3} ms for one light, {68} ms for 100, {0.49} s for 1,000 ({0.5}-{0.7} ms per "
     "light from 20 lights on)",
     lambda: [cost(1).cube_build_s * 1e3, cost(100).cube_build_s * 1e3, cost(1000).cube_build_s,
              *spread(p.cube_build_s / p.lights * 1e3 for p in record().cost if p.lights >= 20)]),
    ("Multipass grows linearly at about {14~0.5} ms per light ({11.6}-{17.6} ms per pass; {0.28} s for 20 lights, "
     "{1.38} s for 100, {14.9} s for 1,000)",
     lambda: [statistics.median(p.multipass_s / p.lights * 1e3 for p in record().cost if p.lights > 1),
              *spread(p.multipass_s / p.lights * 1e3 for p in record().cost if p.lights > 1),
              cost(20).multipass_s, cost(100).multipass_s, cost(1000).multipass_s]),
    ("**Crossover at N = {2.1} lights**", lambda: [crossover()]),
    ("two cost about the same ({35} against {37} ms)", lambda: [cost(2).multipass_s * 1e3, cost(2).cube_s * 1e3]),
    ("from five lights on the cube map is cheaper, {2}x at 5, {14}x at 100 and {28}x at 1,000",
     lambda: [cost(n).multipass_s / cost(n).cube_s for n in (5, 100, 1000)]),
    ("at N = 1 this run measured the single pass at {3.4} ms, a quarter of what a pass cost",
     lambda: [cost(1).multipass_s * 1e3]),
    ("{5.3} steps p99 at 20 lights against {1.3} for the cube map, {16} against {3.6} at 100; from 500 lights on, "
     "every light is under half a step in either path and the result is the ambient colour alone ({50~1.5} steps)",
     lambda: [cost(20).multipass_p99, cost(20).cube_p99, cost(100).multipass_p99, cost(100).cube_p99,
              [v for p in record().cost if p.lights >= 500 for v in (p.cube_p99, p.multipass_p99)]]),
    # -- The chapter's claims
    ("The render is one pass whatever N ({16}-{36} ms here",
     lambda: spread(p.cube_frame_s * 1e3 for p in record().cost)),
    ("({12.6} against {24} ms at 20 lights, {35} against {31} ms at 50) and then dominates ({0.49} s at 1,000 lights, "
     "still {28} times less than multipass)",
     lambda: [cost(20).cube_build_s * 1e3, cost(20).cube_frame_s * 1e3, cost(50).cube_build_s * 1e3,
              cost(50).cube_frame_s * 1e3, cost(1000).cube_build_s, cost(1000).multipass_s / cost(1000).cube_s]),
    ("(crossover {2.1} in this run, 2-4 across reruns)", lambda: [crossover()]),
    ("(boundary {61}-{62} lights at a fixed total colour) and many bright ones saturate ({12~0.5} lights of colour "
     "0.25)",
     lambda: [*spread(boundary("many_lights", f"{m}:dim") for m in MODEL_NAMES),
              [boundary("many_lights", f"{m}:bright") for m in MODEL_NAMES]]),
    ("(see the face-size table: {1.18} steps at 32 against {0.88} at 256 for the hardware map, {0.39} against {0.36} "
     "for a probe); refuted for the maximum ({3.4} steps at 32, from the face-edge clamp strips) and for point "
     "filtering ({4.0} p99)",
     lambda: [method(L, "hardware", "r200", 32, "linear").errors["diffuse"].p99,
              method(L, "hardware", "r200", 256, "linear").errors["diffuse"].p99,
              method(P, "brute", "r200", 32, "linear").errors["diffuse"].p99,
              method(P, "brute", "r200", 256, "linear").errors["diffuse"].p99,
              method(L, "hardware", "r200", 32, "linear").errors["diffuse"].max,
              method(L, "hardware", "r200", 32, "point").errors["diffuse"].p99]),
    ("the r200 diffuse term passes +2 steps only at k = {0.0091} (a normal 1/{109} long), but the specular term, whose "
     "R grows as k^2, at k = {0.125}; SwiftShader's Short4 pipeline already at k = {0.28} (diffuse) and {0.79} "
     "(specular)",
     lambda: [boundary("normal_scale", "r200:diffuse"), 1 / boundary("normal_scale", "r200:diffuse"),
              boundary("normal_scale", "r200:specular"), boundary("normal_scale", "swiftshader:diffuse"),
              boundary("normal_scale", "swiftshader:specular")]),
    ("(the nearest is SwiftShader's specular one, {0.79})", lambda: [boundary("normal_scale", "swiftshader:specular")]),
    ("the listing {0.90} / {0.84} at k = 1 and {0.95} / {0.84} at k = 0.5; the unit-normal form 2N(N.E) - E {3.4} / "
     "{3.1} at k = 1 (bumped normals are not exactly unit) and {72} / {72} at k = 0.5; the text's formula {72} / {72} "
     "at either length",
     lambda: [*(claim("listing", k, m) for k in (1.0, 0.5) for m in ("r200", "ideal")),
              *(claim("unit-N", k, m) for k in (1.0, 0.5) for m in ("r200", "ideal")),
              *([claim("text", k, m) for k in (1.0, 0.5)] for m in ("r200", "ideal"))]),
    # -- Which method for which purpose
    ("| 1.18 steps p99 diffuse, map build about {2~0.5} ms for 4 lights (against a {78}-{426} ms r200 frame here); "
     "keep lights fewer than about {12~0.5} bright / {60~2} dim |",
     lambda: [method(L, "hardware", "r200", 32, "linear").build_s * 1e3,
              *spread(m.frame_s * 1e3 for m in numpy_methods(L, model="r200")),
              boundary("many_lights", "r200:bright"), boundary("many_lights", "r200:dim")]),
    ("no saturation or per-light rounding: {0.90} / {0.41} steps p99",
     lambda: [method(L, "float", "r200", s, "linear").errors["diffuse"].p99 for s in (32, 64)]),
    ("| {1.8} steps p99, {29}-{41} ms to build here; SH9 only for very soft probes ({6.6} steps here) |",
     lambda: [method(P, "sh25", "r200", 32, "linear").errors["diffuse"].p99,
              *spread(m.build_s * 1e3 for m in numpy_methods(P, source="sh25") if m.size in (16, 32)),
              method(P, "sh9", "r200", 32, "linear").errors["diffuse"].p99]),
    ("| {0.38} steps p99; seconds per build ({20} s here,",
     lambda: [method(P, "brute", "float32", 32, "linear").errors["diffuse"].p99,
              method(P, "brute", "float32", 32, "linear").build_s]),
    ("cheaper below the crossover ({2.1} lights here", lambda: [crossover()]),
    ("same mean and p99 errors as float32 and ideal within {0.09} steps in every term with the chapter's 8-bit maps",
     lambda: [r200_vs_float_models_8bit()]),
    ("the reference engine only to cross-check ({1,650~10}-{2,900~10}x slower here)",
     lambda: spread(m.frame_s / method(L, m.source, m.model, m.size, m.filter).frame_s
                    for m in record().methods if m.engine == "reference")),
    ("costs {4.8}-{4.9} steps p99 in the specular term (linear, faces of 32 and more)",
     lambda: spread(m.errors["specular"].p99 for m in numpy_methods(L, model="swiftshader", filter="linear")
                    if m.size >= 32)),
    # -- Where each method fails: details per sweep
    ("Above \\|E\\| = 4 the r200, SwiftShader and float32 models all break together (p99 from {0.9} to {43} steps at "
     "\\|E\\| = 5.7)", lambda: [point("eye_scale", "r200", 1.0), point("eye_scale", "r200", 2 ** 2.5)]),
    ("Below 1, r200 holds to \\|E\\| = 1/{64~2} ({22} steps at 1/512), SwiftShader degrades steadily from {4.7} "
     "steps at \\|E\\| = 1 and passes +2 at {0.39}",
     lambda: [1 / boundary("eye_scale", "r200:low"), point("eye_scale", "r200", 1 / 512),
              point("eye_scale", "swiftshader", 1.0), boundary("eye_scale", "swiftshader:low")]),
    ("a vector {0.0068} long pointing {54.7} degrees off the surface normal",
     lambda: [math.sqrt(3) / 255, sweep("flat_texel").extra["tilt_degrees_at_128"]]),
    ("on average **{0.68} times** the brightness of a truly flat normal (p99 error {100} steps against the flat "
     "normal)",
     lambda: [sweep("flat_texel").extra["r200:mean_ratio_at_128"], point("flat_texel", "r200", 128)]),
    ("In r200 and float32 it follows the tiny vector faithfully ({2.5} and {1.1} steps p99 against the float64 truth "
     "of that same texel); SwiftShader does not ({69} steps)",
     lambda: [sweep("flat_texel").extra[f"{m}:own_truth_p99_at_128"] for m in ("r200", "float32", "swiftshader")]),
    ("any z below about {155} is visibly tilted", lambda: [boundary("flat_texel", "r200")]),
    ("With linear filtering the error peaks at the edge and the corner ({1.7} steps, against {0.1}-{0.8} on the rest "
     "of the path)",
     lambda: [[max(sweep("cube_seam").series[f"r200 linear {p}"]) for p in ("edge", "corner")],
              *spread(y for p in ("edge", "corner") for x, y in zip(sweep("cube_seam").values,
                                                                    sweep("cube_seam").series[f"r200 linear {p}"],
                                                                    strict=True) if abs(x) >= 1.0)]),
    ("the band above 1 step is {0.23}-{0.25} texels wide each side of an edge and {0.53}-{0.55} at the corner, and the "
     "lookup jumps by {3~0.1} steps across the edge",
     lambda: [*spread(boundary("cube_seam", f"{m}:linear:edge") for m in MODEL_NAMES),
              *spread(boundary("cube_seam", f"{m}:linear:corner") for m in MODEL_NAMES),
              [v for k, v in sweep("cube_seam").extra.items() if k.endswith(":edge:jump")]]),
    ("it peaks once per texel ({1.5}-{2.6} steps, where the nearest texel changes) and dips to {0.06}-{0.66} between "
     "the peaks, so it is above 1 step on {46}-{50} % of the path's samples",
     lambda: [*spread(v for m in MODEL_NAMES for v in seam_point_peaks_and_dips(m)[0]),
              *spread(v for m in MODEL_NAMES for v in seam_point_peaks_and_dips(m)[1]),
              *spread(100 * sum(y > sweeps.SEAM_THRESHOLD for y in ys) / len(ys)
                      for k, ys in sweep("cube_seam").series.items() if " point " in k)]),
    ("and the sweep reports the whole path ({4} texels, its half-length)",
     lambda: [[boundary("cube_seam", f"{m}:point:{p}") for m in MODEL_NAMES for p in ("edge", "corner")]]),
    ("float32 and ideal, in `sweeps.csv` only, follow r200 within {0.04} step, and SwiftShader follows r200 within "
     "{0.06} step with linear filtering and {0.42} with point",
     lambda: [charts.seam_spread(sweep("cube_seam"), ("float32", "ideal")),
              max(abs(a - b) for p in ("edge", "corner") for a, b in zip(
                  sweep("cube_seam").series[f"swiftshader linear {p}"], sweep("cube_seam").series[f"r200 linear {p}"],
                  strict=True)),
              max(abs(a - b) for p in ("edge", "corner") for a, b in zip(
                  sweep("cube_seam").series[f"swiftshader point {p}"], sweep("cube_seam").series[f"r200 point {p}"],
                  strict=True))]),
    ("({2.7} at d = 64 r, {20} at 8 r, {81} at 2 r, {152}-{162} at d <= r)",
     lambda: [point("point_light", "r200 const", d) for d in (64, 8, 2)]
     + spread(y for x, y in zip(sweep("point_light").values, sweep("point_light").series["r200 const"], strict=True)
              if x <= 1)),
    ("The +2-step boundary is at d = {59} r ({104} r with falloff)",
     lambda: [boundary("point_light", "r200:const"), boundary("point_light", "r200:inv2")]),
    ("A 10 % error ({25~0.5} steps) is reached at about d = {6~0.5} r",
     lambda: [25.5, sweeps.crossing(sweep("point_light").values, sweep("point_light").series["r200 const"],
                                    25.5) or math.nan]),
    ("the float map's largest texel first exceeds 1 at N = {10} (peak {1.19})",
     lambda: [min(int(k.rsplit("_", 1)[1]) for k, v in sweep("many_lights").extra.items()
                  if k.startswith("bright:peak_at_") and v > 1), sweep("many_lights").extra["bright:peak_at_10"]]),
    ("the rendered error jumps at N = 12-16 ({1.2} -> {38} steps), boundary {12.1}",
     lambda: [point("many_lights", "r200 bright", 12), point("many_lights", "r200 bright", 16),
              boundary("many_lights", "r200:bright")]),
    ("the error creeps up from {0.7} to {7} steps at N = 256 (boundary {61}-{62}), and from N = 512 on every light is "
     "below half a step and rounds to zero: the map holds only the ambient colour ({50~1} steps p99)",
     lambda: [point("many_lights", "r200 dim", 1), point("many_lights", "r200 dim", 256),
              *spread(boundary("many_lights", f"{m}:dim") for m in MODEL_NAMES),
              [point("many_lights", "r200 dim", n) for n in (512, 1024)]]),
    ("At the largest contrast (P/a = 10^4) the SH9 map's minimum is {-0.039} of the brute-force peak and its largest "
     "error {0.092}, SH25's {-0.031} and {0.057}",
     lambda: [sweep("sh_ringing").extra[f"{k}:{q}_at_max_ratio"] for k in ("sh9", "sh25") for q in ("min", "err")]),
    ("A Hann window shrinks the negative lobe to {0.56} (SH9, {-0.022}) or {0.38} (SH25, {-0.012}) of its size but "
     "about doubles the largest error ({0.17} and {0.12})",
     lambda: [v for k in ("sh9", "sh25") for v in (
         sweep("sh_ringing").extra[f"{k} hann:min_at_max_ratio"] / sweep("sh_ringing").extra[f"{k}:min_at_max_ratio"],
         sweep("sh_ringing").extra[f"{k} hann:min_at_max_ratio"])]
     + [sweep("sh_ringing").extra[f"{k} hann:err_at_max_ratio"] for k in ("sh9", "sh25")]),
    # -- The chapter in ps.1.1 form
    ("On the sweeps' 64x64 frame with 32-texel faces ({2,617} object pixels)",
     lambda: [[float(r["pixels"]) for r in csv_rows("ps11.csv")]]),
    ("the diffuse terms are identical in r200, float32 and ideal",
     lambda: [] if all(ps11(m, "ps.1.4", "diffuse", s) == ps11(m, "ps.1.1", "diffuse", s)
                       for m in ("r200", "float32", "ideal") for s in ("mean", "p99", "max")) else [math.nan]),
    ("the specular terms differ by less than {<0.0002} of a step in the mean (r200 {0.175} against {0.174} "
     "steps, p99 {1.36} against {1.34}; float32 and ideal {0.168} / {1.33} in both forms)",
     lambda: [max(abs(ps11(m, "ps.1.4", "specular", "mean") - ps11(m, "ps.1.1", "specular", "mean"))
                  for m in ("r200", "float32", "ideal")),
              ps11("r200", "ps.1.4", "specular", "mean"), ps11("r200", "ps.1.1", "specular", "mean"),
              ps11("r200", "ps.1.4", "specular", "p99"), ps11("r200", "ps.1.1", "specular", "p99"),
              *([ps11(m, f, "specular", s) for m in ("float32", "ideal") for f in ("ps.1.4", "ps.1.1")]
                for s in ("mean", "p99"))]),
    ("(diffuse mean {1.00} against {0.84}, specular p99 {7.7} against {7.8}, max {10.8} against {12.1})",
     lambda: [ps11("swiftshader", f, t, s) for t, s in (("diffuse", "mean"), ("specular", "p99"), ("specular", "max"))
              for f in ("ps.1.4", "ps.1.1")]),
]


FIGURE = re.compile(r"\{(<?)([-\d.,]+)(?:~([\d.]+))?\}")


def figures(sentence: str) -> tuple[str, list[tuple[str, str, float | None]]]:
    """The doc's text of a :data:`PROSE` sentence and its braced figures ``(bound, figure, tolerance)``."""
    found = [(m.group(1), m.group(2), float(m.group(3)) if m.group(3) else None) for m in FIGURE.finditer(sentence)]
    return FIGURE.sub(r"\2", sentence), found


def matches(bound: str, quoted: str, tol: float | None, value: Value) -> bool:
    if not isinstance(value, (int, float)):
        return bool(value) and all(matches(bound, quoted, tol, v) for v in value)
    if bound:
        return value < float(quoted)
    return rounds_to(quoted, value, tol)


@pytest.mark.parametrize("sentence, values", PROSE, ids=[f"{i}:{s[:40]}" for i, (s, _) in enumerate(PROSE)])
def test_prose_figures(sentence: str, values: Callable[[], Sequence[Value]]) -> None:
    text, quoted = figures(sentence)
    assert text in flat_doc(), f"docs/study.md no longer says: {text!r}"
    got = list(values())
    assert len(got) == len(quoted), (text, got)
    wrong = [(q, v) for (b, q, tol), v in zip(quoted, got, strict=True) if not matches(b, q, tol, v)]
    assert not wrong, f"{text!r}: quoted / CSV value {wrong}"


def test_face_size_table() -> None:
    """Every cell of "Face size: is 32x32 enough?": r200, linear filtering, diffuse p99 / max."""
    rows = table_after("r200, linear filtering, diffuse p99 / max in steps")
    header, body = rows[0], rows[1:]
    assert header[0] == "face"
    columns = [(words.split()[0], words.split()[1].lower()) for words in header[1:]]
    assert columns == [("lights", "float"), ("lights", "hardware"), ("probe", "brute"), ("probe", "sh25")]
    for row in body:
        size = int(row[0])
        for (scene, source), cell in zip(columns, row[1:], strict=True):
            p99, worst = (c.strip() for c in cell.split("/"))
            st = method(scene, source, "r200", size, "linear").errors["diffuse"]
            assert rounds_to(p99, st.p99) and rounds_to(worst, st.max), (size, scene, source, cell, st)
    assert [int(r[0]) for r in body] == sorted({m.size for m in record().methods})


#: The rows of the boundaries table ("Where each method fails") by their first cell: the sweep and
#: the boundary key of each value in a model's cell (``{m}`` the column's model; "a / b" two keys).
BOUNDARY_ROWS: dict[str, tuple[str, tuple[str, ...]]] = {
    "eye length, high": ("eye_scale", ("{m}:high",)),
    "eye length, low": ("eye_scale", ("{m}:low",)),
    "normal length k, diffuse": ("normal_scale", ("{m}:diffuse",)),
    "normal length k, specular": ("normal_scale", ("{m}:specular",)),
    "flat texel z of (128,128,z)": ("flat_texel", ("{m}",)),
    "point light d/r, no attenuation": ("point_light", ("{m}:const",)),
    "point light d/r, inverse square": ("point_light", ("{m}:inv2",)),
    "bright lights (0.25 each), count": ("many_lights", ("{m}:bright",)),
    "dim lights (fixed total), count": ("many_lights", ("{m}:dim",)),
    "seam band, linear, edge / corner (texels)": ("cube_seam", ("{m}:linear:edge", "{m}:linear:corner")),
    "seam band, point (texels)": ("cube_seam", ("{m}:point:edge", "{m}:point:corner")),
}


def sh_ringing_contrasts() -> dict[str, str]:
    """The SH-ringing contrasts the line under the boundaries table quotes, by boundary key."""
    line = re.search(r"SH ringing \(per method, maps only\): the map first goes negative at a contrast P/a of "
                     r"(.*?)\.", flat_doc())
    assert line, "docs/study.md: the SH ringing line under the boundaries table is gone"
    return {name.lower().replace(" + hann", " hann"): value
            for value, name in re.findall(r"\*\*(\d+)\*\* \((SH\d+(?: \+ Hann)?)(?: window)?\)", line.group(1))}


def test_boundaries_table_against_boundaries_csv_and_the_recorded_table() -> None:
    rows = table_after("| sweep | r200 | swiftshader | float32 | ideal | meaning |")
    models = rows[0][1:5]
    assert tuple(models) == MODEL_NAMES
    measured = {(r["sweep"], r["boundary"]): float(r["measured"]) for r in csv_rows("boundaries.csv")}
    seen: set[tuple[str, str]] = set()
    assert [r[0] for r in rows[1:]] == list(BOUNDARY_ROWS)
    for row in rows[1:]:
        name, keys = BOUNDARY_ROWS[row[0]]
        for model, cell in zip(models, row[1:5], strict=True):
            quoted = [c.strip() for c in cell.split("/")]
            assert len(quoted) == len(keys), (row[0], cell)
            for q, key in zip(quoted, keys, strict=True):
                k = (name, key.format(m=model))
                seen.add(k)
                assert rounds_to(q, measured[k]), (row[0], model, q, measured[k])
                assert rounds_to(q, sweeps.BOUNDARIES[k].value), (row[0], model, q, sweeps.BOUNDARIES[k])
    for key, q in sh_ringing_contrasts().items():
        k = ("sh_ringing", key)
        seen.add(k)
        assert rounds_to(q, measured[k]) and rounds_to(q, sweeps.BOUNDARIES[k].value), (k, q)
    # The table and the SH line name every boundary measured and recorded, and the CSV's recorded
    # columns are the table in sweeps.py, every measured value within its tolerance.
    assert seen == set(measured) == set(sweeps.BOUNDARIES)
    for r in csv_rows("boundaries.csv"):
        rec = sweeps.BOUNDARIES[(r["sweep"], r["boundary"])]
        assert (float(r["recorded"]), float(r["tolerance"])) == (rec.value, rec.tol), r
        assert r["within"] == "True" and sweeps.within(float(r["measured"]), rec), r
        assert r["meaning"] == sweeps.MEANINGS[r["sweep"]]


def test_sh_ringing_contrasts_are_the_four_methods() -> None:
    assert set(sh_ringing_contrasts()) == set(sweeps.SH_METHODS)


#: Where each scene's front list starts in "Error against cost".
FRONT_LISTS = {"lights": "So the front is set by accuracy almost for free: ", "probe": "and the front is "}


ITEM = re.compile(r"(?P<name>(?:r200|swiftshader|float32|ideal) \w+ \d+ (?:point|linear))(?: \((?P<figures>[^()]*)\))?")


def front_list(scene: str) -> list[tuple[str, str]]:
    """``[(method label, figures in its parentheses)]`` of the doc's front list for ``scene``."""
    text = flat_doc().replace("**", "")
    start = text.index(FRONT_LISTS[scene]) + len(FRONT_LISTS[scene])
    items: list[tuple[str, str]] = []
    while True:
        m = ITEM.match(text, start)
        assert m, f"front list of the {scene} scene: no method at {text[start:start + 60]!r}"
        items.append((m.group("name"), m.group("figures") or ""))
        if not text.startswith(" -> ", m.end()):
            return items
        start = m.end() + 4


@pytest.mark.parametrize("scene", list(FRONT_LISTS))
def test_front_lists_name_every_point_of_the_front(scene: str) -> None:
    """The front, computed as the chart computes it (``pareto_front`` of p99 of
    ``charts.PARETO_TERM`` against build + frame time), is the doc's list in order; each point's
    quoted p99 and time match its row."""
    term = charts.PARETO_TERM[scene]
    ms_ = numpy_methods(scene)
    front = [ms_[i] for i in pareto_front([ms(m) for m in ms_], [m.errors[term].p99 for m in ms_])]
    listed = front_list(scene)
    assert [name for name, _ in listed] == [f"{m.model} {m.source} {m.size} {m.filter}" for m in front]
    for (name, figs), m in zip(listed, front, strict=True):
        p99 = re.match(r"-?[\d.]+", figs)
        assert p99 and rounds_to(p99.group(0), m.errors[term].p99), (name, figs, m.errors[term].p99)
        t = re.search(r"([\d.]+) (ms|s)\b", figs)
        if t:
            assert rounds_to(t.group(1), ms(m) / (1 if t.group(2) == "ms" else 1e3)), (name, figs, ms(m))
    assert sum(bool(re.search(r"\d (ms|s)\b", f)) for _, f in listed) >= len(listed) - 2  # times quoted


def test_rounding_rule_can_fail() -> None:
    """The figure check is not a tautology: a value a unit of the last digit off fails, a value off
    by less than half of one passes."""
    assert rounds_to("0.23", 0.225) and rounds_to("0.23", 0.2349) and not rounds_to("0.23", 0.2351)
    assert rounds_to("1,650", 1650.4) and not rounds_to("1,650", 1651) and rounds_to("1,650", 1648, 10)
    assert rounds_to("none", math.inf) and not rounds_to("none", 4.0)


def test_the_doc_names_the_command_that_redrew_its_charts() -> None:
    from ps14.cli.study import EXAMPLES

    assert "ps14 study --redraw docs/study" in doc()
    assert "ps14 study --redraw docs/study" in EXAMPLES


def doc_charts() -> list[str]:
    """The chart files docs/study.md shows (``study/NAME.png``), in order."""
    return list(dict.fromkeys(re.findall(r"\]\(study/([\w]+)\.png\)", doc())))


def test_the_doc_shows_every_chart_of_the_study() -> None:
    names = doc_charts()
    assert names[:3] == ["pareto", "face_size", "lights_cost"]
    assert set(names) == {"pareto", "face_size", "lights_cost", *(f"sweep_{n}" for n in sweeps.SWEEPS)}


def test_redraw_rewrites_every_chart_of_the_doc(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``ps14 study --redraw`` on a copy of docs/study (charts removed) writes every chart the doc
    shows again, as PNG and SVG, each readable."""
    pytest.importorskip("matplotlib", reason="the charts need matplotlib (pip install 'ps14[charts]')")
    import matplotlib.image

    from ps14.cli import main

    copy = tmp_path / "study"
    shutil.copytree(STUDY, copy, ignore=shutil.ignore_patterns("*.png", "*.svg"))
    assert main(["study", "--redraw", str(copy)]) == 0
    out = capsys.readouterr().out
    assert "20 chart files redrawn" in out, out
    for name in doc_charts():
        png, svg = copy / f"{name}.png", copy / f"{name}.svg"
        assert png.stat().st_size > 10_000 and svg.stat().st_size > 10_000, name
        image = matplotlib.image.imread(png)
        assert image.ndim == 3 and image.shape[0] > 300 and image.shape[1] > 600, (name, image.shape)
        assert image[..., :3].std() > 0.05, f"{name}.png is blank"
        root = ET.parse(svg).getroot()
        assert root.tag.endswith("svg"), name
    assert sorted(p.name for p in copy.iterdir() if p.suffix in (".png", ".svg")) == sorted(
        f"{n}{e}" for n in doc_charts() for e in (".png", ".svg"))
