"""``ps14 texture``: convert textures between files, cube layouts and formats, and describe a file.

``convert`` reads an image (PNG, TGA, BMP, JPEG, EXR, HDR), a DDS file (2-D, cube or volume, with
its mips) or six face files, and writes an image, a cube layout, six files or a DDS file. Work is
done by :mod:`ps14.textures.io`, ``dds``, ``layouts`` and ``texture.generate_mips``; this module
only chooses what to call. Pixels travel as 8-bit (uint8, 0-255 UNORM) or float32 arrays; DDS
formats whose channels are not 8 bits wide are decoded to their float values first.
"""

from __future__ import annotations

import argparse
import os
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ps14.cli import example_help
from ps14.diagnostics import InputError
from ps14.limits import check_face
from ps14.outputs import OutputSet

IN_LAYOUTS: tuple[str, ...] = ("auto", "hcross", "vcross", "hstrip", "vstrip", "latlong", "angular")
OUT_LAYOUTS: tuple[str, ...] = ("hcross", "vcross", "hstrip", "vstrip", "latlong", "angular", "faces", "dds")

#: DDS formats ``convert --format`` can produce: (storage, channels taken from RGBA). Storage ``u8``
#: is 8-bit UNORM (:func:`ps14.textures.io.to_uint8`), ``f`` float, ``s`` the signed (bump) formats,
#: quantised by :func:`ps14.textures.formats.unit_to_codes`; their U, V, W, Q are R, G, B, A and the
#: luminance L of X8L8V8U8 / L6V5U5 is B, as the readers decode them (:mod:`ps14.textures.formats`).
#: Other formats need quantisation to raw n-bit channels that ``convert`` does not offer.
CONVERTIBLE: dict[str, tuple[str, str]] = {
    "A8R8G8B8": ("u8", "RGBA"), "X8R8G8B8": ("u8", "RGB"), "A8B8G8R8": ("u8", "RGBA"),
    "X8B8G8R8": ("u8", "RGB"), "R8G8B8": ("u8", "RGB"), "L8": ("u8", "L"), "A8L8": ("u8", "LA"),
    "A8": ("u8", "A"), "R16F": ("f", "R"), "G16R16F": ("f", "RG"), "A16B16G16R16F": ("f", "RGBA"),
    "R32F": ("f", "R"), "G32R32F": ("f", "RG"), "A32B32G32R32F": ("f", "RGBA"),
    "V8U8": ("s", "UV"), "Q8W8V8U8": ("s", "UVWQ"), "V16U16": ("s", "UV"), "X8L8V8U8": ("s", "UVL"),
    "L6V5U5": ("s", "UVL"),
}

#: RGBA channel indices that each ``CONVERTIBLE`` channel set takes.
_PICK: dict[str, list[int]] = {"RGBA": [0, 1, 2, 3], "RGB": [0, 1, 2], "L": [0], "LA": [0, 3], "A": [3], "R": [0],
                               "RG": [0, 1], "UV": [0, 1], "UVWQ": [0, 1, 2, 3], "UVL": [0, 1, 2]}

CONVERT_EXAMPLES = """  ps14 texture convert sky.exr sky_cross.png --layout hcross --size 64   # lat-long -> cross
  ps14 texture convert sky.exr sky.dds --cube --size 128                  # lat-long -> DDS cube
  ps14 texture convert cross.png 'sky_{face}.png'                         # vertical cross -> six files
  ps14 texture convert 'sky_{face}.png' sky.exr --layout latlong          # six files -> lat-long
  ps14 texture convert albedo.png albedo.dds --mips                       # 2-D DDS with a mip chain
  ps14 texture convert bump.exr bump.dds --format A16B16G16R16F
  ps14 texture convert dudv.exr dudv.dds --format V8U8                    # signed: [-1, 1] -> -127..127
  ps14 texture convert sky.exr view.png --exposure 0.25                   # HDR -> 8-bit, clipping reported
cube mode: on when the input is a DDS cube or a {face} pattern, or with --cube, --in-layout or
  --layout; face patterns use {face} (posx..negz), {short} (px..nz), {name} (+X..-Z) or {index} (0-5)
exit status: 0 written, 2 bad input or usage (nothing written)
"""

