"""What a user gives a listing per pixel and per frame: input registers as arrays or as
:class:`Affine` planes, and the constant table.

This module sits below the engines (which evaluate these inputs where they read them) and the
machine (which checks and converts them); it knows nothing of either.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ps14.diagnostics import ShaderError
from ps14.models.base import Array, NumberModel

#: The input registers a listing can read, in the order ps14 lists them.
INPUT_NAMES = ("t0", "t1", "t2", "t3", "t4", "t5", "v0", "v1")
#: Components an input register gets when fewer are supplied: x, y, z = 0 and w = 1, as the
#: vertex pipeline fills missing texture coordinates (spec 12.11, texcoord docs [M-texcoord]);
#: colours take the same rule (alpha 1).
INPUT_DEFAULT = (0.0, 0.0, 0.0, 1.0)


def input_array(name: str, value: Any) -> NDArray[np.floating]:
    """One input register's array (..., 4): components 1-4 given, the rest from :data:`INPUT_DEFAULT`.

    float32 arrays stay float32 (every engine rounds t# to float32 anyway, and widening a frame of
    inputs costs more than running the listing); anything else becomes float64.
    """
    try:
        a = np.asarray(value)
        if a.dtype != np.float32:
            a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ShaderError(f"input {name}: expected an array of numbers with 1 to 4 components, got "
                          f"{type(value).__name__}") from None
    if a.ndim == 0 or a.shape[-1] not in (1, 2, 3, 4):
        raise ShaderError(f"input {name}: the last axis holds the components and must have length 1 to 4; "
                          f"got shape {a.shape}")
    k = a.shape[-1]
    if k == 4:
        return a
    out = np.empty(a.shape[:-1] + (4,), dtype=a.dtype)
    out[...] = INPUT_DEFAULT
    out[..., :k] = a
    return out


def affine_at(a: Any, dx: Any, dy: Any, x: Any, y: Any) -> Any:
    """An :class:`Affine` input's value at column ``x``, row ``y``: ``(a + dx*x) + dy*y`` in float64,
    in this order and without a fused multiply-add, in every engine (scalars or arrays alike), so
    that all engines see the same bits."""
    return (a + dx * x) + dy * y


def affine_columns(a: Any, dx: Any, w: int) -> Any:
    """The part of :func:`affine_at` that depends on the column alone, ``a + dx*x`` for x = 0..w-1
    (float64): ``affine_at(a, dx, dy, x, y) == affine_columns(a, dx, w)[x] + dy*y``, the same
    operations in the same order, so engines may compute it once per frame."""
    return a + dx * np.arange(w).astype(np.float64)


@dataclass(frozen=True)
class Affine:
    """An input that varies linearly over an image, as a rasterizer interpolates a vertex attribute
    across a flat, unprojected primitive (a full-screen quad): the value at column ``x``, row ``y``
    (pixel indices, 0-based, row 0 at the top) is ``at_origin + per_x * x + per_y * y``
    (:func:`affine_at`). Put any pixel-centre offset into ``at_origin``.

    Nothing per pixel is stored: the engines evaluate it where they read it, so a frame of such
    inputs costs no memory traffic. Indexing (``a[rows, cols]``, ``a[y, x]``) evaluates a region as
    an ordinary (..., 4) float64 array.

    Attributes
    ----------
    at_origin, per_x, per_y: (4,) float64 (one to four components given; missing ones as for
        arrays: ``at_origin`` defaults to x, y, z = 0, w = 1, the slopes to 0).
    shape: (height, width) of the image in pixels.
    """

    at_origin: Any
    per_x: Any
    per_y: Any
    shape: tuple[int, int]

    def __post_init__(self) -> None:
        vecs = []
        for label, v, fill in (("at_origin", self.at_origin, INPUT_DEFAULT), ("per_x", self.per_x, (0.0,) * 4),
                               ("per_y", self.per_y, (0.0,) * 4)):
            try:
                a = np.asarray(v, dtype=np.float64).reshape(-1)
            except (TypeError, ValueError):
                raise ShaderError(f"Affine {label}: expected one to four numbers, got {v!r}") from None
            if not 1 <= a.size <= 4 or not np.all(np.isfinite(a)):
                raise ShaderError(f"Affine {label}: expected one to four finite numbers, got {v!r}")
            out = np.array(fill, dtype=np.float64)
            out[:a.size] = a
            out.setflags(write=False)
            vecs.append(out)
        try:
            shape = tuple(int(n) for n in self.shape)
        except (TypeError, ValueError):
            shape = ()
        if len(shape) != 2 or min(shape) < 1:
            raise ShaderError(f"Affine shape: expected (height, width) of an image, got {self.shape!r}")
        object.__setattr__(self, "at_origin", vecs[0])
        object.__setattr__(self, "per_x", vecs[1])
        object.__setattr__(self, "per_y", vecs[2])
        object.__setattr__(self, "shape", shape)

    @cached_property
    def coefficients(self) -> NDArray[np.float64]:
        """(3, 4): at_origin, per_x, per_y (what the compiled kernel reads; read-only, made once:
        the input never changes)."""
        out = np.stack([self.at_origin, self.per_x, self.per_y])
        out.setflags(write=False)
        return out

    @cached_property
    def memo(self) -> dict[Any, Any]:
        """What engines derive from this (immutable) input once, by their own keys (e.g.
        ``kernel_narrow.affine_facts``): a frame costs a few hundred microseconds less."""
        return {}

    def __getitem__(self, index: Any) -> NDArray[np.float64]:
        if not isinstance(index, tuple) or len(index) != 2:
            raise TypeError("an Affine input is indexed by (rows, columns)")
        h, w = self.shape
        ys = np.arange(h, dtype=np.float64)[index[0]]
        xs = np.arange(w, dtype=np.float64)[index[1]]
        y = np.asarray(ys)[..., None, None] if np.ndim(xs) else np.asarray(ys)[..., None]
        x = np.asarray(xs)[..., None]
        return np.asarray(affine_at(self.at_origin, self.per_x, self.per_y, x, y))

    def array(self) -> NDArray[np.float64]:
        """The whole (height, width, 4) image of values."""
        return self[:, :]

    def component(self, c: int, rows: slice, cols: slice = slice(None)) -> NDArray[np.float64]:
        """Component ``c`` over a block of rows and columns, (rows, cols) float64: the same bits as
        ``self[rows, cols][..., c]`` (:func:`affine_at` elementwise), with one full-size pass (the
        row part of the sum is formed once per column, the column part once per row)."""
        h, w = self.shape
        x = np.arange(w, dtype=np.float64)[cols]
        y = np.arange(h, dtype=np.float64)[rows]
        return np.asarray(affine_at(self.at_origin[c], self.per_x[c], self.per_y[c], x[None, :], y[:, None]))


def constant_table(model: NumberModel, constants: Mapping[Any, Any] | None,
                   defines: Mapping[int, tuple[float, float, float, float]]) -> Array:
    """(8, 4) constants in model representation: runtime values, each overridden by a ``def``."""
    table = np.zeros((8, 4), dtype=np.float64)
    for key, value in (constants or {}).items():
        idx = _const_index(key)
        vec = input_array(f"c{idx}", value)
        if vec.shape != (4,):
            raise ShaderError(f"constant c{idx}: give one to four numbers (a constant is the same for every "
                              f"pixel), not an array of shape {np.shape(value)}")
        table[idx] = vec
    for idx, vals in defines.items():
        table[idx] = vals
    return model.constant(table)


def _const_index(key: Any) -> int:
    text = str(key).lower()
    text = text[1:] if text.startswith("c") else text
    if not text.isdigit() or not 0 <= int(text) < 8:
        raise ShaderError(f"constant {key!r}: ps.1.4 has constants c0-c7")
    return int(text)
