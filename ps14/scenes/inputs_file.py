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
missing or unreadable file, unknown array or channel name, wrong shape, non-finite value.
"""

from __future__ import annotations

import os
import re
import zipfile
from collections.abc import Mapping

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


def _check_array(name: str, reg: str, arr: NDArray[np.generic]) -> F64:
    """One register's array as float64 (..., k), with shape and value checks."""
    if arr.dtype.kind not in "biuf":
        raise InputError(f"{name}: array {reg} must hold numbers, got dtype {arr.dtype}")
    if arr.ndim not in (2, 3):
        raise InputError(f"{name}: array {reg} must be (H, W, k) or (N, k) with k = 1-4 components, "
                         f"got shape {arr.shape}")
    if not 1 <= arr.shape[-1] <= 4:
        raise InputError(f"{name}: array {reg} has {arr.shape[-1]} components in its last axis, "
                         f"shape {arr.shape}; registers take 1 to 4 (x, y, z, w)")
    if min(arr.shape[:-1]) < 1:
        raise InputError(f"{name}: array {reg} is empty, shape {arr.shape}")
    out = arr.astype(np.float64)
    if not np.all(np.isfinite(out)):
        raise InputError(f"{name}: array {reg} has non-finite values (NaN or inf)")
    return out


def _check_set(name: str, arrays: dict[str, F64]) -> dict[str, F64]:
    if not arrays:
        raise InputError(f"{name}: holds no input registers; expected some of {', '.join(INPUT_NAMES)}")
    shapes = {reg: a.shape[:-1] for reg, a in arrays.items()}
    if len(set(shapes.values())) > 1:
        listed = ", ".join(f"{r} {s}" for r, s in sorted(shapes.items()))
        raise InputError(f"{name}: registers have different pixel shapes ({listed}); all must match")
    return {reg: arrays[reg] for reg in INPUT_NAMES if reg in arrays}


def _register(name: str, key: str, what: str) -> str:
    reg = key.lower()
    if reg not in INPUT_NAMES:
        raise InputError(f"{name}: unknown {what} {key!r}; inputs are {', '.join(INPUT_NAMES)}")
    return reg


def _load_npz(name: str) -> dict[str, F64]:
    try:
        with np.load(name, allow_pickle=False) as data:
            raw = {key: data[key] for key in data.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as err:
        raise InputError(f"{name}: cannot read as an NPZ archive ({err})") from None
    arrays: dict[str, F64] = {}
    for key, arr in raw.items():
        reg = _register(name, key, "array")
        if reg in arrays:
            raise InputError(f"{name}: register {reg} given twice (names are case-insensitive)")
        arrays[reg] = _check_array(name, reg, arr)
    return _check_set(name, arrays)


def _load_exr(name: str) -> dict[str, F64]:
    import OpenImageIO as oiio

    from ps14.limits import check_image
    from ps14.textures.io import _oiio_error

    inp = oiio.ImageInput.open(name)
    if inp is None:
        raise InputError(f"{name}: cannot read as an image ({_oiio_error()})")
    try:
        spec = inp.spec()
        try:
            names = [str(c) for c in spec.channelnames]
        except UnicodeDecodeError:
            raise InputError(f"{name}: cannot decode, the channel names are damaged (not UTF-8)") from None
        check_image(name, int(spec.width), int(spec.height), int(spec.nchannels), 4)
        pixels = inp.read_image(0, 0, 0, spec.nchannels, "float")
        if pixels is None or inp.has_error:
            raise InputError(f"{name}: cannot decode, the file is damaged or truncated")
    finally:
        inp.close()
    px = np.asarray(pixels, dtype=np.float32).reshape(spec.height, spec.width, spec.nchannels)
    found: dict[str, dict[int, NDArray[np.float32]]] = {}
    for ch, cname in enumerate(names):
        m = _CHANNEL.match(cname)
        if m is None:
            raise InputError(f"{name}: channel {cname!r} is not named <register>.<component> (e.g. t0.x, "
                             f"v0.R); registers are {', '.join(INPUT_NAMES)}, components x y z w or r g b a")
        reg = _register(name, m.group(1), "register in channel")
        comp = _COMPONENTS[m.group(2).lower()]
        if comp in found.setdefault(reg, {}):
            raise InputError(f"{name}: channel {cname!r} repeats component {'xyzw'[comp]} of {reg}")
        found[reg][comp] = px[..., ch]
    arrays: dict[str, F64] = {}
    for reg, comps in found.items():
        k = len(comps)
        if sorted(comps) != list(range(k)):
            have = "".join("xyzw"[c] for c in sorted(comps))
            raise InputError(f"{name}: register {reg} has components {have}; they must be x, xy, xyz or xyzw")
        arrays[reg] = _check_array(name, reg, np.stack([comps[c] for c in range(k)], axis=-1))
    return _check_set(name, arrays)


def load_inputs(path: str | os.PathLike[str]) -> dict[str, F64]:
    """Input registers from an ``.npz`` or ``.exr`` file (module docstring for the layouts).

    Returns
    -------
    ``{"t0": (..., k) float64, ...}`` in register order, ready for :func:`ps14.run`'s ``inputs``.

    Raises
    ------
    InputError: ``"<path>: <reason>"``.
    """
    name = os.fspath(path)
    _check_file(name)
    ext = _ext(name)
    if ext == ".npz":
        return _load_npz(name)
    if ext == ".exr":
        return _load_exr(name)
    raise InputError(f"{name}: unsupported inputs file type {ext or '(none)'!r}; use .npz or .exr")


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
    with atomic_output(name, image=(w, h, len(channels))) as tmp:
        out = oiio.ImageOutput.create(tmp)
        if out is None:
            raise InputError(f"{name}: cannot write EXR ({_oiio_error()})")
        try:
            if not out.open(tmp, spec) or not out.write_image(data):
                raise InputError(f"{name}: cannot write EXR ({_oiio_error(out)})")
        finally:
            out.close()


__all__ = ["INPUT_NAMES", "load_inputs", "save_inputs"]
