"""Instruction semantics, one class per opcode, with the listing inline.

Every test presets the temporaries with sentinel values (``run_pixel(..., r1=SENTINEL)``) so a
stray write to a masked-off channel or another register shows. Expected r200 values are computed
here from numeric-model.md section 12.1 with plain integers, independently of the model code:
a value ``k/255`` from an 8-bit colour is ``q = round(k*4096/255)``; a product rounds once,
``(a*b + 2048) >> 12``.
"""

from __future__ import annotations

import numpy as np
import pytest

import ps14
from ps14.diagnostics import ShaderError

#: Sentinels: exact s3.12 values that no instruction below produces.
SENT = {f"r{i}": (0.5 + i / 64, -0.75 + i / 64, 1.25 + i / 64, -1.5 + i / 64) for i in range(6)}
SENT_Q = {k: tuple(int(round(x * 4096)) for x in v) for k, v in SENT.items()}


def q8(k: int) -> int:
    """numeric-model.md 12.1 expand8: round(k * 4096 / 255) as (8192 k + 255) div 510."""
    return (8192 * k + 255) // 510


def rshr(x: int, k: int) -> int:
    """Round half toward +inf: (x + 2**(k-1)) >> k."""
    return (x + (1 << (k - 1))) >> k


def c8(x: float) -> int:
    """A constant in r200's signed8 rule: sign(c) * expand8(round(|c| * 255))."""
    q = q8(int(np.floor(abs(x) * 255 + 0.5)))
    return -q if x < 0 else q


def run(src: str, profile: str = "r200", **regs: object) -> ps14.PixelResult:
    for k, v in SENT.items():
        regs.setdefault(k, v)
    a = ps14.run_pixel(src, profile=profile, engine="reference", **regs)  # type: ignore[arg-type]
    b = ps14.run_pixel(src, profile=profile, engine="numpy", **regs)  # type: ignore[arg-type]
    assert a == b, "the two engines disagree"
    return a


def assert_untouched(res: ps14.PixelResult, written: dict[str, str]) -> None:
    """Every component not in ``written`` (register -> mask letters) still holds its sentinel."""
    for reg, sentinel in SENT_Q.items():
        mask = written.get(reg, "")
        for i, c in enumerate("xyzw"):
            if c not in mask:
                assert res.raw[reg][i] == sentinel[i], f"{reg}.{c} changed"


V0 = (64 / 255, 128 / 255, 192 / 255, 255 / 255)
V0K = (64, 128, 192, 255)
V1 = (200 / 255, 10 / 255, 0.0, 100 / 255)
V1K = (200, 10, 0, 100)


class TestMov:
    def test_masked_write(self) -> None:
        res = run("ps.1.4\nmov r0.rg, v0\nmov r0.ba, v1", v0=V0, v1=V1)
        assert res.raw["r0"] == (q8(64), q8(128), q8(0), q8(100))
        assert_untouched(res, {"r0": "xyzw"})

    def test_single_channel_write_keeps_others(self) -> None:
        res = run("ps.1.4\nmov r2.b, v0\nmov r0, v0", v0=V0)
        assert res.raw["r2"][2] == q8(192)
        assert_untouched(res, {"r2": "z", "r0": "xyzw"})

    def test_replicate_selector(self) -> None:
        res = run("ps.1.4\nmov r0, v0.g", v0=V0)
        assert res.raw["r0"] == (q8(128),) * 4

    def test_identity_for_all_256_texels_through_output(self) -> None:
        ks = np.arange(256)
        v = np.stack([ks, ks[::-1], ks, ks], -1) / 255.0
        out = ps14.run("ps.1.4\nmov r0, v0", {"v0": v}).rgba8
        assert np.array_equal(out[:, 0], ks) and np.array_equal(out[:, 1], ks[::-1])


class TestAdd:
    def test_exact_sum(self) -> None:
        res = run("ps.1.4\nadd r0, v0, v1", v0=V0, v1=V1)
        assert res.raw["r0"][:3] == tuple(q8(a) + q8(b) for a, b in zip(V0K[:3], V1K[:3], strict=True))
        assert_untouched(res, {"r0": "xyzw"})

    def test_saturates_at_storage_range(self) -> None:
        # numeric-model 12.1 property: add 7 + 7 saturates to 32767 (7.99976).
        res = run("ps.1.4\nadd_x4 r1, v0, v0\nadd_x2 r2, r1, r1\nadd r0, r2, r2", v0=(1, 1, 1, 1))
        assert res.raw["r2"] == (32767,) * 4
        assert res.raw["r0"] == (32767,) * 4


