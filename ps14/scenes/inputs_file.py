"""Input registers for arbitrary listings from files: NPZ arrays or a multi-channel OpenEXR image.

Formats
-------
``.npz`` (numpy): arrays named ``t0`` ... ``t5``, ``v0``, ``v1`` (any subset, lower or upper
case), each ``(H, W, k)`` (an image) or ``(N, k)`` (a batch of pixels) with ``k`` = 1-4
components x, y, z, w; every array must have the same pixel shape. Missing components are
filled by :func:`ps14.run` (x, y, z = 0, w = 1).

``.exr`` (OpenEXR through OpenImageIO): one float channel per component, named
``<register>.<component>`` with the component ``x y z w`` or ``r g b a`` (either case), e.g.
``t0.x t0.y t1.x t1.y t1.z ...`` or ``t4.R t4.G t4.B``. The components of a register must be a
prefix of x, y, z, w (``t0.y`` needs ``t0.x``). Channel order in the file does not matter
(OpenEXR stores channels sorted by name). Pixel shape (H, W).

Every problem is an :class:`~ps14.diagnostics.InputError` starting with the file name:
missing or unreadable file, unknown array or channel name, wrong shape, a size over the limits
(:func:`ps14.limits.check_inputs`), non-finite value.

Reading in bands
----------------
:func:`open_inputs` reads only the file's description first (the NPZ arrays' ``.npy`` headers, the
EXR header), checks every name, shape and size against the limits before anything is allocated,
and then gives the registers band by band of rows (:meth:`InputsFile.read`), so that ``ps14 run
--inputs`` holds one band at a time whatever the frame size. :func:`load_inputs` reads the whole
file the same way.
"""

from __future__ import annotations

import contextlib
import os
import re
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ps14.diagnostics import InputError

F64 = NDArray[np.float64]

#: The ps.1.4 input registers a file may hold.
INPUT_NAMES: tuple[str, ...] = ("t0", "t1", "t2", "t3", "t4", "t5", "v0", "v1")
_COMPONENTS = {"x": 0, "y": 1, "z": 2, "w": 3, "r": 0, "g": 1, "b": 2, "a": 3}
_CHANNEL = re.compile(r"^([tv]\d)\.([xyzwrgba])$", re.IGNORECASE)
_WRITE_COMPONENTS = "xyzw"


def _ext(path: str) -> str:
    return os.path.splitext(path)[1].lower()


def _check_file(name: str) -> None:
    if not os.path.exists(name):
        raise InputError(f"{name}: no such file")
    if not os.path.isfile(name):
        raise InputError(f"{name}: not a file")


def _check_layout(name: str, reg: str, shape: tuple[int, ...], dtype: np.dtype[Any]) -> None:
    """The shape and type of one register's array (before its values are read)."""
    if dtype.kind not in "biuf" or dtype.hasobject:
        raise InputError(f"{name}: array {reg} must hold numbers, got dtype {dtype}")
    if len(shape) not in (2, 3):
        raise InputError(f"{name}: array {reg} must be (H, W, k) or (N, k) with k = 1-4 components, "
                         f"got shape {shape}")
    if not 1 <= shape[-1] <= 4:
        raise InputError(f"{name}: array {reg} has {shape[-1]} components in its last axis, "
                         f"shape {shape}; registers take 1 to 4 (x, y, z, w)")
    if min(shape[:-1]) < 1:
        raise InputError(f"{name}: array {reg} is empty, shape {shape}")


def _check_values(name: str, reg: str, arr: NDArray[np.generic]) -> F64:
    """One register's values (a band of them) as float64; they must be finite."""
    out = arr.astype(np.float64)
    if not np.all(np.isfinite(out)):
        raise InputError(f"{name}: array {reg} has non-finite values (NaN or inf)")
    return out


def _check_array(name: str, reg: str, arr: NDArray[np.generic]) -> F64:
    """One register's array as float64 (..., k), with shape and value checks."""
    _check_layout(name, reg, arr.shape, arr.dtype)
    return _check_values(name, reg, arr)


