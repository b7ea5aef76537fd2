"""Diffuse cube-map builders against the closed-form cases and figures of spec/cubemaps.md.

Sections referred to: 0 (anchors), 2 (E/pi), 5.1 (SH), 8.1-8.5 (closed forms), 9 (accuracy).
Every tolerance below is either exact arithmetic (float32 rounding) or a measured figure with a
small margin; the measured value is written next to it.
"""

from __future__ import annotations

import contextlib
import math
from pathlib import Path

import numpy as np
import pytest

from ps14.cubemaps import (
    METHODS,
    SH_COSINE_FACTORS,
    DirectionalLight,
    PointLight,
    diffuse_from_lights,
    diffuse_from_probe_brute,
    diffuse_from_probe_sh,
    downsample_cube,
    irradiance_sh,
    probe_method,
    project_sh,
    reflection_from_lights,
    sh_basis,
    sh_from_lights,
    sh_index,
    sh_window,
)
from ps14.diagnostics import InputError
from ps14.textures.cubegeom import texel_directions, texel_solid_angles
from ps14.textures.layouts import latlong_directions, latlong_solid_angles
from tests.conftest import SHARED, missing_shared


def _hemisphere_sky(n: int) -> np.ndarray:
    """Cube faces with L = 1 for z > 0, else 0 (section 8.4); exact on texels for even n."""
    d = texel_directions(n)
    return np.repeat((d[..., 2] > 0)[..., None], 3, axis=-1).astype(np.float64)


def _single_texel_probe(m: int, face: int, row: int, col: int) -> tuple[np.ndarray, np.ndarray]:
    """A cube with one texel of radiance pi / Omega: the probe equivalent of a unit directional light.

    Returns the faces and the unit direction towards the texel (section 2: texel j acts as a light
    of colour L_j Omega_j / pi = 1).
    """
    faces = np.zeros((6, m, m, 3))
    faces[face, row, col] = math.pi / texel_solid_angles(m)[face, row, col]
    return faces, texel_directions(m)[face, row, col]


# ------------------------------------------------------------------------------------- geometry


@pytest.mark.parametrize("n", [1, 2, 7, 32, 128])
def test_solid_angles_sum_to_4pi(n: int) -> None:
    assert abs(texel_solid_angles(n).sum() - 4 * math.pi) < 1e-12  # section 8.5: 1e-14 relative


def test_solid_angle_centre_and_corner_at_32() -> None:
    om = texel_solid_angles(32)[0]
    centre, corner = om[15, 15], om[0, 0]
    assert centre == pytest.approx(3.891e-3, rel=2e-4)  # section 0
    assert corner == pytest.approx(8.007e-4, rel=2e-4)
    assert corner / centre == pytest.approx(0.206, abs=5e-4)


