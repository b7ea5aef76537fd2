"""Real full and read-only file systems for the output tests: small tmpfs mounts (root only).

``full_dir`` is a 64 KiB tmpfs already filled to the last byte, so any write fails with ENOSPC;
``small_dir`` is a 64 KiB tmpfs left empty (files up to about 64 KiB fit, larger ones fail
part-way); ``readonly_dir`` is a tmpfs remounted read-only. Each is unmounted in the teardown.
Without root (or without ``mount``) the tests that use them are skipped with the reason.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest


def _mount_tmpfs(where: Path, size: str) -> None:
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root; this test runs on a real full/read-only file system")
    if shutil.which("mount") is None:
        pytest.skip("no mount command")
    where.mkdir(parents=True, exist_ok=True)
    done = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size},mode=0777", "tmpfs", str(where)],
                          capture_output=True, text=True)
    if done.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here: {done.stderr.strip()}")


def _umount(where: Path) -> None:
    subprocess.run(["umount", "-l", str(where)], capture_output=True)


@pytest.fixture
def small_dir(tmp_path: Path) -> Iterator[Path]:
    """An empty 64 KiB tmpfs."""
    where = tmp_path / "small"
    _mount_tmpfs(where, "64k")
    try:
        yield where
    finally:
        _umount(where)


@pytest.fixture
def full_dir(tmp_path: Path) -> Iterator[Path]:
    """A 64 KiB tmpfs with no byte left."""
    where = tmp_path / "full"
    _mount_tmpfs(where, "64k")
    try:
        fd = os.open(where / "filler", os.O_WRONLY | os.O_CREAT, 0o644)
        try:
            for block in (4096, 1):
                while True:
                    try:
                        os.write(fd, b"\0" * block)
                    except OSError:
                        break
        finally:
            os.close(fd)
        yield where
    finally:
        _umount(where)


@pytest.fixture
def readonly_dir(tmp_path: Path) -> Iterator[Path]:
    """A tmpfs remounted read-only (holding one folder, ``sub``)."""
    where = tmp_path / "ro"
    _mount_tmpfs(where, "64k")
    try:
        (where / "sub").mkdir()
        done = subprocess.run(["mount", "-o", "remount,ro", str(where)], capture_output=True, text=True)
        if done.returncode != 0:
            pytest.skip(f"cannot remount read-only: {done.stderr.strip()}")
        yield where
    finally:
        _umount(where)


def leftovers(folder: Path, keep: tuple[str, ...] = ("filler", "sub")) -> list[str]:
    """Every name in ``folder`` (recursively) that a test did not put there itself."""
    if not folder.exists():
        return []
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.name not in keep)
