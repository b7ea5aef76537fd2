"""The compiled engine gives the numpy engine's (and so the reference engine's) bits in every model.

Each hypothesis example compiles a new program (about a second of numba time), so these tests draw
fewer examples than the numpy-vs-reference ones and pick one model per example; kernels land in
numba's disk cache, so a re-run replays hypothesis' database almost for free.
PS14_HYPOTHESIS=thorough explores more.
"""

from __future__ import annotations

import logging
import os
import threading
import time
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import ps14
from ps14 import machine
from ps14.engines import cost
from ps14.models import MODELS
from tests.strategies import ProgramParts, random_textures, valid_program_parts
from tests.test_engines import _used, random_bump, random_constants, random_inputs

compiled = pytest.importorskip("ps14.engines.compiled")
if not compiled.available():  # pragma: no cover
    pytest.skip("numba is not installed", allow_module_level=True)

PROFILES = tuple(MODELS)
THOROUGH = os.environ.get("PS14_HYPOTHESIS") == "thorough"
#: Each example of an engine-level test compiles a fused kernel (2-7 s with an empty kernel cache,
#: as in CI: these draws were a third of a cold run's 10 minutes at 10 and 6); the scalar-port tests
#: compile nothing new per example and draw many. PS14_HYPOTHESIS=thorough draws far more.
FEW = settings(max_examples=200 if THOROUGH else 6, deadline=None)
FUSED = settings(max_examples=100 if THOROUGH else 4, deadline=None)
PORTS = settings(max_examples=1000 if THOROUGH else 150, deadline=None)


def _run_all(parts: ProgramParts, seed: int, profile: str, shape: tuple[int, ...], wide: bool, linear: bool,
             hostile: bool = False, **extra: object) -> tuple[ps14.Result, ps14.Result]:
    inputs = _used(parts, random_inputs(seed, shape, wide, hostile))
    kw = dict(constants=random_constants(seed, hostile), bump=random_bump(parts, seed, hostile), profile=profile,
              textures=random_textures(parts, seed, linear, hostile), **extra)
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # hostile inputs give values, not warnings
        fast = ps14.run(parts.text, inputs, engine="compiled", **kw)  # type: ignore[arg-type]
        ref = ps14.run(parts.text, inputs, engine="numpy", **kw)  # type: ignore[arg-type]
    assert fast.engine == "compiled"
    return fast, ref


@FEW
@given(valid_program_parts(textures=False), st.integers(0, 2 ** 32 - 1), st.sampled_from(PROFILES), st.booleans())
def test_arithmetic_programs_agree(parts: ProgramParts, seed: int, profile: str, wide: bool) -> None:
    fast, ref = _run_all(parts, seed, profile, (7,), wide, False)
    assert fast.same_bits(ref), parts.text


@FEW
@given(valid_program_parts(), st.integers(0, 2 ** 32 - 1), st.sampled_from(PROFILES), st.booleans(),
       st.booleans())
def test_programs_with_textures_agree(parts: ProgramParts, seed: int, profile: str, wide: bool,
                                      linear: bool) -> None:
    # An even-sided image: texld of 2x2 quads, as on hardware.
    fast, ref = _run_all(parts, seed, profile, (4, 6), wide, linear)
    assert fast.same_bits(ref), parts.text


@FEW
@given(valid_program_parts(), st.integers(0, 2 ** 32 - 1), st.sampled_from(PROFILES), st.booleans())
def test_programs_agree_on_hostile_inputs(parts: ProgramParts, seed: int, profile: str, linear: bool) -> None:
    # NaN, infinities, overflow, denormals and range edges in every input, constant and float texel.
    fast, ref = _run_all(parts, seed, profile, (4, 6), True, linear, hostile=True)
    assert fast.same_bits(ref), parts.text


@pytest.mark.parametrize("profile", PROFILES)
@pytest.mark.parametrize("w", [np.inf, -np.inf, np.nan, 1e-30, 0.0])
def test_projective_divide_of_non_finite_and_tiny_w(profile: str, w: float) -> None:
    # t# is made finite at input (NaN -> 0, inf -> 2**20), then divided, then limited again:
    # 0.5 / 2**20 for w = inf, the divide-by-zero rule's 1.0 for NaN and 0, 2**20 for 1e-30.
    text = "ps.1.4\ntexcrd r0.rg, t0_da.rga\ntexld r1, t1_dw.xyw\nmov r0.ba, r1"
    inputs = {"t0": [[0.5, 0.25, 0, w]], "t1": [[0.3, 0.6, 0, w]]}
    tex = {1: ps14.texture_2d(np.arange(3 * 5 * 4, dtype=np.uint8).reshape(3, 5, 4), filter="linear")}
    res = {e: ps14.run(text, inputs, textures=tex, profile=profile, engine=e)  # type: ignore[arg-type]
           for e in ("reference", "numpy", "compiled")}
    assert res["compiled"].same_bits(res["reference"]) and res["numpy"].same_bits(res["reference"])
    lim = 2.0 ** 20
    wf = 0.0 if w != w else min(max(float(np.float32(w)), -lim), lim)
    q = 1.0 if wf == 0 else min(max(0.5 / wf, -lim), lim)
    want = {"float32": float(np.float32(min(max(q, -8.0), 8.0))), "ideal": q,
            "r200": min(max(round(q * 4096), -32768), 32767) / 4096}
    if profile in want:
        assert res["reference"].registers["r0"][0, 0] == want[profile]

    text = ("ps.1.4\ndef c1, 0.5, -0.25, 1, 0.75\ntexld r1, t0\ntexcrd r2.rgb, t1\nmad_x2 r3.rgb, r1_bx2, r2, c1\n"
            "dp3_sat r4, r3, r1\nphase\ntexld r5, r3\ncmp r0.rgb, r3, r5, r4\n+lrp r0.a, r4.b, c1, v0")
    rng = np.random.default_rng(3)
    inputs = {"t0": rng.uniform(-1, 2, (4, 4, 4)), "t1": rng.uniform(-3, 3, (4, 4, 4)),
              "v0": rng.uniform(0, 1, (4, 4, 4))}
    tex = {1: ps14.texture_2d(rng.integers(0, 256, (8, 8, 4), dtype=np.uint8), filter="linear"),
           5: ps14.texture_cube(rng.integers(0, 256, (6, 4, 4, 4), dtype=np.uint8), filter="linear")}
    for profile in PROFILES:
        a = ps14.run(text, inputs, textures=tex, profile=profile, engine="compiled")
        b = ps14.run(text, inputs, textures=tex, profile=profile, engine="reference")
        assert a.same_bits(b), profile


def test_float32_rounds_every_operation_and_never_fuses() -> None:
    # mad r0, r1, r1, -r2 with r1 = 1 + 2^-12, r2 = 1 + 2^-11: the exact a*a + c is 2^-24, which
    # float32 cannot get without an FMA: round(a*a) is a tie that rounds to even (1 + 2^-11), so the
    # unfused result is exactly 0.
    a, c = 1 + 2.0 ** -12, 1 + 2.0 ** -11
    text = "ps.1.4\ntexcrd r1.rgb, t0\ntexcrd r2.rgb, t1\nmad r0.rgb, r1, r1, -r2\n+mov r0.a, r1.b"
    inputs = {"t0": np.full((3, 4), a), "t1": np.full((3, 4), c)}
    res = ps14.run(text, inputs, profile="float32", engine="compiled")
    assert np.all(res.raw["r0"][:, :3] == np.float32(0.0))
    assert res.same_bits(ps14.run(text, inputs, profile="float32", engine="numpy"))
    # float64 (ideal) keeps the 2^-24.
    ideal = ps14.run(text, inputs, profile="ideal", engine="compiled")
    assert np.all(ideal.raw["r0"][:, :3] == 2.0 ** -24)


