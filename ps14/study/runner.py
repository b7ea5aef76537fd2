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
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ps14 import data
from ps14.cubemaps import (
    diffuse_from_lights,
    diffuse_from_probe_brute,
    diffuse_from_probe_sh,
    irradiance_sh,
    reflection_from_lights,
    sh_from_lights,
)
from ps14.cubemaps.api import to_unorm8
from ps14.cubemaps.lights import DirectionalLight, Light
from ps14.machine import run
from ps14.program import Plan, plan
from ps14.scenes import ChapterScene, GroundTruth, SceneInputs, ground_truth, scene_inputs
from ps14.textures.cubegeom import texel_directions
from ps14.textures.texture import Texture, texture_2d, texture_cube

F64 = NDArray[np.float64]
Filter = Literal["point", "linear"]
Term = Literal["color", "diffuse", "specular"]
TERMS: tuple[Term, ...] = ("color", "diffuse", "specular")

MODEL_NAMES: tuple[str, ...] = ("r200", "swiftshader", "float32", "ideal")
FILTERS: tuple[Filter, ...] = ("point", "linear")
LIGHT_SOURCES: tuple[str, ...] = ("float", "hardware", "sh9", "sh25")
PROBE_SOURCES: tuple[str, ...] = ("brute", "sh9", "sh25")
#: The probe of the ``probe`` scene (CC0, ps14/data/courtyard.exr, see ps14/data/README.md) and the
#: face size it is resampled to.
PROBE_NAME = "courtyard"
PROBE_FACE = 64
#: The probe is scaled so that its largest irradiance E/pi is this: the 8-bit maps then hold the
#: diffuse term unclipped, and only the direct view of the sun saturates the reflection map.
PROBE_PEAK = 0.85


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


def chapter_listing() -> str:
    """The chapter's listing text (:func:`ps14.data.chapter_listing`)."""
    return data.chapter_listing()[0]


def chapter_plan() -> Plan:
    """The executable plan of the chapter's listing (parsed once per call; cache it yourself)."""
    return plan(chapter_listing())


# -- error statistics -------------------------------------------------------------------------------


@dataclass(frozen=True)
class ErrorStats:
    """Error of one term over the object's pixels, in 8-bit steps (1/255).

    Attributes
    ----------
    mean, p99, max: of the per-pixel largest channel error.
    """

    mean: float
    p99: float
    max: float


def error_stats(out: F64, truth: F64, mask: NDArray[np.bool_]) -> ErrorStats:
    """:class:`ErrorStats` of ``out`` against ``truth`` ((H, W, 3) in [0, 1]) over ``mask``."""
    err = np.abs(out[..., :3] - truth[..., :3])[mask].max(axis=-1) * 255.0
    if err.size == 0:
        return ErrorStats(0.0, 0.0, 0.0)
    return ErrorStats(float(err.mean()), float(np.percentile(err, 99)), float(err.max()))


def term_truth(truth: GroundTruth, term: Term) -> F64:
    """The float64 value each rendered term is compared with (module docstring)."""
    if term == "color":
        return truth.color
    if term == "diffuse":
        return np.clip(truth.base * truth.diffuse, 0.0, 1.0)
    return np.clip(truth.gloss[..., None] * truth.specular, 0.0, 1.0)


def term_stats(outputs: dict[Term, F64], truth: GroundTruth) -> dict[Term, ErrorStats]:
    """Error statistics of each rendered term against its truth."""
    return {t: error_stats(v, term_truth(truth, t), truth.mask) for t, v in outputs.items()}


# -- textures -----------------------------------------------------------------------------------------


def cube_texture(faces: NDArray[Any], filter: Filter = "linear") -> Texture:
    """A cube texture from (6, N, N, 3) uint8 or float faces (alpha appended), clamped at face edges."""
    one = 255 if faces.dtype == np.uint8 else 1.0
    alpha = np.full((*faces.shape[:-1], 1), one, dtype=faces.dtype)
    return texture_cube(np.concatenate([faces, alpha], axis=-1), filter=filter, address="clamp")


_BLACK: list[Texture] = []


def black_cube() -> Texture:
    """A 1x1 black cube: binding it removes a term from the listing's output (cached)."""
    if not _BLACK:
        _BLACK.append(texture_cube(np.zeros((6, 1, 1, 4), dtype=np.uint8), filter="point", address="clamp"))
    return _BLACK[0]


def static_textures(scene: ChapterScene) -> dict[int, Texture]:
    """Stages 0 (normal map) and 3 (base map with gloss), bilinear and wrapped as in the chapter scene."""
    return {0: texture_2d(scene.normal_texels(), filter="linear", address="wrap"),
            3: texture_2d(scene.base_texels(), filter="linear", address="wrap")}


def term_textures(textures: dict[int, Texture], term: Term) -> dict[int, Texture]:
    """The textures with stage 2 (``diffuse``) or stage 4 (``specular``) replaced by :func:`black_cube`."""
    out = dict(textures)
    if term == "diffuse":
        out[2] = black_cube()
    elif term == "specular":
        out[4] = black_cube()
    return out