INFO_EXAMPLES = """  ps14 texture info sky.exr          # size, channels, value range, cube layout by aspect ratio
  ps14 texture info env.dds          # DDS: kind (2D/cube/volume), format, mip levels
  ps14 texture info 'sky_{face}.png' # six face files as one cube
exit status: 0 described, 2 missing, truncated or unsupported file
"""

EXAMPLES = """  ps14 texture info sky.exr
  ps14 texture convert sky.exr sky.dds --cube --size 64
"""


def add_parser(sub: argparse._SubParsersAction) -> argparse.ArgumentParser:
    """Register ``ps14 texture`` and its actions; returns the ``texture`` parser."""
    p = example_help(sub, "texture", None, EXAMPLES)
    actions = p.add_subparsers(dest="action", metavar="ACTION")
    c = example_help(actions, "convert", "convert between images, cube layouts, six faces and DDS files",
                     CONVERT_EXAMPLES)
    c.add_argument("input", metavar="IN", help="image, DDS file, or a six-face pattern such as sky_{face}.png")
    c.add_argument("output", metavar="OUT", help="image, .dds, or a six-face pattern")
    c.add_argument("--cube", action="store_true", help="treat an image input as a cube map (layout by aspect)")
    c.add_argument("--in-layout", choices=IN_LAYOUTS, default=None,
                   help="cube layout of an image input (default auto: by aspect ratio); implies --cube")
    c.add_argument("--layout", choices=OUT_LAYOUTS, default=None,
                   help="cube layout of the output (default hcross, faces for a {face} name, dds for .dds); "
                        "implies --cube")
    c.add_argument("--size", type=int, default=None, metavar="N", help="cube face size (resampled, filtered)")
    c.add_argument("--format", default=None, type=str.upper, metavar="D3DFMT",
                   help=f"DDS output format: {', '.join(CONVERTIBLE)} (default from the data); the signed "
                        f"formats store values in [-1, 1] (L in [0, 1]), clipping and reporting the rest")
    c.add_argument("--mips", action="store_true", help="DDS output: generate the full box-filtered mip chain")
    c.add_argument("--exposure", type=float, default=None, metavar="E",
                   help="scale the values before storing (default 1); 8-bit outputs clip at 1.0 after it, the "
                        "signed formats at -1 and 1, and the share of clipped channels is reported")
    i = example_help(actions, "info", "describe a texture file: kind, size, format, channels, mips, range",
                     INFO_EXAMPLES)
    i.add_argument("file", metavar="FILE", help="image, DDS file or six-face pattern")
    p.set_defaults(_texture_parser=p)
    return p


@dataclass(frozen=True)
class Pixels:
    """A texture as the CLI carries it.

    Attributes
    ----------
    kind: ``2d``, ``cube`` or ``volume``.
    levels: mip levels, largest first: (H, W, C), (6, N, N, C) or (D, H, W, C); uint8 (UNORM
        0-255) or float32.
    channels: channel names (C of them).
    describe: what was read, e.g. ``"DDS cube R5G6B5"``.
    """

    kind: str
    levels: list[NDArray[Any]]
    channels: tuple[str, ...]
    describe: str


# ----------------------------------------------------------------------------------------------
# Reading


def _dds_values(fmt_name: str, raw: NDArray[Any]) -> tuple[NDArray[Any], tuple[str, ...]]:
    """A DDS level as uint8 (formats of 8-bit unsigned channels) or float32 values, and channel names."""
    from ps14.textures import dds, formats

    info = dds.FORMATS[fmt_name]
    if info.is_float or (not info.signed and all(w == 8 for w in info.bit_widths)):
        return np.asarray(raw), info.channels
    tf = formats.get_format(fmt_name)
    unit = formats.unit_values(tf, formats.to_rgba(tf, raw, fmt_name)).astype(np.float32)
    if "L" in tf.source and not tf.signed:  # grey (L8, A8L8, L16); a bump luminance is a B below
        idx = [0] + ([3] if "A" in tf.source else [])
        names: tuple[str, ...] = tf.source
    else:
        idx = [c for c in range(4) if tf.present[c]]
        names = tuple("RGBA"[c] for c in idx)
    return np.ascontiguousarray(unit[..., idx]), names


