"""``ps14 demo``: the files it writes, what it prints, its term frames, and its failures (one line,
exit 2, nothing written)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from ps14.cli import main
from ps14.render import chapter_listing, light_textures, render_terms
from ps14.scenes import ChapterScene, scene_inputs
from ps14.textures.io import read_image

FILES = {"final.png", "diffuse.png", "specular.png", "ideal.png", "difference_x16.png", "diffuse_cube.png",
         "reflection_cube.png", "summary.txt"}


def test_demo_writes_every_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "demo"
    assert main(["demo", "--size", "48x32", "-o", str(out)]) == 0
    assert {p.name for p in out.iterdir()} == FILES
    for name in FILES - {"summary.txt", "diffuse_cube.png", "reflection_cube.png"}:
        assert read_image(out / name).pixels.shape == (32, 48, 4), name
    # Horizontal crosses of the 32-texel maps: 4 x 3 faces.
    assert read_image(out / "diffuse_cube.png").pixels.shape[:2] == (96, 128)
    printed = capsys.readouterr().out
    for step in ("map build", "render final (r200)", "render diffuse", "render specular", "render final (ideal)",
                 "write final.png", "total"):
        assert step in printed, step
    assert "mean" in printed and "99th percentile" in printed and "max" in printed
    summary = (out / "summary.txt").read_text()
    assert "x 16" in summary and "r200" in summary and "timings" in summary


def test_demo_torus_other_profile(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "--object", "torus", "--size", "24x24", "--profile", "swiftshader", "--amplify", "8",
                 "-v", "-o", str(tmp_path)]) == 0
    assert "difference_x8.png" in {p.name for p in tmp_path.iterdir()}
    # The README: -v on run and demo prints auto's choice and the times it compared.
    err = capsys.readouterr().err
    assert "ps14: engine auto -> numpy: expected numpy" in err and "576 pixels" in err


def test_terms_add_up_to_the_frame() -> None:
    scene = ChapterScene("sphere", 32, 32)
    regs = scene_inputs(scene)
    frames = render_terms(chapter_listing()[0], scene, "r200", textures=light_textures(scene), inputs=regs)
    m = regs.mask
    final = frames["final"].rgba8[m][:, :3].astype(int)
    parts = frames["diffuse"].rgba8[m][:, :3].astype(int) + frames["specular"].rgba8[m][:, :3].astype(int)
    unsaturated = final < 255
    # Each term rounds once where the frame rounds the sum once: at most one step apart each.
    assert np.abs(final - parts)[unsaturated].max() <= 2
    assert frames["specular"].rgba8[m][:, :3].max() > 0 and frames["diffuse"].rgba8[m][:, :3].max() > 0


def test_demo_with_probe(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    probe = Path(__file__).resolve().parents[1] / "ps14" / "data" / "courtyard.exr"  # shipped: never skipped
    assert main(["demo", "--size", "16x16", "--probe", str(probe), "-o", str(tmp_path)]) == 0
    assert {p.name for p in tmp_path.iterdir()} == FILES
    summary = (tmp_path / "summary.txt").read_text()
    assert "probe" in summary
    # One statement of the face sizes, each map's own.
    assert summary.count("^2 per face") == 2
    assert "cube maps: reflection 128^2 per face, diffuse 32^2 per face" in summary
    # The reflection map's 8-bit clipping is the same for every model: the in-range error is reported apart.
    assert "r200 (in range)" in summary and "ideal (in range)" in summary


def test_probe_error_in_range_excludes_clipped_reflections() -> None:
    from ps14.render import demo
    from ps14.scenes import ChapterScene

    probe = Path(__file__).resolve().parents[1] / "ps14" / "data" / "courtyard.exr"
    frames = demo(ChapterScene("sphere", 24, 24), "r200", "numpy", probe=probe)
    full, fits = frames.errors["r200"], frames.errors["r200 (in range)"]
    assert 0 < fits.pixels < full.pixels and fits.p99 < full.p99


@pytest.mark.parametrize("extra, words", [
    (["--size", "big"], ["--size"]),
    (["--probe", "nowhere.exr"], ["nowhere.exr"]),
    (["--amplify", "0"], ["--amplify"]),
])
def test_demo_failures_write_nothing(extra: list[str], words: list[str], tmp_path: Path,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "demo"
    assert main(["demo", "-o", str(out), *extra]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert all(w in err for w in words), err
    assert not out.exists()


def test_shipped_chapter_listing_is_the_programs_copy() -> None:
    # ps14/data carries the listing for installed packages; it must stay byte-identical.
    from ps14.data import PROGRAMS, shipped

    assert shipped("diffuse_cube_mapping.psh").read_bytes() == (PROGRAMS / "diffuse_cube_mapping.psh").read_bytes()
