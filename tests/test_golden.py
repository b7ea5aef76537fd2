"""Golden images: the demo frame (the chapter's listing on the 64 x 64 sphere) in every number model,
compared bit for bit with the PNGs checked in under tests/golden/, plus the r200 frame's error
against the float64 ground truth.

Regenerate the images with::

    .venv/bin/python -m tests.test_golden --regenerate

(or ``PS14_REGENERATE_GOLDEN=1 .venv/bin/pytest tests/test_golden.py``), then look at the new
images and say in the commit why they changed. A change is legitimate only when it follows a
deliberate change of a number model's documented rule, of the scene (ChapterScene defaults, maps,
camera, lights, cube-map building) or of the listing; never regenerate to make a failing test
pass: a golden mismatch that nobody meant is a bug in the emulator.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np
import pytest

from ps14.models import MODELS
from ps14.render import Frame, chapter_listing, error_vs_truth, render
from ps14.scenes import ChapterScene, ground_truth, scene_inputs
from ps14.textures.io import read_image, write_image

GOLDEN = Path(__file__).resolve().parent / "golden"
SIZE = 64
PROFILES = tuple(MODELS)  # r200, swiftshader, float32, ideal
HOW = ("regenerate with `.venv/bin/python -m tests.test_golden --regenerate` only after a deliberate change "
       "of a model's documented rule, the scene or the listing (see this module's docstring)")
#: Error of the 64 x 64 r200 frame against the float64 truth, in 8-bit steps per pixel (the worst
#: of r, g, b) over the object pixels. Measured: mean 0.521, 99th percentile 1.50, max 2.31 (the
#: ideal model gives mean 0.515, max 2.31: almost all of it is the 8-bit, 32-texel cube maps and
#: their bilinear interpolation, not the arithmetic); bounds with a small margin.
ERROR_MEAN_BOUND = 0.6
ERROR_MAX_BOUND = 3.0


def scene() -> ChapterScene:
    return ChapterScene("sphere", SIZE, SIZE)


def frame(profile: str) -> Frame:
    s = scene()
    return render(chapter_listing()[0], s, profile, inputs=scene_inputs(s))


def golden_path(profile: str) -> Path:
    return GOLDEN / f"sphere_{SIZE}x{SIZE}_{profile}.png"


def regenerate() -> list[Path]:
    GOLDEN.mkdir(exist_ok=True)
    paths = []
    for profile in PROFILES:
        write_image(golden_path(profile), frame(profile).rgba8)
        paths.append(golden_path(profile))
    return paths


@pytest.mark.parametrize("profile", PROFILES)
def test_frame_matches_golden(profile: str) -> None:
    got = frame(profile).rgba8
    if os.environ.get("PS14_REGENERATE_GOLDEN"):
        write_image(golden_path(profile), got)
    path = golden_path(profile)
    assert path.exists(), f"{path} is missing; {HOW}"
    want = read_image(path).pixels
    if not np.array_equal(got, want):
        diff = np.abs(got.astype(int) - want.astype(int)).max(axis=-1)
        ys, xs = np.nonzero(diff)
        pytest.fail(f"{profile}: {len(ys)} pixels differ from {path.name} (largest {diff.max()} steps, first at "
                    f"x={xs[0]}, y={ys[0]}); if the change is intended, {HOW}")


def test_r200_error_against_truth() -> None:
    stats = error_vs_truth(frame("r200"), ground_truth(scene()))
    assert stats.pixels > 0.5 * SIZE * SIZE
    assert stats.mean <= ERROR_MEAN_BOUND and stats.max <= ERROR_MAX_BOUND, str(stats)


if __name__ == "__main__":  # pragma: no cover
    if "--regenerate" not in sys.argv[1:]:
        print(__doc__)
        sys.exit(2)
    for p in regenerate():
        print(f"wrote {p}")
