"""ps14.outputs.OutputSet: all or nothing, verified, on real full and read-only file systems."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import OpenImageIO as oiio
import pytest

from ps14.diagnostics import InputError
from ps14.outputs import OutputSet
from ps14.textures.io import write_image
from tests.fsfixtures import leftovers


def _png(tmp: Path, w: int, h: int, c: int = 4, seed: int = 0) -> None:
    """Write noise (incompressible) as PNG to ``tmp`` with OpenImageIO, as a streaming writer would."""
    data = np.random.default_rng(seed).integers(0, 256, (h, w, c), dtype=np.uint8)
    out = oiio.ImageOutput.create(str(tmp))
    assert out is not None
    out.open(str(tmp), oiio.ImageSpec(w, h, c, "uint8"))
    out.write_image(data)
    out.close()


def test_commit_renames_everything_with_umask_mode(tmp_path: Path) -> None:
    old = os.umask(0o022)
    try:
        with OutputSet() as outs:
            outs.write_bytes(tmp_path / "a.bin", b"abc")
            outs.write_text(tmp_path / "b.txt", "x\n")
            _png(outs.reserve(tmp_path / "c.png", image=(3, 2, 4)), 3, 2)
            assert not (tmp_path / "a.bin").exists()  # nothing is in place before the block ends
    finally:
        os.umask(old)
    assert (tmp_path / "a.bin").read_bytes() == b"abc"
    assert (tmp_path / "b.txt").read_text() == "x\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.bin", "b.txt", "c.png"]
    for name in ("a.bin", "b.txt", "c.png"):
        assert (tmp_path / name).stat().st_mode & 0o777 == 0o644


def test_error_in_block_removes_everything_and_created_folders(tmp_path: Path) -> None:
    (tmp_path / "old.txt").write_text("old")
    with pytest.raises(KeyboardInterrupt), OutputSet() as outs:
        outs.write_text(tmp_path / "old.txt", "new")
        outs.write_text(tmp_path / "new" / "deep" / "x.txt", "x")
        raise KeyboardInterrupt
    assert sorted(p.name for p in tmp_path.iterdir()) == ["old.txt"]
    assert (tmp_path / "old.txt").read_text() == "old"


def test_failed_check_renames_nothing(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"b\.png: cannot write \(the file is empty"), OutputSet() as outs:
        outs.write_text(tmp_path / "a.txt", "a")
        outs.reserve(tmp_path / "b.png", image=(2, 2, 4))  # never filled
    assert list(tmp_path.iterdir()) == []


def test_image_read_back_checks_shape_and_completeness(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="reads back as 3x2 with 4 channels, not 4x2"), OutputSet() as outs:
        _png(outs.reserve(tmp_path / "a.png", image=(4, 2, 4)), 3, 2)
    with pytest.raises(InputError, match="truncated"), OutputSet() as outs:
        tmp = outs.reserve(tmp_path / "b.png", image=(64, 64, 4))
        _png(tmp, 64, 64)
        data = tmp.read_bytes()
        tmp.write_bytes(data[: len(data) // 2])
    with pytest.raises(InputError, match="truncated"), OutputSet() as outs:
        tmp = outs.reserve(tmp_path / "c.exr", image=(64, 64, 4))
        out = oiio.ImageOutput.create(str(tmp))
        out.open(str(tmp), oiio.ImageSpec(64, 64, 4, "float"))
        out.write_image(np.random.default_rng(1).random((64, 64, 4), dtype=np.float32))
        out.close()
        data = tmp.read_bytes()
        tmp.write_bytes(data[: len(data) - 200])
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("bad", ["folder", "twice", "file_as_folder", "empty"])
def test_bad_targets(tmp_path: Path, bad: str) -> None:
    (tmp_path / "d").mkdir()
    (tmp_path / "f").write_text("")
    target = {"folder": tmp_path / "d", "twice": tmp_path / "a.txt", "file_as_folder": tmp_path / "f" / "x.txt",
              "empty": ""}[bad]
    needle = {"folder": "is a folder", "twice": "given twice", "file_as_folder": "is a file, not a folder",
              "empty": "empty"}[bad]
    with pytest.raises(InputError, match=needle), OutputSet() as outs:
        outs.write_text(tmp_path / "a.txt", "a")
        outs.write_text(target, "b")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d", "f"]


def test_join_adds_to_the_active_set(tmp_path: Path) -> None:
    with pytest.raises(InputError), OutputSet():
        write_image(tmp_path / "a.png", np.zeros((2, 2, 4), np.uint8))
        assert not (tmp_path / "a.png").exists()
        write_image(tmp_path / "b.xyz", np.zeros((2, 2, 4), np.uint8))
    assert list(tmp_path.iterdir()) == []
    write_image(tmp_path / "alone.png", np.zeros((2, 2, 4), np.uint8))  # no active set: its own
    assert (tmp_path / "alone.png").exists()


def test_vanished_folder(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="x.txt: cannot write"), OutputSet() as outs:
        outs.write_text(tmp_path / "gone" / "x.txt", "x")
        for p in (tmp_path / "gone").iterdir():
            p.unlink()
        (tmp_path / "gone").rmdir()
    assert list(tmp_path.iterdir()) == []


def test_proc_is_refused(tmp_path: Path) -> None:
    with pytest.raises(InputError, match=r"/proc/.*x\.txt: cannot"), OutputSet() as outs:
        outs.write_text("/proc/ps14-no-such/x.txt", "x")
    with pytest.raises(InputError, match=r"cannot"), OutputSet() as outs:
        outs.write_text("/proc/x.txt", "x")


def test_full_disk_bytes(full_dir: Path) -> None:
    with pytest.raises(InputError, match=r"x\.bin: cannot write \(No space left on device\)"), OutputSet() as outs:
        outs.write_bytes(full_dir / "x.bin", b"\1" * 10000)
    assert leftovers(full_dir) == []


def test_full_disk_png_is_caught(small_dir: Path) -> None:
    # 200 x 200 RGBA noise is ~160 KB of PNG: OpenImageIO runs out of room part-way and says nothing.
    with pytest.raises(InputError, match=r"big\.png: cannot write"), OutputSet() as outs:
        outs.write_text(small_dir / "a.txt", "fits")
        _png(outs.reserve(small_dir / "big.png", image=(200, 200, 4)), 200, 200)
    assert leftovers(small_dir) == []
    with pytest.raises(InputError, match=r"big\.png: cannot write"):
        write_image(small_dir / "big.png", np.random.default_rng(0).integers(0, 256, (200, 200, 4), dtype=np.uint8))
    assert leftovers(small_dir) == []


def test_read_only(readonly_dir: Path) -> None:
    for target in (readonly_dir / "x.txt", readonly_dir / "sub" / "x.txt", readonly_dir / "new" / "x.txt"):
        with pytest.raises(InputError, match=r"x\.txt: cannot .*Read-only file system"), OutputSet() as outs:
            outs.write_text(target, "x")
    assert leftovers(readonly_dir) == []


def test_six_face_files_are_all_or_none(tmp_path: Path) -> None:
    from ps14.textures.layouts import write_cube

    (tmp_path / "s_negz.png").mkdir()  # the last face's name is taken by a folder
    with pytest.raises(InputError, match="s_negz.png: is a folder"):
        write_cube(tmp_path / "s_{face}.png", np.zeros((6, 2, 2, 3), np.uint8), "faces")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s_negz.png"]
