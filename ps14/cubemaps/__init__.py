"""Diffuse (irradiance) cube maps: Brennan's per-light builder, brute-force and SH probe convolution.

Every builder returns a plain ``(6, N, N, 3)`` array in the face order and texel-centre
convention of :mod:`ps14.textures.cubegeom`; probe methods store **E / pi** (white furnace -> 1).

- :func:`diffuse_from_lights` / :func:`reflection_from_lights`: clear to ambient, add each light
  (``accumulate="float"`` or the 8-bit saturating ``"hardware"`` model), see :mod:`.lights`.
- :data:`METHODS`: probe methods by name, ``"brute"`` (:func:`diffuse_from_probe_brute`),
  ``"sh9"`` and ``"sh25"`` (:func:`diffuse_from_probe_sh` with 3 or 5 bands); look one up with
  :func:`probe_method`, which names the valid choices when given a wrong one.

References
----------
docs/cubemaps.md (conventions, what a diffuse cube map holds).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ps14.cubemaps.convolve import diffuse_from_probe_brute, downsample_cube
from ps14.cubemaps.lights import (
    DirectionalLight,
    Light,
    PointLight,
    diffuse_from_lights,
    light_arrays,
    reflection_from_lights,
)
from ps14.cubemaps.sh import (
    SH_COSINE_FACTORS,
    diffuse_from_probe_sh,
    irradiance_sh,
    project_sh,
    sh_basis,
    sh_from_lights,
    sh_index,
    sh_window,
)
from ps14.diagnostics import InputError

ProbeMethod = Callable[..., NDArray[np.float32]]


def _sh9(probe: object, size: int = 32, **kwargs: Any) -> NDArray[np.float32]:
    """SH irradiance with 3 bands (9 coefficients): :func:`diffuse_from_probe_sh` ``order=3``."""
    return diffuse_from_probe_sh(probe, size, order=3, **kwargs)


def _sh25(probe: object, size: int = 32, **kwargs: Any) -> NDArray[np.float32]:
    """SH irradiance with 5 bands (25 coefficients): :func:`diffuse_from_probe_sh` ``order=5``."""
    return diffuse_from_probe_sh(probe, size, order=5, **kwargs)


#: Probe methods by name; each is called as ``method(probe, size, **options)`` and returns
#: (6, N, N, 3) float32 E/pi. Every method takes ``negative="error"|"clamp"``; brute force also
#: ``progress`` and ``normalize``, the SH methods ``window`` and ``window_width``.
METHODS: dict[str, ProbeMethod] = {
    "brute": diffuse_from_probe_brute,
    "sh9": _sh9,
    "sh25": _sh25,
}


def probe_method(name: str) -> ProbeMethod:
    """The probe method called ``name`` (case-insensitive); InputError listing the valid names otherwise."""
    key = name.lower() if isinstance(name, str) else name
    if key not in METHODS:
        raise InputError(f"unknown diffuse cube-map method {name!r}; valid methods: {', '.join(METHODS)}")
    return METHODS[key]


__all__ = [
    "METHODS",
    "SH_COSINE_FACTORS",
    "DirectionalLight",
    "Light",
    "PointLight",
    "ProbeMethod",
    "diffuse_from_lights",
    "diffuse_from_probe_brute",
    "diffuse_from_probe_sh",
    "downsample_cube",
    "irradiance_sh",
    "light_arrays",
    "probe_method",
    "project_sh",
    "reflection_from_lights",
    "sh_basis",
    "sh_from_lights",
    "sh_index",
    "sh_window",
]
