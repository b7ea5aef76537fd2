"""Textures and samplers: formats of the era, 2D/cube/volume textures with mip chains, sampler
states, D3D9 sampling exact in every number model, cube geometry, and image files.

- :mod:`.cubegeom`: the cube conventions (face table, ties, solid angles).
- :mod:`.formats`, :mod:`.texture`: D3DFMT decoding; :class:`Texture`, :class:`SamplerState`.
- :mod:`.sampler`: :func:`sample`, what texld calls.
- :mod:`.io`, :mod:`.dds`, :mod:`.layouts`: image files, DDS, cube layouts and resampling.
- :mod:`.api`: :func:`load_texture`, :func:`load_cube`, :func:`save_texture`, :func:`save_cube`.
"""

from __future__ import annotations

from ps14.textures.api import load_cube, load_texture, save_cube, save_texture
from ps14.textures.texture import SamplerState, Texture, texture_2d, texture_cube, texture_volume

__all__ = ["SamplerState", "Texture", "texture_2d", "texture_cube", "texture_volume", "load_texture",
           "load_cube", "save_texture", "save_cube"]
