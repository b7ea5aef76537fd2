"""ps14.testing, exact inputs of run_pixel, encode/decode and the names of derived models."""

from __future__ import annotations

import dataclasses
import doctest

import pytest

import ps14
import ps14.testing
from ps14.testing import assert_pixel

MUL = "ps.1.4\nmul r0, c0, c1"
HALF = (0.5,) * 4


def test_module_examples_run() -> None:
    assert doctest.testmod(ps14.testing).failed == 0


def test_tolerance_in_steps_and_codes() -> None:
    # r200 gives 1032/4096; 0.25 is 0.5 steps away and 8 codes away.
    assert_pixel(MUL, values=(0.25,), steps=0.5, c0=HALF, c1=HALF)
    assert_pixel(MUL, values=(0.25,), codes=8, c0=HALF, c1=HALF)
    with pytest.raises(AssertionError, match=r"7 code\(s\) of 1/4096"):
        assert_pixel(MUL, values=(0.25,), codes=7, c0=HALF, c1=HALF)
    with pytest.raises(AssertionError, match=r"rgba8 \(64, 64, 64, 64\) != expected \(63, 63, 63, 63\)"):
        assert_pixel(MUL, rgba8=(63, 63, 63, 63), c0=HALF, c1=HALF)
    assert_pixel(MUL, rgba8=(63, 63, 63, 63), steps=1, c0=HALF, c1=HALF)
    with pytest.raises(ValueError):
        assert_pixel(MUL, c0=HALF, c1=HALF)


def test_failure_message_holds_the_trace() -> None:
    with pytest.raises(AssertionError) as info:
        assert_pixel(MUL, values=(0.25,), c0=HALF, c1=HALF)
    text = str(info.value)
    assert "in model r200" in text and "c0 (given)" in text and "[2056 2056 2056 2056]" in text
    assert "mul r0, c0, c1" in text


def test_exact_inputs_bypass_the_8_bit_expansion() -> None:
    r = ps14.run_pixel(MUL, c0=HALF, c1=HALF)
    assert r.raw["r0"][0] == 1032 and r.model == "r200"
    e = ps14.run_pixel(MUL, c0=HALF, c1=HALF, exact_inputs=True)
    assert e.raw["r0"][0] == 1024 and e.model == "r200(constants=exact12, color_bits=None)"
    v = ps14.run_pixel("ps.1.4\nmov r0, v0_bx2", v0=HALF, exact_inputs=True)
    assert v.registers["r0"][0] == 0.0  # 0.5 exactly: _bx2 gives 0 (0.0039 through the 8-bit path)
    s = ps14.run_pixel("ps.1.4\nmov r0, c0", "swiftshader", c0=(1, 1, 1, 1), exact_inputs=True)
    assert s.raw["r0"][0] == 4096  # not SwiftShader's 4095


def test_encode_decode() -> None:
    r200 = ps14.get_model("r200")
    assert r200.encode([2056 / 4096, 9.0, -9.0]).tolist() == [2056, 32767, -32768]
    assert r200.decode(r200.encode([0.1234])).item() == round(0.1234 * 4096) / 4096
    ideal = ps14.get_model("ideal")
    assert ideal.decode(ideal.encode([0.1234])).item() == 0.1234


def test_replaced_models_name_their_differences() -> None:
    r200 = ps14.get_model("r200")
    m = dataclasses.replace(r200, constants="exact12", color_bits=None)
    assert m.name == "r200(constants=exact12, color_bits=None)"
    assert dataclasses.replace(m, constants="signed8", color_bits=8).name == "r200"
    assert dataclasses.replace(r200, name="mine", rounding="trunc").name == "mine"
    assert dataclasses.replace(ps14.get_model("ideal"), range_clamp=8.0).name == "ideal(range_clamp=8.0)"