def test_latlong_convention_and_solid_angles() -> None:
    h, w = 64, 128
    d = latlong_directions(w, h)  # layouts' argument order: width first
    assert np.allclose(np.linalg.norm(d, axis=-1), 1.0)
    # Top row looks up; the centre column (between pixels w/2-1 and w/2) along +Z; u = 3/4 along +X.
    assert d[0, 0, 1] > 0.999
    mid = (d[h // 2, w // 2] + d[h // 2 - 1, w // 2 - 1]) / 2
    assert np.allclose(mid / np.linalg.norm(mid), (0, 0, 1), atol=1e-12)
    x = (d[h // 2, 3 * w // 4] + d[h // 2 - 1, 3 * w // 4 - 1]) / 2
    assert np.allclose(x / np.linalg.norm(x), (1, 0, 0), atol=1e-12)
    om = latlong_solid_angles(w, h)
    assert abs(om.sum() - 4 * math.pi) < 1e-12
    assert om[0, 0] == pytest.approx((1 - math.cos(math.pi / h)) * 2 * math.pi / w, rel=1e-12)


# ------------------------------------------------------------------------------------- SH basis


def test_sh_basis_is_orthonormal() -> None:
    d = texel_directions(128).reshape(-1, 3)
    om = texel_solid_angles(128).reshape(-1)
    y = sh_basis(d, 5)
    gram = (y * om[:, None]).T @ y
    assert np.abs(gram - np.eye(25)).max() < 5e-5  # measured 3.6e-5: O(h^2) quadrature at 128^2


def test_sh_sign_convention_is_ramamoorthi_hanrahan() -> None:
    # R&H positive signs, no Condon-Shortley phase (section 5.1).
    y = sh_basis(np.array([0.0, 1.0, 0.0]), 3)
    assert y[sh_index(1, -1)] == pytest.approx(0.488603, abs=1e-6)
    xz = np.array([1.0, 0.0, 1.0]) / math.sqrt(2.0)
    assert sh_basis(xz, 3)[sh_index(2, 1)] == pytest.approx(1.092548 / 2, abs=1e-6)
    assert sh_basis(np.array([1.0, 0.0, 0.0]), 3)[sh_index(1, 1)] == pytest.approx(0.488603, abs=1e-6)


def test_sh9_matches_rh_equation_13() -> None:
    c1, c2, c3, c4, c5 = 0.429043, 0.511664, 0.743125, 0.886227, 0.247708  # section 0
    rng = np.random.default_rng(1)
    coeffs = rng.normal(size=(9, 1))
    n = rng.normal(size=(50, 3))
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    x, y, z = n.T
    L = coeffs[:, 0]  # noqa: N806
    e = (c1 * L[8] * (x * x - y * y) + c3 * L[6] * z * z + c4 * L[0] - c5 * L[6]
         + 2 * c1 * (L[4] * x * y + L[7] * x * z + L[5] * y * z)
         + 2 * c2 * (L[3] * x + L[1] * y + L[2] * z))
    assert np.allclose(irradiance_sh(coeffs, n)[:, 0], e / math.pi, atol=2e-6)  # 6-digit constants


def test_cosine_factors() -> None:
    assert SH_COSINE_FACTORS == pytest.approx((math.pi, 2 * math.pi / 3, math.pi / 4, 0.0, -math.pi / 24))


# ------------------------------------------------------------------------------- white furnace


def test_white_furnace_sh_coefficients() -> None:
    c = project_sh(np.ones((6, 16, 16, 3)), 3)
    assert np.allclose(c[0], 2 * math.sqrt(math.pi), rtol=1e-13)  # R&H normalisation, section 8.1
    # Bands 1-2 vanish exactly on a cube by symmetry (sum z^2 Omega = 4 pi / 3).
    assert np.abs(c[1:]).max() < 1e-13


@pytest.mark.parametrize("order,tol", [(3, 1e-12), (5, 2e-5)])
def test_white_furnace_sh(order: int, tol: float) -> None:
    faces = np.ones((6, 64, 64, 3))
    e = irradiance_sh(project_sh(faces, order), texel_directions(8))
    # SH9 exact; SH25 keeps band 4's quadrature residue (measured 1.2e-5 at 64^2, O(h^2)).
    assert np.abs(e - 1).max() < tol
    out = METHODS["sh9" if order == 3 else "sh25"](faces, 8)
    assert out.dtype == np.float32 and out.shape == (6, 8, 8, 3)
    assert np.abs(out - 1).max() < tol + 1e-6


def test_white_furnace_brute() -> None:
    faces = np.ones((6, 64, 64, 3))
    plain = diffuse_from_probe_brute(faces, 8)
    # The plain Riemann sum of max(0, n.w) Omega / pi: measured 1 - 1.57e-5 at 64^2 input (O(h^2)).
    assert np.abs(plain - 1).max() < 2e-5
    assert np.abs(diffuse_from_probe_brute(faces, 8, normalize=True) - 1).max() < 1e-6
    # Lat-long input: band 2 does not vanish exactly under the midpoint rule in latitude, O(h^2):
    # measured 4.8e-4 at 32x64, 7.5e-6 at 256x512.
    ll = irradiance_sh(project_sh(np.ones((256, 512, 3))), texel_directions(8))
    assert np.abs(ll - 1).max() < 8e-6


# ---------------------------------------------------------------------------- directional light


def test_single_directional_light_exact_at_texel_centres() -> None:
    direction = (0.3, -0.5, -0.8)  # the way the light travels (D3DLIGHT9)
    colour = (0.9, 0.6, 0.25)
    ambient = (0.05, 0.1, 0.0)
    out = diffuse_from_lights([DirectionalLight(direction, colour)], ambient=ambient, size=32)
    assert out.dtype == np.float32 and out.shape == (6, 32, 32, 3)
    l_vec = -np.asarray(direction) / np.linalg.norm(direction)
    cos = np.maximum(texel_directions(32) @ l_vec, 0.0)[..., None]
    expect = np.asarray(ambient) + cos * np.asarray(colour)
    assert np.abs(out - expect).max() < 1e-6  # float32 rounding only (section 8.2)


def test_light_travelling_down_lights_the_top_face() -> None:
    out = diffuse_from_lights(DirectionalLight((0, -1, 0), (1, 1, 1)), size=4)
    assert out[2].min() > 0.5 and out[3].max() == 0.0  # +Y face lit, -Y face dark


def test_point_light_attenuation_and_range() -> None:
    centre = (1.0, 2.0, 3.0)
    pl = PointLight(position=(1.0, 2.0, 13.0), color=(0.6, 0.6, 0.6), attenuation=(1.0, 0.1, 0.01))
    out = diffuse_from_lights([pl], size=8, center=centre)
    ref = diffuse_from_lights([DirectionalLight((0, 0, -1), (0.2, 0.2, 0.2))], size=8)  # 0.6 / (1+1+1)
    assert np.abs(out - ref).max() < 1e-7
    far = PointLight(position=(1.0, 2.0, 13.0), range=9.99)
    dark = diffuse_from_lights([far], ambient=(0.1, 0.1, 0.1), size=4, center=centre)
    assert np.all(dark == np.float32(0.1))


def test_many_lights_chunked_equals_direct_sum() -> None:
    rng = np.random.default_rng(7)
    dirs = rng.normal(size=(3000, 3))
    cols = rng.uniform(0, 1e-3, size=(3000, 3))
    out = diffuse_from_lights([DirectionalLight(tuple(d), tuple(c)) for d, c in zip(dirs, cols, strict=True)],
                              size=16)
    lv = -dirs / np.linalg.norm(dirs, axis=1, keepdims=True)
    expect = np.maximum(texel_directions(16).reshape(-1, 3) @ lv.T, 0) @ cols
    assert np.abs(out.reshape(-1, 3) - expect).max() < 1e-6
    empty = diffuse_from_lights([], ambient=(0.25, 0.5, 1.0), size=2)
    assert empty.reshape(-1, 3).tolist() == [[0.25, 0.5, 1.0]] * 24


def test_reflection_map_lobe() -> None:
    light = DirectionalLight((-1, -2, -3), (1.0, 0.5, 0.25))
    refl = reflection_from_lights([light], size=16, exponent=20.0)
    l_vec = np.array([1.0, 2.0, 3.0]) / math.sqrt(14.0)
    expect = np.maximum(texel_directions(16) @ l_vec, 0)[..., None] ** 20 * np.array([1.0, 0.5, 0.25])
    assert np.abs(refl - expect).max() < 1e-6
    face, row, col = np.unravel_index(np.argmax(refl[..., 0]), refl.shape[:3])
    assert face == 4  # the highlight sits on +Z, the major axis of l = (1, 2, 3)
    assert np.array_equal(reflection_from_lights([light], size=8, exponent=1.0),
                          diffuse_from_lights([light], size=8))


# ------------------------------------------------------------------------- hardware accumulation


def _sequential_hardware(lights: list[DirectionalLight], ambient: tuple[float, float, float],
                         n: int) -> np.ndarray:
    """The 8-bit model of lights.py written literally: one rounded pass, one saturating add per light."""
    acc = np.minimum(np.floor(np.asarray(ambient) * 255 + 0.5), 255).astype(np.int64)
    acc = np.broadcast_to(acc, (6, n, n, 3)).copy()
    d = texel_directions(n)
    for light in lights:
        lv, col = light.at()
        p = np.minimum(np.floor(np.maximum(d @ lv, 0)[..., None] * (255.0 * col) + 0.5), 255).astype(np.int64)
        acc = np.minimum(acc + p, 255)
    return acc.astype(np.uint8)


def test_hardware_saturates_at_255() -> None:
    lights = [DirectionalLight((0, 0, -1), (0.3, 0.3, 0.3))] * 5  # five lights of 0.3 on face +Z
    hw = diffuse_from_lights(lights, size=32, accumulate="hardware")
    fl = diffuse_from_lights(lights, size=32)
    assert hw.dtype == np.uint8
    # Face centre: each pass round(255 * 0.3 * 0.99902) = 76, 5 * 76 = 380 -> clamped to 255.
    assert hw[4, 15, 15, 0] == 255 and fl[4, 15, 15, 0] == pytest.approx(1.5 * 0.99902, abs=1e-5)
    cos = np.maximum(texel_directions(32)[..., 2], 0)
    passes = np.floor(255 * 0.3 * cos + 0.5)
    expect = np.minimum(5 * passes, 255)
    assert np.array_equal(hw[..., 0], expect.astype(np.uint8))
    assert (expect == 255).sum() > 0 and ((expect > 0) & (expect < 255)).sum() > 0  # both regimes seen
    assert np.array_equal(hw, _sequential_hardware(lights, (0, 0, 0), 32))
    # Ambient alone above 1 saturates too; 0.5 rounds half up to 128.
    amb = diffuse_from_lights([], ambient=(1.5, 0.5, 0.0), size=2, accumulate="hardware")
    assert amb.reshape(-1, 3).tolist() == [[255, 128, 0]] * 24


def test_hardware_rounds_each_pass() -> None:
    # Three lights aimed straight at one texel, each worth 10.4 LSB there: per-pass rounding gives
    # 3 * 10 = 30, while rounding the float sum 31.2 would give 31 (section "What the chapter says").
    n = 8
    w = texel_directions(n)[4, 3, 5]
    lights = [DirectionalLight(tuple(-w), (10.4 / 255, 10.4 / 255, 10.4 / 255))] * 3
    hw = diffuse_from_lights(lights, size=n, accumulate="hardware")
    fl = diffuse_from_lights(lights, size=n)
    assert hw[4, 3, 5, 0] == 30
    assert int(np.floor(fl[4, 3, 5, 0] * 255 + 0.5)) == 31
    assert np.array_equal(hw, _sequential_hardware(lights, (0, 0, 0), n))


def test_hardware_model_matches_sequential_blending() -> None:
    rng = np.random.default_rng(3)
    lights = [DirectionalLight(tuple(rng.normal(size=3)), tuple(rng.uniform(0, 0.4, 3))) for _ in range(40)]
    hw = diffuse_from_lights(lights, ambient=(0.1, 0.2, 0.05), size=8, accumulate="hardware")
    assert np.array_equal(hw, _sequential_hardware(lights, (0.1, 0.2, 0.05), 8))
    refl = reflection_from_lights(lights[:3], size=8, exponent=4, accumulate="hardware")
    assert refl.dtype == np.uint8


# ------------------------------------------------------------------------------- hemisphere sky


@pytest.mark.parametrize("n_in,figure", [(16, 7.3e-4), (32, 1.8e-4), (64, 4.6e-5)])
def test_hemisphere_sky_brute_quadrature(n_in: int, figure: float) -> None:
    exact = (1 + texel_directions(8)[..., 2])[..., None] / 2
    err = np.abs(diffuse_from_probe_brute(_hemisphere_sky(n_in), 8) - exact).max()
    # Section 8.4 figures, reproduced: measured 7.34e-4, 1.83e-4, 4.59e-5.
    assert 0.95 * figure < err < 1.03 * figure


def test_hemisphere_sky_sh9_exact() -> None:
    exact = (1 + texel_directions(8)[..., 2])[..., None] / 2
    cube = irradiance_sh(project_sh(_hemisphere_sky(256), 3), texel_directions(8))
    assert np.abs(cube - exact).max() < 3e-6  # measured 2.46e-6 (quadrature of the projection, O(h^2))
    d = latlong_directions(1024, 512)
    ll = np.repeat((d[..., 2] > 0)[..., None], 3, axis=-1).astype(np.float64)
    assert np.abs(irradiance_sh(project_sh(ll, 3), texel_directions(8)) - exact).max() < 1.5e-6  # 9.4e-7


# ------------------------------------------------------------------- SH of a directional light


def _fine_dirs() -> tuple[np.ndarray, np.ndarray]:
    return texel_directions(96).reshape(-1, 3), texel_solid_angles(96).reshape(-1)


def test_sh9_single_light_error_figures() -> None:
    l_vec = np.array([0.3, 0.5, 0.8]) / np.linalg.norm([0.3, 0.5, 0.8])
    coeffs = sh_from_lights([DirectionalLight(tuple(-l_vec), (1, 1, 1))], order=3)
    d, om = _fine_dirs()
    e = irradiance_sh(coeffs, d)[:, 0]
    err = e - np.maximum(d @ l_vec, 0)
    # Sections 0/5.1: max 3/32 at the terminator, mean 0.031, peak 17/16, min -19/480 = -0.0396.
    assert np.abs(err).max() == pytest.approx(3 / 32, abs=1e-3)  # measured 0.09352 on the 96^2 texels
    assert (np.abs(err) * om).sum() / (4 * math.pi) == pytest.approx(0.031, abs=5e-4)  # measured 0.03067
    assert e.min() == pytest.approx(-19 / 480, abs=1e-5)
    assert irradiance_sh(coeffs, l_vec)[0] == pytest.approx(17 / 16, abs=1e-12)
    perp = np.cross(l_vec, [1.0, 0.0, 0.0])
    assert irradiance_sh(coeffs, perp)[0] == pytest.approx(3 / 32, abs=1e-12)


def test_sh25_single_light_error_figures() -> None:
    l_vec = np.array([-0.6, 0.2, 0.5]) / np.linalg.norm([-0.6, 0.2, 0.5])
    coeffs = sh_from_lights([DirectionalLight(tuple(-l_vec), (1, 1, 1))], order=5)
    d, om = _fine_dirs()
    e = irradiance_sh(coeffs, d)[:, 0]
    err = e - np.maximum(d @ l_vec, 0)
    assert np.abs(err).max() == pytest.approx(0.059, abs=1e-3)  # measured 0.0584 (section 0: 0.059)
    assert (np.abs(err) * om).sum() / (4 * math.pi) == pytest.approx(0.015, abs=5e-4)  # measured 0.0148
    assert irradiance_sh(coeffs, l_vec)[0] == pytest.approx(31 / 32, abs=1e-12)


def test_single_texel_sun_sh_and_brute() -> None:
    # A single bright texel in a fine cube is a directional light sampled exactly at its centre,
    # so SH9 of it reproduces the analytic delta figures and brute force reproduces Brennan's map.
    faces, w = _single_texel_probe(64, 0, 20, 41)
    out_sh = diffuse_from_probe_sh(faces, 32, order=3)
    analytic = irradiance_sh(sh_from_lights([DirectionalLight(tuple(-w), (1, 1, 1))]), texel_directions(32))
    assert np.abs(out_sh - analytic).max() < 1e-6
    exact = np.maximum(texel_directions(32) @ w, 0)[..., None]
    assert np.abs(out_sh - exact).max() == pytest.approx(0.0935, abs=2e-3)
    brute = diffuse_from_probe_brute(faces, 32)
    lights = diffuse_from_lights([DirectionalLight(tuple(-w), (1, 1, 1))], size=32)
    assert np.abs(brute - lights).max() < 1e-6


@pytest.mark.parametrize("order", [3, 5])
@pytest.mark.parametrize("window", ["hann", "lanczos", "sinc4"])
def test_windowing_reduces_negative_lobe(order: int, window: str) -> None:
    coeffs = sh_from_lights([DirectionalLight((0, 0, -1), (1, 1, 1))], order=order)
    d, _ = _fine_dirs()
    plain = irradiance_sh(coeffs, d)[:, 0].min()   # -0.0396 (sh9), -0.0312 (sh25)
    windowed = irradiance_sh(coeffs, d, window=window)[:, 0].min()  # type: ignore[arg-type]
    assert plain < 0 and plain + 0.005 < windowed  # measured: sh9 -0.019..-0.027, sh25 -0.011..-0.022
    assert np.array_equal(sh_window(order), np.ones(order))
    assert sh_window(order, window)[0] == 1.0  # type: ignore[arg-type]


def test_window_values() -> None:
    assert np.allclose(sh_window(3, "hann", 4), [1.0, (1 + math.cos(math.pi / 4)) / 2, 0.5])
    assert np.allclose(sh_window(3, "lanczos", 2), [1.0, 2 / math.pi, 0.0])
    assert np.allclose(sh_window(3, "sinc4", 3), [1.0, (math.sin(math.pi / 3) * 3 / math.pi) ** 4,
                                                  (math.sin(2 * math.pi / 3) * 3 / (2 * math.pi)) ** 4])


def test_sh_from_lights_ambient_and_lights_linear() -> None:
    # Section 8.3: ambient adds a constant, SH errors scale with the lights only.
    light = DirectionalLight((1, -1, 0.5), (0.5, 0.25, 1.0))
    d = texel_directions(8)
    both = irradiance_sh(sh_from_lights([light], ambient=(0.2, 0.3, 0.4)), d)
    alone = irradiance_sh(sh_from_lights([light]), d)
    assert np.allclose(both - alone, [0.2, 0.3, 0.4], atol=1e-14)


def test_blocking_does_not_change_results(monkeypatch: pytest.MonkeyPatch) -> None:
    import ps14.cubemaps.convolve as convolve
    import ps14.cubemaps.lights as lights_mod

    rng = np.random.default_rng(4)
    faces = rng.uniform(0, 1, (6, 8, 8, 3))
    lights = [DirectionalLight(tuple(rng.normal(size=3)), tuple(rng.uniform(0, 0.3, 3))) for _ in range(30)]
    ref = (diffuse_from_probe_brute(faces, 5), diffuse_from_lights(lights, size=5),
           diffuse_from_lights(lights, size=5, accumulate="hardware"))
    monkeypatch.setattr(convolve, "_BLOCK_ROWS", 7)
    monkeypatch.setattr(convolve, "_BLOCK_COLS", 50)
    monkeypatch.setattr(lights_mod, "_BLOCK_ROWS", 11)
    monkeypatch.setattr(lights_mod, "_BLOCK_ELEMENTS", 40)
    assert np.abs(diffuse_from_probe_brute(faces, 5) - ref[0]).max() < 1e-6
    assert np.abs(diffuse_from_lights(lights, size=5) - ref[1]).max() < 1e-6
    assert np.array_equal(diffuse_from_lights(lights, size=5, accumulate="hardware"), ref[2])


def test_brute_progress_bar(capsys: pytest.CaptureFixture[str]) -> None:
    faces = np.random.default_rng(2).uniform(0, 1, (6, 8, 8, 3))
    with_bar = diffuse_from_probe_brute(faces, 4, progress=True)
    assert "cosine convolution" in capsys.readouterr().err
    assert np.array_equal(with_bar, diffuse_from_probe_brute(faces, 4))


# --------------------------------------------------------------------------------- downsampling


def test_downsample_preserves_flux() -> None:
    rng = np.random.default_rng(5)
    faces = rng.uniform(0, 2, size=(6, 32, 32, 3))
    small = downsample_cube(faces, 8)
    flux = (faces * texel_solid_angles(32)[..., None]).sum(axis=(0, 1, 2))
    assert np.allclose((small * texel_solid_angles(8)[..., None]).sum(axis=(0, 1, 2)), flux, rtol=1e-12)
    assert np.allclose(downsample_cube(np.ones((6, 16, 16, 3)), 4), 1.0, rtol=1e-14)


# ---------------------------------------------------------------------------------- bad input


def test_bad_lights() -> None:
    with pytest.raises(InputError, match="missing"):
        DirectionalLight(None)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="zero vector"):
        DirectionalLight((0, 0, 0))
    with pytest.raises(InputError, match="non-finite"):
        DirectionalLight((math.nan, 0, 1))
    with pytest.raises(InputError, match=">= 0"):
        DirectionalLight((0, 0, 1), (1, -0.1, 0))
    with pytest.raises(InputError, match="3 components"):
        DirectionalLight((0, 1))  # type: ignore[arg-type]
    with pytest.raises(InputError, match="all zero"):
        PointLight((0, 0, 1), attenuation=(0, 0, 0))
    with pytest.raises(InputError, match="range"):
        PointLight((0, 0, 1), range=0)
    with pytest.raises(InputError, match="centre"):
        diffuse_from_lights([PointLight((1, 1, 1))], center=(1, 1, 1))
    with pytest.raises(InputError, match="not a DirectionalLight"):
        diffuse_from_lights([(0, 0, 1)])  # type: ignore[list-item]
    with pytest.raises(InputError, match="accumulate"):
        diffuse_from_lights([], accumulate="fixed")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="exponent"):
        reflection_from_lights([], exponent=0)


@pytest.mark.parametrize("size", [0, -3, 2.5, True, "32"])
def test_bad_size(size: object) -> None:
    with pytest.raises(InputError, match="size"):
        diffuse_from_lights([], size=size)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="size"):
        diffuse_from_probe_sh(np.ones((6, 4, 4, 3)), size=size)  # type: ignore[arg-type]


def test_bad_probes() -> None:
    faces = np.ones((6, 4, 4, 3))
    faces[1, 2, 3, 0] = math.nan
    faces[2, 0, 0, 1] = math.inf
    faces[3, 1, 1] = math.nan
    with pytest.raises(InputError, match="3 texel"):
        diffuse_from_probe_brute(faces, 4)
    neg = np.ones((6, 4, 4, 3))
    neg[0, 0, :2, 2] = -0.5
    with pytest.raises(InputError, match="2 texel.*negative"):
        project_sh(neg)
    assert np.isfinite(project_sh(neg, negative="clamp")).all()
    for shape in [(6, 4, 5, 3), (5, 4, 4, 3), (10, 10, 3), (6, 4, 4, 2), (6, 4, 4)]:
        with pytest.raises(InputError, match="shape"):
            diffuse_from_probe_sh(np.ones(shape))
    with pytest.raises(InputError, match="multiple"):
        downsample_cube(np.ones((6, 6, 6, 3)), 4)
    with pytest.raises(InputError, match="order"):
        project_sh(np.ones((6, 4, 4, 3)), order=6)
    with pytest.raises(InputError, match="window"):
        diffuse_from_probe_sh(np.ones((6, 4, 4, 3)), window="gauss")  # type: ignore[arg-type]
    assert diffuse_from_probe_sh(np.ones((6, 4, 4, 4)), 2).shape == (6, 2, 2, 3)  # alpha ignored


def test_method_table() -> None:
    assert set(METHODS) == {"brute", "sh9", "sh25"}
    assert probe_method("SH25") is METHODS["sh25"]
    with pytest.raises(InputError, match="brute, sh9, sh25"):
        probe_method("sh16")
    furnace = np.ones((6, 8, 8, 3))
    for name in METHODS:
        assert np.abs(probe_method(name)(furnace, 4) - 1).max() < 5e-3


# --------------------------------------------------------------------------------- real probes


PROBES = sorted((SHARED / "data" / "probes").glob("*.exr"))


def _latlong_to_cube(img: np.ndarray, m: int) -> np.ndarray:
    """Bilinear lat-long -> cube faces in the sh.py lat-long convention (wraps in x, clamps in y)."""
    h, w = img.shape[:2]
    d = texel_directions(m)
    phi = np.arctan2(d[..., 0], d[..., 2])
    lat = np.arcsin(np.clip(d[..., 1], -1, 1))
    px = (phi + math.pi) / (2 * math.pi) * w - 0.5
    py = (math.pi / 2 - lat) / math.pi * h - 0.5
    x0, y0 = np.floor(px).astype(int), np.floor(py).astype(int)
    fx, fy = (px - x0)[..., None], (py - y0)[..., None]

    def at(y: np.ndarray, x: np.ndarray) -> np.ndarray:
        return img[np.clip(y, 0, h - 1), x % w]

    top = (1 - fx) * at(y0, x0) + fx * at(y0, x0 + 1)
    bottom = (1 - fx) * at(y0 + 1, x0) + fx * at(y0 + 1, x0 + 1)
    return (1 - fy) * top + fy * bottom


# Measured (this code, 256^2 bilinear -> 64^2 solid-angle box -> brute force into 16^2), as
# fractions of the brute-force peak: (sh9 max, sh9 mean, sh25 max, sh25 mean).
MEASURED = {
    "city": (0.0420, 0.0134, 0.0230, 0.0056),
    "courtyard": (0.0427, 0.0145, 0.0121, 0.0035),
    "interior": (0.0489, 0.0112, 0.0294, 0.0056),
    "studio": (0.1447, 0.0399, 0.0814, 0.0164),
    "sunrise": (0.0739, 0.0205, 0.0432, 0.0094),
}


@pytest.mark.skipif(not PROBES, reason=missing_shared("data", "probes", "*.exr"))
@pytest.mark.parametrize("path", PROBES, ids=lambda p: p.stem)
def test_real_probe_sh_against_brute(path: Path) -> None:
    oiio = pytest.importorskip("OpenImageIO")
    img = np.asarray(oiio.ImageBuf(str(path)).get_pixels(oiio.FLOAT), dtype=np.float64)[..., :3]
    with pytest.raises(InputError, match="negative") if (img < 0).any() else contextlib.nullcontext():
        project_sh(img)  # DWAB leaves tiny negatives in most of these files
    img = np.maximum(img, 0.0)
    cube = downsample_cube(_latlong_to_cube(img, 256), 64)
    ref = diffuse_from_probe_brute(cube, 16).astype(np.float64)
    peak = ref.max()
    got = []
    for order in (3, 5):
        err = np.abs(diffuse_from_probe_sh(cube, 16, order=order) - ref)
        got += [err.max() / peak, err.mean() / peak]
    want = MEASURED.get(path.stem)
    if want is not None:
        assert np.allclose(got, want, rtol=0.03, atol=2e-4), got
    # Shape of the result whatever the probe: sh25 beats sh9; errors stay in the section 0/9 ranges
    # (the 9 % single-light bound can be exceeded by probes with several concentrated lights, as
    # "studio" shows: 95 % of its flux is in 1 % of its texels, on opposite sides).
    assert got[2] < got[0] and got[3] < got[1]
    assert got[0] < 0.16 and got[1] < 0.045 and got[2] < 0.09
    # The lat-long path (exact lat-long solid angles) agrees with the resampled cube.
    ll = diffuse_from_probe_sh(img, 16, order=3)
    assert np.abs(ll - diffuse_from_probe_sh(cube, 16, order=3)).max() / peak < 0.025  # measured <= 0.0202
