"""Running a listing: :func:`run` over many pixels, :func:`run_pixel` for one, and their results.

This module turns what a user passes (a listing, named input arrays, constants, textures, bump
matrices, a profile name) into a prepared :class:`Job` that either engine executes, and wraps
what comes back in a :class:`Result` that is the same whichever engine produced it.
"""

from __future__ import annotations

import sys
import warnings
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import TYPE_CHECKING, Any, Literal

import numpy as np
from numpy.typing import NDArray

from ps14.diagnostics import PS14Error, ShaderError, Unavailable
from ps14.engines.common import quiet_floats
from ps14.inputs import INPUT_NAMES, Affine, constant_table, input_array
from ps14.job import Job
from ps14.lowering import LAST, resolve_projection
from ps14.models import NumberModel, get_model
from ps14.program import Plan, plan, refuse_projection
from ps14.progress import log as progress_log
from ps14.shader import Shader

if TYPE_CHECKING:
    from ps14.engines.common import EngineOutput
    from ps14.engines.cost import Choice, KernelState

EngineName = Literal["auto", "numpy", "reference", "compiled"]
DEFAULT_ENGINE: EngineName = "auto"
#: Where ps14 reports what it does on the way (:data:`ps14.progress.log`).
log = progress_log
#: Pixels per tile of the compiled engine's per-segment path (the numpy engine has its own,
#: :data:`ps14.engines.vector.TILE`): small enough that a tile's registers stay in the CPU caches
#: (measured fastest on the 2-core CI machine); the tile size never changes a result (tiles are
#: whole rows of 2x2 quads).
DEFAULT_TILE = 1 << 13


def _same(a: Any, b: Any) -> bool:
    """Equal bits (floats compared as bytes, so NaN and -0.0 count), or both absent."""
    if a is None or b is None:
        return a is None and b is None
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype.kind == "f":
        if a.shape != b.shape or a.dtype != b.dtype:
            return False
        # Unsigned integers of the item's own size: a view that changed the item size would fail on
        # a 0-d array (one pixel) and on arrays whose last axis is not contiguous.
        bits = np.dtype(f"u{a.dtype.itemsize}")
        return bool(np.array_equal(a.view(bits), b.view(bits)))
    return bool(np.array_equal(a, b))


@dataclass(frozen=True)
class Result:
    """What a run produced; identical in layout whichever engine ran it.

    Attributes
    ----------
    rgba8: (*shape, 4) uint8: the A8R8G8B8 framebuffer value in r, g, b, a order. Killed pixels are 0.
    killed: (*shape) bool: texkill discarded the pixel.
    depth: (*shape) float64 in [0, 1] from texdepth, or None when the program has no texdepth.
    raw: ``{"r0": ...}``: final temporaries in the model's representation (integer codes q, int16,
        for the s3.12 models; float32/float64 values for float models), for bit-for-bit comparisons:
        r0-r5, or only r0 after a run with ``skip_dead=True``.
    model: the number model that ran.
    engine: the engine that ran.
    color: (property) (*shape, 4) float64 in [0, 1]: r0 after the model's output conversion, before
        any 8-bit framebuffer rounding (what a float render target receives). Killed pixels are 0.
        Computed from ``raw["r0"]`` on first access.
    registers: (property) ``{"r0": (*shape, 4) float64, ...}``: final temporaries as numbers.
    """

    rgba8: NDArray[np.uint8]
    killed: NDArray[np.bool_]
    depth: NDArray[np.float64] | None
    raw: dict[str, NDArray[Any]]
    model: NumberModel
    engine: str

    @cached_property
    def color(self) -> NDArray[np.float64]:
        # The engines store r0 exactly (int16 codes or the float model's dtype); widened to the
        # model's working dtype, the output conversion gives the bits it gives inside an engine.
        color = self.model.output(np.asarray(self.raw["r0"]).astype(self.model.dtype))[0]
        if self.killed.any():
            color[self.killed] = 0.0
        return color

    @property
    def profile(self) -> str:
        return self.model.name

    @property
    def registers(self) -> dict[str, NDArray[np.float64]]:
        return {k: self.model.to_float(v) for k, v in self.raw.items()}

    def same_bits(self, other: Result, registers: tuple[str, ...] | None = None) -> bool:
        """True when both runs agree bit for bit in every output and in ``registers`` (default all
        that both runs kept; ``("r0",)`` is what a run with ``skip_dead=True`` keeps)."""
        names = tuple(k for k in self.raw if k in other.raw) if registers is None else registers
        return (_same(self.color, other.color) and _same(self.rgba8, other.rgba8)
                and _same(self.killed, other.killed) and _same(self.depth, other.depth)
                and all(_same(self.raw[k], other.raw[k]) for k in names))


