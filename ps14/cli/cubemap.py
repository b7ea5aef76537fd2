"""``ps14 cubemap``: build diffuse and reflection cube maps from lights or a light probe, into a file.

``ps14 cubemap diffuse`` runs Brennan's per-light builder (:func:`ps14.cubemaps.diffuse_from_lights`)
or a probe method (:func:`ps14.cubemaps.api.diffuse_cube_from_probe`); ``ps14 cubemap reflect``
the matching reflection map (:func:`ps14.cubemaps.reflection_from_lights`, or the probe resampled by
:func:`ps14.cubemaps.api.reflection_cube`). The output file's extension picks what is stored:
8-bit images (PNG, TGA, BMP, JPEG) and 8-bit DDS get ``to_unorm8`` with a clip report; EXR/HDR (and
float DDS formats) keep the float values unclipped. Every output is written atomically, and any
input error stops before anything is written.
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ps14.cli import example_help
from ps14.cli.lightfile import LIGHT_SYNTAX, load_lights, parse_light, parse_vec3
from ps14.cubemaps.lights import Accumulate
from ps14.diagnostics import InputError
from ps14.limits import check_face
from ps14.outputs import OutputSet

#: Cube layouts of image outputs (DDS outputs are always a DDS cube).
LAYOUTS: tuple[str, ...] = ("hcross", "vcross", "hstrip", "vstrip", "latlong", "angular", "faces")
#: DDS formats the commands write: 8-bit (clipped, with a report) or float (values kept).
DDS_FORMATS: tuple[str, ...] = ("X8R8G8B8", "A8R8G8B8", "A16B16G16R16F", "A32B32G32R32F")
_FLOAT_IMAGES = (".exr", ".hdr")

DIFFUSE_EXAMPLES = f"""  ps14 cubemap diffuse --light directional:0,-1,1:1,0.5,0.2 --ambient 0.1,0.1,0.1 -o diffuse.png
  ps14 cubemap diffuse --lights scene.toml --size 64 --accumulate hardware -o diffuse.dds
  ps14 cubemap diffuse --light point:0,4,-2:1,1,1:1,0,0.05:20 -o diffuse.exr --layout vcross
  ps14 cubemap diffuse --probe sky.exr --method sh9 --window hann --exposure 0.5 -o irradiance.png
  ps14 cubemap diffuse --probe sky.exr --method brute --input-size 32 -o irradiance.exr
--light syntax (repeatable):  {LIGHT_SYNTAX}
  (direction = the way the light travels; colours default to 1,1,1)
light file (TOML; JSON {{"ambient": [...], "lights": [{{...}}]}} is the same):
  ambient = [0.1, 0.1, 0.1]
  [[light]]
  type = "directional"
  direction = [0, -1, 1]
  color = [1, 0.5, 0.2]
  [[light]]
  type = "point"
  position = [0, 4, -2]
  attenuation = [1, 0, 0.05]
  range = 20
output: .png/.tga/.bmp/.jpg are 8-bit (clip report printed), .exr/.hdr keep float values,
  .dds is X8R8G8B8 unless --format says otherwise; a name with {{face}} writes six files
exit status: 0 written, 2 bad input or usage (nothing written)
"""

REFLECT_EXAMPLES = f"""  ps14 cubemap reflect --light directional:0,-1,1:1,0.5,0.2 --exponent 64 -o reflect.png
  ps14 cubemap reflect --lights scene.toml --size 128 -o reflect.exr
  ps14 cubemap reflect --probe sky.exr --size 64 --exposure 0.5 -o reflect.dds
--light syntax (repeatable):  {LIGHT_SYNTAX}
light files: as for ps14 cubemap diffuse (see its --help)
exit status: 0 written, 2 bad input or usage (nothing written)
"""

EXAMPLES = """  ps14 cubemap diffuse --light directional:0,-1,1 -o diffuse.png
  ps14 cubemap reflect --probe sky.exr --size 64 -o reflect.exr
  ps14 cubemap diffuse --help      # light syntax, light files, outputs