@pytest.mark.parametrize("dtype", [np.float32, np.float64, np.int64])
def test_scalar_clip_twin_is_np_clip(dtype: type) -> None:
    specials = [-0.0, 0.0, np.nan, -np.nan, np.inf, -np.inf, 1.0, -1.0, 0.5, 8.0, -8.0, 9.0, -9.0, 1e-45]
    xs: np.ndarray = np.array(specials if dtype is not np.int64 else [-9, -8, -1, 0, 1, 7, 8, 9], dtype=dtype)
    twin = compiled.scalar_kernel(ps14.models.base.clip)
    for lo, hi in ((0, 1), (-8, 8)):
        lo_, hi_ = dtype(lo), dtype(hi)
        want = np.clip(xs, lo_, hi_)
        got: np.ndarray = np.array([twin(x, lo_, hi_) for x in xs], dtype=dtype)
        assert want.tobytes() == got.tobytes()


def test_skip_dead_keeps_the_guaranteed_outputs() -> None:
    text = "ps.1.4\nmul r1, v0, c0\nadd r2, v0, c1\nmov r0.rgb, r2\n+mov r0.a, c2"
    inputs = {"v0": np.random.default_rng(0).uniform(0, 1, (5, 4))}
    consts = {"c0": (0.5, 0.5, 0.5, 0.5), "c1": (0.25, 0.1, 0.2, 0.3), "c2": (1, 1, 1, 1)}
    full = ps14.run(text, inputs, consts, engine="reference")
    skip = ps14.run(text, inputs, consts, engine="compiled", skip_dead=True)
    assert np.array_equal(full.raw["r0"], skip.raw["r0"]) and np.array_equal(full.rgba8, skip.rgba8)
    assert set(skip.raw) == {"r0"} and set(full.raw) == {f"r{i}" for i in range(6)}  # only r0 is kept
    assert np.array_equal(full.color, skip.color)
    assert ps14.run(text, inputs, consts, engine="compiled").same_bits(full)  # not skipping: complete


