"""Data ps14 ships: the chapter's listing and one light probe, so an installed package works
without the source checkout or the project's shared data folder (see README.md here)."""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from ps14.diagnostics import InputError

#: The repository's listings folder, when ps14 runs from a source checkout.
PROGRAMS = Path(__file__).resolve().parents[2] / "programs"


def shipped(name: str) -> Path:
    """A file shipped in ``ps14/data``."""
    return Path(str(resources.files("ps14").joinpath("data", name)))


def chapter_listing() -> tuple[str, str]:
    """``(text, filename)`` of Brennan's listing: ``programs/diffuse_cube_mapping.psh`` in a
    checkout, else the byte-identical copy shipped here (a test keeps the two equal)."""
    for path in (PROGRAMS / "diffuse_cube_mapping.psh", shipped("diffuse_cube_mapping.psh")):
        if path.exists():
            return path.read_text(encoding="utf-8"), str(path)
    raise FileNotFoundError("diffuse_cube_mapping.psh is missing from both programs/ and ps14/data/")


def probe_path(name: str = "courtyard") -> Path:
    """A light probe shipped with ps14, by name (``courtyard``, CC0; ``ps14/data/README.md``);
    any other probe is a file path the caller gives."""
    own = shipped(f"{name}.exr")
    if not own.exists():
        raise InputError(f"no light probe named {name!r} ships with ps14 (courtyard does); give the path of "
                         f"a probe file instead")
    return own