def _pixel_shape(name: str, shapes: Mapping[str, tuple[int, ...]]) -> tuple[int, ...]:
    """The pixel shape every register shares (its shape less the components), checked against the
    limits (:func:`ps14.limits.check_inputs`)."""
    from ps14.limits import check_inputs

    if not shapes:
        raise InputError(f"{name}: holds no input registers; expected some of {', '.join(INPUT_NAMES)}")
    pixels = {reg: tuple(s[:-1]) for reg, s in shapes.items()}
    if len(set(pixels.values())) > 1:
        listed = ", ".join(f"{r} {s}" for r, s in sorted(pixels.items()))
        raise InputError(f"{name}: registers have different pixel shapes ({listed}); all must match")
    shape = next(iter(pixels.values()))
    check_inputs(name, shape)
    return shape


def _check_set(name: str, arrays: dict[str, F64]) -> dict[str, F64]:
    _pixel_shape(name, {reg: a.shape for reg, a in arrays.items()})
    return {reg: arrays[reg] for reg in INPUT_NAMES if reg in arrays}


def _register(name: str, key: str, what: str) -> str:
    reg = key.lower()
    if reg not in INPUT_NAMES:
        raise InputError(f"{name}: unknown {what} {key!r}; inputs are {', '.join(INPUT_NAMES)}")
    return reg


class InputsFile:
    """An inputs file open for reading band by band (module docstring, "Reading in bands").

    Attributes
    ----------
    name: the file name, as given (every error starts with it).
    shape: the pixel shape every register shares: ``(H, W)`` of an image, ``(N,)`` of a batch.
    components: ``{register: k}`` in register order, k = 1-4.

    Use as a context manager (or call :meth:`close`). Bands must be read in order (each
    :meth:`read` continues where the last one ended, as a band loop does), or from row 0 again.
    """

    def __init__(self, name: str, shape: tuple[int, ...], components: dict[str, int]) -> None:
        self.name, self.shape = name, shape
        self.components = {reg: components[reg] for reg in INPUT_NAMES if reg in components}

    def read(self, start: int, stop: int) -> dict[str, F64]:
        """Rows ``start .. stop - 1`` of an image (pixels of a batch): ``{register: (stop - start,
        [W,] k) float64}`` in register order.

        Raises
        ------
        InputError: ``"<name>: <reason>"``: a value is not finite, the file is damaged or truncated.
        """
        if not 0 <= start < stop <= self.shape[0]:
            raise ValueError(f"rows {start}..{stop} are not within the {self.shape[0]} of {self.name}")
        return self._read(start, stop)

    def _read(self, start: int, stop: int) -> dict[str, F64]:
        raise NotImplementedError

    def close(self) -> None:
        """Release the file."""

    def __enter__(self) -> InputsFile:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


@dataclass
class _Member:
    """One ``.npy`` array of an NPZ archive, positioned at its data."""

    info: zipfile.ZipInfo
    shape: tuple[int, ...]
    dtype: np.dtype[Any]
    fortran: bool
    offset: int  # bytes of the .npy header before the data
    stream: Any = None  # the open member, at row `row`
    row: int = 0
    whole: NDArray[Any] | None = None  # a Fortran-order array, read whole