"""


def _add_output_options(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("output")
    g.add_argument("-o", "--output", required=True, metavar="OUT",
                   help="file to write: .png/.tga/.bmp/.jpg (8-bit), .exr/.hdr (float), .dds, or a name "
                        "with {face} for six files")
    g.add_argument("--size", type=int, default=32, metavar="N", help="face size in texels (default 32)")
    g.add_argument("--layout", choices=LAYOUTS, default=None,
                   help="image layout (default hcross; 'faces' when OUT has {face}); ignored for .dds")
    g.add_argument("--format", choices=DDS_FORMATS, default=None, type=str.upper,
                   help="DDS output format (default X8R8G8B8); float formats keep values above 1")
    g.add_argument("--exposure", type=float, default=None, metavar="E",
                   help="scale before storing (default 1); 8-bit outputs clip at 1.0 after it")


def _add_light_options(p: argparse.ArgumentParser) -> argparse._ArgumentGroup:
    g = p.add_argument_group("lights (Brennan's builder)")
    g.add_argument("--lights", metavar="FILE", help="TOML or JSON light file (schema in the examples)")
    g.add_argument("--light", action="append", metavar="SPEC", help=f"a light: {LIGHT_SYNTAX}")
    g.add_argument("--ambient", metavar="R,G,B", help="clear colour (overrides the light file's ambient)")
    g.add_argument("--accumulate", choices=("float", "hardware"), default=None,
                   help="float sum (default) or the 8-bit saturating per-light blend of the hardware")
    g.add_argument("--center", metavar="X,Y,Z", help="where point lights are evaluated (default 0,0,0)")
    return g


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``ps14 cubemap`` and its actions; returns the ``cubemap`` parser."""
    p = example_help(sub, "cubemap", None, EXAMPLES)
    actions = p.add_subparsers(dest="action", metavar="ACTION")

    d = example_help(actions, "diffuse", "diffuse (irradiance) cube map from lights or a light probe",
                     DIFFUSE_EXAMPLES)
    _add_light_options(d)
    g = d.add_argument_group("light probe")
    g.add_argument("--probe", metavar="FILE",
                   help="probe image in any cube layout (lat-long, angular, cross, strip, DDS cube)")
    g.add_argument("--method", choices=("brute", "sh9", "sh25"), default=None,
                   help="brute-force cosine convolution, or SH with 9 or 25 coefficients (default sh9)")
    g.add_argument("--window", choices=("hann", "lanczos", "sinc4"), default=None,
                   help="SH deringing window (sh9/sh25 only)")
    g.add_argument("--input-size", type=int, default=None, metavar="N",
                   help="resample the probe to faces of N first (default 64; 0 keeps its resolution)")
    g.add_argument("--progress", action="store_true",
                   help="progress bar for brute force (shown anyway when stderr is a terminal)")
    _add_output_options(d)

    r = example_help(actions, "reflect", "reflection cube map from the same lights, or a probe resampled",
                     REFLECT_EXAMPLES)
    lg = _add_light_options(r)
    lg.add_argument("--exponent", type=float, default=None, metavar="P",
                    help="Phong exponent of each light's highlight (default 32)")
    g = r.add_argument_group("light probe")
    g.add_argument("--probe", metavar="FILE", help="probe image in any cube layout, resampled to --size")
    _add_output_options(r)
    p.set_defaults(_cubemap_parser=p)
    return p


# ----------------------------------------------------------------------------------------------
# Inputs


def _check_output(args: argparse.Namespace) -> tuple[str, str, str | None]:
    """(path, layout, DDS format or None) after checking them, before any work is done."""
    from ps14.cubemaps.lights import check_size
    from ps14.textures.io import WRITE_EXTENSIONS

    check_size(args.size, "--size")
    out = str(args.output)
    ext = os.path.splitext(out)[1].lower()
    if ext not in WRITE_EXTENSIONS:
        raise InputError(f"{out}: cannot write type {ext or '(no extension)'!r}; use "
                         f"{' '.join(e for e in WRITE_EXTENSIONS)}")
    if ext == ".dds":
        if "{" in out:
            raise InputError(f"{out}: a DDS cube is one file; use {{face}} with an image type")
        return out, "dds", args.format or "X8R8G8B8"
    if args.format is not None:
        raise InputError(f"{out}: --format applies to .dds outputs; for images the extension decides "
                         f"(.exr/.hdr float, others 8-bit)")
    layout = args.layout or ("faces" if "{" in out else "hcross")
    if layout == "faces" and "{" not in out:
        raise InputError(f"{out}: --layout faces needs a name with a placeholder, e.g. sky_{{face}}.png")
    return out, layout, None


