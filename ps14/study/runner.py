"""The speed/accuracy study of the chapter scene: every method timed and measured against float64 truth.

A *method* is one choice of number model, engine, cube face size, cube filter and diffuse-map
source. For each, :func:`measure_method` times the map build and one frame and measures the error
of three terms against :func:`ps14.scenes.ground_truth`:

``color``
    the listing as printed, against ``truth.color``.
``diffuse``
    the same listing with a **black reflection cube** bound at stage 2, so ``r0 = base * diffuse``;
    compared with ``clamp(truth.base * truth.diffuse, 0, 1)``.
``specular``
    the same listing with a **black diffuse cube** bound at stage 4, so ``r0 = gloss * reflection``;
    compared with ``clamp(truth.gloss * truth.specular, 0, 1)``.

Errors are in 8-bit steps (1/255) of ``Result.color`` (before the framebuffer's own rounding), per
pixel the largest of the three channel errors, over the object's pixels only: mean, 99th
percentile and maximum.

Sources of the diffuse map
--------------------------
Scene ``lights`` (the chapter's four coloured lights, truth = the analytic sum):
``float`` (float32 map, float32 texture), ``hardware`` (8-bit saturating per-light blend),
``sh9`` / ``sh25`` (exact SH coefficients of the lights, evaluated at the texel centres, stored
8-bit). Scene ``probe`` (a real light probe as both the environment and the light, truth = exact
cosine convolution): ``brute`` (brute-force convolution), ``sh9``, ``sh25`` (SH projection), all
stored 8-bit as ``diffuse_cube_from_probe`` does.

Timings use ``time.perf_counter`` and keep the fastest of a few repeats; the machine is shared, so
only ratios measured in one run mean much.
"""

from __future__ import annotations

import csv
import math
import time
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from ps14.cubemaps import (
    diffuse_from_lights,
    reflection_from_lights,
)
from ps14.cubemaps.api import to_unorm8
from ps14.machine import run
from ps14.program import Plan, plan
from ps14.render import black_cube
from ps14.scenes import ChapterScene
from ps14.study.common import (
    FILTERS,
    LIGHT_SOURCES,
    MODEL_NAMES,
    PROBE_SOURCES,
    CostPoint,
    Filter,
    MethodResult,
    Setup,
    chapter_plan,
    cube_texture,
    error_stats,
    lights_diffuse,
    load_probe,
    make_setup,
    probe_diffuse,
    random_lights,
    render,
    render_terms,
    tangent_light,
    term_stats,
    term_truth,
    timed,
)
from ps14.textures.texture import Texture

#: Per-light multipass diffuse lighting of the same object (one pass per light, blended additively):
#: ``base * colour * saturate(n_map . l_tangent)``, the dot3 listing of the era with the light vector
#: in tangent space in t5 and its colour in c1.
DOT3_PASS_LISTING = """ps.1.4
def c0, 1,1,1,1
texld r0, t0            ; normal map
texcrd r1.xyz, t5       ; unit light vector, tangent space
texld r3, t0            ; base map
dp3_sat r2, r0_bx2, r1  ; N.L
mul r2.rgb, r2, c1      ; * light colour
mul r0.rgb, r2, r3      ; * base
+mov r0.a, c0.a
"""


# -- error statistics -------------------------------------------------------------------------------


# -- textures -----------------------------------------------------------------------------------------


# -- diffuse and reflection maps per source ------------------------------------------------------------


# -- timing -------------------------------------------------------------------------------------------


