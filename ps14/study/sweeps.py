"""Stability sweeps: where each part of the method breaks, one parameter at a time, per number model.

Every sweep renders the chapter scene (the sphere, ``frame`` x ``frame`` pixels, default 64) or
samples a cube map over a grid of one parameter and measures one error metric per model (or per
method). A *boundary* is the parameter value where the metric first passes the sweep's stated
threshold, walking from the benign end towards the stressful one, interpolated linearly (in log of
the parameter for log-spaced grids) between the two grid points around the crossing. ``None`` (or
``inf`` in the table) means it never passes within the grid.

Unless a sweep says otherwise the metric is the 99th percentile, over the object's pixels, of the
per-pixel largest channel error in 8-bit steps (:func:`ps14.study.common.error_stats`), and the
threshold is **the metric at the benign end plus 2 steps**: a boundary is where the sweep makes
things visibly worse than the model's own baseline, not where it is already worse than float64.

The recorded boundaries are :data:`BOUNDARIES`; ``tests/test_stability.py`` reruns every sweep
at its defaults and fails when a boundary moves by more than its tolerance.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ps14.cubemaps import diffuse_from_lights, diffuse_from_probe_brute, diffuse_from_probe_sh, reflection_from_lights
from ps14.cubemaps.lights import DirectionalLight, Light, PointLight
from ps14.machine import run
from ps14.program import plan
from ps14.scenes import DEFAULT_LIGHTS, ChapterScene, scene_inputs
from ps14.study.common import (
    MODEL_NAMES,
    Setup,
    chapter_listing,
    chapter_plan,
    cube_texture,
    error_stats,
    make_setup,
    random_lights,
    render,
    term_truth,
)
from ps14.textures.cubegeom import texel_solid_angles

F64 = NDArray[np.float64]
#: Steps above the benign end's metric that define a boundary (module docstring).
MARGIN = 2.0


#: Whether each sweep's grid is log-spaced: its boundaries interpolate in the log of the parameter
#: and its chart's x-axis is logarithmic. The CSVs do not hold it, so the charts redrawn from them
#: (:mod:`ps14.study.records`) read it here, as the sweeps do.
LOG_GRID: dict[str, bool] = {
    "eye_scale": True, "normal_scale": True, "flat_texel": False, "cube_seam": False, "point_light": True,
    "many_lights": True, "sh_ringing": True,
}


@dataclass
class SweepResult:
    """One sweep: the grid, one metric series per model (or method), thresholds and boundaries.

    Attributes
    ----------
    name: the sweep (a key of :data:`SWEEPS`).
    parameter: the x-axis, with its unit. metric: the y-axis, with its unit.
    values: the grid, in sweep order (benign end first).
    series: ``{series: metric per grid value}``.
    thresholds: ``{series: threshold}``; boundaries: ``{boundary key: parameter value or None}``.
    log_x: the grid is log-spaced (boundaries interpolate in log).
    extra: further measured numbers, by name (also in the CSV).
    """

    name: str
    parameter: str
    metric: str
    values: list[float]
    series: dict[str, list[float]]
    thresholds: dict[str, float]
    boundaries: dict[str, float | None]
    log_x: bool = True
    extra: dict[str, float] = field(default_factory=dict)

    def rows(self) -> list[dict[str, Any]]:
        """One CSV row per (series, grid value), then one per extra value."""
        out: list[dict[str, Any]] = []
        for s, ys in self.series.items():
            out += [{"sweep": self.name, "series": s, "parameter": self.parameter, "x": x, "metric": self.metric,
                     "y": y, "threshold": self.thresholds.get(s, math.nan)} for x, y in zip(self.values, ys,
                                                                                              strict=True)]
        out += [{"sweep": self.name, "series": "extra", "parameter": k, "x": math.nan, "metric": k, "y": v}
                for k, v in self.extra.items()]
        return out


def crossing(xs: Sequence[float], ys: Sequence[float], threshold: float, log_x: bool = True) -> float | None:
    """The first x (walking the grid in order) where ``ys`` exceeds ``threshold``, interpolated from the
    previous grid point; ``xs[0]`` when it already does there; None when it never does."""
    for i, y in enumerate(ys):
        if y > threshold:
            if i == 0:
                return float(xs[0])
            x0, x1, y0 = xs[i - 1], xs[i], ys[i - 1]
            t = (threshold - y0) / (y - y0)
            if log_x:
                return float(math.exp(math.log(x0) + t * (math.log(x1) - math.log(x0))))
            return float(x0 + t * (x1 - x0))
    return None


def _scene_maps(scene: ChapterScene, size: int = 32, filt: str = "linear") -> dict[int, Any]:
    """The chapter's two cube maps of ``scene`` (8-bit hardware accumulation) as stages 2 and 4."""
    refl = reflection_from_lights(scene.lights, size, scene.exponent, scene.reflection_ambient, "hardware",
                                  scene.center)
    diff = diffuse_from_lights(scene.lights, scene.ambient, size, "hardware", scene.center)
    return {2: cube_texture(refl, filt), 4: cube_texture(diff, filt)}  # type: ignore[arg-type]


