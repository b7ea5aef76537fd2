"""Image files to and from numpy arrays: PNG, TGA, BMP, JPEG, OpenEXR, Radiance HDR and DDS.

Everything except DDS goes through OpenImageIO; uncompressed DDS (with cube maps, volumes and mip
chains) goes through :mod:`ps14.textures.dds`, and OpenImageIO reads block-compressed 2-D DDS.

Array conventions
-----------------
Pixels are ``(H, W, C)``: row 0 is the top of the image, column 0 the left, ``C`` is 1-4 channels
in the file's order (normally R, G, B, A; grey files have one channel). 8-bit files give uint8
(0-255); half, float and RGBE files give float32 in the file's own units (linear radiance for HDR
and EXR); 16-bit integer files (16-bit PNG) give float32 scaled to [0, 1].

Every problem with a file is an :class:`~ps14.diagnostics.InputError` whose message starts with
the path: ``"<path>: <reason>"``.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
import OpenImageIO as oiio
from numpy.typing import NDArray

from ps14.diagnostics import InputError
from ps14.limits import check_image
from ps14.outputs import OutputSet
from ps14.textures import dds

#: Extensions :func:`read_image` accepts, lower case with the dot.
READ_EXTENSIONS: tuple[str, ...] = (".png", ".tga", ".bmp", ".jpg", ".jpeg", ".exr", ".hdr", ".dds")
#: Extensions :func:`write_image` accepts.
WRITE_EXTENSIONS: tuple[str, ...] = (".png", ".tga", ".bmp", ".jpg", ".jpeg", ".exr", ".hdr", ".dds")
_EIGHT_BIT = (".png", ".tga", ".bmp", ".jpg", ".jpeg")


@dataclass(frozen=True)
class Image:
    """A decoded 2-D image.

    Attributes
    ----------
    pixels: (H, W, C) uint8 (8-bit files, values 0-255) or float32 (float and HDR files, linear
        values; 16-bit integer files scaled to [0, 1]). Row 0 is the top row.
    channel_names: one name per channel, e.g. ``("R", "G", "B")``, as the file names them
        (OpenImageIO calls grey channels ``"Y"``; DDS gives the D3DFMT channel letters).
    path: the file it came from.
    is_float: True for float32 pixels.
    """

    pixels: NDArray[Any]
    channel_names: tuple[str, ...]
    path: str
    is_float: bool

    @property
    def height(self) -> int:
        """Rows."""
        return int(self.pixels.shape[0])

    @property
    def width(self) -> int:
        """Columns."""
        return int(self.pixels.shape[1])

    @property
    def channels(self) -> int:
        """Channel count C."""
        return int(self.pixels.shape[2])


def _ext(path: str) -> str:
    return os.path.splitext(path)[1].lower()


def _check_readable(name: str) -> None:
    if not os.path.exists(name):
        raise InputError(f"{name}: no such file")
    if os.path.isdir(name):
        raise InputError(f"{name}: is a folder, not an image file")
    ext = _ext(name)
    if ext not in READ_EXTENSIONS:
        raise InputError(f"{name}: unsupported image type {ext or '(no extension)'!r}; "
                         f"supported: {' '.join(READ_EXTENSIONS)}")


def _oiio_error(inp: object | None = None) -> str:
    """OpenImageIO's message for the last failure, first line only (the rest repeats it)."""
    text = ""
    try:
        if inp is not None:
            text = str(inp.geterror())  # type: ignore[attr-defined]
        text = text or str(oiio.geterror())
    except UnicodeDecodeError:
        # The message quotes bytes of a damaged header that are not UTF-8 (OpenImageIO hands it
        # over as UTF-8 text); the reason is then the damage itself.
        return "the file's header is damaged"
    lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
    return lines[0] if lines else "unknown decode error"


def _one_thread() -> None:
    """OpenImageIO on the calling thread alone: its process-wide ``threads`` attribute set to 1 and
    ``exr_threads`` to -1 (no OpenEXR pool; 1 would start one worker), once; they stay so, as
    restoring them would start the pools. ps14's images are small (reading
    the city.exr probe, 1024x512, measured 84 ms with the default pool and 47 ms on one thread),
    and OpenImageIO's pool threads, once started, stay for the life of the process, which then
    keeps the numpy engine from sharing frames between forked processes
    (:mod:`ps14.engines.forking`)."""
    global _ONE_THREAD
    if not _ONE_THREAD:
        oiio.attribute("threads", 1)
        oiio.attribute("exr_threads", -1)
        _ONE_THREAD = True


