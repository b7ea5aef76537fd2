"""Every command's outputs on real full and read-only file systems: one line naming the file,
exit 2, nothing left behind; all outputs of a command or none; modes from the umask."""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import pytest

from tests.clitools import assert_bad, error_lines, ps14
from tests.fsfixtures import leftovers

ROOT = Path(__file__).resolve().parents[1]
LRP = str(ROOT / "programs" / "lrp_blend.psh")
DEPTH = str(ROOT / "programs" / "depth_sprite.psh")
KILL = str(ROOT / "programs" / "alpha_test_cutout.psh")
LIGHT = ["--light", "directional:0,-1,1"]


def _noise_exr(path: Path) -> None:
    import numpy as np

    from ps14.textures.io import write_image

    write_image(path, np.random.default_rng(0).random((64, 128, 3), dtype=np.float32))


@pytest.mark.parametrize("second", ["--float", "--depth", "--kill"])
def test_run_writes_all_outputs_or_none(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                        readonly_dir: Path, second: str) -> None:
    program = {"--float": LRP, "--depth": DEPTH, "--kill": KILL}[second]
    ext = ".exr" if second != "--kill" else ".png"
    assert_bad(capsys, ["run", program, "--size", "8x8", "--engine", "numpy", "-o", tmp_path / "good.png",
                        second, readonly_dir / f"x{ext}"], f"x{ext}", "Read-only")
    assert list(tmp_path.iterdir()) == [p for p in tmp_path.iterdir() if p.name == "ro"]
    assert leftovers(readonly_dir) == []


def test_full_disk_is_an_error_for_every_image_writer(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                                      full_dir: Path) -> None:
    """OpenImageIO's PNG writer does not report a full disk: the read-back does (a full tmpfs)."""
    probe = tmp_path / "probe.exr"
    _noise_exr(probe)
    small_dir = full_dir
    cases = [
        ["run", LRP, "--size", "16x16", "--engine", "numpy", "-o", small_dir / "x.png"],
        ["texture", "convert", probe, small_dir / "t.png", "--layout", "hcross", "--size", "64"],
        ["cubemap", "diffuse", *LIGHT, "--size", "16", "-o", small_dir / "c.png"],
        ["cubemap", "reflect", *LIGHT, "--size", "16", "-o", small_dir / "c.dds"],
        ["demo", "--size", "8x8", "--engine", "numpy", "-o", small_dir / "demo"],
        ["trace", LRP, "--size", "4x4", "--html", small_dir / "t.html"],
    ]
    for argv in cases:
        code, out, err = ps14(capsys, *argv)
        assert code == 2, (argv, out, err)
        errors = error_lines(err)
        assert "Traceback" not in err and len(errors) == 1 and errors[0].startswith("ps14: "), err
        assert str(small_dir) in err and "wrote" not in out, (argv, out, err)
        assert leftovers(small_dir) == [], (argv, leftovers(small_dir))


def test_disk_full_part_way_through_a_streamed_frame(capsys: pytest.CaptureFixture[str], small_dir: Path) -> None:
    """A frame streamed band by band that runs out of room part-way (64 KiB tmpfs, a ~110 KiB PNG)."""
    argv = ["run", str(ROOT / "programs" / "diffuse_cube_mapping.psh"), "--size", "512x512", "--engine", "numpy",
            "-o", small_dir / "x.png"]
    assert_bad(capsys, argv, "x.png: cannot write")
    assert leftovers(small_dir) == []


def test_full_disk_bytes_outputs(capsys: pytest.CaptureFixture[str], full_dir: Path) -> None:
    for argv in (["asm", LRP, "-o", full_dir / "x.bin"], ["asm", LRP, "--hex", "-o", full_dir / "x.hex"]):
        assert_bad(capsys, argv, "No space left on device")
        assert leftovers(full_dir) == []


