"""The chapter's scene: a bump-mapped object lit by coloured lights through two cube maps.

:class:`ChapterScene` describes what Brennan's "Diffuse Cube Mapping" listing
(``programs/diffuse_cube_mapping.psh``) needs and no more: an analytic object seen through a
camera, the lights, the two 2-D maps and the two cube maps built from the lights. There is no
rasteriser and no vertex shader: :func:`scene_inputs` computes, per pixel and exactly, the values
the interpolators would deliver, for **every** ps.1.4 input register, so any listing can run on
the scene::

    scene = ChapterScene("torus")
    inputs = scene_inputs(scene)
    result = ps14.run(listing, inputs=inputs, textures=chapter_textures(scene))
    image = np.where(inputs.mask[..., None], result.color[..., :3], inputs.background[..., :3])

Per-pixel inputs (all (H, W, 4) float64, world space unless stated; off the object see
:func:`scene_inputs`):

======  =====================================================================================
t0      ``(u * repeat_u, v * repeat_v, 0, 1)``: coordinates of the normal and base maps
t1-t3   rows of ``M = [T B N]`` (tangent -> world, columns T, B, N): ``t1 = (T.x, B.x, N.x, 0)``,
        ``t2 = (T.y, B.y, N.y, 0)``, ``t3 = (T.z, B.z, N.z, 0)``, so ``dp3 t1, n`` is world n.x
t4      eye vector, surface to eye: ``eye_scale * normalize(eye - p)``, w = 0
t5      unit vector to light 0 in tangent space ``(T.l, B.l, N.l, 0)`` (for dot3 listings)
v0      per-pixel "Gouraud" diffuse ``saturate(ambient + sum_k c_k max(0, N.l_k))``, alpha 1
v1      specular of light 0 ``saturate(c_0 max(0, R.l_0)^exponent)``, ``R = 2N(N.E) - E``, alpha 1
======  =====================================================================================

Lights are evaluated at the object's centre (the distant-light assumption the cube maps make, so
the per-vertex inputs and the maps agree): ``l_k`` and ``c_k`` from
:func:`ps14.cubemaps.light_arrays`.

Textures (:func:`chapter_textures`), as the listing's header names the stages:

=====  ==========================================================================================
0      normal map, 2-D, bilinear, wrap (bilinear rather than point: the header does not say, and
       point sampling of a magnified normal map shows texel blocks the chapter's images do not)
2      reflection cube map :func:`ps14.cubemaps.reflection_from_lights`, bilinear, clamp
3      base map with gloss in alpha, 2-D, bilinear, wrap
4      diffuse cube map :func:`ps14.cubemaps.diffuse_from_lights`, bilinear, clamp
=====  ==========================================================================================

Both cube maps are built from the scene's lights every time (the chapter rebuilds them every
frame), ``cube_size`` texels per face edge, 8-bit with the saturating per-light blend of the
chapter's hardware path (``accumulate="hardware"``) or float32 (``"float"``). No mip maps.
Given an ``environment`` (a (6, N, N, 3) radiance cube), it replaces the lights for both maps:
the reflection map is the environment itself and the diffuse map its brute-force cosine
convolution (:func:`ps14.cubemaps.diffuse_from_probe_brute`, E/pi).
"""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ps14.cubemaps.lights import (
    Accumulate,
    DirectionalLight,
    Light,
    PointLight,
    check_size,
    diffuse_from_lights,
    light_arrays,
    reflection_from_lights,
)
from ps14.diagnostics import InputError
from ps14.scenes import maps
from ps14.scenes.camera import Camera, Rays
from ps14.scenes.objects import OBJECT_KINDS, Hit, Quad, SceneObject, Sphere, Torus, make_object

Vec3 = tuple[float, float, float]
F64 = NDArray[np.float64]