_ONE_THREAD = False


@contextlib.contextmanager
def _c_stderr_muted() -> Iterator[None]:
    """File descriptor 2 pointed at /dev/null for the duration: libpng prints its own
    ``libpng error: ...`` line there before OpenImageIO reports the same reason, which ps14 then
    puts in its one-line error; without this a damaged PNG would print two lines."""
    import sys

    try:
        sys.stderr.flush()
        saved = os.dup(2)
    except (OSError, ValueError):  # no real descriptor 2 (embedded use): nothing to mute
        yield
        return
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(devnull, 2)
        finally:
            os.close(devnull)
        yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


def _read_oiio(name: str) -> Image:
    with _c_stderr_muted():
        return _read_oiio_loud(name)


def _read_oiio_loud(name: str) -> Image:
    _one_thread()
    # Keep alpha as stored: texture texels are not premultiplied, and OpenImageIO would otherwise
    # premultiply PNG/TGA colour by alpha on reading.
    config = oiio.ImageSpec()
    config.attribute("oiio:UnassociatedAlpha", 1)
    inp = oiio.ImageInput.open(name, config)
    if inp is None:
        raise InputError(f"{name}: cannot decode ({_oiio_error()})")
    try:
        spec = inp.spec()
        nch = int(spec.nchannels)
        if not 1 <= nch <= 4:
            raise InputError(f"{name}: has {nch} channels; images must have 1 to 4")
        base = spec.format.basetype
        is_float = base != oiio.UINT8
        # The header's size is checked before read_image allocates it: a damaged or hostile header
        # may declare any size.
        check_image(name, int(spec.width), int(spec.height), nch, 4 if is_float else 1)
        pixels = inp.read_image(0, 0, 0, nch, "float" if is_float else "uint8")
        # Truncated JPEGs still return (garbage-filled) pixels, so the error flag is what counts.
        if pixels is None or inp.has_error:
            raise InputError(f"{name}: cannot decode, the file is damaged or truncated ({_oiio_error(inp)})")
        try:
            names = tuple(str(c) for c in spec.channelnames)
        except UnicodeDecodeError:
            raise InputError(f"{name}: cannot decode, the channel names are damaged (not UTF-8)") from None
    finally:
        inp.close()
    arr = np.asarray(pixels)
    if arr.ndim == 2:
        arr = arr[:, :, None]
    if arr.ndim != 3:
        raise InputError(f"{name}: not a 2-D image (pixel array of shape {arr.shape})")
    arr = np.ascontiguousarray(arr, dtype=np.float32 if is_float else np.uint8)
    return Image(arr, names, name, is_float)


def read_image(path: str | os.PathLike[str]) -> Image:
    """Read a 2-D image file.

    Parameters
    ----------
    path: a ``.png .tga .bmp .jpg .jpeg .exr .hdr .dds`` file. For DDS, level 0 of a 2-D texture
        (raw texel values of its D3DFMT format; read :func:`ps14.textures.dds.read_dds` for mips,
        or :func:`ps14.textures.layouts.read_cube` for cube maps).

    Returns
    -------
    :class:`Image` with (H, W, C) pixels, see the module docstring for dtypes and ranges.

    Raises
    ------
    InputError: ``"<path>: <reason>"`` for a missing file, an unsupported extension, a file that
        does not decode (damaged or truncated), more than 4 channels, or a DDS cube/volume.
    """
    name = os.fspath(path)
    _check_readable(name)
    if _ext(name) == ".dds":
        try:
            data = dds.read_dds(name)
        except dds.CompressedDdsError:
            # Block-compressed 2-D DDS: OpenImageIO decodes DXTn/BCn to 8-bit RGBA.
            return _read_oiio(name)
        if data.kind != "2d":
            raise InputError(f"{name}: is a DDS {data.kind} texture, not a 2-D image; read it with "
                             f"layouts.read_cube (cube) or dds.read_dds")
        level = data.levels[0]
        return Image(np.ascontiguousarray(level), data.info.channels, name, data.info.is_float)
    return _read_oiio(name)


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike[str], image: tuple[int, int, int] | None = None) -> Iterator[str]:
    """Yield a temporary file name beside ``path`` (same extension) for a writer to fill.

    The file is part of the active :class:`ps14.outputs.OutputSet` (or a set of its own), so it is
    verified (``image``: ``(width, height, channels)`` read back) and renamed into place only when
    every output of the set succeeded; if the body raises, nothing is left behind.
    """
    with OutputSet.join() as outs:
        yield str(outs.reserve(path, image=image))


