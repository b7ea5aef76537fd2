"""The ``swiftshader`` model: SwiftShader's legacy ps_1_x fixed-point pipeline, bit for bit.

Every step below is what google/swiftshader's ``PixelPipeline.cpp``, ``SamplerCore.cpp`` and
``PixelProcessor.cpp`` (commit 103a69bd6c82) compute, as docs/models.md summarises them. ps14
claims "bit-exact to the documented model", not to a SwiftShader binary.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ps14.isa import OpEnv, rg_result
from ps14.models.base import Array, FilterKind, KernelCall, clip, select, source_code
from ps14.models.fixed import R200, expand_unorm8

I64 = np.int64
S16_MIN, S16_MAX = -0x8000, 0x7FFF


def sat16(x: Any) -> Any:
    """Signed 16-bit saturation (``paddsw``/``psubsw``)."""
    return clip(x, S16_MIN, S16_MAX)


def wrap16(x: Any) -> Any:
    """Plain 16-bit wrap-around (what a 16-bit negate of -0x8000 gives)."""
    return ((x + 0x8000) & 0xFFFF) - 0x8000


# -- shared primitives (arrays here, one pixel's int64 scalars in the compiled engine) ------------

def sw_source(x: Any, mod: int) -> Any:
    """SwiftShader's source modifiers (``mod`` a D3DSPSM code), 16-bit saturating or wrapping."""
    if mod == 1:
        return wrap16(-x)
    if mod == 2:
        return sat16(x - 0x0800)
    if mod == 3:
        return sat16(0x0800 - x)
    if mod == 6:
        return sat16(0x1000 - x)
    if mod == 7:
        return sat16(2 * x)
    if mod == 8:
        return wrap16(-sat16(2 * x))
    if mod == 4:
        return sat16(2 * sat16(x - 0x0800))
    if mod == 5:
        return sat16(2 * sat16(0x0800 - x))
    return x  # none, _dz, _dw


def sw_lift(a: Any) -> Any:
    return a


def sw_mul(a: Any, b: Any) -> Any:
    # MulHigh, then four AddSat doublings; saturating each doubling equals saturating x16.
    return sat16((a * b >> 16) * 16)


def sw_add(x: Any, y: Any) -> Any:
    return sat16(x + y)


def sw_sub(x: Any, y: Any) -> Any:
    return sat16(x - y)


def sw_comp(a: Any) -> Any:
    return sat16(0x1000 - a)


def sw_bem_term(x: Any, k: Any) -> Any:
    """One bem product: ``MulHigh(x, M) << 4``, saturated."""
    return sat16((x * k >> 16) << 4)


def sw_finish(e: Any, shift: int, saturate: bool) -> Any:
    d = sat16(e << shift) if shift > 0 else (e >> -shift)
    if saturate:
        return clip(d, 0, 0x1000)
    return d


# -- conversions (float64 in; the float32 steps are SwiftShader's) --------------------------------

def sw_texcoord(t: Any) -> Any:
    """texcrd [4.5]: ``RoundShort4(clamp(float32(t) 0x1000, -0x8000, 0x7FFF))`` (NaN reads 0)."""
    uw = np.float32(t) * np.float32(0x1000)
    return np.int64(np.rint(clip(select(uw != uw, 0.0, uw), S16_MIN, S16_MAX)))


def sw_color(v: Any) -> Any:
    """v# [4.1]: saturated (NaN reads 0), then ``RoundShort4(float32(v) 0x1000)``."""
    x = np.float32(v)
    x = clip(select(x != x, 0.0, x), 0.0, 1.0)
    return sat16(np.int64(np.rint(x * np.float32(0x1000))))


def sw_coord(q: Any) -> Any:
    """A register as a dependent coordinate [4.5]: ``float32(q) * float32(1 / 0x0FFE)``."""
    return np.float64(np.float32(q) * np.float32(1.0 / 0x0FFE))


def sw_output16(r: Any) -> Any:
    """r0 at the output [4.7]: clamped to [0, 0x0FFF] and shifted to 16-bit UNORM."""
    return clip(r, 0, 0x0FFF) << 4


def sw_output_byte(r: Any, exact: bool) -> Any:
    """The A8R8G8B8 byte [4.7]: ``(x - (x >> 8) + 0x80) >> 8`` of :func:`sw_output16` with
    ``exact_color_rounding``, else ``x >> 8``."""
    x16 = sw_output16(r)
    u8 = (x16 - (x16 >> 8) + 0x80) >> 8 if exact else x16 >> 8
    return np.uint8(clip(u8, 0, 255))