class _NpzInputs(InputsFile):
    """An NPZ archive: each array's ``.npy`` header is read first; a C-order array's rows are then
    read from its (possibly compressed) member in order, a band at a time."""

    def __init__(self, name: str) -> None:
        try:
            self._zip = zipfile.ZipFile(name)
        except (OSError, zipfile.BadZipFile, EOFError, ValueError) as err:
            raise InputError(f"{name}: cannot read as an NPZ archive ({err})") from None
        try:
            self._members = self._headers(name)
            shape = _pixel_shape(name, {reg: m.shape for reg, m in self._members.items()})
            super().__init__(name, shape, {reg: m.shape[-1] for reg, m in self._members.items()})
            self._check_sizes()
        except BaseException:
            self._zip.close()
            raise

    def _headers(self, name: str) -> dict[str, _Member]:
        members: dict[str, _Member] = {}
        for info in self._zip.infolist():
            key = info.filename[:-4] if info.filename.endswith(".npy") else info.filename
            reg = _register(name, key, "array")
            if reg in members:
                raise InputError(f"{name}: register {reg} given twice (names are case-insensitive)")
            try:
                with self._zip.open(info) as fh:
                    version = np.lib.format.read_magic(fh)
                    if version == (1, 0):
                        shape, fortran, dtype = np.lib.format.read_array_header_1_0(fh)
                    elif version == (2, 0):
                        shape, fortran, dtype = np.lib.format.read_array_header_2_0(fh)
                    else:
                        raise ValueError(f"array {key} is in .npy format {version[0]}.{version[1]}, "
                                         f"which ps14 does not read (1.0 and 2.0)")
                    offset = fh.tell()
            except (OSError, ValueError, SyntaxError, zipfile.BadZipFile, EOFError, NotImplementedError) as err:
                raise InputError(f"{name}: cannot read as an NPZ archive ({err})") from None
            _check_layout(name, reg, tuple(shape), dtype)
            members[reg] = _Member(info, tuple(int(n) for n in shape), dtype, bool(fortran), offset)
        return members

    def _check_sizes(self) -> None:
        """Each member's stored size must hold the array its header declares (a header that
        claims more than the file holds is an error here, before anything is allocated); an array
        in Fortran order cannot be read by rows, so it is read whole, within the memory limit."""
        from ps14.limits import MEMORY_BUDGET, gib

        whole = 0
        for reg, m in self._members.items():
            nbytes = int(np.prod(m.shape, dtype=np.int64)) * m.dtype.itemsize
            if m.info.file_size < m.offset + nbytes:
                raise InputError(f"{self.name}: array {reg} is damaged or truncated (its header declares shape "
                                 f"{m.shape} of {m.dtype}, {m.offset + nbytes} bytes; the archive holds "
                                 f"{m.info.file_size})")
            if m.fortran:
                whole += nbytes + 8 * int(np.prod(m.shape, dtype=np.int64))
        if whole > MEMORY_BUDGET:
            raise InputError(f"{self.name}: the arrays in Fortran order must be read whole ({gib(whole)} with their "
                             f"float64 copies), over the {gib(MEMORY_BUDGET)} memory limit "
                             f"(ps14.limits.MEMORY_BUDGET); save them in C order (numpy's default) to read them in "
                             f"bands")

    def _read(self, start: int, stop: int) -> dict[str, F64]:
        out: dict[str, F64] = {}
        for reg in self.components:
            m = self._members[reg]
            try:
                band = self._band(m, start, stop)
            except (OSError, ValueError, zipfile.BadZipFile, EOFError) as err:
                raise InputError(f"{self.name}: array {reg} cannot be read ({err})") from None
            out[reg] = _check_values(self.name, reg, band)
        return out

    def _band(self, m: _Member, start: int, stop: int) -> NDArray[Any]:
        if m.fortran:
            if m.whole is None:
                with self._zip.open(m.info) as fh:
                    fh.read(m.offset)
                    m.whole = self._exactly(fh, m, int(np.prod(m.shape, dtype=np.int64)) * m.dtype.itemsize)
                    m.whole = np.frombuffer(m.whole, dtype=m.dtype).reshape(m.shape, order="F")
            return m.whole[start:stop]
        if m.stream is None or start < m.row:
            if m.stream is not None:
                m.stream.close()
            m.stream = self._zip.open(m.info)
            m.stream.read(m.offset)
            m.row = 0
        row_bytes = int(np.prod(m.shape[1:], dtype=np.int64)) * m.dtype.itemsize
        if start > m.row:
            self._exactly(m.stream, m, (start - m.row) * row_bytes)  # (skipped rows; not the band loop's case)
        data = self._exactly(m.stream, m, (stop - start) * row_bytes)
        m.row = stop
        return np.frombuffer(data, dtype=m.dtype).reshape((stop - start,) + m.shape[1:])

    @staticmethod
    def _exactly(fh: Any, m: _Member, n: int) -> Any:
        data = fh.read(n)
        if len(data) != n:
            raise ValueError("the archive ends before the array does; it is damaged or truncated")
        return data

    def close(self) -> None:
        for m in getattr(self, "_members", {}).values():
            if m.stream is not None:
                m.stream.close()
                m.stream = None
        self._zip.close()


