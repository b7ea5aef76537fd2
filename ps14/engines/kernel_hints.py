"""Code-generation hints for one generated kernel, as LLVM function attributes.

numba compiles every function with one target machine for the process (``NUMBA_CPU_FEATURES``);
changing that would change the code of every numba user in the process. LLVM also reads a few
attributes *per function*, so a generated kernel can ask for its own settings by calling an
intrinsic below at the top of its body (the kernel is one plain function, whose loops LLVM vectorizes).

``prefer-vector-width``
    LLVM's x86 backend prefers 256-bit vectors on AVX-512 CPUs (frequency licences on early
    AVX-512 parts); ps14's kernels are long integer and float64 chains with few memory operations,
    and measured 1.3x faster with 512-bit vectors on the Rocket Lake benchmark machine
    (BENCHMARKS.md). CPUs without AVX-512 ignore the attribute (the widest legal vector stays 256).
    :attr:`KernelSettings.vector_width` selects it; the width is part of the generated source, so
    kernels of either width are cached apart.

Lane width
    :attr:`KernelSettings.lanes` says whether a fixed-point job whose values the 32-bit twins cover
    gets the 32-bit kernel (:mod:`ps14.engines.kernel_narrow`) or the int64/float64 one; both give
    the same bits (tests/test_narrow.py), so this is for comparing them.

The settings live in :mod:`ps14.engines.kernel_settings` (no numba import), so that they can be
checked and passed where numba is missing.
"""

from __future__ import annotations

from typing import Any

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic


def _attribute_intrinsic(attribute: str) -> Any:
    @intrinsic
    def hint(typingctx: Any) -> Any:
        def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
            # A string attribute; llvmlite's FunctionAttributes.add only knows the keyword ones,
            # and prints the set's members as they are.
            set.add(builder.function.attributes, attribute)
            return context.get_dummy_value()

        return types.none(), codegen

    return hint


prefer_256 = _attribute_intrinsic('"prefer-vector-width"="256"')
prefer_512 = _attribute_intrinsic('"prefer-vector-width"="512"')


_SLABS: dict[tuple[str, int], Any] = {}


def stack_slab(dtype: str, n: int) -> Any:
    """An intrinsic returning a pointer to ``n`` elements of ``dtype`` (``"int32"`` or ``"int64"``)
    on the calling function's stack, allocated once in its entry block (so a loop calling it reuses
    one slab): LLVM knows that such memory aliases no array argument, so a loop that reads a table
    at computed indices and writes the slab needs no run-time alias checks, which it cannot make
    for a table read at unknown indices ("cannot identify array bounds"), and vectorizes with
    gathers. Wrap it with ``numba.carray(ptr, (n,))``."""
    key = (dtype, int(n))
    got = _SLABS.get(key)
    if got is None:
        bits = {"int32": 32, "int64": 64}[dtype]
        nbtype = {"int32": types.int32, "int64": types.int64}[dtype]

        @intrinsic
        def slab(typingctx: Any) -> Any:
            def codegen(context: Any, builder: Any, signature: Any, args: Any) -> Any:
                ptr = cgutils.alloca_once(builder, ir.ArrayType(ir.IntType(bits), key[1]))
                return builder.bitcast(ptr, ir.IntType(bits).as_pointer())

            return types.CPointer(nbtype)(), codegen

        got = _SLABS[key] = slab
    return got