@dataclass(frozen=True)
class PixelResult:
    """One pixel's result: the same fields as :class:`Result` without the pixel axes."""

    color: tuple[float, float, float, float]
    rgba8: tuple[int, int, int, int]
    killed: bool
    depth: float | None
    registers: dict[str, tuple[float, float, float, float]]
    raw: dict[str, tuple[Any, ...]] = field(default_factory=dict)
    #: The name of the model that ran (with ``exact_inputs``: e.g. ``r200(constants=exact12, color_bits=None)``).
    model: str = ""


#: Texture formats a sampler family does not decode, by ``NumberModel.filter_kind``: the SwiftShader
#: sampler's signed path widens 8-bit and 16-bit channels only, and the mixed bump-luminance formats
#: (signed U, V of 5 or 8 bits, unsigned L) are neither (docs/choices.md, "Bump-luminance formats").
UNMODELLED_FORMATS: dict[str, tuple[str, ...]] = {"swiftshader": ("X8L8V8U8", "L6V5U5")}


def _bump_matrix(stage: Any, value: Any) -> NDArray[np.float64]:
    """A stage's bump-environment state -> six floats (M00, M01, M10, M11, LSCALE, LOFFSET)."""
    m = np.asarray(value, dtype=np.float64) if not isinstance(value, str) else np.zeros(0)
    if m.shape == (2, 2):
        # D3DTSS_BUMPENVMAT00, 01, 10, 11 as a 2x2 matrix [[M00, M01], [M10, M11]].
        m = m.reshape(4)
    if m.shape == (4,):
        m = np.concatenate([m, np.zeros(2)])  # D3D's default luminance scale and offset: 0, 0
    if m.shape != (6,) or not np.all(np.isfinite(m)):
        raise ShaderError(f"bump matrix of stage {stage}: give four finite numbers (M00, M01, M10, M11), a 2x2 "
                          f"matrix, or six (and texbeml's BUMPENVLSCALE, BUMPENVLOFFSET), not {value!r}")
    return m


def _stage_index(key: Any, what: str) -> int:
    text = str(key).lower().lstrip("s")
    if not text.isdigit() or not 0 <= int(text) < 6:
        raise ShaderError(f"{what} {key!r}: ps.1.4 has texture stages 0-5")
    return int(text)


def _projection(projected: Mapping[Any, Any]) -> dict[int, int | str]:
    """``{stage: count}`` checked: D3DTTFF_COUNT3 or 4, or ``"last"`` (no valid count)."""
    out: dict[int, int | str] = {}
    for key, count in projected.items():
        stage = _stage_index(key, "projected stage")
        if isinstance(count, str) and count.strip().lower() == LAST:
            out[stage] = LAST
        elif count in (3, 4) and not isinstance(count, bool):
            out[stage] = int(count)
        else:
            raise ShaderError(f"projected={{{key!r}: {count!r}}}: give the stage's D3DTTFF_COUNTn, 3 (divide x, y "
                              "by z) or 4 (by w), or 'last' (D3DTTFF_PROJECTED without a count, or an invalid word "
                              "such as 0xffffffff: the coordinate set's last component)")
    return out


