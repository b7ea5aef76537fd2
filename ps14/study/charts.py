"""Charts of the study (matplotlib, Agg backend), each written as PNG and SVG.

- ``pareto``: colour error against cost per frame, one point per method, the Pareto front marked.
- ``face_size``: diffuse and specular error against cube face size (the chapter's "32x32 is enough").
- ``lights_cost``: cost and error against the number of lights, cube map against multipass, crossover.
- ``sweep_<name>``: one chart per stability sweep, thresholds dashed, boundaries marked.
"""

from __future__ import annotations

import importlib.util
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ps14.study.common import CostPoint, MethodResult
    from ps14.study.sweeps import SweepResult

MODEL_MARKERS = {"r200": "o", "swiftshader": "s", "float32": "^", "ideal": "D"}
MODEL_STYLES = {"r200": "-", "swiftshader": "--", "float32": "-.", "ideal": ":"}
SOURCE_COLOURS = {"float": "tab:blue", "hardware": "tab:orange", "sh9": "tab:green", "sh25": "tab:red",
                  "brute": "tab:purple"}


def require_chart_library() -> None:
    """Raise :class:`~ps14.diagnostics.Unavailable` unless matplotlib can be imported: the study
    checks it before its work starts, so a missing library costs no run."""
    if not chart_library_installed():
        from ps14.diagnostics import Unavailable

        raise Unavailable("the study draws its charts with matplotlib, which is not installed: "
                          "pip install 'ps14[charts]'")


def chart_library_installed() -> bool:
    """Whether matplotlib can be imported (looked up, not imported)."""
    return importlib.util.find_spec("matplotlib") is not None


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg")  # files only: never open a window, works without a display
    import matplotlib.pyplot as plt

    return plt


def _save(fig: Any, out: Path, name: str) -> None:
    """Both files of a chart, as part of the study's :class:`ps14.outputs.OutputSet` (rendered in
    memory, then written and checked with the study's other files)."""
    import io

    from ps14.outputs import OutputSet

    with OutputSet.join() as outs:
        for ext, options in ((".png", {"dpi": 110}), (".svg", {})):
            buf = io.BytesIO()
            fig.savefig(buf, format=ext[1:], bbox_inches="tight", **options)
            outs.write_bytes(out / f"{name}{ext}", buf.getvalue())
    _plt().close(fig)


#: The error each scene's Pareto panel ranks by: the final colour for the lights scene; the diffuse term
#: for the probe scene, whose colour error is the same clipped sun in the 8-bit reflection map for every
#: method (the reflection map is the probe itself).
PARETO_TERM = {"lights": "color", "probe": "diffuse"}


def pareto_chart(out: Path, methods: Sequence[MethodResult]) -> None:
    """Error p99 (:data:`PARETO_TERM`) against (diffuse-map build + frame) time, per scene, front labelled."""
    from matplotlib.lines import Line2D

    from ps14.study.common import pareto_front

    plt = _plt()
    scenes = [s for s in ("lights", "probe") if any(m.scene == s for m in methods)]
    fig, axes = plt.subplots(1, len(scenes), figsize=(7.5 * len(scenes), 6.2), squeeze=False)
    for ax, scene in zip(axes[0], scenes, strict=True):
        ms = [m for m in methods if m.scene == scene]
        term = PARETO_TERM[scene]
        for m in ms:
            colour = SOURCE_COLOURS.get(m.source, "grey")
            face = colour if m.filter == "linear" else "none"
            if m.engine != "numpy":
                ax.scatter(m.total_s * 1e3, m.errors[term].p99, marker="x", color="black", s=40, zorder=3)
                continue
            ax.scatter(m.total_s * 1e3, m.errors[term].p99, marker=MODEL_MARKERS.get(m.model, "o"),
                       facecolors=face, edgecolors=colour, s=28, alpha=0.75, linewidths=0.9)
        numpy_ms = [m for m in ms if m.engine == "numpy"]
        times = [m.total_s * 1e3 for m in numpy_ms]
        errs = [m.errors[term].p99 for m in numpy_ms]
        front = pareto_front(times, errs)
        fx = [times[i] for i in front]
        fy = [errs[i] for i in front]
        ax.step(fx + [max(times) * 1.5], fy + [fy[-1]], where="post", color="black", lw=1.4, zorder=4)
        ax.scatter(fx, fy, s=90, facecolors="none", edgecolors="black", linewidths=1.6, zorder=5)
        ax.set_xscale("log")
        ax.set_yscale("log")
        labels = [ax.annotate("\n".join(names), (times[i], errs[i]), fontsize=7, xytext=(8, 0),
                              textcoords="offset points", va="center", zorder=6,
                              arrowprops={"arrowstyle": "-", "color": "grey", "lw": 0.6, "shrinkA": 0, "shrinkB": 4},
                              bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.85})
                  for i, names in front_labels(front, times, errs,
                                               [f"{m.model} {m.source} {m.size} {m.filter}" for m in numpy_ms])]
        declutter(fig, labels)
        ax.set_xlabel("time per frame: diffuse-map build + render (ms, log)")
        what = "final colour" if term == "color" else "diffuse term"
        ax.set_ylabel(f"{what} error, 99th percentile (8-bit steps, log)")
        frame = ms[0].pixels
        ax.set_title(f"{scene} scene ({frame} object pixels): error against cost")
        ax.grid(True, which="both", alpha=0.3)
    handles = [Line2D([], [], ls="", marker="o", color=c, label=f"source {s}") for s, c in SOURCE_COLOURS.items()]
    handles += [Line2D([], [], ls="", marker=mk, color="grey", mfc="none", label=f"model {n}")
                for n, mk in MODEL_MARKERS.items()]
    handles += [Line2D([], [], ls="", marker="o", color="grey", label="filled: linear, hollow: point"),
                Line2D([], [], ls="", marker="x", color="black", label="reference engine (rate x frame)"),
                Line2D([], [], color="black", lw=1.4, marker="o", mfc="none", label="Pareto front")]
    fig.legend(handles=handles, loc="lower center", ncol=6, fontsize=8, frameon=False, bbox_to_anchor=(0.5, -0.06))
    _save(fig, out, "pareto")


