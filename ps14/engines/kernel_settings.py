"""How the compiled engine generates a fused kernel: code-generation choices that never change a
result (tests/test_compiled.py and tests/test_narrow.py compare the bits), passed as arguments of
:func:`ps14.engines.compiled.execute` by the tests and benchmarks that compare them."""

from __future__ import annotations

from dataclasses import dataclass

from ps14.diagnostics import PS14Error

#: Accepted vector widths (bits) of :attr:`KernelSettings.vector_width`.
WIDTHS = (256, 512)
#: Accepted lane widths (bits) of :attr:`KernelSettings.lanes`.
LANES = (32, 64)


@dataclass(frozen=True)
class KernelSettings:
    """Code-generation settings of a fused kernel.

    Attributes
    ----------
    vector_width: the vector width (bits, 256 or 512) the kernel asks LLVM to prefer, as a
        per-function attribute (:mod:`ps14.engines.kernel_hints`); 512 by default, which measured
        faster on AVX-512 CPUs (BENCHMARKS.md); CPUs without AVX-512 ignore it.
    lanes: the narrowest lanes (bits, 32 or 64) the kernel may use: 32 lets a fixed-point job
        whose values the 32-bit twins cover run 16 pixels per 512-bit vector
        (:mod:`ps14.engines.kernel_narrow`); 64 forces the int64/float64 kernel, for comparison.
    threads: how many threads run a kernel's row bands (1 or more; None: every core the process
        may run on). Not part of the generated source: one kernel serves every count.
    """

    vector_width: int = 512
    lanes: int = 32
    threads: int | None = None

    def __post_init__(self) -> None:
        for name, value, choices in (("vector_width", self.vector_width, WIDTHS), ("lanes", self.lanes, LANES)):
            if isinstance(value, bool) or value not in choices:
                raise PS14Error(f"{name}={value!r}: give one of {', '.join(map(str, choices))} (bits)")
        t = self.threads
        if t is not None and (isinstance(t, bool) or not isinstance(t, int) or t < 1):
            raise PS14Error(f"threads={t!r}: give a whole number of threads, 1 or more, or None for every core")


#: What the compiled engine uses unless told otherwise.
DEFAULT = KernelSettings()