def _components(value: Any) -> int:
    """How many components an input gives (an :class:`Affine` plane, or an unreadable value that
    :func:`input_array` rejects later, counts four)."""
    if isinstance(value, Affine):
        return 4
    try:
        shape = np.shape(value)
    except ValueError:
        return 4
    return int(shape[-1]) if shape and 1 <= shape[-1] <= 4 else 4


def prepare(program: str | Shader | Plan, inputs: Mapping[str, Any] | None, constants: Mapping[Any, Any] | None,
            textures: Mapping[Any, Any] | None, bump: Mapping[Any, Any] | None,
            profile: str | NumberModel, initial: Mapping[str, Any] | None = None,
            projected: Mapping[Any, Any] | None = None) -> Job:
    """Validate and convert a run request; every problem is a :class:`ShaderError` naming it."""
    from ps14 import arguments
    from ps14.textures.texture import stage_binding

    inputs = arguments.mapping("inputs", inputs, "{'t0': array, 'v0': (r, g, b, a)}")
    constants = arguments.mapping("constants", constants, "{'c0': (x, y, z, w)}")
    textures = arguments.mapping("textures", textures, "{0: ps14.texture_2d(array)}")
    bump = arguments.mapping("bump", bump, "{1: (M00, M01, M10, M11)}")
    initial = arguments.mapping("initial", initial, "{'r1': (x, y, z, w)}")
    projected = arguments.mapping("projected", projected, "{1: 4}")
    given = {str(k).lower(): v for k, v in inputs.items()}
    requested = _projection(projected)
    proj = resolve_projection(requested, {int(n[1]): _components(v) for n, v in given.items() if n in INPUT_NAMES[:6]})
    if isinstance(program, Plan):
        # Compared whenever projected= is given: a request the inputs' size leaves unprojected
        # (proj empty) still differs from a plan that divides.
        if requested and proj != program.projected:
            raise ShaderError("projected= changes the program: pass the listing (or Shader), not a plan made "
                              "without it")
        p = program
    else:
        p = plan(program, proj)
    if requested:
        # A stage left unprojected by its coordinates' size is still a request of a ps.1.1-1.3 rule.
        refuse_projection(p.shader)
    model = get_model(profile)
    unknown = sorted(set(given) - set(INPUT_NAMES))
    if unknown:
        raise ShaderError(f"unknown input {', '.join(unknown)}; inputs are t0-t5 and v0-v1")
    missing = sorted(p.inputs - set(given))
    if missing:
        raise ShaderError(f"the program reads {', '.join(missing)} but no value was given for it")
    arrays: dict[str, Any] = {name: given[name] if isinstance(given[name], Affine) else input_array(name, given[name])
                              for name in sorted(p.inputs)}
    try:
        shape = np.broadcast_shapes(*(a.shape[:2] if isinstance(a, Affine) else a.shape[:-1]
                                      for a in arrays.values())) if arrays else ()
    except ValueError:
        shapes = ", ".join(f"{k}: {a.shape}" for k, a in arrays.items())
        raise ShaderError(f"input shapes do not broadcast to one pixel shape ({shapes})") from None
    for name, a in arrays.items():
        if isinstance(a, Affine):
            if a.shape != shape:
                raise ShaderError(f"input {name} is an Affine over {a.shape[0]} rows x {a.shape[1]} columns but the "
                                  f"pixel shape of the inputs is {shape}: an Affine input must span the whole image")
            continue
        # A view: the engines take each tile from it (and round t# to float32 there).
        arrays[name] = np.broadcast_to(a, shape + (4,))
    consts = constant_table(model, constants, p.defines)
    bound: dict[int, tuple[Any, Any]] = {}
    for key, value in textures.items():
        stage = _stage_index(key, "texture stage")
        bound[stage] = stage_binding(stage, value)
    for stage, (tex, _) in bound.items():
        if tex.format in UNMODELLED_FORMATS.get(model.filter_kind, ()):
            raise ShaderError(f"texture stage {stage}: the {model.name} model's sampler does not decode {tex.format} "
                              f"(how SwiftShader converts the bump-luminance formats is not modelled); use "
                              f"profile r200, float32 or ideal for it")
    absent = sorted(p.stages - set(bound))
    if absent:
        how = "a texture instruction of t#" if p.lowered else "texld r#"
        raise ShaderError(f"the program samples texture stage {', '.join(map(str, absent))} ({how}) but no "
                          "texture is bound there; pass textures={stage: texture}")
    mats = {_stage_index(k, "bump matrix stage"): _bump_matrix(k, v) for k, v in bump.items()}
    bump_q = {s: tuple(model.bump(mats.get(s, np.zeros(6))[:4])) for s in p.bem_stages}
    for slot, pairs in p.luminance.items():
        # texbeml's (BUMPENVLSCALE, BUMPENVLOFFSET) in the bump slots the lowering chose (D3D's
        # defaults are 0, 0), converted like bump matrices.
        entries = np.zeros(4)
        for pair, stage in pairs.items():
            at = 0 if pair == "x" else 2
            entries[at:at + 2] = mats.get(stage, np.zeros(6))[4:]
        bump_q[slot] = tuple(model.bump(entries))
    quads = len(shape) == 2 and shape[0] % 2 == 0 and shape[1] % 2 == 0
    start: dict[int, Any] = {}
    temporaries = [n for n in p.registers if n[0] == "r"]
    for key, value in initial.items():
        name = str(key).lower()
        if name not in temporaries:
            raise ShaderError(f"initial register {key!r}: only temporaries {', '.join(sorted(temporaries))} can be "
                              "preset")
        vec = np.asarray(input_array(name, value), dtype=np.float64)
        if vec.shape != (4,):
            raise ShaderError(f"initial register {name}: give one to four numbers")
        # Converted like texcrd data: the nearest register value (s3.12 saturated in fixed models).
        start[p.registers.index(name)] = model.texcoord(vec[None])[0]
    return Job(p, model, tuple(shape), arrays, consts, bump_q, bound, quads, start)