def render(program: Plan, inputs: SceneInputs | dict[str, F64], textures: dict[int, Texture], model: str,
           term: Term = "color", engine: Literal["numpy", "reference"] = "numpy") -> F64:
    """``Result.color`` (H, W, 4) of the listing with one term isolated (module docstring)."""
    return run(program, inputs, textures=term_textures(textures, term), profile=model, engine=engine).color


def render_terms(program: Plan, inputs: SceneInputs | dict[str, F64], textures: dict[int, Texture], model: str,
                 terms: Iterable[Term] = TERMS) -> dict[Term, F64]:
    """:func:`render` for each of ``terms``."""
    return {t: render(program, inputs, textures, model, t) for t in terms}


# -- diffuse and reflection maps per source ------------------------------------------------------------


def lights_diffuse(source: str, lights: Sequence[Light], ambient: Sequence[float], size: int,
                   centre: Sequence[float]) -> NDArray[Any]:
    """Diffuse map faces of the ``lights`` scene for ``source`` (module docstring)."""
    if source in ("float", "hardware"):
        return diffuse_from_lights(lights, ambient, size, source, centre)  # type: ignore[arg-type]
    order = {"sh9": 3, "sh25": 5}[source]
    coeffs = sh_from_lights(lights, ambient, order, centre)
    return to_unorm8(irradiance_sh(coeffs, texel_directions(size)))[0]


def probe_diffuse(source: str, env: F64, size: int) -> NDArray[np.uint8]:
    """Diffuse map faces of the ``probe`` scene for ``source``, stored 8-bit."""
    if source == "brute":
        faces = diffuse_from_probe_brute(env, size)
    else:
        faces = diffuse_from_probe_sh(env, size, order={"sh9": 3, "sh25": 5}[source])
    return to_unorm8(faces)[0]


def load_probe(name: str = PROBE_NAME, face: int = PROBE_FACE) -> F64:
    """The study's probe as (6, face, face, 3) float64 radiance, scaled to :data:`PROBE_PEAK`."""
    from ps14.scenes.chapter import _reduced_environment
    from ps14.textures import layouts

    faces, _ = layouts.read_cube(str(data.probe_path(name)), "auto", face)
    env = np.clip(np.asarray(faces, dtype=np.float64)[..., :3], 0.0, None)  # lossy EXR: tiny negatives
    peak = float(diffuse_from_probe_brute(_reduced_environment(env), 8).max())
    return env * (PROBE_PEAK / peak)


# -- timing -------------------------------------------------------------------------------------------


def timed(fn: Callable[..., Any], *args: Any, repeat: int = 3, budget: float = 1.0, **kwargs: Any,
          ) -> tuple[Any, float]:
    """``(fn(*args, **kwargs), seconds)``: the fastest of up to ``repeat`` calls, fewer when one call takes
    longer than ``budget`` seconds (a slow build is timed once: its noise is small against itself)."""
    best = math.inf
    value: Any = None
    for k in range(max(1, repeat)):
        t0 = time.perf_counter()
        value = fn(*args, **kwargs)
        dt = time.perf_counter() - t0
        best = min(best, dt)
        if k == 0 and dt > budget:
            break
    return value, best


# -- the method study ---------------------------------------------------------------------------------


@dataclass
class Setup:
    """One scene of the study with everything computed once: inputs, truth, static textures.

    Attributes
    ----------
    kind: ``"lights"`` or ``"probe"``.
    scene: the :class:`~ps14.scenes.ChapterScene` (its environment set for ``probe``).
    inputs, truth: :func:`~ps14.scenes.scene_inputs` and :func:`~ps14.scenes.ground_truth`.
    textures: stages 0 and 3.
    env: the probe (``probe`` only).
    """

    kind: str
    scene: ChapterScene
    inputs: SceneInputs
    truth: GroundTruth
    textures: dict[int, Texture]
    env: F64 | None = None


def make_setup(kind: str, frame: int, env: F64 | None = None, **scene_fields: Any) -> Setup:
    """A :class:`Setup` of the sphere at ``frame`` x ``frame`` pixels (``kind`` lights or probe)."""
    scene = ChapterScene("sphere", width=frame, height=frame, environment=env, **scene_fields)
    return Setup(kind, scene, scene_inputs(scene), ground_truth(scene), static_textures(scene), env)


@dataclass
class MethodResult:
    """One method's timings (seconds) and errors (8-bit steps), a row of ``study.csv``."""

    scene: str
    source: str
    model: str
    engine: str
    size: int
    filter: str
    build_s: float
    reflection_s: float
    frame_s: float
    pixels: int
    errors: dict[str, ErrorStats] = field(default_factory=dict)
    note: str = ""

    @property
    def total_s(self) -> float:
        """Diffuse-map build plus one frame: what the method costs per frame when rebuilt every frame."""
        return self.build_s + self.frame_s

    @property
    def label(self) -> str:
        return f"{self.model} {self.source} {self.size} {self.filter}" + (" ref" if self.engine != "numpy" else "")

    def row(self) -> dict[str, Any]:
        out: dict[str, Any] = {k: v for k, v in asdict(self).items() if k != "errors"}
        out["total_s"] = self.total_s
        for term, st in self.errors.items():
            for k, v in asdict(st).items():
                out[f"{term}_{k}"] = v
        return out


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
        """A small study that finishes in well under a minute."""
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