class TestSub:
    def test_negative_result(self) -> None:
        res = run("ps.1.4\nsub r3, v1, v0\nmov r0, v0", v0=V0, v1=V1)
        assert res.raw["r3"] == tuple(q8(b) - q8(a) for a, b in zip(V0K, V1K, strict=True))
        assert_untouched(res, {"r3": "xyzw", "r0": "xyzw"})


class TestMul:
    def test_one_times_one_is_one(self) -> None:
        # numeric-model 12.1 property: 1.0 x 1.0 = 1.0 exactly.
        res = run("ps.1.4\nmul r0, v0, v0", v0=(1, 1, 1, 1))
        assert res.raw["r0"] == (4096,) * 4 and res.rgba8 == (255,) * 4

    def test_single_rounding(self) -> None:
        res = run("ps.1.4\nmul r0, v0, v1", v0=V0, v1=V1)
        assert res.raw["r0"] == tuple(rshr(q8(a) * q8(b), 12) for a, b in zip(V0K, V1K, strict=True))


class TestMad:
    def test_rounds_once_after_the_add(self) -> None:
        res = run("ps.1.4\nmad r0, v0, v1, v1", v0=V0, v1=V1)
        want = tuple(rshr(q8(a) * q8(b) + (q8(b) << 12), 12) for a, b in zip(V0K, V1K, strict=True))
        assert res.raw["r0"] == want


class TestLrp:
    def test_blend(self) -> None:
        res = run("ps.1.4\nlrp r0, v0, v1, c0", v0=V0, v1=V1, c0=(0.5, -0.5, 1, 0))
        cq = [c8(x) for x in (0.5, -0.5, 1, 0)]
        want = tuple(rshr(q8(a) * q8(b) + (4096 - q8(a)) * c, 12) for a, b, c in zip(V0K, V1K, cq, strict=True))
        assert res.raw["r0"] == want


class TestDp3:
    def test_replicated_to_masked_channels(self) -> None:
        res = run("ps.1.4\ndp3 r4.rgb, v0, v1\nmov r0, v0", v0=V0, v1=V1)
        dot = sum(q8(a) * q8(b) for a, b in zip(V0K[:3], V1K[:3], strict=True))
        assert res.raw["r4"][:3] == (rshr(dot, 12),) * 3
        assert_untouched(res, {"r4": "xyz", "r0": "xyzw"})

    def test_alpha_not_read(self) -> None:
        a = run("ps.1.4\ndp3 r0, v0, v1", v0=V0, v1=V1)
        b = run("ps.1.4\ndp3 r0, v0, v1", v0=V0[:3] + (0.0,), v1=V1)
        assert a.raw["r0"] == b.raw["r0"]


class TestDp4:
    def test_four_components(self) -> None:
        res = run("ps.1.4\ndp4 r0, v0, v1", v0=V0, v1=V1)
        dot = sum(q8(a) * q8(b) for a, b in zip(V0K, V1K, strict=True))
        assert res.raw["r0"] == (rshr(dot, 12),) * 4


class TestCnd:
    def test_strictly_greater_than_half_per_component(self) -> None:
        # MS example: c0.y = 0.5 selects src2 (spec 4, cnd row).
        res = run("ps.1.4\ncnd r0, c0, v0, v1", "ideal", c0=(0.6, 0.5, 0.4, 1.0), v0=V0, v1=V1)
        assert res.registers["r0"] == (V0[0], V1[1], V1[2], V0[3])

    def test_exact_half_in_fixed_point(self) -> None:
        src = "ps.1.4\ntexcrd r1.rgb, t0\nphase\ncnd r0.rgb, r1, v0, v1\n+mov r0.a, v0"
        res = run(src, t0=(0.5, 0.5 + 2 ** -12, 0.5 - 2 ** -12, 1), v0=V0, v1=V1)
        assert res.raw["r0"][:3] == (q8(V1K[0]), q8(V0K[1]), q8(V1K[2]))

    def test_r200_constant_half_is_above_half(self) -> None:
        # A precision finding: 0.5 through r200's 8-bit constants is 128/255 > 0.5, so the MS
        # example's c0.y = 0.5 selects src1 in r200 (numeric-model.md 1.2).
        res = run("ps.1.4\ncnd r0, c0, v0, v1", c0=(0.6, 0.5, 0.4, 1.0), v0=V0, v1=V1)
        assert res.raw["r0"][1] == q8(V0K[1])


