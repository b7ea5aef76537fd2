"""Scenes: what a listing reads per pixel, and the float64 truth to measure it against.

The scene model provides what a listing reads and no more: analytic objects (sphere, torus,
screen-aligned quad) seen through a Direct3D camera, their exact per-pixel tangent frames, uv and
eye vectors as input registers, procedural normal and base maps, and the two cube maps of the
chapter built from its lights. No rasteriser, no vertex shader.

- :mod:`.camera`: :class:`Camera` (LookAtLH, PerspectiveFovLH, D3D9 or D3D10 pixel centres).
- :mod:`.objects`: :class:`Sphere`, :class:`Torus`, :class:`Quad` and their :class:`Hit`.
- :mod:`.maps`: the riveted-panel normal map and painted base map; :func:`load_map`.
- :mod:`.chapter`: :class:`ChapterScene`, :func:`scene_inputs`, :func:`chapter_textures`.
- :mod:`.truth`: :func:`ground_truth`.
- :mod:`.inputs_file`: :func:`load_inputs` / :func:`save_inputs` (NPZ, EXR).
"""

from __future__ import annotations

from ps14.scenes.camera import Camera, Rays
from ps14.scenes.chapter import (
    DEFAULT_LIGHTS,
    ChapterScene,
    SceneInputs,
    chapter_cubes,
    chapter_textures,
    scene_inputs,
)
from ps14.scenes.inputs_file import load_inputs, save_inputs
from ps14.scenes.maps import PanelPattern, base_map, decode_normals, encode_normals, load_map, normal_map
from ps14.scenes.objects import Hit, Quad, Sphere, Torus
from ps14.scenes.truth import GroundTruth, ground_truth

__all__ = [
    "DEFAULT_LIGHTS", "Camera", "ChapterScene", "GroundTruth", "Hit", "PanelPattern", "Quad", "Rays",
    "SceneInputs", "Sphere", "Torus", "base_map", "chapter_cubes", "chapter_textures", "decode_normals",
    "encode_normals", "ground_truth", "load_inputs", "load_map", "normal_map", "save_inputs", "scene_inputs",
]