def run(program: str | Shader | Plan, inputs: Mapping[str, Any] | None = None,
        constants: Mapping[Any, Any] | None = None, textures: Mapping[Any, Any] | None = None,
        bump: Mapping[Any, Any] | None = None, profile: str | NumberModel = "r200",
        engine: EngineName = DEFAULT_ENGINE, tile: int | None = None,
        initial: Mapping[str, Any] | None = None, skip_dead: bool = False,
        processes: int | None = None, projected: Mapping[Any, Any] | None = None) -> Result:
    """Run a ps.1.x listing over many pixels (ps.1.1-1.3 run lowered to ps.1.4 steps, :mod:`ps14.lowering`).

    Parameters
    ----------
    program: listing text, a :class:`~ps14.Shader`, or a plan.
    inputs: ``{"t0": array (..., k), ...}`` with k = 1-4 components (missing ones default to
        x, y, z = 0, w = 1), float32 arrays used as they are, others as float64; or an
        :class:`~ps14.Affine` (linear over an ``(h, w)`` image, nothing stored per pixel). All
        inputs broadcast to one pixel shape: ``()``, ``(n,)`` or ``(h, w)``; an ``(h, w)`` image
        with even sides gives textures their 2x2-quad derivatives.
    constants: ``{"c0": (x, y, z, w), ...}`` runtime constants (a ``def`` overrides them).
    textures: ``{stage: texture}`` or ``{stage: (texture, sampler_state)}`` for the stages sampled.
    bump: ``{stage: (M00, M01, M10, M11)}`` bump-environment matrices for bem, texbem and texbeml;
        ``(M00, M01, M10, M11, LSCALE, LOFFSET)`` adds texbeml's luminance scale and offset (D3D's
        BUMPENVLSCALE, BUMPENVLOFFSET; default 0, 0).
    projected: ``{stage: 3 | 4 | "last"}``: ps.1.1-1.3 stages whose D3DTTFF_PROJECTED flag is set,
        with their D3DTTFF_COUNTn: ``tex``, ``texbem``, ``texbeml`` of the stage divide x, y by z (3)
        or w (4); ``"last"`` (the flag without a valid count: D3DTTFF_PROJECTED alone, 0xffffffff)
        by the last component the stage's input gives, z of three, w of four. A count beyond the
        components the input gives leaves the read unprojected
        (:func:`ps14.lowering.resolve_projection`).
    profile: number model name (``r200``, ``swiftshader``, ``float32``, ``ideal``) or a model.
    engine: ``auto`` (default: the engine expected to give the result first, counting the time to
        load or compile a kernel; :func:`choose_engine`, :mod:`ps14.engines.cost`),
        ``numpy`` (vectorised), ``compiled`` (numba kernels, multi-threaded; an
        :class:`EngineUnavailable` error when numba is missing) or ``reference`` (per pixel, slow,
        the oracle). Every engine
        gives the same bits; ``Result.engine`` names the one that ran.
    tile: pixels per tile of the numpy and compiled engines (never changes the result); default
        each engine's own (:data:`ps14.engines.vector.TILE`, :data:`DEFAULT_TILE`).
    initial: ``{"r1": (x, y, z, w)}``: start temporaries with these values instead of 0, a testing
        and teaching aid (e.g. sentinels that show which components an instruction leaves alone);
        validation still requires the program to write what it reads.
    skip_dead: let the numpy and compiled engines skip dead instructions, components and texture
        stages (:mod:`ps14.analysis`) and keep only r0 of the final temporaries: ``color``,
        ``rgba8``, ``killed``, ``depth`` and ``raw["r0"]`` are unchanged, ``raw`` holds only
        ``"r0"``. The reference engine computes everything but keeps only r0 too.
    processes: how many processes may share a large frame of the numpy engine (1 or more; default
        ``$PS14_PROCESSES``, else the usable CPUs, at most 8): tiles go to whichever process is
        free, on Linux, and only where forking is safe (:mod:`ps14.engines.forking`). Never
        changes the result.

    Raises
    ------
    ShaderError: invalid program, missing or malformed inputs, unbound texture stages.
    EngineUnavailable: ``engine="compiled"`` without numba.
    """
    from ps14.arguments import whole_number

    if processes is not None:
        processes = whole_number("processes", processes)
    if tile is not None:
        tile = whole_number("tile", tile)
    with quiet_floats():  # hostile inputs give the models' documented IEEE results, not warnings
        return _run(program, inputs, constants, textures, bump, profile, engine, tile, initial, skip_dead,
                    processes, projected)