def pareto_front(times: Sequence[float], errors: Sequence[float]) -> list[int]:
    """Indices of the Pareto-optimal points (no other point is both faster and at least as accurate),
    ordered by time."""
    order = sorted(range(len(times)), key=lambda i: (times[i], errors[i]))
    front: list[int] = []
    best = math.inf
    for i in order:
        if errors[i] < best:
            front.append(i)
            best = errors[i]
    return front


# -- cost against the number of lights ------------------------------------------------------------------


def random_lights(count: int, total: Sequence[float] = (0.9, 0.85, 0.8), seed: int = 7) -> tuple[Light, ...]:
    """``count`` directional lights from random directions (seeded) sharing a fixed total colour, so the
    truth stays the same brightness whatever the count."""
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(count, 3))
    colour = tuple(float(c) / count for c in total)
    return tuple(DirectionalLight(tuple(v), colour) for v in d)  # type: ignore[arg-type]


def tangent_light(inputs: SceneInputs | dict[str, F64], l_world: F64) -> F64:
    """(H, W, 4) t5 for one unit world vector towards a light: ``(T.l, B.l, N.l, 0)`` from the rows t1-t3
    (the vertex shader's job on hardware, so multipass timings leave it out)."""
    t5 = np.zeros_like(inputs["t1"])
    t5[..., :3] = sum(inputs[f"t{row + 1}"][..., :3] * l_world[row] for row in range(3))
    return t5


def _hardware_cube(scene: ChapterScene, size: int) -> Texture:
    """The chapter's per-frame work for the diffuse map: build it (8-bit blend per light) and bind it."""
    return cube_texture(diffuse_from_lights(scene.lights, scene.ambient, size, "hardware", scene.center))


@dataclass
class CostPoint:
    """One light count of the cost experiment (seconds per frame; errors in 8-bit steps, diffuse term)."""

    lights: int
    cube_build_s: float
    cube_frame_s: float
    multipass_s: float
    passes_measured: int
    cube_p99: float
    multipass_p99: float

    @property
    def cube_s(self) -> float:
        return self.cube_build_s + self.cube_frame_s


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
    """Rows of dicts as CSV (the union of their keys, in first-seen order)."""
    keys: list[str] = []
    for r in rows:
        keys.extend(k for k in r if k not in keys)
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})


def run_study(cfg: StudyConfig | None = None, out_dir: str | Path = "docs/study", progress: bool = True,
              ) -> StudyResult:
    """Run the whole study and write its CSVs and charts into ``out_dir``.

    Files: ``study.csv`` (one row per method), ``lights_cost.csv``, ``sweeps.csv`` (every sweep point),
    ``boundaries.csv`` (measured against recorded), ``claims.csv``, and the PNG/SVG charts of
    :mod:`ps14.study.charts`.

    Raises
    ------
    Unavailable: matplotlib is not installed (checked first).
    """
    from ps14 import progress as bars
    from ps14.study import charts, sweeps

    charts.require_chart_library()  # before any work: a missing library must not cost a whole run
    cfg = cfg or StudyConfig()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    program = chapter_plan()
    n_methods = len(cfg.sizes) * len(cfg.filters) * len(cfg.models) * (len(cfg.light_sources)
                                                                        + len(cfg.probe_sources))
    total = n_methods + len(cfg.models) + len(cfg.light_counts) + len(sweeps.SWEEPS) + 2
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
        bar.set_postfix_str("charts")
        write_csv(out / "study.csv", [m.row() for m in methods])
        write_csv(out / "lights_cost.csv", [{**asdict(p), "cube_s": p.cube_s} for p in cost])
        write_csv(out / "sweeps.csv", [row for res in sweep_results.values() for row in res.rows()])
        write_csv(out / "boundaries.csv", sweeps.boundary_rows(sweep_results))
        write_csv(out / "claims.csv", claims["rows"])
        charts.write_all(out, methods, cost, sweep_results, crossover(cost))
        step()
    return StudyResult(methods, cost, sweep_results, claims, time.perf_counter() - t_start)


__all__ = ["DOT3_PASS_LISTING", "TERMS", "CostPoint", "ErrorStats", "MethodResult", "Setup",
           "StudyConfig", "StudyResult", "black_cube", "chapter_listing", "chapter_plan", "crossover",
           "cube_texture", "error_stats", "lights_cost", "load_probe", "make_setup", "measure_scene",
           "pareto_front", "random_lights", "render", "render_terms", "run_study", "term_stats", "term_textures",
           "term_truth", "timed", "write_csv"]