def declutter(fig: Any, labels: Sequence[Any], gap: float = 1.0, reach: float = 150.0) -> None:
    """Place annotations (in order, each clear of those placed before it) so that no two text boxes
    overlap and each stays inside its axes: each takes the first offset from its point, right or
    left of it and up to ``reach`` points above or below, whose box is free; a moved label keeps
    a thin line to its point. ``gap``: points kept between boxes."""
    from matplotlib.text import Text

    fig.canvas.draw()  # the axes' limits, and so where each label lands, are settled by a draw
    renderer = fig.canvas.get_renderer()
    pad = gap * fig.dpi / 72.0
    placed: list[Any] = []

    def text_box(ann: Any) -> Any:
        return Text.get_window_extent(ann, renderer)  # the text alone, not its connecting line

    def free(ann: Any) -> bool:
        box = text_box(ann)
        inside = ann.axes.get_window_extent(renderer)
        if box.x0 < inside.x0 or box.x1 > inside.x1 or box.y0 < inside.y0 or box.y1 > inside.y1:
            return False
        return not any(box.x0 < p.x1 + pad and p.x0 - pad < box.x1 and box.y0 < p.y1 + pad and p.y0 - pad < box.y1
                       for p in placed)

    steps = [0.0] + [d * sign for d in range(4, int(reach) + 1, 4) for sign in (1, -1)]
    for ann in labels:
        for dy in steps:
            for dx, ha in ((8.0, "left"), (-8.0, "right")):
                ann.xyann = (dx, dy)
                ann.set_horizontalalignment(ha)
                if free(ann):
                    break
            else:
                continue
            break
        else:  # nowhere free within reach: right of the point, as drawn first
            ann.xyann = (8.0, 0.0)
            ann.set_horizontalalignment("left")
        placed.append(text_box(ann))


def label_boxes_overlap(fig: Any, labels: Sequence[Any]) -> bool:
    """Whether any two annotations' text boxes overlap (what :func:`declutter` prevents)."""
    from matplotlib.text import Text

    renderer = fig.canvas.get_renderer()
    boxes = [Text.get_window_extent(a, renderer) for a in labels]
    return any(a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1
               for k, a in enumerate(boxes) for b in boxes[k + 1:])


def front_labels(front: Sequence[int], times: Sequence[float], errs: Sequence[float], names: Sequence[str],
                 near: float = 0.06) -> list[tuple[int, list[str]]]:
    """The Pareto front's labels with points closer than ``near`` decades on both (log) axes merged
    into one label of several lines: ``[(index of the labelled point, names)]`` in front order."""
    out: list[tuple[int, list[str]]] = []
    for i in front:
        if out:
            j = out[-1][0]
            if (abs(math.log10(times[i] / times[j])) < near and abs(math.log10(errs[i] / errs[j])) < near):
                out[-1][1].append(names[i])
                continue
        out.append((i, [names[i]]))
    return out