def _run(program: str | Shader | Plan, inputs: Mapping[str, Any] | None, constants: Mapping[Any, Any] | None,
         textures: Mapping[Any, Any] | None, bump: Mapping[Any, Any] | None, profile: str | NumberModel,
         engine: EngineName, tile: int | None, initial: Mapping[str, Any] | None, skip_dead: bool,
         processes: int | None, projected: Mapping[Any, Any] | None = None) -> Result:
    job = prepare(program, inputs, constants, textures, bump, profile, initial, projected)
    if skip_dead:
        job = replace(job, skip_dead=True)
    name = choose_engine(engine, job)
    return finish_result(job, EXECUTORS[name](job, tile, processes), name)


def _numpy(job: Job, tile: int | None, processes: int | None) -> EngineOutput:
    from ps14.engines import vector

    return vector.execute(job, tile=vector.TILE if tile is None else tile, processes=processes)


def _reference(job: Job, tile: int | None, processes: int | None) -> EngineOutput:
    from ps14.engines import reference

    return reference.execute(job)


def _compiled(job: Job, tile: int | None, processes: int | None) -> EngineOutput:
    from ps14.engines.compiled import execute

    return execute(job, tile=DEFAULT_TILE if tile is None else tile)


#: The engines, by name: each runs a job with a tile size and a process count (None: its own
#: defaults; an engine ignores what it has no use for). Every engine gives the same bits.
#: (Imported when first used: the compiled engine imports numba.)
EXECUTORS: dict[str, Callable[[Job, int | None, int | None], EngineOutput]] = {
    "numpy": _numpy, "reference": _reference, "compiled": _compiled}