def _textures(setup: Setup) -> dict[int, Any]:
    return {**setup.textures, **_scene_maps(setup.scene)}


def _threshold(ys: Sequence[float]) -> float:
    return float(ys[0]) + MARGIN


# -- 1. eye-vector magnitude -------------------------------------------------------------------------


def eye_scale(frame: int = 64, scales: Sequence[float] | None = None,
              models: Sequence[str] = MODEL_NAMES) -> SweepResult:
    """Specular error against the length of the eye vector t4 (the listing never normalises it).

    ``R = 2N(N.E) - E(N.N)`` grows with |E|; the fixed-point models clamp every result to [-8, 8) (and
    ``dp3_x2`` doubles N.E), so beyond some length R's direction bends. Scaled down, E loses precision
    in s3.12. Walked from |E| = 1 both ways: boundaries ``<model>:high`` and ``<model>:low``.
    """
    grid = list(scales) if scales is not None else [float(2.0 ** k) for k in np.arange(-9.0, 4.01, 0.5)]
    base = make_setup("lights", frame)
    tex = _textures(base)
    prog = chapter_plan()
    truth = term_truth(base.truth, "specular")
    series: dict[str, list[float]] = {m: [] for m in models}
    for s in grid:
        inputs = scene_inputs(replace(base.scene, eye_scale=s))
        for m in models:
            series[m].append(error_stats(render(prog, inputs, tex, m, "specular"), truth, base.truth.mask).p99)
    up = [i for i, s in enumerate(grid) if s >= 1.0]
    down = [i for i, s in enumerate(grid) if s <= 1.0][::-1]
    thresholds, bounds = {}, {}
    for m, ys in series.items():
        thresholds[m] = ys[up[0]] + MARGIN
        bounds[f"{m}:high"] = crossing([grid[i] for i in up], [ys[i] for i in up], thresholds[m],
                                       LOG_GRID["eye_scale"])
        bounds[f"{m}:low"] = crossing([grid[i] for i in down], [ys[i] for i in down], thresholds[m],
                                      LOG_GRID["eye_scale"])
    return SweepResult("eye_scale", "eye vector length |t4| (unit = normalised)", "specular error p99 (8-bit steps)",
                       grid, series, thresholds, bounds, log_x=LOG_GRID["eye_scale"])


# -- 2. tiny normals --------------------------------------------------------------------------------


def normal_scale(frame: int = 64, scales: Sequence[float] | None = None,
                 models: Sequence[str] = MODEL_NAMES) -> SweepResult:
    """Diffuse and specular error when the bumped normal is scaled down (rows t1-t3 times k).

    A cube lookup ignores the vector's length, so only precision matters: the diffuse term reads
    ``N`` (length k), the reflection ``R`` (length ~k^2 |E|). Boundaries ``<model>:diffuse`` and
    ``<model>:specular``: the k below which the term's error passes the threshold.
    """
    grid = list(scales) if scales is not None else [float(2.0 ** -k) for k in np.arange(0.0, 10.01, 0.5)]
    base = make_setup("lights", frame)
    tex = _textures(base)
    prog = chapter_plan()
    series: dict[str, list[float]] = {}
    for term in ("diffuse", "specular"):
        for m in models:
            series[f"{m} {term}"] = []
    for k in grid:
        inputs = dict(base.inputs)
        for row in ("t1", "t2", "t3"):
            inputs[row] = base.inputs[row] * np.array([k, k, k, 1.0])
        for term in ("diffuse", "specular"):
            truth = term_truth(base.truth, term)  # type: ignore[arg-type]
            for m in models:
                out = render(prog, inputs, tex, m, term)  # type: ignore[arg-type]
                series[f"{m} {term}"].append(error_stats(out, truth, base.truth.mask).p99)
    thresholds = {s: _threshold(ys) for s, ys in series.items()}
    bounds = {s.replace(" ", ":"): crossing(grid, ys, thresholds[s], LOG_GRID["normal_scale"])
              for s, ys in series.items()}
    return SweepResult("normal_scale", "normal length k (rows t1-t3 scaled)", "error p99 (8-bit steps)",
                       grid, series, thresholds, bounds, log_x=LOG_GRID["normal_scale"])