def _as_hwc(name: str, pixels: NDArray[Any]) -> NDArray[Any]:
    arr = np.asarray(pixels)
    if arr.ndim == 2:
        arr = arr[:, :, None]
    if arr.ndim != 3 or arr.shape[0] == 0 or arr.shape[1] == 0:
        raise InputError(f"{name}: pixels must be (H, W) or (H, W, C), got shape {arr.shape}")
    if not 1 <= arr.shape[2] <= 4:
        raise InputError(f"{name}: {arr.shape[2]} channels; image files take 1 to 4")
    return arr


def to_uint8(pixels: NDArray[Any]) -> NDArray[np.uint8]:
    """8-bit pixels: uint8 unchanged; floats clamped to [0, 1] and rounded to ``round(255 v)``.

    NaN becomes 0. Other integer types are clipped to 0-255.
    """
    arr = np.asarray(pixels)
    if arr.dtype == np.uint8:
        return arr
    if arr.dtype.kind == "f":
        v = np.nan_to_num(arr.astype(np.float64), nan=0.0)
        return np.rint(np.clip(v, 0.0, 1.0) * 255.0).astype(np.uint8)
    return np.clip(arr, 0, 255).astype(np.uint8)


def _file_type(name: str, ext: str, dtype: np.dtype[Any], channels: int, half: bool | None) -> str:
    """OpenImageIO's pixel type of an image file of ``ext`` holding pixels of ``dtype`` (see
    :func:`write_image`); InputError for a channel count the format cannot hold."""
    if ext in _EIGHT_BIT:
        if ext in (".jpg", ".jpeg") and channels not in (1, 3):
            raise InputError(f"{name}: JPEG takes 1 or 3 channels, got {channels}")
        return "uint16" if ext == ".png" and dtype == np.uint16 else "uint8"
    if ext == ".hdr":
        if channels != 3:
            raise InputError(f"{name}: Radiance HDR takes exactly 3 channels (RGB), got {channels}")
        return "float"
    if ext == ".exr":
        use_half = (dtype == np.float16) if half is None else half
        return "half" if use_half else "float"
    raise InputError(f"{name}: cannot write image type {ext or '(no extension)'!r} band by band; "
                     f"supported: {' '.join(e for e in WRITE_EXTENSIONS if e != '.dds')}")


def _encode(arr: NDArray[Any], typ: str) -> NDArray[Any]:
    """Pixels as the file's type: 8-bit by :func:`to_uint8`, uint16 as is, floats converted."""
    if typ == "uint8":
        return np.ascontiguousarray(to_uint8(arr))
    if typ == "uint16":
        return np.ascontiguousarray(arr, dtype=np.uint16)
    return np.ascontiguousarray(arr, dtype=np.float16 if typ == "half" else np.float32)


