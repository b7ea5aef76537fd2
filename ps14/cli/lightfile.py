"""Lights for the ``ps14 cubemap`` commands: light files (TOML or JSON) and ``--light`` options.

File schema (TOML)::

    ambient = [0.05, 0.05, 0.1]          # optional, the colour the map is cleared to

    [[light]]
    type = "directional"                 # the way the light travels (D3DLIGHT9 Direction)
    direction = [0, -1, 1]
    color = [1, 0.5, 0.2]                # optional, default [1, 1, 1]

    [[light]]
    type = "point"
    position = [0, 4, -2]
    color = [1, 1, 1]                    # optional
    attenuation = [1, 0, 0.05]           # optional, 1 / (a0 + a1 d + a2 d^2), default [1, 0, 0]
    range = 20                           # optional, default unlimited

JSON: ``{"ambient": [...], "lights": [{"type": "directional", "direction": [...]}, ...]}``; a bare
list of light objects is accepted too. Either format may call the list ``light`` or ``lights``.

Option syntax (``--light``), fields separated by ``:`` and components by ``,``::

    directional:DX,DY,DZ[:R,G,B]                 (also dir:...)
    point:X,Y,Z[:R,G,B[:A0,A1,A2[:RANGE]]]

Every problem is an :class:`~ps14.diagnostics.InputError` naming the file (or option), the light
(1-based, in file order) and the field. The light values themselves are checked by
:class:`~ps14.cubemaps.DirectionalLight` / :class:`~ps14.cubemaps.PointLight`.
"""

from __future__ import annotations

import json
import math
import os
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ps14.cubemaps import DirectionalLight, Light, PointLight
from ps14.diagnostics import InputError

Vec3 = tuple[float, float, float]

#: Fields each light type takes (``type`` included); the first after ``type`` is required.
FIELDS: dict[str, tuple[str, ...]] = {
    "directional": ("type", "direction", "color"),
    "point": ("type", "position", "color", "attenuation", "range"),
}
_TYPE_ALIASES = {"directional": "directional", "dir": "directional", "point": "point"}

LIGHT_SYNTAX = ("directional:DX,DY,DZ[:R,G,B]  or  point:X,Y,Z[:R,G,B[:A0,A1,A2[:RANGE]]]")


@dataclass(frozen=True)
class LightSet:
    """Lights read from a file or options, and the ambient colour if one was given."""

    lights: tuple[Light, ...]
    ambient: Vec3 | None = None