# -- 3. flat normal-map texel -------------------------------------------------------------------------


def flat_texel(frame: int = 64, zs: Sequence[int] | None = None, models: Sequence[str] = MODEL_NAMES) -> SweepResult:
    """A uniform normal map of texel (128, 128, z): z = 255 is the flat normal, z = 128 the grey texel
    that ``_bx2`` turns into ``(1, 1, 1)/255``, a vector 1/147 long pointing 54.7 degrees off the normal.

    Series ``<model>`` is the diffuse error against the *intended* flat normal (the truth of the
    (128, 128, 255) map); boundary ``<model>`` the z below which it passes the threshold. Extras: at
    z = 128 the error against the map's *own* float64 truth (how exactly the hardware follows the tiny
    vector), and the mean diffuse value returned relative to the intended one.
    """
    grid = list(zs) if zs is not None else [255, 224, 192, 176, 160, 152, 144, 140, 136, 134, 132, 131, 130, 129, 128]
    prog = chapter_plan()

    def flat(z: int) -> NDArray[np.uint8]:
        m = np.empty((8, 8, 4), dtype=np.uint8)
        m[...] = (128, 128, z, 255)
        return m

    intended = make_setup("lights", frame, normal_map=flat(255))
    tex_maps = _scene_maps(intended.scene)
    want = term_truth(intended.truth, "diffuse")
    mask = intended.truth.mask
    series: dict[str, list[float]] = {m: [] for m in models}
    extra: dict[str, float] = {}
    for z in grid:
        setup = make_setup("lights", frame, normal_map=flat(z))
        tex = {**setup.textures, **tex_maps}
        for m in models:
            out = render(prog, setup.inputs, tex, m, "diffuse")
            series[m].append(error_stats(out, want, mask).p99)
            if z == 128:
                own = error_stats(out, term_truth(setup.truth, "diffuse"), mask)
                extra[f"{m}:own_truth_p99_at_128"] = own.p99
                ratio = out[..., :3][mask].mean() / max(want[mask].mean(), 1e-12)
                extra[f"{m}:mean_ratio_at_128"] = float(ratio)
    extra["tilt_degrees_at_128"] = math.degrees(math.acos(1.0 / math.sqrt(3.0)))
    thresholds = {m: _threshold(ys) for m, ys in series.items()}
    bounds = {m: crossing([float(z) for z in grid], ys, thresholds[m], log_x=LOG_GRID["flat_texel"])
              for m, ys in series.items()}
    return SweepResult("flat_texel", "normal-map texel z (x = y = 128)",
                       "diffuse error p99 vs flat normal (8-bit steps)", [float(z) for z in grid], series,
                       thresholds, bounds, log_x=LOG_GRID["flat_texel"], extra=extra)


# -- 4. cube edges, corners and ties --------------------------------------------------------------------

SEAM_LISTING = """ps.1.4
def c0, 1,1,1,1
texcrd r4.xyz, t0
phase
texld r4, r4
mov r0.rgb, r4
+mov r0.a, c0.a
"""
#: Absolute threshold of the seam sweep, in 8-bit steps of the looked-up irradiance.
SEAM_THRESHOLD = 1.0


def seam_paths(size: int, texels: float = 4.0, samples: int = 321) -> dict[str, tuple[F64, F64]]:
    """Lookup vectors along two paths, parameter u in texels of a ``size`` face from the crossing.

    ``edge``: across the +X/+Z edge at y = 0.3: (1, 0.3, 1 + u h) for u <= 0, (1 - u h, 0.3, 1) after,
    h = 2/size; the tie |x| = |z| is at u = 0. ``corner``: along the diagonal of +X into the corner
    (1, 1, 1) (u <= 0: (1, 1 + u h, 1 + u h)), then out along the +Y/+Z edge (1 - u h, 1, 1), where
    |y| = |z| ties for every u > 0, so the tie rule picks the face.
    """
    u = np.linspace(-texels, texels, samples)
    h = 2.0 / size
    neg = u <= 0
    edge = np.stack([np.where(neg, 1.0, 1.0 - u * h), np.full_like(u, 0.3), np.where(neg, 1.0 + u * h, 1.0)], -1)
    corner = np.stack([np.where(neg, 1.0, 1.0 - u * h), np.where(neg, 1.0 + u * h, 1.0),
                       np.where(neg, 1.0 + u * h, 1.0)], -1)
    return {"edge": (u, edge), "corner": (u, corner)}