def face_size_chart(out: Path, methods: Sequence[MethodResult], model: str = "r200") -> None:
    """Diffuse p99, diffuse max and specular p99 against face size, per source and filter (one model)."""
    plt = _plt()
    panels = [("diffuse", "p99", "diffuse term, 99th percentile"), ("diffuse", "max", "diffuse term, maximum"),
              ("specular", "p99", "specular term (lights scene), 99th percentile")]
    fig, axes = plt.subplots(1, 3, figsize=(17, 5.2))
    ms = [m for m in methods if m.model == model and m.engine == "numpy"]
    sizes = sorted({m.size for m in ms})
    for ax, (term, stat, title) in zip(axes, panels, strict=True):
        for scene in ("lights", "probe"):
            if term == "specular" and scene == "probe":
                continue  # the probe's reflection map is the probe itself, whatever the diffuse face size
            sources = sorted({m.source for m in ms if m.scene == scene})
            if term == "specular":
                # The specular term reads the reflection map alone, which each source builds its own
                # way (float or 8-bit accumulation): the lines differ by hundredths of a step, so one
                # is drawn, the first source's (float), labelled as the reflection map.
                sources = sources[:1]
            for source in sources:
                for filt, ls in (("linear", "-"), ("point", "--")):
                    pts = sorted((m.size, getattr(m.errors[term], stat)) for m in ms
                                 if (m.scene, m.source, m.filter) == (scene, source, filt))
                    if not pts:
                        continue
                    label = (f"{scene}: reflection map, {filt}" if term == "specular"
                             else f"{scene}: {source}, {filt}")
                    ax.plot([p[0] for p in pts], [p[1] for p in pts], ls, marker="o", ms=3.5,
                            color="black" if term == "specular" else SOURCE_COLOURS.get(source, "grey"),
                            alpha=0.9 if scene == "lights" else 0.6, lw=1.6 if scene == "lights" else 1.0,
                            label=label)
        ax.axvline(32, color="black", lw=1, ls=":")
        ax.text(32, 0.98, " 32x32 (chapter)", transform=ax.get_xaxis_transform(), fontsize=8, va="top")
        ax.axhline(1.0, color="grey", lw=1, ls=":")
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_xticks(sizes, [str(s) for s in sizes])
        ax.set_xlabel("cube face size (texels per edge, log2)")
        ax.set_ylabel("error (8-bit steps, log)")
        ax.set_title(f"{title} [{model}]", fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
    # One legend for all three panels, below them: inside a panel it covers lines, and the specular
    # panel's lines (the lights sources) are labelled by the same entries.
    labels: dict[str, Any] = {}
    for ax in axes:
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            labels.setdefault(label, handle)
    fig.legend(list(labels.values()), list(labels), loc="lower center", ncol=6, fontsize=8, frameon=False,
               bbox_to_anchor=(0.5, -0.1))
    _save(fig, out, "face_size")


def lights_cost_chart(out: Path, cost: Sequence[CostPoint], cross: float | None) -> None:
    """Cost per frame and diffuse error against the number of lights: cube map against multipass."""
    plt = _plt()
    n = [p.lights for p in cost]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(13, 5))
    a1.plot(n, [p.cube_s * 1e3 for p in cost], "o-", color="tab:orange", label="cube map: build 32x32 map + 1 render")
    a1.plot(n, [p.cube_build_s * 1e3 for p in cost], ":", color="tab:orange", label="  of which map build")
    measured = [p for p in cost if p.passes_measured == p.lights]
    extra = [p for p in cost if p.passes_measured != p.lights]
    a1.plot([p.lights for p in measured], [p.multipass_s * 1e3 for p in measured], "s-", color="tab:blue",
            label="multipass: N dot3 passes + 8-bit blend")
    if extra:
        last = measured[-1:] + extra
        a1.plot([p.lights for p in last], [p.multipass_s * 1e3 for p in last], "s--", color="tab:blue", mfc="none",
                label="multipass, extrapolated from the passes run")
    if cross is not None:
        a1.axvline(cross, color="black", ls="--", lw=1)
        a1.text(cross, 0.97, f"  crossover at N = {cross:.2g}", transform=a1.get_xaxis_transform(), fontsize=9,
                va="top")
    a1.set_xscale("log")
    a1.set_yscale("log")
    a1.set_xlabel("number of lights N (log)")
    a1.set_ylabel("time per frame (ms, log)")
    a1.set_title("cost against the number of lights (r200, numpy engine)")
    a1.grid(True, which="both", alpha=0.3)
    a1.legend(fontsize=8, loc="lower right")
    a2.plot(n, [p.cube_p99 for p in cost], "o-", color="tab:orange", label="cube map (8-bit accumulated)")
    a2.plot(n, [p.multipass_p99 for p in cost], "s-", color="tab:blue", label="multipass (8-bit framebuffer)")
    a2.set_xscale("log")
    a2.set_xlabel("number of lights N (log), total light colour fixed")
    a2.set_ylabel("diffuse error, 99th percentile (8-bit steps)")
    a2.set_title("accuracy: dim lights vanish in 8-bit per-light passes")
    a2.grid(True, which="both", alpha=0.3)
    a2.legend(fontsize=8)
    _save(fig, out, "lights_cost")