def _number(value: object, where: str) -> float:
    """A finite real number from a TOML/JSON value (booleans are not numbers here)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"{where}: must be a number, got {value!r}")
    x = float(value)
    if math.isnan(x):
        raise InputError(f"{where}: must be a number, got NaN")
    return x


def _vec3(value: object, where: str) -> Vec3:
    """Three numbers from a TOML/JSON array."""
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise InputError(f"{where}: must be a list of 3 numbers, got {value!r}")
    x, y, z = (_number(v, where) for v in value)
    return (x, y, z)


def make_light(entry: object, where: str) -> Light:
    """One light from a table/object of the schema; ``where`` prefixes every message."""
    if not isinstance(entry, dict):
        raise InputError(f"{where}: must be a table/object with a 'type' field, got {entry!r}")
    kind_value = entry.get("type")
    if kind_value is None:
        raise InputError(f"{where}: field 'type' is missing; use \"directional\" or \"point\"")
    kind = _TYPE_ALIASES.get(str(kind_value).lower()) if isinstance(kind_value, str) else None
    if kind is None:
        raise InputError(f"{where}: field 'type': unknown light type {kind_value!r}; use \"directional\" or \"point\"")
    allowed = FIELDS[kind]
    unknown = sorted(set(entry) - set(allowed))
    if unknown:
        raise InputError(f"{where}: unknown field {unknown[0]!r} for a {kind} light; fields: {', '.join(allowed)}")
    required = allowed[1]
    if required not in entry:
        raise InputError(f"{where}: field {required!r} is missing: a {kind} light needs it (3 numbers)")
    values: dict[str, Any] = {}
    for name in allowed[1:]:
        if name in entry:
            f = f"{where}: field {name!r}"
            values[name] = _number(entry[name], f) if name == "range" else _vec3(entry[name], f)
    try:
        if kind == "directional":
            return DirectionalLight(**values)
        return PointLight(**values)
    except InputError as err:
        raise InputError(f"{where}: {err}") from None


def _parse_file(path: Path, text: str) -> object:
    """The decoded TOML or JSON document (by extension; by content for other names)."""
    ext = path.suffix.lower()
    as_json = ext == ".json" or (ext != ".toml" and text.lstrip()[:1] in ("{", "["))
    if as_json:
        try:
            return json.loads(text)
        except json.JSONDecodeError as err:
            raise InputError(f"{path}:{err.lineno}:{err.colno}: not valid JSON ({err.msg})") from None
        except RecursionError:
            # The decoder recurses per level of nesting; a light file needs three levels.
            raise InputError(f"{path}: not valid JSON (lists or objects nested too deeply)") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        raise InputError(f"{path}: not valid TOML ({err})") from None
    except RecursionError:
        raise InputError(f"{path}: not valid TOML (arrays or tables nested too deeply)") from None


def load_lights(path: str | os.PathLike[str]) -> LightSet:
    """Read a light file (schema in the module docstring).

    Raises
    ------
    InputError: the file is missing or unreadable, is not valid TOML/JSON, or a light is malformed;
        the message names the file, the light (1-based) and the field.
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{p}: no such light file") from None
    except IsADirectoryError:
        raise InputError(f"{p}: is a folder, not a light file") from None
    except UnicodeDecodeError:
        raise InputError(f"{p}: not a text file (expected TOML or JSON lights)") from None
    except OSError as err:
        raise InputError(f"{p}: cannot read ({err.strerror or err})") from None
    doc = _parse_file(p, text)
    ambient: Vec3 | None = None
    if isinstance(doc, list):
        entries: object = doc
    elif isinstance(doc, dict):
        unknown = sorted(set(doc) - {"light", "lights", "ambient"})
        if unknown:
            raise InputError(f"{p}: unknown top-level key {unknown[0]!r}; use 'light' (or 'lights') and 'ambient'")
        if "light" in doc and "lights" in doc:
            raise InputError(f"{p}: give the lights as 'light' or 'lights', not both")
        entries = doc.get("light", doc.get("lights", []))
        if "ambient" in doc:
            ambient = _vec3(doc["ambient"], f"{p}: field 'ambient'")
    else:
        raise InputError(f"{p}: expected a table/object of lights, got {type(doc).__name__}")
    if not isinstance(entries, list):
        raise InputError(f"{p}: 'lights' must be a list of light tables/objects, got {entries!r}")
    lights = tuple(make_light(e, f"{p}: light {i + 1}") for i, e in enumerate(entries))
    if not lights and ambient is None:
        raise InputError(f"{p}: defines no lights and no ambient colour")
    return LightSet(lights, ambient)


def parse_vec3(text: str, what: str) -> Vec3:
    """``"x,y,z"`` -> three floats; InputError naming ``what`` otherwise."""
    parts = [s.strip() for s in text.split(",")]
    if len(parts) != 3:
        raise InputError(f"{what}: expected 3 comma-separated numbers, got {text!r}")
    try:
        x, y, z = (float(s) for s in parts)
    except ValueError:
        raise InputError(f"{what}: expected 3 comma-separated numbers, got {text!r}") from None
    return (x, y, z)


def parse_light(spec: str) -> Light:
    """One ``--light`` option value (syntax in the module docstring)."""
    where = f"--light {spec!r}"
    kind_text, _, rest = spec.partition(":")
    kind = _TYPE_ALIASES.get(kind_text.strip().lower())
    if kind is None or not rest:
        raise InputError(f"{where}: expected {LIGHT_SYNTAX}")
    fields = rest.split(":")
    names = FIELDS[kind][1:]
    if len(fields) > len(names):
        raise InputError(f"{where}: a {kind} light takes at most {len(names)} fields "
                         f"({', '.join(names)}), got {len(fields)}")
    values: dict[str, Any] = {}
    for name, text in zip(names, fields, strict=False):
        f = f"{where}: field {name!r}"
        if name == "range":
            try:
                values[name] = float(text)
            except ValueError:
                raise InputError(f"{f}: must be a number, got {text!r}") from None
        else:
            values[name] = parse_vec3(text, f)
    try:
        return DirectionalLight(**values) if kind == "directional" else PointLight(**values)
    except InputError as err:
        raise InputError(f"{where}: {err}") from None


__all__ = ["FIELDS", "LIGHT_SYNTAX", "LightSet", "load_lights", "make_light", "parse_light", "parse_vec3"]
