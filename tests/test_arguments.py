"""Wrong arguments to the public functions: a PS14Error (an ArgumentError is a TypeError too) that
names the argument and the call that takes what was meant, never an AttributeError from inside."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import ps14
from ps14.diagnostics import ArgumentError

ROOT = Path(__file__).resolve().parents[1]
PROBE = ROOT / "ps14" / "data" / "courtyard.exr"
LISTING = "ps.1.4\ntexld r0, t0"
UV = {"t0": np.zeros((2, 2, 4))}
ARRAY = np.zeros((4, 4, 4), dtype=np.uint8)

CASES: dict[str, tuple[Callable[[], Any], str]] = {
    "texture as an array": (lambda: ps14.run(LISTING, UV, textures={0: ARRAY}),
                            "use textures={0: ps14.texture_2d(array)}"),
    "texture as a string": (lambda: ps14.run(LISTING, UV, textures={0: "bricks.png"}),
                            "textures={0: ps14.load_texture('bricks.png')}"),
    "texture as a 3-tuple": (lambda: ps14.run(LISTING, UV, textures={0: (1, 2, 3)}),
                             "a (texture, ps14.SamplerState) pair"),
    "texture pair, bad state": (lambda: ps14.run(LISTING, UV, textures={0: (ps14.texture_2d(ARRAY), "x")}),
                                "must be a ps14.SamplerState"),
    "textures as a list": (lambda: ps14.run(LISTING, UV, textures=[ARRAY]),  # type: ignore[arg-type]
                           "textures: give a mapping such as {0: ps14.texture_2d(array)}"),
    "inputs as a list": (lambda: ps14.run(LISTING, [1, 2]),  # type: ignore[arg-type]
                         "inputs: give a mapping such as {'t0': array"),
    "assemble(None)": (lambda: ps14.assemble(None), "assemble takes the listing as text, not NoneType"),  # type: ignore[arg-type]
    "assemble(bytes)": (lambda: ps14.assemble(b"ps.1.4"), "ps14.disassemble(data)"),  # type: ignore[arg-type]
    "tile='x'": (lambda: ps14.run(LISTING, UV, textures={0: ps14.texture_2d(ARRAY)}, tile="x"),  # type: ignore[arg-type]
                 "tile: give a whole number >= 1, not 'x'"),
    "tile=0": (lambda: ps14.run(LISTING, UV, textures={0: ps14.texture_2d(ARRAY)}, tile=0), "tile: give a whole"),
    "max_mip_level=nan": (lambda: ps14.texture_2d(ARRAY, max_mip_level=float("nan")), "max_mip_level"),
    "max_mip_level=-1": (lambda: ps14.texture_2d(ARRAY, max_mip_level=-1), "max_mip_level"),
    "lod_bias='x'": (lambda: ps14.texture_2d(ARRAY, lod_bias="x"), "lod_bias: give a finite number, not 'x'"),
    "lod_bias=inf": (lambda: ps14.texture_2d(ARRAY, lod_bias=float("inf")), "lod_bias: give a finite number"),
    "save_texture(array)": (lambda: ps14.save_texture(ARRAY, "x.png"),  # type: ignore[arg-type]
                            "save_texture(ps14.texture_2d(array), path)"),
    "save_texture(path, tex)": (lambda: ps14.save_texture("x.png", ps14.texture_2d(ARRAY)),  # type: ignore[arg-type]
                                "the texture first, then the path"),
    "load_texture(None)": (lambda: ps14.load_texture(None), "load_texture: give a file path"),  # type: ignore[arg-type]
    "load_cube(None)": (lambda: ps14.load_cube(None), "load_cube: give a file path"),  # type: ignore[arg-type]
}


@pytest.mark.parametrize("name", CASES)
def test_bad_argument_names_the_right_call(name: str) -> None:
    call, needle = CASES[name]
    with pytest.raises(ps14.PS14Error) as info:
        call()
    assert needle in str(info.value), str(info.value)


def test_argument_error_is_a_type_error_too() -> None:
    with pytest.raises(TypeError):
        ps14.run(LISTING, UV, textures={0: ARRAY})
    assert issubclass(ArgumentError, ps14.InputError)
    # Whole floats are fine as a mip level index.
    assert ps14.texture_2d(ARRAY, max_mip_level=2.0).sampler.max_mip_level == 2


def test_a_loaded_cube_is_a_probe() -> None:
    cube = ps14.load_cube(PROBE, size=8)
    from_texture = ps14.diffuse_cube_from_probe(cube, size=4, input_size=8)
    from_file = ps14.diffuse_cube_from_probe(PROBE, size=4, input_size=8)
    assert isinstance(from_texture, ps14.Texture) and from_texture.kind == "cube"
    # The same radiance either way (the file is resampled to 8 per face in both).
    assert np.array_equal(from_texture.levels[0], from_file.levels[0])
    refl = ps14.reflection_cube(probe=cube, size=4)
    assert refl.kind == "cube"
    # A lat-long texture too (load_texture of the equirectangular file).
    assert ps14.diffuse_cube_from_probe(ps14.load_texture(PROBE), size=4).kind == "cube"


@pytest.mark.parametrize("shape", [(5, 8, 8, 3), (6, 8, 4, 3), (2, 2)])
def test_a_probe_of_the_wrong_shape_is_a_clear_error(shape: tuple[int, ...]) -> None:
    with pytest.raises(ps14.InputError, match="probe"):
        ps14.diffuse_cube_from_probe(np.ones(shape), size=4)