class TestCmp:
    def test_greater_or_equal_zero(self) -> None:
        res = run("ps.1.4\ncmp r0, c0, v0, v1", c0=(0.0, -0.01, 1.0, -1.0), v0=V0, v1=V1)
        assert res.raw["r0"] == (q8(V0K[0]), q8(V1K[1]), q8(V0K[2]), q8(V1K[3]))


class TestNop:
    def test_changes_nothing(self) -> None:
        res = run("ps.1.4\nnop\nmov r0, v0", v0=V0)
        assert_untouched(res, {"r0": "xyzw"})


class TestBem:
    SRC = """ps.1.4
def c0, 0.25, -0.5, 0, 0
texcrd r1.rgb, t1
bem r2.rg, c0, r1
phase
mov r0.rg, r2
+mov r0.a, c0
mov r0.b, c0
"""

    def test_matrix_of_destination_stage(self) -> None:
        # M00 M01 M10 M11 of stage 2 (the destination register number).
        res = ps14.run_pixel(self.SRC, profile="ideal", t1=(0.5, -0.25, 0, 1), bump={2: (0.5, 0.25, -1.0, 2.0)})
        r = 0.25 + 0.5 * 0.5 + (-1.0) * (-0.25)
        g = -0.5 + 0.25 * 0.5 + 2.0 * (-0.25)
        assert res.registers["r2"][:2] == pytest.approx((r, g), abs=1e-12)

    def test_r200_quantises_matrix_like_constants(self) -> None:
        res = ps14.run_pixel(self.SRC, t1=(0.5, -0.25, 0, 1), bump={2: (0.3, 0, 0, 0)})
        m00 = c8(0.3)
        want_r = rshr((c8(0.25) << 12) + m00 * 2048, 12)
        assert res.raw["r2"][0] == want_r

    def test_missing_matrix_is_zero(self) -> None:
        res = ps14.run_pixel(self.SRC, profile="ideal", t1=(0.5, -0.25, 0, 1))
        assert res.registers["r2"][:2] == pytest.approx((0.25, -0.5))


class TestTexcrd:
    def test_copies_without_01_clamp_and_saturates_at_8(self) -> None:
        res = run("ps.1.4\ntexcrd r0.rgb, t0\nmov r0.a, c0", t0=(1.5, -2.25, 9.0, 1), c0=(1, 1, 1, 1))
        assert res.raw["r0"][:3] == (6144, -9216, 32767)

    def test_dw_divides(self) -> None:
        res = run("ps.1.4\ntexcrd r0.rg, t0_dw.xyw\nmov r0.ba, c0", t0=(1.0, 0.5, 7.0, 2.0), c0=(1, 1, 1, 1))
        assert res.raw["r0"][:2] == (2048, 1024)

    def test_dw_zero_divisor_gives_one(self) -> None:
        res = run("ps.1.4\ntexcrd r0.rg, t0_dw.xyw\nmov r0.ba, c0", t0=(1.0, 0.5, 7.0, 0.0), c0=(1, 1, 1, 1))
        assert res.raw["r0"][:2] == (4096, 4096)

    def test_float32_chops_at_8_and_ideal_does_not(self) -> None:
        src = "ps.1.4\ntexcrd r0.rgb, t0\nmov r0.a, c0"
        assert run(src, "float32", t0=(9.5, 0, 0, 1), c0=(1, 1, 1, 1)).registers["r0"][0] == 8.0
        assert run(src, "ideal", t0=(9.5, 0, 0, 1), c0=(1, 1, 1, 1)).registers["r0"][0] == 9.5