@dataclass(frozen=True)
class SwiftShader(R200):
    """SwiftShader's Short4 pipeline: 0x1000 = 1.0, saturating 16-bit adds at every step.

    Attributes (anchors in SwiftShader's sources, the brackets naming the part: [4.1] input
    conversion in ``PixelProcessor.cpp``/``PixelPipeline.cpp``, [4.3] arithmetic and [4.4] modifiers
    in ``PixelPipeline.cpp``, [4.5] coordinates, [4.6] texels in ``SamplerCore.cpp``, [4.7] output)
    ----------
    constants: ``iround(4095 * clamp(c, -1, 1))`` with ``iround(x) = floor(x + 0.5)``, so 1.0 is
        0x0FFF [4.1]. Bump matrix ``iround(4095 * m)``, no clamp but 16-bit [4.1].
    colours: ``RoundShort4(v * 0x1000)``: RNE and saturation [4.1]; v# are saturated first (D3D).
    texels: ``(v * 257) >> 4`` [4.6]; signed components ``>> 3`` of the 16-bit replicated value.
    mul: ``MulHigh(a, b)`` (``floor(a*b / 2**16)``) then four saturating doublings [4.3].
    lrp: ``SubSat(b, c)``, ``MulHigh`` with a, four doublings, ``AddSat(+c)`` [4.3].
    bem: ``MulHigh(src1.x, M00) << 4`` + ``MulHigh(src1.y, M10) << 4``, then ``+ src0.x`` [4.3].
    shift: ``_xN`` by saturating doublings, ``_dN`` by arithmetic shift (floor); ``_sat`` to
        [0, 0x1000] [4.4].
    texcrd: ``RoundShort4(clamp(t * 0x1000, -0x8000, 0x7FFF))`` [4.5].
    dependent reads: coordinate = ``float32(q) * float32(1 / 0x0FFE)`` [4.5].
    phase: nothing happens at the marker (alpha kept) [4.4].
    output: r0 clamped to [0, 0x0FFF], shifted to 16-bit unorm; with ``exact_color_rounding``
        (the D3D build's effective default) 8-bit = ``(x - (x >> 8) + 0x80) >> 8``, else ``x >> 8``
        [4.7].
    """

    name: str = "swiftshader"
    kind: Literal["fixed", "float"] = "fixed"
    phase_alpha: Literal["zero", "keep"] = "keep"
    texel_expand: Literal["round", "replicate"] = "replicate"
    exact_color_rounding: bool = True

    @property
    def filter_kind(self) -> FilterKind:
        return "swiftshader"

    # -- inputs ---------------------------------------------------------------------------------
    def texcoord(self, t: NDArray[np.float64]) -> Array:
        with np.errstate(over="ignore"):  # beyond float32 is +-inf, which saturates
            return np.asarray(self._call("texcoord", np.asarray(t)))

    def color(self, v: NDArray[np.float64]) -> Array:
        with np.errstate(over="ignore"):
            return np.asarray(self._call("color", np.asarray(v)))

    def constant(self, c: NDArray[np.float64]) -> Array:
        """``floor(4095 clamp(c, -1, 1) + 0.5)`` in float32 (1.0 is code 4095); with
        ``constants="exact12"`` (exact inputs, :func:`ps14.run_pixel`) R200's ``RNE(c 4096)``."""
        if self.constants == "exact12":
            return R200.constant(self, c)
        x = np.clip(np.nan_to_num(np.asarray(c, dtype=np.float32), nan=0.0), -1.0, 1.0)
        return np.floor(np.float32(4095) * x + np.float32(0.5)).astype(I64)

    def bump(self, m: NDArray[np.float64]) -> Array:
        x = np.nan_to_num(np.asarray(m, dtype=np.float32), nan=0.0)
        return sat16(np.floor(np.float32(4095) * np.clip(x, -8, 8) + np.float32(0.5)).astype(I64))

    def expand8(self, v: Array) -> Array:
        return expand_unorm8(v, "replicate", 12)

    def coord(self, x: Array) -> NDArray[np.float64]:
        return np.asarray(self._call("coord", np.asarray(x)))

    # -- arithmetic (each method calls its shared primitive through kernel_call) ---------------
    def kernel_call(self, name: str, *static: Any) -> KernelCall:
        if name == "source":
            return sw_source, (source_code(static[0]),)
        if name == "finish":
            return sw_finish, (int(static[0]), bool(static[1]))
        table: dict[str, KernelCall] = {
            "lift": (sw_lift, ()), "mul": (sw_mul, ()), "add": (sw_add, ()), "sub": (sw_sub, ()),
            "comp": (sw_comp, ()), "bem_term": (sw_bem_term, ()),
            "color": (sw_color, ()), "texcoord": (sw_texcoord, ()), "coord": (sw_coord, ()),
            "output_byte": (sw_output_byte, (self.exact_color_rounding,)),
        }
        return table[name] if name in table else super().kernel_call(name, *static)

    def bem_term(self, x: Array, k: Array) -> Array:
        fn, extra = self.kernel_call("bem_term")
        return fn(np.asarray(x, dtype=I64), k, *extra)

    def override(self, opcode: str) -> Any:
        return {"lrp": _sw_lrp, "bem": _sw_bem}.get(opcode)

    def output(self, r0: Array) -> tuple[NDArray[np.float64], NDArray[np.uint8]]:
        return sw_output16(r0).astype(np.float64) / 0xFFFF, self.output_bytes(r0)

    def output_bytes(self, r0: Array) -> NDArray[np.uint8]:
        return np.asarray(self._call("output_byte", r0))


def _sw_lrp(m: SwiftShader, s: list[Array], env: OpEnv) -> Array:
    a, b, c = s
    return m.add(m.mul(m.sub(b, c), a), c)


def _sw_bem(m: SwiftShader, s: list[Array], env: OpEnv) -> Array:
    a, b = s
    assert env.bump is not None
    m00, m01, m10, m11 = env.bump

    r = m.add(m.add(m.bem_term(b[..., 0], m00), m.bem_term(b[..., 1], m10)), a[..., 0])
    g = m.add(m.add(m.bem_term(b[..., 0], m01), m.bem_term(b[..., 1], m11)), a[..., 1])
    return rg_result(r, g)