def _irradiance(d: F64, lights: Sequence[Light], ambient: Sequence[float]) -> F64:
    from ps14.cubemaps import light_arrays

    dirs, cols = light_arrays(lights)
    n = d / np.linalg.norm(d, axis=-1, keepdims=True)
    return np.asarray(ambient) + np.maximum(n @ dirs.T, 0.0) @ cols


def cube_seam(frame: int = 64, size: int = 32, models: Sequence[str] = MODEL_NAMES,
              filters: Sequence[str] = ("point", "linear")) -> SweepResult:
    """Error of the diffuse-map lookup along paths that cross a cube edge and a corner (:func:`seam_paths`).

    The chapter's 8-bit map (default lights, ``size`` faces) against the exact irradiance of the
    normalised direction. Series ``<model> <filter> <path>``; the x-axis is u in texels. Boundary
    ``<model>:<filter>:<path>``: the half-width in texels of the band around the crossing where the
    error exceeds :data:`SEAM_THRESHOLD` steps (0 when nowhere, the path's half-length when everywhere
    along it). Extras: the jump (steps) between the two samples next to the crossing. ``frame`` is unused
    (the sweep samples the map directly) but kept so every sweep has the same signature.
    """
    del frame
    lights, ambient = DEFAULT_LIGHTS, (0.05, 0.05, 0.07)
    diff = diffuse_from_lights(lights, ambient, size, "hardware")
    prog = plan(SEAM_LISTING)
    series: dict[str, list[float]] = {}
    bounds: dict[str, float | None] = {}
    extra: dict[str, float] = {}
    paths = seam_paths(size)
    u = paths["edge"][0]
    for filt in filters:
        tex = {4: cube_texture(diff, filt)}  # type: ignore[arg-type]
        for path, (uu, d) in paths.items():
            exact = np.clip(_irradiance(d, lights, ambient), 0.0, 1.0)
            for m in models:
                col = run(prog, {"t0": d}, textures=tex, profile=m, engine="numpy").color[..., :3]
                err = np.abs(col - exact).max(axis=-1) * 255.0
                key = f"{m} {filt} {path}"
                series[key] = [float(e) for e in err]
                bad = np.abs(uu[err > SEAM_THRESHOLD])
                bounds[f"{m}:{filt}:{path}"] = float(bad.max()) if bad.size else 0.0
                i0 = int(np.argmin(np.abs(uu)))
                extra[f"{m}:{filt}:{path}:jump"] = float(np.abs(col[i0 + 1] - col[i0 - 1]).max() * 255.0)
    return SweepResult("cube_seam", "position along the path (texels from the edge / corner)",
                       "diffuse lookup error (8-bit steps)", [float(x) for x in u], series,
                       {s: SEAM_THRESHOLD for s in series}, bounds, log_x=LOG_GRID["cube_seam"], extra=extra)


# -- 5. lights near or inside the object -----------------------------------------------------------------

POINT_DIRECTION = (0.5, 0.6, -1.0)