def read_pixels(path: str, cube: bool = False, layout: str = "auto", size: int | None = None) -> Pixels:
    """Read a file (or six-face pattern) as :class:`Pixels`, as a cube when ``cube`` (or when it is one)."""
    from ps14.textures import dds, io, layouts

    if "{" in path:
        faces, info = layouts.read_cube(path, "auto", size)
        return Pixels("cube", [faces], info.channel_names, "six face files")
    if path.lower().endswith(".dds"):
        try:
            data = dds.read_dds(path)
        except dds.CompressedDdsError:
            data = None  # block-compressed 2-D: io.read_image decodes it below
        if data is not None:
            levels, names = [], data.info.channels
            for lv in data.levels:
                values, names = _dds_values(data.format, lv)
                levels.append(values)
            what = f"DDS {data.kind} {data.format}"
            if data.kind == "volume" and (cube or size is not None):
                raise InputError(f"{path}: is a DDS volume texture; it cannot be read as a cube map")
            if data.kind == "2d" and cube:
                faces = layouts.cube_from_image(levels[0], layout, size, name=path)  # type: ignore[arg-type]
                return Pixels("cube", [faces], names, what)
            if data.kind == "2d" and size is not None:
                raise InputError(f"{path}: --size resamples cube maps; this is a 2-D texture (give --cube "
                                 f"to read it as one)")
            if data.kind == "cube" and size is not None and size != levels[0].shape[1]:
                match = [lv for lv in levels if lv.shape[1] == size]
                levels = match[:1] if match else [layouts.resample_cube(levels[0], size)]
            return Pixels(data.kind, levels, names, what)
    image = io.read_image(path)
    what = f"{'float' if image.is_float else '8-bit'} image"
    if cube:
        faces = layouts.cube_from_image(image.pixels, layout, size, name=path)  # type: ignore[arg-type]
        return Pixels("cube", [faces], image.channel_names, what)
    if size is not None:
        raise InputError(f"{path}: --size resamples cube maps; give --cube (or a layout) to read the image "
                         f"as one (2-D resizing is not supported)")
    return Pixels("2d", [image.pixels], image.channel_names, what)


# ----------------------------------------------------------------------------------------------
# Writing


def _grey(channels: tuple[str, ...], c: int) -> bool:
    """Whether ``c`` channels named ``channels`` are grey (one channel other than A or R: L, Y or
    unnamed) or grey and alpha (two, the second named A: L,A of A8L8, Y,A of a grey-alpha image).
    A lone R (R32F, R16F) is a colour channel, as are two named otherwise (U,V of V8U8, R,G of
    G16R16 / G32R32F)."""
    if c == 1:
        return tuple(channels) not in (("A",), ("R",))
    return c == 2 and tuple(channels[1:2]) == ("A",)


def _rgba(level: NDArray[Any], channels: tuple[str, ...]) -> NDArray[Any]:
    """(..., C) channels named ``channels`` -> RGBA, missing channels as D3D reads them: grey is
    replicated to R, G, B; A8 is RGB = 0; a lone R or two colour channels are R(, G) with the rest 1; alpha is 1
    (docs/reference.md's missing-component table, as :func:`ps14.textures.formats.to_rgba`)."""
    c = level.shape[-1]
    one = 255 if level.dtype == np.uint8 else 1.0
    full = np.full(level.shape[:-1] + (1,), one, dtype=level.dtype)
    if c == 1 and tuple(channels) == ("R",):
        return np.concatenate([level, full, full, full], axis=-1)
    if c == 1 and not _grey(channels, c):
        return np.concatenate([np.zeros_like(level)] * 3 + [level], axis=-1)
    if c == 1:
        return np.concatenate([level, level, level, full], axis=-1)
    if c == 2 and _grey(channels, c):
        return np.concatenate([level[..., :1]] * 3 + [level[..., 1:]], axis=-1)
    if c == 2:
        return np.concatenate([level, full, full], axis=-1)
    if c == 3:
        return np.concatenate([level, full], axis=-1)
    return level


