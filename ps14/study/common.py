"""What every part of the study shares: the chapter's listing and plan, the scenes set up once,
the study's textures and term frames, error statistics against the float64 truth, timing, and the
result records that the charts draw.

The study's three stages import this module and never each other, except the top,
:mod:`ps14.study.runner`, which runs the other two (:mod:`ps14.study.sweeps`) and draws
(:mod:`ps14.study.charts`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ps14 import data
from ps14.cubemaps import (
    diffuse_from_lights,
    diffuse_from_probe_brute,
    diffuse_from_probe_sh,
    irradiance_sh,
    sh_from_lights,
)
from ps14.cubemaps.api import to_unorm8
from ps14.cubemaps.lights import DirectionalLight, Light
from ps14.machine import run
from ps14.program import Plan, plan
from ps14.render import ErrorStats
from ps14.render import load_probe as read_probe
from ps14.render import term_textures as render_term_textures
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


def chapter_listing() -> str:
    """The chapter's listing text (:func:`ps14.data.chapter_listing`)."""
    return data.chapter_listing()[0]


def chapter_plan() -> Plan:
    """The executable plan of the chapter's listing (parsed once per call; cache it yourself)."""
    return plan(chapter_listing())


def error_stats(out: F64, truth: F64, mask: NDArray[np.bool_]) -> ErrorStats:
    """:class:`~ps14.render.ErrorStats` of ``out`` against ``truth`` ((H, W, 3) in [0, 1]) over
    ``mask``, in 8-bit steps of the float output (the study measures before the framebuffer's own
    rounding, which :func:`ps14.render.error_vs_truth` includes)."""
    err = np.abs(out[..., :3] - truth[..., :3])[mask].max(axis=-1) * 255.0
    if err.size == 0:
        return ErrorStats(0.0, 0.0, 0.0, 0)
    return ErrorStats(float(err.mean()), float(np.percentile(err, 99)), float(err.max()), int(err.size))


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


def cube_texture(faces: NDArray[Any], filter: Filter = "linear") -> Texture:
    """A cube texture from (6, N, N, 3) uint8 or float faces (alpha appended), clamped at face edges."""
    one = 255 if faces.dtype == np.uint8 else 1.0
    alpha = np.full((*faces.shape[:-1], 1), one, dtype=faces.dtype)
    return texture_cube(np.concatenate([faces, alpha], axis=-1), filter=filter, address="clamp")


def static_textures(scene: ChapterScene) -> dict[int, Texture]:
    """Stages 0 (normal map) and 3 (base map with gloss), bilinear and wrapped as in the chapter scene."""
    return {0: texture_2d(scene.normal_texels(), filter="linear", address="wrap"),
            3: texture_2d(scene.base_texels(), filter="linear", address="wrap")}


#: The study's term names as :func:`ps14.render.term_textures` names them.
_RENDER_TERMS: dict[str, str] = {"color": "final", "diffuse": "diffuse", "specular": "specular"}


def term_textures(textures: dict[int, Texture], term: Term) -> dict[int, Texture]:
    """The textures of one term's frame: :func:`ps14.render.term_textures` (the reflection map,
    stage 2, black for ``diffuse``; the diffuse map, stage 4, black for ``specular``)."""
    return render_term_textures(textures, _RENDER_TERMS[term])


def render(program: Plan, inputs: SceneInputs | dict[str, F64], textures: dict[int, Texture], model: str,
           term: Term = "color", engine: Literal["numpy", "reference"] = "numpy") -> F64:
    """``Result.color`` (H, W, 4) of the listing with one term isolated (module docstring)."""
    return run(program, inputs, textures=term_textures(textures, term), profile=model, engine=engine).color


def render_terms(program: Plan, inputs: SceneInputs | dict[str, F64], textures: dict[int, Texture], model: str,
                 terms: Iterable[Term] = TERMS) -> dict[Term, F64]:
    """:func:`render` for each of ``terms``."""
    return {t: render(program, inputs, textures, model, t) for t in terms}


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

    env = read_probe(data.probe_path(name), face)
    peak = float(diffuse_from_probe_brute(_reduced_environment(env), 8).max())
    return env * (PROBE_PEAK / peak)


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