# -- the method study ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class StudyConfig:
    """What :func:`run_study` covers.

    Attributes
    ----------
    frame: square frame size in pixels for the method study.
    sizes: cube face sizes.
    models, filters, light_sources, probe_sources: the method axes.
    repeat: timing repeats (the fastest is kept).
    reference_patch: side of the patch the reference engine runs on, per model.
    light_counts: numbers of lights of the cost-against-lights experiment, and its frame size.
    cost_frame: frame of that experiment. max_passes: measure at most this many multipass passes per
        count and extrapolate linearly beyond (None = measure all).
    sweep_frame: frame of the stability sweeps.
    """

    frame: int = 256
    sizes: tuple[int, ...] = (8, 16, 32, 64, 128, 256)
    models: tuple[str, ...] = MODEL_NAMES
    filters: tuple[Filter, ...] = FILTERS
    light_sources: tuple[str, ...] = LIGHT_SOURCES
    probe_sources: tuple[str, ...] = PROBE_SOURCES
    repeat: int = 3
    reference_patch: int = 16
    light_counts: tuple[int, ...] = (1, 2, 5, 10, 20, 50, 100, 200, 500, 1000)
    cost_frame: int = 128
    max_passes: int | None = None
    sweep_frame: int = 64

    @classmethod
    def quick(cls) -> StudyConfig:
        """A small study: 64x64 frame, faces 8-32 (165 s on the loaded 2-core machine, docs/study.md)."""
        return cls(frame=64, sizes=(8, 16, 32), repeat=2, reference_patch=8, cost_frame=64, max_passes=20,
                   light_counts=(1, 2, 5, 10, 50, 200, 1000))

    @classmethod
    def medium(cls) -> StudyConfig:
        """Between quick and full: frame 128, faces up to 128."""
        return replace(cls(), frame=128, sizes=(8, 16, 32, 64, 128), cost_frame=96, max_passes=200)


def measure_scene(setup: Setup, cfg: StudyConfig, program: Plan, step: Callable[[], None]) -> list[MethodResult]:
    """Every (source, size, filter, model) method of one scene; ``step`` is called once per method."""
    results: list[MethodResult] = []
    sc = setup.scene
    sources = cfg.light_sources if setup.kind == "lights" else cfg.probe_sources
    centre = sc.center
    pixels = int(setup.truth.mask.sum())
    for source in sources:
        for size in cfg.sizes:
            if setup.kind == "lights":
                diff, build_s = timed(lights_diffuse, source, sc.lights, sc.ambient, size, centre,
                                      repeat=cfg.repeat)
                acc = "float" if source == "float" else "hardware"
                refl, refl_s = timed(reflection_from_lights, sc.lights, size, sc.exponent, sc.reflection_ambient,
                                     acc, centre, repeat=cfg.repeat)
            else:
                assert setup.env is not None
                diff, build_s = timed(probe_diffuse, source, setup.env, size, repeat=cfg.repeat)
                # The probe is the reflection map itself: only its 8-bit conversion is per frame.
                (refl, _), refl_s = timed(to_unorm8, setup.env, repeat=cfg.repeat)
            for filt in cfg.filters:
                tex = {**setup.textures, 2: cube_texture(refl, filt), 4: cube_texture(diff, filt)}
                for model in cfg.models:
                    _, frame_s = timed(render, program, setup.inputs, tex, model, repeat=cfg.repeat)
                    errors = term_stats(render_terms(program, setup.inputs, tex, model), setup.truth)
                    results.append(MethodResult(setup.kind, source, model, "numpy", size, filt, build_s, refl_s,
                                                frame_s, pixels, {str(k): v for k, v in errors.items()}))
                    step()
    return results


