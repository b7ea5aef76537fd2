"""Peer benchmark (issue 8): the chapter listing through Mesa's llvmpipe and softpipe against ps14.

Run:  .venv/bin/python benchmarks/bench_peers.py [--size 1024] [--frames 20] [--repeat 15]

The same ps.1.4 listing (programs/diffuse_cube_mapping.psh), the same per-pixel inputs and the same
texture arrays go through

* Mesa's gallium software rasterisers, llvmpipe and softpipe, via GL_ATI_fragment_shader (the
  OpenGL twin of ps.1.4; the translation is ``benchmarks/atifs.py``), headless over EGL
  (surfaceless platform, no window) into a size x size RGBA8 framebuffer object. Each driver runs
  in its own subprocess, because Mesa picks the driver (``GALLIUM_DRIVER``) when it is loaded.
* ps14 in the ``r200`` and ``float32`` models with the ``numpy`` engine (and ``compiled`` when
  ``ps14.machine.ENGINES`` lists it), and in ``float32-unorm8`` (float32 with llvmpipe's 8-bit
  bilinear filter, ``ps14.models.float.FLOAT32_UNORM8``).

It prints one markdown table with the command line on top: ms per frame, Mpixel/s, the ratios to
llvmpipe and softpipe, and how far each image is from ps14 ``float32`` and ``float32-unorm8`` in
8-bit steps; each peer must agree with the ps14 model of its own texture filter (softpipe:
float32, llvmpipe: float32-unorm8) within a float tolerance (:data:`TOLERANCE`).

Inputs. One full-screen quad whose per-vertex texture coordinates are affine in window position, so
GL's interpolation reproduces them exactly (up to float rounding): t0 = uv, t1-t3 = rows of a
tangent-to-world matrix that tilts across the screen, t4 = an eye vector wide enough to reach all
cube faces. ps14 gets the same affine functions as ``ps14.Affine`` planes at GL's pixel centres
(x + 0.5, y + 0.5), evaluated in the engine as GL's rasterizer interpolates them (one row per engine
instead gets them as per-pixel arrays, the general API);
its images are top row first, so the GL read-back (bottom row first) is flipped. Textures: a
procedural 256x256 normal map and base map (gloss in alpha) and two 32x32 cube maps, uint8, the same
arrays uploaded to GL; bilinear filtering, no mipmaps, REPEAT for 2D, CLAMP_TO_EDGE and
non-seamless filtering for the cube maps (D3D9 has no seamless cube filtering, spec ps14.md 9.3).

Timing. GL: warm-up frames (llvmpipe compiles the shader variant at the first draw), then
``--frames`` frames each bracketed by glFinish(), best of them. ps14: best of ``--repeat`` runs of
ps14.run over the whole frame. All numbers in one table come from one run on one machine.

Without Mesa or PyOpenGL it prints "skipped: ..." and exits 0.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from cmdline import command_line, shown_path  # noqa: E402
from numpy.typing import NDArray

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(Path(__file__).resolve().parent))

import ps14  # noqa: E402
from ps14 import machine  # noqa: E402
from ps14.engines import forking, vector  # noqa: E402
from ps14.models.float import FLOAT32_UNORM8  # noqa: E402

LISTING_PATH = ROOT / "programs" / "diffuse_cube_mapping.psh"
SKIP_HINT = "apt-get install libgl1-mesa-dri libegl1 libegl-mesa0; pip install PyOpenGL"
#: Child exit code for "this peer is not available here" (its message is on stdout).
EXIT_UNAVAILABLE = 3
#: Stages of the chapter listing (its header comment): 0 normal map, 2 reflection cube, 3 base, 4 diffuse cube.
STAGE_KINDS = {0: "2d", 2: "cube", 3: "2d", 4: "cube"}

# -- the scene: inputs as affine functions of the window position ---------------------------------------


def affine_inputs() -> dict[str, NDArray[np.float64]]:
    """Each input as ``a + b*X + c*Y`` over the unit window square (X right, Y up, both 0..1):
    rows ``(a, b, c)`` of 4-vectors. Affine, so two triangles interpolate it exactly."""
    k = 0.35  # tilt of the tangent frame across the screen (keeps it near orthonormal)
    return {
        # uv: u rightwards, v downwards (v = 1 - Y), D3D's texture orientation on screen.
        "t0": np.array([[0, 1, 0, 1], [1, 0, 0, 0], [0, -1, 0, 0]], float),
        # Rows of the tangent->world matrix, tilting with X (row 1, 3) and Y (row 2, 3).
        "t1": np.array([[1, 0, -k, 0], [0, 0, 2 * k, 0], [0, 0, 0, 0]], float),
        "t2": np.array([[0, 1, -k, 0], [0, 0, 0, 0], [0, 0, 2 * k, 0]], float),
        "t3": np.array([[k, k, 1, 0], [-2 * k, 0, 0, 0], [0, -2 * k, 0, 0]], float),
        # Surface->eye vector, unnormalised (the listing's reflection needs no unit length);
        # |x|, |y| up to 2 against z = 1, so reflections reach the side faces of the cube.
        "t4": np.array([[-2, -2, 1, 0], [4, 0, 0, 0], [0, 4, 0, 0]], float),
    }


def ps14_inputs(size: int) -> dict[str, NDArray[np.float64]]:
    """The inputs at GL pixel centres, as ps14 images (row 0 = top row = GL's last row)."""
    y_gl, x = np.mgrid[0:size, 0:size].astype(np.float64)
    X, Y = (x + 0.5) / size, (y_gl + 0.5) / size
    out = {}
    for name, (a, b, c) in affine_inputs().items():
        v = a + b * X[..., None] + c * Y[..., None]
        out[name] = np.ascontiguousarray(v[::-1])  # GL row 0 is the bottom; ps14 row 0 the top
    return out


def ps14_affine_inputs(size: int) -> dict[str, ps14.Affine]:
    """The same inputs as :class:`ps14.Affine` planes over the ps14 image (row 0 on top), as GL's
    rasterizer holds them: with X = (x + 0.5) / size and Y = 1 - (y + 0.5) / size at column x,
    row y, ``a + b X + c Y`` is ``(a + c + (b - c) / (2 size)) + (b / size) x - (c / size) y``."""
    out = {}
    for name, (a, b, c) in affine_inputs().items():
        out[name] = ps14.Affine(a + c + (b - c) * (0.5 / size), b / size, -c / size, (size, size))
    return out


def _face_directions(n: int) -> NDArray[np.float64]:
    """(6, n, n, 3) unit directions of cube texel centres, faces +X -X +Y -Y +Z -Z, row 0 = v 0
    (the ARB_texture_cube_map table, which spec ps14.md 9.3 shows equal to D3D's)."""
    g = (np.arange(n) + 0.5) / n * 2 - 1
    tc, sc = np.meshgrid(g, g, indexing="ij")
    one = np.ones_like(sc)
    faces = [(one, -tc, -sc), (-one, -tc, sc), (sc, one, tc), (sc, -one, -tc), (sc, -tc, one), (-sc, -tc, -one)]
    d = np.stack([np.stack(f, -1) for f in faces])
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def _u8(x: NDArray[np.float64]) -> NDArray[np.uint8]:
    return np.clip(np.floor(x * 255 + 0.5), 0, 255).astype(np.uint8)


def texture_arrays() -> dict[int, NDArray[np.uint8]]:
    """Procedural uint8 RGBA textures per stage: smooth, with structure at several scales."""
    n = 256
    y, x = (np.mgrid[0:n, 0:n] + 0.5) / n * 2 * np.pi
    # Height field of periodic bumps (periodic, so REPEAT wrapping has no seam); normal = (-dh/dx, -dh/dy, 1).
    hx = 0.6 * np.cos(3 * x) * np.sin(2 * y) * 3 + 0.25 * np.cos(7 * x + 5 * y) * 7
    hy = 0.6 * np.sin(3 * x) * np.cos(2 * y) * 2 + 0.25 * np.cos(7 * x + 5 * y) * 5
    nrm = np.stack([-hx * 0.15, -hy * 0.15, np.ones_like(x)], -1)
    nrm /= np.linalg.norm(nrm, axis=-1, keepdims=True)
    normal = np.concatenate([_u8(nrm * 0.5 + 0.5), np.full((n, n, 1), 255, np.uint8)], -1)
    base_rgb = np.stack([0.55 + 0.35 * np.sin(x + 1), 0.45 + 0.35 * np.sin(2 * y), 0.5 + 0.3 * np.cos(x - y)], -1)
    gloss = 0.5 + 0.45 * np.sin(4 * x) * np.sin(3 * y)
    base = _u8(np.concatenate([base_rgb, gloss[..., None]], -1))
    d = _face_directions(32)
    sky = np.stack([0.3 + 0.2 * d[..., 0], 0.5 + 0.3 * d[..., 1], 0.8 + 0.2 * d[..., 2]], -1)
    sun = np.clip(d @ np.array([0.48, 0.6, 0.64]), 0, 1) ** 8
    refl = _u8(np.concatenate([np.clip(sky + sun[..., None], 0, 1), np.ones(d.shape[:-1] + (1,))], -1))
    diff = _u8(np.concatenate([0.45 + 0.3 * d * np.array([0.6, 0.8, 0.5]), np.ones(d.shape[:-1] + (1,))], -1))
    return {0: normal, 2: refl, 3: base, 4: diff}


def ps14_textures(arrays: dict[int, NDArray[np.uint8]]) -> dict[int, Any]:
    return {s: (ps14.texture_cube(a, filter="linear") if STAGE_KINDS[s] == "cube" else
                ps14.texture_2d(a, filter="linear", address="wrap")) for s, a in arrays.items()}


# -- GL peer (child process) ------------------------------------------------------------------------------


def _unavailable(message: str) -> None:
    print(message)
    sys.exit(EXIT_UNAVAILABLE)


def _egl_context() -> tuple[Any, Any]:
    """A headless EGL display and desktop-GL (compatibility) context, made current without a surface."""
    from OpenGL import EGL

    get_platform_display = getattr(EGL, "eglGetPlatformDisplayEXT", None)
    display = None
    if get_platform_display is not None and bool(get_platform_display):
        display = get_platform_display(0x31DD, EGL.EGL_DEFAULT_DISPLAY, None)  # EGL_PLATFORM_SURFACELESS_MESA
    if not display:
        display = EGL.eglGetDisplay(EGL.EGL_DEFAULT_DISPLAY)
    major, minor = EGL.EGLint(), EGL.EGLint()
    if not display or not EGL.eglInitialize(display, major, minor):
        _unavailable("skipped: no EGL display (Mesa's libEGL with the surfaceless platform is needed)")
    if not EGL.eglBindAPI(EGL.EGL_OPENGL_API):
        _unavailable("skipped: EGL cannot bind desktop OpenGL")
    import ctypes

    attrs = (EGL.EGLint * 5)(EGL.EGL_RENDERABLE_TYPE, EGL.EGL_OPENGL_BIT, EGL.EGL_SURFACE_TYPE, 0, EGL.EGL_NONE)
    config, count = EGL.EGLConfig(), EGL.EGLint()
    if not EGL.eglChooseConfig(display, attrs, ctypes.pointer(config), 1, ctypes.pointer(count)) or count.value < 1:
        _unavailable("skipped: no EGL config for desktop OpenGL without a surface")
    # No version attributes: Mesa then gives the legacy (compatibility) profile that ATIFS lives in.
    context = EGL.eglCreateContext(display, config, EGL.EGL_NO_CONTEXT, None)
    if not context or not EGL.eglMakeCurrent(display, EGL.EGL_NO_SURFACE, EGL.EGL_NO_SURFACE, context):
        _unavailable("skipped: cannot make an EGL context current without a surface")
    return display, context


def _upload(gl: Any, stage: int, kind: str, data: NDArray[np.uint8]) -> None:
    gl.glActiveTexture(gl.GL_TEXTURE0 + stage)
    tex = gl.glGenTextures(1)
    if kind == "cube":
        target = gl.GL_TEXTURE_CUBE_MAP
        gl.glBindTexture(target, tex)
        for face in range(6):
            n = data.shape[1]
            gl.glTexImage2D(gl.GL_TEXTURE_CUBE_MAP_POSITIVE_X + face, 0, gl.GL_RGBA8, n, n, 0, gl.GL_RGBA,
                            gl.GL_UNSIGNED_BYTE, np.ascontiguousarray(data[face]))
        wrap = gl.GL_CLAMP_TO_EDGE
        gl.glTexParameteri(target, gl.GL_TEXTURE_WRAP_R, wrap)
    else:
        target = gl.GL_TEXTURE_2D
        gl.glBindTexture(target, tex)
        h, w = data.shape[:2]
        gl.glTexImage2D(target, 0, gl.GL_RGBA8, w, h, 0, gl.GL_RGBA, gl.GL_UNSIGNED_BYTE, np.ascontiguousarray(data))
        wrap = gl.GL_REPEAT
    gl.glTexParameteri(target, gl.GL_TEXTURE_WRAP_S, wrap)
    gl.glTexParameteri(target, gl.GL_TEXTURE_WRAP_T, wrap)
    gl.glTexParameteri(target, gl.GL_TEXTURE_MIN_FILTER, gl.GL_LINEAR)
    gl.glTexParameteri(target, gl.GL_TEXTURE_MAG_FILTER, gl.GL_LINEAR)
    gl.glTexParameteri(target, gl.GL_TEXTURE_MAX_LEVEL, 0)
    # Fixed-function enables pick each unit's target, which is how Mesa resolves ATIFS samplers.
    gl.glEnable(target)


def run_gl_child(size: int, frames: int, warmup: int, out: Path, listing: Path) -> None:
    """Render the chapter with the current GALLIUM_DRIVER and save image and timing to ``out`` (.npz)."""
    try:
        from OpenGL import GL as gl
        from OpenGL.GL.ATI import fragment_shader as ati
    except Exception as err:  # ImportError, or PyOpenGL failing to load libEGL/libGL
        _unavailable(f"skipped: PyOpenGL with EGL unavailable ({err}); {SKIP_HINT}")
    import atifs

    _egl_context()
    renderer = gl.glGetString(gl.GL_RENDERER).decode()
    version = gl.glGetString(gl.GL_VERSION).decode()
    extensions = gl.glGetString(gl.GL_EXTENSIONS).decode().split()
    if "GL_ATI_fragment_shader" not in extensions or not bool(ati.glBeginFragmentShaderATI):
        _unavailable(f"skipped: {renderer} ({version}) does not expose GL_ATI_fragment_shader")

    fbo = gl.glGenFramebuffers(1)
    gl.glBindFramebuffer(gl.GL_FRAMEBUFFER, fbo)
    rb = gl.glGenRenderbuffers(1)
    gl.glBindRenderbuffer(gl.GL_RENDERBUFFER, rb)
    gl.glRenderbufferStorage(gl.GL_RENDERBUFFER, gl.GL_RGBA8, size, size)
    gl.glFramebufferRenderbuffer(gl.GL_FRAMEBUFFER, gl.GL_COLOR_ATTACHMENT0, gl.GL_RENDERBUFFER, rb)
    if gl.glCheckFramebufferStatus(gl.GL_FRAMEBUFFER) != gl.GL_FRAMEBUFFER_COMPLETE:
        _unavailable(f"skipped: {renderer}: RGBA8 framebuffer object incomplete")
    gl.glViewport(0, 0, size, size)
    gl.glDisable(gl.GL_DEPTH_TEST)
    gl.glDisable(gl.GL_DITHER)  # dithering would perturb the 8-bit conversion
    gl.glDisable(gl.GL_TEXTURE_CUBE_MAP_SEAMLESS)

    for stage, data in texture_arrays().items():
        _upload(gl, stage, STAGE_KINDS[stage], data)
    translation = atifs.translate(listing.read_text())
    atifs.compile_shader(translation, ati)
    gl.glEnable(atifs.GL_FRAGMENT_SHADER_ATI)

    coeffs = affine_inputs()
    corners = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]  # window X, Y of the strip's vertices

    def draw() -> None:
        gl.glBegin(gl.GL_TRIANGLE_STRIP)
        for X, Y in corners:
            for name, (a, b, c) in coeffs.items():
                gl.glMultiTexCoord4f(gl.GL_TEXTURE0 + int(name[1]), *(a + b * X + c * Y))
            gl.glVertex4f(2 * X - 1, 2 * Y - 1, 0.0, 1.0)
        gl.glEnd()

    for _ in range(warmup):
        draw()
    gl.glFinish()
    times = []
    for _ in range(frames):
        t = time.perf_counter()
        draw()
        gl.glFinish()
        times.append(time.perf_counter() - t)
    pixels = gl.glReadPixels(0, 0, size, size, gl.GL_RGBA, gl.GL_UNSIGNED_BYTE)
    image = np.frombuffer(pixels, np.uint8).reshape(size, size, 4)[::-1].copy()  # top row first
    threads = os.environ.get("LP_NUM_THREADS", "default")
    np.savez(out, image=image, times=np.array(times),
             meta=json.dumps({"renderer": renderer, "version": version, "lp_threads": threads,
                              "calls": len(translation.calls), "passes": translation.passes}))


