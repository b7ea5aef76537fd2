"""Stability boundaries stay where they were measured (ps14.study.sweeps.BOUNDARIES).

Each sweep runs at its defaults (64x64 frame, 32x32 maps: a second or two each) and every boundary it
measures must match the recorded value within the table's tolerance: a change in a number model, a
sampler or a map builder that moves a boundary fails here and names the boundary.
"""

from __future__ import annotations

import math

import pytest

from ps14.study import sweeps


@pytest.fixture(scope="module")
def results() -> dict[str, sweeps.SweepResult]:
    return {name: fn() for name, fn in sweeps.SWEEPS.items()}


@pytest.mark.parametrize("name", list(sweeps.SWEEPS))
def test_boundaries_match_the_table(results: dict[str, sweeps.SweepResult], name: str) -> None:
    res = results[name]
    recorded = {k: v for (s, k), v in sweeps.BOUNDARIES.items() if s == name}
    assert set(res.boundaries) == set(recorded), "boundary keys changed: update BOUNDARIES"
    moved = {k: (v, recorded[k].value) for k, v in res.boundaries.items() if not sweeps.within(v, recorded[k])}
    assert not moved, f"{name}: boundaries moved (measured, recorded): {moved}"


def test_every_sweep_is_recorded() -> None:
    assert {s for s, _ in sweeps.BOUNDARIES} == set(sweeps.SWEEPS)
    assert set(sweeps.MEANINGS) == set(sweeps.SWEEPS)


def test_known_anchors(results: dict[str, sweeps.SweepResult]) -> None:
    """Boundaries that follow from first principles, independently of the table."""
    eye = results["eye_scale"].boundaries
    # dp3_x2 doubles N.E, so |E| > 4 saturates 2(N.E) at 8 in every clamped model; ideal never clamps.
    for m in ("r200", "swiftshader", "float32"):
        assert 3.5 < eye[f"{m}:high"] < 4.5  # type: ignore[operator]
    assert eye["ideal:high"] is None and eye["ideal:low"] is None
    # spec/cubemaps.md section 0: a delta light's SH9 minimum is -0.040 of its peak, so negative at P/a ~ 25.
    assert 22 < results["sh_ringing"].boundaries["sh9"] < 30  # type: ignore[operator]
    assert results["sh_ringing"].extra["sh9:err_at_max_ratio"] == pytest.approx(0.094, abs=0.01)
    assert results["sh_ringing"].extra["sh25:err_at_max_ratio"] == pytest.approx(0.059, abs=0.01)
    # (128, 128, 128) decodes to (1, 1, 1)/255: the lookup sees a normal 54.7 degrees off.
    assert results["flat_texel"].extra["tilt_degrees_at_128"] == pytest.approx(math.degrees(math.acos(3 ** -0.5)))


def test_crossing_interpolates() -> None:
    assert sweeps.crossing([1.0, 2.0, 4.0], [0.0, 1.0, 3.0], 2.0) == pytest.approx(2.0 * 2 ** 0.5)
    assert sweeps.crossing([1.0, 2.0], [0.0, 1.0], 2.0) is None
    assert sweeps.crossing([0.0, 10.0], [5.0, 6.0], 1.0, log_x=False) == 0.0
