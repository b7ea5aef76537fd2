"""The float models: ``float32`` (what a float rasteriser computes) and ``ideal`` (what the listing means).

References
----------
spec/numeric-model.md section 12.2 (float32) and part A (ideal).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ps14.models.base import Array, NumberModel


@dataclass(frozen=True)
class FloatModel(NumberModel):
    """IEEE float arithmetic, one rounding per operation in ``precision``.

    Attributes (default for ``float32``; anchors in numeric-model.md 12.2)
    ----------
    precision: ``float32`` or ``float64``. float32 has no FMA contraction: ``mad`` is
        round(round(a*b) + c); dp3 sums left to right (Mesa swrast C float code). lrp is
        ``s0*s1 + (1 - s0)*s2`` in that order, as swrast writes it.
    range_clamp: 8.0: after the instruction scale, ``_sat`` clamps to [0, 1], else to
        [-range, range] (swrast ``apply_dst_mod``; Wine's note that refrast clamps to
        +-MaxValue with MaxValue 8). ``None``: no clamp (gallium, Wine).
    texcrd_clamp: 8.0: texcrd chops coordinates to [-8, 8] (the "just chop data" reading of the
        texcrd docs). ``None``: no clamp.
    constant_clamp: 1.0: c# and def clamped to [-1, 1] (D3D register range; Wine, SwiftShader,
        Nine, DXVK).
    phase_alpha: ``zero`` (D3D: alpha does not persist; swrast sets it to 0).
    """

    name: str = "float32"
    kind: Literal["fixed", "float"] = "float"
    precision: Literal["float32", "float64"] = "float32"
    range_clamp: float | None = 8.0
    texcrd_clamp: float | None = 8.0
    constant_clamp: float = 1.0

    @property
    def dtype(self) -> np.dtype[Any]:
        return np.dtype(self.precision)

    def _f(self, x: Any) -> Array:
        return np.asarray(x, dtype=self.dtype)

    def to_float(self, x: Array) -> NDArray[np.float64]:
        return np.asarray(x, dtype=np.float64)

    def texcoord(self, t: NDArray[np.float64]) -> Array:
        x = self._f(t)
        if self.texcrd_clamp is not None:
            x = np.clip(x, -self.texcrd_clamp, self.texcrd_clamp)
        return x

    def color(self, v: NDArray[np.float64]) -> Array:
        return np.clip(self._f(np.nan_to_num(np.asarray(v, dtype=np.float64), nan=0.0)), 0, 1)

    def constant(self, c: NDArray[np.float64]) -> Array:
        lim = self.constant_clamp
        return np.clip(self._f(np.nan_to_num(np.asarray(c, dtype=np.float64), nan=0.0)), -lim, lim)

    def bump(self, m: NDArray[np.float64]) -> Array:
        return self._f(m)

    def coord(self, x: Array) -> NDArray[np.float64]:
        return np.asarray(x, dtype=np.float64)

    def from_unit_float(self, x: NDArray[np.float64]) -> Array:
        return self._f(x)

    def source(self, x: Array, modifier: str) -> Array:
        one, half, two = self._f(1.0), self._f(0.5), self._f(2.0)
        if modifier in ("none", "dz", "dw"):
            return x
        if modifier == "neg":
            return -x
        if modifier == "comp":
            return one - x
        if modifier == "bias":
            return x - half
        if modifier == "biasneg":
            return -(x - half)
        if modifier == "bx2":
            return two * (x - half)
        if modifier == "bx2neg":
            return -(two * (x - half))
        if modifier == "x2":
            return two * x
        if modifier == "x2neg":
            return -(two * x)
        raise ValueError(f"unknown source modifier {modifier!r}")

    def lift(self, a: Array) -> Array:
        return self._f(a)

    def mul(self, a: Array, b: Array) -> Array:
        return self._f(a) * self._f(b)

    def add(self, x: Array, y: Array) -> Array:
        return x + y

    def sub(self, x: Array, y: Array) -> Array:
        return x - y

    def comp(self, a: Array) -> Array:
        return self._f(1.0) - a

    def gt_half(self, a: Array) -> NDArray[np.bool_]:
        return np.asarray(a > 0.5)

    def ge_zero(self, a: Array) -> NDArray[np.bool_]:
        return np.asarray(a >= 0)

    def finish(self, e: Array, shift: int, saturate: bool) -> Array:
        d = self._f(e) * self._f(2.0 ** shift) if shift else self._f(e)
        if saturate:
            return np.clip(d, 0, 1).astype(self.dtype)
        if self.range_clamp is not None:
            return np.clip(d, -self.range_clamp, self.range_clamp).astype(self.dtype)
        return d

    def output(self, r0: Array) -> tuple[NDArray[np.float64], NDArray[np.uint8]]:
        # NaN (from inf - inf in an unclamped model) reads as 0 at the framebuffer.
        x = np.clip(np.nan_to_num(np.asarray(r0, dtype=np.float64), nan=0.0), 0.0, 1.0)
        return x, np.floor(x * 255 + 0.5).astype(np.uint8)


FLOAT32 = FloatModel()
#: What the listing means: float64, no range clamp except _sat, the final [0, 1], and the c# range.
IDEAL = FloatModel(name="ideal", precision="float64", range_clamp=None, texcrd_clamp=None)