class TestTexkill:
    SRC = "ps.1.4\ntexkill t0\nmov r0, v0"

    def test_any_xyz_negative_kills(self) -> None:
        t0 = np.array([[0, 0, 0, -1], [0.1, -0.001, 0, 1], [0, 0, -0.0, 1], [1, 1, 1, 1]], dtype=float)
        res = ps14.run(self.SRC, {"t0": t0, "v0": V0})
        assert res.killed.tolist() == [False, True, False, False]
        assert res.rgba8[1].tolist() == [0, 0, 0, 0]

    def test_register_source_in_fixed_point(self) -> None:
        src = "ps.1.4\ntexcrd r1.rgb, t0\nphase\ntexkill r1\nmov r0, v0"
        t0 = np.array([[0.5, 0.5, 0.5, 1], [0.5, -0.0001, 0.5, 1], [0.5, -0.0002, 0.5, 1]])
        # -0.0001 rounds to q = 0 in s3.12 (not negative); -0.0002 rounds to -1.
        res = ps14.run(src, {"t0": t0, "v0": V0})
        assert res.killed.tolist() == [False, False, True]


class TestTexdepth:
    SRC = "ps.1.4\ntexcrd r5.rgb, t0\nphase\ntexdepth r5\nmov r0, v0"

    def test_ratio_clamped_and_zero_denominator(self) -> None:
        t0 = np.array([[0.25, 0.5, 0, 1], [1.0, 0.0, 0, 1], [3.0, 1.0, 0, 1], [-1.0, 1.0, 0, 1]])
        res = ps14.run(self.SRC, {"t0": t0, "v0": V0}, profile="ideal")
        assert res.depth is not None
        assert res.depth.tolist() == [0.5, 1.0, 1.0, 0.0]


class TestModifiers:
    @pytest.mark.parametrize("mod, fn", [
        ("{}", lambda q: q), ("-{}", lambda q: -q), ("{}_bias", lambda q: q - 2048),
        ("-{}_bias", lambda q: 2048 - q), ("{}_bx2", lambda q: 2 * (q - 2048)),
        ("-{}_bx2", lambda q: -2 * (q - 2048)), ("1-{}", lambda q: 4096 - q), ("{}_x2", lambda q: 2 * q),
        ("-{}_x2", lambda q: -2 * q),
    ])
    def test_source_modifier(self, mod: str, fn: object) -> None:
        res = run(f"ps.1.4\nmov r0, {mod.format('v0')}", v0=V0)
        assert res.raw["r0"] == tuple(fn(q8(k)) for k in V0K)  # type: ignore[operator]

    def test_bx2_of_half_is_exactly_zero(self) -> None:
        # numeric-model 12.1 property: _bx2 of 0x0800 gives exactly 0.
        res = run("ps.1.4\ntexcrd r1.rgb, t0\nmov r0.rgb, r1_bx2\nmov r0.a, c0", t0=(0.5, 0.5, 0.5, 1), c0=(0, 0, 0, 0))
        assert res.raw["r0"][:3] == (0, 0, 0)

    @pytest.mark.parametrize("suffix, shift", [("_x2", 1), ("_x4", 2), ("_x8", 3), ("_d2", -1), ("_d4", -2),
                                               ("_d8", -3)])
    def test_shift_then_one_rounding(self, suffix: str, shift: int) -> None:
        res = run(f"ps.1.4\nmul{suffix} r0, v0, v1", v0=V0, v1=V1)
        want = tuple(max(-32768, min(32767, rshr(q8(a) * q8(b) << max(shift, 0), 12 - min(shift, 0))))
                     for a, b in zip(V0K, V1K, strict=True))
        assert res.raw["r0"] == want

    def test_sat_after_shift(self) -> None:
        res = run("ps.1.4\nsub_x4_sat r0, v0, v1", v0=V0, v1=V1)
        want = tuple(max(0, min(4096, 4 * (q8(a) - q8(b)))) for a, b in zip(V0K, V1K, strict=True))
        assert res.raw["r0"] == want
        # _sat_x4 spelling is the same instruction
        assert run("ps.1.4\nsub_sat_x4 r0, v0, v1", v0=V0, v1=V1).raw == res.raw


class TestCoissue:
    def test_pair_reads_registers_before_the_pair(self) -> None:
        src = "ps.1.4\nmov r1, v0\nmov r1.rgb, v1\n+mov r1.a, r1.r\nmov r0, r1"
        res = run(src, v0=V0, v1=V1)
        # r1.a gets the old r1.r (from v0), not v1's red written by the first half.
        assert res.raw["r1"] == (q8(V1K[0]), q8(V1K[1]), q8(V1K[2]), q8(V0K[0]))