# -- parent: runs the peers, times ps14, prints the table ------------------------------------------------


def gl_peer(driver: str, args: argparse.Namespace) -> dict[str, Any]:
    """Run one Mesa driver in a subprocess; ``{"skip": msg}`` or its image, times and metadata."""
    env = dict(os.environ, GALLIUM_DRIVER=driver, PYOPENGL_PLATFORM="egl", EGL_PLATFORM="surfaceless",
               LIBGL_ALWAYS_SOFTWARE="1")
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "peer.npz"
        cmd = [sys.executable, __file__, "--child", driver, "--size", str(args.size), "--frames", str(args.frames),
               "--warmup", str(args.warmup), "--listing", str(args.listing), "--out", str(out)]
        proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=args.timeout)
        if proc.returncode == EXIT_UNAVAILABLE:
            return {"skip": proc.stdout.strip() or f"skipped: {driver} unavailable"}
        if proc.returncode != 0:
            tail = (proc.stderr.strip().splitlines() or ["(no output)"])[-1]
            return {"skip": f"failed: {driver} child exited {proc.returncode}: {tail}"}
        data = np.load(out)
        meta = json.loads(str(data["meta"]))
        if driver not in meta["renderer"]:
            return {"skip": f"skipped: asked for {driver}, Mesa gave {meta['renderer']}"}
        return {"image": data["image"], "time": float(data["times"].min()), **meta}