def _gather_lights(args: argparse.Namespace) -> tuple[list[Any], tuple[float, float, float]]:
    """Lights and ambient from --lights, --light and --ambient."""
    lights: list[Any] = []
    ambient: tuple[float, float, float] | None = None
    if args.lights:
        found = load_lights(args.lights)
        lights.extend(found.lights)
        ambient = found.ambient
    lights.extend(parse_light(spec) for spec in (args.light or []))
    if args.ambient is not None:
        ambient = parse_vec3(args.ambient, "--ambient")
    if not lights and ambient is None:
        raise InputError("no lights: give --lights FILE, --light SPEC or --ambient R,G,B, or --probe FILE "
                         "(see ps14 cubemap diffuse --help)")
    return lights, ambient or (0.0, 0.0, 0.0)


def _check_sources(args: argparse.Namespace, probe_only: tuple[str, ...]) -> bool:
    """True for a probe source; InputError when probe and light options are mixed."""
    light_opts = [name for name in ("lights", "light", "ambient", "accumulate", "center", "exponent")
                  if getattr(args, name, None) is not None]
    if args.probe is not None:
        if light_opts:
            raise InputError(f"--probe cannot be combined with --{light_opts[0]}: a map comes from a probe "
                             f"or from lights")
        return True
    used = [name for name in probe_only if getattr(args, name.replace("-", "_"), None) not in (None, False)]
    if used:
        raise InputError(f"--{used[0]} applies to --probe")
    if args.exposure is not None and args.accumulate == "hardware":
        raise InputError("--exposure does not apply to --accumulate hardware (the passes are already 8-bit)")
    return False


def _center(args: argparse.Namespace) -> tuple[float, float, float]:
    return parse_vec3(args.center, "--center") if args.center is not None else (0.0, 0.0, 0.0)


def _named(err: InputError, path: str) -> InputError:
    """The error with the probe file named first (the builders say "probe ...")."""
    text = str(err)
    return err if text.startswith(path) else InputError(f"{path}: {text}")


def _probe_diffuse(args: argparse.Namespace) -> NDArray[Any]:
    """E/pi float faces of the probe by the chosen method."""
    from ps14.cubemaps.api import diffuse_cube_from_probe
    from ps14.textures.api import texture_pixels

    method = args.method or "sh9"
    options: dict[str, Any] = {}
    if method == "brute":
        if args.window is not None:
            raise InputError("--window applies to the SH methods (sh9, sh25), not brute")
        options["progress"] = bool(args.progress or sys.stderr.isatty())
    elif args.window is not None:
        options["window"] = args.window
    input_size = 64 if args.input_size is None else args.input_size
    if input_size < 0:
        raise InputError(f"--input-size must be >= 1 (or 0 to keep the probe's resolution), got {input_size}")
    if input_size:
        check_face(input_size, "--input-size")
    probe = str(args.probe)
    try:
        tex = diffuse_cube_from_probe(probe, size=args.size, method=method, format="A32B32G32R32F",
                                      input_size=input_size or None, **options)
    except InputError as err:
        raise _named(err, probe) from None
    assert not isinstance(tex, tuple)
    return np.asarray(texture_pixels(tex))[..., :3]


def _probe_reflect(args: argparse.Namespace) -> NDArray[Any]:
    """The probe resampled to --size, float faces (negatives of lossy EXR clamped, NaN refused)."""
    from ps14.cubemaps.api import reflection_cube
    from ps14.cubemaps.sh import check_probe
    from ps14.textures import layouts
    from ps14.textures.api import texture_pixels

    probe = str(args.probe)
    try:
        faces, _ = layouts.read_cube(probe, "auto", args.size)
        check_probe(faces, f"{probe}: probe", negative="clamp")
        tex = reflection_cube(probe=np.maximum(faces, 0), size=args.size, format="A32B32G32R32F")
    except InputError as err:
        raise _named(err, probe) from None
    return np.asarray(texture_pixels(tex))[..., :3]


# ----------------------------------------------------------------------------------------------
# Output