class TestPhase:
    SRC = "ps.1.4\ntexcrd r1.rgb, t0\nmov r2, c0\nphase\nmov r0.rgb, r2\n+mov r0.a, v0"

    def test_rgb_persists_alpha_is_model_choice(self) -> None:
        res = ps14.run_pixel(self.SRC, t0=(0.5, 0.5, 0.5, 1), c0=(0.5, 0.5, 0.5, 1), v0=V0, engine="numpy")
        assert res.raw["r2"] == (c8(0.5),) * 3 + (0,)
        sw = ps14.run_pixel(self.SRC, profile="swiftshader", t0=(0.5, 0.5, 0.5, 1), c0=(0.5, 0.5, 0.5, 1), v0=V0)
        assert sw.raw["r2"][3] == 4095  # SwiftShader: nothing happens at the phase marker


class TestConstants:
    @pytest.mark.parametrize("profile", ["r200", "swiftshader", "float32", "ideal"])
    def test_clamped_to_unit_range_def_too(self, profile: str) -> None:
        src = "ps.1.4\ndef c1, -0.5, 1.25, 2, 1\nmov r0, c1\nmov r1, c2"
        res = run(src, profile, c2=(3.0, -7.0, 0.5, 0))
        hi = 4095 if profile == "swiftshader" else 1.0
        r0 = res.raw["r0"] if profile in ("r200", "swiftshader") else res.registers["r0"]
        r1 = res.raw["r1"] if profile in ("r200", "swiftshader") else res.registers["r1"]
        assert r0[1] == r0[2] == (4096 if profile == "r200" else hi)
        assert r1[1] == -(4096 if profile == "r200" else hi)

    def test_r200_quantises_to_8_bits(self) -> None:
        res = run("ps.1.4\nmov r0, c0", c0=(0.3, -0.3, 0.5, 1 / 3))
        assert res.raw["r0"] == tuple(c8(x) for x in (0.3, -0.3, 0.5, 1 / 3))
        assert res.raw["r0"][0] != round(0.3 * 4096)  # 8-bit, not 12-bit

    def test_swiftshader_uses_4095(self) -> None:
        res = run("ps.1.4\nmov r0, c0", "swiftshader", c0=(1.0, 0.5, -1.0, 0.25))
        assert res.raw["r0"] == (4095, 2048, -4095, 1024)

    def test_def_overrides_runtime(self) -> None:
        res = run("ps.1.4\ndef c0, 0, 0, 0, 0\nmov r0, c0", "ideal", c0=(1, 1, 1, 1))
        assert res.registers["r0"] == (0, 0, 0, 0)


class TestSwiftShaderKnownResults:
    """numeric-model.md section 4.7: 1.0 x 1.0 written as 254 with exact colour rounding, 255 truncated."""

    def test_one_times_one_exact_rounding(self) -> None:
        res = ps14.run_pixel("ps.1.4\nmul r0, c0, c0", profile="swiftshader", c0=(1, 1, 1, 1))
        assert res.raw["r0"] == (0x0FF0,) * 4 and res.rgba8 == (254,) * 4

    def test_one_times_one_truncating_output(self) -> None:
        from dataclasses import replace

        model = replace(ps14.get_model("swiftshader"), exact_color_rounding=False)  # type: ignore[call-arg]
        res = ps14.run_pixel("ps.1.4\nmul r0, c0, c0", profile=model, c0=(1, 1, 1, 1))
        assert res.rgba8 == (255,) * 4

    def test_texel_passthrough_round_trips(self) -> None:
        # An 8-bit value through the SwiftShader colour path: v*4096 then output.
        ks = np.arange(256)
        out = ps14.run("ps.1.4\nmov r0, v0", {"v0": np.repeat(ks[:, None], 4, 1) / 255}, profile="swiftshader")
        assert np.array_equal(out.rgba8[:, 0], ks)

    def test_mulhigh_keeps_eight_fraction_bits(self) -> None:
        res = ps14.run_pixel("ps.1.4\nmul r0, c0, c1", profile="swiftshader", c0=(0.5, 0.5, 0.5, 0.5),
                             c1=(0.3, 0.3, 0.3, 0.3))
        a, b = 2048, int(np.floor(4095 * np.float32(0.3) + 0.5))
        assert res.raw["r0"][0] == ((a * b) >> 16) * 16 and res.raw["r0"][0] % 16 == 0