class ImageWriter:
    """An image file written band by band of rows (OpenImageIO scanlines), so that no whole-frame
    array is needed; part of an :class:`ps14.outputs.OutputSet`, which verifies the file (header
    read back) and renames it into place with the set's other files.

    Use as a context manager: leaving it closes the file; an error inside abandons it (the set then
    removes it). Rows must be written in order, each band ``(rows, width, channels)`` (or
    ``(rows, width)`` for one channel) of ``dtype`` values as :func:`write_image` takes them.

    Raises
    ------
    InputError: ``"<path>: <reason>"`` for a type that cannot stream (``.dds``), a channel count the
        format cannot hold, an unwritable target, or a writer failure.
    """

    def __init__(self, path: str | os.PathLike[str], width: int, height: int, channels: int,
                 dtype: Any, outs: OutputSet, *, half: bool | None = None, quality: int = 95) -> None:
        self.name = os.fspath(path)
        self.width, self.height, self.channels = int(width), int(height), int(channels)
        ext = _ext(self.name)
        self._typ = _file_type(self.name, ext, np.dtype(dtype), self.channels, half)
        spec = oiio.ImageSpec(self.width, self.height, self.channels, self._typ)
        # The pixels are straight (unassociated) alpha; without this the writers would divide by alpha.
        spec.attribute("oiio:UnassociatedAlpha", 1)
        # No time stamp: the same pixels make the same file (EXR and TIFF writers otherwise add the
        # current time as capDate/DateTime).
        spec.attribute("DateTime", "")
        if ext in (".jpg", ".jpeg"):
            spec.attribute("Compression", f"jpeg:{int(quality)}")
        _one_thread()
        self._tmp = str(outs.reserve(self.name, image=(self.width, self.height, self.channels)))
        out = oiio.ImageOutput.create(self._tmp)
        if out is None:
            raise InputError(f"{self.name}: cannot write ({_oiio_error()})")
        if not out.open(self._tmp, spec):
            reason = _oiio_error(out)
            out.close()
            raise InputError(f"{self.name}: cannot write ({reason})")
        self._out: Any = out
        self._next = 0

    def write_rows(self, y0: int, rows: NDArray[Any]) -> None:
        """Write rows ``y0 .. y0 + len(rows) - 1`` (the next ones in order)."""
        band = np.asarray(rows)
        if band.ndim == 2:
            band = band[:, :, None]
        if y0 != self._next or band.shape[1:] != (self.width, self.channels) or y0 + band.shape[0] > self.height:
            raise ValueError(f"{self.name}: rows {y0}+{band.shape[0]} of shape {band.shape[1:]} do not continue "
                             f"the {self.width}x{self.height}x{self.channels} image at row {self._next}")
        if not self._out.write_scanlines(y0, y0 + band.shape[0], 0, _encode(band, self._typ)):
            raise InputError(f"{self.name}: cannot write ({_oiio_error(self._out)})")
        self._next = y0 + band.shape[0]

    def close(self) -> None:
        """Finish the file; InputError when rows are missing or the writer reports a failure."""
        out, self._out = self._out, None
        if out is None:
            return
        ok = out.close()
        if self._next != self.height:
            raise InputError(f"{self.name}: cannot write (only {self._next} of {self.height} rows given)")
        if not ok:
            raise InputError(f"{self.name}: cannot write ({_oiio_error(out)})")

    def __enter__(self) -> ImageWriter:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: Any) -> None:
        if exc_type is None:
            self.close()
        elif self._out is not None:
            out, self._out = self._out, None
            # An abandoned PNG makes libpng print "No IDATs written" on descriptor 2; the error
            # that abandoned it is what the user sees.
            with contextlib.suppress(Exception), _c_stderr_muted():
                out.close()


def write_image(path: str | os.PathLike[str], pixels: NDArray[Any], *, half: bool | None = None,
                quality: int = 95, dds_format: str | None = None) -> None:
    """Write an (H, W) or (H, W, C) array to an image file, atomically.

    Parameters
    ----------
    path: destination; the extension picks the format:
        ``.png .tga .bmp .jpg .jpeg``: 8-bit (uint8 as is; floats clamped to [0, 1] and rounded,
        see :func:`to_uint8`); ``.png`` also writes uint16 as 16-bit.
        ``.exr``: float32, or half when ``half`` is True (default: half only for float16 input).
        ``.hdr``: Radiance RGBE, exactly 3 channels, floats (about 1 % relative precision).
        ``.dds``: a 2-D uncompressed DDS of ``dds_format`` (default from dtype and channel count,
        :func:`ps14.textures.dds.default_format`); values are raw texel values of that format.
    pixels: (H, W) or (H, W, C) with C in 1-4.
    half: EXR only: store half floats.
    quality: JPEG quality 1-100.
    dds_format: DDS only: a key of :data:`ps14.textures.dds.FORMATS`.

    Raises
    ------
    InputError: ``"<path>: <reason>"`` for an unsupported extension, a bad shape or channel count,
        an unwritable folder, or a writer failure. Nothing is left at ``path`` on failure (an
        existing file is kept unchanged).
    """
    name = os.fspath(path)
    ext = _ext(name)
    if ext not in WRITE_EXTENSIONS:
        raise InputError(f"{name}: cannot write image type {ext or '(no extension)'!r}; "
                         f"supported: {' '.join(WRITE_EXTENSIONS)}")
    arr = _as_hwc(name, pixels)
    if ext == ".dds":
        fmt = dds_format
        if fmt is None:
            try:
                fmt = dds.default_format(arr.dtype, arr.shape[2])
            except ValueError as err:
                raise InputError(f"{name}: {err}") from None
        dds.write_dds(name, dds.DdsData("2d", fmt, [arr]))
        return
    h, w, c = arr.shape
    with OutputSet.join() as outs, ImageWriter(name, w, h, c, arr.dtype, outs, half=half, quality=quality) as out:
        out.write_rows(0, arr)