def _stored(level: NDArray[Any], fmt: str, channels: tuple[str, ...], where: str) -> NDArray[Any]:
    """The channels of ``level`` that :data:`CONVERTIBLE` format ``fmt`` stores, in its channel
    order, still unquantised (uint8 or float32)."""
    if fmt not in CONVERTIBLE:
        raise InputError(f"{where}: cannot convert to {fmt}; supported --format values: {', '.join(CONVERTIBLE)} "
                         f"(other formats need quantisation the library does not provide)")
    take = CONVERTIBLE[fmt][1]
    c = level.shape[-1]
    if take in ("L", "LA") and not _grey(channels, c):
        raise InputError(f"{where}: {fmt} needs a grey input (1 channel, or grey and alpha), got {c} channels "
                         f"({', '.join(channels)})")
    return _rgba(level, channels)[..., _PICK[take]]


def to_format(level: NDArray[Any], fmt: str, where: str, channels: tuple[str, ...] = ()) -> NDArray[Any]:
    """One level, its channels named ``channels`` (:attr:`Pixels.channels`), as the raw channels of
    a :data:`CONVERTIBLE` DDS format: uint8 for 8-bit UNORM, float32, or the signed formats' codes
    (:func:`ps14.textures.formats.unit_to_codes`: ``rint(clamp(x, -1, 1) * (2**(n-1) - 1))``, L
    ``rint(clamp(x, 0, 1) * (2**n - 1))``). 8-bit input means ``v / 255``."""
    from ps14.textures.formats import unit_to_codes
    from ps14.textures.io import to_uint8

    out = _stored(level, fmt, channels, where)
    storage = CONVERTIBLE[fmt][0]
    if storage == "u8":
        return np.ascontiguousarray(to_uint8(out))
    values = out.astype(np.float32) / np.float32(255.0) if out.dtype == np.uint8 else out.astype(np.float32)
    if storage == "s":
        return np.ascontiguousarray(unit_to_codes(fmt, values))
    return values


def _default_format(level: NDArray[Any]) -> str:
    from ps14.textures import dds

    c = level.shape[-1]
    if level.dtype != np.uint8 and c == 3:
        return "A32B32G32R32F"  # no 3-channel float format in D3D9: alpha 1 is added
    return dds.default_format(level.dtype, c)


def write_pixels(out: str, px: Pixels, layout: str | None, fmt: str | None, mips: bool) -> str:
    """Write :class:`Pixels`; returns a description of what was written."""
    from ps14.textures import dds, io, layouts
    from ps14.textures.texture import generate_mips

    is_dds = out.lower().endswith(".dds") and "{" not in out
    if not is_dds and (fmt is not None or mips):
        raise InputError(f"{out}: --{'format' if fmt is not None else 'mips'} applies to .dds outputs")
    if is_dds:
        if layout not in (None, "dds"):
            raise InputError(f"{out}: a .dds output is a DDS {px.kind} texture; --layout {layout} is for images")
        levels = list(generate_mips(px.levels[0], px.kind)) if mips else px.levels  # type: ignore[arg-type]
        name = fmt or _default_format(levels[0])
        raw = [to_format(lv, name, out, px.channels) for lv in levels]
        dds.write_dds(out, dds.DdsData(px.kind, name, raw))  # type: ignore[arg-type]
        return f"DDS {px.kind} {name}, {len(raw)} mip level{'s' if len(raw) > 1 else ''}"
    if px.kind == "volume":
        raise InputError(f"{out}: a volume texture can only be written as .dds")
    if os.path.splitext(out)[1].lower() in (".exr", ".hdr") and px.levels[0].dtype == np.uint8:
        # io.write_image casts to float as is; 8-bit texels mean v / 255.
        px = Pixels(px.kind, [lv.astype(np.float32) / np.float32(255.0) for lv in px.levels], px.channels,
                    px.describe)
    if px.kind == "2d":
        if layout == "dds":
            raise InputError(f"{out}: --layout dds needs a .dds output")
        io.write_image(out, px.levels[0])
        return "2-D image"
    chosen = layout or ("faces" if "{" in out else "hcross")
    if chosen == "dds":
        raise InputError(f"{out}: --layout dds needs a .dds output")
    if chosen == "faces" and "{" not in out:
        raise InputError(f"{out}: --layout faces needs a name with a placeholder, e.g. sky_{{face}}.png")
    layouts.write_cube(out, px.levels[0], chosen)  # type: ignore[arg-type]
    return f"cube map, {chosen}"