class _ExrInputs(InputsFile):
    """A multi-channel OpenEXR image: the header (channel names, size) is read first, then bands of
    scanlines (of tiles, for a tiled file) as they are asked for."""

    def __init__(self, name: str) -> None:
        import OpenImageIO as oiio

        from ps14.textures.io import _oiio_error

        inp = oiio.ImageInput.open(name)
        if inp is None:
            raise InputError(f"{name}: cannot read as an image ({_oiio_error()})")
        self._inp = inp
        try:
            spec = inp.spec()
            try:
                names = [str(c) for c in spec.channelnames]
            except UnicodeDecodeError:
                raise InputError(f"{name}: cannot decode, the channel names are damaged (not UTF-8)") from None
            self._channels = self._registers(name, names)
            self._spec = spec
            width, height = int(spec.width), int(spec.height)
            shape = _pixel_shape(name, {reg: (height, width, len(chs)) for reg, chs in self._channels.items()})
            super().__init__(name, shape, {reg: len(chs) for reg, chs in self._channels.items()})
        except BaseException:
            inp.close()
            raise

    @staticmethod
    def _registers(name: str, names: list[str]) -> dict[str, list[int]]:
        """``{register: [channel index of x, y, ...]}`` from the channel names."""
        found: dict[str, dict[int, int]] = {}
        for ch, cname in enumerate(names):
            m = _CHANNEL.match(cname)
            if m is None:
                raise InputError(f"{name}: channel {cname!r} is not named <register>.<component> (e.g. t0.x, "
                                 f"v0.R); registers are {', '.join(INPUT_NAMES)}, components x y z w or r g b a")
            reg = _register(name, m.group(1), "register in channel")
            comp = _COMPONENTS[m.group(2).lower()]
            if comp in found.setdefault(reg, {}):
                raise InputError(f"{name}: channel {cname!r} repeats component {'xyzw'[comp]} of {reg}")
            found[reg][comp] = ch
        out: dict[str, list[int]] = {}
        for reg, comps in found.items():
            k = len(comps)
            if sorted(comps) != list(range(k)):
                have = "".join("xyzw"[c] for c in sorted(comps))
                raise InputError(f"{name}: register {reg} has components {have}; they must be x, xy, xyz or xyzw")
            out[reg] = [comps[c] for c in range(k)]
        return out

    def _read(self, start: int, stop: int) -> dict[str, F64]:
        spec, inp = self._spec, self._inp
        nch = int(spec.nchannels)
        y0, y1 = int(spec.y) + start, int(spec.y) + stop
        th = int(spec.tile_height)
        if int(spec.tile_width) > 0 and th > 0:
            # Tiles are read whole: the band's rows widened to tile rows, then cut.
            top = int(spec.y) + (start - start % th)
            bottom = min(int(spec.y) + -(-stop // th) * th, int(spec.y) + int(spec.height))
            px = inp.read_tiles(0, 0, int(spec.x), int(spec.x) + int(spec.width), top, bottom, 0, 1, 0, nch, "float")
            if px is not None:
                px = np.asarray(px).reshape(bottom - top, int(spec.width), nch)[y0 - top:y1 - top]
        else:
            px = inp.read_scanlines(0, 0, y0, y1, 0, 0, nch, "float")
        if px is None or inp.has_error:
            with contextlib.suppress(UnicodeDecodeError):
                inp.geterror()
            raise InputError(f"{self.name}: cannot decode, the file is damaged or truncated")
        px = np.asarray(px, dtype=np.float32).reshape(stop - start, int(spec.width), nch)
        return {reg: _check_values(self.name, reg, px[..., chs]) for reg, chs in self._channels.items()
                if reg in self.components}

    def close(self) -> None:
        self._inp.close()


def open_inputs(path: str | os.PathLike[str]) -> InputsFile:
    """An ``.npz`` or ``.exr`` inputs file opened for reading band by band (module docstring): its
    names, shapes and sizes are checked here, before any of its values is read.

    Raises
    ------
    InputError: ``"<path>: <reason>"``.
    """
    name = os.fspath(path)
    _check_file(name)
    ext = _ext(name)
    if ext == ".npz":
        return _NpzInputs(name)
    if ext == ".exr":
        return _ExrInputs(name)
    raise InputError(f"{name}: unsupported inputs file type {ext or '(none)'!r}; use .npz or .exr")


def load_inputs(path: str | os.PathLike[str]) -> dict[str, F64]:
    """Input registers from an ``.npz`` or ``.exr`` file (module docstring for the layouts), whole.

    Returns
    -------
    ``{"t0": (..., k) float64, ...}`` in register order, ready for :func:`ps14.run`'s ``inputs``.

    Raises
    ------
    InputError: ``"<path>: <reason>"``, also when the whole float64 arrays would not fit the memory
        limit (:func:`ps14.limits.check_image`; :func:`open_inputs` reads them in bands).
    """
    from ps14.limits import check_image

    with open_inputs(path) as f:
        check_image(f.name, int(np.prod(f.shape[1:], dtype=np.int64)), f.shape[0], sum(f.components.values()), 8)
        return f.read(0, f.shape[0])


def _prepare(name: str, inputs: Mapping[str, object]) -> dict[str, F64]:
    arrays: dict[str, F64] = {}
    for key, value in inputs.items():
        reg = _register(name, str(key), "register")
        arr = np.asarray(value)
        if arr.ndim == 1 and 1 <= arr.shape[0] <= 4:
            arr = arr[None]  # one pixel
        arrays[reg] = _check_array(name, reg, arr)
    return _check_set(name, arrays)


def save_inputs(path: str | os.PathLike[str], inputs: Mapping[str, object], *, half: bool = False) -> None:
    """Write input registers to ``.npz`` (float64, exact) or ``.exr`` (float32, or half).

    Parameters
    ----------
    path: destination; the extension picks the format. Written through a temporary file, so a
        failure never leaves a partial file.
    inputs: ``{"t0": (H, W, k) or (N, k) array, ...}`` (a :class:`~ps14.scenes.chapter.SceneInputs`
        works: only its register keys are written). EXR needs (H, W, k) images.
    half: EXR only, store half floats.

    Raises
    ------
    InputError: ``"<path>: <reason>"`` for bad names, shapes or values, or an unwritable path.
    """
    from ps14.textures.io import _oiio_error, atomic_output

    name = os.fspath(path)
    ext = _ext(name)
    if ext not in (".npz", ".exr"):
        raise InputError(f"{name}: unsupported inputs file type {ext or '(none)'!r}; use .npz or .exr")
    arrays = _prepare(name, dict(inputs.items()))
    if ext == ".npz":
        import io

        from ps14.outputs import OutputSet

        buf = io.BytesIO()
        np.savez(buf, **arrays)  # type: ignore[arg-type]
        with OutputSet.join() as outs:
            outs.write_bytes(name, buf.getvalue())
        return
    shape = next(iter(arrays.values())).shape[:-1]
    if len(shape) != 2:
        raise InputError(f"{name}: EXR needs (H, W, k) images, got pixel shape {shape}; use .npz for batches")
    import OpenImageIO as oiio

    channels = [(reg, c) for reg, a in arrays.items() for c in range(a.shape[-1])]
    data = np.stack([arrays[reg][..., c] for reg, c in channels], axis=-1).astype(np.float32)
    h, w = shape
    spec = oiio.ImageSpec(w, h, len(channels), oiio.HALF if half else oiio.FLOAT)
    spec.channelnames = tuple(f"{reg}.{_WRITE_COMPONENTS[c]}" for reg, c in channels)
    # No channel may be taken as alpha: every component is plain data.
    spec.alpha_channel = -1
    spec.attribute("DateTime", "")  # no time stamp: the same registers make the same file
    with atomic_output(name, image=(w, h, len(channels))) as tmp:
        out = oiio.ImageOutput.create(tmp)
        if out is None:
            raise InputError(f"{name}: cannot write EXR ({_oiio_error()})")
        try:
            if not out.open(tmp, spec) or not out.write_image(data):
                raise InputError(f"{name}: cannot write EXR ({_oiio_error(out)})")
        finally:
            out.close()


__all__ = ["INPUT_NAMES", "InputsFile", "load_inputs", "open_inputs", "save_inputs"]
