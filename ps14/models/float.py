"""The float models: ``float32`` (what a float rasteriser computes) and ``ideal`` (what the listing means).

References
----------
docs/models.md (float32 and ideal, with worked examples).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ps14.diagnostics import PS14Error
from ps14.models.base import Array, FilterKind, KernelCall, NumberModel, clip, select, source_code

# -- shared primitives (arrays here, one pixel's float scalars in the compiled engine) -------------
# Every constant arrives typed in the model's precision (``one``, ``half``, ``two``, bounds), so a
# float32 kernel never widens to float64 and rounds once per operation, as numpy does.

def fl_source(x: Any, mod: int, one: Any, half: Any, two: Any) -> Any:
    if mod == 1:
        return -x
    if mod == 6:
        return one - x
    if mod == 2:
        return x - half
    if mod == 3:
        return -(x - half)
    if mod == 4:
        return two * (x - half)
    if mod == 5:
        return -(two * (x - half))
    if mod == 7:
        return two * x
    if mod == 8:
        return -(two * x)
    return x  # none, _dz, _dw


def fl_lift(a: Any) -> Any:
    return a


def fl_mul(a: Any, b: Any) -> Any:
    return a * b


def fl_add(x: Any, y: Any) -> Any:
    return x + y


def fl_sub(x: Any, y: Any) -> Any:
    return x - y


def fl_comp(a: Any, one: Any) -> Any:
    return one - a


def fl_quotient(x: Any, y: Any, zero: Any, one: Any) -> Any:
    """x / y in the model precision, 0 where y is 0 (see ``NumberModel.quotient``)."""
    z = y == 0
    return select(z, zero, x / select(z, one, y))


def fl_gt_half(a: Any) -> Any:
    return a > 0.5


def fl_ge_zero(a: Any) -> Any:
    return a >= 0


def fl_finish(e: Any, scaled: bool, scale: Any, saturate: bool, zero: Any, one: Any, clamped: bool,
              lo: Any, hi: Any) -> Any:
    """Instruction scale (one rounding), then ``_sat`` to [0, 1] or the range clamp (if any)."""
    d = e * scale if scaled else e
    if saturate:
        return clip(d, zero, one)
    if clamped:
        return clip(d, lo, hi)
    return d


# -- conversions: colours and coordinates arrive in the model dtype (the caller's cast, which
# rounds and overflows to +-inf as IEEE conversion does), the output from it

def fl_color(x: Any, zero: Any, one: Any) -> Any:
    """``FloatModel.color``: NaN reads 0, then saturated to [0, 1]."""
    return clip(select(x != x, zero, x), zero, one)


def fl_limit(x: Any, clamped: bool, lo: Any, hi: Any) -> Any:
    """``FloatModel.texcoord``: clamped to [lo, hi] (``texcrd_clamp``) or kept."""
    return clip(x, lo, hi) if clamped else x


def fl_widen(x: Any) -> Any:
    """A value as float64 (``to_float``, ``coord``): exact."""
    return np.float64(x)


def fl_unit(r: Any) -> Any:
    """The colour of ``FloatModel.output``: float64, NaN (from inf - inf in an unclamped model)
    reads 0 at the framebuffer, saturated to [0, 1]."""
    return clip(select(r != r, 0.0, np.float64(r)), 0.0, 1.0)


def fl_output_byte(r: Any) -> Any:
    """The A8R8G8B8 byte of ``FloatModel.output``: ``floor(255 x + 1/2)`` of :func:`fl_unit`."""
    return np.uint8(np.floor(fl_unit(r) * 255 + 0.5))


def fl_lerp8(a: Any, b: Any, w: Any) -> Any:
    """One lerp of ``texel_filter="unorm8"`` (llvmpipe's AoS sampler) on raw bytes with the 8-bit
    weight ``w`` of ``b``: ``a + floor((w (b - a) + 128) / 256)`` (gallivm's ``lp_build_lerp`` with
    prescaled weights, ``pmulhrsw(w, (b - a) << 7)``: a rounded product, so no bias)."""
    return a + ((w * (b - a) + 128) >> 8)


@dataclass(frozen=True)
class FloatModel(NumberModel):
    """IEEE float arithmetic, one rounding per operation in ``precision``.

    Attributes (default for ``float32``; anchors in docs/models.md)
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
    texel_filter: how bilinear filtering of 8-bit UNORM textures rounds, where the float
        renderers disagree. ``float`` (default; softpipe, D3D9's reference rasterizer as
        documented): weights ``1 - frac``, ``frac`` and lerps in the model precision. ``unorm8``
        (Mesa llvmpipe's AoS sampler, ``gallivm/lp_bld_sample_aos.c``): 8-bit weights from
        ``t = floor(256 (x n)) - 128`` (``i0 = t >> 8``, ``w = t & 255``) and rounded integer lerps
        ``a + floor((w (b - a) + 128) / 256)`` along u, then v, so the filtered value is again a byte
        (then ``/ 255`` in the model precision); other formats and point taps as ``float``.
        :data:`FLOAT32_UNORM8` is float32 with it, the model bench_peers compares llvmpipe with.
    """

    name: str = "float32"
    kind: Literal["fixed", "float"] = "float"
    precision: Literal["float32", "float64"] = "float32"
    range_clamp: float | None = 8.0
    texcrd_clamp: float | None = 8.0
    constant_clamp: float = 1.0
    texel_filter: Literal["float", "unorm8"] = "float"

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.texel_filter not in ("float", "unorm8"):
            raise PS14Error(f"model {self.name!r}: texel_filter must be 'float' or 'unorm8', "
                            f"not {self.texel_filter!r}")

    @property
    def filter_kind(self) -> FilterKind:
        return "unorm8" if self.texel_filter == "unorm8" else "float"

    @property
    def dtype(self) -> np.dtype[Any]:
        return np.dtype(self.precision)

    def _f(self, x: Any) -> Array:
        # A value beyond the precision's range rounds to +-inf, as IEEE conversion does; that is the
        # model's answer, not a problem to warn about.
        with np.errstate(over="ignore"):
            return np.asarray(x, dtype=self.dtype)

    def to_float(self, x: Array) -> NDArray[np.float64]:
        return self._call("to_float", np.asarray(x))

    def texcoord(self, t: NDArray[np.float64]) -> Array:
        return self._call("texcoord", self._f(t))

    def color(self, v: NDArray[np.float64]) -> Array:
        return self._call("color", self._f(np.asarray(v, dtype=np.float64)))

    def constant(self, c: NDArray[np.float64]) -> Array:
        lim = self.constant_clamp
        return np.clip(self._f(np.nan_to_num(np.asarray(c, dtype=np.float64), nan=0.0)), -lim, lim)

    def bump(self, m: NDArray[np.float64]) -> Array:
        return self._f(m)

    def coord(self, x: Array) -> NDArray[np.float64]:
        return self._call("coord", np.asarray(x))

    def from_unit_float(self, x: NDArray[np.float64]) -> Array:
        return self._f(x)

    def kernel_call(self, name: str, *static: Any) -> KernelCall:
        f = self.dtype.type
        tc = self.texcrd_clamp
        if name == "source":
            return fl_source, (source_code(static[0]), f(1.0), f(0.5), f(2.0))
        if name == "finish":
            shift, saturate = static
            rc = self.range_clamp
            return fl_finish, (bool(shift), f(2.0 ** shift), bool(saturate), f(0), f(1), rc is not None,
                               f(-rc if rc is not None else 0), f(rc if rc is not None else 0))
        table: dict[str, KernelCall] = {
            "lift": (fl_lift, ()), "mul": (fl_mul, ()), "add": (fl_add, ()), "sub": (fl_sub, ()),
            "comp": (fl_comp, (f(1.0),)), "gt_half": (fl_gt_half, ()), "ge_zero": (fl_ge_zero, ()),
            "quotient": (fl_quotient, (f(0), f(1))),
            # conversions (colours and texture coordinates in the model dtype, see fl_color)
            "color": (fl_color, (f(0), f(1))),
            "texcoord": (fl_limit, (tc is not None, f(-tc if tc is not None else 0), f(tc if tc is not None else 0))),
            "coord": (fl_widen, ()), "to_float": (fl_widen, ()), "output_byte": (fl_output_byte, ()),
            "tex_lerp8": (fl_lerp8, ()),  # the unorm8 texel filter's lerp
        }
        return table[name] if name in table else super().kernel_call(name, *static)

    def output(self, r0: Array) -> tuple[NDArray[np.float64], NDArray[np.uint8]]:
        return np.asarray(fl_unit(np.asarray(r0))), self.output_bytes(r0)

    def output_bytes(self, r0: Array) -> NDArray[np.uint8]:
        return np.asarray(self._call("output_byte", np.asarray(r0)))


FLOAT32 = FloatModel()
#: What the listing means: float64, no range clamp except _sat, the final [0, 1], and the c# range.
IDEAL = FloatModel(name="ideal", precision="float64", range_clamp=None, texcrd_clamp=None)
#: float32 with llvmpipe's 8-bit bilinear filter (``texel_filter="unorm8"``): not a named profile;
#: what ``benchmarks/bench_peers.py`` compares llvmpipe's images with.
FLOAT32_UNORM8 = FloatModel(name="float32-unorm8", texel_filter="unorm8")