def _split(series: str, name: str) -> tuple[str, str]:
    """(panel, line) names of a sweep series: the last word picks the panel for multi-word series."""
    words = series.split()
    if len(words) == 1:
        return "", series
    return words[-1], " ".join(words[:-1])


SEAM_SHOWN = ("r200", "swiftshader")


def seam_spread(res: SweepResult, models: Sequence[str]) -> float:
    """The largest difference between ``models``' cube-seam series and r200's at the same point."""
    worst = 0.0
    for name, ys in res.series.items():
        model, rest = name.split(" ", 1)
        base = res.series.get(f"r200 {rest}")
        if model in models and base is not None:
            worst = max([worst, *(abs(a - b) for a, b in zip(ys, base, strict=True)
                                  if not (math.isnan(a) or math.isnan(b)))])
    return worst


def sweep_chart(out: Path, res: SweepResult) -> None:
    """One chart for one sweep: a panel per series group, thresholds dashed, boundaries marked."""
    plt = _plt()
    series = dict(res.series)
    if res.name == "cube_seam":  # float32 and ideal coincide with r200 here; keep the chart legible
        series = {k: v for k, v in series.items() if k.split()[0] in SEAM_SHOWN}
    panels: dict[str, list[str]] = {}
    for s in series:
        panels.setdefault(_split(s, res.name)[0], []).append(s)
    fig, axes = plt.subplots(1, len(panels), figsize=(6.8 * len(panels), 4.8), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, (panel, names) in zip(axes[0], panels.items(), strict=True):
        for k, s in enumerate(names):
            line = _split(s, res.name)[1]
            model = line.split()[0]
            colour = colours[k % len(colours)]
            xs = [x for x, y in zip(res.values, series[s], strict=True) if not math.isnan(y)]
            ys = [y for y in series[s] if not math.isnan(y)]
            ax.plot(xs, ys, MODEL_STYLES.get(model, "-"), marker=".", color=colour, label=line, lw=1.4)
            th = res.thresholds.get(s)
            key = s.replace(" ", ":") if res.name != "eye_scale" else s
            bvals = [res.boundaries.get(key)] if res.name != "eye_scale" else [
                res.boundaries.get(f"{s}:high"), res.boundaries.get(f"{s}:low")]
            if th is not None and res.name not in ("sh_ringing", "cube_seam"):
                ax.axhline(th, color=colour, lw=0.8, ls=(0, (4, 4)), alpha=0.7)
            for b in bvals:
                if b is not None and th is not None and res.name != "cube_seam":
                    ax.plot([b], [-th if res.name == "sh_ringing" else th], marker="v", ms=9, color=colour,
                            mec="black", zorder=5)
        if res.name == "cube_seam":
            if names[0] in res.thresholds:  # (a sweep read back from a hand-edited CSV may lack it)
                ax.axhline(res.thresholds[names[0]], color="black", lw=0.9, ls="--", label="threshold")
            ax.axvline(0, color="grey", lw=0.8)
            hidden = sorted({k.split()[0] for k in res.series} - set(SEAM_SHOWN))
            if hidden:
                ax.text(0.01, 0.99, f"{', '.join(hidden)}: within {seam_spread(res, hidden):.2f} step of r200 "
                        "(not drawn; sweeps.csv)", transform=ax.transAxes, fontsize=7, va="top")
        if res.name == "sh_ringing" and panel == "min":
            ax.axhline(0, color="black", lw=0.9, ls="--", label="zero (negative lobes below)")
        if res.log_x:
            ax.set_xscale("log")
        if res.name not in ("sh_ringing", "cube_seam", "flat_texel"):
            ax.set_yscale("log")
        ax.set_xlabel(res.parameter)
        ylabel = res.metric
        if res.name == "sh_ringing":
            ylabel = ("map minimum / brute-force peak" if panel == "min"
                      else "max |SH - brute force| / brute-force peak")
        ax.set_ylabel(ylabel)
        ax.set_title(f"{res.name}" + (f": {panel}" if panel else ""), fontsize=10)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"{res.name}: dashed = threshold per series, triangle = measured boundary", fontsize=10, y=1.01)
    _save(fig, out, f"sweep_{res.name}")


def write_all(out: Path, methods: Sequence[MethodResult], cost: Sequence[CostPoint],
              sweeps: dict[str, SweepResult], cross: float | None) -> None:
    """Every chart of the study into ``out``."""
    pareto_chart(out, methods)
    face_size_chart(out, methods)
    lights_cost_chart(out, cost, cross)
    for res in sweeps.values():
        sweep_chart(out, res)


__all__ = ["declutter", "face_size_chart", "label_boxes_overlap", "lights_cost_chart", "pareto_chart", "sweep_chart",
           "write_all"]
