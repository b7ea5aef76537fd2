"""An example of unit tests for a shader of your own, with ps14.testing (run by the test suite).

Each test states the number the hardware model gives and why; docs/models.md works these
numbers out step by step. Copy this file next to your listings and run ``pytest``.
"""

from __future__ import annotations

import pytest

from ps14.testing import assert_pixel

TINT = """ps.1.4
; Tints the vertex colour by c0 and adds c1.
mad r0, v0, c0, c1
"""


def test_tint_in_r200_rounds_through_the_8_bit_constants() -> None:
    # v0 = 0.5 and c0 = 0.5 become 2056/4096 each (8-bit inputs expand 128 to 2056); the product
    # 2056 * 2056 / 4096 = 1032.02 rounds to 1032 and c1 = 0 adds nothing: 1032/4096 = 0.251953125.
    assert_pixel(TINT, values=(0.251953125,) * 4, v0=(0.5,) * 4, c0=(0.5,) * 4, c1=(0, 0, 0, 0))


def test_tint_with_exact_inputs_is_exactly_a_quarter() -> None:
    assert_pixel(TINT, values=(0.25,) * 4, exact_inputs=True, v0=(0.5,) * 4, c0=(0.5,) * 4, c1=(0, 0, 0, 0))


def test_tint_output_bytes_in_each_model() -> None:
    # The framebuffer byte of 0.251953125 is (255 * 1032 + 2048) >> 12 = 64 in r200; 0.25 * 255 =
    # 63.75 rounds to 64 in the float models too.
    for profile in ("r200", "swiftshader", "float32", "ideal"):
        assert_pixel(TINT, rgba8=(64, 64, 64, 64), profile=profile, v0=(0.5,) * 4, c0=(0.5,) * 4, c1=(0, 0, 0, 0))


def test_a_failing_expectation_shows_the_trace() -> None:
    with pytest.raises(AssertionError) as info:
        assert_pixel(TINT, values=(0.25,) * 4, v0=(0.5,) * 4, c0=(0.5,) * 4, c1=(0, 0, 0, 0))
    message = str(info.value)
    assert "+0.50 " in message  # err of the mad in 8-bit steps, on the mad's own trace line
    assert "mad r0, v0, c0, c1" in message and "[1032 1032 1032 1032]" in message