def measure_reference(setup: Setup, cfg: StudyConfig, program: Plan, numpy_rows: list[MethodResult],
                      step: Callable[[], None]) -> list[MethodResult]:
    """The reference (per-pixel) engine on a small central patch, per model: its pixel rate scaled to the
    frame, and a check that it agrees bit for bit with the numpy engine on that patch."""
    sc = setup.scene
    size = 32 if 32 in cfg.sizes else cfg.sizes[len(cfg.sizes) // 2]
    refl = reflection_from_lights(sc.lights, size, sc.exponent, sc.reflection_ambient, "hardware", sc.center)
    diff = lights_diffuse("hardware", sc.lights, sc.ambient, size, sc.center)
    tex = {**setup.textures, 2: cube_texture(refl, "linear"), 4: cube_texture(diff, "linear")}
    h = cfg.reference_patch
    c = sc.height // 2
    patch = {k: v[c - h // 2:c + h // 2, c - h // 2:c + h // 2] for k, v in setup.inputs.items()}
    out: list[MethodResult] = []
    for model in cfg.models:
        ref = run(program, patch, textures=tex, profile=model, engine="reference")
        _, ref_s = timed(run, program, patch, textures=tex, profile=model, engine="reference", repeat=1)
        vec = run(program, patch, textures=tex, profile=model, engine="numpy")
        same = ref.same_bits(vec)
        base = next(r for r in numpy_rows if (r.source, r.size, r.filter, r.model) == ("hardware", size, "linear",
                                                                                        model))
        frame_s = ref_s * (sc.width * sc.height) / (h * h)
        note = (f"per-pixel rate {h * h / ref_s:.0f} px/s on a {h}x{h} patch, scaled to the frame; "
                f"{'bit-identical to' if same else 'DIFFERS from'} numpy on the patch")
        out.append(replace(base, engine="reference", frame_s=frame_s, note=note))
        step()
    return out


# -- cost against the number of lights ------------------------------------------------------------------


def _hardware_cube(scene: ChapterScene, size: int) -> Texture:
    """The chapter's per-frame work for the diffuse map: build it (8-bit blend per light) and bind it."""
    return cube_texture(diffuse_from_lights(scene.lights, scene.ambient, size, "hardware", scene.center))


def lights_cost(counts: Sequence[int], frame: int = 128, size: int = 32, max_passes: int | None = None,
                model: str = "r200", repeat: int = 2, step: Callable[[], None] | None = None) -> list[CostPoint]:
    """The cube-map method (build an 8-bit hardware-accumulated diffuse map from N lights + one render of the
    chapter's listing) against N passes of :data:`DOT3_PASS_LISTING` blended into an 8-bit framebuffer.

    Both light the same bump-mapped sphere with the diffuse term only (a black reflection map is bound;
    the render costs the same). Multipass time is the shader runs and the saturating 8-bit blends; with
    ``max_passes``, only that many passes are run and the time scaled to N (linear in N by construction).
    The framebuffer starts at ``round(255 base ambient)``, the clear of an ambient pass.
    """
    cube_plan, dot3 = chapter_plan(), plan(DOT3_PASS_LISTING)
    out: list[CostPoint] = []
    for n in counts:
        setup = make_setup("lights", frame, lights=random_lights(n))
        sc = setup.scene
        dirs, cols = sc.light_vectors()
        diff_tex, build_s = timed(_hardware_cube, sc, size, repeat=repeat)
        tex = {**setup.textures, 2: black_cube(), 4: diff_tex}
        img, frame_s = timed(render, cube_plan, setup.inputs, tex, model, repeat=repeat)
        cube_err = error_stats(img, term_truth(setup.truth, "diffuse"), setup.truth.mask).p99
        inputs = dict(setup.inputs)
        acc = np.floor(255.0 * np.clip(setup.truth.base * np.asarray(sc.ambient), 0, 1) + 0.5).astype(np.int64)
        measured = n if max_passes is None else min(n, max_passes)
        # One untimed pass first: a setup's first run prepares its textures' sampler tables, which
        # would otherwise be charged to the smallest N alone (19.8 ms at N = 1 against 11.7 at N = 2).
        warm = {**inputs, "t5": tangent_light(setup.inputs, dirs[0])} if n else inputs
        run(dot3, warm, constants={"c1": (*cols[0], 1.0)} if n else None, textures=setup.textures,
            profile=model, engine="numpy")
        spent = 0.0
        for k in range(n):
            inputs["t5"] = tangent_light(setup.inputs, dirs[k])
            consts = {"c1": (*cols[k], 1.0)}
            t0 = time.perf_counter()
            res = run(dot3, inputs, constants=consts, textures=setup.textures, profile=model, engine="numpy")
            acc = np.minimum(255, acc + res.rgba8[..., :3])  # the saturating additive blend
            if k < measured:
                spent += time.perf_counter() - t0
        multi_s = spent * n / measured
        multi_err = error_stats(acc / 255.0, term_truth(setup.truth, "diffuse"), setup.truth.mask).p99
        out.append(CostPoint(n, build_s, frame_s, multi_s, measured, cube_err, multi_err))
        if step:
            step()
    return out


def crossover(points: Sequence[CostPoint]) -> float | None:
    """The light count where the cube-map method becomes cheaper than multipass (log-log interpolation
    between the two counts that bracket the sign change), None when it never does; 1.0 or less when it
    is cheaper from the first count on (the value returned is then the first count)."""
    diff = [math.log(p.multipass_s / p.cube_s) for p in points]
    if diff[0] >= 0:
        return float(points[0].lights)
    for a, b, da, db in zip(points, points[1:], diff, diff[1:], strict=False):
        if da < 0 <= db:
            t = -da / (db - da)
            return float(math.exp(math.log(a.lights) + t * (math.log(b.lights) - math.log(a.lights))))
    return None


# -- the whole study ------------------------------------------------------------------------------------


@dataclass
class StudyResult:
    """Everything :func:`run_study` measured."""

    methods: list[MethodResult]
    cost: list[CostPoint]
    sweeps: dict[str, Any]
    claims: dict[str, Any]
    seconds: float


def write_csv(path: Path, rows: list[dict[str, Any]]) -> None:
    """Rows of dicts as CSV (the union of their keys, in first-seen order), as part of the active
    :class:`ps14.outputs.OutputSet` (or a set of its own)."""
    import io

    from ps14.outputs import OutputSet

    keys: list[str] = []
    for r in rows:
        keys.extend(k for k in r if k not in keys)
    fh = io.StringIO(newline="")
    w = csv.DictWriter(fh, fieldnames=keys)
    w.writeheader()
    for r in rows:
        w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    with OutputSet.join() as outs:
        outs.write_text(path, fh.getvalue())


def run_study(cfg: StudyConfig | None = None, out_dir: str | Path = "docs/study", progress: bool = True,
              ) -> StudyResult:
    """Run the whole study and write its CSVs and charts into ``out_dir``.

    Files: ``study.csv`` (one row per method), ``lights_cost.csv``, ``sweeps.csv`` (every sweep point),
    ``boundaries.csv`` (measured against recorded), ``claims.csv``, ``ps11.csv`` (the chapter's cube
    terms in ps.1.1 form against the ps.1.4 listing, :mod:`ps14.study.ps11`), and the PNG/SVG charts
    of :mod:`ps14.study.charts`.

    Raises
    ------
    Unavailable: matplotlib is not installed (checked first).
    """
    from ps14 import progress as bars
    from ps14.outputs import OutputSet, check_folder
    from ps14.study import charts, ps11, sweeps

    charts.require_chart_library()  # before any work: a missing library must not cost a whole run
    cfg = cfg or StudyConfig()
    out = Path(out_dir)
    check_folder(out)  # before the long run: a file in the way is an error now, not at the end
    t_start = time.perf_counter()
    program = chapter_plan()
    n_methods = len(cfg.sizes) * len(cfg.filters) * len(cfg.models) * (len(cfg.light_sources)
                                                                        + len(cfg.probe_sources))
    total = n_methods + len(cfg.models) + len(cfg.light_counts) + len(sweeps.SWEEPS) + 3
    with bars.bar(total, "ps14 study", "step", hide=not progress) as bar:
        def step() -> None:
            bar.update(1)

        bar.set_postfix_str("lights scene")
        lights = make_setup("lights", cfg.frame)
        methods = measure_scene(lights, cfg, program, step)
        methods += measure_reference(lights, cfg, program, methods, step)
        bar.set_postfix_str("probe scene")
        probe = make_setup("probe", cfg.frame, env=load_probe())
        methods += measure_scene(probe, cfg, program, step)
        bar.set_postfix_str("cost vs lights")
        cost = lights_cost(cfg.light_counts, cfg.cost_frame, max_passes=cfg.max_passes, step=step)
        sweep_results: dict[str, Any] = {}
        for name, fn in sweeps.SWEEPS.items():
            bar.set_postfix_str(f"sweep {name}")
            sweep_results[name] = fn(frame=cfg.sweep_frame)
            step()
        bar.set_postfix_str("claims")
        claims = sweeps.reflection_variants(frame=cfg.sweep_frame)
        step()
        bar.set_postfix_str("ps.1.1 form")
        ps11_rows = ps11.ps11_form(frame=cfg.sweep_frame, models=tuple(cfg.models))
        step()
        bar.set_postfix_str("charts")
        with OutputSet():  # every CSV and chart, or none
            write_csv(out / "study.csv", [m.row() for m in methods])
            write_csv(out / "lights_cost.csv", [{**asdict(p), "cube_s": p.cube_s} for p in cost])
            write_csv(out / "sweeps.csv", [row for res in sweep_results.values() for row in res.rows()])
            write_csv(out / "boundaries.csv", sweeps.boundary_rows(sweep_results))
            write_csv(out / "claims.csv", claims["rows"])
            write_csv(out / "ps11.csv", ps11_rows)
            charts.write_all(out, methods, cost, sweep_results, crossover(cost))
        step()
    return StudyResult(methods, cost, sweep_results, claims, time.perf_counter() - t_start)


__all__ = ["DOT3_PASS_LISTING", "StudyConfig", "StudyResult", "crossover", "lights_cost", "measure_scene",
           "run_study", "write_csv"]
