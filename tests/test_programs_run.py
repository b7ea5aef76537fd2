"""Every listing in ``programs/`` runs with ``ps14 run`` on the built-in scene in every number model
and engine, and the engines write the same bytes.

``tests/test_cli_run.py`` runs each listing once (default model and engine); here each listing runs
on a small frame of the sphere scene in r200, swiftshader, float32 and ideal with the reference and
numpy engines, and the files each writes (the 8-bit frame, the float colour, and the depth and kill
images of texdepth / texkill listings) must be byte-identical between engines. The compiled engine
joins in one model per listing by default (listing i in model i mod 4, as tests/test_hostile.py
rotates it: each case loads or compiles kernels) and in every model under
``PS14_HYPOTHESIS=thorough``. Listings that read per-stage state the scene does not hold get it
from :data:`FLAGS`.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from ps14.cli import main
from ps14.program import plan

ROOT = Path(__file__).resolve().parents[1]
PROGRAMS = sorted((ROOT / "programs").glob("*.psh"))
PROFILES = ("r200", "swiftshader", "float32", "ideal")
THOROUGH = os.environ.get("PS14_HYPOTHESIS") == "thorough"
SIZE = "8x8"

#: The options a listing's scene needs beyond the defaults: the bump matrix of the bem / texbem /
#: texbeml stage (D3D's default is all 0, which leaves the perturbation out), texbeml's luminance
#: scale and offset, and one projected ps.1.1 stage (the scene's t0 carries four components, so
#: ``last`` divides by its w).
FLAGS: dict[str, tuple[str, ...]] = {
    "bump_env_mapping": ("--bump", "1=0.5,0,0,0.5"),
    "ps11_texbem_water": ("--bump", "1=0.5,0,0,0.5"),
    "ps11_texbeml_luminance": ("--bump", "1=0.5,0,0,0.5,1,0"),
    "ps11_tex_modulate": ("--projected", "0=last"),
}


def engines_for(index: int, profile: str) -> tuple[str, ...]:
    """Reference and numpy always; compiled for listing ``index`` in one model by default."""
    compiled = THOROUGH or PROFILES.index(profile) == index % len(PROFILES)
    return ("reference", "numpy", "compiled") if compiled else ("reference", "numpy")


def _written(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def test_the_flags_cover_every_listing_with_bump_state() -> None:
    # A new bem/texbem listing needs its bump matrix here, or its frame shows no perturbation.
    bem = {p.stem for p in PROGRAMS if plan(p.read_text()).bem_stages}
    assert bem and bem <= set(FLAGS), bem - set(FLAGS)
    assert set(FLAGS) <= {p.stem for p in PROGRAMS}


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("index", range(len(PROGRAMS)), ids=[p.stem for p in PROGRAMS])
def test_listing_runs_in_every_model_and_engine_with_the_same_bytes(index: int, profile: str, tmp_path: Path,
                                                                     capsys: pytest.CaptureFixture[str]) -> None:
    program = PROGRAMS[index]
    pytest.importorskip("numba") if "compiled" in engines_for(index, profile) else None
    written = {}
    for engine in engines_for(index, profile):
        folder = tmp_path / engine
        folder.mkdir()
        args = ["run", str(program), "--size", SIZE, "--profile", profile, "--engine", engine,
                "-o", str(folder / "frame.png"), "--float", str(folder / "frame.exr"), *FLAGS.get(program.stem, ())]
        assert main(args) == 0, capsys.readouterr().err
        assert f"engine {engine}" in capsys.readouterr().out
        written[engine] = _written(folder)
    ref = written["reference"]
    assert {"frame.png", "frame.exr"} <= set(ref)
    for engine, files in written.items():
        assert files.keys() == ref.keys(), (engine, sorted(files))
        for name, data in files.items():
            assert data == ref[name], f"{program.name} {profile}: {engine}'s {name} differs from the reference's"
