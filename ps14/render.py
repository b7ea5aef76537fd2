"""Frames of a listing on the built-in scene: what ``ps14 demo`` and ``ps14 run`` draw.

:func:`render` runs a listing over every pixel of a :class:`~ps14.scenes.ChapterScene` and
composites the result over the scene's background (off the object, and where texkill discarded a
pixel, the framebuffer keeps the background). :func:`render_terms` adds the chapter listing's two
terms, and :func:`demo` is the whole ``ps14 demo`` frame set with timings and the error against the
float64 ground truth.

The diffuse-only and specular-only frames
-----------------------------------------
The listing ends with ``mul r1.rgb, r3.a, r2`` (gloss x reflection) and ``mad r0.rgb, r3, r4, r1``
(base x diffuse + specular). Its terms are rendered by running **the same listing, unchanged**,
with one cube map replaced by a black one (every texel 0):

- diffuse-only: the reflection map (stage 2) black, so ``r1 = gloss x 0 = 0`` exactly in every
  model and ``r0 = base x diffuse``, rounded as in the full frame;
- specular-only: the diffuse map (stage 4) black, so ``r0 = 0 + gloss x reflection``.

No instruction is edited or removed, so both are what the listing computes for that term with
the precision of the full frame; the only difference from the full frame's split is the one
rounding of ``mad``, which then rounds one term instead of the sum (the two terms add up to the
full frame within one step of the model, before saturation). Making the base map white instead
would change the diffuse term, so it is not done.

Error figures
-------------
:func:`error_vs_truth`: per object pixel, the largest of the r, g, b differences between the
8-bit frame and 255 x the truth's colour (so "steps" are 8-bit framebuffer steps), then the mean,
99th percentile and maximum over the object pixels.
"""

from __future__ import annotations

import contextlib
import dataclasses
import os
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ps14.data import chapter_listing
from ps14.machine import EngineName, Result, run
from ps14.models import NumberModel
from ps14.program import Plan
from ps14.scenes import ChapterScene, ground_truth, scene_inputs
from ps14.scenes.inputs_file import InputsFile
from ps14.scenes.objects import FRAME_SIZE
from ps14.scenes.truth import GroundTruth
from ps14.shader import Shader
from ps14.textures.io import to_uint8
from ps14.textures.texture import Texture, texture_2d, texture_cube

#: Stages of the chapter listing's cube maps (its "; Stages:" header).
REFLECTION_STAGE, DIFFUSE_STAGE = 2, 4
#: The frames :func:`render_terms` makes.
TERMS = ("final", "diffuse", "specular")
#: The demo's default frame size (that of ``ps14 run`` and ``trace``), and the amplification of its
#: difference image.
DEMO_SIZE = FRAME_SIZE
DEMO_AMPLIFY = 16
#: Face size of the reflection map made from a probe (the diffuse map uses the scene's cube_size):
#: a reflection shows the environment sharply, so it needs more texels than the chapter's 32.
PROBE_REFLECTION_SIZE = 128
#: The probe's face size before the diffuse convolution (brute force is O(N_in^2 N_out^2); an
#: irradiance map needs no finer input), and the diffuse map's peak after the probe's exposure.
PROBE_DIFFUSE_INPUT = 64
PROBE_PEAK = 0.85


Progress = Callable[[str, float], None]


@dataclass(frozen=True)
class Frame:
    """A rendered frame.

    Attributes
    ----------
    rgba8: (H, W, 4) uint8, the framebuffer: the run's A8R8G8B8 output on shaded pixels, the
        background (rounded to 8 bits) elsewhere.
    color: (H, W, 4) float64 in [0, 1], the same before the 8-bit rounding (a float target).
    shaded: (H, W) bool, pixels that show the listing's output: on the object and not killed.
    mask: (H, W) bool, pixels on the object (all True without a scene).
    result: the :class:`~ps14.Result` of the run (uncomposited, with ``killed`` and ``depth``).
    """

    rgba8: NDArray[np.uint8]
    color: NDArray[np.float64]
    shaded: NDArray[np.bool_]
    mask: NDArray[np.bool_]
    result: Result


