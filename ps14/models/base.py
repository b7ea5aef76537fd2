"""The number-model interface every engine and sampler calls.

A number model decides how values are represented in registers and how every step computes:
input conversion (texture coordinates, colours, constants, texels, the bump matrix), source
modifiers, the primitive operations that the opcode table's bodies are written in, the destination
step (shift, rounding, clamp), the phase marker, and the output conversion. An engine never writes
``>> 12`` or ``np.clip(x, -8, 8)`` itself; it calls the model.

Representations
---------------
Fixed-point models hold register components as int64 numpy arrays of integers ``q`` (value
``q / 2**frac_bits``). Float models hold float32 or float64 arrays of the values themselves.
The op core works in a model-defined "exact" scale (for r200, products in units of 2**-24), which
``finish`` turns back into register values.

Every open numeric choice is a dataclass field of the concrete model, with its default and its
anchor in the class docstring; derive a custom model with :func:`dataclasses.replace`.

ps.1.1-1.3 listings run lowered to ps.1.4 steps (:mod:`ps14.lowering`): a model's rules are the
same for every ps.1.x version (D3D9's PixelShader1xMaxValue is one range for all four; docs/models.md,
"ps.1.1, ps.1.2 and ps.1.3"); the lowering's only new primitive is :meth:`NumberModel.quotient`.

References
----------
docs/models.md (register formats, input expansion, rounding, clamping per model); docs/reference.md
(each instruction and modifier).
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ps14.diagnostics import PS14Error

Array = NDArray[Any]
ModelKind = Literal["fixed", "float"]
#: The decoding rules of signed texel codes (``NumberModel.snorm``; docs/choices.md "signed texels").
SnormRule = Literal["d3d10", "d3d9"]
SNORM_RULES: tuple[SnormRule, ...] = ("d3d10", "d3d9")
#: The sampler's filtering arithmetic (``NumberModel.filter_kind``, ``ps14.textures.sampler`` step 5).
FilterKind = Literal["fixed", "swiftshader", "float", "unorm8"]
#: A shared primitive and the constant trailing arguments a model binds it with (see
#: :meth:`NumberModel.kernel_call`).
KernelCall = tuple[Callable[..., Any], tuple[Any, ...]]


# -- elementwise helpers of the shared primitives ----------------------------------------------
# The models' arithmetic primitives are module-level functions written with operators, ``if`` on
# constant arguments and the two helpers below, so that the same function body runs on numpy
# arrays (the numpy and reference engines) and, compiled by numba with these two names bound to
# scalar twins of identical results (ps14.engines.compiled), on one pixel's scalars.

#: The ufunc that ``np.clip`` ends in (numpy 2). Its Python wrapper first checks integer bounds
#: against ``np.iinfo`` (a few microseconds a call, a quarter of the numpy engine's per-tile
#: overhead in fixed models); called directly it gives the same results for bounds the dtype holds.
_CLIP_UFUNC: Any = getattr(getattr(np, "_core", None), "umath", None)
_CLIP_UFUNC = getattr(_CLIP_UFUNC, "clip", None) or np.clip


def clip(x: Any, lo: Any, hi: Any) -> Any:
    """``np.clip``: NaN stays NaN and ``-0.0`` stays ``-0.0`` when it is in range (numpy 2)."""
    try:
        return _CLIP_UFUNC(x, lo, hi)
    except OverflowError:  # a Python-int bound beyond an integer dtype: np.clip drops that bound
        return np.clip(x, lo, hi)


def select(cond: Any, a: Any, b: Any) -> Any:
    """``np.where``: ``a`` where ``cond`` holds, else ``b``."""
    return np.where(cond, a, b)


def negative(x: Any) -> Any:
    """texkill's test of a value (``NumberModel.negative``, and t#'s in every model): strictly
    below zero (-0.0 and NaN are not)."""
    return x < 0


def derived_name(model: NumberModel) -> str:
    """A model's name: its own, or for a model derived from a registered one (same class, any
    field changed, name left as the registered one's), ``base(field=value, ...)`` over the fields
    that differ, in field order."""
    import dataclasses
    import sys

    name = model.name
    registry = getattr(sys.modules.get("ps14.models"), "MODELS", None)
    if not registry:
        return name  # the registered models themselves are being built
    base = name.split("(", 1)[0]
    ref = registry.get(base)
    if ref is None or type(ref) is not type(model) or (name != base and not name.endswith(")")):
        return name
    diffs = []
    for f in dataclasses.fields(model):
        if f.name == "name":
            continue
        ours, theirs = getattr(model, f.name), getattr(ref, f.name)
        if ours != theirs:
            diffs.append(f"{f.name}={ours}")
    return f"{base}({', '.join(diffs)})" if diffs else base


def source_code(modifier: str) -> int:
    """A source modifier name -> its D3DSPSM token code (what the shared ``source`` functions take)."""
    from ps14.isa import SOURCE_MODIFIERS

    try:
        return SOURCE_MODIFIERS[modifier].token
    except KeyError:
        raise ValueError(f"unknown source modifier {modifier!r}") from None


@functools.lru_cache(maxsize=4096)
def _cached_kernel_call(model: NumberModel, name: str, static: tuple[Any, ...]) -> KernelCall:
    """``model.kernel_call(name, *static)``, looked up once per model and step (models are frozen)."""
    return model.kernel_call(name, *static)


@dataclass(frozen=True)
class NumberModel:
    """Base of all number models; concrete models override the methods below.

    Attributes
    ----------
    name: the profile name (``r200``, ``swiftshader``, ``float32``, ``ideal`` or a user's own).
    kind: ``fixed`` (integer registers) or ``float``.
    phase_alpha: what the phase marker does to r#.a: ``zero`` (D3D "alpha ... do not persist";
        swrast sets it to 0) or ``keep`` (SwiftShader, Nine, DXVK treat phase as a no-op).
    snorm: how the texture unit decodes the codes of a signed texel channel of n bits
        (V8U8, Q8W8V8U8, V16U16, X8L8V8U8, L6V5U5; the rule itself is
        :func:`ps14.textures.formats.signed_codes`): ``d3d10`` (default) ``max(v, -(2^(n-1) - 1)) /
        (2^(n-1) - 1)``, so the two most negative codes are both -1 (Microsoft Learn "Data
        Conversion Rules", SNORM -> FLOAT); ``d3d9`` positive codes over ``2^(n-1) - 1`` and
        negative ones over ``2^(n-1)``, so -2^(n-1) is -1 and -(2^(n-1) - 1) is not (the rule
        Wine's d3d9 ``test_signed_formats`` expects of D3D9 hardware: L6V5U5's 5-bit -15 reads
        near -15/16, "-15 does not represent -1.0"). It is a model field because it is how a
        device's texture unit converts, like its other input conversions; the texture and its
        sampler state describe only what is stored and how it is addressed.
    """

    name: str = "base"
    kind: ModelKind = "float"
    phase_alpha: Literal["zero", "keep"] = "zero"
    snorm: SnormRule = "d3d10"

    def __post_init__(self) -> None:
        # A model derived from a registered one with dataclasses.replace carries its differences in
        # its name ("r200(constants=exact12, color_bits=None)"), so it never calls itself "r200".
        object.__setattr__(self, "name", derived_name(self))
        if self.snorm not in SNORM_RULES:
            raise PS14Error(f"model {self.name!r}: snorm must be one of {', '.join(SNORM_RULES)}, "
                            f"not {self.snorm!r}")

    # -- representation -------------------------------------------------------------------------
    @property
    def dtype(self) -> np.dtype[Any]:
        raise NotImplementedError

    def zeros(self, shape: tuple[int, ...]) -> Array:
        """Registers not yet written read 0 (swrast ``init_machine``, gallium; validation forbids
        such reads anyway)."""
        return np.zeros(shape, dtype=self.dtype)

    def to_float(self, x: Array) -> NDArray[np.float64]:
        """Register values (the model's representation) -> float64 numbers.

        Fixed-point models divide the integer codes by their 1.0 (s3.12: ``q / 4096``, so code 2056
        is 0.501953125); float models return the values. Used by ``Result.registers`` and traces.
        """
        raise NotImplementedError

    def decode(self, x: Array) -> NDArray[np.float64]:
        """Register representation -> numbers: the same as :meth:`to_float` (the inverse of :meth:`encode`)."""
        return self.to_float(x)

    def encode(self, values: Any) -> Array:
        """Numbers -> the nearest register values, exactly, with no input path in between.

        Fixed-point models: ``clamp(RNE(x * 2**frac_bits))`` to the register range (s3.12:
        [-32768, 32767], i.e. [-8, 8 - 1/4096]), so ``encode(2056 / 4096)`` is code 2056 and
        ``decode(encode(x)) == x`` for every multiple of 1/4096 in range. Float models: the value in
        their precision. Unlike :meth:`color` and :meth:`constant` there is no 8-bit step and no
        [0, 1] or [-1, 1] clamp (docs/models.md, "Input expansion").
        """
        return np.asarray(values, dtype=self.dtype)

    # -- inputs ---------------------------------------------------------------------------------
    def texcoord(self, t: NDArray[np.float64]) -> Array:
        """texcrd: interpolated coordinates (after selector and divide) -> register values.

        ``t`` is float64, or (from the numpy engine, for t# read without a divide) float32 holding
        the same float32-precision numbers: the result must be the same for both (every model here
        converts ``t`` first, or computes the same numbers in float32).
        """
        raise NotImplementedError

    def color(self, v: NDArray[np.float64]) -> Array:
        """v0/v1: interpolated colours (any float; NaN reads 0) -> register values.

        Saturated to [0, 1] first (D3D). ``r200`` then quantises to 8 bits and expands:
        ``expand8(round(v * 255))``, so 0.5 becomes 128/255 -> code 2056 (0.501953125), unless
        ``color_bits=None``; ``swiftshader`` rounds ``v * 4096`` to nearest even; float models keep
        the value in their precision. See docs/models.md ("Input expansion").
        """
        raise NotImplementedError

    def constant(self, c: NDArray[np.float64]) -> Array:
        """c#: runtime or ``def`` constants (any float; NaN reads 0) -> register values.

        Clamped to [-1, 1] first (the D3D constant range: ``c0 = 2`` reads as 1, silently).
        ``r200`` (``constants="signed8"``) then goes through 8 bits: ``sign(c) expand8(round(|c|
        255))``, so 0.5 becomes code 2056; ``constants="exact12"`` is ``RNE(c * 4096)``.
        ``swiftshader``: ``floor(4095 c + 0.5)``, so 1.0 is code 4095. Float models: the clamped
        value. See docs/models.md ("Input expansion").
        """
        raise NotImplementedError

    def bump(self, m: NDArray[np.float64]) -> Array:
        """bem's matrix (M00, M01, M10, M11) of a stage -> values that ``mul`` accepts."""
        raise NotImplementedError

    def coord(self, x: Array) -> NDArray[np.float64]:
        """A register used as texture coordinate in phase 2 -> float64 coordinates."""
        raise NotImplementedError

    def from_unit_float(self, x: NDArray[np.float64]) -> Array:
        """A float texel value (float texture formats, filtered in float) -> register values."""
        raise NotImplementedError

    # -- arithmetic primitives (what ps14.isa's bodies are written in) ---------------------------
    # Each method calls the model's shared primitive (kernel_call) on operands in the model's dtype,
    # so the numpy engine and the compiled kernels compute every step with one definition.
    def _call(self, name: str, *values: Any, static: tuple[Any, ...] = ()) -> Any:
        fn, extra = _cached_kernel_call(self, name, static)
        return fn(*values, *extra)

    def _operand(self, x: Any) -> Array:
        return np.asarray(x, dtype=self.dtype)

    def source(self, x: Array, modifier: str) -> Array:
        """Apply a source modifier (an ``isa.SOURCE_MODIFIERS`` name) to register values."""
        return self._call("source", self._operand(x), static=(modifier,))

    def lift(self, a: Array) -> Array:
        """A source value in the op core's exact scale."""
        return self._call("lift", self._operand(a))

    def mul(self, a: Array, b: Array) -> Array:
        """Product of two source values, in the exact scale."""
        return self._call("mul", self._operand(a), self._operand(b))

    def add(self, x: Array, y: Array) -> Array:
        return self._call("add", x, y)

    def sub(self, x: Array, y: Array) -> Array:
        return self._call("sub", x, y)

    def comp(self, a: Array) -> Array:
        """``1 - a`` in source scale (lrp's blend complement)."""
        return self._call("comp", a)

    def quotient(self, x: Array, y: Array) -> Array:
        """``x / y`` of two values in the exact scale, as a source value (the ratio of texm3x3spec's
        reflection, :mod:`ps14.lowering`); 0 where ``y`` is 0. Fixed-point models round to nearest
        (ties away from zero) and clamp to the register range."""
        return self._call("quotient", x, y)

    def gt_half(self, a: Array) -> NDArray[np.bool_]:
        return np.asarray(self._call("gt_half", a))

    def ge_zero(self, a: Array) -> NDArray[np.bool_]:
        return np.asarray(self._call("ge_zero", a))

    def where(self, cond: NDArray[np.bool_], x: Array, y: Array) -> Array:
        return select(cond, x, y)

    def kernel_call(self, name: str, *static: Any) -> KernelCall:
        """The shared primitive behind method ``name`` and the constants it is called with.

        ``fn(*values, *extra)`` computes what the method computes, for arrays and (compiled) for
        scalars: ``source`` takes the modifier name and ``finish`` the shift and saturate flag as
        ``static``. The methods themselves call through here, so the numpy and the compiled engines
        cannot disagree about which function or which constants a step uses.

        Besides the arithmetic, the per-pixel conversions: ``color`` (v#: float64 colours),
        ``texcoord`` (texcrd: float64 coordinates, or float32 where the model says they give the
        same values; float models take them in their dtype), ``coord`` and ``to_float`` (register
        values as float64 coordinates and numbers), ``output_byte`` (r0 -> the A8R8G8B8 byte) and
        ``negative`` (texkill's test).
        """
        if name == "where":
            return select, ()
        if name == "negative":
            return negative, ()
        raise NotImplementedError(f"{type(self).__name__} has no shared primitive {name!r}")

    def override(self, opcode: str) -> Any:
        """A model's own body for an opcode where its anchor computes it differently, else None."""
        return None

    # -- destination, phase, output -------------------------------------------------------------
    def finish(self, e: Array, shift: int, saturate: bool) -> Array:
        """The exact op result -> register values: instruction shift, rounding, saturate or range clamp."""
        return np.asarray(self._call("finish", self._operand(e), static=(shift, saturate)), dtype=self.dtype)

    def at_phase(self, alpha: Array) -> Array:
        """What r#.a holds after the phase marker."""
        return alpha if self.phase_alpha == "keep" else np.zeros_like(alpha)

    def negative(self, x: Array) -> NDArray[np.bool_]:
        """texkill's test on register values: strictly below zero."""
        return np.asarray(self._call("negative", x))

    def output(self, r0: Array) -> tuple[NDArray[np.float64], NDArray[np.uint8]]:
        """r0 after the last instruction -> (colour as float in [0, 1], A8R8G8B8 bytes in r, g, b, a)."""
        raise NotImplementedError

    def output_bytes(self, r0: Array) -> NDArray[np.uint8]:
        """The bytes of :meth:`output` alone (a model may compute them without the colour)."""
        return self.output(r0)[1]

    # -- texture filtering parameters (read by ps14.textures.sampler) ----------------------------
    @property
    def filter_kind(self) -> FilterKind:
        """How the sampler filters for this model (``ps14.textures.sampler``, step 5)."""
        return "float" if self.kind == "float" else "fixed"