def point_light(frame: int = 64, ratios: Sequence[float] | None = None,
                models: Sequence[str] = MODEL_NAMES) -> SweepResult:
    """The distant-light assumption: a point light at distance d from the sphere's centre (radius r).

    The map sees the light from the centre only; the truth lights each surface point from where it is:
    ``ambient + c att(|L - p|) max(0, N . normalize(L - p))``. Two attenuations: ``const`` (1, 0, 0)
    (only the direction varies over the object) and ``inv2`` (0, 0, 1) with the colour scaled by d^2 (the
    same brightness at the centre). Series ``<model> <att>`` against d/r (walked inwards); boundary the
    d/r where the diffuse error passes the threshold, which here is the error of a *directional* light
    from the same direction (the map's own error) plus 2 steps.
    """
    grid = list(ratios) if ratios is not None else [256.0, 128.0, 64.0, 32.0, 16.0, 8.0, 6.0, 4.0, 3.0, 2.0,
                                                    1.5, 1.25, 1.1, 1.0, 0.9, 0.75, 0.5]
    prog = chapter_plan()
    direction = np.asarray(POINT_DIRECTION) / np.linalg.norm(POINT_DIRECTION)
    series: dict[str, list[float]] = {f"{m} {a}": [] for a in ("const", "inv2") for m in models}
    sun = DirectionalLight(tuple(float(v) for v in -direction), (0.8, 0.8, 0.8))  # type: ignore[arg-type]
    distant = make_setup("lights", frame, lights=(sun,))
    base_err = {m: error_stats(render(prog, distant.inputs, _textures(distant), m, "diffuse"),
                               term_truth(distant.truth, "diffuse"), distant.truth.mask).p99 for m in models}
    for rho in grid:
        for att_name, att in (("const", (1.0, 0.0, 0.0)), ("inv2", (0.0, 0.0, 1.0))):
            pos = tuple(float(v) for v in direction * rho)  # the default sphere: centre 0, radius 1
            scale = 1.0 if att_name == "const" else rho * rho
            light = PointLight(pos, (0.8 * scale, 0.8 * scale, 0.8 * scale), att)  # type: ignore[arg-type]
            setup = make_setup("lights", frame, lights=(light,))
            truth = _point_truth(setup, light)
            tex = _textures(setup)
            for m in models:
                out = render(prog, setup.inputs, tex, m, "diffuse")
                series[f"{m} {att_name}"].append(error_stats(out, truth, setup.truth.mask).p99)
    thresholds = {s: base_err[s.split()[0]] + MARGIN for s in series}
    bounds = {s.replace(" ", ":"): crossing(grid, ys, thresholds[s], LOG_GRID["point_light"])
              for s, ys in series.items()}
    return SweepResult("point_light", "light distance d / object radius r", "diffuse error p99 (8-bit steps)",
                       grid, series, thresholds, bounds, log_x=LOG_GRID["point_light"])


def _point_truth(setup: Setup, light: PointLight) -> F64:
    """``clamp(base * exact per-pixel diffuse, 0, 1)`` of one point light (attenuated, from each point)."""
    hit = setup.scene.hit()
    mask = setup.truth.mask
    v = np.asarray(light.position) - hit.position[mask]
    dist = np.linalg.norm(v, axis=-1)
    a0, a1, a2 = light.attenuation
    cosv = np.maximum(np.einsum("pi,pi->p", setup.truth.normal[mask], v / dist[:, None]), 0.0)
    diffuse = np.zeros_like(setup.truth.diffuse)
    diffuse[mask] = (np.asarray(setup.scene.ambient)
                     + (cosv / (a0 + a1 * dist + a2 * dist * dist))[:, None] * np.asarray(light.color))
    return term_truth(replace(setup.truth, diffuse=diffuse), "diffuse")


# -- 6. many lights ------------------------------------------------------------------------------------------

#: Colour of each light of the "bright" series.
BRIGHT = 0.25


def many_lights(frame: int = 64, bright_counts: Sequence[int] | None = None, dim_counts: Sequence[int] | None = None,
                models: Sequence[str] = MODEL_NAMES) -> SweepResult:
    """8-bit hardware accumulation with many lights: saturation and per-pass rounding.

    ``bright``: N white lights of colour :data:`BRIGHT` each (random directions, seeded): the 8-bit map
    saturates at 1 where their sum exceeds 1. ``dim``: N lights sharing a fixed total colour
    (0.9, 0.85, 0.8): each pass is rounded to 8 bits, so lights dimmer than half a step vanish. Series
    ``<model> bright|dim`` against N; the extra ``bright:peak_at_N`` values are the float map's largest
    texel sum. The x-axis of both series is the light count.
    """
    bc = list(bright_counts) if bright_counts is not None else [1, 2, 3, 4, 5, 6, 8, 10, 12, 13, 14, 15, 16, 20, 24, 32]
    dc = list(dim_counts) if dim_counts is not None else [1, 2, 4, 8, 16, 24, 32, 48, 64, 96, 128, 256, 512, 1024]
    prog = chapter_plan()
    grid = sorted(set(bc) | set(dc))
    series: dict[str, list[float]] = {f"{m} {k}": [math.nan] * len(grid) for k in ("bright", "dim") for m in models}
    extra: dict[str, float] = {}
    for kind, counts in (("bright", bc), ("dim", dc)):
        for n in counts:
            if kind == "bright":
                lights: tuple[Light, ...] = random_lights(n, (BRIGHT * n,) * 3, seed=11)
            else:
                lights = random_lights(n)
            setup = make_setup("lights", frame, lights=lights)
            tex = _textures(setup)
            if kind == "bright":
                peak = diffuse_from_lights(lights, setup.scene.ambient, 32, "float").max()
                extra[f"bright:peak_at_{n}"] = float(peak)
            want = term_truth(setup.truth, "diffuse")
            for m in models:
                out = render(prog, setup.inputs, tex, m, "diffuse")
                series[f"{m} {kind}"][grid.index(n)] = error_stats(out, want, setup.truth.mask).p99
    thresholds: dict[str, float] = {}
    bounds: dict[str, float | None] = {}
    for s, ys in series.items():
        xs = [float(x) for x, y in zip(grid, ys, strict=True) if not math.isnan(y)]
        yy = [y for y in ys if not math.isnan(y)]
        thresholds[s] = _threshold(yy)
        bounds[s.replace(" ", ":")] = crossing(xs, yy, thresholds[s], LOG_GRID["many_lights"])
    return SweepResult("many_lights", "number of lights N", "diffuse error p99 (8-bit steps)",
                       [float(x) for x in grid], series, thresholds, bounds, log_x=LOG_GRID["many_lights"],
                       extra=extra)