#: The default lights: four coloured directional lights, each lighting a visible part of the object
#: seen from the default camera (at -z looking +z). Directions are the way the light travels.
DEFAULT_LIGHTS: tuple[Light, ...] = (
    DirectionalLight((1.0, -1.0, 0.6), (0.55, 0.24, 0.07)),   # warm red-orange from the upper left
    DirectionalLight((-1.0, -0.1, 0.35), (0.06, 0.46, 0.38)),  # green-teal from the right
    DirectionalLight((0.7, 1.0, 0.45), (0.10, 0.16, 0.62)),   # blue from below left
    DirectionalLight((-0.25, -0.6, 1.0), (0.50, 0.48, 0.44)),  # white-ish key from the front, above
)
DEFAULT_AMBIENT: Vec3 = (0.05, 0.05, 0.07)
#: uv repeats per object when ``uv_repeat`` is None: panels come out roughly square on each.
DEFAULT_REPEAT: dict[str, tuple[float, float]] = {"sphere": (2.0, 1.0), "torus": (3.0, 1.0), "quad": (1.0, 1.0)}
#: Background gradient, top and bottom colours (linear RGB).
BACKGROUND_TOP, BACKGROUND_BOTTOM = (0.16, 0.17, 0.20), (0.03, 0.03, 0.04)
#: Above this face size an environment is box-filtered to 64 before the diffuse convolution
#: (CubeMapGen's advice; the truth uses the same reduced cube).
ENV_CONVOLVE_SIZE = 64


@functools.lru_cache(maxsize=1)
def _default_normal_map() -> NDArray[np.uint8]:
    m = maps.normal_map()
    m.flags.writeable = False
    return m


@functools.lru_cache(maxsize=1)
def _default_base_map() -> NDArray[np.uint8]:
    m = maps.base_map()
    m.flags.writeable = False
    return m


def _vec3(value: object, what: str, nonnegative: bool = False) -> Vec3:
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{what} must be three numbers, got {value!r}") from exc
    if arr.shape != (3,) or not np.all(np.isfinite(arr)) or (nonnegative and np.any(arr < 0)):
        rule = "finite numbers >= 0" if nonnegative else "finite numbers"
        raise InputError(f"{what} must be three {rule}, got {value!r}")
    return (float(arr[0]), float(arr[1]), float(arr[2]))


def _positive(value: object, what: str) -> float:
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as exc:
        raise InputError(f"{what} must be a number > 0, got {value!r}") from exc
    if not 0.0 < v < math.inf:
        raise InputError(f"{what} must be a finite number > 0, got {value!r}")
    return v