def timed(fn: Callable[[], Any], repeat: int) -> tuple[float, Any]:
    """Best time of ``repeat`` calls and the last result. The previous frame's result is dropped
    before each call, as a render loop hands its frame on: ps14 then reuses that frame's output
    arrays (fresh memory costs page faults, like GL reusing its framebuffer)."""
    best, result = float("inf"), None
    for _ in range(repeat):
        result = None
        t = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - t)
    return best, result


def image_diff(a: NDArray[np.uint8], b: NDArray[np.uint8]) -> dict[str, float]:
    """Agreement of two RGBA8 images in 8-bit steps: max and mean over all channels, and the share
    of pixels whose largest channel difference exceeds 1 and 2 steps."""
    d = np.abs(a.astype(np.int16) - b.astype(np.int16))
    per_pixel = d.max(axis=-1)
    return {"max": float(d.max()), "mean": float(d.mean()), "gt1": float((per_pixel > 1).mean()),
            "gt2": float((per_pixel > 2).mean())}


#: softpipe's texture tile cache (src/gallium/drivers/softpipe/sp_tex_tile_cache.[ch]): tiles of
#: 32x32 texels in a direct-mapped cache of 16 entries at ``(tile_x + 9 tile_y + ...) % 16``.
SP_TILE, SP_ENTRIES = 32, 16