# -- 7. high-contrast probes: SH ringing ------------------------------------------------------------------

SH_METHODS: dict[str, dict[str, Any]] = {
    "sh9": {"order": 3}, "sh25": {"order": 5},
    "sh9 hann": {"order": 3, "window": "hann"}, "sh25 hann": {"order": 5, "window": "hann"},
}


def sh_ringing(frame: int = 64, ratios: Sequence[float] | None = None, size: int = 16,
               background: float = 0.02) -> SweepResult:
    """A single bright texel over a dark uniform probe, against the contrast ratio P / a.

    ``a`` is the background's E/pi, ``P = B Omega / pi`` the bright texel's E/pi facing it (the
    peak of its clamped cosine). SH truncation rings: the approximation of a narrow lobe dips below
    zero behind it, so the map's minimum goes negative once P/a exceeds 1/|dip|. Series
    ``<method> min`` (minimum over the map / brute-force peak) and ``<method> err`` (largest absolute
    error against brute force / its peak), with and without the Hann window. Boundary ``<method>``:
    the ratio where the minimum first goes below zero (threshold 0 on the negated minimum).
    ``frame`` is unused (maps only).
    """
    del frame
    grid = list(ratios) if ratios is not None else [float(10.0 ** k) for k in np.arange(-1.0, 4.01, 0.25)]
    m_in = 16
    omega = texel_solid_angles(m_in)[4, m_in // 2, m_in // 2]
    series: dict[str, list[float]] = {f"{k} {q}": [] for k in SH_METHODS for q in ("min", "err")}
    for r in grid:
        probe = np.full((6, m_in, m_in, 3), background)
        probe[4, m_in // 2, m_in // 2] = background + r * background * math.pi / omega
        brute = diffuse_from_probe_brute(probe, size).astype(np.float64)
        peak = float(brute.max())
        for name, opts in SH_METHODS.items():
            sh = diffuse_from_probe_sh(probe, size, **opts).astype(np.float64)
            series[f"{name} min"].append(float(sh.min()) / peak)
            series[f"{name} err"].append(float(np.abs(sh - brute).max()) / peak)
    thresholds = {s: 0.0 for s in series if s.endswith("min")}
    bounds = {s[:-4]: crossing(grid, [-y for y in series[s]], 0.0, LOG_GRID["sh_ringing"]) for s in thresholds}
    extra = {f"{k}:err_at_max_ratio": series[f"{k} err"][-1] for k in SH_METHODS}
    extra.update({f"{k}:min_at_max_ratio": series[f"{k} min"][-1] for k in SH_METHODS})
    return SweepResult("sh_ringing", "contrast P / a (bright texel peak over background)",
                       "fraction of the brute-force peak", grid, series, thresholds, bounds,
                       log_x=LOG_GRID["sh_ringing"], extra=extra)


# -- claims: the reflection formula ------------------------------------------------------------------------

REFLECTION_VARIANTS: dict[str, str] = {
    "listing 2N(N.E) - E(N.N)": "mad r2.xyz, -r1, r2, r3",
    "unit-N form 2N(N.E) - E": "sub r2.xyz, r3, r1",
    "text 2N(N.E) + E": "add r2.xyz, r3, r1",
}


def reflection_variants(frame: int = 64, models: Sequence[str] = ("r200", "ideal"),
                        normal_scales: Sequence[float] = (1.0, 0.5)) -> dict[str, Any]:
    """Specular error of the listing's reflection instruction against two alternatives, at normal lengths
    1 and 0.5 (rows t1-t3 scaled). Returns ``{"rows": [...]}`` with one row per (variant, k, model)."""
    base = make_setup("lights", frame)
    tex = _textures(base)
    truth = term_truth(base.truth, "specular")
    rows: list[dict[str, Any]] = []
    for name, instr in REFLECTION_VARIANTS.items():
        prog = plan(chapter_listing().replace("mad r2.xyz, -r1, r2, r3", instr))
        for k in normal_scales:
            inputs = dict(base.inputs)
            for row in ("t1", "t2", "t3"):
                inputs[row] = base.inputs[row] * np.array([k, k, k, 1.0])
            for m in models:
                st = error_stats(render(prog, inputs, tex, m, "specular"), truth, base.truth.mask)
                rows.append({"claim": "reflection formula", "variant": name, "normal_length": k, "model": m,
                             "specular_mean": st.mean, "specular_p99": st.p99, "specular_max": st.max})
    return {"rows": rows}


# -- the table -----------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Recorded:
    """A recorded boundary: ``value`` (``inf`` = never within the grid) and the relative tolerance the
    test allows (``abs(measured - value) <= tol * value``; exact for 0 and inf)."""

    value: float
    tol: float


INF = math.inf

#: What each sweep's boundary means (the key after the sweep name says which model / variant).
MEANINGS: dict[str, str] = {
    "eye_scale": "|t4| where the specular p99 passes its |t4| = 1 value + 2 steps; high: growing |E| "
                 "meets the [-8, 8] clamp, low: shrinking |E| loses s3.12 precision",
    "normal_scale": "normal length k below which the diffuse / specular p99 passes its k = 1 value + 2 steps",
    "flat_texel": "texel z of (128, 128, z) below which the diffuse p99 against the flat normal passes its "
                  "z = 255 value + 2 steps",
    "cube_seam": "half-width in texels of the band around the edge / corner where the lookup error > 1 step "
                 "(4 = the whole path)",
    "point_light": "d / r where the diffuse p99 passes a directional light's error + 2 steps; const: no "
                   "attenuation, inv2: inverse square",
    "many_lights": "light count where the diffuse p99 passes the N = 1 value + 2 steps; bright: lights of "
                   "colour 0.25 each (saturation), dim: fixed total colour (per-pass rounding)",
    "sh_ringing": "contrast P / a where the SH map first goes negative",
}

SWEEPS: dict[str, Callable[..., SweepResult]] = {
    "eye_scale": eye_scale, "normal_scale": normal_scale, "flat_texel": flat_texel, "cube_seam": cube_seam,
    "point_light": point_light, "many_lights": many_lights, "sh_ringing": sh_ringing,
}

#: The boundaries measured by the sweeps at their defaults (frame 64, 32x32 maps), by (sweep, key). A
#: test fails when a measured value leaves ``value * (1 +- tol)``. Values from ``ps14 study`` (the sweeps run at
#: these defaults in every mode); they are deterministic (no timing enters), so tolerances are tight.
BOUNDARIES: dict[tuple[str, str], Recorded] = {
    ("eye_scale", "r200:high"): Recorded(4.067, 0.05),
    ("eye_scale", "r200:low"): Recorded(0.0156, 0.05),
    ("eye_scale", "swiftshader:high"): Recorded(4.097, 0.05),
    ("eye_scale", "swiftshader:low"): Recorded(0.3927, 0.05),
    ("eye_scale", "float32:high"): Recorded(4.0669, 0.05),
    ("eye_scale", "float32:low"): Recorded(INF, 0.05),
    ("eye_scale", "ideal:high"): Recorded(INF, 0.05),
    ("eye_scale", "ideal:low"): Recorded(INF, 0.05),
    ("normal_scale", "r200:diffuse"): Recorded(0.0091, 0.05),
    ("normal_scale", "swiftshader:diffuse"): Recorded(0.2773, 0.05),
    ("normal_scale", "float32:diffuse"): Recorded(INF, 0.05),
    ("normal_scale", "ideal:diffuse"): Recorded(INF, 0.05),
    ("normal_scale", "r200:specular"): Recorded(0.1249, 0.05),
    ("normal_scale", "swiftshader:specular"): Recorded(0.7889, 0.05),
    ("normal_scale", "float32:specular"): Recorded(INF, 0.05),
    ("normal_scale", "ideal:specular"): Recorded(INF, 0.05),
    ("flat_texel", "r200"): Recorded(155.143, 0.03),
    ("flat_texel", "swiftshader"): Recorded(162.65, 0.03),
    ("flat_texel", "float32"): Recorded(155.167, 0.03),
    ("flat_texel", "ideal"): Recorded(155.167, 0.03),
    ("cube_seam", "r200:point:edge"): Recorded(4.0, 0.15),
    ("cube_seam", "swiftshader:point:edge"): Recorded(4.0, 0.15),
    ("cube_seam", "float32:point:edge"): Recorded(4.0, 0.15),
    ("cube_seam", "ideal:point:edge"): Recorded(4.0, 0.15),
    ("cube_seam", "r200:point:corner"): Recorded(4.0, 0.15),
    ("cube_seam", "swiftshader:point:corner"): Recorded(4.0, 0.15),
    ("cube_seam", "float32:point:corner"): Recorded(4.0, 0.15),
    ("cube_seam", "ideal:point:corner"): Recorded(4.0, 0.15),
    ("cube_seam", "r200:linear:edge"): Recorded(0.225, 0.15),
    ("cube_seam", "swiftshader:linear:edge"): Recorded(0.25, 0.15),
    ("cube_seam", "float32:linear:edge"): Recorded(0.25, 0.15),
    ("cube_seam", "ideal:linear:edge"): Recorded(0.25, 0.15),
    ("cube_seam", "r200:linear:corner"): Recorded(0.55, 0.15),
    ("cube_seam", "swiftshader:linear:corner"): Recorded(0.525, 0.15),
    ("cube_seam", "float32:linear:corner"): Recorded(0.525, 0.15),
    ("cube_seam", "ideal:linear:corner"): Recorded(0.525, 0.15),
    ("point_light", "r200:const"): Recorded(59.4571, 0.05),
    ("point_light", "swiftshader:const"): Recorded(40.6992, 0.05),
    ("point_light", "float32:const"): Recorded(59.1527, 0.05),
    ("point_light", "ideal:const"): Recorded(59.1525, 0.05),
    ("point_light", "r200:inv2"): Recorded(104.266, 0.05),
    ("point_light", "swiftshader:inv2"): Recorded(108.41, 0.05),
    ("point_light", "float32:inv2"): Recorded(104.304, 0.05),
    ("point_light", "ideal:inv2"): Recorded(104.304, 0.05),
    ("many_lights", "r200:bright"): Recorded(12.1329, 0.05),
    ("many_lights", "swiftshader:bright"): Recorded(12.0913, 0.05),
    ("many_lights", "float32:bright"): Recorded(12.1278, 0.05),
    ("many_lights", "ideal:bright"): Recorded(12.1278, 0.05),
    ("many_lights", "r200:dim"): Recorded(61.7669, 0.05),
    ("many_lights", "swiftshader:dim"): Recorded(61.9552, 0.05),
    ("many_lights", "float32:dim"): Recorded(60.9515, 0.05),
    ("many_lights", "ideal:dim"): Recorded(60.9512, 0.05),
    ("sh_ringing", "sh9"): Recorded(26.1726, 0.03),
    ("sh_ringing", "sh25"): Recorded(32.1196, 0.03),
    ("sh_ringing", "sh9 hann"): Recorded(46.3169, 0.03),
    ("sh_ringing", "sh25 hann"): Recorded(86.6261, 0.03),
}


def boundary_rows(results: dict[str, SweepResult]) -> list[dict[str, Any]]:
    """Measured boundaries next to the recorded ones, a row each (for ``boundaries.csv``)."""
    rows = []
    for name, res in results.items():
        for key, val in res.boundaries.items():
            rec = BOUNDARIES.get((name, key))
            measured = math.inf if val is None else val
            rows.append({"sweep": name, "boundary": key, "measured": measured,
                         "recorded": rec.value if rec else math.nan, "tolerance": rec.tol if rec else math.nan,
                         "within": within(measured, rec) if rec else "", "meaning": MEANINGS[name]})
    return rows


def within(measured: float | None, rec: Recorded) -> bool:
    """Whether ``measured`` matches the recorded boundary within its tolerance."""
    m = math.inf if measured is None else measured
    if math.isinf(rec.value) or rec.value == 0.0:
        return m == rec.value
    return abs(m - rec.value) <= rec.tol * abs(rec.value)


__all__ = ["BOUNDARIES", "INF", "LOG_GRID", "MARGIN", "MEANINGS", "REFLECTION_VARIANTS", "Recorded", "SEAM_LISTING",
           "SWEEPS", "SweepResult", "boundary_rows", "crossing", "cube_seam", "eye_scale", "flat_texel", "many_lights",
           "normal_scale", "point_light", "reflection_variants", "seam_paths", "sh_ringing", "within"]