@dataclass(frozen=True)
class ChapterScene:
    """Everything the chapter's listing reads, for one frame.

    Parameters
    ----------
    object: ``"sphere"``, ``"torus"`` or ``"quad"`` (the default object of that kind, see
        :mod:`ps14.scenes.objects`), or a :class:`~ps14.scenes.objects.Sphere` /
        :class:`~ps14.scenes.objects.Torus` / :class:`~ps14.scenes.objects.Quad` instance.
    width, height: frame size in pixels (even sizes give the shader 2x2 quads).
    camera: the :class:`~ps14.scenes.camera.Camera` (pixel-centre convention included).
    lights: :class:`~ps14.cubemaps.DirectionalLight` / :class:`~ps14.cubemaps.PointLight` s
        (default :data:`DEFAULT_LIGHTS`); the first one is "light 0" of t5 and v1.
    ambient: (r, g, b) >= 0, the colour the diffuse map is cleared to (dim by default).
    uv_repeat: (ru, rv) > 0, map repeats over the object's uv; None = :data:`DEFAULT_REPEAT`.
    eye_scale: > 0, the length of t4 (the eye vector is normalised per pixel, then scaled; for
        stability sweeps of the listing's unnormalised reflection formula).
    normal_map, base_map: (H, W, 4) uint8 RGBA maps (:mod:`ps14.scenes.maps` conventions); None =
        the procedural riveted panels (256 x 256). Any (H, W, C) image is converted with
        :func:`ps14.scenes.maps.as_rgba8`. Not part of equality.
    exponent: > 0, Phong exponent of the reflection map's highlight lobes (and of v1).
    cube_size: face size of both cube maps (texels per edge), default 32 as the chapter.
    accumulate: ``"hardware"`` (8-bit maps, saturating per-light blend; default) or ``"float"``.
    reflection_ambient: (r, g, b) >= 0, constant the reflection map is cleared to (default black:
        the chapter's reflection map shows only the lights).
    environment: optional (6, N, N, 3) float radiance cube (faces of
        :mod:`ps14.textures.cubegeom`) replacing the lights for both cube maps. Not part of
        equality.

    Raises
    ------
    InputError: any value out of its range, naming it.
    """

    object: str | Sphere | Torus | Quad = "sphere"
    width: int = 256
    height: int = 256
    camera: Camera = field(default_factory=Camera)
    lights: tuple[Light, ...] = DEFAULT_LIGHTS
    ambient: Vec3 = DEFAULT_AMBIENT
    uv_repeat: tuple[float, float] | None = None
    eye_scale: float = 1.0
    normal_map: NDArray[np.uint8] | None = field(default=None, compare=False, repr=False)
    base_map: NDArray[np.uint8] | None = field(default=None, compare=False, repr=False)
    exponent: float = 32.0
    cube_size: int = 32
    accumulate: Accumulate = "hardware"
    reflection_ambient: Vec3 = (0.0, 0.0, 0.0)
    environment: NDArray[np.float64] | None = field(default=None, compare=False, repr=False)

    def __post_init__(self) -> None:
        set_ = object.__setattr__  # a frozen dataclass normalises its fields this way
        obj = self.object
        if isinstance(obj, str):
            if obj.lower() not in OBJECT_KINDS:
                raise InputError(f"unknown scene object {obj!r}; valid objects: {', '.join(OBJECT_KINDS)}")
            set_(self, "object", obj.lower())
        elif not isinstance(obj, (Sphere, Torus, Quad)):
            raise InputError(f"scene object must be one of {', '.join(OBJECT_KINDS)} or a Sphere/Torus/Quad, "
                             f"got {type(obj).__name__}")
        for name in ("width", "height"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 1:
                raise InputError(f"scene {name} must be a positive integer number of pixels, got {v!r}")
            set_(self, name, int(v))
        if not isinstance(self.camera, Camera):
            raise InputError(f"scene camera must be a Camera, got {type(self.camera).__name__}")
        lights = self.lights
        if isinstance(lights, (DirectionalLight, PointLight)):
            lights = (lights,)
        if not isinstance(lights, Iterable):
            raise InputError(f"scene lights must be an iterable of lights, got {type(lights).__name__}")
        lights = tuple(lights)
        for k, light in enumerate(lights):
            if not isinstance(light, (DirectionalLight, PointLight)):
                raise InputError(f"scene lights[{k}] is a {type(light).__name__}, "
                                 "not a DirectionalLight or PointLight")
        set_(self, "lights", lights)
        set_(self, "ambient", _vec3(self.ambient, "scene ambient", nonnegative=True))
        set_(self, "reflection_ambient", _vec3(self.reflection_ambient, "scene reflection_ambient", True))
        if self.uv_repeat is not None:
            rep = np.asarray(self.uv_repeat, dtype=np.float64)
            if rep.shape != (2,) or not np.all(np.isfinite(rep)) or np.any(rep <= 0):
                raise InputError(f"scene uv_repeat must be two finite numbers > 0, got {self.uv_repeat!r}")
            set_(self, "uv_repeat", (float(rep[0]), float(rep[1])))
        set_(self, "eye_scale", _positive(self.eye_scale, "scene eye_scale"))
        set_(self, "exponent", _positive(self.exponent, "scene exponent"))
        set_(self, "cube_size", check_size(self.cube_size, "scene cube_size"))
        if self.accumulate not in ("hardware", "float"):
            raise InputError(f"scene accumulate must be 'hardware' or 'float', got {self.accumulate!r}")
        for name in ("normal_map", "base_map"):
            m = getattr(self, name)
            if m is not None:
                m = maps.as_rgba8(m, f"scene {name}").copy()
                m.flags.writeable = False
                set_(self, name, m)
        if self.environment is not None:
            set_(self, "environment", _check_environment(self.environment))

    # -- derived values ---------------------------------------------------------------------------

    def geometry(self) -> SceneObject:
        """The object as a :class:`~ps14.scenes.objects.SceneObject`."""
        obj = self.object
        return make_object(obj) if isinstance(obj, str) else obj

    @property
    def kind(self) -> str:
        """``"sphere"``, ``"torus"`` or ``"quad"``."""
        obj = self.object
        return obj if isinstance(obj, str) else type(obj).__name__.lower()

    @property
    def repeat(self) -> tuple[float, float]:
        """The uv repeats in force."""
        return self.uv_repeat if self.uv_repeat is not None else DEFAULT_REPEAT[self.kind]

    @property
    def center(self) -> Vec3:
        """Where the lights are evaluated: the object's centre (the quad's point on the view axis)."""
        return self.geometry().center_for(self.camera)

    def normal_texels(self) -> NDArray[np.uint8]:
        """(H, W, 4) uint8 normal map in use."""
        return self.normal_map if self.normal_map is not None else _default_normal_map()

    def base_texels(self) -> NDArray[np.uint8]:
        """(H, W, 4) uint8 base map (gloss in alpha) in use."""
        return self.base_map if self.base_map is not None else _default_base_map()

    def rays(self, rows: tuple[int, int] | None = None) -> Rays:
        """The frame's primary rays (``rows=(y0, y1)``: of those rows only)."""
        return self.camera.rays(self.width, self.height, rows)

    def hit(self, rays: Rays | None = None) -> Hit:
        """The object's per-pixel intersection."""
        return self.geometry().intersect(rays if rays is not None else self.rays())

    def light_vectors(self) -> tuple[F64, F64]:
        """``(L, C)``: (K, 3) unit vectors to the lights and (K, 3) colours, at :attr:`center`."""
        return light_arrays(self.lights, self.center)


def _check_environment(env: object) -> F64:
    arr = np.asarray(env)
    if arr.dtype.kind not in "uif":
        raise InputError(f"scene environment must be a float array, got dtype {arr.dtype}")
    arr = arr.astype(np.float64)
    if arr.ndim != 4 or arr.shape[0] != 6 or arr.shape[1] != arr.shape[2] or arr.shape[3] != 3 or arr.shape[1] < 1:
        raise InputError(f"scene environment must be cube faces (6, N, N, 3), got shape {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        raise InputError("scene environment must be finite radiance >= 0")
    arr.flags.writeable = False
    return arr


class SceneInputs(dict[str, F64]):
    """The input registers of a scene: a dict ``{"t0": (H, W, 4), ..., "v1": (H, W, 4)}``.

    Pass it straight to :func:`ps14.run` (its keys are only register names). The object mask and
    the background are attributes, and also answer ``inputs["mask"]`` / ``inputs["background"]``
    without being keys (so they never reach the shader).

    Attributes
    ----------
    mask: (H, W) bool, True on the object.
    background: (H, W, 4) float64 background colour (a vertical gradient, alpha 1), for
        compositing ``np.where(mask[..., None], color, background)``.
    """

    mask: NDArray[np.bool_]
    background: F64

    def __missing__(self, key: str) -> Any:
        if key in ("mask", "background"):
            return getattr(self, key)
        raise KeyError(key)


def background(width: int, height: int, rows: tuple[int, int] | None = None) -> F64:
    """(H, W, 4) vertical gradient from :data:`BACKGROUND_TOP` to :data:`BACKGROUND_BOTTOM`, alpha 1
    (``rows=(y0, y1)``: those rows of it only)."""
    y0, y1 = (0, height) if rows is None else rows
    s = ((np.arange(y0, y1, dtype=np.float64) + 0.5) / height)[:, None, None]
    rgb = (1.0 - s) * np.asarray(BACKGROUND_TOP) + s * np.asarray(BACKGROUND_BOTTOM)
    out = np.ones((y1 - y0, width, 4))
    out[..., :3] = rgb
    return out


def _dot(a: F64, b: F64) -> F64:
    return np.einsum("...i,...i->...", a, b)


def eye_vectors(scene: ChapterScene, hit: Hit, rays: Rays) -> F64:
    """(H, W, 3) unit vectors from the surface to the eye (off the object: against the ray)."""
    e = np.asarray(scene.camera.eye) - hit.position
    e /= np.maximum(np.linalg.norm(e, axis=-1, keepdims=True), 1e-300)
    return np.where(hit.mask[..., None], e, -rays.directions)


def scene_inputs(scene: ChapterScene, rows: tuple[int, int] | None = None) -> SceneInputs:
    """Per-pixel values of every input register t0-t5, v0, v1 (module docstring), plus mask/background.

    Off the object (``mask`` False) the registers hold finite, harmless values: t0 = (0, 0, 0, 1),
    t1-t3 the identity rows, t4 = ``eye_scale`` times the reversed ray, t5 = (0, 0, 1, 0),
    v0 = v1 = (0, 0, 0, 1). Composite with ``background`` there.

    ``rows=(y0, y1)``: the rows y0 .. y1 - 1 only, ((y1 - y0), W, 4) arrays with the same values as
    those rows of the whole frame's (every value is computed per pixel), so that a frame can be
    built band by band.

    Returns
    -------
    :class:`SceneInputs` of (H, W, 4) float64 arrays.
    """
    rays = scene.rays(rows)
    hit = scene.hit(rays)
    mask = hit.mask
    h, w = mask.shape
    m3 = mask[..., None]
    t_vec, b_vec, n_vec = hit.tangent, hit.bitangent, hit.normal
    e_unit = eye_vectors(scene, hit, rays)
    dirs, cols = scene.light_vectors()

    def vec4(xyz: F64, wv: float) -> F64:
        out = np.empty((h, w, 4))
        out[..., :3] = xyz
        out[..., 3] = wv
        return out

    ru, rv = scene.repeat
    t0 = vec4(np.stack([hit.uv[..., 0] * ru, hit.uv[..., 1] * rv, np.zeros((h, w))], axis=-1), 1.0)
    t0[~mask] = (0.0, 0.0, 0.0, 1.0)
    regs: dict[str, F64] = {"t0": t0}
    ident = np.eye(3)
    for row in range(3):
        # Row `row` of M = [T B N] (columns T, B, N): (T[row], B[row], N[row]).
        r = np.stack([t_vec[..., row], b_vec[..., row], n_vec[..., row]], axis=-1)
        regs[f"t{row + 1}"] = vec4(np.where(m3, r, ident[row]), 0.0)
    regs["t4"] = vec4(scene.eye_scale * e_unit, 0.0)
    if len(dirs):
        l0 = dirs[0]
        lt = np.stack([t_vec @ l0, b_vec @ l0, n_vec @ l0], axis=-1)
    else:
        lt = np.broadcast_to([0.0, 0.0, 1.0], (h, w, 3))
    regs["t5"] = vec4(np.where(m3, lt, (0.0, 0.0, 1.0)), 0.0)
    cos = np.maximum(n_vec @ dirs.T, 0.0) if len(dirs) else np.zeros((h, w, 0))
    diffuse = np.asarray(scene.ambient) + cos @ cols
    regs["v0"] = vec4(np.where(m3, np.clip(diffuse, 0.0, 1.0), 0.0), 1.0)
    refl = 2.0 * n_vec * _dot(n_vec, e_unit)[..., None] - e_unit
    if len(dirs):
        spec = np.maximum(refl @ dirs[0], 0.0)[..., None] ** scene.exponent * cols[0]
    else:
        spec = np.zeros((h, w, 3))
    regs["v1"] = vec4(np.where(m3, np.clip(spec, 0.0, 1.0), 0.0), 1.0)
    out = SceneInputs(regs)
    out.mask = mask
    out.background = background(w, scene.height, rows)
    return out


def _reduced_environment(env: F64) -> F64:
    from ps14.cubemaps import downsample_cube

    n = env.shape[1]
    if n > ENV_CONVOLVE_SIZE and n % ENV_CONVOLVE_SIZE == 0:
        return downsample_cube(env, ENV_CONVOLVE_SIZE)
    return env


def chapter_cubes(scene: ChapterScene, environment: object | None = None,
                  ) -> tuple[NDArray[Any], NDArray[Any]]:
    """``(reflection, diffuse)`` cube faces (6, N, N, 3) as the stages 2 and 4 textures hold them.

    uint8 for ``accumulate="hardware"`` (an environment is clamped to [0, 1] and rounded), float32
    for ``"float"``. ``environment`` (or the scene's) replaces the lights, see the module docstring.
    """
    env = scene.environment if environment is None else _check_environment(environment)
    if env is None:
        centre = scene.center
        refl = reflection_from_lights(scene.lights, scene.cube_size, scene.exponent, scene.reflection_ambient,
                                      scene.accumulate, centre)
        diff = diffuse_from_lights(scene.lights, scene.ambient, scene.cube_size, scene.accumulate, centre)
        return refl, diff
    from ps14.cubemaps import diffuse_from_probe_brute

    diff_f = diffuse_from_probe_brute(_reduced_environment(env), scene.cube_size)
    if scene.accumulate == "hardware":
        from ps14.textures.io import to_uint8

        return to_uint8(env.astype(np.float32)), to_uint8(diff_f)
    return env.astype(np.float32), diff_f.astype(np.float32)


def _rgba(faces: NDArray[Any]) -> NDArray[Any]:
    """Append an opaque alpha channel (255 or 1.0) so every texture is A8R8G8B8 / A32B32G32R32F."""
    one = 255 if faces.dtype == np.uint8 else 1.0
    alpha = np.full((*faces.shape[:-1], 1), one, dtype=faces.dtype)
    return np.concatenate([faces, alpha], axis=-1)


def chapter_textures(scene: ChapterScene, environment: object | None = None) -> dict[int, Any]:
    """The listing's textures ``{0: normal map, 2: reflection cube, 3: base map, 4: diffuse cube}``.

    Stage 0 and 3 are 2-D, bilinear, wrap; stages 2 and 4 cube maps, bilinear, clamp (module
    docstring). ``environment``: a (6, N, N, 3) float cube that replaces the lights for both
    cube maps (overrides the scene's own ``environment``).

    Returns
    -------
    dict of :class:`ps14.textures.texture.Texture` by stage, for :func:`ps14.run`'s ``textures``.
    """
    from ps14.textures.texture import texture_2d, texture_cube

    refl, diff = chapter_cubes(scene, environment)
    return {
        0: texture_2d(scene.normal_texels(), filter="linear", address="wrap"),
        2: texture_cube(_rgba(refl), filter="linear", address="clamp"),
        3: texture_2d(scene.base_texels(), filter="linear", address="wrap"),
        4: texture_cube(_rgba(diff), filter="linear", address="clamp"),
    }


__all__ = ["BACKGROUND_BOTTOM", "BACKGROUND_TOP", "DEFAULT_AMBIENT", "DEFAULT_LIGHTS", "DEFAULT_REPEAT",
           "ChapterScene", "SceneInputs", "background", "chapter_cubes", "chapter_textures", "eye_vectors",
           "scene_inputs"]
