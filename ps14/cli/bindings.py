"""What a listing runs on, from the command line: sizes, constants, textures and sampler states.

Shared by ``ps14 run`` and ``ps14 trace``. Two halves:

- parsing of the options ``--size WxH``, ``--const cN=r,g,b,a``, ``--tex STAGE=PATH``,
  ``--cube STAGE=PATH`` and ``--sampler STAGE=filter:linear,address:clamp,...`` into values, every
  bad value an :class:`~ps14.diagnostics.InputError` naming the option (exit code 2, one line);
- default textures by stage: a listing's ``; Stages:`` header (``0 = normal map (2D), 2 =
  reflection cube map, ...``) says what each stage holds, and :func:`default_textures` binds the
  built-in scene's map that fits (:func:`stage_default`): the chapter's normal map for a normal
  map, a du/dv map (V8U8) made from it for a du/dv map, the reflection or diffuse cube map for a
  cube stage, the base map for colour-like 2-D maps, and a checker otherwise. Stages the header
  does not describe (bytecode files have no comments) get the base map.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import re
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from ps14.cli.values import parse_vector
from ps14.diagnostics import InputError, PS14Error
from ps14.limits import MAX_DIGITS, MAX_FRAME_SIDE

if TYPE_CHECKING:
    from ps14.shader import Shader

#: The largest frame side accepted by ``--size`` (:data:`ps14.limits.MAX_FRAME_SIDE`).
MAX_SIDE = MAX_FRAME_SIDE
#: Checker texture: size and squares per side.
CHECKER_SIZE, CHECKER_SQUARES = 64, 8


# -- option parsing ---------------------------------------------------------------------------------

def parse_size(text: str, what: str = "--size") -> tuple[int, int]:
    """``"640x480"`` -> ``(640, 480)`` (width, height), each 1..:data:`MAX_SIDE`."""
    if text is None or not text.strip():
        raise InputError(f"{what}: the value is empty; expected WIDTHxHEIGHT such as 256x256")
    m = re.fullmatch(r"\s*(\d+)\s*[xX\u00d7]\s*(\d+)\s*", text)
    if not m:
        raise InputError(f"{what}: expected WIDTHxHEIGHT such as 256x256, got {text[:40]!r}")
    if max(len(m.group(1).lstrip("0")), len(m.group(2).lstrip("0"))) > MAX_DIGITS:
        raise InputError(f"{what}: width and height must be 1 to {MAX_SIDE} pixels, got {text.strip()[:40]}")
    w, h = int(m.group(1)), int(m.group(2))
    if not (1 <= w <= MAX_SIDE and 1 <= h <= MAX_SIDE):
        raise InputError(f"{what}: width and height must be 1 to {MAX_SIDE} pixels, got {w}x{h}")
    return w, h


def parse_pixel(text: str, what: str = "--pixel") -> tuple[int, int]:
    """``"40,30"`` -> ``(40, 30)`` (x, y), non-negative integers."""
    m = re.fullmatch(r"\s*(\d+)\s*,\s*(\d+)\s*", text or "")
    if not m:
        raise InputError(f"{what}: expected X,Y (non-negative integers) such as 40,30, got {text!r}")
    return int(m.group(1)), int(m.group(2))


def parse_stage(text: str, what: str) -> int:
    """A texture stage number 0-5 (``"3"`` or ``"s3"``)."""
    t = text.strip().lower().removeprefix("s")
    if not t.isdigit() or not 0 <= int(t) <= 5:
        raise InputError(f"{what}: the stage must be 0 to 5 (ps.1.4 has six texture stages), got {text!r}")
    return int(t)


def split_assignment(text: str, what: str, example: str) -> tuple[str, str]:
    """``"KEY=VALUE"`` -> ``(KEY, VALUE)``, both non-empty."""
    key, sep, value = text.partition("=")
    if not sep or not key.strip() or not value.strip():
        raise InputError(f"{what}: expected {example}, got {text!r}")
    return key.strip(), value.strip()


def parse_constants(items: Iterable[str] | None) -> dict[str, tuple[float, ...]]:
    """Repeated ``--const cN=r,g,b,a`` -> ``{"c1": (r, g, b, a)}`` (later ones win)."""
    out: dict[str, tuple[float, ...]] = {}
    for item in items or ():
        name, value = split_assignment(item, "--const", "cN=r,g,b,a such as c1=0.5,0.5,0.5,1")
        name = name.lower()
        if not re.fullmatch(r"c[0-7]", name):
            raise InputError(f"--const: ps.1.4 has constants c0 to c7, got {name!r}")
        out[name] = parse_vector(value, f"--const {name}")
    return out


def parse_bump(items: Iterable[str] | None) -> dict[int, tuple[float, ...]]:
    """Repeated ``--bump STAGE=M00,M01,M10,M11[,LSCALE,LOFFSET]`` -> ``{stage: state}`` (D3DTSS_BUMPENVMATxx,
    and texbeml's D3DTSS_BUMPENVLSCALE and BUMPENVLOFFSET)."""
    out: dict[int, tuple[float, ...]] = {}
    for item in items or ():
        key, value = split_assignment(item, "--bump", "STAGE=M00,M01,M10,M11 such as 1=0.5,0,0,0.5")
        vec = parse_vector(value, f"--bump {item}", most=6)
        if len(vec) not in (4, 6):
            raise InputError(f"--bump {item}: give the four matrix entries M00,M01,M10,M11 (and, for texbeml, "
                             "the luminance scale and offset: six numbers)")
        out[parse_stage(key, f"--bump {item}")] = vec
    return out


def parse_projected(items: Iterable[str] | None) -> dict[int, int | str]:
    """Repeated ``--projected STAGE=3|4|last`` -> ``{stage: count}`` (D3DTTFF_PROJECTED with D3DTTFF_COUNT3
    or 4, or with no valid count: :func:`ps14.lowering.resolve_projection`)."""
    from ps14.lowering import LAST

    out: dict[int, int | str] = {}
    for item in items or ():
        key, value = split_assignment(item, "--projected", "STAGE=COUNT such as 1=4")
        value = value.strip().lower()
        if value not in ("3", "4", LAST):
            raise InputError(f"--projected {item}: give the stage's coordinate count, 3 (divide by z) or 4 (by w), "
                             "or last (D3DTTFF_PROJECTED alone: the coordinate set's last component)")
        out[parse_stage(key, f"--projected {item}")] = value if value == LAST else int(value)
    return out


def projection_of(shader: Shader, projected: Mapping[int, int | str],
                  components: Mapping[str, int]) -> tuple[tuple[int, int], ...]:
    """The plan's ``(stage, count)`` pairs of ``--projected`` for ``shader`` (a :class:`ps14.Shader`),
    given the component count of each register the command's inputs give (``{"t0": 3, ...}``; a
    scene's carry four)."""
    from ps14.lowering import LAST, resolve_projection
    from ps14.program import refuse_projection

    if projected:
        refuse_projection(shader)

    counts = {int(n[1]): k for n, k in components.items() if n.startswith("t")}
    for stage, count in projected.items():
        if count == LAST and counts.get(stage, 4) < 3:
            raise InputError(f"--projected {stage}=last: t{stage} has {counts[stage]} component(s); without a count "
                             f"the divisor is the last of three or four: give t{stage} three or four, or a count")
    return resolve_projection(projected, counts)


def parse_samplers(items: Iterable[str] | None) -> dict[int, str]:
    """Repeated ``--sampler STAGE=SETTINGS`` -> ``{stage: settings}``, each checked by parsing it once."""
    from ps14.textures.texture import SamplerState

    out: dict[int, str] = {}
    for item in items or ():
        key, value = split_assignment(item, "--sampler", "STAGE=SETTINGS such as 0=filter:point,address:clamp")
        stage = parse_stage(key, f"--sampler {item}")
        try:
            SamplerState.parse(value)
        except PS14Error as err:
            raise InputError(f"--sampler {item}: {err}") from None
        out[stage] = value
    return out


def parse_files(items: Iterable[str] | None, option: str) -> dict[int, str]:
    """Repeated ``--tex STAGE=PATH`` / ``--cube STAGE=PATH`` -> ``{stage: path}``."""
    out: dict[int, str] = {}
    for item in items or ():
        key, value = split_assignment(item, option, "STAGE=PATH such as 0=bricks.png")
        out[parse_stage(key, f"{option} {item}")] = value
    return out


def add_binding_options(p: argparse.ArgumentParser, constants: bool = True) -> None:
    """The texture options of ``run`` and ``trace`` (and ``--const`` unless the parser has ``--cN``)."""
    p.add_argument("--tex", action="append", metavar="STAGE=PATH",
                   help="bind a 2-D texture file (PNG, EXR, DDS, ...) to a stage; repeatable")
    p.add_argument("--cube", action="append", metavar="STAGE=PATH",
                   help="bind a cube map file (DDS cube, cross, strip, lat-long, ...) to a stage; repeatable")
    p.add_argument("--sampler", action="append", metavar="STAGE=SETTINGS",
                   help="sampler state of a stage, e.g. 0=filter:point,address:clamp,mip:none; repeatable")
    p.add_argument("--bump", action="append", metavar="STAGE=M00,M01,M10,M11[,LSCALE,LOFFSET]",
                   help="bump-environment matrix of a stage, for bem/texbem (default all 0), and texbeml's "
                        "luminance scale and offset; repeatable")
    p.add_argument("--projected", action="append", metavar="STAGE=3|4|last",
                   help="ps.1.1-1.3: the stage's D3DTTFF_PROJECTED with COUNT3 (tex divides by z) or COUNT4 "
                        "(by w), or last (no count: by the coordinates' last component); repeatable")
    if constants:
        p.add_argument("--const", action="append", metavar="cN=R,G,B,A",
                       help="a runtime constant (a def in the listing overrides it); repeatable")


# -- the "; Stages:" header -------------------------------------------------------------------------

@dataclass(frozen=True)
class StageInfo:
    """What a listing's header says a stage holds.

    Attributes
    ----------
    stage: 0-5. kind: ``"2d"``, ``"cube"`` or ``"volume"``. description: the header's words.
    """

    stage: int
    kind: str
    description: str


_LABEL = re.compile(r"^\s*(?:;|//)\s*([A-Za-z][A-Za-z ]*):\s*(.*)$")
_COMMENT = re.compile(r"^\s*(?:;|//)(.*)$")


def parse_stages(source: str) -> dict[int, StageInfo]:
    """The ``; Stages:`` header of a listing (continued on following comment lines) by stage.

    ``"0 = normal map (2D), 2 = reflection cube map"`` -> ``{0: StageInfo(0, "2d", "normal map
    (2D)"), 2: StageInfo(2, "cube", "reflection cube map")}``. A stage is a cube map when its
    description says "cube", a volume when it says "volume", else 2-D. No header: ``{}``.
    """
    text: list[str] = []
    inside = False
    for line in source.splitlines():
        label = _LABEL.match(line)
        comment = _COMMENT.match(line)
        if label and label.group(1).strip().lower() == "stages":
            inside = True
            text.append(label.group(2))
        elif inside and comment and not label and comment.group(1).strip():
            text.append(comment.group(1))
        elif inside:
            break
    joined = " ".join(t.strip() for t in text)
    out: dict[int, StageInfo] = {}
    # Entries are "N = words", separated by the comma before the next "N =" (descriptions have
    # commas of their own inside parentheses, e.g. "(2D, signed V8U8)").
    for m in re.finditer(r"(\d)\s*=\s*(.*?)(?=,\s*\d\s*=|$)", joined):
        desc = m.group(2).strip().rstrip(",").strip()
        low = desc.lower()
        kind = "cube" if re.search(r"\bcube", low) else "volume" if "volume" in low else "2d"
        out[int(m.group(1))] = StageInfo(int(m.group(1)), kind, desc)
    return out


#: The words of a ``; Stages:`` description that pick a built-in map, in the order they are tried:
#: ``(kind of stage or None for any, pattern, built-in map, what the map is)``. The first match wins;
#: a 2-D stage that matches none gets the checker (with a warning), a stage missing from the header
#: the base map. ``ps14 run --help`` and the README list this table (:func:`stages_help`).
STAGE_NAMES: tuple[tuple[str | None, str, str, str], ...] = (
    ("cube", r"diffuse", "diffuse", "the scene's diffuse (irradiance) cube map, from its lights"),
    ("cube", r"", "reflection", "the scene's reflection cube map, from its lights"),
    ("volume", r"", "volume", "a 3-D checker"),
    ("2d", r"du/dv|dudv", "dudv", "a V8U8 du/dv map made from the normal map (for bem)"),
    ("2d", r"normal map", "normal", "the scene's bump normal map"),
    ("2d", r"base map|colou?r map|sprite colou?r|scene colou?r|image|grass", "base",
     "the scene's base map, gloss in alpha"),
)
#: What a 2-D stage whose description matches no :data:`STAGE_NAMES` pattern gets.
FALLBACK = "checker"


def stage_default(info: StageInfo | None) -> str:
    """Which built-in map a stage gets (:data:`STAGE_NAMES`): ``normal``, ``dudv``, ``base``,
    ``checker``, ``reflection``, ``diffuse`` (cube maps) or ``volume`` (a volume checker)."""
    if info is None:
        return "base"
    low = info.description.lower()
    for kind, pattern, name, _ in STAGE_NAMES:
        if kind == info.kind and re.search(pattern, low):
            return name
    return FALLBACK


#: What the built-in scene gives each input register (the user's summary of
#: :func:`ps14.scenes.scene_inputs`; tests check the constant components it states).
SCENE_REGISTERS: tuple[tuple[str, str], ...] = (
    ("t0", "(u, v, 0, 1): texture coordinates of the object (normal and base maps, wrapped)"),
    ("t1-t3", "rows of the tangent frame M = [T B N]: t1 = (T.x, B.x, N.x, 0), t2 = (T.y, B.y, N.y, 0), "
              "t3 = (T.z, B.z, N.z, 0)"),
    ("t4", "eye vector, surface to eye (world space, length eye_scale), w = 0"),
    ("t5", "unit vector to light 0 in tangent space (T.l, B.l, N.l, 0)"),
    ("v0", "per-pixel diffuse colour of the lights, saturated, alpha 1"),
    ("v1", "specular colour of light 0, saturated, alpha 1"),
)


def scene_help() -> str:
    """The scene contract: what each input register holds and the ``; Stages:`` vocabulary, as
    plain-text lines for ``ps14 run --help`` (the README holds the same tables)."""
    lines = ["the built-in scene (--scene) gives every input register, per pixel of the object:"]
    lines += [f"  {reg:6} {what}" for reg, what in SCENE_REGISTERS]
    lines += ["  off the object: t0 = (0, 0, 0, 1), t1-t3 identity rows, v0 = v1 = (0, 0, 0, 1); the image shows",
              "  the background there",
              "",
              'the listing\'s "; Stages:" comment (e.g. "; Stages: 0 = normal map (2D), 2 = reflection cube map")',
              'picks the built-in texture of each sampled stage; "cube" in a description makes it a cube map,',
              '"volume" a volume, else 2-D; the first match wins:']
    for kind, pattern, _, what in STAGE_NAMES:
        words = ", ".join(f'"{w.replace("colou?r", "colour")}"' for w in pattern.split("|")) if pattern else "any"
        lines.append(f"  {kind} {words}: {what}")
    lines += [f"  2d, any other words: a {FALLBACK} (with a warning)",
              "  a sampled stage the comment does not list: the base map (with a warning)",
              "--tex / --cube replace a stage's texture; one for a stage the listing never samples is warned about"]
    return "\n".join(lines)


@functools.lru_cache(maxsize=4)
def _checker(volume: bool = False) -> NDArray[np.uint8]:
    """Light and dark squares; alpha 255 on light squares and 64 on dark ones, so alpha-driven
    listings (cutouts, blends) show the pattern too."""
    n, k = CHECKER_SIZE, CHECKER_SIZE // CHECKER_SQUARES
    idx = np.arange(n) // k
    light = ((idx[:, None] + idx[None, :]) % 2 == 0)
    if volume:
        light = (light[None] ^ (idx[:, None, None] % 2 == 1))
    out = np.where(light[..., None], np.uint8(224), np.uint8(48)).repeat(4, axis=-1).astype(np.uint8)
    out[..., 3] = np.where(light, 255, 64)
    out.flags.writeable = False
    return out


def _dudv(normal: NDArray[np.uint8]) -> NDArray[np.int8]:
    """A V8U8 du/dv map from the normal map: the tangent-space x, y slopes as signed 8-bit texels."""
    return (normal[..., :2].astype(np.int16) - 128).astype(np.int8)


def default_texture(kind: str, scene: Any, cubes: Mapping[str, Any]) -> Any:
    """The built-in texture of :func:`stage_default` ``kind`` for ``scene`` (a ChapterScene).

    ``cubes``: ``{"reflection": texture, "diffuse": texture}`` (built once per frame by the caller).
    2-D maps are bilinear and wrap, as the chapter's stages (:func:`ps14.scenes.chapter_textures`).
    """
    from ps14.textures.texture import texture_2d, texture_volume

    if kind in cubes:
        return cubes[kind]
    if kind == "normal":
        return texture_2d(scene.normal_texels(), filter="linear", address="wrap")
    if kind == "dudv":
        return texture_2d(_dudv(scene.normal_texels()), format="V8U8", filter="linear", address="wrap")
    if kind == "checker":
        return texture_2d(_checker(), filter="linear", address="wrap")
    if kind == "volume":
        return texture_volume(_checker(volume=True), filter="linear", address="wrap")
    return texture_2d(scene.base_texels(), filter="linear", address="wrap")


def default_textures(source: str, stages: Iterable[int], scene: Any) -> dict[int, Any]:
    """Textures for the ``stages`` a listing samples, chosen from its ``; Stages:`` header."""
    from ps14.scenes import chapter_textures

    info = parse_stages(source)
    wanted = {s: stage_default(info.get(s)) for s in stages}
    cubes: dict[str, Any] = {}
    if any(k in ("reflection", "diffuse") for k in wanted.values()):
        chapter = chapter_textures(scene)
        cubes = {"reflection": chapter[2], "diffuse": chapter[4]}
    return {s: default_texture(k, scene, cubes) for s, k in sorted(wanted.items())}


def binding_warnings(source: str, stages: Iterable[int], tex: Mapping[int, str] | None = None,
                     cube: Mapping[int, str] | None = None, samplers: Mapping[int, str] | None = None,
                     bump: Mapping[int, Any] | None = None, bem_stages: Iterable[int] = ()) -> list[str]:
    """One line for each thing a user would not expect of a run's textures: a ``--tex``, ``--cube``
    or ``--sampler`` for a stage no instruction samples, a ``--bump`` for a stage no bem reads
    (``bem_stages``): each changes nothing; and the built-in stand-ins (:data:`FALLBACK`, or the
    base map for a stage the header does not list)."""
    sampled = sorted(set(stages))
    where = f"it samples {', '.join(map(str, sampled))}" if sampled else "it samples no texture"
    out = []
    for option, given in (("--tex", tex), ("--cube", cube), ("--sampler", samplers), ("--bump", bump)):
        if option == "--bump":
            # A bump matrix is read by bem (of the stage it names), not by texld.
            for stage in sorted(set(given or {}) - set(bem_stages)):
                out.append(f"--bump {stage}=...: no bem of the listing reads the matrix of stage {stage}; "
                           "the option changes nothing")
            continue
        for stage in sorted(set(given or {}) - set(sampled)):
            out.append(f"{option} {stage}=...: no instruction of the listing samples stage {stage} ({where}); "
                       "the option changes nothing")
    info = parse_stages(source)
    bound = set(tex or {}) | set(cube or {})
    checker = [s for s in sampled if s not in bound and s in info and stage_default(info[s]) == FALLBACK]
    if checker:
        named = ", ".join(f"{s} ({info[s].description!r})" for s in checker)
        out.append(f"stage {named}: the \"; Stages:\" comment names no map ps14 knows, so it gets a built-in "
                   f"{FALLBACK} (the names it knows: ps14 run --help); bind a file with --tex STAGE=FILE")
    unlisted = [s for s in sampled if s not in bound and s not in info]
    if unlisted:
        out.append(f"stage {', '.join(map(str, unlisted))}: not in the listing's \"; Stages:\" comment, so it gets "
                   "the built-in base map; bind a file with --tex STAGE=FILE")
    return out


def divide_by_zero_hints(plan: Any, inputs: Mapping[str, Any], mask: Any) -> list[str]:
    """A hint for each projective divide (``_dz``/``_dw`` of texld/texcrd) by an input component the
    built-in scene holds at 0 over the whole object (t1-t5 have w = 0, t0 has z = 0): the listing
    expects coordinates the scene does not give, and its image shows the divide's saturated value."""
    from ps14.program import TexStep

    out = []
    for step in plan.steps:
        if not isinstance(step, TexStep):
            continue
        for src in step.instr.sources:
            if src.modifier not in ("dz", "dw") or src.reg.file != "t":
                continue
            # The divisor is z or w itself whatever the selector (engines.common.texture_coords).
            name, comp = f"t{src.reg.index}", 2 if src.modifier == "dz" else 3
            values = np.asarray(inputs[name])[..., comp]
            if values.shape == np.shape(mask) and not np.any(values[mask]):
                where = f"line {step.instr.pos.line}: " if step.instr.pos.line > 0 else ""  # bytecode has none
                out.append(f"{where}{src} divides by {name}.{'xyzw'[comp]}, which the built-in scene holds at 0 on "
                           f"the whole object (see the register table in ps14 run --help): what the listing computes "
                           f"from it means nothing here; give the coordinates it expects with --inputs FILE")
    return out


def bind_textures(source: str, stages: Iterable[int], scene: Any, tex: Mapping[int, str] | None = None,
                  cube: Mapping[int, str] | None = None, samplers: Mapping[int, str] | None = None,
                  ) -> dict[int, Any]:
    """Textures for a run: files given with ``--tex`` / ``--cube`` first, the built-in defaults for
    the other sampled stages, then ``--sampler`` settings applied on top of each stage's own.

    Raises
    ------
    InputError: unreadable files (named), a stage given both a 2-D and a cube file.
    """
    from ps14.textures import load_cube, load_texture
    from ps14.textures.texture import SamplerState

    tex, cube, samplers = dict(tex or {}), dict(cube or {}), dict(samplers or {})
    both = sorted(set(tex) & set(cube))
    if both:
        raise InputError(f"stage {both[0]} is given both --tex and --cube; give one")
    bound: dict[int, Any] = {}
    for stage, path in tex.items():
        bound[stage] = load_texture(path, filter="linear", address="wrap")
    for stage, path in cube.items():
        bound[stage] = load_cube(path, filter="linear")
    rest = sorted(set(stages) - set(bound))
    if rest:
        bound.update(default_textures(source, rest, scene))
    for stage, settings in samplers.items():
        if stage not in bound:
            continue  # a sampler for a stage the program never samples changes nothing
        t = bound[stage]
        bound[stage] = dataclasses.replace(t, sampler=SamplerState.parse(settings, base=t.sampler))
    return bound


def stage_summary(source: str, stages: Sequence[int], tex: Mapping[int, str], cube: Mapping[int, str]) -> str:
    """One line saying what each sampled stage is bound to (for the CLI's report)."""
    info = parse_stages(source)
    parts = []
    for s in sorted(stages):
        what = tex.get(s) or cube.get(s) or f"built-in {stage_default(info.get(s))}"
        parts.append(f"{s}: {what}")
    return "stages " + ", ".join(parts) if parts else "no texture stages"


__all__ = [
    "FALLBACK", "MAX_SIDE", "STAGE_NAMES", "StageInfo", "add_binding_options", "bind_textures", "binding_warnings",
    "SCENE_REGISTERS", "default_texture", "default_textures", "divide_by_zero_hints", "scene_help",
    "parse_constants", "parse_files", "parse_pixel", "parse_samplers", "parse_size", "parse_stage",
    "parse_stages", "split_assignment", "stage_default", "stage_summary",
]