def write_faces(out: str, faces: NDArray[Any], layout: str, dds_format: str | None, exposure: float) -> str:
    """Store float (or 8-bit hardware) faces in ``out``; returns the clip report line.

    8-bit outputs go through :func:`ps14.cubemaps.api.to_unorm8` (clamp, round, report); float
    outputs are ``faces * exposure`` unclipped.
    """
    from ps14.cubemaps.api import to_unorm8
    from ps14.textures import layouts

    ext = os.path.splitext(out)[1].lower()
    float_out = ext in _FLOAT_IMAGES or (dds_format is not None and dds_format.endswith("F"))
    data: NDArray[Any]
    if faces.dtype == np.uint8:  # --accumulate hardware: already the 8-bit render target
        saturated = float(np.mean(faces == 255))
        report = f"8-bit hardware accumulation: {100 * saturated:.2f}% of texel channels saturated at 255"
        data = faces.astype(np.float32) / np.float32(255.0) if float_out else faces
    elif float_out:
        # Scaled in float64 first: a float32 file cannot hold what overflows float32, and an
        # exposure that gets there is refused rather than stored as inf.
        scaled = np.asarray(faces, dtype=np.float64) * exposure
        peak = float(scaled.max(initial=0.0))
        if peak > float(np.finfo(np.float32).max):
            raise InputError(f"--exposure {exposure:g}: the scaled map peaks at {peak:.4g}, beyond the largest "
                             f"float32 value ({float(np.finfo(np.float32).max):.4g}) a float file holds")
        data = scaled.astype(np.float32)
        over = float(np.mean(data > 1.0))
        report = (f"float output, values kept (exposure {exposure:g}, peak {peak:.4g}; "
                  f"{100 * over:.2f}% of texel channels above 1.0 would clip in 8 bits)")
    else:
        data, clip = to_unorm8(faces, exposure)
        report = str(clip)
    if dds_format is not None:
        if dds_format.startswith("A"):  # formats with alpha: opaque
            one = np.float32(1.0) if float_out else np.uint8(255)
            data = np.concatenate([data, np.full(data.shape[:-1] + (1,), one, dtype=data.dtype)], axis=-1)
        layouts.write_cube(out, data, "dds", dds_format=dds_format)
    else:
        layouts.write_cube(out, data, layout)  # type: ignore[arg-type]
    return report


def run(args: argparse.Namespace) -> int:
    """Run ``ps14 cubemap ACTION``; 0 on success (input errors raise InputError: exit 2)."""
    if not getattr(args, "action", None):
        args._cubemap_parser.print_help(sys.stderr)
        return 2
    from ps14.cubemaps import diffuse_from_lights, reflection_from_lights

    diffuse = args.action == "diffuse"
    probe_only = ("method", "window", "input-size", "progress") if diffuse else ()
    from_probe = _check_sources(args, probe_only)
    out, layout, dds_format = _check_output(args)
    exposure = 1.0 if args.exposure is None else float(args.exposure)
    if not np.isfinite(exposure) or exposure <= 0:
        raise InputError(f"--exposure must be a finite number > 0, got {args.exposure}")
    if from_probe:
        faces = _probe_diffuse(args) if diffuse else _probe_reflect(args)
        source = f"probe {args.probe}" + (f" ({args.method or 'sh9'})" if diffuse else "")
    else:
        lights, ambient = _gather_lights(args)
        accumulate: Accumulate = "hardware" if args.accumulate == "hardware" else "float"
        if diffuse:
            faces = diffuse_from_lights(lights, ambient=ambient, size=args.size, accumulate=accumulate,
                                        center=_center(args))
        else:
            exponent = 32.0 if args.exponent is None else args.exponent
            faces = reflection_from_lights(lights, size=args.size, exponent=exponent, ambient=ambient,
                                           accumulate=accumulate, center=_center(args))
        source = f"{len(lights)} light{'s' if len(lights) != 1 else ''}"
    with OutputSet():
        report = write_faces(out, np.asarray(faces), layout, dds_format, exposure)
    where = f"DDS {dds_format}" if dds_format else layout
    print(f"wrote {out}: {args.action} cube map {args.size}x{args.size} from {source} ({where})")
    print(f"  {report}")
    return 0