def softpipe_tile_misreads(size: int, n: int = 256) -> NDArray[np.bool_]:
    """Pixels where softpipe's bilinear REPEAT path on an n x n 2D map (the chapter's t0 = uv maps)
    reads a texel of the wrong tile: ``img_filter_2d_linear_repeat_POT`` takes pointers to its four
    taps (x0,y0), (x1,y0), (x0,y1), (x1,y1) from the tile cache one after another, and a later tap
    whose tile maps to the same cache entry as an earlier tap's (different) tile replaces that tile,
    so the earlier pointer then reads the new tile. With 16 entries and the 8x8 tiles of a 256 map
    this happens only at tile corners where one axis wraps (x0 = 255 or y0 = 255 but not both):
    entries (a+1) + 9*7 and a + 9*0 coincide. Image layout (row 0 on top), as ps14's images."""
    y_img, x = np.mgrid[0:size, 0:size].astype(np.float64)
    u = (x + 0.5) / size
    v = 1.0 - (size - 1 - y_img + 0.5) / size  # t0.v = 1 - Y, Y up from GL's bottom row
    x0 = np.floor(u * n - 0.5).astype(np.int64) % n
    y0 = np.floor(v * n - 0.5).astype(np.int64) % n
    x1, y1 = (x0 + 1) % n, (y0 + 1) % n
    taps = [(x0, y0), (x1, y0), (x0, y1), (x1, y1)]
    tiles = [(tx // SP_TILE, ty // SP_TILE) for tx, ty in taps]
    bad = np.zeros(x0.shape, dtype=bool)
    for k, (ak, bk) in enumerate(tiles):
        for aj, bj in tiles[k + 1:]:
            other = (aj != ak) | (bj != bk)
            bad |= other & ((aj + 9 * bj) % SP_ENTRIES == (ak + 9 * bk) % SP_ENTRIES)
    return bad


def ratio(t: float, ref: float | None) -> str:
    """Row time over a peer's time, or "-" without that peer."""
    return f"{t / ref:.2f}x" if ref else "-"


def fmt_diff(d: dict[str, float] | None) -> str:
    if d is None:
        return "(reference)"
    return f"max {d['max']:.0f}, mean {d['mean']:.3f}, >1: {100 * d['gt1']:.2f}%, >2: {100 * d['gt2']:.3f}%"


#: Agreement required of a float peer against ps14's model of it (see --help and the printed note).
TOLERANCE = {"mean": 0.25, "gt2": 0.01}
#: The ps14 models the images are compared with (numpy engine rows), and which one models a peer.
REFERENCE_MODELS = ("float32", FLOAT32_UNORM8.name)
PEER_MODEL = {"softpipe": "float32", "llvmpipe": FLOAT32_UNORM8.name}


def interleaved(args: argparse.Namespace, listing: str, planes: dict[str, Any], textures: dict[int, Any]) -> None:
    """The target's pair measured in alternation: a llvmpipe child, then ps14 r200 compiled, ``rounds``
    times. This shared machine's speed drifts over a minute (the same kernel measured 7.4 and 11 ms
    best-of-15 in processes minutes apart), which a single measurement of each, a minute apart in
    the table above, lets into their ratio; alternating puts both in every window."""
    per_round = []
    for _ in range(args.rounds):
        peer = gl_peer("llvmpipe", args)
        if "skip" in peer:
            print(f"\nInterleaved rounds stopped: {peer['skip']}")
            return
        t, _ = timed(lambda: ps14.run(listing, planes, textures=textures, profile="r200", engine="compiled",
                                      skip_dead=True), args.repeat)
        per_round.append((peer["time"], t))
    lp = [a for a, _ in per_round]
    ps = [b for _, b in per_round]
    ratios = sorted(b / a for a, b in per_round)
    print(f"\nInterleaved rounds (a llvmpipe child of {args.frames} frames, then {args.repeat} runs of ps14 r200 "
          f"compiled; best of each), ms: " + "; ".join(f"{a * 1e3:.1f} / {b * 1e3:.1f}" for a, b in per_round)
          + f". Best llvmpipe {min(lp) * 1e3:.1f}, best ps14 {min(ps) * 1e3:.1f}: ratio {min(ps) / min(lp):.2f}x; "
          f"per-round ratios {ratios[0]:.2f}x-{ratios[-1]:.2f}x, median {statistics.median(ratios):.2f}x.")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--size", type=int, default=1024, help="framebuffer side in pixels (default 1024)")
    ap.add_argument("--frames", type=int, default=20, help="timed GL frames, best taken (default 20)")
    ap.add_argument("--warmup", type=int, default=3, help="untimed GL frames first (default 3)")
    ap.add_argument("--repeat", type=int, default=15, help="timed ps14 runs per row, best taken (default 15)")
    ap.add_argument("--drivers", default="llvmpipe,softpipe", help="Mesa gallium drivers, comma-separated")
    ap.add_argument("--rounds", type=int, default=4,
                    help="interleaved rounds of llvmpipe and ps14 r200 compiled after the table (default 4)")
    ap.add_argument("--timeout", type=float, default=900, help="seconds allowed per GL child")
    ap.add_argument("--listing", type=Path, default=LISTING_PATH,
                    help="ps.1.4 listing (default: the chapter; it may read t0-t4 and stages 0, 2, 3, 4)")
    ap.add_argument("--child", help=argparse.SUPPRESS)
    ap.add_argument("--out", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        run_gl_child(args.size, args.frames, args.warmup, Path(args.out), Path(args.listing))
        return 0

    try:
        import OpenGL  # noqa: F401
    except ImportError:
        print(f"skipped: PyOpenGL not found ({SKIP_HINT})")
        return 0
    peers = {d: gl_peer(d, args) for d in args.drivers.split(",") if d}
    live = {d: p for d, p in peers.items() if "skip" not in p}
    if not live:
        for d, p in peers.items():
            print(f"{d}: {p['skip']}")
        if any(p["skip"].startswith("failed") for p in peers.values()):
            return 1
        print(f"skipped: Mesa not found ({SKIP_HINT})")
        return 0

    size, n = args.size, args.size * args.size
    listing = args.listing.read_text()
    inputs = ps14_inputs(size)
    textures = ps14_textures(texture_arrays())
    rows: list[tuple[str, float | None, Any]] = []  # name, seconds, image
    failures: dict[str, str] = {d: p["skip"] for d, p in peers.items() if "skip" in p}
    for d, p in peers.items():
        rows.append((d, p.get("time"), p.get("image")))
    engines: list[Any] = ["numpy"] + (["compiled"] if "compiled" in getattr(machine, "ENGINES", ()) else [])
    planes = ps14_affine_inputs(size)
    # Rows: (engine, profile, inputs, skip_dead). What GL has per frame is the quad's attribute planes
    # and a framebuffer to fill, so the main rows give ps14 the Affine planes and keep only r0
    # (skip_dead); one row per engine shows the whole-API cost (per-pixel input arrays, r0-r5 kept).
    # The numpy rows come first: the engine forks worker processes per frame only while this process
    # runs no threads of its own (ps14.engines.forking), and the compiled engine's start numba's.
    configs: list[tuple[str, Any, str, bool, int | None]] = [
        ("numpy", p, "planes", True, None) for p in ("r200", "float32")]
    configs.append(("numpy", "r200", "planes", True, 1))
    configs.append(("numpy", "r200", "arrays", False, None))
    # The model of llvmpipe's 8-bit bilinear filter (FloatModel texel_filter="unorm8"): its reference.
    configs.append(("numpy", FLOAT32_UNORM8, "planes", True, None))
    configs += [(e, p, "planes", True, None) for e in engines[1:] for p in ("r200", "float32")]
    configs += [(e, "r200", "arrays", False, None) for e in engines[1:]]
    references: dict[str, Any] = {}
    processes = forking.workers_for(len(vector._spans((size, size), vector.TILE)))
    for engine, profile, kind, skip, procs in configs:
        feed = planes if kind == "planes" else inputs
        label = profile if isinstance(profile, str) else profile.name
        name = f"ps14 {label} {engine}" + ("" if kind == "planes" else " (input arrays, all registers)")
        if procs == 1:
            name += " (one process)"
        try:
            # A small untimed run first: a JIT engine compiles there, not in the timed frames
            # (the kernel is the same for any image size).
            warm = ps14_affine_inputs(16) if kind == "planes" else {k: v[:16, :16] for k, v in inputs.items()}
            ps14.run(listing, warm, textures=textures, profile=profile, engine=engine, skip_dead=skip)
            t, res = timed(lambda: ps14.run(listing, feed, textures=textures, profile=profile,  # noqa: B023
                                            engine=engine, skip_dead=skip, processes=procs),  # noqa: B023
                           args.repeat)
        except Exception as err:  # a failing optional engine is reported, not fatal
            if engine == "numpy":
                raise
            failures[name] = f"failed: {type(err).__name__}: {err}"
            rows.append((name, None, None))
            continue
        rows.append((name, t, res.rgba8))
        if engine == "numpy" and kind == "planes" and label in REFERENCE_MODELS and procs is None:
            references[label] = res.rgba8
    assert set(references) == set(REFERENCE_MODELS)

    def speed(name: str) -> float | None:
        return next((t for r, t, _ in rows if r == name), None)

    lp, sp = speed("llvmpipe"), speed("softpipe")
    print(f"`{command_line()}` on {platform.machine()}, {os.cpu_count()} cores, "
          f"numpy {np.__version__}, {size}x{size}, listing {shown_path(args.listing)}\n")
    for d, p in peers.items():
        if "skip" in p:
            print(f"- {d}: {p['skip']}")
        else:
            threads = f", LP_NUM_THREADS={p['lp_threads']}" if d == "llvmpipe" else ""
            print(f"- {d}: {p['renderer']}, GL {p['version']}{threads}, {p['passes']} ATIFS passes; best of "
                  f"{args.frames} glFinish-bracketed frames after {args.warmup} warm-up")
    print(f"- ps14: best of {args.repeat} runs of ps14.run per row; the numpy engine's frames on {processes} "
          f"processes (forked per frame, ps14.engines.forking) but in the row marked one process\n")
    print("| renderer | ms/frame | Mpixel/s | ratio vs llvmpipe | ratio vs softpipe | "
          + " | ".join(f"image diff vs ps14 {m} (8-bit steps)" for m in REFERENCE_MODELS) + " |")
    print("|---|---:|---:|---:|---:|" + "---|" * len(REFERENCE_MODELS))
    verdicts = []
    for name, seconds, img in rows:
        if seconds is None:
            print(f"| {name} | - | - | - | - | {failures[name]} |" + " |" * (len(REFERENCE_MODELS) - 1))
            continue
        diffs = {m: None if name == f"ps14 {m} numpy" else image_diff(img, ref) for m, ref in references.items()}
        print(f"| {name} | {seconds * 1e3:.1f} | {n / seconds / 1e6:.2f} | {ratio(seconds, lp)} | "
              f"{ratio(seconds, sp)} | " + " | ".join(fmt_diff(d) for d in diffs.values()) + " |")
        if name in peers:
            m = PEER_MODEL.get(name, "float32")
            diff = diffs[m]
            assert diff is not None
            ok = diff["mean"] <= TOLERANCE["mean"] and diff["gt2"] <= TOLERANCE["gt2"]
            verdicts.append(f"{name} {'agrees' if ok else 'DISAGREES'} with ps14 {m}")
    print(f"\nRatios are row time / peer time (above 1 = slower than the peer). Float tolerance for a peer: mean "
          f"<= {TOLERANCE['mean']} steps and at most {100 * TOLERANCE['gt2']:.0f}% of pixels off by more than 2 steps, "
          "against the ps14 model of that peer's texture filter: softpipe filters in float like ps14 float32; "
          "llvmpipe's RGBA8 sampler (gallivm lp_bld_sample_aos.c) uses 8-bit sub-texel weights and rounded "
          "integer lerps that return 8-bit texels, which ps14 float32-unorm8 models (FloatModel "
          "texel_filter=\"unorm8\"). Against plain float32 llvmpipe is off by a mean of about 0.4 steps: the "
          "chapter's _bx2 normal, reflection formula and dependent cube read magnify the filter's rounding. "
          "The shader arithmetic is float32 in all of them. "
          f"Verdict: {', '.join(verdicts) or 'no peer ran'}.")
    if args.rounds > 0 and "llvmpipe" in live and speed("ps14 r200 compiled") is not None:
        interleaved(args, listing, planes, textures)
    soft = next((img for r, _, img in rows if r == "softpipe" and img is not None), None)
    if soft is not None:
        # softpipe's outliers: texels its tile cache misreads (softpipe_tile_misreads), predicted.
        d = np.abs(soft.astype(np.int16) - references["float32"].astype(np.int16)).max(axis=-1)
        mask = softpipe_tile_misreads(size)
        print(f"\nsoftpipe's texture tile cache misreads a tap at {int(mask.sum())} predicted pixels "
              f"(softpipe_tile_misreads: 2x2 taps over four 32x32 tiles where one axis wraps, two of the "
              f"tiles on one entry of its 16-entry direct-mapped cache); {int((d[mask] > 0).sum())} of them "
              f"differ from ps14 float32 (max {int(d[mask].max()) if mask.any() else 0} steps), and "
              f"{int((d[~mask] > 2).sum())} pixels elsewhere differ by more than 2 steps (max elsewhere "
              f"{int(d[~mask].max())}).")
    return 0


if __name__ == "__main__":
    sys.exit(main())