@pytest.mark.parametrize("argv", [
    ["run", LRP, "--size", "4x4", "-o", "{d}"],
    ["trace", LRP, "--size", "4x4", "--html", "{d}"],
    ["asm", LRP, "-o", "{d}"],
    ["cubemap", "diffuse", *LIGHT, "--size", "2", "-o", "{d}/x.png/"],
    ["demo", "--size", "4x4", "--engine", "numpy", "-o", "{f}"],
    ["study", "--quick", "--no-progress", "-o", "{f}"],
    ["run", LRP, "--size", "4x4", "-o", "{f}/x.png"],
    ["run", LRP, "--size", "4x4", "-o", "/proc/ps14-none/x.png"],
    ["trace", LRP, "--size", "4x4", "--html", "/proc/x.html"],
])
def test_bad_targets_are_one_line(capsys: pytest.CaptureFixture[str], tmp_path: Path, argv: list[str]) -> None:
    (tmp_path / "d").mkdir()
    (tmp_path / "f").write_text("a file")
    args = [a.replace("{d}", str(tmp_path / "d")).replace("{f}", str(tmp_path / "f")) for a in argv]
    assert_bad(capsys, args)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d", "f"]
    assert list((tmp_path / "d").iterdir()) == []
    assert not [p for p in Path("/").iterdir() if p.name.startswith(".x.html")]


def test_missing_folders_are_created_by_every_command(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    probe = tmp_path / "probe.exr"
    _noise_exr(probe)
    for argv, made in [
        (["run", LRP, "--size", "4x4", "--engine", "numpy", "-o", tmp_path / "a" / "b" / "x.png"], "a/b/x.png"),
        (["texture", "convert", probe, tmp_path / "c" / "t.png"], "c/t.png"),
        (["cubemap", "diffuse", *LIGHT, "--size", "2", "-o", tmp_path / "e" / "c.png"], "e/c.png"),
        (["asm", LRP, "-o", tmp_path / "g" / "x.bin"], "g/x.bin"),
    ]:
        code, out, err = ps14(capsys, *argv)
        assert code == 0, err
        assert (tmp_path / made).is_file()


def test_modes_follow_the_umask(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    old = os.umask(0o022)
    try:
        assert ps14(capsys, "asm", LRP, "-o", tmp_path / "x.bin")[0] == 0
        assert ps14(capsys, "disasm", tmp_path / "x.bin", "-o", tmp_path / "x.psh")[0] == 0
        assert ps14(capsys, "cubemap", "diffuse", *LIGHT, "--size", "2", "-o", tmp_path / "c.dds")[0] == 0
        assert ps14(capsys, "run", LRP, "--size", "4x4", "--engine", "numpy", "-o", tmp_path / "r.png")[0] == 0
    finally:
        os.umask(old)
    for name in ("x.bin", "x.psh", "c.dds", "r.png"):
        assert (tmp_path / name).stat().st_mode & 0o777 == 0o644, name


def test_no_warnings_reach_stderr(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    """The issue's warning cases, with warnings as errors: each ends cleanly."""
    import numpy as np

    from ps14.textures import dds

    halves = np.arange(8 * 8 * 4, dtype=np.uint16).reshape(8, 8, 4) | np.uint16(0x7C00)  # inf and NaN halves
    dds.write_dds(tmp_path / "nan.dds", dds.DdsData("2d", "A16B16G16R16F", [halves.view(np.float16)]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        code, _, err = ps14(capsys, "cubemap", "diffuse", *LIGHT, "--size", "2", "-o", tmp_path / "o.exr",
                            "--exposure", "1e308")
        assert code == 2 and "float32" in err, err
        code, _, err = ps14(capsys, "run", LRP, "--size", "4x4", "--engine", "numpy", "--const",
                            "c0=1e300,inf,-inf,nan", "--profile", "float32", "-o", tmp_path / "c.png",
                            "--float", tmp_path / "c.exr")
        assert code == 0, err
        code, out, err = ps14(capsys, "texture", "info", tmp_path / "nan.dds")
        assert code == 0 and "NaN or inf" in out, err


def test_damaged_png_is_one_line_on_the_real_stderr(tmp_path: Path) -> None:
    """libpng prints its own error line on descriptor 2; the reader mutes it (a child process, so the
    real descriptor is what is checked)."""
    import subprocess
    import sys

    import numpy as np

    from ps14.textures.io import write_image

    png = tmp_path / "t.png"
    write_image(png, np.random.default_rng(0).integers(0, 256, (32, 32, 4), dtype=np.uint8))
    png.write_bytes(png.read_bytes()[:300])
    done = subprocess.run([sys.executable, "-c", "import sys; from ps14.cli import main; sys.exit(main(sys.argv[1:]))",
                           "texture", "info", str(png)], capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=120)
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [done.stderr.strip()] and done.stderr.startswith("ps14: "), done.stderr
