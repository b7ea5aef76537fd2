"""Scene model: camera and pixel centres, object intersections and tangent frames, maps, inputs,
ground truth, inputs files. References: spec/ps14.md 9.2 (pixel centres); D3DX LookAtLH /
PerspectiveFovLH formulas (in ps14/scenes/camera.py)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Literal

import numpy as np
import pytest

import ps14
from ps14.cubemaps import DirectionalLight
from ps14.diagnostics import InputError
from ps14.scenes import (
    Camera,
    ChapterScene,
    Quad,
    Sphere,
    Torus,
    chapter_textures,
    decode_normals,
    ground_truth,
    load_inputs,
    load_map,
    normal_map,
    save_inputs,
    scene_inputs,
)
from ps14.scenes.maps import PanelPattern, base_map, pattern_fields

PROGRAMS = Path(__file__).resolve().parent.parent / "programs"
#: One 8-bit step of a decoded normal-map channel (v / 255 * 2 - 1), the precision of a texel.
TEXEL_STEP = 2.0 / 255.0


def _unit(v: np.ndarray) -> np.ndarray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


# -- camera --------------------------------------------------------------------------------------

class TestCamera:
    def test_d3d9_pixel_zero_is_ndc_corner(self) -> None:
        r = Camera().rays(64, 48)
        assert tuple(r.ndc[0, 0]) == (-1.0, 1.0)
        assert tuple(r.screen[0, 0]) == (0.0, 0.0)
        # Pixel (x, y) at NDC (2x/W - 1, 1 - 2y/H) exactly.
        assert r.ndc[5, 7, 0] == 2 * 7 / 64 - 1 and r.ndc[5, 7, 1] == 1 - 2 * 5 / 48

    def test_d3d10_centres_are_half_a_pixel_in(self) -> None:
        r = Camera(pixel_centres="d3d10").rays(64, 48)
        np.testing.assert_allclose(r.ndc[0, 0], (-1 + 1 / 64, 1 - 1 / 48), rtol=0, atol=1e-15)
        np.testing.assert_allclose(r.ndc[-1, -1], (1 - 1 / 64, -1 + 1 / 48), rtol=0, atol=1e-15)

    def test_centre_ray_is_view_direction(self) -> None:
        cam = Camera(eye=(1.0, 2.0, -3.0), target=(0.5, 0.0, 1.0), up=(0.0, 1.0, 0.0))
        r = cam.rays(32, 24)
        view = _unit(np.subtract(cam.target, cam.eye))
        np.testing.assert_allclose(r.directions[12, 16], view, atol=1e-15)

    def test_rays_reproject_through_their_pixel(self) -> None:
        # A point along each ray, through D3DX's V and P, lands at that pixel's NDC.
        cam = Camera(eye=(0.3, 1.0, -2.5), target=(0.0, 0.2, 0.0), fov_y=55.0)
        r = cam.rays(20, 10)
        p = r.origin + 3.0 * r.directions
        hom = np.concatenate([p, np.ones((*p.shape[:2], 1))], axis=-1)
        clip = hom @ cam.view() @ cam.projection(20 / 10)
        ndc = clip[..., :2] / clip[..., 3:4]
        np.testing.assert_allclose(ndc, r.ndc, atol=1e-12)
        z = clip[..., 2] / clip[..., 3]
        assert np.all((z > 0) & (z < 1))

    def test_left_handed_axes(self) -> None:
        right, up, fwd = Camera().axes()  # eye at -z looking +z: x right, y up
        np.testing.assert_allclose(right, (1, 0, 0))
        np.testing.assert_allclose(up, (0, 1, 0))
        np.testing.assert_allclose(fwd, (0, 0, 1))

    @pytest.mark.parametrize("kwargs", [{"target": (0.0, 0.0, -3.2)}, {"up": (0.0, 0.0, 1.0)},
                                        {"fov_y": 180.0}, {"near": 0.0}, {"pixel_centres": "gl"}])
    def test_bad_camera(self, kwargs: dict[str, object]) -> None:
        with pytest.raises(InputError):
            Camera(**kwargs)  # type: ignore[arg-type]


# -- objects -------------------------------------------------------------------------------------

OBJECTS = [Sphere(), Sphere(center=(0.2, -0.1, 0.5), radius=0.8), Torus(), Torus(axis=(1.0, 0.2, 0.0)), Quad()]


@pytest.mark.parametrize("obj", OBJECTS, ids=lambda o: repr(o)[:40])
class TestObjects:
    def test_on_surface_with_orthonormal_outward_frame(self, obj: Sphere | Torus | Quad) -> None:
        cam = Camera()
        rays = cam.rays(48, 40)
        hit = obj.intersect(rays)
        m = hit.mask
        assert m.sum() > 200
        assert np.all(np.abs(obj.implicit(hit.position[m], cam)) < 1e-9)
        n, t, b = hit.normal[m], hit.tangent[m], hit.bitangent[m]
        for v in (n, t, b):
            np.testing.assert_allclose(np.linalg.norm(v, axis=-1), 1.0, atol=1e-12)
        for a, c in ((n, t), (n, b), (t, b)):
            assert np.abs(np.einsum("pi,pi->p", a, c)).max() < 1e-12
        np.testing.assert_allclose(np.cross(t, b), n, atol=1e-12)  # not mirrored
        # Outward and facing the eye (first hits from outside).
        assert np.all(np.einsum("pi,pi->p", n, rays.directions[m]) < 0)
        # The ray parameter is the distance from the eye.
        np.testing.assert_allclose(np.linalg.norm(hit.position[m] - rays.origin, axis=-1), hit.distance[m])
        assert np.all(np.isinf(hit.distance[~m]))

    def test_tangent_follows_u_and_bitangent_follows_v(self, obj: Sphere | Torus | Quad) -> None:
        # Between adjacent object pixels dp = (dp/du) du + (dp/dv) dv + O(h^2); T and B lie along
        # dp/du and dp/dv, so with the frame at the midpoint dp.T has the sign of du (horizontal
        # neighbours) and dp.B the sign of dv (vertical neighbours), away from the uv seams.
        hit = obj.intersect(Camera().rays(64, 64))
        for k, frame, axis in ((0, hit.tangent, 1), (1, hit.bitangent, 0)):
            def pairs(a: np.ndarray, axis: int = axis) -> tuple[np.ndarray, np.ndarray]:
                return (a[:, :-1], a[:, 1:]) if axis == 1 else (a[:-1], a[1:])

            m0, m1 = pairs(hit.mask)
            both = m0 & m1
            p0, p1 = pairs(hit.position)
            u0, u1 = pairs(hit.uv[..., k])
            f0, f1 = pairs(frame)
            dp, du = (p1 - p0)[both], (u1 - u0)[both]
            proj = np.einsum("pi,pi->p", dp, (f0 + f1)[both])
            ok = (np.abs(du) > 1e-4) & (np.abs(du) < 0.2)  # no seam crossing
            assert ok.sum() > 20
            assert np.all(np.sign(proj[ok]) == np.sign(du[ok]))


def test_torus_matches_quartic_roots() -> None:
    tor = Torus()
    cam = Camera()
    rays = cam.rays(24, 24)
    hit = tor.intersect(rays)
    o = (rays.origin - np.asarray(tor.center)) @ tor.frame
    big, small = tor.major, tor.minor
    for i in range(0, 24, 2):
        for j in range(24):
            d = rays.directions[i, j] @ tor.frame
            # (|o + t d|^2 + R^2 - r^2)^2 = 4 R^2 ((o + t d).x^2 + (o + t d).z^2), as a quartic in t.
            k = o @ o + big * big - small * small
            od = o @ d
            coeffs = [1.0, 4 * od, 2 * k + 4 * od * od - 4 * big * big * (d[0] ** 2 + d[2] ** 2),
                      4 * od * k - 8 * big * big * (o[0] * d[0] + o[2] * d[2]),
                      k * k - 4 * big * big * (o[0] ** 2 + o[2] ** 2)]
            roots = np.roots(coeffs)
            real = roots[(np.abs(roots.imag) < 1e-7) & (roots.real > 0)].real
            assert hit.mask[i, j] == (real.size > 0), (i, j)
            if real.size:
                assert abs(hit.distance[i, j] - real.min()) < 1e-7


def test_sphere_uv_convention() -> None:
    hit = Sphere().intersect(Camera().rays(64, 64))
    # The point facing the camera has u = 0.5 at the equator; u grows to the right, v downwards.
    np.testing.assert_allclose(hit.uv[32, 32], (0.5, 0.5), atol=1e-12)
    assert hit.uv[32, 40, 0] > 0.5 and hit.uv[40, 32, 1] > 0.5
    np.testing.assert_allclose(hit.tangent[32, 32], (1, 0, 0), atol=1e-12)
    np.testing.assert_allclose(hit.bitangent[32, 32], (0, -1, 0), atol=1e-12)


def test_quad_fills_frame_with_texel_aligned_uv() -> None:
    centres: Literal["d3d9", "d3d10"]
    for centres in ("d3d9", "d3d10"):
        hit = Quad().intersect(Camera(pixel_centres=centres).rays(8, 4))
        assert hit.mask.all()
        np.testing.assert_allclose(hit.uv[0, 0], (0.5 / 8, 0.5 / 4))
        np.testing.assert_allclose(hit.uv[3, 7], (7.5 / 8, 3.5 / 4))
        np.testing.assert_allclose(hit.normal, np.broadcast_to((0, 0, -1), (4, 8, 3)), atol=1e-15)


# -- maps ----------------------------------------------------------------------------------------

def test_normal_map_decodes_to_unit_vectors() -> None:
    m = normal_map()
    assert m.shape == (256, 256, 4) and m.dtype == np.uint8
    n = decode_normals(m)
    # Each channel is within half a step of the unit vector, so the length is 1 within ~sqrt(3) steps.
    assert np.abs(np.linalg.norm(n, axis=-1) - 1.0).max() < math.sqrt(3) * TEXEL_STEP
    assert np.all(n[..., 2] > 0)
    # Flat panel interior encodes as (128, 128, 255) and alpha spans the height range.
    assert tuple(m[64, 64, :3]) == (128, 128, 255)
    assert m[..., 3].min() == 0 and m[..., 3].max() == 255


def test_rivets_are_bumps_with_green_along_v() -> None:
    pat = PanelPattern()
    f = pattern_fields(pat)
    n = decode_normals(normal_map(pat))
    cx = cy = int(pat.pitch / 2)  # first rivet's centre texel corner (16, 16)
    assert f.rivet[cy, cx] and f.height[cy, cx] > 0
    assert n[cy, cx + 5, 0] > 0.2  # right of the centre the normal leans +u (red up)
    assert n[cy + 5, cx, 1] > 0.2  # below the centre (larger row, larger v) it leans +v (green up)
    assert n[cy, cx - 6, 0] < -0.2 and n[cy - 6, cx, 1] < -0.2


def test_base_map_gloss() -> None:
    b = base_map()
    f = pattern_fields()
    assert b[f.rivet][:, 3].min() > 230  # glossy rivets
    assert b[0, 64, 3] < 40  # dull seam on a panel edge
    assert len({tuple(b[64, 64, :3]), tuple(b[64, 192, :3]), tuple(b[192, 64, :3])}) == 3


def test_load_map_roundtrip_and_errors(tmp_path: Path) -> None:
    from ps14.textures.io import write_image

    path = tmp_path / "n.png"
    m = normal_map(PanelPattern(size=32, rivet_radius=2.0, rivet_sphere=3.0, seam_width=1.5))
    write_image(path, m)
    np.testing.assert_array_equal(load_map(path), m)
    rgb = tmp_path / "rgb.png"
    write_image(rgb, m[..., :3])
    assert (load_map(rgb)[..., 3] == 255).all()
    with pytest.raises(InputError, match="missing.png"):
        load_map(tmp_path / "missing.png")
    bad = tmp_path / "bad.png"
    bad.write_bytes(b"not a png")
    with pytest.raises(InputError, match="bad.png"):
        load_map(bad)


# -- scene inputs --------------------------------------------------------------------------------

@pytest.mark.parametrize("kind", ["sphere", "torus", "quad"])
def test_matrix_rows_give_normal_and_frame(kind: str) -> None:
    scene = ChapterScene(kind, 32, 32)
    inp = scene_inputs(scene)
    hit = scene.hit()
    m = inp.mask
    assert set(inp) == {"t0", "t1", "t2", "t3", "t4", "t5", "v0", "v1"}
    assert inp["mask"] is inp.mask and inp["background"].shape == (32, 32, 4)
    rows = np.stack([inp["t1"][..., :3], inp["t2"][..., :3], inp["t3"][..., :3]], axis=-2)  # (H, W, 3, 3) = M
    np.testing.assert_allclose((rows @ np.array([0.0, 0.0, 1.0]))[m], hit.normal[m], atol=1e-15)
    np.testing.assert_allclose((rows @ np.array([1.0, 0.0, 0.0]))[m], hit.tangent[m], atol=1e-15)
    np.testing.assert_allclose((rows @ np.array([0.0, 1.0, 0.0]))[m], hit.bitangent[m], atol=1e-15)
    assert np.all(inp["t1"][..., 3] == 0)
    np.testing.assert_allclose(np.linalg.norm(inp["t4"][..., :3], axis=-1), 1.0)
    # A flat texel (128, 128, 255) decodes to the unbumped normal within 8-bit precision.
    flat = decode_normals(np.array([128, 128, 255]))
    bumped = _unit((rows @ flat)[m])
    assert np.arccos(np.clip(np.einsum("pi,pi->p", bumped, hit.normal[m]), -1, 1)).max() < TEXEL_STEP
    # t5 is light 0 in tangent space: M t5 = l0.
    l0 = scene.light_vectors()[0][0]
    np.testing.assert_allclose((rows @ inp["t5"][..., :3, None])[..., 0][m], np.broadcast_to(l0, (m.sum(), 3)),
                               atol=1e-12)
    assert all(np.isfinite(a).all() for a in inp.values())


def test_eye_scale_scales_t4() -> None:
    a = scene_inputs(ChapterScene("sphere", 16, 16))
    b = scene_inputs(ChapterScene("sphere", 16, 16, eye_scale=0.25))
    np.testing.assert_allclose(b["t4"], 0.25 * a["t4"])


@pytest.mark.parametrize("kwargs", [{"object": "cube"}, {"width": 0}, {"ambient": (-1, 0, 0)},
                                    {"lights": (1, 2)}, {"cube_size": 0}, {"eye_scale": 0.0},
                                    {"environment": np.zeros((6, 4, 5, 3))}, {"accumulate": "dither"}])
def test_bad_scene(kwargs: dict[str, object]) -> None:
    with pytest.raises(InputError):
        ChapterScene(**kwargs)  # type: ignore[arg-type]


# -- ground truth --------------------------------------------------------------------------------

def _flat_scene(kind: str, light: DirectionalLight, ambient: tuple[float, float, float]) -> ChapterScene:
    flat = np.zeros((8, 8, 4), dtype=np.uint8)
    flat[...] = (128, 128, 255, 255)
    base = np.zeros((8, 8, 4), dtype=np.uint8)
    base[...] = (255, 255, 255, 0)  # white, no gloss: color = diffuse
    return ChapterScene(kind, 32, 32, lights=(light,), ambient=ambient, normal_map=flat, base_map=base)


def test_truth_one_light_flat_map_sphere_by_hand() -> None:
    light = DirectionalLight((0.3, -0.5, 1.0), (0.8, 0.6, 0.4))
    ambient = (0.1, 0.05, 0.0)
    scene = _flat_scene("sphere", light, ambient)
    gt = ground_truth(scene)
    l_vec = -_unit(np.asarray(light.direction))
    cam = scene.camera
    right, up, fwd = cam.axes()
    ys = 1 / math.tan(math.radians(cam.fov_y) / 2)
    for y, x in [(16, 16), (10, 20), (22, 9), (5, 16)]:
        # By hand: the ray through pixel (x, y) (D3D9 centres), its sphere hit and the normal there.
        d = _unit(fwd + (2 * x / 32 - 1) / ys * right + (1 - 2 * y / 32) / ys * up)
        e = np.asarray(cam.eye)
        b = e @ d
        t = -b - math.sqrt(b * b - (e @ e - 1.0))
        n = e + t * d
        assert gt.mask[y, x]
        want = np.asarray(ambient) + np.asarray(light.color) * max(0.0, n @ l_vec)
        # The flat texel is (0, 0, 1) to 8-bit precision: |dN| < 1 step, so |d diffuse| < |c| step.
        np.testing.assert_allclose(gt.diffuse[y, x], want, atol=TEXEL_STEP)
        np.testing.assert_allclose(gt.color[y, x], np.clip(want, 0, 1), atol=TEXEL_STEP)
        r = 2 * n * (n @ -d) + d
        spec = np.asarray(light.color) * max(0.0, r @ l_vec) ** scene.exponent
        np.testing.assert_allclose(gt.specular[y, x], spec, atol=scene.exponent * TEXEL_STEP)


def test_truth_one_light_quad_exact() -> None:
    light = DirectionalLight((0.0, -0.6, 0.8), (0.7, 0.7, 0.7))
    scene = _flat_scene("quad", light, (0.05, 0.05, 0.05))
    gt = ground_truth(scene)
    # Flat texel n = (1/255, 1/255, 1) in the frame (right, down, -forward) of the camera.
    n = _unit(np.array([1.0, 0.0, 0.0]) / 255 + np.array([0.0, -1.0, 0.0]) / 255 + np.array([0.0, 0.0, -1.0]))
    want = 0.05 + 0.7 * max(0.0, n @ np.array([0.0, 0.6, -0.8]))
    np.testing.assert_allclose(gt.diffuse, want, atol=1e-12)


def test_truth_environment_white_furnace() -> None:
    env = np.full((6, 16, 16, 3), 0.5)
    scene = ChapterScene("sphere", 16, 16, environment=env, accumulate="float")
    gt = ground_truth(scene)
    m = gt.mask
    np.testing.assert_allclose(gt.diffuse[m], 0.5, atol=2e-3)  # E/pi of uniform L = L, quadrature error
    np.testing.assert_allclose(gt.specular[m], 0.5, atol=1e-12)
    tex = chapter_textures(scene)
    assert tex[2].kind == "cube" and tex[2].size == 16 and tex[4].size == 32


def test_listing_runs_on_scene_close_to_truth() -> None:
    scene = ChapterScene("sphere", 32, 32)
    inp = scene_inputs(scene)
    result = ps14.run((PROGRAMS / "diffuse_cube_mapping.psh").read_text(), inputs=inp,
                      textures=chapter_textures(scene))
    gt = ground_truth(scene)
    err = np.abs(result.color[..., :3] - gt.color)[inp.mask]
    # r200 fixed point, 8-bit maps, 32^2 cube texels: a few LSB (measured 0.0075 max at 64x64).
    assert err.max() < 0.03 and err.mean() < 0.004


# -- inputs files --------------------------------------------------------------------------------

def test_npz_roundtrip(tmp_path: Path) -> None:
    inp = scene_inputs(ChapterScene("torus", 8, 6))
    path = tmp_path / "in.npz"
    save_inputs(path, inp)
    back = load_inputs(path)
    assert list(back) == list(inp)
    for k in inp:
        np.testing.assert_array_equal(back[k], inp[k])


def test_npz_batch_and_partial(tmp_path: Path) -> None:
    path = tmp_path / "b.npz"
    np.savez(path, T0=np.ones((5, 2)), v0=np.zeros((5, 4)))
    back = load_inputs(path)
    assert back["t0"].shape == (5, 2) and set(back) == {"t0", "v0"}


def test_exr_roundtrip(tmp_path: Path) -> None:
    inp = scene_inputs(ChapterScene("sphere", 8, 6))
    sub = {"t0": inp["t0"][..., :2], "t4": inp["t4"][..., :3], "v0": inp["v0"]}
    path = tmp_path / "in.exr"
    save_inputs(path, sub)
    back = load_inputs(path)
    assert set(back) == set(sub)
    for k in sub:
        assert back[k].shape == sub[k].shape
        np.testing.assert_array_equal(back[k], sub[k].astype(np.float32))


def _write_exr(path: Path, names: list[str]) -> None:
    import OpenImageIO as oiio

    spec = oiio.ImageSpec(4, 2, len(names), oiio.FLOAT)
    spec.channelnames = tuple(names)
    out = oiio.ImageOutput.create(str(path))
    assert out is not None and out.open(str(path), spec)
    out.write_image(np.zeros((2, 4, len(names)), dtype=np.float32))
    out.close()


def test_exr_rgba_component_names(tmp_path: Path) -> None:
    path = tmp_path / "rgb.exr"
    _write_exr(path, ["t1.R", "t1.G", "t1.B"])
    assert load_inputs(path)["t1"].shape == (2, 4, 3)


@pytest.mark.parametrize("case, match", [
    ("missing", "no such file"), ("notzip", "cannot read"), ("unknown", "unknown array 'q0'"),
    ("wide", "5 components"), ("shapes", "different pixel shapes"), ("nan", "non-finite"),
    ("ext", "unsupported"), ("exrname", "not named"), ("exrgap", "components y"),
    ("exrreg", "unknown register"), ("empty", "no input registers"),
])
def test_bad_inputs_files(tmp_path: Path, case: str, match: str) -> None:
    path = tmp_path / f"{case}.npz"
    if case == "notzip":
        path.write_bytes(b"garbage")
    elif case == "unknown":
        np.savez(path, q0=np.zeros((2, 2)))
    elif case == "wide":
        np.savez(path, t0=np.zeros((2, 5)))
    elif case == "shapes":
        np.savez(path, t0=np.zeros((2, 2)), t1=np.zeros((3, 2)))
    elif case == "nan":
        np.savez(path, t0=np.full((2, 2), np.nan))
    elif case == "empty":
        np.savez(path)
    elif case == "ext":
        path = tmp_path / "x.txt"
        path.write_text("t0")
    elif case.startswith("exr"):
        path = tmp_path / f"{case}.exr"
        _write_exr(path, {"exrname": ["foo"], "exrgap": ["t0.y"], "exrreg": ["t9.x"]}[case])
    with pytest.raises(InputError, match=match) as err:
        load_inputs(path)
    assert path.name in str(err.value)


def test_save_inputs_rejects_bad_names(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="unknown register"):
        save_inputs(tmp_path / "x.npz", {"r0": np.zeros((2, 4))})
    with pytest.raises(InputError, match="EXR needs"):
        save_inputs(tmp_path / "x.exr", {"t0": np.zeros((3, 4))})