def eight_bit_output(out: str, fmt: str | None, level: NDArray[Any]) -> bool:
    """Whether ``out`` stores 8-bit channels (an 8-bit image file, or a DDS of an 8-bit format)."""
    if out.lower().endswith(".dds") and "{" not in out:
        return CONVERTIBLE.get(fmt or _default_format(level), ("f", ""))[0] == "u8"
    return os.path.splitext(out.replace("{", "").replace("}", ""))[1].lower() not in (".exr", ".hdr")


def _signed_clipping(px: Pixels, out: str, fmt: str, exposure: float | None) -> Any:
    """The :class:`~ps14.cubemaps.api.ClipReport` of storing ``px`` in signed format ``fmt``:
    the share of stored channels outside [-1, 1] (the unsigned L outside [0, 1]), peak magnitude."""
    from ps14.cubemaps.api import ClipReport
    from ps14.textures import dds

    low = np.array([-1.0 if s else 0.0 for s in dds.FORMATS[fmt].channel_signed])
    stored = [_stored(lv, fmt, px.channels, out) for lv in px.levels]
    values = [np.asarray(v, np.float64) / (255.0 if v.dtype == np.uint8 else 1.0) for v in stored]
    outside = sum(int(np.count_nonzero((v < low) | (v > 1.0))) for v in values)
    total = sum(v.size for v in values)
    peak = max(float(np.abs(v[np.isfinite(v)]).max(initial=0.0)) for v in values)
    bounds = "to [-1, 1]" + (" (L to [0, 1])" if "L" in dds.FORMATS[fmt].channels else "")
    return ClipReport(1.0 if exposure is None else float(exposure), outside / total if total else 0.0, peak, bounds)


def exposed(px: Pixels, out: str, fmt: str | None, exposure: float | None) -> tuple[Pixels, Any]:
    """``px`` scaled by ``exposure`` (8-bit input read as v / 255 first), and the
    :class:`~ps14.cubemaps.api.ClipReport` of storing float values in an 8-bit ``out`` or of storing
    any values in a signed DDS format (None when nothing is quantised from floats: float output, or
    8-bit in and out at exposure 1)."""
    from ps14.cubemaps.api import ClipReport

    levels = px.levels
    if exposure is not None and exposure != 1.0:
        levels = [(lv.astype(np.float32) / np.float32(255.0) if lv.dtype == np.uint8 else lv) * np.float32(exposure)
                  for lv in levels]
        px = Pixels(px.kind, levels, px.channels, px.describe)
    if fmt is not None and CONVERTIBLE.get(fmt, ("", ""))[0] == "s" and out.lower().endswith(".dds"):
        return px, _signed_clipping(px, out, fmt, exposure)
    if levels[0].dtype == np.uint8 or not eight_bit_output(out, fmt, levels[0]):
        return px, None
    values = np.concatenate([np.asarray(lv, dtype=np.float64).reshape(-1) for lv in levels])
    finite = values[np.isfinite(values)]
    over = float(np.mean(values > 1.0)) if values.size else 0.0
    return px, ClipReport(1.0 if exposure is None else float(exposure), over, float(finite.max(initial=0.0)))


# ----------------------------------------------------------------------------------------------
# Describing


def _range_text(level: NDArray[Any], names: tuple[str, ...]) -> str:
    """Per-channel value range in D3D values (8-bit channels / 255), with the non-finite count."""
    x = level.astype(np.float64) / (255.0 if level.dtype == np.uint8 else 1.0)
    flat = x.reshape(-1, x.shape[-1])
    bad = int(np.count_nonzero(~np.isfinite(flat).all(axis=1)))
    parts = []
    for c in range(flat.shape[1]):
        col = flat[:, c][np.isfinite(flat[:, c])]
        label = names[c] if c < len(names) else str(c)
        parts.append(f"{label} {col.min():.4g}..{col.max():.4g}" if col.size else f"{label} (no finite values)")
    text = ", ".join(parts)
    return text + (f"; {bad} texel(s) with NaN or inf" if bad else "")