#: Engine names a caller can give: the executors, and ``auto``, which picks the one expected to
#: finish first (:func:`choose_engine`).
ENGINES: tuple[str, ...] = (*EXECUTORS, "auto")


class EngineUnavailable(Unavailable):
    """An engine asked for by name that cannot run here (the compiled engine without numba)."""


def choose_engine(engine: str, job: Job | None = None) -> str:
    """The engine that runs.

    ``numpy`` and ``reference`` run as asked; ``compiled`` runs when numba is installed and is an
    :class:`EngineUnavailable` error otherwise (an explicit request is never quietly replaced).
    ``auto`` runs the engine with the shorter expected time to the result
    (:mod:`ps14.engines.cost`, :func:`auto_choice`), reports its choice on the ``ps14`` logger
    (DEBUG) and, when numba is missing where the compiled engine would have been faster, says so
    once per process (a ``RuntimeWarning``).
    """
    if engine not in ENGINES:
        raise PS14Error(f"unknown engine {engine!r}; choose one of {', '.join(ENGINES)}")
    if engine in ("numpy", "reference"):
        return engine
    if engine == "compiled" or job is None:
        from ps14.engines.compiled import available

        if available():
            return "compiled"
        if engine == "compiled":
            raise EngineUnavailable("engine 'compiled' needs numba, which is not installed: pip install "
                                    "'ps14[compiled]', or use engine 'numpy' (or 'auto', which falls back to it)")
        return "numpy"
    choice = auto_choice(job)
    log.debug("engine auto -> %s: %s", choice.engine, choice.reason)
    if choice.fallback:
        _warn_no_numba()
    return choice.engine


def auto_choice(job: Job) -> Choice:
    """``auto``'s :class:`~ps14.engines.cost.Choice` for a job: finds what :func:`ps14.engines.cost.choose`
    needs (numba, fusability, the kernel's state), importing numba only when the answer depends on it."""
    from ps14.engines.cost import COSTS, Choice, choose, numba_installed

    pixels = int(np.prod(job.shape))
    if not numba_installed():
        return choose(pixels, numba=False, fusable=True, kernel=None, costs=COSTS)
    if COSTS.numpy_wins_anyway(pixels) and "ps14.engines.compiled" not in sys.modules:
        # No kernel can be compiled in this process yet, and numpy beats loading one from disk.
        return Choice("numpy", f"expected numpy {COSTS.seconds('numpy', pixels):.2f} s, less than loading a "
                               f"compiled kernel ({COSTS.load_s:.1f} s) for {pixels} pixels")
    from ps14.engines import compiled

    if not compiled.available():
        return choose(pixels, numba=False, fusable=compiled.fusable(job), kernel=None, costs=COSTS)
    if not compiled.fusable(job):
        return choose(pixels, numba=True, fusable=False, kernel=None, costs=COSTS)
    state: KernelState = ("ready" if compiled.is_compiled(job) else
                          "cached" if compiled.is_compiled(job, disk=True) else "cold")
    return choose(pixels, numba=True, fusable=True, kernel=state, costs=COSTS)


_warned: list[bool] = []


def _warn_no_numba() -> None:
    if not _warned:
        _warned.append(True)
        warnings.warn("numba is not installed: engine auto runs the numpy engine, where the compiled one would "
                      "be faster (pip install 'ps14[compiled]')", RuntimeWarning, stacklevel=5)


