"""How ``engine="auto"`` chooses: the engine with the shorter expected time to a result.

The cost model
--------------
For a job of ``P`` pixels the expected seconds are

- numpy: ``P x numpy_s_per_pixel``;
- compiled: ``setup + P x compiled_s_per_pixel``, where ``setup`` is what getting the kernel
  costs: 0 when it is already linked in this process (``ready``), ``load_s`` when the kernel cache
  holds its machine code (``cached``: generating the kernel's source, which names the file, and
  linking the object file, :mod:`ps14.engines.native`; numba is not imported) and ``compile_s``
  when it must be compiled first (``cold``: importing numba, compiling, keeping the file).

``auto`` runs the compiled engine when its expected time is the smaller one. Jobs the fused kernel
cannot run (:func:`ps14.engines.compiled.fusable`: SwiftShader's model, mip chains that need a
LOD, volumes, float formats under r200) always run numpy: there the compiled engine's per-segment
path is slower than numpy's tiles (chapter at 512x512: SwiftShader 170 ms against numpy 110 ms;
r200 with trilinear mip chains 297 ms against 237 ms).

The per-pixel figures are the chapter listing's (r200, bilinear, the heaviest shipped listing);
lighter listings run faster in both engines alike, so the crossovers move little. The constants
were measured once, all in one run on the shared 2-core machine, by ``benchmarks/bench_auto.py``
(the table in BENCHMARKS.md, "Cost model of --engine auto"; the rounded means of its 256x256 and
1024x1024 rows; the machine was busy, which slows every figure alike, so the ratios and hence the
choices hold). With them a kernel in the kernel cache repays its load from about 0.24 Mpixels
(490x490) and a cold compile only from about 67 Mpixels, so a one-shot frame of the default
256x256 runs numpy, a 1024x1024 one the cached kernel.

:func:`choose` is a pure function of the sizes and the kernel's state, so the rule is testable
without numba; :func:`ps14.machine.choose_engine` finds the state and calls it.
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass
from typing import Literal

KernelState = Literal["ready", "cached", "cold"]


@dataclass(frozen=True)
class CostModel:
    """Constants of the cost model (module docstring), in seconds.

    Attributes
    ----------
    numpy_s_per_pixel: the numpy engine's time per pixel (the chapter listing, r200).
    compiled_s_per_pixel: the fused kernel's time per pixel once it is in the process.
    load_s: generating a fused kernel's source and linking its object file from the kernel cache.
    compile_s: generating and compiling a fused kernel (a few seconds to minutes, by listing and by
        the load of the machine; the figure is the chapter's on the busy machine).
    """

    numpy_s_per_pixel: float = 2.2e-6
    compiled_s_per_pixel: float = 0.26e-6
    load_s: float = 0.46
    compile_s: float = 130.0

    def setup_s(self, kernel: KernelState) -> float:
        """Seconds to get the compiled kernel ready from ``kernel``'s state."""
        return {"ready": 0.0, "cached": self.load_s, "cold": self.compile_s}[kernel]

    def seconds(self, engine: str, pixels: int, kernel: KernelState = "ready") -> float:
        """Expected seconds to a result of ``engine`` (``numpy`` or ``compiled``) for ``pixels``."""
        if engine == "numpy":
            return pixels * self.numpy_s_per_pixel
        return self.setup_s(kernel) + pixels * self.compiled_s_per_pixel

    def numpy_wins_anyway(self, pixels: int) -> bool:
        """True when numpy beats even a kernel loaded from the disk cache: then no kernel state
        (short of one compiled in this process) needs looking up."""
        return self.seconds("numpy", pixels) <= self.seconds("compiled", pixels, "cached")


#: The constants ``auto`` uses.
COSTS = CostModel()


@dataclass(frozen=True)
class Choice:
    """What ``auto`` chose and why (printed by the CLI's ``-v``).

    Attributes
    ----------
    engine: ``numpy`` or ``compiled``.
    reason: one sentence with the expected times it compared.
    fallback: True when numba is missing and the compiled engine would have been the faster.
    """

    engine: str
    reason: str
    fallback: bool = False


def choose(pixels: int, *, numba: bool, fusable: bool, kernel: KernelState | None,
           costs: CostModel = COSTS) -> Choice:
    """The engine ``auto`` runs for a job of ``pixels`` pixels.

    Parameters
    ----------
    pixels: the job's pixel count (>= 0).
    numba: whether numba is installed.
    fusable: whether the job runs as one fused kernel.
    kernel: the fused kernel's state (``ready`` in this process, ``cached`` on disk, ``cold``);
        None when not looked up (numba missing, not fusable, or numpy wins against any state
        but ``ready``, which then is known not to hold).
    costs: the constants.
    """
    numpy_s = costs.seconds("numpy", pixels)
    if not fusable:
        return Choice("numpy", "the job does not run as one fused kernel, where the compiled engine is slower")
    if not numba:
        cold = costs.seconds("compiled", pixels, "cold")
        return Choice("numpy", f"numba is not installed (expected numpy {numpy_s:.2f} s)", fallback=cold < numpy_s)
    state: KernelState = "cold" if kernel is None else kernel
    compiled_s = costs.seconds("compiled", pixels, state)
    how = {"ready": "compiled in this process", "cached": "loaded from the disk cache",
           "cold": "compiled first"}[state]
    engine = "compiled" if compiled_s < numpy_s else "numpy"
    return Choice(engine, f"expected numpy {numpy_s:.2f} s against compiled {compiled_s:.2f} s "
                          f"(kernel {how}) for {pixels} pixels")


def numba_installed() -> bool:
    """Whether numba can be imported, without importing it (that alone takes a good part of a second)."""
    return importlib.util.find_spec("numba") is not None


__all__ = ["COSTS", "Choice", "CostModel", "KernelState", "choose", "numba_installed"]