def test_engine_names_and_auto_choice(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    assert "compiled" in machine.ENGINES and "auto" in machine.ENGINES
    small = ps14.run("ps.1.4\nmov r0, c3", {}, {"c3": (0.1, 0.2, 0.3, 0.4)})
    assert small.engine in ("numpy", "compiled")
    with pytest.raises(ps14.PS14Error):
        ps14.run("ps.1.4\nmov r0, v0", {"v0": (1, 1, 1, 1)}, engine="turbo")  # type: ignore[arg-type]
    # An empty disk cache and a listing no kernel exists for: auto runs numpy for a 256x256 frame
    # (far less than a compile or a load from disk), compiled once the kernel is in this process.
    monkeypatch.setenv("PS14_KERNEL_CACHE", str(tmp_path))
    text = "ps.1.4\ndef c5, 0.3125, 0.1875, 0.0625, 1\nmul r0, v0, c5"
    frame, tiny = {"v0": np.zeros((256, 256, 4))}, {"v0": np.zeros((4, 4))}
    assert ps14.run(text, frame, engine="auto").engine == "numpy"
    assert ps14.run(text, frame, engine="compiled").engine == "compiled"
    assert ps14.run(text, frame, engine="auto").engine == "compiled"  # compiled in this process
    monkeypatch.setattr(compiled, "_KERNELS", {})
    monkeypatch.setattr(compiled, "_NATIVE", {})
    assert ps14.run(text, tiny, engine="auto").engine == "numpy"
    # On disk only: loading it (about 0.5 s) costs more than numpy's 256x256 frame ...
    assert ps14.run(text, frame, engine="auto").engine == "numpy"
    # ... unless loading is cheap against the frame's numpy time.
    monkeypatch.setattr(cost, "COSTS", cost.CostModel(load_s=1e-6, compile_s=1e6))
    assert ps14.run(text, frame, engine="auto").engine == "compiled"  # loaded from the disk cache
    monkeypatch.setenv("PS14_KERNEL_CACHE", str(tmp_path / "other"))
    monkeypatch.setattr(compiled, "_KERNELS", {})
    monkeypatch.setattr(compiled, "_NATIVE", {})
    assert ps14.run(text, frame, engine="auto").engine == "numpy"  # a compile does not pay
    monkeypatch.setattr(cost, "COSTS", cost.CostModel(compile_s=1e-6))
    assert ps14.run(text, frame, engine="auto").engine == "compiled"  # ... unless it does
    # A job the fused kernel cannot run (SwiftShader's model) goes to numpy, whose tiles beat the
    # per-segment path, even with its kernels compiled.
    assert ps14.run(text, frame, profile="swiftshader", engine="compiled").engine == "compiled"
    assert ps14.run(text, frame, profile="swiftshader", engine="auto").engine == "numpy"


def test_auto_rule_is_expected_time_to_result() -> None:
    c = cost.CostModel(numpy_s_per_pixel=1e-6, compiled_s_per_pixel=1e-7, load_s=2.0, compile_s=20.0)
    # 256x256: numpy 0.066 s; a load 2.0 s, a compile 20 s: numpy unless the kernel is in the process.
    px = 256 * 256
    assert cost.choose(px, numba=True, fusable=True, kernel="ready", costs=c).engine == "compiled"
    assert cost.choose(px, numba=True, fusable=True, kernel="cached", costs=c).engine == "numpy"
    assert cost.choose(px, numba=True, fusable=True, kernel="cold", costs=c).engine == "numpy"
    # The crossovers: a load repays from 2.0 / 0.9e-6 pixels, a compile from 20 / 0.9e-6.
    assert cost.choose(2_300_000, numba=True, fusable=True, kernel="cached", costs=c).engine == "compiled"
    assert cost.choose(2_200_000, numba=True, fusable=True, kernel="cached", costs=c).engine == "numpy"
    assert cost.choose(23_000_000, numba=True, fusable=True, kernel="cold", costs=c).engine == "compiled"
    assert cost.choose(22_000_000, numba=True, fusable=True, kernel="cold", costs=c).engine == "numpy"
    assert cost.choose(10**9, numba=True, fusable=False, kernel=None, costs=c).engine == "numpy"
    gone = cost.choose(10**9, numba=False, fusable=True, kernel=None, costs=c)
    assert gone.engine == "numpy" and gone.fallback and "numba is not installed" in gone.reason
    assert not cost.choose(px, numba=False, fusable=True, kernel=None, costs=c).fallback
    reason = cost.choose(px, numba=True, fusable=True, kernel="cached", costs=c).reason
    assert "numpy 0.07 s" in reason and "compiled 2.01 s" in reason and "disk cache" in reason
    assert c.numpy_wins_anyway(px) and not c.numpy_wins_anyway(10**8)


def test_auto_says_what_it_chose_with_verbose(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    from ps14.cli import main

    listing = Path(__file__).resolve().parents[1] / "programs" / "diffuse_cube_mapping.psh"
    assert main(["run", str(listing), "--size", "32x32", "-v", "-o", str(tmp_path / "o.png")]) == 0
    err = capsys.readouterr().err
    assert "ps14: engine auto -> numpy: expected numpy" in err and "1024 pixels" in err
    assert main(["run", str(listing), "--size", "32x32", "-o", str(tmp_path / "o.png")]) == 0
    assert "engine auto" not in capsys.readouterr().err


def test_a_compile_says_so_before_it_starts(monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                                            caplog: pytest.LogCaptureFixture) -> None:
    monkeypatch.setenv("PS14_KERNEL_CACHE", str(tmp_path))
    monkeypatch.setattr(compiled, "_KERNELS", {})
    monkeypatch.setattr(compiled, "_NATIVE", {})
    text = "ps.1.4\ndef c5, 0.3125, 0.1875, 0.0625, 0.5\nmul r0, v0, c5"
    with caplog.at_level(logging.INFO, logger="ps14"):
        ps14.run(text, {"v0": np.zeros((4, 4, 4))}, engine="compiled")
        ps14.run(text, {"v0": np.zeros((4, 4, 4))}, engine="compiled")  # in the process now: no message
    said = [r.getMessage() for r in caplog.records if "compiling" in r.getMessage()]
    assert len(said) == 1 and "fused kernel for the r200 model (one-time" in said[0] and str(tmp_path) in said[0]


def test_without_numba_compiled_is_an_error_and_auto_falls_back(monkeypatch: pytest.MonkeyPatch, tmp_path: Path,
                                                                capsys: pytest.CaptureFixture[str]) -> None:
    monkeypatch.setattr(compiled, "HAVE_NUMBA", False)  # what compiled.available() checks
    monkeypatch.setattr(machine, "_warned", [])
    with pytest.raises(machine.EngineUnavailable, match="needs numba"):
        ps14.run("ps.1.4\nmov r0, v0", {"v0": (0.5, 0, 0, 1)}, engine="compiled")
    assert issubclass(machine.EngineUnavailable, ps14.PS14Error)
    big = {"v0": np.zeros((64, 64, 4))}
    monkeypatch.setattr(cost, "COSTS", cost.CostModel(compile_s=1e-6))  # compiled would win here
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        a = ps14.run("ps.1.4\nmov r0, v0", big, engine="auto")
        b = ps14.run("ps.1.4\nmov r0, v0", big, engine="auto")
    assert a.engine == b.engine == "numpy"
    assert sum("numba is not installed" in str(w.message) for w in caught) == 1  # said once
    # The command line: one line, exit 2, nothing written.
    from ps14.cli import main

    listing = Path(__file__).resolve().parents[1] / "programs" / "diffuse_cube_mapping.psh"
    assert main(["run", str(listing), "--engine", "compiled", "--size", "8x8", "-o", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("ps14: engine 'compiled' needs numba"), err
    assert not list(tmp_path.iterdir())


def test_kernels_are_cached_in_process() -> None:
    text = "ps.1.4\nmul_x2 r0, v0, c0"
    job = machine.prepare(text, {"v0": np.zeros((2, 4))}, {"c0": (1, 1, 1, 1)}, None, None, "swiftshader")
    first = compiled.compile_job(job)
    assert compiled.is_compiled(job)
    again = compiled.compile_job(machine.prepare(text, {"v0": np.ones((9, 4))}, None, None, None, "swiftshader"))
    assert [k for _, k in first] == [k for _, k in again]



@FEW
@given(valid_program_parts(), st.integers(0, 2 ** 32 - 1), st.sampled_from(PROFILES))
def test_compiled_skipping_dead_work_keeps_the_guaranteed_outputs(parts: ProgramParts, seed: int,
                                                                  profile: str) -> None:
    fast, ref = _run_all(parts, seed, profile, (4, 4), True, True, skip_dead=True)
    assert fast.same_bits(ref, registers=("r0",)), parts.text


# ---------------------------------------------------------------------------------------------
# the fused kernel: scalar ports against the numpy functions they port, then whole frames
# ---------------------------------------------------------------------------------------------

from dataclasses import dataclass, replace  # noqa: E402

from ps14.engines import kernel_sampling as ks  # noqa: E402
from ps14.engines import native  # noqa: E402
from ps14.engines.common import EngineOutput, depth_ratio, divide, finite_coord  # noqa: E402
from ps14.models.fixed import R200, fx_texcoord  # noqa: E402
from ps14.models.float import FLOAT32, IDEAL  # noqa: E402
from ps14.textures import cubegeom, sampler, taps  # noqa: E402
from ps14.textures import dds as dds_formats  # noqa: E402
from ps14.textures.formats import FORMATS  # noqa: E402

#: Formats the fused kernel samples in every model (the fixed filter takes all integer formats, and
#: filters the float ones in float64 as the numpy sampler does).
FUSED_FORMATS = ("A8R8G8B8", "X8R8G8B8", "L8", "A8L8", "A8", "R5G6B5", "A4R4G4B4", "V8U8", "L16")
FLOAT_FORMATS = ("R32F", "A16B16G16R16F")
ADDRESS = tuple(ks.MODE_CODES)
FUSED_PROFILES = ("r200", "float32", "ideal")
SPECIAL = [0.0, -0.0, 0.5, -0.5, 1.0, -1.0, 2.0, 1e-300, -1e-300, 2.0 ** 20, -(2.0 ** 20), 0.49999999999999994,
           1.0 - 2.0 ** -53, 3.0, 255.5 / 256]
coord = st.one_of(st.floats(-3, 3, allow_nan=False), st.sampled_from(SPECIAL),
                  st.integers(-4, 4).map(lambda i: i / 4))


def _both(fn: Any) -> list[Any]:
    """A port as plain Python and compiled by numba (the way the fused kernel calls it)."""
    return [fn, compiled.scalar_kernel(fn)]


def random_texture(rng: np.random.Generator, fmt: str, kind: str, n: int, mips: bool = False) -> ps14.Texture:
    """A texture of raw random values of ``fmt`` with a random sampler state. Without ``mips``:
    one level, min == mag (the mip filter then cannot matter); with ``mips``: a chain of random
    levels down to 1x1 (or level 0 alone) and random min, mag and mip filters, LOD bias and most
    detailed level."""
    info = dds_formats.FORMATS[fmt]
    f = FORMATS[fmt]
    shape = (6, n, n) if kind == "cube" else (n, 2 * n)
    k = len(f.source)

    def data(shape: tuple[int, ...]) -> np.ndarray:
        if f.is_float:
            return rng.uniform(-2, 2, shape + (k,)).astype(np.float32)
        lo, hi = np.array(info.min_values), np.array(info.max_values)
        return rng.integers(lo, hi + 1, shape + (k,)).astype(f.dtype)

    level0 = data(shape)
    filt = str(rng.choice(["point", "linear"]))
    fields: dict[str, Any] = dict(
        address_u=str(rng.choice(ADDRESS)), address_v=str(rng.choice(ADDRESS)),
        border_color=tuple(float(x) for x in rng.choice([0.0, 0.25, 1.0, 0.7], 4)),
        mip_filter=str(rng.choice(["none", "linear", "point"])), cube_tie=str(rng.choice(list(ks.TIE_CODES))),
        cube_zero_sign=str(rng.choice(list(ks.ZERO_CODES))))
    chain: Any = False
    if mips:
        levels = []
        while rng.random() < 0.9 and max(shape[-2:] if kind == "cube" else shape) > 1:
            shape = (6, max(1, shape[1] // 2), max(1, shape[2] // 2)) if kind == "cube" else \
                tuple(max(1, s // 2) for s in shape)
            levels.append(data(shape))
        chain = levels or False
        fields |= dict(min_filter=str(rng.choice(["point", "linear"])), lod_bias=float(rng.choice([0, 0.5, -1, 1.75])),
                       max_mip_level=int(rng.integers(0, len(levels) + 2)))
    if kind == "cube":
        return ps14.texture_cube(level0, format=fmt, filter=filt, mips=chain, **fields)  # type: ignore[arg-type]
    return ps14.texture_2d(level0, format=fmt, filter=filt, mips=chain, **fields)  # type: ignore[arg-type]


@PORTS
@given(st.lists(st.tuples(coord, coord, coord), min_size=1, max_size=8), st.sampled_from(list(ks.TIE_CODES)),
       st.sampled_from(list(ks.ZERO_CODES)))
def test_face_selection_compiled_is_cubegeoms(vs: list[tuple[float, float, float]], tie: Any, zero: Any) -> None:
    # The one face selection (cubegeom.face_coords): on arrays in the numpy sampler, compiled on
    # one pixel's scalars in the fused kernel; and face_terms on integers (the 32-bit kernel's
    # cube reads at register coordinates) as on their float values.
    v = np.array(vs, dtype=np.float64)
    face, s, t = cubegeom.select_face(v, tie, zero)
    fn = compiled.scalar_kernel(cubegeom.face_coords)
    got = np.array([fn(x, y, z, ks.TIE_CODES[tie], ks.ZERO_CODES[zero]) for x, y, z in vs])
    assert np.array_equal(got[:, 0], face)
    assert got[:, 1].tobytes() == s.tobytes() and got[:, 2].tobytes() == t.tobytes()
    q = np.clip(np.round(v * 4096), -(2 ** 24), 2 ** 24).astype(np.int32)
    qf, qs, qt = cubegeom.select_face(q / 4096.0, tie, "positive")
    terms = compiled.scalar_kernel(cubegeom.face_terms)
    for k, (x, y, z) in enumerate(q):
        f, sc, tc, ma = terms(x, y, z, ks.TIE_CODES[tie], 0)
        assert f == qf[k]
        if ma > 0:
            assert (sc / ma + 1.0) * 0.5 == qs[k] and (tc / ma + 1.0) * 0.5 == qt[k]


@PORTS
@given(st.lists(st.integers(-70, 70), min_size=1, max_size=10), st.sampled_from(ADDRESS), st.integers(1, 9))
def test_addressing_compiled_is_the_samplers(idx: list[int], mode: str, n: int) -> None:
    # The one addressing step (taps.address): on arrays in the numpy sampler, compiled on scalars.
    i = np.array(idx, dtype=np.int64)
    want, border = sampler.address(i, n, mode)
    fn = compiled.scalar_kernel(taps.address)
    got = [fn(int(k), n, ks.MODE_CODES[mode]) for k in idx]
    assert [g[0] for g in got] == want.tolist()
    assert [bool(g[1]) for g in got] == (border.tolist() if border is not None else [False] * len(idx))


def _lod_oracle(kind: str, quad: np.ndarray, n: tuple[int, int], bias: float, tie: str, zero: str) -> float:
    """The LOD rule of docs/reference.md (texld) written out for one (2, 2, 3) quad: a cube's
    pixels projected onto the top-left pixel's face by dot products with its frame (cubegeom's
    face table), then log2 of the largest scaled coarse derivative, NaN read as the bias."""
    p = quad.reshape(4, 3)[[0, 1, 2]]  # top-left, top-right, bottom-left
    if kind == "cube":
        face = int(cubegeom.select_face(p[:1], tie, zero)[0][0])
        axis, u, v = cubegeom._AXIS[face], cubegeom._U[face], cubegeom._V[face]
        ma = np.abs(p @ axis)
        ma = np.where(ma > 0, ma, 1.0)
        p = np.stack([(p @ u / ma + 1) * 0.5, (p @ v / ma + 1) * 0.5], -1)
    d = (p[1:, :2] - p[0, :2]) * np.array(n, dtype=np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        lod = float(np.log2(np.max(np.abs(d)))) + bias
    return bias if lod != lod else lod


@PORTS
@given(st.lists(st.tuples(coord, coord, coord), min_size=3, max_size=3), st.sampled_from(["2d", "cube"]),
       st.sampled_from([1, 4, 32]), st.sampled_from([0.0, 0.5, -1.25]), st.sampled_from(list(ks.TIE_CODES)),
       st.sampled_from(list(ks.ZERO_CODES)), st.floats(-30, 2))
def test_lod_steps_compiled_are_the_samplers(pts: list[tuple[float, float, float]], kind: str, n: int, bias: float,
                                             tie: Any, zero: Any, scale: float) -> None:
    # The quad LOD (taps.quad_lod, a cube's points projected by cubegeom.face_project onto the
    # face of cubegeom.face_terms) compiled on scalars as the fused kernel runs it, the numpy
    # sampler's compute_lod on arrays, and the rule written out: the same float64 bits.
    tl = np.array(pts[0])
    quad = np.stack([tl, tl + (np.array(pts[1]) - tl) * 2.0 ** scale, tl + (np.array(pts[2]) - tl) * 2.0 ** scale,
                     tl]).reshape(2, 2, 3)
    shape = (6, n, n, 4) if kind == "cube" else (n, 2 * n, 4)
    tex = (ps14.texture_cube if kind == "cube" else ps14.texture_2d)(np.zeros(shape, np.uint8), mips=True)
    state = tex.sampler.replace(lod_bias=bias, cube_tie=tie, cube_zero_sign=zero)
    want = sampler.compute_lod(tex, quad, state)
    assert np.all(want == want[0])
    sizes = (n, n) if kind == "cube" else (2 * n, n)
    assert want[0] == _lod_oracle(kind, quad, sizes, bias, tie, zero)
    lod, terms, project = (compiled.scalar_kernel(f) for f in (taps.quad_lod, cubegeom.face_terms,
                                                                cubegeom.face_project))
    p = [quad[0, 0], quad[0, 1], quad[1, 0]]
    if kind == "cube":
        face = terms(*p[0], ks.TIE_CODES[tie], ks.ZERO_CODES[zero])[0]
        p = [np.array(project(face, *q)) for q in p]
    got = lod(p[0][0], p[0][1], 0.0, p[1][0], p[1][1], 0.0, p[2][0], p[2][1], 0.0, float(sizes[0]), float(sizes[1]),
              0.0, bias)
    assert np.float64(got).tobytes() == np.float64(want[0]).tobytes()


@PORTS
@given(st.lists(st.one_of(st.floats(-40, 40), st.sampled_from([-np.inf, 0.0, -0.0, 0.5, 1.5, 2.5, 7.999999999999999])),
                min_size=1, max_size=8), st.integers(0, 3), st.integers(0, 9), st.integers(1, 8))
def test_mip_steps_compiled_are_the_samplers(lods: list[float], lo: int, extra: int, bits: int) -> None:
    # The level choice and blends (taps.clamp_lod, mip_nearest, mip_pair, mip_weight, fixed_blend,
    # minified) on arrays as sampler._run and the pipelines call them, compiled on scalars.
    hi = lo + extra
    x = np.array(lods, dtype=np.float64)
    clamped = taps.clamp_lod(x, lo, hi)
    l0, l1, g = taps.mip_pair(clamped, hi)
    near = [taps.mip_nearest(clamped, r) for r in (0, 1)]
    gi = taps.mip_weight(g, bits)
    a, b = np.arange(len(lods), dtype=np.int64) * 977, np.arange(len(lods), dtype=np.int64)[::-1] * 131
    blend = taps.fixed_blend(a, b, gi, bits)
    c_clamp, c_pair, c_near, c_weight, c_blend, c_min = (compiled.scalar_kernel(f) for f in (
        taps.clamp_lod, taps.mip_pair, taps.mip_nearest, taps.mip_weight, taps.fixed_blend, taps.minified))
    for k, v in enumerate(lods):
        cl = c_clamp(v, lo, hi)
        assert np.float64(cl).tobytes() == clamped[k].tobytes()
        p0, p1, pg = c_pair(cl, hi)
        assert (p0, p1, np.float64(pg).tobytes()) == (l0[k], l1[k], g[k].tobytes())
        assert [c_near(cl, r) for r in (0, 1)] == [near[0][k], near[1][k]]
        assert c_weight(pg, bits) == gi[k] and c_blend(a[k], b[k], gi[k], bits) == blend[k]
        assert c_min(v) == (v > 0)
    assert np.all((l0 >= lo) & (l1 <= hi) & (l1 - l0 <= 1) & (g >= 0) & (g < 1))


values = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.sampled_from(SPECIAL + [np.nan, np.inf]))


@PORTS
@given(st.lists(values, min_size=1, max_size=8))
def test_conversions_compiled_are_the_models(xs: list[float]) -> None:
    # Each conversion is the model's own primitive (kernel_call): its method runs it on arrays, the
    # fused kernel compiled on one value (colours and texture coordinates in the dtype the kernel
    # passes: float64, or a float model's own).
    x = np.array(xs, dtype=np.float64)
    lim = np.clip(np.nan_to_num(x, nan=0.0, posinf=2.0 ** 20, neginf=-2.0 ** 20), -2.0 ** 20, 2.0 ** 20)
    r200 = ps14.models.R200()
    variants = [r200, replace(r200, texel_expand="replicate"), replace(r200, color_bits=None),
                replace(r200, color_bits=5), replace(r200, texcrd_clamp="wrap"), replace(r200, output_rounding="trunc"),
                FLOAT32, IDEAL, replace(FLOAT32, texcrd_clamp=None), ps14.models.SwiftShader()]
    q = np.array([int(v) if np.isfinite(v) and abs(v) < 40000 else 0 for v in xs], dtype=np.int64)
    for m in variants:
        with np.errstate(over="ignore"):
            inp = x if m.kind == "fixed" else x.astype(m.dtype)
            regs = q if m.kind == "fixed" else inp
        tc_in = lim if m.kind == "fixed" else lim.astype(m.dtype)
        cases = [("color", m.color(x), inp), ("texcoord", m.texcoord(lim), tc_in), ("coord", m.coord(regs), regs),
                 ("to_float", m.to_float(regs), regs), ("output_byte", m.output(regs)[1], regs),
                 ("negative", m.negative(regs), regs)]
        for name, want, args in cases:
            fn, extra = m.kernel_call(name)
            jit = compiled.scalar_kernel(fn)
            with np.errstate(over="ignore"):
                got = np.array([jit(v, *extra) for v in args], dtype=np.asarray(want).dtype)
            assert got.tobytes() == np.asarray(want).tobytes(), (m.name, name)
    want = np.clip(np.nan_to_num(x, nan=0.0, posinf=2.0 ** 20, neginf=-2.0 ** 20), -2.0 ** 20, 2.0 ** 20)
    assert np.asarray(finite_coord(x)).tobytes() == want.tobytes()
    assert np.array([compiled.scalar_kernel(finite_coord)(v) for v in xs]).tobytes() == want.tobytes()


@PORTS
@given(st.lists(st.tuples(values, values), min_size=1, max_size=8))
def test_divide_and_depth_are_the_same_compiled(pairs: list[tuple[float, float]]) -> None:
    # The shared steps run on arrays in the numpy engine and compiled on scalars in the kernels.
    num, den = (np.array(c, dtype=np.float64) for c in zip(*pairs, strict=True))
    with np.errstate(all="ignore"):
        want_q, want_d = np.asarray(divide(num, den)), np.asarray(depth_ratio(num, den))
    assert np.all(want_q[den == 0] == 1.0) and np.all((want_d >= 0) & (want_d <= 1))
    for q, d in zip(_both(divide), _both(depth_ratio), strict=True):
        with np.errstate(all="ignore"):  # the Python form computes on numpy scalars
            assert np.array([q(a, b) for a, b in pairs]).tobytes() == want_q.tobytes()
            assert np.array([d(a, b) for a, b in pairs]).tobytes() == want_d.tobytes()


def _fused_job(parts: ProgramParts, seed: int, profile: str, shape: tuple[int, ...]) -> tuple[Any, dict[str, Any]]:
    rng = np.random.default_rng(seed + 11)
    textures = {}
    for s in sorted(parts.stages):
        fmt = str(rng.choice(FUSED_FORMATS + FLOAT_FORMATS))
        textures[s] = random_texture(rng, fmt, str(rng.choice(["2d", "cube"])), int(rng.choice([2, 4])),
                                     mips=bool(rng.integers(2)))
    inputs = _used(parts, random_inputs(seed, shape, bool(rng.integers(2))))
    bump = {s: tuple(rng.uniform(-2, 2, 4)) for s in parts.bem_stages}
    kw = dict(constants=random_constants(seed), bump=bump, profile=profile, textures=textures)
    return inputs, kw


@FUSED
@given(valid_program_parts(), st.integers(0, 2 ** 32 - 1), st.sampled_from(FUSED_PROFILES))
def test_fused_kernel_is_the_numpy_engine(parts: ProgramParts, seed: int, profile: str) -> None:
    # Random programs, random textures of the fused formats with random sampler states, an
    # even-sided image (2x2 quads): the whole frame is one kernel and gives the numpy engine's bits.
    inputs, kw = _fused_job(parts, seed, profile, (4, 6))
    job = machine.prepare(parts.text, inputs, kw["constants"], kw["textures"], kw["bump"], profile)
    assert compiled.fusable(job)
    # every value crossing the kernel's blocked loops has a known dtype (no per-pixel fallback)
    assert "for xb in range" in compiled.fused_source(job), parts.text
    fast = ps14.run(parts.text, inputs, engine="compiled", **kw)  # type: ignore[arg-type]
    ref = ps14.run(parts.text, inputs, engine="numpy", **kw)  # type: ignore[arg-type]
    assert fast.same_bits(ref), parts.text


CHAPTER_SMALL = ("ps.1.4\ndef c1, 0.5, -0.25, 1, 0.75\ntexld r1, t0\ntexcrd r2.rgb, t1\ntexcrd r4.rg, t2_dw.xyw\n"
                 "mad_x2 r3.rgb, r1_bx2, r2, c1\ndp3_sat r4.b, r3, r1\nmul r5.rg, r1, r4\nphase\ntexld r2, r3_dz\n"
                 "texld r0, t3.xyw\ntexkill t1\ntexdepth r5\ncmp r0.rgb, r3, r2, r0\n+mov r0.a, v0")


def _chapter_run(textures: dict[int, Any], profile: str, engine: str, shape: tuple[int, ...] = (4, 6)) -> ps14.Result:
    rng = np.random.default_rng(5)
    inputs = {f"t{i}": rng.uniform(-2, 2, shape + (4,)) for i in range(4)}
    inputs["v0"] = rng.uniform(-0.2, 1.2, shape + (4,))
    return ps14.run(CHAPTER_SMALL, inputs, textures=textures, profile=profile, engine=engine)  # type: ignore[arg-type]


@pytest.mark.parametrize("profile", FUSED_PROFILES)
def test_fused_texkill_texdepth_selectors_and_flat_batches(profile: str) -> None:
    rng = np.random.default_rng(2)
    tex = {1: random_texture(rng, "A8R8G8B8", "2d", 4), 2: random_texture(rng, "L8", "cube", 4),
           0: random_texture(rng, "A8L8", "2d", 2)}
    # (2, BLOCK + 5): a row of one full and one partial block of the kernel's blocked loops
    for shape in ((4, 6), (7,), (3, 3), (2, compiled.BLOCK + 5)):
        fast, ref = _chapter_run(tex, profile, "compiled", shape), _chapter_run(tex, profile, "numpy", shape)
        assert fast.same_bits(ref), shape
        assert fast.depth is not None and fast.killed.any()
    assert _chapter_run(tex, profile, "compiled").same_bits(_chapter_run(tex, profile, "reference"))


def _mip_inputs(shape: tuple[int, ...], seed: int) -> dict[str, np.ndarray]:
    """Smooth t# inputs whose derivatives change along the frame (so that quads read every level of
    a mip chain and both filters), v0 random."""
    rng = np.random.default_rng(seed)
    if len(shape) == 2:
        y, x = np.mgrid[0:shape[0], 0:shape[1]].astype(np.float64)
    else:
        x = np.arange(shape[0], dtype=np.float64)
        y = x % 3
    scale = 2.0 ** (x / 4 - 6 + y / 2)
    out = {}
    for i in range(4):
        a, b = rng.uniform(-1, 1, 2)
        out[f"t{i}"] = np.stack([a + x * scale, b + y * scale * (1 + i), 0.3 + 0.1 * i * scale, 1 + scale], -1)
    out["v0"] = rng.uniform(-0.2, 1.2, shape + (4,))
    return out


# Two compiles per model (row pairs and not): r200 and float32 by default, ideal too under thorough.
@pytest.mark.parametrize("profile", FUSED_PROFILES if THOROUGH else ("r200", "float32"))
def test_fused_mip_chains_are_the_numpy_engines(profile: str) -> None:
    # Mip chains in the fused kernel: a 2-D map with a linear mip filter, a cube with a point mip
    # filter and min != mag, a 2-D map with one level and min != mag; the LOD from 2x2 quads on
    # images with quads (one block, several blocks with a partial one, a frame on threads whose
    # bands must start on even rows), from the bias elsewhere (flat, odd sides).
    from ps14.engines.kernel_settings import KernelSettings

    rng = np.random.default_rng(6)
    tex = {1: ps14.texture_2d(rng.integers(0, 256, (16, 32, 4), dtype=np.uint8), filter="linear", mips=True,
                              mip_filter="linear", lod_bias=0.25),
           2: ps14.texture_cube(rng.integers(0, 256, (6, 8, 8, 4), dtype=np.uint8), filter="point", mips=True,
                                mip_filter="point", min_filter="linear", max_mip_level=1),
           0: ps14.texture_2d(rng.integers(0, 256, (4, 4, 4), dtype=np.uint8), filter="linear", min_filter="point",
                              address="mirror")}
    for shape in ((4, 6), (7,), (3, 3), (4, 2 * compiled.BLOCK + 6), (130, 128)):
        inputs = _mip_inputs(shape, 1)
        job = machine.prepare(CHAPTER_SMALL, inputs, None, tex, None, profile)
        assert compiled.fusable(job)
        assert ("row pairs" in compiled.fused_source(job).splitlines()[0]) == job.quads
        ref = ps14.run(CHAPTER_SMALL, inputs, textures=tex, profile=profile, engine="numpy")
        for threads in (None, 3):
            fast = machine.finish_result(job, compiled.execute(job, settings=KernelSettings(threads=threads)),
                                         "compiled")
            assert fast.same_bits(ref), (shape, threads)
        if shape == (4, 6):
            assert ps14.run(CHAPTER_SMALL, inputs, textures=tex, profile=profile, engine="reference").same_bits(ref)


# Two chapter-sized compiles per model: r200 (the integer lanes) by default, the float models too
# under PS14_HYPOTHESIS=thorough.
@pytest.mark.parametrize("profile", FUSED_PROFILES if THOROUGH else ("r200",))
def test_fused_kernel_without_blocks_is_the_blocked_one(profile: str) -> None:
    # fused_source(block=None): one pass of the whole body per pixel (what a body whose crossing
    # values have no known dtype falls back to) gives the same bits as the blocked loops.
    rng = np.random.default_rng(8)
    tex = {1: random_texture(rng, "A8R8G8B8", "2d", 4), 2: random_texture(rng, "L8", "cube", 4),
           0: random_texture(rng, "A8L8", "2d", 2)}
    inputs = {f"t{i}": rng.uniform(-2, 2, (3, 9, 4)) for i in range(4)} | {"v0": rng.uniform(-0.2, 1.2, (3, 9, 4))}
    job = machine.prepare(CHAPTER_SMALL, inputs, None, tex, None, profile)
    src = compiled.fused_source(job, block=None)
    assert "for xb in range" not in src and "for xb in range" in compiled.fused_source(job)
    out = EngineOutput.empty(job)
    compiled.native_kernel(job.model, src, compiled._fused_arrays(job, out, src))(0, 3)
    ref = compiled.execute_fused(job)
    for a, b in ((out.r, ref.r), (out.rgba8, ref.rgba8), (out.killed, ref.killed), (out.depth, ref.depth)):
        assert np.asarray(a).tobytes() == np.asarray(b).tobytes()


#: A small fused job (one 2-D bilinear stage, a constant, two temporaries): cheap to compile.
SMALL_FUSED = "ps.1.4\ntexld r1, t0\nmad r0, r1, c0, r1\n"


def _small_fused(rng: np.random.Generator, shape: tuple[int, ...]) -> tuple[dict[str, Any], dict[int, Any]]:
    # One sampler state for every caller (the kernel's source depends on it, not on the texels).
    return {"t0": rng.uniform(-2, 2, shape + (4,))}, {1: random_texture(np.random.default_rng(1), "A8R8G8B8", "2d", 4)}


def test_fused_kernel_compiles_once_for_copied_and_viewed_inputs() -> None:
    # Contiguous and strided inputs reach the kernel as C-contiguous arrays of one layout: one
    # machine code serves both (a compile costs seconds).
    inputs, tex = _small_fused(np.random.default_rng(12), (4, 12))
    strided = {k: v[:, ::2] for k, v in inputs.items()}
    dense = {k: np.ascontiguousarray(v) for k, v in strided.items()}
    c0 = {"c0": (0.5, 0.25, 1, 1)}
    fast = [ps14.run(SMALL_FUSED, x, c0, textures=tex, engine="compiled") for x in (strided, dense)]
    assert fast[0].same_bits(fast[1])
    job = machine.prepare(SMALL_FUSED, dense, None, tex, None, "r200")
    assert compiled.fusable(job)
    source = compiled.fused_source(job)
    assert [key for key in compiled._NATIVE if key[0] == source] == \
        [(source, native.layout_of(compiled._fused_arrays(job, EngineOutput.empty(job), source)))]


def test_vector_width_hint_changes_code_not_bits() -> None:
    # KernelSettings.vector_width picks the kernel's "prefer-vector-width" (LLVM reads it per
    # function): a different source and machine code, the same bits; an unknown width is a clear error.
    from ps14.diagnostics import PS14Error
    from ps14.engines.kernel_settings import WIDTHS, KernelSettings

    inputs, tex = _small_fused(np.random.default_rng(9), (2, compiled.BLOCK + 5))
    consts = {"c0": (0.5, -0.25, 1, 0.75)}
    job = machine.prepare(SMALL_FUSED, inputs, consts, tex, None, "r200")
    runs, sources = {}, {}
    for width in WIDTHS:
        settings = KernelSettings(vector_width=width)
        sources[width] = compiled.fused_source(job, settings=settings)
        assert f"prefer_{width} as VECTOR_WIDTH" in sources[width] and "VECTOR_WIDTH()" in sources[width]
        runs[width] = machine.finish_result(job, compiled.execute(job, settings=settings), "compiled")
    assert sources[256] != sources[512]
    assert runs[256].same_bits(runs[512])
    assert runs[512].same_bits(ps14.run(SMALL_FUSED, inputs, consts, textures=tex, engine="numpy"))
    with pytest.raises(PS14Error, match="vector_width=384"):
        KernelSettings(vector_width=384)


@pytest.mark.parametrize("case", ["volume", "swiftshader"])
def test_unsupported_cases_fall_back_and_stay_exact(case: str) -> None:
    rng = np.random.default_rng(4)
    data = rng.integers(0, 256, (8, 8, 4), dtype=np.uint8)
    tex: dict[int, Any] = {1: ps14.texture_2d(data, filter="linear"), 2: random_texture(rng, "A8R8G8B8", "cube", 4),
                           0: ps14.texture_2d(data[:2, :2])}
    profile = "r200"
    if case == "volume":
        tex[1] = ps14.texture_volume(rng.integers(0, 256, (4, 4, 4, 4), dtype=np.uint8), filter="linear")
    else:
        profile = "swiftshader"
    inputs = {f"t{i}": np.zeros((4, 6, 4)) for i in range(4)} | {"v0": np.zeros((4, 6, 4))}
    job = machine.prepare(CHAPTER_SMALL, inputs, None, tex, None, profile)
    assert not compiled.fusable(job)
    fast, ref = _chapter_run(tex, profile, "compiled"), _chapter_run(tex, profile, "numpy")
    assert fast.engine == "compiled" and fast.same_bits(ref)


@dataclass(frozen=True)
class _HalvedConstants(R200):
    """An R200 whose constants are halved (a per-frame conversion) and whose products round down
    by one more bit (its own arithmetic primitive): steps the fused kernel takes from the model."""

    name: str = "halved-constants"

    def constant(self, c: Any) -> Any:
        return R200.constant(self, np.asarray(c, dtype=np.float64) * 0.5)

    def kernel_call(self, name: str, *static: Any) -> Any:
        if name == "mul":
            return _mul_half, ()
        return R200.kernel_call(self, name, *static)


def _mul_half(a: Any, b: Any) -> Any:
    return (a * b) >> 1


@dataclass(frozen=True)
class _OwnColours(R200):
    """An R200 with a colour conversion of its own: one the fused kernel writes out as R200's."""

    name: str = "own-colours"

    def color(self, v: Any) -> Any:
        return R200.color(self, np.asarray(v, dtype=np.float64) * 0.5)


def _texcoord_halved(t: Any, *extra: Any) -> Any:
    return fx_texcoord(t * 0.5, *extra)


@dataclass(frozen=True)
class _OwnTexcoordPrimitive(R200):
    """An R200 whose texcrd primitive (not its method) is its own: the 32-bit kernel's twin of it is
    R200's rule (kernel_narrow.fx_texcoord32), so the fused kernel does not take it."""

    name: str = "own-texcoord"

    def kernel_call(self, name: str, *static: Any) -> Any:
        fn, extra = R200.kernel_call(self, name, *static)
        return (_texcoord_halved, extra) if name == "texcoord" else (fn, extra)


def test_a_subclass_keeps_the_fused_kernel_its_steps_allow() -> None:
    # Not the model's type but what it changes decides (compiled.model_fusable): arithmetic,
    # constants and the like the kernel takes through the model; a conversion it writes out as
    # R200's (the colours) or SwiftShader's own ones it does not. Either way the bits are numpy's.
    rng = np.random.default_rng(3)
    inputs = {"t0": rng.uniform(-1, 2, (4, 6, 4)), "v0": rng.uniform(0, 1, (4, 6, 4))}
    text = "ps.1.4\ndef c1, 0.5, -0.25, 1, 0.75\ntexld r1, t0\nmul r0, r1, c1\nmad r0, v0, c1, r0\n"
    tex = {1: random_texture(rng, "A8R8G8B8", "2d", 4)}
    for model, fused in ((_HalvedConstants(), True), (_OwnColours(), False), (ps14.models.get_model("swiftshader"),
                                                                               False)):
        assert compiled.model_fusable(model) == fused
        job = machine.prepare(text, inputs, None, tex, None, model)
        assert compiled.fusable(job) == fused
        fast = ps14.run(text, inputs, textures=tex, profile=model, engine="compiled")
        ref = ps14.run(text, inputs, textures=tex, profile=model, engine="numpy")
        assert fast.engine == "compiled" and fast.same_bits(ref), model.name
    base = ps14.run(text, inputs, textures=tex, profile="r200", engine="numpy")
    assert not base.same_bits(ps14.run(text, inputs, textures=tex, profile=_HalvedConstants(), engine="numpy"))
    # a conversion primitive of its own (compiled.FUSED_PRIMITIVES), method untouched: not fused
    own = _OwnTexcoordPrimitive()
    assert own.texcoord(np.array([0.5]))[0] == R200().texcoord(np.array([0.25]))[0]
    assert not compiled.model_fusable(own)


def test_fused_kernels_are_reused_across_texture_data_and_border_colours() -> None:
    # Texel data and border colours are run-time arguments; sizes, address modes, filters and
    # formats are constants of the generated kernel (kernel_sampling.StageSpec), so a new sampler
    # state compiles its own kernel, which is exact too.
    rng = np.random.default_rng(9)
    a = {1: random_texture(rng, "A8R8G8B8", "2d", 4), 2: random_texture(rng, "A8R8G8B8", "cube", 2),
         0: random_texture(rng, "A8R8G8B8", "2d", 2)}
    _chapter_run(a, "r200", "compiled")
    inputs = {f"t{i}": np.zeros((4, 6, 4)) for i in range(4)} | {"v0": np.zeros((4, 6, 4))}
    same = {k: ps14.texture_2d(rng.integers(0, 256, v.levels[0].shape, dtype=np.uint8), **_state_of(v))
            if v.kind == "2d" else v.with_sampler(border_color=(1, 0, 0, 1)) for k, v in a.items()}
    job = machine.prepare(CHAPTER_SMALL, inputs, None, same, None, "r200")
    assert compiled.fusable(job) and compiled.is_compiled(job)
    assert _chapter_run(same, "r200", "compiled").same_bits(_chapter_run(same, "r200", "numpy"))
    b = {k: v.with_sampler(address_u="border", border_color=(1, 0, 0, 1)) for k, v in a.items()}
    job = machine.prepare(CHAPTER_SMALL, inputs, None, b, None, "r200")
    assert compiled.fusable(job)
    assert _chapter_run(b, "r200", "compiled").same_bits(_chapter_run(b, "r200", "numpy"))


def _state_of(tex: ps14.Texture) -> dict[str, Any]:
    st = tex.sampler
    return dict(filter=st.mag_filter, address_u=st.address_u, address_v=st.address_v, border_color=st.border_color,
                mip_filter=st.mip_filter, cube_tie=st.cube_tie, cube_zero_sign=st.cube_zero_sign)


def _emitted_sampler(spec: Any, quads: bool = False, model: Any = None) -> list[Any]:
    """The source the fused kernel writes for ``spec``, as a function of (table, border, x, y, z)
    compiled by numba (the shared steps it calls compiled as the kernel module binds them). A
    stage with a LOD: with ``quads`` the function takes the coordinates of the pixel's quad's
    top-left, top-right and bottom-left pixels as nine more arguments (the fused kernel's
    neighbour reads), else its LOD is the bias (a frame without quads). A fixed ``model``'s float
    format: the results converted by its ``from_unit_float`` (its ``texcoord`` primitive,
    ``kernel_call``), as the kernel does."""
    import math

    import numba

    names: dict[str, Any] = {}

    def function(fn: Any) -> str:
        names[f"F_{fn.__name__}"] = compiled.scalar_kernel(fn)
        return f"F_{fn.__name__}"

    se = ks.SampleEmitter(spec, "q_", "X", [f"B{c}" for c in range(4)], function)
    quad = [[f"q{p}{c}" for c in "xyz"] for p in ("tl", "tr", "bl")]
    lod = None
    if spec.mips.lod:
        lod = se.quad_lod(*quad) if quads else repr(float(spec.mips.bias))
    outs = se.sample(["cx", "cy", "cz"], lod)
    if spec.unit_float:
        fn, extra = model.kernel_call("texcoord")
        names["F_unit"] = compiled.scalar_kernel(fn)
        args = "".join(f", {e!r}" for e in extra)
        se.lines += [f"u{c} = F_unit({o}{args})" for c, o in enumerate(outs)]
        outs = [f"u{c}" for c in range(4)]
    cast = "np.int64" if spec.fixed else ""
    params = ", ".join(["X", "XB", "cx", "cy", "cz"] + [c for p in quad for c in p])
    src = (f"def f({params}):\n" + "".join(f"    B{c} = {cast}(XB[{c}])\n" for c in range(4))
           + "".join(f"    {line}\n" for line in se.lines) + f"    return ({', '.join(outs)})\n")
    ns: dict[str, Any] = {"np": np, "math": math, **names}
    exec(src, ns)  # noqa: S102 - generated by ps14 itself
    # The kernel's own numba options (error_model="numpy": a zero cube direction divides to
    # inf/NaN as the numpy sampler does, not ZeroDivisionError).
    return [numba.njit(**ks.NUMBA_OPTIONS)(ns["f"])]


# Each example compiles one or two samplers with numba (no cache), the suite's costliest draw: the
# default run takes a dozen, the thorough profile 120.
@settings(max_examples=120 if THOROUGH else 12, deadline=None)
@given(st.integers(0, 2 ** 32 - 1), st.sampled_from(FUSED_FORMATS + FLOAT_FORMATS), st.sampled_from(("2d", "cube")),
       st.sampled_from(FUSED_PROFILES), st.lists(st.tuples(coord, coord, coord), min_size=1, max_size=6))
def test_inlined_sampling_source_is_the_sampler(seed: int, fmt: str, kind: str, profile: str,
                                                 cs: list[tuple[float, float, float]]) -> None:
    # What the fused kernel writes out per stage (sizes, modes, filter, divisors as constants)
    # gives sampler.sample's bits, as Python and compiled, for random textures and states: mip
    # chains with their LOD from 2x2 quads (the coordinates made into quads, some of them with
    # small derivatives, so that every level is read) and from the bias of a flat batch.
    rng = np.random.default_rng(seed)
    tex = random_texture(rng, fmt, kind, int(rng.choice([1, 2, 3, 4, 8])), mips=bool(rng.integers(2)))
    model = ps14.models.get_model(profile)
    if not ks.stage_supported(tex, None, model):
        return
    coords = np.array(cs, dtype=np.float64)
    tables = ks.stage_tables(tex, None, model)
    spec = ks.stage_spec(tex, None, model, tables)
    tab, border = ks.kernel_tables(spec, tables)
    want = sampler.sample(tex, coords, model)
    for fn in _emitted_sampler(spec, model=model):
        got = np.array([fn(tab, border, *c, *[0.0] * 9) for c in cs], dtype=want.dtype)
        assert got.tobytes() == want.tobytes(), (fmt, kind, profile, tex.sampler)
    if not spec.mips.lod:
        return
    # quads: each coordinate the top-left pixel of a quad whose other pixels are offset by a
    # random step (2^-12 .. 2): LODs from far below 0 to the smallest level
    step = 2.0 ** rng.uniform(-12, 1, (len(cs), 1, 1, 1)) * rng.uniform(-1, 1, (len(cs), 2, 2, 3))
    step[:, 0, 0] = 0
    quads = coords[:, None, None, :] + step
    want = np.stack([sampler.sample(tex, q, model) for q in quads])
    for fn in _emitted_sampler(spec, quads=True, model=model):
        got = np.array([[[fn(tab, border, *q[y, x], *q[0, 0], *q[0, 1], *q[1, 0]) for x in range(2)]
                         for y in range(2)] for q in quads], dtype=want.dtype)
        assert got.tobytes() == want.tobytes(), (fmt, kind, profile, tex.sampler)


def test_large_frames_recycle_outputs_only_when_unreferenced() -> None:
    text = "ps.1.4\ndef c0, 0.5, 0.5, 0.5, 0.5\ntexcrd r1.rgb, t0\nmov r0.rgb, r1\n+mov r0.a, c0\n"
    rng = np.random.default_rng(3)
    side = 256  # RECYCLE_PIXELS
    inputs = {"t0": rng.uniform(-0.5, 1.5, (side, side, 4))}
    first = ps14.run(text, inputs, engine="compiled", profile="ideal")
    kept = first.color.copy(), first.raw["r0"].copy()
    second = ps14.run(text, {"t0": inputs["t0"][::-1].copy()}, engine="compiled", profile="ideal")
    assert second.color is not first.color and np.array_equal(first.color, kept[0])
    assert np.array_equal(first.raw["r0"], kept[1])
    r0 = second.raw["r0"]
    del second
    third = ps14.run(text, inputs, engine="compiled", profile="ideal")  # r0's base is still referenced
    assert not np.shares_memory(third.raw["r0"], r0)
    assert third.same_bits(first) and third.same_bits(ps14.run(text, inputs, engine="numpy", profile="ideal"))


def test_bands_cover_every_row_once_and_failures_reach_the_caller() -> None:
    seen: list[tuple[int, int]] = []
    lock = threading.Lock()

    def fake(tag: str, start: int, stop: int) -> None:
        assert tag == "args"
        with lock:
            seen.append((start, stop))

    for rows, per_row, threads in ((37, 1000, 3), (5, 10_000, 8), (37, 10, 3), (1, 10**6, 2)):
        seen.clear()
        compiled.run_bands(fake, ("args",), rows, per_row, threads)
        covered = sorted(y for a, b in seen for y in range(a, b))
        assert covered == list(range(rows))
        small = rows * per_row < compiled.PARALLEL_PIXELS or rows == 1
        assert (len(seen) == 1) == small  # a small frame is one call on this thread

    def broken(start: int, stop: int) -> None:
        if start > 0:
            raise FloatingPointError("band failed")

    with pytest.raises(FloatingPointError, match="band failed"):
        compiled.run_bands(broken, (), 64, 1000, 2)


def test_thread_counts_change_nothing_and_leave_no_threads() -> None:
    """Kernels run on threads only while a frame runs: afterwards the process has the OS threads it
    had (numba's parallel pool would stay, and keep the numpy engine from forking)."""
    from ps14.engines import forking
    from ps14.engines.kernel_settings import KernelSettings

    inputs, tex = _small_fused(np.random.default_rng(5), (96, 200))
    job = machine.prepare(SMALL_FUSED, inputs, {"c0": (0.5, 0.25, 1, 1)}, tex, None, "r200")
    assert compiled.fusable(job) and 96 * 200 >= compiled.PARALLEL_PIXELS
    compiled.execute(job, settings=KernelSettings(threads=1))  # compiled (or loaded) before counting
    before = forking.os_threads()
    assert before is not None
    outs = [compiled.execute(job, settings=KernelSettings(threads=n)) for n in (1, 2, 3)]
    # No thread of the bands is left behind. A joined thread's OS thread ends a moment after join
    # returns; a thread an earlier test left (a progress bar's ticker) may end meanwhile, so the
    # count may also drop below what it was.
    for _ in range(100):
        if (forking.os_threads() or 0) <= before:
            break
        time.sleep(0.01)
    assert (forking.os_threads() or 0) <= before
    for out in outs[1:]:
        assert np.array_equal(out.rgba8, outs[0].rgba8) and np.array_equal(out.r, outs[0].r)
    for bad in (0, -1, 1.5, True, "2"):
        with pytest.raises(ps14.PS14Error, match="threads="):
            KernelSettings(threads=bad)  # type: ignore[arg-type]