def composite(result: Result, mask: NDArray[np.bool_] | None = None,
              background: NDArray[np.float64] | None = None) -> Frame:
    """Put a run's output over a background where it does not shade: off ``mask`` and where killed.

    Without ``mask`` every pixel is shaded; without ``background`` the background is black with
    alpha 0 (what :class:`~ps14.Result` already holds for killed pixels).
    """
    shape = result.color.shape[:-1]
    on = np.ones(shape, dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    shaded = on & ~result.killed
    bg = np.zeros(shape + (4,)) if background is None else np.asarray(background, dtype=np.float64)
    color = np.where(shaded[..., None], result.color, bg)
    rgba8 = np.where(shaded[..., None], result.rgba8, to_uint8(bg))
    return Frame(rgba8, color, shaded, on, result)


def chapter_maps(scene: ChapterScene) -> dict[int, Texture]:
    """The listing's 2-D maps alone (stages 0 and 3), as :func:`ps14.scenes.chapter_textures` makes them."""
    return {
        0: texture_2d(scene.normal_texels(), filter="linear", address="wrap"),
        3: texture_2d(scene.base_texels(), filter="linear", address="wrap"),
    }


def light_textures(scene: ChapterScene) -> dict[int, Texture]:
    """The chapter's four textures, both cube maps built from the scene's lights (every frame)."""
    from ps14.scenes import chapter_textures

    return chapter_textures(scene)


def load_probe(path: str | os.PathLike[str], size: int = PROBE_REFLECTION_SIZE) -> NDArray[np.float64]:
    """A light probe file (any cube layout: lat-long, angular, cross, DDS, EXR, HDR) as (6, N, N, 3)
    linear float faces, resampled with filtering; negative values (lossy EXR) become 0."""
    from ps14.textures import layouts

    faces, _ = layouts.read_cube(path, "auto", size)
    raw = np.asarray(faces)
    f = raw[..., :3].astype(np.float64)
    if raw.dtype == np.uint8:
        f /= 255.0
    return np.clip(f, 0.0, None)


@dataclass(frozen=True)
class ProbeLighting:
    """A probe made ready for the listing (:func:`probe_textures`).

    Attributes
    ----------
    environment: (6, N, N, 3) float64 radiance after the exposure: what the reflection map holds
        before 8-bit storage and what the ground truth is computed from.
    textures: the listing's four textures.
    exposure: the factor applied to the probe's radiance.
    clipped: share of the reflection map's texel channels above 1.0 (saturated to 255).
    """

    environment: NDArray[np.float64]
    textures: dict[int, Texture]
    exposure: float
    clipped: float


def probe_textures(scene: ChapterScene, environment: NDArray[np.float64], method: str = "sh9",
                   peak: float | None = PROBE_PEAK) -> ProbeLighting:
    """The listing's textures lit by a probe.

    The reflection map is the environment itself, the diffuse map its convolution by ``method``
    (``sh9``, ``sh25`` or ``brute``, from the probe resampled to 64 per face) at the scene's
    ``cube_size``; both 8-bit and bilinear like the chapter's maps. HDR probes hold radiances far
    above 1, which 8-bit maps cannot: with ``peak`` the probe is first scaled so that the diffuse
    map's largest value is ``peak`` (the diffuse term then fits unclipped, and only the brightest
    parts of the reflection saturate; the convolution is linear, so scaling before or after it is
    the same). ``peak=None`` keeps the probe's values.
    """
    from ps14.cubemaps import probe_method
    from ps14.cubemaps.api import to_unorm8
    from ps14.textures.layouts import resample_cube

    env = np.asarray(environment, dtype=np.float64)
    small = env if env.shape[1] <= PROBE_DIFFUSE_INPUT else resample_cube(env, PROBE_DIFFUSE_INPUT)
    diffuse = np.asarray(probe_method(method)(small, size=scene.cube_size), dtype=np.float64)
    top = float(diffuse.max(initial=0.0))
    exposure = peak / top if peak is not None and top > 0 else 1.0
    env = env * exposure
    diff8, _ = to_unorm8(diffuse, exposure)
    refl8, clip = to_unorm8(env)
    tex = chapter_maps(scene)
    tex[REFLECTION_STAGE] = texture_cube(refl8, format="X8R8G8B8", filter="linear")
    tex[DIFFUSE_STAGE] = texture_cube(diff8, format="X8R8G8B8", filter="linear")
    return ProbeLighting(env, tex, exposure, clip.clipped_fraction)


def black_cube() -> Texture:
    """A cube map whose every texel is 0 (one texel per face is enough: every lookup reads 0)."""
    return texture_cube(np.zeros((6, 1, 1, 3), dtype=np.uint8), format="X8R8G8B8", filter="linear")


def term_textures(textures: Mapping[int, Any], term: str, reflection_stage: int = REFLECTION_STAGE,
                  diffuse_stage: int = DIFFUSE_STAGE) -> dict[int, Any]:
    """The textures of a term frame (module docstring): ``final`` as given, ``diffuse`` with the
    reflection map black, ``specular`` with the diffuse map black."""
    out = dict(textures)
    if term == "diffuse":
        out[reflection_stage] = black_cube()
    elif term == "specular":
        out[diffuse_stage] = black_cube()
    elif term != "final":
        raise ValueError(f"unknown term {term!r}; terms are {', '.join(TERMS)}")
    return out


def render(listing: str | Shader | Plan, scene: ChapterScene, profile: str = "r200", engine: EngineName = "numpy", *,
           textures: Mapping[int, Any] | None = None, inputs: Mapping[str, Any] | None = None,
           constants: Mapping[str, Any] | None = None, bump: Mapping[int, Any] | None = None) -> Frame:
    """Run a listing on every pixel of ``scene`` and composite it over the background.

    Parameters
    ----------
    listing: text or a :class:`~ps14.Shader`.
    scene: the scene (its inputs, background and, by default, its textures).
    profile, engine: as for :func:`ps14.run`.
    textures: ``{stage: texture}``; default the chapter's (:func:`light_textures`).
    inputs: the scene's :func:`~ps14.scenes.scene_inputs` when already computed.
    constants, bump: as for :func:`ps14.run`.
    """
    regs = inputs if inputs is not None else scene_inputs(scene)
    tex = textures if textures is not None else light_textures(scene)
    result = run(listing, regs, constants, tex, bump, profile, engine)
    # SceneInputs carry the object mask and background; plain register dicts get the scene's.
    mask = getattr(regs, "mask", None)
    if mask is None:
        mask = scene.hit().mask
    bg = getattr(regs, "background", None)
    if bg is None:
        from ps14.scenes.chapter import background

        bg = background(scene.width, scene.height)
    return composite(result, mask, bg)


def render_terms(listing: str | Shader | Plan, scene: ChapterScene, profile: str = "r200", engine: EngineName = "numpy",
                 *, textures: Mapping[int, Any] | None = None, inputs: Mapping[str, Any] | None = None,
                 progress: Progress | None = None) -> dict[str, Frame]:
    """``{"final", "diffuse", "specular"}`` frames of the chapter listing (module docstring)."""
    regs = inputs if inputs is not None else scene_inputs(scene)
    tex = textures if textures is not None else light_textures(scene)
    out: dict[str, Frame] = {}
    for term in TERMS:
        t = time.perf_counter()
        out[term] = render(listing, scene, profile, engine, textures=term_textures(tex, term), inputs=regs)
        if progress:
            progress(f"render {term} ({profile})", time.perf_counter() - t)
    return out


def render_inputs(listing: str | Shader | Plan, scene: ChapterScene, profile: str = "r200",
                  engine: EngineName = "numpy", *, textures: Mapping[int, Any] | None = None,
                  inputs: Mapping[str, Any] | None = None, constants: Mapping[str, Any] | None = None,
                  bump: Mapping[int, Any] | None = None) -> Frame:
    """:func:`render` on the scene, or with ``inputs`` (e.g. from :func:`ps14.scenes.load_inputs`)
    run as given: no background, every pixel shaded unless killed."""
    if inputs is None:
        return render(listing, scene, profile, engine, textures=textures, constants=constants, bump=bump)
    result = run(listing, inputs, constants, textures, bump, profile, engine)
    return composite(result)


#: Output kinds of :func:`write_outputs`, in writing order.
OUTPUT_KINDS = ("rgba8", "float", "depth", "kill")


def outputs_of(program: Plan, out: str, float_path: str | None = None, depth: str | None = None,
               kill: str | None = None) -> dict[str, str]:
    """``{kind: path}`` of a run's files: the 8-bit image, the float one when asked, and the depth
    and kill images of programs with texdepth / texkill (named ``STEM_depth.png`` /
    ``STEM_kill.png`` beside ``out`` when not given).

    Raises
    ------
    InputError: a depth or kill file asked of a program without texdepth / texkill.
    """
    from ps14.diagnostics import InputError

    stem = os.path.splitext(out)[0]
    paths = {"rgba8": out}
    if float_path:
        paths["float"] = float_path
    if depth and not program.uses_texdepth:
        raise InputError(f"--depth {depth}: the program has no texdepth, so it writes no depth")
    if kill and not program.uses_texkill:
        raise InputError(f"--kill {kill}: the program has no texkill, so it discards nothing")
    if program.uses_texdepth:
        paths["depth"] = depth or f"{stem}_depth.png"
    if program.uses_texkill:
        paths["kill"] = kill or f"{stem}_kill.png"
    return paths


def _image(a: NDArray[Any], channels: bool = True) -> NDArray[Any]:
    """A run's per-pixel array as an image: (H, W, ...) as it is, a batch (n, ...) as one row, a
    single pixel as 1 x 1. ``channels``: the last axis holds components, not pixels."""
    from ps14.diagnostics import InputError

    lead = a.shape[:-1] if channels else a.shape
    if len(lead) == 2:
        return a
    if len(lead) in (0, 1):
        return a.reshape((1, -1) + (a.shape[-1:] if channels else ()))
    raise InputError(f"the inputs have pixel shape {lead}; an image file needs (H, W), (n,) or one pixel")


def write_outputs(frame: Frame, paths: Mapping[str, str]) -> list[tuple[str, str]]:
    """Write a frame's files (:func:`outputs_of`), all or none (:class:`ps14.outputs.OutputSet`),
    folders created; returns ``[(description, path)]``. Depth is 1.0 (the cleared depth buffer)
    where nothing was drawn."""
    from ps14.outputs import OutputSet
    from ps14.textures.io import write_image

    written: list[tuple[str, str]] = []
    with OutputSet.join():
        for kind in OUTPUT_KINDS:
            path = paths.get(kind)
            if not path:
                continue
            write_image(path, _image(_kind_pixels(kind, frame), channels=kind in ("rgba8", "float")))
            written.append((_KIND_FILES[kind][0], path))
    return written


#: Pixels per band of :func:`render_to_files` (a frame is built, run and written this many pixels
#: at a time): the scene's per-pixel geometry, the eight input registers and the run's outputs
#: take about 1.5 KiB a pixel at peak, so a band of 2^19 pixels stays under 1 GiB whatever the
#: frame size (BENCHMARKS.md, "Peak memory of ps14 run").
BAND_PIXELS = 1 << 19


def bands(width: int, height: int, band_pixels: int = BAND_PIXELS) -> list[tuple[int, int]]:
    """Row bands ``[(y0, y1), ...]`` covering a ``width`` x ``height`` frame, each about
    ``band_pixels`` pixels (at least one row).

    A band gives the same bits as the whole frame: every input is computed per pixel, and the 2x2
    quads that give texture derivatives (:func:`ps14.run`: an image with even sides) stay as they
    are: when the frame has even sides every band has an even number of rows (whole quads); when
    its width is even but its height odd (no quads) every band has an odd number of rows (no
    quads either); with an odd width no image has quads.
    """
    rows = max(1, int(band_pixels) // max(1, width))
    if rows >= height:
        return [(0, height)]
    if width % 2 == 0 and height % 2 == 0:
        step = max(2, rows - rows % 2)
        return [(y, min(y + step, height)) for y in range(0, height, step)]
    if width % 2 == 0:
        # An odd number of odd heights sums to the odd height.
        n = -(-height // rows)
        n += 1 - n % 2
        base = height // n
        base -= 1 - base % 2
        heights = [base] * n
        extra = (height - base * n) // 2  # even remainder, spread two rows at a time
        for i in range(extra):
            heights[i % n] += 2
        out, y = [], 0
        for h in heights:
            out.append((y, y + h))
            y += h
        return out
    return [(y, min(y + rows, height)) for y in range(0, height, rows)]


@dataclass(frozen=True)
class FilesSummary:
    """What :func:`render_to_files` did: the engine that ran, pixels texkill discarded, files written
    as ``[(description, path)]``."""

    engine: str
    killed: int
    written: list[tuple[str, str]]


#: Description, channels and dtype of each output kind's file (:func:`write_outputs`).
_KIND_FILES: dict[str, tuple[str, int, Any]] = {
    "rgba8": ("8-bit rgba", 4, np.uint8),
    "float": ("float rgba", 4, np.float32),
    "depth": ("texdepth depth", 1, np.float32),
    "kill": ("texkill mask, 255 = discarded", 1, np.uint8),
}


def _kind_pixels(kind: str, frame: Frame) -> NDArray[Any]:
    """The pixels of one output kind of a (band of a) frame; depth is 1.0 where nothing was drawn."""
    res = frame.result
    if kind == "rgba8":
        return frame.rgba8
    if kind == "float":
        return frame.color.astype(np.float32)
    if kind == "depth":
        d = np.ones(res.killed.shape) if res.depth is None else np.where(frame.shaded, res.depth, 1.0)
        return d.astype(np.float32)
    return np.where(res.killed & frame.mask, 255, 0).astype(np.uint8)


def render_to_files(listing: str | Shader | Plan, scene: ChapterScene, paths: Mapping[str, str],
                    profile: str | NumberModel = "r200", engine: EngineName = "numpy", *,
                    textures: Mapping[int, Any] | None = None, constants: Mapping[str, Any] | None = None,
                    bump: Mapping[int, Any] | None = None, band_pixels: int = BAND_PIXELS) -> FilesSummary:
    """:func:`render` of ``scene`` straight into files, band by band of rows (:func:`bands`), so that
    memory stays bounded by the band whatever the frame size: each band's scene inputs are built,
    run (only r0 kept) and composited, and its rows streamed into every output file
    (:class:`ps14.textures.io.ImageWriter`). The files are the same bits as :func:`render` and
    :func:`write_outputs` give; they are written all or none (:class:`ps14.outputs.OutputSet`).

    Parameters
    ----------
    paths: ``{kind: path}`` of :func:`outputs_of` (``.dds`` is refused: it cannot stream).
    engine: as for :func:`ps14.run`; ``auto`` is decided once, for the whole frame.
    band_pixels: pixels per band (never changes a result).
    """
    tex = textures if textures is not None else light_textures(scene)

    def band(y0: int, y1: int) -> tuple[Mapping[str, Any], Any, Any]:
        regs = scene_inputs(scene, (y0, y1))
        return regs, regs.mask, regs.background

    return _bands_to_files(listing, (scene.height, scene.width), band, paths, profile, engine, tex, constants,
                           bump, band_pixels)


def inputs_to_files(listing: str | Shader | Plan, inputs: InputsFile, paths: Mapping[str, str],
                    profile: str | NumberModel = "r200", engine: EngineName = "numpy", *,
                    textures: Mapping[int, Any] | None = None, constants: Mapping[str, Any] | None = None,
                    bump: Mapping[int, Any] | None = None, band_pixels: int = BAND_PIXELS) -> FilesSummary:
    """:func:`render_inputs` of an inputs file (:func:`ps14.scenes.inputs_file.open_inputs`) straight
    into files, band by band as :func:`render_to_files` does: each band's registers are read from
    the file, run and streamed into the outputs, so memory stays bounded by the band. Every pixel
    is shaded unless killed (no scene, no background). An image ``(H, W)`` runs in bands of rows; a
    batch ``(N,)`` in bands of pixels, its one-row output images assembled before they are written
    (at most 25 bytes a pixel, :data:`ps14.limits.MAX_BATCH`). The files are the same bits as
    :func:`render_inputs` and :func:`write_outputs` give, all or none.
    """

    def band(y0: int, y1: int) -> tuple[Mapping[str, Any], Any, Any]:
        return inputs.read(y0, y1), None, None

    return _bands_to_files(listing, inputs.shape, band, paths, profile, engine, textures, constants, bump,
                           band_pixels)


Band = Callable[[int, int], tuple[Mapping[str, Any], Any, Any]]


def _bands_to_files(listing: str | Shader | Plan, shape: tuple[int, ...], band: Band, paths: Mapping[str, str],
                    profile: str | NumberModel, engine: EngineName, tex: Mapping[int, Any] | None,
                    constants: Mapping[str, Any] | None, bump: Mapping[int, Any] | None,
                    band_pixels: int) -> FilesSummary:
    """The band loop of :func:`render_to_files` and :func:`inputs_to_files`: ``band(y0, y1)`` gives a
    band's registers with its object mask and background (None: every pixel shaded, black)."""
    from ps14.machine import choose_engine, prepare
    from ps14.outputs import OutputSet
    from ps14.textures.io import ImageWriter

    batch = len(shape) == 1
    h, w = (1, shape[0]) if batch else (shape[0], shape[1])
    plan_bands = ([(k, min(k + band_pixels, shape[0])) for k in range(0, shape[0], max(1, band_pixels))]
                  if batch else bands(w, h, band_pixels))
    killed = 0
    name = ""
    rows: dict[str, list[NDArray[Any]]] = {}  # a batch's output pixels, until its one row is written
    # The writers close (ExitStack) before the set verifies and renames the files.
    with OutputSet.join() as outs, contextlib.ExitStack() as stack:
        writers = {}
        for kind in OUTPUT_KINDS:
            if paths.get(kind):
                _, channels, dtype = _KIND_FILES[kind]
                writers[kind] = stack.enter_context(ImageWriter(paths[kind], w, h, channels, dtype, outs))
        for y0, y1 in plan_bands:
            regs, mask, background = band(y0, y1)
            if not name:
                # ``auto`` looks at the job's size: decide it for the whole frame, not a band.
                job = prepare(listing, regs, constants, tex, bump, profile)
                name = choose_engine(engine, dataclasses.replace(job, shape=tuple(shape)))
            result = run(listing, regs, constants, tex, bump, profile, name, skip_dead=True)  # type: ignore[arg-type]
            frame = composite(result, mask, background)
            killed += int(result.killed.sum())
            for kind, writer in writers.items():
                if batch:
                    rows.setdefault(kind, []).append(_kind_pixels(kind, frame))
                else:
                    writer.write_rows(y0, _kind_pixels(kind, frame))
            del regs, result, frame
        for kind, parts in rows.items():
            writers[kind].write_rows(0, np.concatenate(parts)[None])
            del parts[:]
    written = [(_KIND_FILES[kind][0], paths[kind]) for kind in OUTPUT_KINDS if paths.get(kind)]
    return FilesSummary(name, killed, written)


@dataclass(frozen=True)
class ErrorStats:
    """Error of a frame against the truth in 8-bit steps (module docstring)."""

    mean: float
    p99: float
    max: float
    pixels: int

    def __str__(self) -> str:
        return (f"mean {self.mean:.3f}, 99th percentile {self.p99:.2f}, max {self.max:.2f} "
                f"(8-bit steps over {self.pixels} object pixels)")


def error_vs_truth(frame: Frame, truth: GroundTruth, where: NDArray[np.bool_] | None = None) -> ErrorStats:
    """Per object pixel the largest r, g, b difference ``|rgba8 - 255 truth|``; its mean, 99th
    percentile and maximum over the object pixels (only those of ``where`` when given; 0 pixels:
    all zero)."""
    m = truth.mask if where is None else truth.mask & where
    d = np.abs(frame.rgba8[..., :3].astype(np.float64) - 255.0 * truth.color)[m].max(axis=-1, initial=0.0)
    if d.size == 0:
        return ErrorStats(0.0, 0.0, 0.0, 0)
    return ErrorStats(float(d.mean()), float(np.percentile(d, 99)), float(d.max()), int(d.size))


def amplified_difference(a: NDArray[np.uint8], b: NDArray[np.uint8], factor: int = DEMO_AMPLIFY) -> NDArray[np.uint8]:
    """``|a - b| x factor`` on r, g, b (saturated at 255), alpha 255: one step shows as ``factor``."""
    d = np.abs(a[..., :3].astype(np.int32) - b[..., :3].astype(np.int32)) * int(factor)
    out = np.full(a.shape[:-1] + (4,), 255, dtype=np.uint8)
    out[..., :3] = np.minimum(d, 255).astype(np.uint8)
    return out


# -- the demo -----------------------------------------------------------------------------------------

@dataclass
class DemoFrames:
    """Everything ``ps14 demo`` writes, computed before anything is written.

    Attributes
    ----------
    images: ``{file name: (H, W, 4) uint8}`` frames and the difference image, in writing order.
    cubes: ``{file name: (6, N, N, C) faces}`` both cube maps (written as horizontal crosses).
    errors: ``{frame: ErrorStats}`` against the ground truth.
    timings: ``[(step, seconds)]`` in order.
    summary: the text of ``summary.txt``.
    """

    images: dict[str, NDArray[np.uint8]] = field(default_factory=dict)
    cubes: dict[str, NDArray[Any]] = field(default_factory=dict)
    errors: dict[str, ErrorStats] = field(default_factory=dict)
    timings: list[tuple[str, float]] = field(default_factory=list)
    summary: str = ""


def _cube_faces(tex: Texture) -> NDArray[Any]:
    from ps14.textures.api import texture_pixels

    return texture_pixels(tex)[..., :3]


def demo(scene: ChapterScene, profile: str = "r200", engine: EngineName = "numpy", *,
         probe: str | os.PathLike[str] | None = None, method: str = "sh9", amplify: int = DEMO_AMPLIFY,
         listing: str | None = None, progress: Progress | None = None) -> DemoFrames:
    """Render the demo's frame set (nothing is written; see :func:`write_demo`).

    Parameters
    ----------
    scene: object, size and lights (the lights are replaced by ``probe`` when given).
    profile: the model of the main frames; ``ideal`` is always rendered for comparison.
    probe: a light-probe file; both cube maps come from it (:func:`probe_textures`).
    method: the probe's diffuse convolution (``sh9``, ``sh25``, ``brute``).
    amplify: factor of the difference image ``|profile - ideal| x amplify``.
    listing: the listing text (default ``programs/diffuse_cube_mapping.psh``).
    progress: called with (step, seconds) after every step.
    """
    from ps14.shader import assemble

    out = DemoFrames()

    def substep(name: str, dt: float) -> None:
        out.timings.append((name, dt))
        if progress:
            progress(name, dt)

    def step(name: str, t0: float) -> None:
        substep(name, time.perf_counter() - t0)

    t = time.perf_counter()
    text, name = chapter_listing() if listing is None else (listing, "<listing>")
    shader = assemble(text, name)
    regs = scene_inputs(scene)
    step("scene inputs", t)
    t = time.perf_counter()
    if probe is not None:
        lit = probe_textures(scene, load_probe(probe), method)
        scene = dataclasses.replace(scene, environment=lit.environment)
        tex = lit.textures
        step(f"map build (probe, diffuse by {method})", t)
    else:
        tex = light_textures(scene)
        step(f"map build ({len(scene.lights)} lights)", t)
    frames = render_terms(shader, scene, profile, engine, textures=tex, inputs=regs, progress=substep)
    t = time.perf_counter()
    ideal = frames["final"] if profile == "ideal" else render(shader, scene, "ideal", engine, textures=tex,
                                                                inputs=regs)
    step("render final (ideal)", t)
    t = time.perf_counter()
    truth = ground_truth(scene)
    step("ground truth (float64)", t)
    out.errors = {profile: error_vs_truth(frames["final"], truth), "ideal": error_vs_truth(ideal, truth)}
    clip_note: list[str] = []
    if probe is not None:
        # The truth reflects the probe's full radiance; the 8-bit reflection map every model reads
        # holds at most 1. Where the reflected radiance exceeds 1 all models show the same clipping
        # error, which says nothing about the models: the pixels where it fits measure them.
        fits = truth.specular.max(axis=-1) <= 1.0
        over = float(np.mean(~fits[truth.mask])) if truth.mask.any() else 0.0
        out.errors[f"{profile} (in range)"] = error_vs_truth(frames["final"], truth, fits)
        out.errors["ideal (in range)"] = error_vs_truth(ideal, truth, fits)
        clip_note = [f"the truth reflects the probe's full radiance, the 8-bit reflection map at most 1: on the "
                     f"{100 * over:.1f}% of object pixels whose reflected radiance exceeds 1 every model shows",
                     "the same clipping error; \"(in range)\" is the error over the other pixels, where the "
                     "models differ:",
                     f"  {profile + ' (in range)':<20} {out.errors[f'{profile} (in range)']}",
                     f"  {'ideal (in range)':<20} {out.errors['ideal (in range)']}"]
    out.images = {
        "final.png": frames["final"].rgba8,
        "diffuse.png": frames["diffuse"].rgba8,
        "specular.png": frames["specular"].rgba8,
        "ideal.png": ideal.rgba8,
        f"difference_x{amplify}.png": amplified_difference(frames["final"].rgba8, ideal.rgba8, amplify),
    }
    out.cubes = {"diffuse_cube.png": _cube_faces(tex[DIFFUSE_STAGE]),
                 "reflection_cube.png": _cube_faces(tex[REFLECTION_STAGE])}
    diff = np.abs(frames["final"].rgba8[..., :3].astype(np.int32) - ideal.rgba8[..., :3].astype(np.int32))
    refl_n, diff_n = tex[REFLECTION_STAGE].levels[0].shape[1], tex[DIFFUSE_STAGE].levels[0].shape[1]
    lighting = (f"probe {os.fspath(probe)} x {lit.exposure:.4g} (diffuse map peak {PROBE_PEAK}, by {method}; "
                f"{100 * lit.clipped:.2f}% of the reflection map's texel channels saturate at 1)"
                if probe is not None else
                f"{len(scene.lights)} lights + ambient {scene.ambient} (cube maps built from them, "
                f"{scene.accumulate} accumulation)")
    lines = [
        "ps14 demo: programs/diffuse_cube_mapping.psh on the built-in scene",
        f"object {scene.kind}, {scene.width}x{scene.height} pixels, profile {profile}, engine {engine}",
        f"lighting: {lighting}",
        f"cube maps: reflection {refl_n}^2 per face, diffuse {diff_n}^2 per face",
        "",
        "error of the final frame against the float64 ground truth (per pixel the worst of r, g, b):",
        f"  {profile:<12} {out.errors[profile]}",
        f"  {'ideal':<12} {out.errors['ideal']}",
        *clip_note,
        f"{profile} vs ideal: {int(np.count_nonzero(diff.max(axis=-1)))} pixels differ, largest "
        f"{int(diff.max(initial=0))} steps; difference_x{amplify}.png shows |{profile} - ideal| x {amplify}",
        "",
        "files:",
        f"  final.png            {profile}, the listing as printed",
        f"  diffuse.png          {profile}, base x diffuse (the reflection map bound black)",
        f"  specular.png         {profile}, gloss x reflection (the diffuse map bound black)",
        "  ideal.png            the same frame in the ideal (float64) model",
        f"  difference_x{amplify}.png  |{profile} - ideal| x {amplify} per channel",
        "  diffuse_cube.png     the diffuse cube map (stage 4), horizontal cross",
        "  reflection_cube.png  the reflection cube map (stage 2), horizontal cross",
        "",
        "timings (s):",
    ]
    out.summary = "\n".join(lines)
    return out


def write_demo(frames: DemoFrames, folder: str | os.PathLike[str], progress: Progress | None = None) -> list[str]:
    """Write the demo's files into ``folder`` (created if needed), all or none
    (:class:`ps14.outputs.OutputSet`); returns the paths.

    ``summary.txt`` is written last, with the timings of every step including these writes.
    """
    from ps14.outputs import OutputSet

    with OutputSet() as outs:
        return _write_demo(frames, folder, outs, progress)


def _write_demo(frames: DemoFrames, folder: str | os.PathLike[str], outs: Any, progress: Progress | None) -> list[str]:
    from ps14.textures.io import write_image
    from ps14.textures.layouts import write_cube

    paths: list[str] = []
    for name, pixels in frames.images.items():
        t = time.perf_counter()
        path = os.path.join(folder, name)
        write_image(path, pixels)
        paths.append(path)
        frames.timings.append((f"write {name}", time.perf_counter() - t))
        if progress:
            progress(f"write {name}", frames.timings[-1][1])
    for name, faces in frames.cubes.items():
        t = time.perf_counter()
        path = os.path.join(folder, name)
        write_cube(path, faces, "hcross")
        paths.append(path)
        frames.timings.append((f"write {name}", time.perf_counter() - t))
        if progress:
            progress(f"write {name}", frames.timings[-1][1])
    total = sum(dt for _, dt in frames.timings)
    text = frames.summary + "\n" + "\n".join(f"  {name:<36} {dt:7.3f}" for name, dt in frames.timings)
    text += f"\n  {'total':<36} {total:7.3f}\n"
    path = os.path.join(folder, "summary.txt")
    outs.write_text(path, text)
    paths.append(path)
    return paths


__all__ = [
    "BAND_PIXELS", "DEMO_AMPLIFY", "DEMO_SIZE", "DIFFUSE_STAGE", "OUTPUT_KINDS", "PROBE_PEAK",
    "REFLECTION_STAGE", "TERMS", "DemoFrames", "ErrorStats", "FilesSummary", "Frame", "ProbeLighting",
    "amplified_difference", "bands", "black_cube", "chapter_maps", "composite", "demo", "error_vs_truth",
    "inputs_to_files", "light_textures", "load_probe", "outputs_of", "probe_textures", "render", "render_inputs",
    "render_terms", "render_to_files", "term_textures", "write_demo", "write_outputs",
]