def finish_result(job: Job, out: Any, engine: str) -> Result:
    """An engine's output -> :class:`Result`; killed pixels read 0 (the framebuffer keeps its value),
    and a NaN in a float model's registers is the canonical quiet NaN.

    Which NaN an operation on NaNs returns (sign and payload) IEEE 754 leaves open (2019, sections
    6.2.3 and 6.3; x86 returns its first NaN operand, or the negative default NaN for an invalid
    operation), and numpy's loops and compiled code may order a commutative operation's operands
    either way. No model gives NaN bits a meaning -- comparisons, texkill, coordinates, texdepth and
    the output treat every NaN alike -- so the registers report one NaN (docs/choices.md), and every
    engine gives the same bits.
    """
    if out.killed.any():
        out.rgba8[out.killed] = 0
    if out.r.dtype.kind == "f":
        np.copyto(out.r, np.array(np.nan, dtype=out.r.dtype), where=np.isnan(out.r))
    raw = {job.plan.registers[i]: out.r[i] for i in range(out.r.shape[0])}
    return Result(out.rgba8, out.killed, out.depth, raw, job.model, engine)


def exact_model(profile: str | NumberModel) -> NumberModel:
    """The model with exact inputs: c# and v# become the nearest register values (s3.12:
    ``RNE(x * 4096)``, so a value ``q / 4096`` is code q) instead of passing the 8-bit colour and
    constant paths; the [0, 1] and [-1, 1] input clamps stay (they are D3D's). Float models are
    exact already. The model's name says so, e.g. ``r200(constants=exact12, color_bits=None)``."""
    model = get_model(profile)
    if model.kind != "fixed":
        return model
    return replace(model, constants="exact12", color_bits=None)  # type: ignore[call-arg]


def run_pixel(program: str | Shader | Plan, profile: str | NumberModel = "r200",
              textures: Mapping[Any, Any] | None = None, bump: Mapping[Any, Any] | None = None,
              engine: EngineName = "reference", exact_inputs: bool = False,
              projected: Mapping[Any, Any] | None = None, **registers: Any) -> PixelResult:
    """Run a listing on one pixel, registers given by name.

    Example
    -------
    >>> ps14.run_pixel("ps.1.4\\nmov r0, v0", v0=(0.5, 0.25, 1, 1)).rgba8
    (128, 64, 255, 255)

    ``t0=(x, y, z, w)``, ``v0=(r, g, b, a)`` set inputs, ``c1=(...)`` constants and ``r2=(...)``
    initial temporaries (see :func:`run`).

    ``exact_inputs=True`` bypasses the 8-bit input expansion of fixed-point models: c# and v# are
    converted to the nearest register value (:func:`exact_model`), so ``c0=(0.5,) * 4`` is code
    2048 in r200 (not 2056) and a value ``q / 4096`` is code q exactly. The result says so:
    ``PixelResult.model`` is the model that ran, named e.g. ``r200(constants=exact12, color_bits=None)``.
    """
    if exact_inputs:
        profile = exact_model(profile)
    inputs = {k: v for k, v in registers.items() if k.lower() in INPUT_NAMES}
    consts = {k: v for k, v in registers.items() if k.lower().startswith("c")}
    temps = {k: v for k, v in registers.items() if k.lower().startswith("r")}
    other = sorted(set(registers) - set(inputs) - set(consts) - set(temps))
    if other:
        raise ShaderError(f"unknown register {', '.join(other)}; give t0-t5, v0-v1, c0-c7 or r0-r5 (initial)")
    res = run(program, inputs, consts, textures, bump, profile, engine, initial=temps, projected=projected)
    if res.color.shape != (4,):
        raise ShaderError(f"run_pixel takes one value per register; the inputs have pixel shape "
                          f"{res.color.shape[:-1]}: use ps14.run for batches")

    def tup(a: Any) -> tuple[Any, ...]:
        return tuple(x.item() for x in np.asarray(a).reshape(4))

    return PixelResult(
        tup(res.color), tup(res.rgba8), bool(res.killed), None if res.depth is None else float(res.depth),
        {k: tup(v) for k, v in res.registers.items()}, {k: tup(v) for k, v in res.raw.items()}, res.model.name,
    )