def _face_size(layout: str, width: int, height: int) -> int:
    return {"hcross": width // 4, "vcross": width // 3, "hstrip": height, "vstrip": width}.get(layout, width // 4)


def describe(path: str) -> list[str]:
    """``key: value`` lines describing a texture file."""
    from ps14.textures import dds, io, layouts

    lines = [f"file: {path}"]
    if "{" in path:
        faces, info = layouts.read_cube(path, "auto", None)
        n = faces.shape[1]
        lines += ["kind: cube (six face files)", f"size: {n}x{n} per face", f"channels: {faces.shape[-1]} "
                  f"({', '.join(info.channel_names)})", f"storage: {'float32' if info.is_float else '8-bit'}",
                  "mips: 1", f"range: {_range_text(faces, info.channel_names)}"]
        return lines
    data = None
    if path.lower().endswith(".dds"):
        try:
            data = dds.read_dds(path)
        except dds.CompressedDdsError:
            data = None
    if data is not None:
        size = f"{data.width}x{data.height}" + (f"x{data.depth}" if data.kind == "volume" else "")
        kinds = {"2d": "2D texture", "cube": "cube map", "volume": "volume texture"}
        values, names = _dds_values(data.format, data.levels[0])
        bits = "/".join(str(b) for b in data.info.bit_widths)
        lines += [f"kind: {kinds[data.kind]} (DDS)", f"size: {size}" + (" per face" if data.kind == "cube" else ""),
                  f"format: {data.format} ({bits} bits per channel, {data.info.bits} bits per texel)",
                  f"channels: {len(data.info.channels)} ({', '.join(data.info.channels)})",
                  f"mips: {len(data.levels)}", f"range: {_range_text(values, names)}"]
        return lines
    image = io.read_image(path)
    w, h = image.width, image.height
    layout = layouts.detect_layout(w, h)
    cube = (f"{layout} by its aspect ratio (faces {_face_size(layout, w, h)}x{_face_size(layout, w, h)} "
            f"when read as a cube map)" if layout else "none (its aspect ratio fits no cube layout)")
    fmt = _default_format(image.pixels) if image.pixels.shape[-1] != 3 or image.is_float else "X8R8G8B8"
    lines += ["kind: 2D image", f"size: {w}x{h}",
              f"format: {os.path.splitext(path)[1].lstrip('.').upper()} file, "
              f"{'float' if image.is_float else '8-bit'} (loads as {fmt})",
              f"channels: {image.channels} ({', '.join(image.channel_names)})", "mips: 1",
              f"range: {_range_text(image.pixels, image.channel_names)}", f"cube layout: {cube}"]
    return lines


def run(args: argparse.Namespace) -> int:
    """Run ``ps14 texture ACTION``; 0 on success (input errors raise InputError: exit 2)."""
    if not getattr(args, "action", None):
        import sys

        args._texture_parser.print_help(sys.stderr)
        return 2
    if args.action == "info":
        for line in describe(str(args.file)):
            print(line)
        return 0
    if args.size is not None:
        check_face(args.size, "--size")
    src, out = str(args.input), str(args.output)
    if args.format is not None and args.format not in CONVERTIBLE:
        raise InputError(f"--format {args.format}: supported: {', '.join(CONVERTIBLE)}")
    if args.exposure is not None and not (np.isfinite(args.exposure) and args.exposure > 0):
        raise InputError(f"--exposure must be a finite number > 0, got {args.exposure}")
    cube = bool(args.cube or args.in_layout is not None or args.layout is not None or "{" in out)
    px = read_pixels(src, cube, args.in_layout or "auto", args.size)
    px, clip = exposed(px, out, args.format, args.exposure)
    with OutputSet():
        what = write_pixels(out, px, args.layout, args.format, args.mips)
    shape = px.levels[0].shape
    size = {"cube": f"{shape[2]}x{shape[1]} per face", "2d": f"{shape[1]}x{shape[0]}",
            "volume": f"{shape[2]}x{shape[1]}x{shape[0]}"}[px.kind]
    print(f"wrote {out}: {what} ({size}) from {src} ({px.describe})" + (f"; {clip}" if clip is not None else ""))
    return 0
