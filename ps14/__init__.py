"""ps14: an emulator for Direct3D pixel shaders 1.x, above all 1.4 (``ps.1.4``).

It assembles, validates and executes ps.1.x (1.1-1.4) listings per pixel against software texture samplers,
in number models that reproduce the R200-era fixed-point pipeline (``r200``, ``swiftshader``) and in
float models for comparison (``float32``, ``ideal``).

>>> import ps14
>>> ps14.run_pixel("ps.1.4\\nmov r0, v0", v0=(0.5, 0.25, 1.0, 1.0)).rgba8
(128, 64, 255, 255)

The public names are imported on first use (module ``__getattr__``), so a tool that needs only
part of the package (``ps14 check`` in an editor or a pre-commit hook) does not pay for numpy, the
scene, the samplers' image I/O or numba.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from ps14.diagnostics import ArgumentError, Diagnostic, InputError, PS14Error, ShaderError, Unavailable

if TYPE_CHECKING:
    from ps14 import scenes
    from ps14.cubemaps.api import diffuse_cube, diffuse_cube_from_probe, reflection_cube
    from ps14.cubemaps.lights import DirectionalLight, PointLight
    from ps14.effects import Effect, load_effect
    from ps14.inputs import Affine
    from ps14.machine import PixelResult, Result, run, run_pixel
    from ps14.models import MODELS, NumberModel, get_model
    from ps14.options import LanguageOptions
    from ps14.shader import Shader, assemble, disassemble, load_shader
    from ps14.textures import (
        SamplerState,
        Texture,
        load_cube,
        load_texture,
        save_cube,
        save_texture,
        texture_2d,
        texture_cube,
        texture_volume,
    )
    from ps14.tracing import Trace, trace

__version__ = "0.1.0"

#: Where each lazily imported public name lives (``""``: the name is a submodule of ps14).
_LAZY: dict[str, str] = {
    "scenes": "",
    **dict.fromkeys(("diffuse_cube", "diffuse_cube_from_probe", "reflection_cube"), "ps14.cubemaps.api"),
    **dict.fromkeys(("DirectionalLight", "PointLight"), "ps14.cubemaps.lights"),
    **dict.fromkeys(("Effect", "load_effect"), "ps14.effects"),
    "Affine": "ps14.inputs",
    **dict.fromkeys(("PixelResult", "Result", "run", "run_pixel"), "ps14.machine"),
    **dict.fromkeys(("MODELS", "NumberModel", "get_model"), "ps14.models"),
    "LanguageOptions": "ps14.options",
    **dict.fromkeys(("Shader", "assemble", "disassemble", "load_shader"), "ps14.shader"),
    **dict.fromkeys(("SamplerState", "Texture", "load_cube", "load_texture", "save_cube", "save_texture",
                     "texture_2d", "texture_cube", "texture_volume"), "ps14.textures"),
    **dict.fromkeys(("Trace", "trace"), "ps14.tracing"),
}


def __getattr__(name: str) -> Any:
    where = _LAZY.get(name)
    if where is None:
        raise AttributeError(f"module 'ps14' has no attribute {name!r}")
    # The first public name loads the fork rule's module first: it counts this process's threads
    # (numpy's BLAS pool included) as the baseline a fork needs (engines/forking.py), before any
    # of ps14's own work can start others.
    importlib.import_module("ps14.engines.forking")
    value = importlib.import_module(f"ps14.{name}") if where == "" else getattr(importlib.import_module(where), name)
    globals()[name] = value  # later lookups are plain module attributes
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))


def validate(text: str, filename: str = "<string>") -> list[Diagnostic]:
    """Every problem of a listing (syntax and validation), as diagnostics; empty when valid."""
    from ps14.validation import validate as _validate

    return _validate(text, filename)


__all__ = [
    "Affine", "ArgumentError", "Diagnostic", "InputError", "PS14Error", "ShaderError", "Unavailable", "PixelResult",
    "Result",
    "run", "run_pixel", "MODELS", "NumberModel", "get_model", "LanguageOptions", "Shader", "assemble",
    "disassemble", "load_shader", "validate", "__version__", "SamplerState", "Texture", "load_cube", "load_texture",
    "save_cube", "save_texture", "texture_2d", "texture_cube", "texture_volume", "Trace", "trace", "diffuse_cube",
    "diffuse_cube_from_probe", "reflection_cube", "DirectionalLight", "PointLight", "scenes", "Effect", "load_effect",
]