class TestRunErrors:
    def test_missing_input(self) -> None:
        with pytest.raises(ShaderError, match="reads t0"):
            ps14.run("ps.1.4\ntexcrd r0.rgb, t0\nmov r0.a, c0", {})

    def test_wrong_shape(self) -> None:
        with pytest.raises(ShaderError, match="length 1 to 4"):
            ps14.run("ps.1.4\nmov r0, v0", {"v0": np.zeros((3, 5))})

    def test_non_broadcasting_shapes(self) -> None:
        with pytest.raises(ShaderError, match="broadcast"):
            ps14.run("ps.1.4\nadd r0, v0, v1", {"v0": np.zeros((3, 4)), "v1": np.zeros((2, 4))})

    def test_invalid_program(self) -> None:
        with pytest.raises(ShaderError):
            ps14.run("ps.1.4\nmov r0, r1", {})

    def test_unbound_texture(self) -> None:
        with pytest.raises(ShaderError, match="stage 0"):
            ps14.run("ps.1.4\ntexld r0, t0", {"t0": (0.5, 0.5)})

    def test_unknown_profile_lists_names(self) -> None:
        with pytest.raises(ps14.PS14Error, match="r200, swiftshader, float32, ideal"):
            ps14.run("ps.1.4\nmov r0, v0", {"v0": (1, 1, 1, 1)}, profile="r300")

    @pytest.mark.parametrize("profile", ["r200", "swiftshader", "float32", "ideal"])
    def test_nan_and_inf_inputs_never_crash(self, profile: str) -> None:
        t0 = np.array([[np.nan, np.inf, -np.inf, 1.0]] * 2)
        src = "ps.1.4\ntexcrd r1.rgb, t0\nphase\nmul r0.rgb, r1, v0\n+mov r0.a, v0"
        res = ps14.run(src, {"t0": t0, "v0": (np.nan, 1, 1, 1)}, profile=profile)
        assert np.isfinite(res.color).all()
        ref = ps14.run(src, {"t0": t0, "v0": (np.nan, 1, 1, 1)}, profile=profile, engine="reference")
        assert res.same_bits(ref)


@pytest.mark.parametrize("engine", ["reference", "numpy", "compiled"])
def test_same_bits_on_one_pixel(engine: str) -> None:
    # One pixel: depth is a 0-d array, which a comparison through a uint8 view refused (ValueError).
    text = "ps.1.4\ntexcrd r5.rgb, t0\ntexdepth r5\nmov r0, v0"
    one = ps14.run(text, {"t0": (0.5, 0.25, 0, 1), "v0": (1, 0.5, 0, 1)}, engine=engine)  # type: ignore[arg-type]
    assert one.depth is not None and one.depth.shape == () and float(one.depth) == 1.0
    other = ps14.run(text, {"t0": (0.125, 0.25, 0, 1), "v0": (1, 0.5, 0, 1)}, engine="reference")
    assert one.same_bits(one) and not one.same_bits(other)
    assert one.same_bits(ps14.run(text, {"t0": (0.5, 0.25, 0, 1), "v0": (1, 0.5, 0, 1)}, engine="reference"))


@pytest.mark.parametrize("engine", ["reference", "numpy", "compiled"])
def test_nan_in_registers_is_the_canonical_nan(engine: str) -> None:
    # t0 = 1e30 is limited to 2**20; squared six times it overflows float64 to inf, and inf - inf
    # is the invalid operation's default NaN (negative on x86). Results report the canonical quiet
    # NaN, whichever engine ran.
    text = ("ps.1.4\ntexcrd r1.rgb, t0\n" + "mul r1.rgb, r1, r1\n" * 6
            + "sub r2.rgb, r1, r1\nmov r0.rgb, r2\n+mov r0.a, r1.b")
    res = ps14.run(text, {"t0": np.full((2, 4), 1e30)}, profile="ideal", engine=engine)  # type: ignore[arg-type]
    r2 = res.raw["r2"][:, :3]
    assert np.isnan(r2).all() and (r2.view(np.uint64) == 0x7FF8000000000000).all()
    assert (res.rgba8[:, :3] == 0).all()
